//! A whole learning as the binary runs it ([`learn`], [`learn_logged`]): the run directory, the checkpoint to
//! resume from, the link to the world, and the log beside the learner's own observer.

use std::path::{Path, PathBuf};

use super::{InModel, Pacer};
use crate::error::ClientError;
use crate::learning::{
    Checkpoint, Learner, LearningConfig, LearningControls, LearningObserver, LearningState,
    LearningSummary, NoopObserver, RunDirectory, StopFlag,
};
use crate::link::{Body, Monitor, TruthSource, WorldLink, with_links_and_truth};

/// What [`learn`] needs.
#[derive(Debug, Clone)]
pub struct LearnOptions {
    /// The learning's settings (ignored when resuming: the checkpoint's are used).
    pub config: LearningConfig,
    /// How the robot reaches the world.
    pub link: WorldLink,
    /// The output directory; `None` makes a fresh `runs/seed-<seed>`. It must be new or empty (a lock file
    /// aside) unless `force`.
    pub out: Option<PathBuf>,
    /// Start over in a used `out`: remove the files of the learning there first (refused if it holds files no
    /// learning wrote).
    pub force: bool,
    /// A run directory whose checkpoint to continue from (it is also the output directory).
    pub resume: Option<PathBuf>,
    /// Stop after this many scored runs of this process, right after their checkpoint.
    pub stop_after_runs: Option<u64>,
    /// Stop at the next safe point once this is requested (the binary requests it on SIGINT and SIGTERM): right
    /// after the checkpoint of a run's end, with the summary, the histories and the log written as at any end,
    /// and the directory unlocked. `--resume` then continues with the next run.
    pub stop: StopFlag,
    /// What may be asked of the learning while it runs (the binary hands the same controls to the live view):
    /// its pace (a [`Pacer`] reading them goes first among the observers), a pause, a checkpoint confirmed. `None`
    /// runs it as fast as possible, asking nothing.
    pub controls: Option<LearningControls>,
}

/// What [`learn`] ended with.
#[derive(Debug, Clone)]
pub struct LearnOutcome {
    /// The summary.
    pub summary: LearningSummary,
    /// The learning's settings (a resumed learning's are its checkpoint's).
    pub config: LearningConfig,
    /// Where the controllers, the checkpoint and the summary are.
    pub directory: PathBuf,
    /// The log written, if the learning was logged ([`learn_logged`]).
    pub log: Option<PathBuf>,
    /// The resumed learning had already done all its generations: nothing was run and nothing written (the
    /// summary is the one it ended with).
    pub already_finished: bool,
}

/// Runs a learning (or continues one) without a log and writes its results into the run directory.
///
/// # Errors
///
/// A bad setting, an unreadable checkpoint, an embedded server that cannot start, a monitor that cannot be
/// reached (or reached again), one that refuses a needed request (placement for the episodic schedule), or an
/// output file that cannot be written.
pub fn learn(
    options: LearnOptions,
    observer: impl LearningObserver,
) -> Result<LearnOutcome, ClientError> {
    learn_with(options, observer, None::<&NoLog>)
}

/// As [`learn`], and writes the learning's log ([`LOG_FILE`](crate::LOG_FILE) in the run directory, or the next
/// free `log-N.mcap` when resuming) through `log`, its ground truth read where the link has one.
///
/// # Errors
///
/// As [`learn`], and a log that cannot be created.
pub fn learn_logged(
    options: LearnOptions,
    observer: impl LearningObserver,
    log: &impl LearningLog,
) -> Result<LearnOutcome, ClientError> {
    learn_with(options, observer, Some(log))
}

