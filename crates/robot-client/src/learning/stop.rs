//! A request to stop a learning at its next safe point, made by whoever runs the learning (the binary, on a signal)
//! and read by the learner: this crate handles no process signal itself.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// A shared flag that asks a learning to stop at its next safe point: right after the checkpoint of a run's end,
/// where the state on disk is the state in memory and a resume continues with no run lost or doubled.
///
/// Clones share one flag: the learning reads it, whoever runs the learning (a thread that waits for signals, in
/// the binary) asks with [`StopFlag::request`].
///
/// # Examples
///
/// ```
/// use robot_client::learning::StopFlag;
///
/// let stop = StopFlag::default();
/// let learner_side = stop.clone();
/// assert!(!learner_side.is_requested());
/// stop.request();
/// assert!(learner_side.is_requested());
/// ```
#[derive(Debug, Clone, Default)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// Asks the learning to stop at its next safe point.
    pub fn request(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether a stop was asked for.
    #[must_use]
    pub fn is_requested(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::layers::behaviour::LearnedBehaviour;
    use crate::learning::{
        ControlPeriodRecord, Learner, LearningConfig, LearningObserver, LearningState,
        NoopObserver, Schedule,
    };
    use crate::link::LocalLink;

    /// Asks for the stop at its `at`-th control period, mid-run or mid-search.
    struct StopAt {
        at: u64,
        seen: u64,
        stop: StopFlag,
    }

    impl LearningObserver for StopAt {
        fn on_control_period(&mut self, _record: &ControlPeriodRecord) {
            self.seen += 1;
            if self.seen == self.at {
                self.stop.request();
            }
        }
    }

    fn config() -> LearningConfig {
        LearningConfig {
            seed: 4,
            generations: 2,
            ga: ga::GaConfig {
                population_size: 3,
                ..ga::GaConfig::default()
            },
            schedule: Schedule::Alone {
                behaviour: LearnedBehaviour::BallChasing,
            },
            max_run_time_s: 3.0,
            ..LearningConfig::default()
        }
    }

    fn link() -> LocalLink {
        LocalLink::new(
            sim::World::new(sim::WorldConfig::default(), 4).unwrap(),
            false,
        )
    }

    /// The learned state as JSON: both engines, the counters, the cognition state, the time budget.
    fn json(state: &LearningState) -> String {
        serde_json::to_string(state).unwrap()
    }

    /// A stop asked mid-learning takes effect at the next run's checkpoint: the learning ends unfinished with the
    /// state it checkpointed, and continuing from that state over the same world ends exactly as the learning
    /// that was never stopped, whenever the stop was asked.
    #[test]
    fn a_stop_waits_for_the_next_checkpoint_and_the_rest_ends_as_if_never_stopped() {
        let whole_link = link();
        let mut whole = Learner::new(
            config(),
            None,
            whole_link.clone(),
            whole_link,
            NoopObserver,
            None,
        )
        .unwrap();
        let whole_summary = whole.run().unwrap();
        assert!(whole_summary.finished);
        for at in [1, 60, 150, 260] {
            let stop = StopFlag::default();
            let observer = StopAt {
                at,
                seen: 0,
                stop: stop.clone(),
            };
            let world = link();
            let mut first =
                Learner::new(config(), None, world.clone(), world.clone(), observer, None)
                    .unwrap()
                    .stop_when(stop.clone());
            let stopped = first.run().unwrap();
            assert!(stop.is_requested(), "stop {at}: asked");
            assert!(!stopped.finished, "stop {at}: stopped before the end");
            assert!(
                stopped.runs_scored < whole_summary.runs_scored,
                "stop {at}: {} runs",
                stopped.runs_scored
            );
            let state = first.state().clone();
            let mut rest = Learner::new(
                config(),
                Some(state),
                world.clone(),
                world,
                NoopObserver,
                None,
            )
            .unwrap();
            let rest_summary = rest.run().unwrap();
            assert_eq!(rest_summary, whole_summary, "stop {at}");
            assert_eq!(json(rest.state()), json(whole.state()), "stop {at}");
        }
    }

    /// A stop asked before the learning begins ends it at its first checkpoint, with no run scored.
    #[test]
    fn a_stop_asked_before_the_start_runs_nothing() {
        let stop = StopFlag::default();
        stop.request();
        let world = link();
        let mut learner = Learner::new(config(), None, world.clone(), world, NoopObserver, None)
            .unwrap()
            .stop_when(stop);
        let summary = learner.run().unwrap();
        assert!(!summary.finished);
        assert_eq!(summary.runs_scored, 0);
    }
}
