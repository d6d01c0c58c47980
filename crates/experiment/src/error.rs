//! What can go wrong running an experiment.

use std::path::PathBuf;

use robot_client::ClientError;
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_plots::PlotError;

/// An error of an experiment: its settings, one of its learnings or tests, or the files it writes.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ExperimentError {
    /// An experiment setting is out of range.
    #[error("invalid experiment setting `{field}`: {reason}")]
    InvalidConfig {
        /// The setting's name, as the flag or field is spelled.
        field: &'static str,
        /// Why it was refused.
        reason: String,
    },
    /// A learning or a test failed.
    #[error(transparent)]
    Learning(#[from] ClientError),
    /// The GA refused a population of a baseline.
    #[error(transparent)]
    Ga(#[from] ga::GaError),
    /// The world of a condition is not valid.
    #[error(transparent)]
    World(#[from] sim::SimError),
    /// The run was asked to stop (a signal, in the binary) before its end: the jobs it finished are kept, those it
    /// was running are redone by the next run.
    #[error(
        "stopped on request before the end: the jobs finished are kept, those running are redone next time"
    )]
    Stopped,
    /// Learnings were left without an outcome and without an error (a broken invariant of the runner).
    #[error("{missing} learnings of the experiment have no outcome")]
    Incomplete {
        /// How many.
        missing: usize,
    },
    /// A learning closed no generation of a behaviour it learned, so it has no controller to test.
    #[error("{behaviour} closed no generation")]
    NoGeneration {
        /// The behaviour.
        behaviour: LearnedBehaviour,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] PlotError),
    /// A plan's `plan.json` is not one this version wrote, or was changed after it was written.
    #[error("plan {path} refused: {reason}")]
    Plan {
        /// The plan file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A job's result file is not this plan's, or was changed after it was written.
    #[error("job result {path} refused: {reason}")]
    JobResult {
        /// The result file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A job index beyond the plan.
    #[error("job {job} is out of range: the plan has {jobs} jobs, 0 to {last}", last = jobs.saturating_sub(1))]
    JobOutOfRange {
        /// The index asked for.
        job: usize,
        /// How many jobs the plan has.
        jobs: usize,
    },
    /// A task index beyond the plan's tasks (`run-job --jobs-per-task K`).
    #[error(
        "task {task} is out of range: the plan's {jobs} jobs make tasks 0 to {last}",
        last = tasks.saturating_sub(1)
    )]
    TaskOutOfRange {
        /// The index asked for.
        task: usize,
        /// How many tasks the plan's jobs make.
        tasks: usize,
        /// How many jobs the plan has.
        jobs: usize,
    },
    /// A worker could not lock a job's claim file (`run-job --worker`): the plan's filesystem may not support
    /// file locks.
    #[error(
        "cannot lock {path} to claim its job (does the plan's filesystem support file locks? without them, run \
         fixed tasks with `run-job --jobs-per-task K` instead)"
    )]
    Claim {
        /// The claim file.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
    /// A file could not be written.
    #[error("{path}")]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// What the system said.
        #[source]
        source: std::io::Error,
    },
}

impl ExperimentError {
    /// Wraps an IO error with the path it concerns.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> ExperimentError {
        ExperimentError::Io {
            path: path.into(),
            source,
        }
    }
}
