//! Tests of inference: hand-computed cases, rule numbering, the brute-force reference, both ways
//! of summing, edges, saturation, gaps, the input count and the nearest singleton.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{
    Controller, ControllerDefinition, CrispOutput, FuzzySet, InputVariable, MAX_OUTPUT_DIMENSIONS,
    Membership, Singleton, TNorm,
};

use super::{
    LEFT_FORWARD, LEFT_TURN, MOVE_FORWARD, STOP, assert_close, ball_chasing, position_reaching,
    random_consequents, reference,
};

#[test]
fn hand_computed_cases_for_both_t_norms() {
    // target_distance 475: near 0.75, medium 0.25; target_angle 22.5: left 0.5, centre 0.5.
    // Fired rules (distance set * 3 + angle set): 0 (near, left), 1 (near, centre),
    // 3 (medium, left), 4 (medium, centre).
    let mut consequents = vec![STOP; 9];
    consequents[0] = LEFT_TURN;
    consequents[1] = MOVE_FORWARD;
    consequents[3] = LEFT_FORWARD;
    consequents[4] = STOP;

    // Minimum: strengths 0.5, 0.5, 0.25, 0.25.
    let min = Controller::new(position_reaching(TNorm::Minimum, consequents.clone())).unwrap();
    let out = min.infer(&[475.0, 22.5]).unwrap();
    assert_close(
        out.as_slice(),
        &[(0.5 + 0.25 * 0.8) / 1.5, (0.5 + 0.25 * 0.5) / 1.5],
    );
    assert_close(&[out.firing_strength()], &[1.5]);

    // Product: strengths 0.375, 0.375, 0.125, 0.125.
    let product = Controller::new(position_reaching(TNorm::Product, consequents)).unwrap();
    let out = product.infer(&[475.0, 22.5]).unwrap();
    assert_close(out.as_slice(), &[0.375 + 0.125 * 0.8, 0.375 + 0.125 * 0.5]);
    assert_close(&[out.firing_strength()], &[1.0]);
}

#[test]
fn rules_are_numbered_row_major_with_the_last_input_fastest() {
    // Only rule (far, centre, left) = ((2 * 3) + 1) * 3 + 0 = 21 fires at (3000, 0, 180).
    let mut consequents = vec![STOP; 27];
    consequents[21] = MOVE_FORWARD;
    let controller = Controller::new(ball_chasing(TNorm::Minimum, consequents)).unwrap();
    let out = controller.infer(&[3000.0, 0.0, 180.0]).unwrap();
    assert_eq!(out.as_slice(), &[1.0, 0.0]);
    assert_eq!(out.firing_strength(), 1.0);
}

#[test]
fn inference_agrees_with_the_brute_force_reference_and_stays_in_the_hull() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for t_norm in [TNorm::Minimum, TNorm::Product] {
        for _ in 0..20 {
            let definition = ball_chasing(t_norm, random_consequents(&mut rng, 27));
            let controller = Controller::new(definition.clone()).unwrap();
            for _ in 0..200 {
                let inputs = [
                    rng.random_range(-500.0..3500.0),
                    rng.random_range(-200.0..200.0),
                    rng.random_range(-200.0..200.0),
                ];
                let out = controller.infer(&inputs).unwrap();
                let (strengths, coa) = reference(&definition, &inputs).unwrap();
                assert_close(out.as_slice(), &coa);
                assert_close(&[out.firing_strength()], &[strengths.iter().sum()]);

                // At most 2 sets per input are nonzero, so at most 8 rules fire.
                let fired: Vec<usize> = (0..27).filter(|&m| strengths[m] > 0.0).collect();
                assert!(!fired.is_empty() && fired.len() <= 8, "{fired:?}");
                for (d, &x) in out.as_slice().iter().enumerate() {
                    let coordinates = fired
                        .iter()
                        .map(|&m| definition.singletons[definition.consequents[m]].point[d]);
                    let lo = coordinates.clone().fold(f64::INFINITY, f64::min);
                    let hi = coordinates.fold(f64::NEG_INFINITY, f64::max);
                    assert!(
                        lo - 1e-12 <= x && x <= hi + 1e-12,
                        "{x} outside [{lo}, {hi}]"
                    );
                }
            }
        }
    }
}

#[test]
fn both_ways_of_summing_the_rules_give_the_same_bits() {
    // The paired sum (every pair of fired sets, a missing one weighing 0) must not change a single rounding, so
    // that a learning repeats exactly whichever way inference summed.
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let edges = [
        -1.0, 0.0, 45.0, -45.0, 180.0, -180.0, 300.0, 1000.0, 2000.0, 3000.0, 3001.0,
    ];
    let same = |controller: &Controller, inputs: &[f64]| {
        let paired = controller.infer(inputs);
        let fired = controller.infer_visiting_fired_rules(inputs);
        let bits = |out: Option<crate::CrispOutput>| {
            out.map(|out| {
                let mut bits: Vec<u64> = out.as_slice().iter().map(|x| x.to_bits()).collect();
                bits.push(out.firing_strength().to_bits());
                bits
            })
        };
        assert_eq!(bits(paired), bits(fired), "{inputs:?}");
    };
    for t_norm in [TNorm::Minimum, TNorm::Product] {
        for _ in 0..10 {
            let ball =
                Controller::new(ball_chasing(t_norm, random_consequents(&mut rng, 27))).unwrap();
            let position =
                Controller::new(position_reaching(t_norm, random_consequents(&mut rng, 9)))
                    .unwrap();
            for _ in 0..500 {
                let mut draw = |range: std::ops::Range<f64>| {
                    if rng.random_bool(0.2) {
                        edges[rng.random_range(0..edges.len())]
                    } else {
                        rng.random_range(range)
                    }
                };
                let inputs = [
                    draw(-500.0..3500.0),
                    draw(-200.0..200.0),
                    draw(-200.0..200.0),
                ];
                same(&ball, &inputs);
                same(&position, &inputs[..2]);
            }
            same(&ball, &[f64::NAN, 0.0, 0.0]);
        }
    }
}

