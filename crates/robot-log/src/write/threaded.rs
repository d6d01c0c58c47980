//! A [`LearningObserver`] that hands everything to another observer on a thread of its own.
//!
//! Logging (encoding JSON, compressing chunks) costs about half as much as simulating a control period; on its own
//! thread, on the machine's other core, it runs alongside the robot's control loop instead of on it. What the
//! learning reports is gathered into batches, so the observer's thread is woken once per batch, not once per
//! control period (on a virtual machine a wake-up across cores costs several microseconds). The channel is
//! bounded, so an observer that falls behind slows the robot down rather than filling memory, and the observer sees
//! everything in the order it happened. A batch the observer is done with comes back to be emptied and reused
//! where it was filled: what the learning's thread allocates, it frees (freeing another thread's allocations
//! makes the two threads contend for the allocator's locks).

use std::sync::mpsc::{Receiver, SyncSender, TryRecvError, sync_channel};
use std::thread::JoinHandle;

use ga::GenerationStats;
use protocol::SessionFacts;

use crate::truth::{BATCH_STEPS, GroundTruth, HandedTruth, TruthRead};
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{
    ControlPeriodRecord, DiscardedRun, LearningConfig, LearningControls, LearningObserver,
    LearningSummary, RefitRecord, RunRecord, TransitionRecord,
};
use robot_client::link::TimedEvent;

/// The most happenings a batch holds.
const MAX_BATCH: usize = 2 * BATCH_STEPS as usize;

/// How many batches may wait for the observer's thread before the learning waits for it: the observer is at most
/// about a thousand control periods behind (100 s of simulated time, a few runs), which also bounds how many
/// ground-truth pushes wait for it on a monitor connection.
const CAPACITY: usize = 4;

/// One call of a [`LearningObserver`] method, with owned arguments.
enum Happening {
    /// A session (re)opened, with the channel the observer's thread acknowledges it on.
    Session(Box<(SessionFacts, LearningConfig)>, SyncSender<()>),
    /// A control period, with its ground truth when it is read on the learning's thread.
    ControlPeriod(ControlPeriodRecord, Option<TruthRead>),
    Transition(TransitionRecord),
    Event(TimedEvent),
    Run(Box<RunRecord>),
    DiscardedRun(DiscardedRun),
    Generation(LearnedBehaviour, Box<GenerationStats>),
    Refit(Box<RefitRecord>),
    Finish(Box<LearningSummary>),
    /// The learning waits (paused), with the channel the observer's thread says it has seen everything on.
    Hold(SyncSender<()>),
    /// A checkpoint asked for was written, with its runs and the channel the observer's thread says it has made
    /// everything durable on.
    CheckpointAsked(u64, SyncSender<()>),
}

impl std::fmt::Debug for Happening {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter.write_str("Happening")
    }
}

/// Runs an observer on its own thread; every method call is forwarded to it, in order.
///
/// # Examples
///
/// ```
/// use robot_client::{LearningObserver, NoopObserver};
/// use robot_log::write::ThreadedObserver;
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
pub struct ThreadedObserver<O> {
    sender: Option<SyncSender<Vec<Happening>>>,
    /// The batches the observer is done with, to be emptied here.
    returned: Receiver<Vec<Happening>>,
    /// The happenings not sent yet.
    batch: Vec<Happening>,
    /// Read on this thread for every control period and handed over with it, when the observer's truth must be.
    truth: Option<Box<dyn GroundTruth>>,
    thread: Option<JoinHandle<O>>,
    /// A batch is sent after every control period whose step is a multiple of this.
    batch_steps: u64,
    /// While these controls ask for a pace, a batch is sent after every control period.
    paced_by: Option<LearningControls>,
}

impl<O> std::fmt::Debug for ThreadedObserver<O> {
    fn fmt(&self, formatter: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        formatter
            .debug_struct("ThreadedObserver")
            .field("open", &self.sender.is_some())
            .field("waiting", &self.batch.len())
            .field("truth", &self.truth.is_some())
            .finish()
    }
}

