//! What can be asked of a running learning from outside it, and what it says back: pause at the end of a control
//! period and resume, run at a [`Pace`], and confirm a checkpoint at the end of the run in progress
//! ([`LearningControls`]). The binary hands the same controls to the learning and to the live view, whose viewers
//! set them (`robot-live`'s parameters); this crate takes no request itself, as it handles no signal.
//!
//! None of it changes what the learning computes: a pause and a pace only wait, and the checkpoint asked for is
//! the one every run's end writes anyway, confirmed once the observers (the log) have written everything up to it
//! and made it durable. With the lockstep monitor a learning paused, paced and checkpointed on request makes the
//! same evolution, byte for byte, as one left alone.

use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use super::StopFlag;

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

/// While paused, how often the learning keeps its connections alive (a `ping` on each, so that the monitor's
/// idle timeout, 120 s by default, never closes them): a pause of any length then resumes the same learning.
pub const KEEP_ALIVE: Duration = Duration::from_secs(1);

/// While paused, how soon a stop (SIGINT, SIGTERM) is seen at the latest.
const STOP_POLL: Duration = Duration::from_millis(100);

/// Where a learning is, as its controls say.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    /// Not at its first control period yet.
    Starting,
    /// Running.
    Running,
    /// Waiting at the end of a control period until it is resumed.
    Paused,
    /// Asked to stop (a signal): it ends at the checkpoint of its run in progress, and pauses no more.
    Stopping,
    /// Done: every generation run.
    Finished,
    /// Ended before its last generation (stopped, or an error).
    Stopped,
}

impl Phase {
    /// The phase's name: `starting`, `running`, `paused`, `stopping`, `finished` or `stopped`.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Phase::Starting => "starting",
            Phase::Running => "running",
            Phase::Paused => "paused",
            Phase::Stopping => "stopping",
            Phase::Finished => "finished",
            Phase::Stopped => "stopped",
        }
    }

    /// Whether the learning is over.
    #[must_use]
    pub fn is_over(self) -> bool {
        matches!(self, Phase::Finished | Phase::Stopped)
    }
}

/// What the controls hold at one moment ([`LearningControls::snapshot`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControlsSnapshot {
    /// A pause is asked for (the learning waits at the end of a control period while it is).
    pub paused: bool,
    /// The pace asked for; `None`: as fast as possible.
    pub pace: Option<Pace>,
    /// A checkpoint is asked for and not taken yet.
    pub checkpoint_asked: bool,
    /// Where the learning is.
    pub phase: Phase,
    /// The runs the learning has scored (in this process and before, when resumed).
    pub runs_scored: u64,
    /// The simulated time of the last control period the learning finished, in nanoseconds.
    pub time_ns: u64,
    /// How many checkpoints asked for have been taken.
    pub checkpoints_taken: u64,
    /// The scored runs the last checkpoint taken on request holds (0 before any).
    pub checkpoint_runs: u64,
}

/// A change asked of a learning: each field that is `Some` is set, all at once.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ControlChange {
    /// Pause (`true`) or resume (`false`).
    pub paused: Option<bool>,
    /// The pace: `Some(None)` runs as fast as possible.
    pub pace: Option<Option<Pace>>,
    /// Ask for a checkpoint at the end of the run in progress (`true`), or take back the request (`false`).
    pub checkpoint: Option<bool>,
}

/// The controls of one learning, shared (cheap clones) by whoever asks (a live view's viewers) and the learning.
///
/// - **Pause.** While [`ControlsSnapshot::paused`], the learning waits at the end of its next control period
///   (keeping its connections alive), and goes on when resumed. A checkpoint asked for is taken first: a pause
///   asked for with it waits for it, so the learning then waits right after that checkpoint, its run directory
///   still. A stop ([`StopFlag`]) ends a pause: the learning runs to its run's checkpoint and stops there.
/// - **Pace.** Read at every control period by the [`Pacer`](crate::app::Pacer): a change takes effect at the
///   next one.
/// - **Checkpoint.** At the end of the run in progress, once its checkpoint is written, the learning's observers
///   are asked to write everything up to it and make it durable (the log on disk then holds every run the
///   checkpoint holds); then the request is marked taken, with the runs the checkpoint holds.
///
/// # Examples
///
/// ```
/// use robot_client::learning::{ControlChange, LearningControls, Pace, Phase};
///
/// let controls = LearningControls::new();
/// let before = controls.revision();
/// controls
///     .change(ControlChange { pace: Some(Some(Pace::new(2.0).unwrap())), ..ControlChange::default() })
///     .unwrap();
/// assert_ne!(controls.revision(), before, "a change is a new revision");
/// assert_eq!(controls.pace().map(Pace::speed), Some(2.0));
/// assert_eq!(controls.snapshot().phase, Phase::Starting);
/// ```
#[derive(Debug, Clone, Default)]
pub struct LearningControls {
    shared: Arc<Shared>,
}