#[test]
fn vertical_edges_inside_the_range_agree_with_the_membership_functions() {
    let definition = ControllerDefinition {
        inputs: vec![InputVariable::new(
            "x",
            0.0,
            10.0,
            vec![
                FuzzySet::new(
                    "box",
                    Membership::Trapezoid {
                        a: 2.0,
                        b: 2.0,
                        c: 5.0,
                        d: 5.0,
                    },
                ),
                FuzzySet::new(
                    "saw",
                    Membership::Triangle {
                        a: 5.0,
                        b: 5.0,
                        c: 8.0,
                    },
                ),
                FuzzySet::new(
                    "ramp",
                    Membership::Triangle {
                        a: 1.0,
                        b: 9.0,
                        c: 9.0,
                    },
                ),
                FuzzySet::new(
                    "spike",
                    Membership::Triangle {
                        a: 7.0,
                        b: 7.0,
                        c: 7.0,
                    },
                ),
            ],
        )],
        output_dimensions: vec!["y".to_owned(), "z".to_owned()],
        singletons: vec![
            Singleton::new("a", [0.0, 1.0]),
            Singleton::new("b", [1.0, 0.0]),
            Singleton::new("c", [0.5, -1.0]),
            Singleton::new("d", [-1.0, 2.0]),
        ],
        t_norm: TNorm::Minimum,
        consequents: vec![0, 1, 2, 3],
    };
    let controller = Controller::new(definition.clone()).unwrap();
    for step in -20..=120 {
        let x = f64::from(step) / 10.0;
        match (controller.infer(&[x]), reference(&definition, &[x])) {
            (None, None) => {}
            (Some(out), Some((strengths, coa))) => {
                assert_close(out.as_slice(), &coa);
                assert_close(&[out.firing_strength()], &[strengths.iter().sum()]);
            }
            (ours, theirs) => panic!("at {x}: {ours:?} vs {theirs:?}"),
        }
    }
}

#[test]
fn inputs_outside_the_range_saturate_to_the_edge_sets() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let controller = Controller::new(ball_chasing(
        TNorm::Minimum,
        random_consequents(&mut rng, 27),
    ))
    .unwrap();
    let check = |outside: [f64; 3], edge: [f64; 3]| {
        assert_eq!(
            controller.infer(&outside),
            controller.infer(&edge),
            "{outside:?}"
        );
    };
    check([5000.0, -500.0, 400.0], [3000.0, -180.0, 180.0]);
    check([-1.0, 181.0, -181.0], [0.0, 180.0, -180.0]);
    check(
        [f64::INFINITY, f64::NEG_INFINITY, 0.0],
        [3000.0, -180.0, 0.0],
    );
}

#[test]
fn nothing_fires_in_a_gap_or_for_nan() {
    let definition = ControllerDefinition {
        inputs: vec![InputVariable::new(
            "x",
            0.0,
            10.0,
            vec![
                FuzzySet::new(
                    "low",
                    Membership::Triangle {
                        a: 0.0,
                        b: 2.0,
                        c: 4.0,
                    },
                ),
                FuzzySet::new(
                    "high",
                    Membership::Triangle {
                        a: 6.0,
                        b: 8.0,
                        c: 10.0,
                    },
                ),
            ],
        )],
        output_dimensions: vec!["y".to_owned()],
        singletons: vec![Singleton::new("zero", [0.0]), Singleton::new("one", [1.0])],
        t_norm: TNorm::Minimum,
        consequents: vec![0, 1],
    };
    let controller = Controller::new(definition).unwrap();
    assert_eq!(controller.infer(&[5.0]), None);
    assert_eq!(controller.infer(&[f64::NAN]), None);
    assert_eq!(controller.infer(&[0.0]), None);
    assert_eq!(controller.infer(&[7.0]).unwrap().as_slice(), &[1.0]);
}

#[test]
#[should_panic(expected = "the controller takes 2 inputs")]
fn a_wrong_number_of_inputs_panics() {
    let controller = Controller::new(position_reaching(TNorm::Minimum, vec![0; 9])).unwrap();
    let _ = controller.infer(&[1.0, 2.0, 3.0]);
}

#[test]
fn nearest_singleton_is_euclidean_with_ties_to_the_lower_index() {
    let controller = Controller::new(position_reaching(TNorm::Minimum, vec![0; 9])).unwrap();
    let check = |point: [f64; 2], expected: usize| {
        let mut values = [0.0; MAX_OUTPUT_DIMENSIONS];
        values[..2].copy_from_slice(&point);
        let output = CrispOutput::new(values, 2, 1.0);
        assert_eq!(controller.nearest_singleton(&output), expected, "{point:?}");
    };
    check([0.95, 0.1], MOVE_FORWARD);
    check([0.7, 0.4], LEFT_FORWARD);
    check([0.6, -0.3], 2);
    check([0.1, -0.8], 4);
    check([0.05, 0.05], STOP);
    // Equidistant from left_turn (3) and stop (5), and from move_forward (0) and left_forward (1)
    // along x = 0.9, y = 0.25: 0.01 + 0.0625 each.
    check([0.0, 0.5], LEFT_TURN);
    check([0.9, 0.25], MOVE_FORWARD);
}
