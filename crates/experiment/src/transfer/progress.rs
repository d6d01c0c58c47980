//! What a transfer experiment has finished, kept in its output directory after every learning
//! ([`PROGRESS_FILE`]), so that a run stopped before its end (a signal, a crash, a time limit) continues where it
//! stopped when it is run again with the same settings into the same directory: the learnings done are kept, the
//! ones it was running are redone whole.

use std::path::Path;
use std::sync::{Mutex, PoisonError};

use robot_client::ClientError;
use serde::{Deserialize, Serialize};

use super::config::TransferConfig;
use super::run::{SimulationOutcome, TransferOutcome};
use crate::error::ExperimentError;
use crate::plan::write_atomically;

/// The file of a transfer experiment's output directory that keeps what it has finished until it is done.
pub const PROGRESS_FILE: &str = "progress.json";

/// The learnings a transfer experiment has finished (each with the tests of its controllers), as
/// [`PROGRESS_FILE`] keeps them.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TransferProgress {
    /// The experiment's settings.
    pub config: TransferConfig,
    /// The simulation learnings done, in the order they finished.
    pub simulations: Vec<SimulationOutcome>,
    /// The conditions done on-line (condition and seed), in the order they finished.
    pub outcomes: Vec<TransferOutcome>,
}

impl TransferProgress {
    /// Nothing done yet of the experiment of `config`.
    #[must_use]
    pub fn new(config: &TransferConfig) -> TransferProgress {
        TransferProgress {
            config: config.clone(),
            simulations: Vec::new(),
            outcomes: Vec::new(),
        }
    }

    /// What the output directory `dir` keeps, or `None` when it keeps nothing.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::Learning`] ([`ClientError::Io`], or [`ClientError::TooLarge`] past
    /// [`robot_client::MAX_FILE_BYTES`]) when the file cannot be read, [`ExperimentError::InvalidConfig`] (`out`) when it is
    /// not a transfer experiment's progress.
    pub fn read(dir: &Path) -> Result<Option<TransferProgress>, ExperimentError> {
        let path = dir.join(PROGRESS_FILE);
        let text = match robot_client::read_bounded(&path, "a transfer's progress") {
            Ok(text) => text,
            Err(ClientError::Io { error, .. }) if error.kind() == std::io::ErrorKind::NotFound => {
                return Ok(None);
            }
            Err(error) => return Err(error.into()),
        };
        serde_json::from_str(&text)
            .map(Some)
            .map_err(|error| ExperimentError::InvalidConfig {
                field: "out",
                reason: format!(
                    "{} is not a transfer experiment's progress: {error}",
                    path.display()
                ),
            })
    }

    /// Whether this is the progress of the experiment of `config` (the number of threads, which changes no
    /// result, aside).
    #[must_use]
    pub fn is_of(&self, config: &TransferConfig) -> bool {
        let threads_aside = |config: &TransferConfig| TransferConfig {
            threads: 0,
            ..config.clone()
        };
        threads_aside(&self.config) == threads_aside(config)
    }

    /// Writes it into `dir` through a rename, so that the file is never seen half-written.
    fn write(&self, dir: &Path) -> Result<(), ExperimentError> {
        std::fs::create_dir_all(dir).map_err(|error| ExperimentError::io(dir, error))?;
        let text = serde_json::to_string(self).map_err(|error| ExperimentError::InvalidConfig {
            field: "out",
            reason: format!("cannot serialise the progress: {error}"),
        })?;
        write_atomically(&dir.join(PROGRESS_FILE), text.as_bytes())
    }
}

/// The progress of a run that keeps it in a directory, written again after each learning done (from the
/// workers' threads).
pub(crate) struct Keeper<'a> {
    dir: &'a Path,
    progress: Mutex<TransferProgress>,
    /// The first write that failed: the run fails with it once its jobs are over.
    failed: Mutex<Option<ExperimentError>>,
}

impl<'a> Keeper<'a> {
    /// Keeps `progress` (what was done before) in `dir`.
    pub(crate) fn new(dir: &'a Path, progress: TransferProgress) -> Keeper<'a> {
        Keeper {
            dir,
            progress: Mutex::new(progress),
            failed: Mutex::new(None),
        }
    }

    /// What was done so far.
    pub(crate) fn progress(&self) -> TransferProgress {
        self.progress
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .clone()
    }

    /// Adds what `add` adds to the progress and writes it.
    pub(crate) fn keep(&self, add: impl FnOnce(&mut TransferProgress)) {
        let mut progress = self.progress.lock().unwrap_or_else(PoisonError::into_inner);
        add(&mut progress);
        if let Err(error) = progress.write(self.dir) {
            self.failed
                .lock()
                .unwrap_or_else(PoisonError::into_inner)
                .get_or_insert(error);
        }
    }

    /// The first write that failed, if any.
    pub(crate) fn check(&self) -> Result<(), ExperimentError> {
        match self
            .failed
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take()
        {
            Some(error) => Err(error),
            None => Ok(()),
        }
    }
}