#[derive(Debug, Default)]
struct Shared {
    asked: Mutex<Asked>,
    /// Notified at every change, for a learning that waits.
    changed: Condvar,
    /// Moves on at every change of anything in a snapshot but the time.
    revision: AtomicU64,
    /// Whether the learning must look at the controls at the end of a period: a pause or a checkpoint is asked
    /// for. Read without the lock, at every control period.
    attention: AtomicBool,
    /// The pace's speed as `f64` bits; 0 for none. Read without the lock by the pacer, at every control period.
    pace_bits: AtomicU64,
    time_ns: AtomicU64,
    runs_scored: AtomicU64,
    /// The learning has told its first period.
    started: AtomicBool,
    /// The learning has told it is stopping.
    stopping: AtomicBool,
}

/// What is asked and where the learning is, under the lock.
#[derive(Debug)]
struct Asked {
    paused: bool,
    pace: Option<Pace>,
    checkpoint: bool,
    phase: Phase,
    checkpoints_taken: u64,
    checkpoint_runs: u64,
}

impl Default for Asked {
    fn default() -> Self {
        Asked {
            paused: false,
            pace: None,
            checkpoint: false,
            phase: Phase::Starting,
            checkpoints_taken: 0,
            checkpoint_runs: 0,
        }
    }
}

impl LearningControls {
    /// Controls asking nothing: no pause, no pace, no checkpoint.
    #[must_use]
    pub fn new() -> LearningControls {
        LearningControls::default()
    }

