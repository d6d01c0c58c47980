//! Unit tests of the whole crate: memberships, inference (against a brute-force reference), the
//! checks on definitions, consequent swaps, JSON files, FLL export and the rules in words.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::{
    Controller, ControllerDefinition, CrispOutput, FuzzyError, FuzzySet, InputVariable,
    MAX_OUTPUT_DIMENSIONS, Membership, Singleton, TNorm,
};

// --- The PAPER-NOTES default shapes -----------------------------------------------------------

/// near / medium / far over 0–3000 mm.
fn distance(name: &str) -> InputVariable {
    InputVariable::new(
        name,
        0.0,
        3000.0,
        vec![
            FuzzySet::new(
                "near",
                Membership::Trapezoid {
                    a: 0.0,
                    b: 0.0,
                    c: 300.0,
                    d: 1000.0,
                },
            ),
            FuzzySet::new(
                "medium",
                Membership::Triangle {
                    a: 300.0,
                    b: 1000.0,
                    c: 2000.0,
                },
            ),
            FuzzySet::new(
                "far",
                Membership::Trapezoid {
                    a: 1000.0,
                    b: 2000.0,
                    c: 3000.0,
                    d: 3000.0,
                },
            ),
        ],
    )
}

/// left / centre / right over −180…180°, left being positive.
fn angle(name: &str) -> InputVariable {
    InputVariable::new(
        name,
        -180.0,
        180.0,
        vec![
            FuzzySet::new(
                "left",
                Membership::Trapezoid {
                    a: 0.0,
                    b: 45.0,
                    c: 180.0,
                    d: 180.0,
                },
            ),
            FuzzySet::new(
                "centre",
                Membership::Triangle {
                    a: -45.0,
                    b: 0.0,
                    c: 45.0,
                },
            ),
            FuzzySet::new(
                "right",
                Membership::Trapezoid {
                    a: -180.0,
                    b: -180.0,
                    c: -45.0,
                    d: 0.0,
                },
            ),
        ],
    )
}

const MOVE_FORWARD: usize = 0;
const LEFT_FORWARD: usize = 1;
const LEFT_TURN: usize = 3;
const STOP: usize = 5;

fn walking_commands() -> Vec<Singleton> {
    vec![
        Singleton::new("move_forward", [1.0, 0.0]),
        Singleton::new("left_forward", [0.8, 0.5]),
        Singleton::new("right_forward", [0.8, -0.5]),
        Singleton::new("left_turn", [0.0, 1.0]),
        Singleton::new("right_turn", [0.0, -1.0]),
        Singleton::new("stop", [0.0, 0.0]),
    ]
}

fn ball_chasing(t_norm: TNorm, consequents: Vec<usize>) -> ControllerDefinition {
    ControllerDefinition {
        inputs: vec![
            distance("ball_distance"),
            angle("ball_angle"),
            angle("goal_angle"),
        ],
        output_dimensions: vec!["forward_speed".to_owned(), "turn_rate".to_owned()],
        singletons: walking_commands(),
        t_norm,
        consequents,
    }
}

fn position_reaching(t_norm: TNorm, consequents: Vec<usize>) -> ControllerDefinition {
    ControllerDefinition {
        inputs: vec![distance("target_distance"), angle("target_angle")],
        output_dimensions: vec!["forward_speed".to_owned(), "turn_rate".to_owned()],
        singletons: walking_commands(),
        t_norm,
        consequents,
    }
}

fn random_consequents(rng: &mut ChaCha8Rng, rules: usize) -> Vec<usize> {
    (0..rules).map(|_| rng.random_range(0..6)).collect()
}

fn assert_close(actual: &[f64], expected: &[f64]) {
    assert_eq!(actual.len(), expected.len(), "{actual:?} vs {expected:?}");
    for (a, e) in actual.iter().zip(expected) {
        assert!((a - e).abs() < 1e-12, "{actual:?} vs {expected:?}");
    }
}

/// The textbook inference, visiting every rule: (firing strengths, COA) or `None`.
fn reference(definition: &ControllerDefinition, inputs: &[f64]) -> Option<(Vec<f64>, Vec<f64>)> {
    let rules = definition.rule_count();
    let mut strengths = vec![0.0; rules];
    for (rule, strength) in strengths.iter_mut().enumerate() {
        let mut rest = rule;
        let mut degrees = vec![0.0; definition.inputs.len()];
        for (i, input) in definition.inputs.iter().enumerate().rev() {
            let set = &input.sets[rest % input.sets.len()];
            rest /= input.sets.len();
            degrees[i] = set.membership.degree(inputs[i].clamp(input.min, input.max));
        }
        *strength = degrees[1..]
            .iter()
            .fold(degrees[0], |w, &d| definition.t_norm.apply(w, d));
    }
    let total: f64 = strengths.iter().sum();
    if total == 0.0 {
        return None;
    }
    let dims = definition.output_dimensions.len();
    let coa = (0..dims)
        .map(|d| {
            strengths
                .iter()
                .zip(&definition.consequents)
                .map(|(w, &c)| w * definition.singletons[c].point[d])
                .sum::<f64>()
                / total
        })
        .collect();
    Some((strengths, coa))
}

