//! The paper's two learned controller shapes with the PAPER-NOTES default sets, shared by the
//! `export_fll` example and the inference benchmark (included with `#[path]`).

use fuzzy::{ControllerDefinition, FuzzySet, InputVariable, Membership, Singleton, TNorm};

/// A distance input over 0–3000 mm: near (1 below 300, 0 from 1000), medium (300–1000–2000), far.
pub(crate) fn distance(name: &str) -> InputVariable {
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

/// An angle input over −180…180° (left is positive): left, centre (−45–0–45), right.
pub(crate) fn angle(name: &str) -> InputVariable {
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

/// The six walking commands as points in (forward speed, turn rate), turning left positive.
pub(crate) fn walking_commands() -> Vec<Singleton> {
    vec![
        Singleton::new("move_forward", [1.0, 0.0]),
        Singleton::new("left_forward", [0.8, 0.5]),
        Singleton::new("right_forward", [0.8, -0.5]),
        Singleton::new("left_turn", [0.0, 1.0]),
        Singleton::new("right_turn", [0.0, -1.0]),
        Singleton::new("stop", [0.0, 0.0]),
    ]
}

/// The ball-chasing shape: ball distance, ball angle, goal angle; 27 rules.
pub(crate) fn ball_chasing(t_norm: TNorm, consequents: Vec<usize>) -> ControllerDefinition {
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

/// The position-reaching shape: target distance, target angle; 9 rules.
#[allow(dead_code, reason = "the benchmark uses it, the example does not")]
pub(crate) fn position_reaching(t_norm: TNorm, consequents: Vec<usize>) -> ControllerDefinition {
    ControllerDefinition {
        inputs: vec![distance("target_distance"), angle("target_angle")],
        output_dimensions: vec!["forward_speed".to_owned(), "turn_rate".to_owned()],
        singletons: walking_commands(),
        t_norm,
        consequents,
    }
}
