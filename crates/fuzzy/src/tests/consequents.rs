//! Tests of swapping a controller's consequents.

use crate::{Controller, FuzzyError, TNorm};

use super::{MOVE_FORWARD, STOP, position_reaching};

#[test]
fn set_consequents_replaces_them_or_refuses_and_changes_nothing() {
    let mut controller = Controller::new(position_reaching(TNorm::Minimum, vec![STOP; 9])).unwrap();
    assert_eq!(
        controller.infer(&[0.0, 0.0]).unwrap().as_slice(),
        &[0.0, 0.0]
    );

    let all_forward = vec![MOVE_FORWARD; 9];
    controller.set_consequents(&all_forward).unwrap();
    assert_eq!(controller.consequents(), all_forward.as_slice());
    assert_eq!(
        controller.infer(&[0.0, 0.0]).unwrap().as_slice(),
        &[1.0, 0.0]
    );

    let short = controller.set_consequents(&[0; 8]);
    assert!(matches!(
        short,
        Err(FuzzyError::ConsequentCount {
            expected: 9,
            found: 8
        })
    ));
    let mut out_of_range = vec![0; 9];
    out_of_range[4] = 6;
    let bad = controller.set_consequents(&out_of_range);
    assert!(matches!(
        bad,
        Err(FuzzyError::ConsequentOutOfRange {
            rule: 4,
            consequent: 6,
            singletons: 6
        })
    ));
    assert_eq!(controller.consequents(), all_forward.as_slice());
    assert_eq!(
        controller.infer(&[0.0, 0.0]).unwrap().as_slice(),
        &[1.0, 0.0]
    );
}