impl<O: LearningObserver + Send + 'static> ThreadedObserver<O> {
    /// Builds the observer with `make` on a new thread and forwards every call to it there.
    ///
    /// # Panics
    ///
    /// If the operating system cannot start a thread.
    pub fn spawn(make: impl FnOnce() -> O + Send + 'static) -> Self {
        Self::start(None, make)
    }

    /// As [`spawn`](Self::spawn), for an observer whose ground truth can only be read on this thread (an
    /// in-process world): `truth` is read here for every control period, and handed over through `handed`, the
    /// truth source the observer was built with, just before the period reaches it.
    ///
    /// # Panics
    ///
    /// If the operating system cannot start a thread.
    pub fn spawn_with_truth(
        truth: impl GroundTruth + 'static,
        handed: HandedTruth,
        make: impl FnOnce() -> O + Send + 'static,
    ) -> Self {
        Self::start(Some((Box::new(truth), handed)), make)
    }

    fn start(
        truth: Option<(Box<dyn GroundTruth>, HandedTruth)>,
        make: impl FnOnce() -> O + Send + 'static,
    ) -> Self {
        let (sender, receiver) = sync_channel(CAPACITY);
        let (give_back, returned) = sync_channel(CAPACITY + 1);
        let (truth, handed) = truth.unzip();
        let thread = std::thread::Builder::new()
            .name("learning-observer".into())
            .spawn(move || serve(make(), handed.as_ref(), &receiver, &give_back))
            .expect("a thread for the observer");
        ThreadedObserver {
            sender: Some(sender),
            returned,
            batch: Vec::with_capacity(MAX_BATCH),
            truth,
            thread: Some(thread),
            batch_steps: BATCH_STEPS,
            paced_by: None,
        }
    }

    /// Hands every control period over as it happens rather than in batches of 256 periods: for a learning
    /// paced for a person to watch live, whose viewer would otherwise see it in bursts.
    #[must_use]
    pub fn every_period(mut self) -> Self {
        self.batch_steps = 1;
        self
    }

    /// Hands every control period over as it happens while `controls` ask for a pace (a viewer of the live
    /// view may set one at any time), in batches otherwise.
    #[must_use]
    pub fn every_period_while_paced(mut self, controls: LearningControls) -> Self {
        self.paced_by = Some(controls);
        self
    }
}

impl<O> ThreadedObserver<O> {
    /// Waits until the observer has seen everything sent so far, and returns it.
    ///
    /// # Panics
    ///
    /// If the observer panicked on its thread (the panic is passed on).
    pub fn join(mut self) -> O {
        self.send_batch();
        self.sender = None;
        match self.thread.take().map(JoinHandle::join) {
            Some(Ok(observer)) => observer,
            Some(Err(panic)) => std::panic::resume_unwind(panic),
            None => unreachable!("the thread is taken only here and in drop"),
        }
    }

    /// Adds a happening to the batch; sends the batch when it is full or when `now` (a step that is a multiple
    /// of [`BATCH_STEPS`], the end of a run, a generation, a session or the learning).
    fn send(&mut self, happening: Happening, now: bool) {
        self.batch.push(happening);
        if now || self.batch.len() >= MAX_BATCH {
            self.send_batch();
        }
    }

    fn send_batch(&mut self) {
        if self.batch.is_empty() {
            return;
        }
        let next = match self.returned.try_recv() {
            Ok(mut batch) => {
                batch.clear();
                batch
            }
            Err(TryRecvError::Empty | TryRecvError::Disconnected) => Vec::with_capacity(MAX_BATCH),
        };
        let batch = std::mem::replace(&mut self.batch, next);
        // A closed channel means the observer thread panicked; `join` reports it.
        if let Some(sender) = &self.sender
            && sender.send(batch).is_err()
        {
            self.sender = None;
        }
    }
}

