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
//! <out>/learner.lock               held (an OS advisory lock) by the learner using the directory; its pid inside
//! ```
//!
//! A fresh learning refuses a directory that holds anything but a lock file (it would mix two learnings);
//! `force` starts over by removing the files a learning writes, and refuses a directory that holds any other file.
//! The lock keeps a second learner out while the first runs; the OS drops it when its process ends, however it
//! ends (`kill -9` too), so it is never left stale.
use std::fs::{self, File, OpenOptions};
use std::io::{ErrorKind, Read, Seek, Write};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use fuzzy::Controller;
use ga::GenerationStats;

use super::LearningSummary;
use crate::error::ClientError;
use crate::layers::behaviour::LearnedBehaviour;

/// The name of a learning's log in its run directory (a resumed learning's later parts are `log-1.mcap`,
/// `log-2.mcap`, ...: an MCAP file cannot be appended to once its summary is written).
pub const LOG_FILE: &str = "log.mcap";

/// The name of the lock file of a run directory: the learner using the directory holds an advisory lock on it
/// and writes its pid into it.
pub const LOCK_FILE: &str = "learner.lock";

/// The checkpoint's name in a run directory.
const CHECKPOINT_FILE: &str = "checkpoint.json";

/// The summary's name in a run directory.
const SUMMARY_FILE: &str = "summary.json";

/// The calibrated learning's latest fitted model as a world file (`monitor-server --world-config`, `learn --world`).
pub const FITTED_WORLD_FILE: &str = "fitted-world.json";

/// The output directory of one learning, locked against other learners while this value (or a clone) lives.
#[derive(Debug, Clone)]
pub struct RunDirectory {
    root: PathBuf,
    /// The locked lock file; the lock goes with the last clone.
    _lock: Arc<File>,
    /// What this process created (the directory, its lock file), for [`RunDirectory::release`].
    created: Created,
}

/// What opening a run directory created, so that a learning refused before it wrote anything leaves nothing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
struct Created {
    /// The directory itself did not exist.
    directory: bool,
    /// Its lock file did not exist.
    lock: bool,
}

impl RunDirectory {
    /// Opens `root` for a fresh learning, creating it if needed, and locks it.
    ///
    /// A directory that holds anything but a lock file is refused, unless `force`: then the files a learning
    /// writes (checkpoint, summary, logs, the behaviours' controllers and histories) are removed first, and a
    /// directory that also holds any other file is refused before anything is removed.
    ///
    /// # Errors
    ///
    /// [`ClientError::RunDirectory`] for a directory in use by another learner, one that holds an earlier
    /// learning (without `force`) or files a learning did not write, or a path that is a file;
    /// [`ClientError::Io`] if it cannot be created, read or cleared.
    pub fn start(root: impl Into<PathBuf>, force: bool) -> Result<RunDirectory, ClientError> {
        let root = root.into();
        let created_directory = match fs::metadata(&root) {
            Ok(metadata) if metadata.is_dir() => false,
            Ok(_) => return Err(refused(&root, "is a file, not a directory")),
            Err(error) if error.kind() == ErrorKind::NotFound => {
                fs::create_dir_all(&root).map_err(|error| ClientError::io(&root, error))?;
                true
            }
            Err(error) => return Err(ClientError::io(&root, error)),
        };
        let (lock, created_lock) = lock(&root)?;
        let directory = RunDirectory {
            root,
            _lock: Arc::new(lock),
            created: Created {
                directory: created_directory,
                lock: created_lock,
            },
        };
        if let Err(error) = directory.clear(force) {
            directory.release();
            return Err(error);
        }
        Ok(directory)
    }

