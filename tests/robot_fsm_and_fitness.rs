//! The cognition layer's transition table and the fitness function, through the client's public API.

use robot_client::{CognitionState, Fitness, LearnedBehaviour, Predicates, RunEnd, transition};

/// Predicates from their paper names, e.g. `"p1 p3"`.
fn predicates(text: &str) -> Predicates {
    let has = |name: &str| text.split_whitespace().any(|word| word == name);
    Predicates {
        ball_found: has("p1"),
        obstacle_found: has("p2"),
        ball_near: has("p3"),
        target_near: has("p4"),
        chasing_timed_out: has("p5"),
        reaching_timed_out: has("p6"),
    }
}

/// Every arrow of Fig. 5 as PAPER-NOTES.md summarises it, walked as one learning would go.
#[test]
fn the_state_machine_alternates_the_learned_behaviours() {
    use CognitionState::{BallChasing as BC, BallSearching as BS, PositionReaching as PR};
    let avoid_then = |then| CognitionState::ObstacleAvoiding { then };
    let walk = [
        (BS, "", BS, None),
        (BS, "p1", BC, None),
        (BC, "p1", BC, None),
        (BC, "p1 p3", PR, Some(RunEnd::BallReached)),
        (PR, "p4 p1", BC, Some(RunEnd::TargetReached)),
        (BC, "p5", PR, Some(RunEnd::TimedOut)),
        (PR, "p6", BS, Some(RunEnd::TimedOut)),
        (BS, "p1", BC, None),
        (
            BC,
            "p1 p2",
            avoid_then(LearnedBehaviour::PositionReaching),
            Some(RunEnd::Obstacle),
        ),
        (
            avoid_then(LearnedBehaviour::PositionReaching),
            "p2",
            avoid_then(LearnedBehaviour::PositionReaching),
            None,
        ),
        (avoid_then(LearnedBehaviour::PositionReaching), "", PR, None),
        (
            PR,
            "p2",
            avoid_then(LearnedBehaviour::BallChasing),
            Some(RunEnd::Obstacle),
        ),
        (avoid_then(LearnedBehaviour::BallChasing), "p1", BC, None),
    ];
    let mut state = BS;
    for (from, given, to, run_ended) in walk {
        assert_eq!(state, from, "the walk is connected");
        let step = transition(from, predicates(given));
        assert_eq!(
            (step.next, step.run_ended),
            (to, run_ended),
            "from {from:?} with [{given}]"
        );
        state = step.next;
    }
}

/// The fitness of section 4.2 on hand-computed cases, clamping included.
#[test]
fn the_fitness_function_matches_hand_computed_values() {
    let cases = [
        // (distance mm, angle deg, time s, max time s, expected fitness)
        (0.0, 0.0, 0.0, 30.0, 1.0),
        (1500.0, 90.0, 15.0, 30.0, 0.5 * 0.5 * 0.5),
        (300.0, -36.0, 6.0, 30.0, 0.9 * 0.8 * 0.8),
        (3500.0, 0.0, 1.0, 30.0, 0.0),
        (200.0, 10.0, 45.0, 30.0, 0.0),
    ];
    for (d, a, t, max, expected) in cases {
        let fitness = Fitness::evaluate(d, a, t, max);
        assert!(
            (fitness.value - expected).abs() < 1e-12,
            "f({d}, {a}, {t}) = {}, expected {expected}",
            fitness.value
        );
        let product = fitness.distance_factor * fitness.angle_factor * fitness.time_factor;
        assert!(
            (fitness.value - product).abs() < 1e-15,
            "the value is the product of the logged factors"
        );
    }
}
