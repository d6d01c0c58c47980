//! A [`LearningObserver`] that hands everything to another observer on a thread of its own.
//!
//! Logging (encoding JSON, compressing chunks) costs about as much as simulating a control period; on its own
//! thread it runs while the robot waits for the monitor, instead of on the robot's control loop. The channel is
//! bounded, so a logger that falls behind slows the robot down rather than filling memory, and the observer sees
//! everything in the order it happened.

use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use ga::GenerationStats;
use monitor_server::protocol::SessionFacts;

use crate::{
    ControlPeriodRecord, DiscardedRun, LearnedBehaviour, LearningConfig, LearningObserver,
    LearningSummary, RunRecord, TimedEvent, TransitionRecord,
};

/// How many happenings may wait for the observer thread before the learning waits for it.
const CAPACITY: usize = 256;

/// One call of a [`LearningObserver`] method, with owned arguments.
enum Happening {
    Session(Box<(SessionFacts, LearningConfig)>),
    ControlPeriod(Box<ControlPeriodRecord>),
    Transition(TransitionRecord),
    Event(TimedEvent),
    Run(Box<RunRecord>),
    DiscardedRun(DiscardedRun),
    Generation(LearnedBehaviour, Box<GenerationStats>),
    Finish(Box<LearningSummary>),
}

/// Runs an observer on its own thread; every method call is forwarded to it, in order.
///
/// # Examples
///
/// ```
/// use robot_client::{LearningObserver, NoopObserver, ThreadedObserver};
///
/// let mut observer = ThreadedObserver::spawn(|| NoopObserver);
/// observer.on_transition(&robot_client::TransitionRecord {
///     time_ns: 0,
///     from: robot_client::CognitionState::BallSearching,
///     to: robot_client::CognitionState::BallChasing,
///     run_ended: None,
/// });
/// let _inner: NoopObserver = observer.join();
/// ```
#[derive(Debug)]
pub struct ThreadedObserver<O> {
    sender: Option<SyncSender<Happening>>,
    thread: Option<JoinHandle<O>>,
}

impl std::fmt::Debug for Happening {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter.write_str("Happening")
    }
}

impl<O: LearningObserver + Send + 'static> ThreadedObserver<O> {
    /// Builds the observer with `make` on a new thread and forwards every call to it there.
    ///
    /// # Panics
    ///
    /// If the operating system cannot start a thread.
    pub fn spawn(make: impl FnOnce() -> O + Send + 'static) -> Self {
        let (sender, receiver) = sync_channel(CAPACITY);
        let thread = std::thread::Builder::new()
            .name("learning-observer".into())
            .spawn(move || serve(make(), &receiver))
            .expect("a thread for the observer");
        ThreadedObserver {
            sender: Some(sender),
            thread: Some(thread),
        }
    }
}

impl<O> ThreadedObserver<O> {
    /// Waits until the observer has seen everything sent so far, and returns it.
    ///
    /// # Panics
    ///
    /// If the observer panicked on its thread (the panic is passed on).
    pub fn join(mut self) -> O {
        self.sender = None;
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(observer)) => observer,
            Some(Err(panic)) => std::panic::resume_unwind(panic),
            None => unreachable!("the thread is taken only here and in drop"),
        }
    }

    fn send(&mut self, happening: Happening) {
        // A closed channel means the observer thread panicked; `join` reports it.
        if let Some(sender) = &self.sender
            && sender.send(happening).is_err()
        {
            self.sender = None;
        }
    }
}

impl<O> Drop for ThreadedObserver<O> {
    fn drop(&mut self) {
        self.sender = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn serve<O: LearningObserver>(mut observer: O, receiver: &Receiver<Happening>) -> O {
    for happening in receiver {
        match happening {
            Happening::Session(session) => observer.on_session(&session.0, &session.1),
            Happening::ControlPeriod(record) => observer.on_control_period(&record),
            Happening::Transition(record) => observer.on_transition(&record),
            Happening::Event(event) => observer.on_event(&event),
            Happening::Run(record) => observer.on_run(&record),
            Happening::DiscardedRun(record) => observer.on_discarded_run(&record),
            Happening::Generation(behaviour, stats) => observer.on_generation(behaviour, &stats),
            Happening::Finish(summary) => observer.on_finish(&summary),
        }
    }
    observer
}

impl<O> LearningObserver for ThreadedObserver<O> {
    fn on_session(&mut self, facts: &SessionFacts, config: &LearningConfig) {
        self.send(Happening::Session(Box::new((
            facts.clone(),
            config.clone(),
        ))));
    }
    fn on_control_period(&mut self, record: &ControlPeriodRecord) {
        self.send(Happening::ControlPeriod(Box::new(record.clone())));
    }
    fn on_transition(&mut self, record: &TransitionRecord) {
        self.send(Happening::Transition(*record));
    }
    fn on_event(&mut self, event: &TimedEvent) {
        self.send(Happening::Event(event.clone()));
    }
    fn on_run(&mut self, record: &RunRecord) {
        self.send(Happening::Run(Box::new(record.clone())));
    }
    fn on_discarded_run(&mut self, record: &DiscardedRun) {
        self.send(Happening::DiscardedRun(record.clone()));
    }
    fn on_generation(&mut self, behaviour: LearnedBehaviour, stats: &GenerationStats) {
        self.send(Happening::Generation(behaviour, Box::new(stats.clone())));
    }
    fn on_finish(&mut self, summary: &LearningSummary) {
        self.send(Happening::Finish(Box::new(summary.clone())));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::CognitionState;

    /// Remembers the times of the transitions it saw, in order.
    #[derive(Default)]
    struct Recorder(Vec<u64>);

    impl LearningObserver for Recorder {
        fn on_transition(&mut self, record: &TransitionRecord) {
            self.0.push(record.time_ns);
        }
    }

    #[test]
    fn every_call_arrives_in_order() {
        let mut observer = ThreadedObserver::spawn(Recorder::default);
        for time_ns in 0..10_000 {
            observer.on_transition(&TransitionRecord {
                time_ns,
                from: CognitionState::BallSearching,
                to: CognitionState::BallChasing,
                run_ended: None,
            });
        }
        let recorder = observer.join();
        assert_eq!(recorder.0, (0..10_000).collect::<Vec<_>>());
    }
}