    /// Opens the run directory of an earlier learning to continue it, and locks it. Nothing is created but the
    /// lock file (and that only when the directory holds a checkpoint).
    ///
    /// # Errors
    ///
    /// [`ClientError::RunDirectory`] for a directory that does not exist, holds no checkpoint or is in use by
    /// another learner; [`ClientError::Io`] if it cannot be read.
    pub fn resume(root: impl Into<PathBuf>) -> Result<RunDirectory, ClientError> {
        let root = root.into();
        match fs::metadata(&root) {
            Ok(metadata) if metadata.is_dir() => {}
            Ok(_) => return Err(refused(&root, "is a file, not a run directory")),
            Err(error) if error.kind() == ErrorKind::NotFound => {
                return Err(refused(
                    &root,
                    "does not exist, so there is no learning to resume (start one with --out)",
                ));
            }
            Err(error) => return Err(ClientError::io(&root, error)),
        }
        if !root.join(CHECKPOINT_FILE).is_file() {
            return Err(refused(
                &root,
                &format!("holds no {CHECKPOINT_FILE}, so there is no learning to resume"),
            ));
        }
        let (lock, created_lock) = lock(&root)?;
        Ok(RunDirectory {
            root,
            _lock: Arc::new(lock),
            created: Created {
                directory: false,
                lock: created_lock,
            },
        })
    }

    /// A fresh directory `runs/seed-<seed>` under `parent` (`-2`, `-3`, … appended if it is taken), locked.
    ///
    /// # Errors
    ///
    /// As [`RunDirectory::start`].
    pub fn fresh(parent: &Path, seed: u64) -> Result<RunDirectory, ClientError> {
        let base = format!("seed-{seed}");
        let mut candidate = parent.join(&base);
        let mut n = 2;
        while candidate.exists() {
            candidate = parent.join(format!("{base}-{n}"));
            n += 1;
        }
        RunDirectory::start(candidate, false)
    }

    /// Unlocks the directory once its learning is over (or refused), removing what opening it created: its lock
    /// file, and the directory itself if nothing else was written into it. The lock goes with the last clone.
    pub fn release(self) {
        // The file goes before the lock: a learner that opened it meanwhile still finds it locked, and one that
        // opens the path afterwards makes a new one, so two learners never both hold the directory.
        if self.created.lock {
            let _ = fs::remove_file(self.root.join(LOCK_FILE));
        }
        if self.created.directory {
            // Fails, harmlessly, unless the directory is empty.
            let _ = fs::remove_dir(&self.root);
        }
    }

    /// Makes the directory ready for a fresh learning (see [`RunDirectory::start`]).
    fn clear(&self, force: bool) -> Result<(), ClientError> {
        let mut ours = Vec::new();
        let mut foreign = Vec::new();
        classify(&self.root, &mut ours, &mut foreign)?;
        if ours.is_empty() && foreign.is_empty() {
            return Ok(());
        }
        if let Some(file) = foreign.first() {
            let what = if force {
                "--force removes only what a learning writes"
            } else {
                "a learning's output must go into a new or empty directory"
            };
            return Err(refused(
                &self.root,
                &format!(
                    "holds {}, which no learning wrote{}; {what}: move it away or give another --out",
                    file.display(),
                    match foreign.len() {
                        1 => String::new(),
                        n => format!(" (and {} more such entries)", n - 1),
                    }
                ),
            ));
        }
        if !force {
            let earlier = if self.root.join(CHECKPOINT_FILE).exists() {
                "holds an earlier learning (checkpoint.json)"
            } else {
                "holds files of an earlier learning"
            };
            return Err(refused(
                &self.root,
                &format!(
                    "{earlier}; continue it with --resume {}, start it over with --force (removes its {} files), \
                     or give another --out",
                    self.root.display(),
                    ours.iter().filter(|path| path.is_file()).count()
                ),
            ));
        }
        // Files first, then the (now empty) behaviour directories.
        ours.sort_by_key(|path| std::cmp::Reverse(path.components().count()));
        for path in ours {
            let removed = if path.is_dir() {
                fs::remove_dir(&path)
            } else {
                fs::remove_file(&path)
            };
            removed.map_err(|error| ClientError::io(&path, error))?;
        }
        tracing::info!(directory = %self.root.display(), "--force: removed the earlier learning's files");
        Ok(())
    }

