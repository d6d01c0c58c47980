//! A learning paced for a person to watch: its simulated time held to a chosen number of simulated seconds per
//! wall-clock second (1 is the real dog's speed), by an observer that waits at the end of each control period.
//!
//! Pacing only waits, it changes nothing the learning computes: with the lockstep monitor a paced learning makes
//! the same evolution, byte for byte, as one run as fast as possible. The pace is fixed ([`Pacer::new`]) or read
//! from the learning's [`LearningControls`] at every control period ([`Pacer::controlled`]), where a viewer of the
//! live view may change it.

use std::time::{Duration, Instant};

use protocol::SessionFacts;

use crate::learning::{
    ControlPeriodRecord, LearningConfig, LearningControls, LearningObserver, Pace,
};

/// How far behind its pace a learning may fall (a slow machine, a long search step) before the pacer stops
/// trying to make the time up: it starts counting afresh rather than racing to catch up.
const MAX_LAG: Duration = Duration::from_secs(1);

/// The observer that paces a learning: put it first among the learning's observers, so that what comes after it
/// (the log, the live view) hears of each period when the period is due.
#[derive(Debug, Clone)]
pub struct Pacer {
    /// The pace counted from the anchor; `None`: as fast as possible.
    pace: Option<Pace>,
    /// Where the pace is read at every control period, if it may change.
    controls: Option<LearningControls>,
    /// The wall time and the simulated time the pace counts from.
    anchor: Option<(Instant, u64)>,
}

impl Pacer {
    /// A pacer at `pace`.
    #[must_use]
    pub fn new(pace: Pace) -> Pacer {
        Pacer {
            pace: Some(pace),
            controls: None,
            anchor: None,
        }
    }

    /// A pacer at the pace `controls` ask for, read at every control period: a new pace counts from the period
    /// it is first read at.
    #[must_use]
    pub fn controlled(controls: LearningControls) -> Pacer {
        Pacer {
            pace: controls.pace(),
            controls: Some(controls),
            anchor: None,
        }
    }

    /// How long to wait, at wall time `now`, for the period that ends at simulated time `time_ns` to be due.
    fn wait(&mut self, now: Instant, time_ns: u64) -> Option<Duration> {
        if let Some(controls) = &self.controls {
            let pace = controls.pace();
            if pace != self.pace {
                self.pace = pace;
                self.anchor = None;
            }
        }
        let pace = self.pace?;
        let (start, start_ns) = *self.anchor.get_or_insert((now, time_ns));
        let simulated = Duration::from_nanos(time_ns.saturating_sub(start_ns));
        let due = start + simulated.div_f64(pace.speed());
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

    /// The learning waits (paused): the wall time it waits is not the pace's, which counts afresh after it.
    fn on_hold(&mut self) {
        self.anchor = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learning::ControlChange;

    const MS: u64 = 1_000_000;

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

    #[test]
    fn a_controlled_pace_counts_afresh_from_the_period_it_changes_at() {
        let controls = LearningControls::new();
        let mut pacer = Pacer::controlled(controls.clone());
        let t0 = Instant::now();
        assert_eq!(pacer.wait(t0, 0), None, "as fast as possible");
        assert_eq!(pacer.wait(t0, 500 * MS), None);
        controls
            .change(ControlChange {
                pace: Some(Some(Pace::new(1.0).unwrap())),
                ..ControlChange::default()
            })
            .unwrap();
        assert_eq!(
            pacer.wait(t0, 600 * MS),
            None,
            "the new pace counts from here"
        );
        assert_eq!(pacer.wait(t0, 700 * MS), Some(Duration::from_millis(100)));
        controls
            .change(ControlChange {
                pace: Some(None),
                ..ControlChange::default()
            })
            .unwrap();
        assert_eq!(pacer.wait(t0, 800 * MS), None);
    }
}