fn learn_with<L: LearningLog>(
    options: LearnOptions,
    observer: impl LearningObserver,
    log: Option<&L>,
) -> Result<LearnOutcome, ClientError> {
    let (config, state, directory) = match &options.resume {
        Some(dir) => {
            let directory = RunDirectory::resume(dir)?;
            let checkpoint = match Checkpoint::load(&directory.checkpoint_path()) {
                Ok(checkpoint) => checkpoint,
                Err(error) => {
                    directory.release();
                    return Err(error);
                }
            };
            if checkpoint.state.is_finished(checkpoint.config.generations) {
                if let Some(controls) = &options.controls {
                    controls.end(true);
                }
                return finished(directory, checkpoint.config, &checkpoint.state);
            }
            (checkpoint.config, Some(checkpoint.state), directory)
        }
        None => {
            // Before anything is created: a refused learning leaves no directory behind.
            options.config.validate()?;
            let directory = match &options.out {
                Some(out) => RunDirectory::start(out, options.force)?,
                None => RunDirectory::fresh(&PathBuf::from("runs"), options.config.seed)?,
            };
            (options.config.clone(), None, directory)
        }
    };
    let root = directory.root().to_owned();
    let used = config.clone();
    // Held until the learning is over; the learner's own handle goes with the learner.
    let held = directory.clone();
    let placement = config.schedule.needs_placement();
    let robot = state.as_ref().and_then(|state| state.robot);
    let log = log.map(|log| (log, directory.free_log_path()));
    let summary = with_links_and_truth(&options.link, placement, robot, |body, monitor, truth| {
        // The learner checks it too; here it is checked before the log is created, so a refusal writes nothing.
        config.check_pitch(&monitor.session().pitch)?;
        let stop = Stop {
            after_runs: options.stop_after_runs,
            when: options.stop.clone(),
            controls: options.controls.clone(),
        };
        // The pacer goes first: the log and the live view hear of each period when it is due.
        let observer = (options.controls.clone().map(Pacer::controlled), observer);
        let Some((log, path)) = &log else {
            return run_learner(config, state, body, monitor, observer, directory, stop)?.0;
        };
        let writer = log.open(path, truth)?;
        let (summary, (_, writer)) = run_learner(
            config,
            state,
            body,
            monitor,
            (observer, writer),
            directory,
            stop,
        )?;
        log.close(writer);
        summary
    });
    held.release();
    Ok(LearnOutcome {
        summary: summary?,
        config: used,
        directory: root,
        log: log.map(|(_, path)| path),
        already_finished: false,
    })
}

/// The outcome of resuming a learning that had already done all its generations: its summary as written at its
/// end, nothing run and nothing changed (a summary the end did not get to write, e.g. after a kill, is written
/// from the checkpoint's state).
fn finished(
    directory: RunDirectory,
    config: LearningConfig,
    state: &LearningState,
) -> Result<LearnOutcome, ClientError> {
    let root = directory.root().to_owned();
    let summary = match directory.read_summary() {
        Some(summary) => Ok(summary),
        None => {
            let summary = LearningSummary::from_state(state, true, state.simulated_time_ns());
            directory.write_summary(&summary).map(|()| summary)
        }
    };
    directory.release();
    Ok(LearnOutcome {
        summary: summary?,
        config,
        directory: root,
        log: None,
        already_finished: true,
    })
}

/// A log of a learning, written by an observer of its own (the MCAP log of `robot-log` in the binary): this crate
/// knows only that it observes, so the control code cannot name the log's format.
pub trait LearningLog {
    /// The observer that writes the log.
    type Writer: LearningObserver;

    /// Creates the log at `path`, its ground truth read from `truth` where there is any.
    ///
    /// # Errors
    ///
    /// [`ClientError::Log`] when the file cannot be created.
    fn open(&self, path: &Path, truth: TruthSource<'_>) -> Result<Self::Writer, ClientError>;

    /// Finishes the log after the learning (waits for what it still writes, warns if it is incomplete).
    fn close(&self, writer: Self::Writer);
}

/// No log: what [`learn`] passes for one.
#[derive(Debug, Clone, Copy, Default)]
struct NoLog;

impl LearningLog for NoLog {
    type Writer = NoopObserver;

    fn open(&self, _path: &Path, _truth: TruthSource<'_>) -> Result<NoopObserver, ClientError> {
        Ok(NoopObserver)
    }

    fn close(&self, _writer: NoopObserver) {}
}

/// When a learning stops before its end, and the controls it takes requests from.
struct Stop {
    /// After this many scored runs of this process.
    after_runs: Option<u64>,
    /// At the next safe point once requested.
    when: StopFlag,
    /// Pauses and checkpoints asked for from outside.
    controls: Option<LearningControls>,
}

/// Runs a learning to its end (or its stop) and gives back its observer with the outcome.
fn run_learner<O: LearningObserver>(
    config: LearningConfig,
    state: Option<LearningState>,
    body: &mut dyn Body,
    monitor: &mut dyn Monitor,
    observer: O,
    directory: RunDirectory,
    stop: Stop,
) -> Result<(Result<LearningSummary, ClientError>, O), ClientError> {
    let in_model = (!config.method.is_ga()).then(|| InModel::for_learning(&config));
    let mut learner = Learner::new(config, state, body, monitor, observer, Some(directory))?
        .stop_after_runs(stop.after_runs)
        .stop_when(stop.when);
    if let Some(controls) = stop.controls {
        learner = learner.controlled_by(controls);
    }
    if let Some(in_model) = in_model {
        learner = learner.with_model_learning(Box::new(in_model?));
    }
    let summary = learner.run();
    Ok((summary, learner.into_observer()))
}
