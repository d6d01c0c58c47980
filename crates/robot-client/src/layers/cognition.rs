//! The cognition layer (paper 4.1, Fig. 5): a finite state machine over the predicates p1–p6 that chooses the
//! running behaviour and ends learning runs.

use serde::{Deserialize, Serialize};

use crate::layers::behaviour::{Behaviour, LearnedBehaviour, RunEnd};

/// The predicated states of the cognition layer, p1–p6 of the paper, as of the end of a control period.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Predicates {
    /// p1: the ball is found (seen by the onboard camera this period).
    pub ball_found: bool,
    /// p2: an obstacle is found (infrared range below the threshold, or bumped); while obstacle-avoiding it holds
    /// until the avoidance heuristic reports the way clear.
    pub obstacle_found: bool,
    /// p3: the ball is near enough (onboard distance at most the threshold, default 250 mm).
    pub ball_near: bool,
    /// p4: the target is near enough (monitor distance at most the threshold, default 150 mm).
    pub target_near: bool,
    /// p5: the ball-chasing run has timed out.
    pub chasing_timed_out: bool,
    /// p6: the position-reaching run has timed out.
    pub reaching_timed_out: bool,
}

/// The state of the cognition layer: which behaviour runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "state", rename_all = "snake_case")]
pub enum CognitionState {
    /// Scanning for the ball; the initial state.
    BallSearching,
    /// A run of ball-chasing (one individual of its population, when it is learning).
    BallChasing,
    /// A run of position-reaching (one individual of its population, when it is learning).
    PositionReaching,
    /// Turning away from an obstacle; then the alternation continues with `then`.
    ObstacleAvoiding {
        /// The learned behaviour to run once the way is clear.
        then: LearnedBehaviour,
    },
}

impl CognitionState {
    /// The behaviour this state runs.
    #[must_use]
    pub fn behaviour(self) -> Behaviour {
        match self {
            CognitionState::BallSearching => Behaviour::BallSearching,
            CognitionState::BallChasing => Behaviour::BallChasing,
            CognitionState::PositionReaching => Behaviour::PositionReaching,
            CognitionState::ObstacleAvoiding { .. } => Behaviour::ObstacleAvoiding,
        }
    }

    /// The state an episode of `behaviour` starts in: ball-chasing first searches for the ball.
    #[must_use]
    pub fn episode_start(behaviour: LearnedBehaviour) -> CognitionState {
        match behaviour {
            LearnedBehaviour::BallChasing => CognitionState::BallSearching,
            LearnedBehaviour::PositionReaching => CognitionState::PositionReaching,
        }
    }

    /// The state that runs learned behaviour `behaviour`.
    #[must_use]
    pub fn running(behaviour: LearnedBehaviour) -> CognitionState {
        match behaviour {
            LearnedBehaviour::BallChasing => CognitionState::BallChasing,
            LearnedBehaviour::PositionReaching => CognitionState::PositionReaching,
        }
    }
}

/// The outcome of one step of the state machine.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Transition {
    /// The state for the next control period.
    pub next: CognitionState,
    /// Set when this step ended the current run of a learned behaviour, with the reason.
    pub run_ended: Option<RunEnd>,
}

