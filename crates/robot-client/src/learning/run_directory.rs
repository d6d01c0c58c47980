//! The output directory of a learning: the best controller of each behaviour per generation, the checkpoint,
//! the summary, and the place for the log.
//!
//! ```text
//! <out>/checkpoint.json            the learning's settings and state after the last run (for --resume)
//! <out>/summary.json               per behaviour: generations, best fitness, last mean and std
//! <out>/ball_chasing/gen-007.json  the best controller of generation 7 (fuzzy's controller file)
//! <out>/ball_chasing/history.json  the statistics of every generation
//! <out>/position_reaching/...      the same for position-reaching
//! <out>/log.mcap                   the log, written by a logging observer when one is installed
//! ```

use std::fs;
use std::path::{Path, PathBuf};

use fuzzy::Controller;
use ga::GenerationStats;

use super::LearningSummary;
use crate::error::ClientError;
use crate::layers::behaviour::LearnedBehaviour;

/// The name of a learning's log in its run directory (a resumed learning's later parts are `log-1.mcap`,
/// `log-2.mcap`, ...: an MCAP file cannot be appended to once its summary is written).
pub const LOG_FILE: &str = "log.mcap";

/// The output directory of one learning.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunDirectory {
    root: PathBuf,
}

impl RunDirectory {
    /// Uses `root` as the output directory, creating it if needed.
    ///
    /// # Errors
    ///
    /// [`ClientError::Io`] if it cannot be created.
    pub fn create(root: impl Into<PathBuf>) -> Result<RunDirectory, ClientError> {
        let root = root.into();
        fs::create_dir_all(&root).map_err(|error| ClientError::io(&root, error))?;
        Ok(RunDirectory { root })
    }

    /// A fresh directory `runs/seed-<seed>` under `parent` (`-2`, `-3`, … appended if it is taken).
    ///
    /// # Errors
    ///
    /// [`ClientError::Io`] if it cannot be created.
    pub fn fresh(parent: &Path, seed: u64) -> Result<RunDirectory, ClientError> {
        let base = format!("seed-{seed}");
        let mut candidate = parent.join(&base);
        let mut n = 2;
        while candidate.exists() {
            candidate = parent.join(format!("{base}-{n}"));
            n += 1;
        }
        RunDirectory::create(candidate)
    }

    /// The directory itself.
    #[must_use]
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Where the checkpoint is kept.
    #[must_use]
    pub fn checkpoint_path(&self) -> PathBuf {
        self.root.join("checkpoint.json")
    }

    /// Where the log of this part of the learning goes: the first of [`LOG_FILE`], `log-1.mcap`, `log-2.mcap`, ...
    /// that does not exist yet, so a resumed learning keeps the logs of its earlier parts.
    #[must_use]
    pub fn free_log_path(&self) -> PathBuf {
        let first = self.root.join(LOG_FILE);
        if !first.exists() {
            return first;
        }
        (1..)
            .map(|k| self.root.join(format!("log-{k}.mcap")))
            .find(|path| !path.exists())
            .unwrap_or(first)
    }

    /// Where the best controller of `behaviour` in `generation` is kept.
    #[must_use]
    pub fn controller_path(&self, behaviour: LearnedBehaviour, generation: usize) -> PathBuf {
        self.root
            .join(behaviour.name())
            .join(format!("gen-{generation:03}.json"))
    }

    /// Saves the best controller of a generation.
    ///
    /// # Errors
    ///
    /// [`ClientError::Io`] if it cannot be written.
    pub fn write_controller(
        &self,
        behaviour: LearnedBehaviour,
        generation: usize,
        controller: &Controller,
    ) -> Result<PathBuf, ClientError> {
        let path = self.controller_path(behaviour, generation);
        write(&path, &controller.to_json_pretty())?;
        Ok(path)
    }

    /// Saves the statistics of every generation of a behaviour.
    ///
    /// # Errors
    ///
    /// [`ClientError::Io`] if it cannot be written.
    pub fn write_history(
        &self,
        behaviour: LearnedBehaviour,
        history: &[GenerationStats],
    ) -> Result<(), ClientError> {
        let path = self.root.join(behaviour.name()).join("history.json");
        write(&path, &to_json(history))
    }

    /// Saves the summary.
    ///
    /// # Errors
    ///
    /// [`ClientError::Io`] if it cannot be written.
    pub fn write_summary(&self, summary: &LearningSummary) -> Result<(), ClientError> {
        write(&self.root.join("summary.json"), &to_json(summary))
    }
}

fn to_json<T: serde::Serialize + ?Sized>(value: &T) -> String {
    // Plain records of numbers, strings and lists: serialising them cannot fail.
    serde_json::to_string_pretty(value).unwrap_or_default()
}

fn write(path: &Path, text: &str) -> Result<(), ClientError> {
    if let Some(parent) = path.parent() {
        fs::create_dir_all(parent).map_err(|error| ClientError::io(parent, error))?;
    }
    fs::write(path, text).map_err(|error| ClientError::io(path, error))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resumed_learning_logs_to_the_next_free_file() {
        let root = std::env::temp_dir().join(format!("robot-client-logs-{}", std::process::id()));
        let _ = fs::remove_dir_all(&root);
        let directory = RunDirectory::create(&root).unwrap();
        assert_eq!(directory.free_log_path(), root.join(LOG_FILE));
        for k in 1..=2 {
            fs::write(directory.free_log_path(), b"").unwrap();
            assert_eq!(
                directory.free_log_path(),
                root.join(format!("log-{k}.mcap"))
            );
        }
        fs::remove_dir_all(&root).unwrap();
    }
}
