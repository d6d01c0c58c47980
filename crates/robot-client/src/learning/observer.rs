//! The seam through which the learning loop reports what happens (for progress display and for logging, e.g. to
//! MCAP), so that the control code never mentions either.

use ga::GenerationStats;
use protocol::SessionFacts;

use super::{
    ControlPeriodRecord, DiscardedRun, LearningConfig, LearningSummary, RefitRecord, RunRecord,
    TransitionRecord,
};
use crate::layers::behaviour::LearnedBehaviour;
use crate::link::TimedEvent;

/// Receives what the learning loop does, as it does it; every method does nothing by default.
pub trait LearningObserver {
    /// The session opened (or reopened after a reconnection or a resume).
    fn on_session(&mut self, _facts: &SessionFacts, _config: &LearningConfig) {}
    /// A control period ended.
    fn on_control_period(&mut self, _record: &ControlPeriodRecord) {}
    /// The cognition layer changed state.
    fn on_transition(&mut self, _record: &TransitionRecord) {}
    /// Something happened in the world (e.g. the referee returned the ball).
    fn on_event(&mut self, _event: &TimedEvent) {}
    /// A run of a learned behaviour was scored.
    fn on_run(&mut self, _record: &RunRecord) {}
    /// A run was discarded and will be run again.
    fn on_discarded_run(&mut self, _record: &DiscardedRun) {}
    /// A generation of a learned behaviour closed.
    fn on_generation(&mut self, _behaviour: LearnedBehaviour, _stats: &GenerationStats) {}
    /// The calibrated learning fitted its model again and learned a behaviour in it.
    fn on_refit(&mut self, _record: &RefitRecord) {}
    /// The learning finished or stopped; the summary says which.
    fn on_finish(&mut self, _summary: &LearningSummary) {}
    /// The learning waits, paused from outside ([`LearningControls`](super::LearningControls)): told when it
    /// starts to wait, then every [`KEEP_ALIVE`](super::KEEP_ALIVE) while it waits. Hand on what was told so far
    /// (an observer on a thread of its own returns once its thread has seen it), and keep any connection of your
    /// own alive. Nothing written may depend on it.
    fn on_hold(&mut self) {}
    /// A checkpoint asked for from outside ([`LearningControls`](super::LearningControls)) was just written, at the
    /// end of a run, holding `runs_scored` runs: make everything written so far durable (the log on disk then
    /// holds every run the checkpoint holds), and return only once it is. Nothing written may depend on it.
    fn on_checkpoint_asked(&mut self, _runs_scored: u64) {}
}

/// An observer that ignores everything.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoopObserver;

impl LearningObserver for NoopObserver {}

/// An observer that may be absent: told everything when present.
impl<O: LearningObserver> LearningObserver for Option<O> {
    fn on_session(&mut self, facts: &SessionFacts, config: &LearningConfig) {
        if let Some(observer) = self {
            observer.on_session(facts, config);
        }
    }
    fn on_control_period(&mut self, record: &ControlPeriodRecord) {
        if let Some(observer) = self {
            observer.on_control_period(record);
        }
    }
    fn on_transition(&mut self, record: &TransitionRecord) {
        if let Some(observer) = self {
            observer.on_transition(record);
        }
    }
    fn on_event(&mut self, event: &TimedEvent) {
        if let Some(observer) = self {
            observer.on_event(event);
        }
    }
    fn on_run(&mut self, record: &RunRecord) {
        if let Some(observer) = self {
            observer.on_run(record);
        }
    }
    fn on_discarded_run(&mut self, record: &DiscardedRun) {
        if let Some(observer) = self {
            observer.on_discarded_run(record);
        }
    }
    fn on_generation(&mut self, behaviour: LearnedBehaviour, stats: &GenerationStats) {
        if let Some(observer) = self {
            observer.on_generation(behaviour, stats);
        }
    }
    fn on_refit(&mut self, record: &RefitRecord) {
        if let Some(observer) = self {
            observer.on_refit(record);
        }
    }
    fn on_finish(&mut self, summary: &LearningSummary) {
        if let Some(observer) = self {
            observer.on_finish(summary);
        }
    }
    fn on_hold(&mut self) {
        if let Some(observer) = self {
            observer.on_hold();
        }
    }
    fn on_checkpoint_asked(&mut self, runs_scored: u64) {
        if let Some(observer) = self {
            observer.on_checkpoint_asked(runs_scored);
        }
    }
}

/// Two observers, told everything in order: the first, then the second.
impl<A: LearningObserver, B: LearningObserver> LearningObserver for (A, B) {
    fn on_session(&mut self, facts: &SessionFacts, config: &LearningConfig) {
        self.0.on_session(facts, config);
        self.1.on_session(facts, config);
    }
    fn on_control_period(&mut self, record: &ControlPeriodRecord) {
        self.0.on_control_period(record);
        self.1.on_control_period(record);
    }
    fn on_transition(&mut self, record: &TransitionRecord) {
        self.0.on_transition(record);
        self.1.on_transition(record);
    }
    fn on_event(&mut self, event: &TimedEvent) {
        self.0.on_event(event);
        self.1.on_event(event);
    }
    fn on_run(&mut self, record: &RunRecord) {
        self.0.on_run(record);
        self.1.on_run(record);
    }
    fn on_discarded_run(&mut self, record: &DiscardedRun) {
        self.0.on_discarded_run(record);
        self.1.on_discarded_run(record);
    }
    fn on_generation(&mut self, behaviour: LearnedBehaviour, stats: &GenerationStats) {
        self.0.on_generation(behaviour, stats);
        self.1.on_generation(behaviour, stats);
    }
    fn on_refit(&mut self, record: &RefitRecord) {
        self.0.on_refit(record);
        self.1.on_refit(record);
    }
    fn on_finish(&mut self, summary: &LearningSummary) {
        self.0.on_finish(summary);
        self.1.on_finish(summary);
    }
    fn on_hold(&mut self) {
        self.0.on_hold();
        self.1.on_hold();
    }
    fn on_checkpoint_asked(&mut self, runs_scored: u64) {
        self.0.on_checkpoint_asked(runs_scored);
        self.1.on_checkpoint_asked(runs_scored);
    }
}