/// One step of the cognition layer's state machine (Fig. 5, as PAPER-NOTES.md summarises it).
///
/// - ball-searching: p1 → ball-chasing (an obstacle while turning on the spot is left to the search heuristic);
/// - ball-chasing: p3 or p5 ends the run → position-reaching; p2 ends the run → obstacle-avoiding, then
///   position-reaching;
/// - position-reaching: p4 or p6 ends the run → ball-chasing if p1, else ball-searching; p2 ends the run →
///   obstacle-avoiding, then ball-chasing;
/// - obstacle-avoiding: stays while p2; then the other behaviour (ball-chasing only if p1, else ball-searching).
///
/// When a run ends by reaching (p3/p4) while p2 also holds, the run counts as reached and obstacle-avoiding runs
/// next.
///
/// # Examples
///
/// ```
/// use robot_client::{CognitionState, Predicates, RunEnd, transition};
///
/// let found = Predicates { ball_found: true, ..Predicates::default() };
/// assert_eq!(transition(CognitionState::BallSearching, found).next, CognitionState::BallChasing);
///
/// let near = Predicates { ball_found: true, ball_near: true, ..Predicates::default() };
/// let step = transition(CognitionState::BallChasing, near);
/// assert_eq!(step.next, CognitionState::PositionReaching);
/// assert_eq!(step.run_ended, Some(RunEnd::BallReached));
/// ```
#[must_use]
pub fn transition(state: CognitionState, p: Predicates) -> Transition {
    let stay = Transition {
        next: state,
        run_ended: None,
    };
    let chase_or_search = if p.ball_found {
        CognitionState::BallChasing
    } else {
        CognitionState::BallSearching
    };
    let ended = |reason: RunEnd, then: LearnedBehaviour, clear: CognitionState| Transition {
        next: if p.obstacle_found {
            CognitionState::ObstacleAvoiding { then }
        } else {
            clear
        },
        run_ended: Some(reason),
    };
    match state {
        CognitionState::BallSearching => {
            if p.ball_found {
                Transition {
                    next: CognitionState::BallChasing,
                    run_ended: None,
                }
            } else {
                stay
            }
        }
        CognitionState::BallChasing => {
            let then = LearnedBehaviour::PositionReaching;
            if p.ball_near {
                ended(RunEnd::BallReached, then, CognitionState::PositionReaching)
            } else if p.obstacle_found {
                ended(RunEnd::Obstacle, then, CognitionState::PositionReaching)
            } else if p.chasing_timed_out {
                ended(RunEnd::TimedOut, then, CognitionState::PositionReaching)
            } else {
                stay
            }
        }
        CognitionState::PositionReaching => {
            let then = LearnedBehaviour::BallChasing;
            if p.target_near {
                ended(RunEnd::TargetReached, then, chase_or_search)
            } else if p.obstacle_found {
                ended(RunEnd::Obstacle, then, chase_or_search)
            } else if p.reaching_timed_out {
                ended(RunEnd::TimedOut, then, chase_or_search)
            } else {
                stay
            }
        }
        CognitionState::ObstacleAvoiding { then } => {
            if p.obstacle_found {
                stay
            } else {
                let next = match then {
                    LearnedBehaviour::BallChasing => chase_or_search,
                    LearnedBehaviour::PositionReaching => CognitionState::PositionReaching,
                };
                Transition {
                    next,
                    run_ended: None,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const BS: CognitionState = CognitionState::BallSearching;
    const BC: CognitionState = CognitionState::BallChasing;
    const PR: CognitionState = CognitionState::PositionReaching;
    const OA_PR: CognitionState = CognitionState::ObstacleAvoiding {
        then: LearnedBehaviour::PositionReaching,
    };
    const OA_BC: CognitionState = CognitionState::ObstacleAvoiding {
        then: LearnedBehaviour::BallChasing,
    };

    /// Parses `"p1 p3"` into predicates.
    fn predicates(text: &str) -> Predicates {
        let mut p = Predicates::default();
        for word in text.split_whitespace() {
            match word {
                "p1" => p.ball_found = true,
                "p2" => p.obstacle_found = true,
                "p3" => p.ball_near = true,
                "p4" => p.target_near = true,
                "p5" => p.chasing_timed_out = true,
                "p6" => p.reaching_timed_out = true,
                other => panic!("unknown predicate {other}"),
            }
        }
        p
    }

    /// Every arrow of Fig. 5, and the self-loops: (from, predicates, to, run end).
    const TABLE: &[(CognitionState, &str, CognitionState, Option<RunEnd>)] = &[
        // Ball-searching.
        (BS, "", BS, None),
        (BS, "p2", BS, None),
        (BS, "p1", BC, None),
        (BS, "p1 p2", BC, None),
        // Ball-chasing.
        (BC, "", BC, None),
        (BC, "p1", BC, None),
        (BC, "p1 p3", PR, Some(RunEnd::BallReached)),
        (BC, "p5", PR, Some(RunEnd::TimedOut)),
        (BC, "p1 p5", PR, Some(RunEnd::TimedOut)),
        (BC, "p2", OA_PR, Some(RunEnd::Obstacle)),
        (BC, "p1 p2 p5", OA_PR, Some(RunEnd::Obstacle)),
        (BC, "p1 p2 p3", OA_PR, Some(RunEnd::BallReached)),
        (BC, "p1 p3 p5", PR, Some(RunEnd::BallReached)),
        // Predicates of the other behaviour do not end a ball-chasing run.
        (BC, "p1 p4 p6", BC, None),
        // Position-reaching.
        (PR, "", PR, None),
        (PR, "p1", PR, None),
        (PR, "p1 p4", BC, Some(RunEnd::TargetReached)),
        (PR, "p4", BS, Some(RunEnd::TargetReached)),
        (PR, "p1 p6", BC, Some(RunEnd::TimedOut)),
        (PR, "p6", BS, Some(RunEnd::TimedOut)),
        (PR, "p2", OA_BC, Some(RunEnd::Obstacle)),
        (PR, "p1 p2 p6", OA_BC, Some(RunEnd::Obstacle)),
        (PR, "p2 p4", OA_BC, Some(RunEnd::TargetReached)),
        (PR, "p1 p3 p5", PR, None),
        // Obstacle-avoiding.
        (OA_PR, "p2", OA_PR, None),
        (OA_PR, "p1 p2", OA_PR, None),
        (OA_PR, "", PR, None),
        (OA_PR, "p1", PR, None),
        (OA_BC, "p1 p2", OA_BC, None),
        (OA_BC, "p1", BC, None),
        (OA_BC, "", BS, None),
    ];

    #[test]
    fn every_arrow_of_the_state_machine() {
        for &(from, given, to, run_ended) in TABLE {
            let got = transition(from, predicates(given));
            assert_eq!(
                got,
                Transition {
                    next: to,
                    run_ended
                },
                "from {from:?} with [{given}]"
            );
        }
    }

    #[test]
    fn every_state_is_covered_by_the_table() {
        for state in [BS, BC, PR, OA_PR, OA_BC] {
            assert!(
                TABLE.iter().any(|row| row.0 == state && row.2 != state),
                "{state:?} has no way out"
            );
        }
    }
}
