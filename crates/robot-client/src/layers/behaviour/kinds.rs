//! The four behaviours of the behaviour layer (paper 4.1), and the two of them that are learned.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use super::LearnedSpec;

/// One of the four behaviours the cognition layer chooses among.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Behaviour {
    /// Scan the pitch for the ball (a hand-written heuristic).
    BallSearching,
    /// Walk to the ball (a learned FLC).
    BallChasing,
    /// Walk to a target point (a learned FLC).
    PositionReaching,
    /// Turn away from an edge or a goal (a hand-written heuristic).
    ObstacleAvoiding,
}

impl Behaviour {
    /// The snake_case name, as in files and logs.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Behaviour::BallSearching => "ball_searching",
            Behaviour::BallChasing => "ball_chasing",
            Behaviour::PositionReaching => "position_reaching",
            Behaviour::ObstacleAvoiding => "obstacle_avoiding",
        }
    }

    /// The learned behaviour this is, if it is one.
    #[must_use]
    pub fn learned(self) -> Option<LearnedBehaviour> {
        match self {
            Behaviour::BallChasing => Some(LearnedBehaviour::BallChasing),
            Behaviour::PositionReaching => Some(LearnedBehaviour::PositionReaching),
            Behaviour::BallSearching | Behaviour::ObstacleAvoiding => None,
        }
    }
}

impl fmt::Display for Behaviour {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One of the two behaviours whose FLC consequents the GA learns.
///
/// # Examples
///
/// ```
/// use robot_client::LearnedBehaviour;
///
/// let b: LearnedBehaviour = "ball-chasing".parse().unwrap();
/// assert_eq!(b, LearnedBehaviour::BallChasing);
/// assert_eq!(b.other(), LearnedBehaviour::PositionReaching);
/// assert_eq!(b.to_string(), "ball_chasing");
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LearnedBehaviour {
    /// Ball-chasing: inputs ball distance, ball angle and goal angle (27 rules).
    BallChasing,
    /// Position-reaching: inputs target distance and target angle (9 rules).
    PositionReaching,
}

impl LearnedBehaviour {
    /// Both learned behaviours, ball-chasing first.
    pub const ALL: [LearnedBehaviour; 2] = [
        LearnedBehaviour::BallChasing,
        LearnedBehaviour::PositionReaching,
    ];

    /// The snake_case name, as in files, directories and logs.
    #[must_use]
    pub fn name(self) -> &'static str {
        self.behaviour().name()
    }

    /// The behaviour layer's name for it.
    #[must_use]
    pub fn behaviour(self) -> Behaviour {
        match self {
            LearnedBehaviour::BallChasing => Behaviour::BallChasing,
            LearnedBehaviour::PositionReaching => Behaviour::PositionReaching,
        }
    }

    /// The other learned behaviour, the one the alternation turns to next.
    #[must_use]
    pub fn other(self) -> LearnedBehaviour {
        match self {
            LearnedBehaviour::BallChasing => LearnedBehaviour::PositionReaching,
            LearnedBehaviour::PositionReaching => LearnedBehaviour::BallChasing,
        }
    }

    /// The position in [`LearnedBehaviour::ALL`].
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// Everything this behaviour is: its inputs, feature states, end predicate and the goal of its fitness.
    ///
    /// This is the registration of a learned behaviour: each one's spec lives in a file of its own.
    #[must_use]
    pub fn spec(self) -> &'static LearnedSpec {
        match self {
            LearnedBehaviour::BallChasing => &super::ball_chasing::SPEC,
            LearnedBehaviour::PositionReaching => &super::position_reaching::SPEC,
        }
    }
}

impl fmt::Display for LearnedBehaviour {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LearnedBehaviour {
    type Err = String;

    /// Parses `ball_chasing`/`ball-chasing` or `position_reaching`/`position-reaching`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.replace('-', "_").as_str() {
            "ball_chasing" => Ok(LearnedBehaviour::BallChasing),
            "position_reaching" => Ok(LearnedBehaviour::PositionReaching),
            _ => Err(format!(
                "`{s}` is not a learned behaviour (expected ball-chasing or position-reaching)"
            )),
        }
    }
}

/// Why a run of a learned behaviour ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RunEnd {
    /// p3: the ball is near enough.
    BallReached,
    /// p4: the target is near enough.
    TargetReached,
    /// p5 or p6: the run used up its maximum time.
    TimedOut,
    /// p2: an obstacle cut the run short; it is scored at that moment.
    Obstacle,
}

impl RunEnd {
    /// The snake_case name, as in files and logs.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            RunEnd::BallReached => "ball_reached",
            RunEnd::TargetReached => "target_reached",
            RunEnd::TimedOut => "timed_out",
            RunEnd::Obstacle => "obstacle",
        }
    }

    /// Whether the run reached its goal: the ball, or the target.
    #[must_use]
    pub fn reached_goal(self) -> bool {
        matches!(self, RunEnd::BallReached | RunEnd::TargetReached)
    }
}