impl<O> Drop for ThreadedObserver<O> {
    fn drop(&mut self) {
        self.send_batch();
        self.sender = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn serve<O: LearningObserver>(
    mut observer: O,
    handed: Option<&HandedTruth>,
    receiver: &Receiver<Vec<Happening>>,
    give_back: &SyncSender<Vec<Happening>>,
) -> O {
    for mut batch in receiver {
        for happening in &mut batch {
            match happening {
                Happening::Session(session, seen) => {
                    observer.on_session(&session.0, &session.1);
                    let _ = seen.send(());
                }
                Happening::ControlPeriod(record, truth) => {
                    if let Some(handed) = handed {
                        handed.hand(match truth {
                            // A copy: the original goes back with the batch, to be freed where it was made.
                            Some(Ok(frame)) => Ok(frame.clone()),
                            // Once at most: a failing source is dropped.
                            Some(Err(_)) => truth.take().unwrap_or(Ok(None)),
                            None => Ok(None),
                        });
                    }
                    observer.on_control_period(record);
                }
                Happening::Transition(record) => observer.on_transition(record),
                Happening::Event(event) => observer.on_event(event),
                Happening::Run(record) => observer.on_run(record),
                Happening::DiscardedRun(record) => observer.on_discarded_run(record),
                Happening::Generation(behaviour, stats) => {
                    observer.on_generation(*behaviour, stats);
                }
                Happening::Refit(record) => observer.on_refit(record),
                Happening::Finish(summary) => observer.on_finish(summary),
                Happening::Hold(seen) => {
                    observer.on_hold();
                    let _ = seen.send(());
                }
                Happening::CheckpointAsked(runs_scored, durable) => {
                    observer.on_checkpoint_asked(*runs_scored);
                    let _ = durable.send(());
                }
            }
        }
        // If the learning's thread has enough batches to reuse, this one is freed here after all.
        let _ = give_back.try_send(batch);
    }
    observer
}

impl<O> LearningObserver for ThreadedObserver<O> {
    /// Waits until the observer has seen the session: a log then reopens its ground truth's connection before
    /// the robot walks in a restarted monitor's world, so the new world's truth is complete from its first step.
    fn on_session(&mut self, facts: &SessionFacts, config: &LearningConfig) {
        let session = Box::new((facts.clone(), config.clone()));
        let (seen, wait) = sync_channel(1);
        self.send(Happening::Session(session, seen), true);
        // An error means the observer's thread is gone (it panicked); `join` reports that.
        let _ = wait.recv();
    }
    fn on_control_period(&mut self, record: &ControlPeriodRecord) {
        let truth = self.truth.as_mut().map(|truth| truth.truth_at(record.step));
        let happening = Happening::ControlPeriod(record.clone(), truth);
        let now = record.step.is_multiple_of(self.batch_steps)
            || self
                .paced_by
                .as_ref()
                .is_some_and(|controls| controls.pace().is_some());
        self.send(happening, now);
    }
    fn on_transition(&mut self, record: &TransitionRecord) {
        self.send(Happening::Transition(*record), false);
    }
    fn on_event(&mut self, event: &TimedEvent) {
        self.send(Happening::Event(event.clone()), false);
    }
    fn on_run(&mut self, record: &RunRecord) {
        self.send(Happening::Run(Box::new(record.clone())), true);
    }
    fn on_discarded_run(&mut self, record: &DiscardedRun) {
        self.send(Happening::DiscardedRun(record.clone()), true);
    }
    fn on_generation(&mut self, behaviour: LearnedBehaviour, stats: &GenerationStats) {
        let stats = Box::new(stats.clone());
        self.send(Happening::Generation(behaviour, stats), true);
    }
    fn on_refit(&mut self, record: &RefitRecord) {
        self.send(Happening::Refit(Box::new(record.clone())), true);
    }
    fn on_finish(&mut self, summary: &LearningSummary) {
        self.send(Happening::Finish(Box::new(summary.clone())), true);
    }
    /// Hands on everything so far and waits until the observer's thread has seen it (a log has then published
    /// the learning's last period to the live view): viewers see the learning where it waits.
    fn on_hold(&mut self) {
        let (seen, wait) = sync_channel(1);
        self.send(Happening::Hold(seen), true);
        // An error means the observer's thread is gone (it panicked); `join` reports that.
        let _ = wait.recv();
    }
    /// Hands on everything so far and waits until the observer's thread has made it durable.
    fn on_checkpoint_asked(&mut self, runs_scored: u64) {
        let (durable, wait) = sync_channel(1);
        self.send(Happening::CheckpointAsked(runs_scored, durable), true);
        let _ = wait.recv();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::truth::{LocalGroundTruth, TruthFrame};
    use robot_client::layers::CognitionState;
    use robot_client::link::LocalLink;
    use sim::{World, WorldConfig};

    /// Remembers the times of the transitions it saw, in order.
    #[derive(Default)]
    struct Recorder(Vec<u64>);

    impl LearningObserver for Recorder {
        fn on_transition(&mut self, record: &TransitionRecord) {
            self.0.push(record.time_ns);
        }
    }

    fn transition(time_ns: u64) -> TransitionRecord {
        TransitionRecord {
            time_ns,
            from: CognitionState::BallSearching,
            to: CognitionState::BallChasing,
            run_ended: None,
        }
    }

    #[test]
    fn every_call_arrives_in_order() {
        let mut observer = ThreadedObserver::spawn(Recorder::default);
        // Not a multiple of the batch: the last, partial batch arrives too.
        for time_ns in 0..10_001 {
            observer.on_transition(&transition(time_ns));
        }
        let recorder = observer.join();
        assert_eq!(recorder.0, (0..10_001).collect::<Vec<_>>());
    }

    /// Remembers the step of every control period and of the truth it was handed with it.
    struct TruthRecorder {
        truth: HandedTruth,
        seen: Vec<(u64, Option<u64>)>,
    }

    impl LearningObserver for TruthRecorder {
        fn on_control_period(&mut self, record: &ControlPeriodRecord) {
            let frame: Option<TruthFrame> = self.truth.truth_at(record.step).unwrap();
            self.seen.push((record.step, frame.map(|frame| frame.step)));
        }
    }

    #[test]
    fn the_truth_read_here_reaches_the_observer_with_its_period() {
        let mut link = LocalLink::new(World::new(WorldConfig::default(), 2).unwrap(), false);
        let handed = HandedTruth::new();
        let recorder = TruthRecorder {
            truth: handed.clone(),
            seen: Vec::new(),
        };
        let mut observer = ThreadedObserver::spawn_with_truth(
            LocalGroundTruth::new(link.clone()),
            handed,
            move || recorder,
        );
        for _ in 0..100 {
            let sensed =
                robot_client::link::Body::walk(&mut link, sim::WalkingCommand::LeftTurn).unwrap();
            observer.on_control_period(&ControlPeriodRecord {
                step: sensed.step,
                time_ns: sensed.time_ns,
                behaviour: robot_client::Behaviour::BallSearching,
                inputs: Vec::new(),
                command: sim::WalkingCommand::LeftTurn,
                readings: sensed.readings,
                monitor_pose: None,
            });
        }
        let recorder = observer.join();
        let expected: Vec<_> = (1..=100).map(|step| (step, Some(step))).collect();
        assert_eq!(recorder.seen, expected);
    }
}