    /// The directory itself.
    #[must_use]
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Where the checkpoint is kept.
    #[must_use]
    pub fn checkpoint_path(&self) -> PathBuf {
        self.root.join(CHECKPOINT_FILE)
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

    /// The summary a finished learning wrote, if there is a readable one.
    #[must_use]
    pub fn read_summary(&self) -> Option<LearningSummary> {
        let text = crate::read_bounded(&self.root.join(SUMMARY_FILE), "a summary").ok()?;
        serde_json::from_str(&text).ok()
    }

    /// Saves the summary.
    ///
    /// # Errors
    ///
    /// [`ClientError::Io`] if it cannot be written.
    pub fn write_summary(&self, summary: &LearningSummary) -> Result<(), ClientError> {
        write(&self.root.join(SUMMARY_FILE), &to_json(summary))
    }

    /// Saves the calibrated learning's latest model world as a world file, [`FITTED_WORLD_FILE`].
    ///
    /// # Errors
    ///
    /// [`ClientError::Io`] if it cannot be written.
    pub fn write_fitted_world(&self, world: &sim::WorldConfig) -> Result<(), ClientError> {
        write(&self.root.join(FITTED_WORLD_FILE), &to_json(world))
    }
}

fn to_json<T: serde::Serialize + ?Sized>(value: &T) -> String {
    // Plain records of numbers, strings and lists: serialising them cannot fail.
    serde_json::to_string_pretty(value).unwrap_or_default()
}

fn refused(root: &Path, reason: &str) -> ClientError {
    ClientError::RunDirectory {
        path: root.to_owned(),
        reason: reason.to_owned(),
    }
}

/// Opens (creating it if needed) and locks the lock file of `root`, and writes this process's pid into it;
/// returns it with whether it was created.
fn lock(root: &Path) -> Result<(File, bool), ClientError> {
    let path = root.join(LOCK_FILE);
    let created = !path.exists();
    let mut file = OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(&path)
        .map_err(|error| ClientError::io(&path, error))?;
    match file.try_lock() {
        Ok(()) => {}
        Err(fs::TryLockError::WouldBlock) => {
            let mut holder = String::new();
            // The holder's line is short (its process and host); a lock file that is something else is not read
            // past a page.
            let _ = (&file).take(4096).read_to_string(&mut holder);
            let holder = holder.trim();
            let holder = if holder.is_empty() {
                "another learner".to_owned()
            } else {
                format!("another learner ({holder})")
            };
            return Err(refused(
                root,
                &format!("is in use by {holder}; wait for it to end, or give another directory"),
            ));
        }
        Err(fs::TryLockError::Error(error)) => return Err(ClientError::io(&path, error)),
    }
    let written = file
        .set_len(0)
        .and_then(|()| file.rewind())
        .and_then(|()| writeln!(file, "pid {}", std::process::id()));
    written.map_err(|error| ClientError::io(&path, error))?;
    Ok((file, created))
}

/// Whether `name` is a file a learning writes at the top of its run directory (the lock file aside).
fn is_top_level_output(name: &str) -> bool {
    let numbered_log = name
        .strip_prefix("log-")
        .and_then(|rest| rest.strip_suffix(".mcap"))
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
    matches!(
        name,
        CHECKPOINT_FILE | "checkpoint.json.tmp" | SUMMARY_FILE | LOG_FILE | FITTED_WORLD_FILE
    ) || numbered_log
}

/// Whether `name` is a file a learning writes in a behaviour's directory.
fn is_behaviour_output(name: &str) -> bool {
    let controller = name
        .strip_prefix("gen-")
        .and_then(|rest| rest.strip_suffix(".json"))
        .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
    name == "history.json" || controller
}

/// Sorts the entries of a run directory (the lock file aside) into what a learning writes and the rest.
fn classify(
    root: &Path,
    ours: &mut Vec<PathBuf>,
    foreign: &mut Vec<PathBuf>,
) -> Result<(), ClientError> {
    let entries = |dir: &Path| -> Result<Vec<(String, PathBuf, bool)>, ClientError> {
        let mut found = Vec::new();
        for entry in fs::read_dir(dir).map_err(|error| ClientError::io(dir, error))? {
            let entry = entry.map_err(|error| ClientError::io(dir, error))?;
            let kind = entry
                .file_type()
                .map_err(|error| ClientError::io(entry.path(), error))?;
            let name = entry.file_name().to_string_lossy().into_owned();
            found.push((name, entry.path(), kind.is_dir()));
        }
        found.sort();
        Ok(found)
    };
    for (name, path, is_dir) in entries(root)? {
        if name == LOCK_FILE && !is_dir {
            continue;
        }
        let behaviour_dir = LearnedBehaviour::ALL.iter().any(|b| b.name() == name);
        if behaviour_dir && is_dir {
            for (name, path, is_dir) in entries(&path)? {
                if !is_dir && is_behaviour_output(&name) {
                    ours.push(path);
                } else {
                    foreign.push(path);
                }
            }
            ours.push(path);
        } else if !is_dir && is_top_level_output(&name) {
            ours.push(path);
        } else {
            foreign.push(path);
        }
    }
    Ok(())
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

    fn fresh_root(name: &str) -> PathBuf {
        let root = std::env::temp_dir().join(format!("robot-client-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&root);
        root
    }

    fn error_of(result: Result<RunDirectory, ClientError>) -> String {
        result.expect_err("refused").to_string()
    }

    #[test]
    fn a_second_opening_is_locked_out_until_the_first_is_released() {
        let root = fresh_root("lock");
        let first = RunDirectory::start(&root, false).unwrap();
        let error = error_of(RunDirectory::start(&root, true));
        assert!(
            error.contains(&format!(
                "in use by another learner (pid {})",
                std::process::id()
            )),
            "{error}"
        );
        let _ = fs::write(root.join(CHECKPOINT_FILE), "{}");
        assert!(error_of(RunDirectory::resume(&root)).contains("in use"));
        first.release();
        assert!(
            !root.join(LOCK_FILE).exists(),
            "the lock file it created is gone"
        );
        RunDirectory::resume(&root).unwrap().release();
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn force_removes_a_learnings_files_and_nothing_else() {
        let root = fresh_root("force");
        fs::create_dir_all(root.join("ball_chasing")).unwrap();
        for file in [
            "checkpoint.json",
            "summary.json",
            "log.mcap",
            "log-12.mcap",
            "ball_chasing/gen-007.json",
            "ball_chasing/history.json",
        ] {
            fs::write(root.join(file), "x").unwrap();
        }
        let error = error_of(RunDirectory::start(&root, false));
        assert!(
            error.contains("--resume") && error.contains("--force"),
            "{error}"
        );
        assert!(
            !root.join(LOCK_FILE).exists(),
            "a refusal leaves no lock file"
        );

        fs::write(root.join("ball_chasing/notes.txt"), "mine").unwrap();
        let error = error_of(RunDirectory::start(&root, true));
        assert!(error.contains("notes.txt"), "{error}");
        assert!(root.join("checkpoint.json").exists(), "nothing removed");

        fs::remove_file(root.join("ball_chasing/notes.txt")).unwrap();
        let directory = RunDirectory::start(&root, true).unwrap();
        let left: Vec<_> = fs::read_dir(&root)
            .unwrap()
            .map(|entry| entry.unwrap().file_name())
            .collect();
        assert_eq!(left, [LOCK_FILE], "only its own lock");
        directory.release();
        assert_eq!(
            fs::read_dir(&root).unwrap().count(),
            0,
            "empty once released"
        );
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn resume_needs_a_checkpoint_and_creates_nothing() {
        let root = fresh_root("resume-missing");
        assert!(error_of(RunDirectory::resume(&root)).contains("does not exist"));
        assert!(!root.exists());
        fs::create_dir_all(&root).unwrap();
        assert!(error_of(RunDirectory::resume(&root)).contains("no checkpoint.json"));
        assert_eq!(fs::read_dir(&root).unwrap().count(), 0, "no lock file left");
        fs::remove_dir_all(&root).unwrap();
    }

    #[test]
    fn a_resumed_learning_logs_to_the_next_free_file() {
        let root = fresh_root("logs");
        let directory = RunDirectory::start(&root, false).unwrap();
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
