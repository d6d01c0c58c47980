//! A learning paced for a person to watch: its simulated time held to a chosen number of simulated seconds per
//! wall-clock second (1 is the real dog's speed), by an observer that waits at the end of each control period.
//!
//! Pacing only waits, it changes nothing the learning computes: with the lockstep monitor a paced learning makes
//! the same evolution, byte for byte, as one run as fast as possible.

use std::fmt;
use std::str::FromStr;
use std::time::{Duration, Instant};

use protocol::SessionFacts;

use crate::learning::{ControlPeriodRecord, LearningConfig, LearningObserver};

/// How fast a paced learning runs: simulated seconds per wall-clock second, finite, above 0 and at most
/// [`Pace::MAX`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pace(f64);

impl Pace {
    /// The fastest pace: beyond it, a learning runs as fast as the machine goes anyway.
    pub const MAX: f64 = 10_000.0;

    /// A pace of `speed` simulated seconds per wall second.
    ///
    /// # Errors
    ///
    /// A sentence saying why, for a speed that is not a finite number in (0, [`Pace::MAX`]].
    pub fn new(speed: f64) -> Result<Pace, String> {
        if speed.is_finite() && speed > 0.0 && speed <= Pace::MAX {
            Ok(Pace(speed))
        } else {
            Err(format!(
                "a pace is simulated seconds per wall second, above 0 and at most {}: {speed} is not",
                Pace::MAX
            ))
        }
    }

    /// Simulated seconds per wall second.
    #[must_use]
    pub fn speed(self) -> f64 {
        self.0
    }
}

impl FromStr for Pace {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let speed = text
            .trim()
            .parse::<f64>()
            .map_err(|_| format!("`{text}` is not a number"))?;
        Pace::new(speed)
    }
}

impl fmt::Display for Pace {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}× real time", self.0)
    }
}

/// How far behind its pace a learning may fall (a slow machine, a long search step) before the pacer stops
/// trying to make the time up: it starts counting afresh rather than racing to catch up.
const MAX_LAG: Duration = Duration::from_secs(1);

/// The observer that paces a learning: put it first among the learning's observers, so that what comes after it
/// (the log, the live view) hears of each period when the period is due.
#[derive(Debug, Clone)]
pub struct Pacer {
    pace: Pace,
    /// The wall time and the simulated time the pace counts from.
    anchor: Option<(Instant, u64)>,
}

impl Pacer {
    /// A pacer at `pace`.
    #[must_use]
    pub fn new(pace: Pace) -> Pacer {
        Pacer { pace, anchor: None }
    }

    /// How long to wait, at wall time `now`, for the period that ends at simulated time `time_ns` to be due.
    fn wait(&mut self, now: Instant, time_ns: u64) -> Option<Duration> {
        let (start, start_ns) = *self.anchor.get_or_insert((now, time_ns));
        let simulated = Duration::from_nanos(time_ns.saturating_sub(start_ns));
        let due = start + simulated.div_f64(self.pace.speed());
        match due.checked_duration_since(now) {
            Some(wait) if !wait.is_zero() => Some(wait),
            _ => {
                if now.duration_since(due) > MAX_LAG {
                    self.anchor = Some((now, time_ns));
                }
                None
            }
        }
    }
}

impl LearningObserver for Pacer {
    /// A session (re)opened: its world's clock may have started again, so the pace counts afresh.
    fn on_session(&mut self, _facts: &SessionFacts, _config: &LearningConfig) {
        self.anchor = None;
    }

    fn on_control_period(&mut self, record: &ControlPeriodRecord) {
        if let Some(wait) = self.wait(Instant::now(), record.time_ns) {
            std::thread::sleep(wait);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MS: u64 = 1_000_000;

    #[test]
    fn a_pace_is_a_finite_positive_speed() {
        assert_eq!("1".parse::<Pace>().unwrap().speed(), 1.0);
        assert_eq!(" 0.5 ".parse::<Pace>().unwrap().speed(), 0.5);
        for bad in ["0", "-1", "nan", "inf", "1e9", "fast"] {
            assert!(bad.parse::<Pace>().is_err(), "{bad}");
        }
    }

    #[test]
    fn each_period_waits_until_its_simulated_time_is_due() {
        let mut pacer = Pacer::new(Pace::new(2.0).unwrap());
        let t0 = Instant::now();
        assert_eq!(
            pacer.wait(t0, 1_000 * MS),
            None,
            "the first period sets the clock"
        );
        // 100 ms of the robot's time at twice real time is due 50 ms later.
        assert_eq!(pacer.wait(t0, 1_100 * MS), Some(Duration::from_millis(50)));
        assert_eq!(
            pacer.wait(t0 + Duration::from_millis(30), 1_100 * MS),
            Some(Duration::from_millis(20))
        );
        assert_eq!(pacer.wait(t0 + Duration::from_millis(60), 1_100 * MS), None);
    }

    #[test]
    fn a_learning_far_behind_its_pace_is_not_raced_forward() {
        let mut pacer = Pacer::new(Pace::new(1.0).unwrap());
        let t0 = Instant::now();
        pacer.wait(t0, 0);
        // 5 s late for a period due at 0.1 s: the pace counts afresh from here.
        let late = t0 + Duration::from_secs(5);
        assert_eq!(pacer.wait(late, 100 * MS), None);
        assert_eq!(pacer.wait(late, 200 * MS), Some(Duration::from_millis(100)));
    }
}
