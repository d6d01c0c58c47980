//! Tests of the JSON controller files: exact round trips, consequents by name, bad files refused.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::{Controller, FuzzyError, TNorm};

use super::{LEFT_TURN, STOP, ball_chasing, position_reaching, random_consequents};

#[test]
fn json_round_trips_exactly() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for t_norm in [TNorm::Minimum, TNorm::Product] {
        let mut definition = ball_chasing(t_norm, random_consequents(&mut rng, 27));
        definition.singletons[1].point = vec![0.1 + 0.2, 1.0 / 3.0];
        let controller = Controller::new(definition).unwrap();
        let json = controller.to_json_pretty();
        let loaded = Controller::from_json(&json).unwrap();
        assert_eq!(loaded.definition(), controller.definition());
        assert_eq!(loaded.to_json_pretty(), json);
    }
}

#[test]
fn json_names_consequents_by_singleton() {
    let mut consequents = vec![STOP; 9];
    consequents[0] = LEFT_TURN;
    let controller = Controller::new(position_reaching(TNorm::Product, consequents)).unwrap();
    let json = controller.to_json_pretty();
    assert!(json.contains("\"format\": \"fuzzy-controller\""), "{json}");
    assert!(json.contains("\"version\": 1"), "{json}");
    assert!(json.contains("\"t_norm\": \"product\""), "{json}");
    assert!(
        json.contains("\"consequents\": [\n    \"left_turn\",\n    \"stop\","),
        "{json}"
    );
}

#[test]
fn a_bad_file_is_refused_naming_what_is_wrong() {
    let good = Controller::new(position_reaching(TNorm::Minimum, vec![0; 9]))
        .unwrap()
        .to_json_pretty();
    let edit = |from: &str, to: &str| {
        assert!(good.contains(from), "the good file has no `{from}`");
        good.replacen(from, to, 1)
    };
    let check = |json: String, expected: &str| match Controller::from_json(&json) {
        Ok(_) => panic!("accepted a file that should fail with `{expected}`"),
        Err(error) => {
            let message = error.to_string();
            assert!(
                message.contains(expected),
                "`{message}` does not contain `{expected}`"
            );
        }
    };
    check(edit("\"min\": 0.0,", ""), "missing field `min`");
    check(
        edit("\"t_norm\": \"minimum\"", "\"t_norm\": \"median\""),
        "unknown variant `median`",
    );
    check(edit("\"t_norm\"", "\"tnorm\""), "unknown field `tnorm`");
    check(
        edit("\"max\": 3000.0", "\"max\": \"far\""),
        "invalid type: string \"far\", expected f64 at line",
    );
    check(edit("\"triangle\"", "\"bell\""), "unknown variant `bell`");
    check(edit("\"version\": 1", "\"version\": 2"), "`version` is 2");
    check(
        edit("\"fuzzy-controller\"", "\"fuzzy-thing\""),
        "`format` is `fuzzy-thing`",
    );
    check(
        edit("\"move_forward\",\n", "\"moonwalk\",\n"),
        "is not one of the singletons",
    );
    check(edit("\"near\"", "\"medium\""), "`medium` is used twice");
    check(good[..good.len() / 2].to_owned(), "EOF while parsing");
    assert!(matches!(
        Controller::from_json(&edit("\"version\": 1", "\"version\": 7")),
        Err(FuzzyError::UnsupportedVersion { found: 7 })
    ));
}
