//! Unit tests of the whole crate: memberships, inference (against a brute-force reference), the
//! checks on definitions, consequent swaps, JSON files, FLL export and the rules in words.
//!
//! This file holds the fixtures the topics share (the PAPER-NOTES default shapes, the walking
//! commands, the two controllers and the brute-force reference); each topic has its own file.

mod consequents;
mod definitions;
mod fll_and_words;
mod inference;
mod json_files;
mod memberships;

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::{ControllerDefinition, FuzzySet, InputVariable, Membership, Singleton, TNorm};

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