// --- Memberships ------------------------------------------------------------------------------

#[test]
fn default_sets_sum_to_one_across_the_range() {
    for input in [distance("d"), angle("a")] {
        let steps = 3600;
        for step in 0..=steps {
            let x = input.min + (input.max - input.min) * f64::from(step) / f64::from(steps);
            let sum: f64 = input.sets.iter().map(|s| s.membership.degree(x)).sum();
            assert!((sum - 1.0).abs() < 1e-12, "{} at {x}: {sum}", input.name);
        }
    }
}

#[test]
fn memberships_follow_the_breakpoints() {
    let check = |m: Membership, x: f64, expected: f64| {
        assert_eq!(m.degree(x), expected, "{m:?} at {x}");
    };
    let triangle = Membership::Triangle {
        a: 300.0,
        b: 1000.0,
        c: 2000.0,
    };
    check(triangle, 299.0, 0.0);
    check(triangle, 650.0, 0.5);
    check(triangle, 1000.0, 1.0);
    check(triangle, 1500.0, 0.5);
    check(triangle, 2000.0, 0.0);
    check(triangle, f64::NAN, 0.0);
    let shoulder = Membership::Trapezoid {
        a: -180.0,
        b: -180.0,
        c: -45.0,
        d: 0.0,
    };
    check(shoulder, -180.0, 1.0);
    check(shoulder, -45.0, 1.0);
    check(shoulder, -22.5, 0.5);
    check(shoulder, 0.0, 0.0);
    check(shoulder, 10.0, 0.0);
}

// --- Inference --------------------------------------------------------------------------------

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

// --- Consequents ------------------------------------------------------------------------------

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

// --- Definitions that are refused ------------------------------------------------------------

#[test]
fn every_kind_of_bad_definition_is_refused_with_a_name() {
    type Mutation = fn(&mut ControllerDefinition);
    let cases: Vec<(Mutation, &str)> = vec![
        (|d| d.inputs.clear(), "no input variables"),
        (
            |d| d.inputs = (0..7).map(|i| distance(&format!("d{i}"))).collect(),
            "7 input variables",
        ),
        (
            |d| d.inputs[1].sets.clear(),
            "`target_angle` has no fuzzy sets",
        ),
        (
            |d| {
                let set = d.inputs[0].sets[0].clone();
                d.inputs[0].sets = vec![set; 9];
            },
            "`target_distance` has 9 fuzzy sets",
        ),
        (
            |d| d.inputs[0].max = 0.0,
            "`target_distance` has the range [0, 0]",
        ),
        (
            |d| d.inputs[0].max = -1.0,
            "`target_distance` has the range [0, -1]",
        ),
        (
            |d| d.inputs[1].min = f64::NEG_INFINITY,
            "`target_angle` has the range [-inf, 180]",
        ),
        (
            |d| d.inputs[0].min = f64::NAN,
            "`target_distance` has the range [NaN, 3000]",
        ),
        (
            |d| {
                d.inputs[0].sets[1].membership = Membership::Triangle {
                    a: 300.0,
                    b: 2000.0,
                    c: 1000.0,
                }
            },
            "fuzzy set `medium` of input variable `target_distance` has breakpoints [300.0, 2000.0, 1000.0]",
        ),
        (
            |d| {
                d.inputs[1].sets[0].membership = Membership::Trapezoid {
                    a: 0.0,
                    b: f64::NAN,
                    c: 1.0,
                    d: 2.0,
                }
            },
            "fuzzy set `left` of input variable `target_angle` has breakpoints",
        ),
        (
            |d| d.inputs[1].sets[2].name = "left".to_owned(),
            "`left` is used twice among the fuzzy sets of input variable `target_angle`",
        ),
        (
            |d| d.inputs[1].name = "target_distance".to_owned(),
            "`target_distance` is used twice among the input variables and output dimensions",
        ),
        (
            |d| d.output_dimensions[1] = "target_angle".to_owned(),
            "`target_angle` is used twice among the input variables",
        ),
        (
            |d| d.output_dimensions[1] = "forward_speed".to_owned(),
            "`forward_speed` is used twice",
        ),
        (
            |d| d.inputs[0].name = "target distance".to_owned(),
            "an input variable is named `target distance`",
        ),
        (
            |d| d.inputs[0].sets[0].name = "is".to_owned(),
            "a fuzzy set of input variable `target_distance` is named `is`",
        ),
        (
            |d| d.singletons[0].name = "2fast".to_owned(),
            "a singleton is named `2fast`",
        ),
        (
            |d| d.output_dimensions[0] = String::new(),
            "an output dimension is named ``",
        ),
        (|d| d.output_dimensions.clear(), "no output dimensions"),
        (
            |d| d.output_dimensions = (0..5).map(|i| format!("o{i}")).collect(),
            "5 output dimensions",
        ),
        (|d| d.singletons.clear(), "no output singletons"),
        (
            |d| d.singletons[2].point = vec![0.8],
            "singleton `right_forward` has 1 coordinates, the output space has 2",
        ),
        (
            |d| d.singletons[3].point[1] = f64::INFINITY,
            "singleton `left_turn` has a coordinate that is not finite",
        ),
        (
            |d| d.singletons[4].name = "stop".to_owned(),
            "`stop` is used twice among the singletons",
        ),
        (
            |d| d.consequents.pop().map_or((), drop),
            "8 consequents were given, the rule base has 9 rules",
        ),
        (
            |d| d.consequents[7] = 6,
            "rule 7 has the consequent 6, but there are only 6 singletons",
        ),
    ];
    for (mutate, expected) in cases {
        let mut definition = position_reaching(TNorm::Minimum, vec![0; 9]);
        mutate(&mut definition);
        match Controller::new(definition) {
            Ok(_) => panic!("accepted a definition that should fail with `{expected}`"),
            Err(error) => {
                let message = error.to_string();
                assert!(
                    message.contains(expected),
                    "`{message}` does not contain `{expected}`"
                );
            }
        }
    }
}