    fn asked(&self) -> MutexGuard<'_, Asked> {
        // Every change under the lock is one assignment after checks, so a panic cannot leave it half made.
        self.shared
            .asked
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
    }

    /// Publishes a change made under the lock: the fast-path copies, the revision, the waiting learning.
    fn changed(&self, asked: &Asked) {
        let shared = &*self.shared;
        shared
            .attention
            .store(asked.paused || asked.checkpoint, Ordering::SeqCst);
        shared.pace_bits.store(
            asked.pace.map_or(0, |pace| pace.speed().to_bits()),
            Ordering::SeqCst,
        );
        shared.revision.fetch_add(1, Ordering::SeqCst);
        shared.changed.notify_all();
    }

    /// What the controls hold now.
    #[must_use]
    pub fn snapshot(&self) -> ControlsSnapshot {
        let asked = self.asked();
        ControlsSnapshot {
            paused: asked.paused,
            pace: asked.pace,
            checkpoint_asked: asked.checkpoint,
            phase: asked.phase,
            runs_scored: self.shared.runs_scored.load(Ordering::SeqCst),
            time_ns: self.shared.time_ns.load(Ordering::SeqCst),
            checkpoints_taken: asked.checkpoints_taken,
            checkpoint_runs: asked.checkpoint_runs,
        }
    }

    /// A number that moves on whenever anything in a [`snapshot`](Self::snapshot) but the time changes, so that
    /// a watcher compares numbers rather than snapshots.
    #[must_use]
    pub fn revision(&self) -> u64 {
        self.shared.revision.load(Ordering::SeqCst)
    }

    /// The pace asked for now (`None`: as fast as possible); cheap, for every control period.
    #[must_use]
    pub fn pace(&self) -> Option<Pace> {
        match self.shared.pace_bits.load(Ordering::SeqCst) {
            0 => None,
            bits => Some(Pace(f64::from_bits(bits))),
        }
    }

    /// Asks for `change`, all of it or nothing.
    ///
    /// # Errors
    ///
    /// A sentence saying why nothing changed: the learning is over, or it is stopping and cannot pause.
    pub fn change(&self, change: ControlChange) -> Result<(), String> {
        let mut asked = self.asked();
        if asked.phase.is_over() {
            return Err(format!(
                "the learning is {}: nothing more can be asked of it",
                asked.phase.name()
            ));
        }
        if asked.phase == Phase::Stopping && change.paused == Some(true) {
            return Err(
                "the learning is stopping (a signal asked it to): it ends at the checkpoint of its run in \
                 progress and pauses no more"
                    .into(),
            );
        }
        let before = (asked.paused, asked.pace, asked.checkpoint);
        if let Some(paused) = change.paused {
            asked.paused = paused;
        }
        if let Some(pace) = change.pace {
            asked.pace = pace;
        }
        if let Some(checkpoint) = change.checkpoint {
            asked.checkpoint = checkpoint;
        }
        if (asked.paused, asked.pace, asked.checkpoint) != before {
            self.changed(&asked);
        }
        Ok(())
    }

    /// The learning tells where it is at the end of a control period: its time, its runs scored, and whether a
    /// stop is asked for (which lifts a pause).
    pub(crate) fn reached(&self, time_ns: u64, runs_scored: u64, stopping: bool) {
        let shared = &*self.shared;
        shared.time_ns.store(time_ns, Ordering::SeqCst);
        let runs_moved = shared.runs_scored.swap(runs_scored, Ordering::SeqCst) != runs_scored;
        let starting = !shared.started.swap(true, Ordering::SeqCst);
        let newly_stopping = stopping && !shared.stopping.swap(true, Ordering::SeqCst);
        if !(runs_moved || starting || newly_stopping) {
            return;
        }
        let mut asked = self.asked();
        if asked.phase == Phase::Starting {
            asked.phase = Phase::Running;
        }
        if newly_stopping && !asked.phase.is_over() {
            asked.phase = Phase::Stopping;
            asked.paused = false;
        }
        self.changed(&asked);
    }

    /// Whether the learning is to pause at the end of this period: a pause is asked for, and no checkpoint
    /// (which is taken first). Cheap when neither is asked for.
    pub(crate) fn pause_due(&self) -> bool {
        if !self.shared.attention.load(Ordering::SeqCst) {
            return false;
        }
        let asked = self.asked();
        asked.paused && !asked.checkpoint
    }

    /// Whether a checkpoint is asked for.
    pub(crate) fn checkpoint_asked(&self) -> bool {
        self.shared.attention.load(Ordering::SeqCst) && self.asked().checkpoint
    }

    /// The checkpoint asked for is taken (written and made durable), holding `runs_scored` runs.
    pub(crate) fn checkpoint_taken(&self, runs_scored: u64) {
        let mut asked = self.asked();
        asked.checkpoint = false;
        asked.checkpoints_taken += 1;
        asked.checkpoint_runs = runs_scored;
        self.changed(&asked);
    }

    /// Waits while a pause is asked for, calling `keep_alive` every [`KEEP_ALIVE`] meanwhile; returns when
    /// resumed, or when `stop` is requested (which lifts the pause).
    pub(crate) fn wait_while_paused(&self, stop: &StopFlag, mut keep_alive: impl FnMut()) {
        let mut asked = self.asked();
        if !asked.paused || stop.is_requested() {
            return;
        }
        asked.phase = Phase::Paused;
        self.changed(&asked);
        let mut next_keep_alive = Instant::now() + KEEP_ALIVE;
        while asked.paused && !stop.is_requested() {
            let now = Instant::now();
            if now >= next_keep_alive {
                drop(asked);
                keep_alive();
                next_keep_alive = Instant::now() + KEEP_ALIVE;
                asked = self.asked();
                continue;
            }
            let wait = (next_keep_alive - now).min(STOP_POLL);
            asked = self
                .shared
                .changed
                .wait_timeout(asked, wait)
                .unwrap_or_else(PoisonError::into_inner)
                .0;
        }
        if stop.is_requested() {
            self.shared.stopping.store(true, Ordering::SeqCst);
            asked.phase = Phase::Stopping;
            asked.paused = false;
        } else {
            asked.phase = Phase::Running;
        }
        self.changed(&asked);
    }

    /// The learning is over (`finished`: all its generations run); a checkpoint still asked for was taken by its
    /// end, which writes everything.
    pub(crate) fn end(&self, finished: bool) {
        let mut asked = self.asked();
        asked.phase = if finished {
            Phase::Finished
        } else {
            Phase::Stopped
        };
        asked.paused = false;
        if asked.checkpoint {
            asked.checkpoint = false;
            asked.checkpoints_taken += 1;
            asked.checkpoint_runs = self.shared.runs_scored.load(Ordering::SeqCst);
        }
        self.changed(&asked);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pace_is_a_finite_positive_speed() {
        assert_eq!("1".parse::<Pace>().unwrap().speed(), 1.0);
        assert_eq!(" 0.5 ".parse::<Pace>().unwrap().speed(), 0.5);
        for bad in ["0", "-1", "nan", "inf", "1e9", "fast"] {
            assert!(bad.parse::<Pace>().is_err(), "{bad}");
        }
    }

    fn pause(paused: bool) -> ControlChange {
        ControlChange {
            paused: Some(paused),
            ..ControlChange::default()
        }
    }

    #[test]
    fn a_pause_waits_for_a_checkpoint_asked_with_it() {
        let controls = LearningControls::new();
        assert!(!controls.pause_due());
        controls
            .change(ControlChange {
                paused: Some(true),
                checkpoint: Some(true),
                ..ControlChange::default()
            })
            .unwrap();
        assert!(controls.checkpoint_asked());
        assert!(!controls.pause_due(), "the checkpoint first");
        controls.checkpoint_taken(3);
        assert!(controls.pause_due());
        let snapshot = controls.snapshot();
        assert_eq!(
            (snapshot.checkpoints_taken, snapshot.checkpoint_runs),
            (1, 3)
        );
        assert!(!snapshot.checkpoint_asked);
    }

    #[test]
    fn a_paused_learning_waits_until_resumed_and_keeps_alive_meanwhile() {
        let controls = LearningControls::new();
        controls.reached(100, 0, false);
        controls.change(pause(true)).unwrap();
        let waiting = controls.clone();
        let learning = std::thread::spawn(move || {
            let mut kept_alive = 0;
            waiting.wait_while_paused(&StopFlag::default(), || kept_alive += 1);
            kept_alive
        });
        // The learning says it waits before it does: resume only once it is paused.
        while controls.snapshot().phase != Phase::Paused {
            std::thread::yield_now();
        }
        controls.change(pause(false)).unwrap();
        learning.join().unwrap();
        assert_eq!(controls.snapshot().phase, Phase::Running);
    }

    #[test]
    fn a_stop_lifts_a_pause_and_no_pause_is_taken_after_it() {
        let controls = LearningControls::new();
        controls.change(pause(true)).unwrap();
        let stop = StopFlag::default();
        let waiting = controls.clone();
        let stopping = stop.clone();
        let learning = std::thread::spawn(move || waiting.wait_while_paused(&stopping, || {}));
        while controls.snapshot().phase != Phase::Paused {
            std::thread::yield_now();
        }
        // As the binary's signal thread does: the flag only, no notification.
        stop.request();
        learning.join().unwrap();
        controls.reached(0, 0, true);
        let snapshot = controls.snapshot();
        assert_eq!(snapshot.phase, Phase::Stopping);
        assert!(!snapshot.paused, "a stop lifts the pause");
        let refused = controls.change(pause(true)).unwrap_err();
        assert!(refused.contains("stopping"), "{refused}");
    }

    #[test]
    fn an_ended_learning_takes_no_request_and_its_end_takes_a_checkpoint_asked_for() {
        let controls = LearningControls::new();
        controls
            .change(ControlChange {
                checkpoint: Some(true),
                ..ControlChange::default()
            })
            .unwrap();
        controls.reached(5, 7, false);
        let revision = controls.revision();
        controls.end(true);
        assert_ne!(controls.revision(), revision);
        let snapshot = controls.snapshot();
        assert_eq!(snapshot.phase, Phase::Finished);
        assert_eq!(
            (
                snapshot.checkpoint_asked,
                snapshot.checkpoints_taken,
                snapshot.checkpoint_runs
            ),
            (false, 1, 7)
        );
        let revision = controls.revision();
        assert!(
            controls
                .change(pause(true))
                .unwrap_err()
                .contains("finished")
        );
        assert_eq!(controls.revision(), revision, "a refusal changes nothing");
    }

    #[test]
    fn the_time_moves_no_revision_and_the_runs_do() {
        let controls = LearningControls::new();
        controls.reached(1, 0, false);
        let revision = controls.revision();
        controls.reached(2, 0, false);
        assert_eq!(controls.revision(), revision);
        assert_eq!(controls.snapshot().time_ns, 2);
        controls.reached(3, 1, false);
        assert_ne!(controls.revision(), revision);
    }
}
