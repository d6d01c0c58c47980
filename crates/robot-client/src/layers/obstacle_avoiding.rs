//! Obstacle-avoiding, a hand-written heuristic of the behaviour layer: "back off and turn away from an edge or a
//! goal". Backing off is impossible with the six walking commands, so it turns on the spot until the infrared
//! is clear and the body is not bumped, then walks a few periods forward.

use serde::{Deserialize, Serialize};
use sim::{OnboardReadings, WalkingCommand};

/// The settings of the obstacle-avoiding heuristic.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AvoidConfig {
    /// The infrared range the way ahead must be clear to, in mm (default 500, beyond the 200 mm of p2).
    pub clearance_mm: f64,
    /// Periods turned on the spot at least, before checking the way (default 5: about 30°).
    pub min_turn_periods: u32,
    /// Periods walked forward once the way is clear (default 5).
    pub forward_periods: u32,
    /// Periods after which the avoidance gives up and reports the way clear, so that a robot stuck in a corner
    /// does not avoid forever (default 100).
    pub max_periods: u32,
}

impl Default for AvoidConfig {
    fn default() -> Self {
        AvoidConfig {
            clearance_mm: 500.0,
            min_turn_periods: 5,
            forward_periods: 5,
            max_periods: 100,
        }
    }
}

/// The obstacle-avoiding heuristic's state during one avoidance.
///
/// # Examples
///
/// ```
/// use robot_client::layers::{AvoidConfig, ObstacleAvoiding};
/// use sim::{OnboardReadings, WalkingCommand};
///
/// let config = AvoidConfig { min_turn_periods: 1, forward_periods: 1, ..AvoidConfig::default() };
/// let mut avoid = ObstacleAvoiding::new(config);
/// avoid.start(false);
/// let wall = OnboardReadings { ball: None, goal_bearing: 0.0, infrared_range: Some(150.0), bumped: true };
/// assert_eq!(avoid.command(&wall), WalkingCommand::RightTurn);
/// let open = OnboardReadings { infrared_range: None, bumped: false, ..wall };
/// assert_eq!(avoid.command(&open), WalkingCommand::MoveForward);
/// assert!(avoid.is_clear());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObstacleAvoiding {
    config: AvoidConfig,
    turn_left: bool,
    periods: u32,
    forward_left: u32,
    clear: bool,
}

impl ObstacleAvoiding {
    /// A heuristic with nothing to avoid yet (clear until [`ObstacleAvoiding::start`]).
    #[must_use]
    pub fn new(config: AvoidConfig) -> ObstacleAvoiding {
        ObstacleAvoiding {
            config,
            turn_left: true,
            periods: 0,
            forward_left: 0,
            clear: true,
        }
    }

    /// Starts an avoidance, turning left or right.
    pub fn start(&mut self, turn_left: bool) {
        self.turn_left = turn_left;
        self.periods = 0;
        self.forward_left = self.config.forward_periods;
        self.clear = false;
    }

    /// Whether the avoidance is over: the way was clear and the forward periods were walked (or it gave up).
    #[must_use]
    pub fn is_clear(&self) -> bool {
        self.clear
    }

    /// The walking command for the next period, given the latest onboard readings.
    pub fn command(&mut self, readings: &OnboardReadings) -> WalkingCommand {
        let turn = if self.turn_left {
            WalkingCommand::LeftTurn
        } else {
            WalkingCommand::RightTurn
        };
        self.periods += 1;
        if self.periods > self.config.max_periods {
            self.clear = true;
            return WalkingCommand::Stop;
        }
        let blocked = readings.bumped
            || readings
                .infrared_range
                .is_some_and(|range| range < self.config.clearance_mm);
        if blocked || self.periods <= self.config.min_turn_periods {
            self.forward_left = self.config.forward_periods;
            return turn;
        }
        if self.forward_left > 1 {
            self.forward_left -= 1;
        } else {
            self.forward_left = 0;
            self.clear = true;
        }
        WalkingCommand::MoveForward
    }
}

/// p2 from the onboard sensors: the infrared range below `range_mm`, or bumped.
#[must_use]
pub fn obstacle_found(readings: &OnboardReadings, range_mm: f64) -> bool {
    readings.bumped
        || readings
            .infrared_range
            .is_some_and(|range| range < range_mm)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn readings(infrared: Option<f64>, bumped: bool) -> OnboardReadings {
        OnboardReadings {
            ball: None,
            goal_bearing: 0.0,
            infrared_range: infrared,
            bumped,
        }
    }

    #[test]
    fn turns_until_clear_then_walks_forward_then_is_done() {
        let config = AvoidConfig {
            clearance_mm: 500.0,
            min_turn_periods: 2,
            forward_periods: 2,
            max_periods: 100,
        };
        let mut avoid = ObstacleAvoiding::new(config);
        avoid.start(true);
        use WalkingCommand::{LeftTurn as T, MoveForward as F};
        let script = [
            (readings(None, false), T, false),        // the minimum turn
            (readings(None, false), T, false),        // the minimum turn
            (readings(Some(150.0), true), T, false),  // still blocked
            (readings(Some(450.0), false), T, false), // within the clearance
            (readings(Some(800.0), false), F, false), // clear: forward
            (readings(None, false), F, true),         // the last forward period
        ];
        for (i, (seen, expected, clear)) in script.into_iter().enumerate() {
            assert_eq!(avoid.command(&seen), expected, "period {i}");
            assert_eq!(avoid.is_clear(), clear, "period {i}");
        }
    }

    #[test]
    fn an_obstacle_during_the_forward_walk_turns_again() {
        let config = AvoidConfig {
            clearance_mm: 500.0,
            min_turn_periods: 0,
            forward_periods: 3,
            max_periods: 100,
        };
        let mut avoid = ObstacleAvoiding::new(config);
        avoid.start(false);
        assert_eq!(
            avoid.command(&readings(None, false)),
            WalkingCommand::MoveForward
        );
        assert_eq!(
            avoid.command(&readings(None, true)),
            WalkingCommand::RightTurn
        );
        assert_eq!(
            avoid.command(&readings(None, false)),
            WalkingCommand::MoveForward
        );
        assert_eq!(
            avoid.command(&readings(None, false)),
            WalkingCommand::MoveForward
        );
        assert!(
            !avoid.is_clear(),
            "the forward walk restarted after the bump"
        );
        assert_eq!(
            avoid.command(&readings(None, false)),
            WalkingCommand::MoveForward
        );
        assert!(avoid.is_clear());
    }

    #[test]
    fn gives_up_when_stuck() {
        let config = AvoidConfig {
            max_periods: 3,
            ..AvoidConfig::default()
        };
        let mut avoid = ObstacleAvoiding::new(config);
        avoid.start(true);
        for _ in 0..3 {
            assert_eq!(
                avoid.command(&readings(Some(100.0), true)),
                WalkingCommand::LeftTurn
            );
            assert!(!avoid.is_clear());
        }
        assert_eq!(
            avoid.command(&readings(Some(100.0), true)),
            WalkingCommand::Stop
        );
        assert!(avoid.is_clear());
    }
}
