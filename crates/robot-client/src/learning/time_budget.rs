//! Where a learning's simulated time went: by the behaviour that ran each control period, how much of it was inside
//! scored runs, and how long the searches for the ball took. On the real robot this is walking time, so it is what
//! a learning costs.

use serde::{Deserialize, Serialize};

use crate::layers::behaviour::Behaviour;

/// The simulated time of a learning's control periods, in nanoseconds, counted as they are run (so that it adds up
/// over a resume, whatever the world's clock says).
///
/// # Examples
///
/// ```
/// use robot_client::{Behaviour, TimeBudget};
///
/// let mut time = TimeBudget::default();
/// time.add_period(Behaviour::BallSearching, 100_000_000);
/// time.add_period(Behaviour::BallSearching, 100_000_000);
/// time.end_search();
/// time.add_period(Behaviour::BallChasing, 100_000_000);
/// time.add_scored_run(100_000_000);
/// assert_eq!(time.searches, 1);
/// assert_eq!(time.longest_search_ns, 200_000_000);
/// assert!((time.scored_share() - 1.0 / 3.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct TimeBudget {
    /// Time spent ball-searching.
    pub ball_searching_ns: u64,
    /// Time spent ball-chasing (scored runs, stand-in runs and runs run again).
    pub ball_chasing_ns: u64,
    /// Time spent position-reaching (likewise).
    pub position_reaching_ns: u64,
    /// Time spent obstacle-avoiding.
    pub obstacle_avoiding_ns: u64,
    /// Time inside scored runs, from each run's start to its end.
    pub scored_runs_ns: u64,
    /// Searches that ended (by finding the ball).
    pub searches: u64,
    /// The longest search that ended.
    pub longest_search_ns: u64,
    /// The search in progress so far.
    pub current_search_ns: u64,
    /// Time of the calibrated learning's calibration walk (each walking command in turn, before the first run).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub calibration_walk_ns: u64,
}

fn is_zero(value: &u64) -> bool {
    *value == 0
}

impl TimeBudget {
    /// Counts one control period of `behaviour` lasting `period_ns`.
    pub fn add_period(&mut self, behaviour: Behaviour, period_ns: u64) {
        let slot = match behaviour {
            Behaviour::BallSearching => {
                self.current_search_ns += period_ns;
                &mut self.ball_searching_ns
            }
            Behaviour::BallChasing => &mut self.ball_chasing_ns,
            Behaviour::PositionReaching => &mut self.position_reaching_ns,
            Behaviour::ObstacleAvoiding => &mut self.obstacle_avoiding_ns,
        };
        *slot += period_ns;
    }

    /// Ends the search in progress, if one is (a search that lasted no period is not counted).
    pub fn end_search(&mut self) {
        if self.current_search_ns > 0 {
            self.searches += 1;
            self.longest_search_ns = self.longest_search_ns.max(self.current_search_ns);
            self.current_search_ns = 0;
        }
    }

    /// Counts a scored run that lasted `duration_ns`.
    pub fn add_scored_run(&mut self, duration_ns: u64) {
        self.scored_runs_ns += duration_ns;
    }

    /// All the control periods' time.
    #[must_use]
    pub fn total_ns(&self) -> u64 {
        self.ball_searching_ns
            + self.ball_chasing_ns
            + self.position_reaching_ns
            + self.obstacle_avoiding_ns
            + self.calibration_walk_ns
    }

    /// The share of the time inside scored runs, in [0, 1] (0 before the first period).
    #[must_use]
    pub fn scored_share(&self) -> f64 {
        share(self.scored_runs_ns, self.total_ns())
    }

    /// The share of the time spent ball-searching, in [0, 1].
    #[must_use]
    pub fn searching_share(&self) -> f64 {
        share(self.ball_searching_ns, self.total_ns())
    }

    /// The longest search that ended, in seconds.
    #[must_use]
    pub fn longest_search_s(&self) -> f64 {
        self.longest_search_ns as f64 * 1e-9
    }
}

fn share(part: u64, total: u64) -> f64 {
    if total == 0 {
        0.0
    } else {
        part as f64 / total as f64
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn searches_are_timed_one_by_one() {
        let mut time = TimeBudget::default();
        time.end_search();
        assert_eq!(time.searches, 0, "no search ran");
        for periods in [3, 7, 2] {
            for _ in 0..periods {
                time.add_period(Behaviour::BallSearching, 10);
            }
            time.add_period(Behaviour::ObstacleAvoiding, 10);
            time.end_search();
        }
        assert_eq!(time.searches, 3);
        assert_eq!(time.longest_search_ns, 70);
        assert_eq!(time.ball_searching_ns, 120);
        assert_eq!(time.total_ns(), 150);
        assert!((time.searching_share() - 0.8).abs() < 1e-12);
        assert_eq!(time.scored_share(), 0.0);
    }
}