// --- JSON files -------------------------------------------------------------------------------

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

// --- FLL and words ----------------------------------------------------------------------------

#[test]
fn fll_of_a_small_controller() {
    let definition = ControllerDefinition {
        inputs: vec![InputVariable::new(
            "distance",
            0.0,
            1000.0,
            vec![
                FuzzySet::new(
                    "near",
                    Membership::Trapezoid {
                        a: 0.0,
                        b: 0.0,
                        c: 200.0,
                        d: 800.0,
                    },
                ),
                FuzzySet::new(
                    "far",
                    Membership::Triangle {
                        a: 200.0,
                        b: 1000.0,
                        c: 1000.0,
                    },
                ),
            ],
        )],
        output_dimensions: vec!["speed".to_owned(), "turn".to_owned()],
        singletons: vec![
            Singleton::new("stop", [0.0, 0.0]),
            Singleton::new("go", [1.5, -0.25]),
        ],
        t_norm: TNorm::Product,
        consequents: vec![0, 1],
    };
    let expected = "\
Engine: small_one
InputVariable: distance
  enabled: true
  range: 0 1000
  lock-range: true
  term: near Trapezoid 0 0 200 800
  term: far Triangle 200 1000 1000
OutputVariable: speed
  enabled: true
  range: 0 1.5
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage
  default: nan
  lock-previous: false
  term: stop Constant 0
  term: go Constant 1.5
OutputVariable: turn
  enabled: true
  range: -0.25 0
  lock-range: false
  aggregation: none
  defuzzifier: WeightedAverage
  default: nan
  lock-previous: false
  term: stop Constant 0
  term: go Constant -0.25
RuleBlock: rules
  enabled: true
  conjunction: AlgebraicProduct
  disjunction: none
  implication: none
  activation: General
  rule: if distance is near then speed is stop and turn is stop
  rule: if distance is far then speed is go and turn is go
";
    assert_eq!(
        Controller::new(definition).unwrap().to_fll("small one"),
        expected
    );
}

#[test]
fn rules_in_words_follow_the_grid() {
    let mut consequents = vec![STOP; 27];
    consequents[1] = LEFT_TURN;
    consequents[26] = MOVE_FORWARD;
    let controller = Controller::new(ball_chasing(TNorm::Minimum, consequents)).unwrap();
    let rules = controller.rules_in_words();
    assert_eq!(rules.len(), 27);
    assert_eq!(
        rules[0],
        "IF ball_distance IS near AND ball_angle IS left AND goal_angle IS left THEN stop"
    );
    assert_eq!(
        rules[1],
        "IF ball_distance IS near AND ball_angle IS left AND goal_angle IS centre THEN left_turn"
    );
    assert_eq!(
        rules[14],
        "IF ball_distance IS medium AND ball_angle IS centre AND goal_angle IS right THEN stop"
    );
    assert_eq!(
        rules[26],
        "IF ball_distance IS far AND ball_angle IS right AND goal_angle IS right THEN move_forward"
    );
}
