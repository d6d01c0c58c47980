//! Ball-searching, a hand-written heuristic of the behaviour layer: turn on the spot towards the side the ball
//! was last seen, and now and then walk on so that a ball out of the camera's range comes into view.

use serde::{Deserialize, Serialize};
use sim::{OnboardReadings, WalkingCommand};

/// How long each phase of the search lasts, in control periods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct SearchConfig {
    /// Periods of turning on the spot before walking on (default 70: a little over a full turn at 60°/s).
    pub turn_periods: u32,
    /// Periods of walking forward before turning again (default 15).
    pub walk_periods: u32,
}

impl Default for SearchConfig {
    fn default() -> Self {
        SearchConfig {
            turn_periods: 70,
            walk_periods: 15,
        }
    }
}

/// The ball-searching heuristic and its memory of where the ball was last seen.
///
/// # Examples
///
/// ```
/// use robot_client::layers::{BallSearching, SearchConfig};
/// use sim::{BallSighting, OnboardReadings, WalkingCommand};
///
/// let mut search = BallSearching::new(SearchConfig::default());
/// let seen_right = OnboardReadings {
///     ball: Some(BallSighting { distance: 800.0, bearing: -1.0 }),
///     goal_bearing: 0.0,
///     infrared_range: None,
///     bumped: false,
/// };
/// search.observe(&seen_right);
/// let lost = OnboardReadings { ball: None, ..seen_right };
/// assert_eq!(search.command(&lost, false), WalkingCommand::RightTurn);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct BallSearching {
    config: SearchConfig,
    /// Whether the ball was last seen on the left (or never seen: left by default).
    last_seen_left: bool,
    /// Whether the search is in its walking phase.
    walking: bool,
    /// Periods spent in the current phase.
    periods: u32,
}

impl BallSearching {
    /// A search that has never seen the ball (it turns left first).
    #[must_use]
    pub fn new(config: SearchConfig) -> BallSearching {
        BallSearching {
            config,
            last_seen_left: true,
            walking: false,
            periods: 0,
        }
    }

    /// Remembers the side of the ball if it is seen; called every period, whatever behaviour runs.
    pub fn observe(&mut self, readings: &OnboardReadings) {
        if let Some(ball) = readings.ball {
            self.last_seen_left = ball.bearing >= 0.0;
        }
    }

    /// Whether the ball was last seen on the left (true when never seen).
    #[must_use]
    pub fn last_seen_left(&self) -> bool {
        self.last_seen_left
    }

    /// Starts a new search at the turning phase.
    pub fn restart(&mut self) {
        self.walking = false;
        self.periods = 0;
    }

    /// The walking command for the next period; `obstacle` (p2) turns instead of walking into it.
    pub fn command(&mut self, _readings: &OnboardReadings, obstacle: bool) -> WalkingCommand {
        let turn = if self.last_seen_left {
            WalkingCommand::LeftTurn
        } else {
            WalkingCommand::RightTurn
        };
        self.periods += 1;
        let limit = if self.walking {
            self.config.walk_periods
        } else {
            self.config.turn_periods
        };
        if self.periods > limit {
            self.walking = !self.walking;
            self.periods = 1;
        }
        if self.walking && !obstacle {
            WalkingCommand::MoveForward
        } else {
            turn
        }
    }
}

#[cfg(test)]
mod tests {
    use sim::BallSighting;

    use super::*;

    fn readings(ball_bearing: Option<f64>) -> OnboardReadings {
        OnboardReadings {
            ball: ball_bearing.map(|bearing| BallSighting {
                distance: 1000.0,
                bearing,
            }),
            goal_bearing: 0.0,
            infrared_range: None,
            bumped: false,
        }
    }

    #[test]
    fn turns_towards_the_side_the_ball_was_last_seen() {
        let mut search = BallSearching::new(SearchConfig::default());
        assert_eq!(
            search.command(&readings(None), false),
            WalkingCommand::LeftTurn,
            "left when never seen"
        );
        search.observe(&readings(Some(-0.3)));
        search.observe(&readings(None));
        assert_eq!(
            search.command(&readings(None), false),
            WalkingCommand::RightTurn
        );
        search.observe(&readings(Some(0.2)));
        assert_eq!(
            search.command(&readings(None), false),
            WalkingCommand::LeftTurn
        );
    }

    #[test]
    fn walks_on_after_a_full_turn_but_not_into_an_obstacle() {
        let config = SearchConfig {
            turn_periods: 3,
            walk_periods: 2,
        };
        let mut search = BallSearching::new(config);
        let commands: Vec<_> = (0..7)
            .map(|_| search.command(&readings(None), false))
            .collect();
        use WalkingCommand::{LeftTurn as T, MoveForward as F};
        assert_eq!(commands, [T, T, T, F, F, T, T]);
        let mut search = BallSearching::new(config);
        for _ in 0..3 {
            search.command(&readings(None), false);
        }
        assert_eq!(
            search.command(&readings(None), true),
            T,
            "an obstacle ahead: turn instead"
        );
    }
}
