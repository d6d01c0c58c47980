//! The experiment as a plan of independent jobs: one job is one learning of a (condition, method, seed) and the
//! tests of its best controllers, described by its full learning settings, its world and its test starts, so that
//! any machine can run it from the plan alone.
//!
//! A plan directory holds `plan.json` (the experiment's settings, every job, a format version, the software
//! version and a fingerprint of all of it) and, once jobs have run, `jobs/job-NNNNN.json` (one job's outcome,
//! with the plan's fingerprint and a fingerprint of its own). A result is written to a temporary file that is
//! then renamed over its final name, so a reader sees either no result or a whole one: a killed job leaves at
//! most a stray temporary file and simply runs again, and two runs of the same job at once both write the same
//! bytes (a job depends only on its seeds), so whichever rename comes last leaves the same file.
//!
//! The fingerprints are FNV-1a over the JSON of what they cover: they catch a hand-edited or mixed-up file, not
//! an adversary who recomputes them.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sim::WorldConfig;

use crate::config::{ExperimentConfig, Method};
use crate::error::ExperimentError;
use crate::outcome::{ExperimentResults, SeedOutcome};
use crate::run::{run_jobs, run_learning};
use robot_client::ClientError;
use robot_client::learning::{LearningConfig, StopFlag};

/// The plan's file in a plan directory.
pub const PLAN_FILE: &str = "plan.json";
/// The directory of the jobs' results in a plan directory.
pub const JOBS_DIR: &str = "jobs";
/// The list of the jobs a partial report lacks, in the plan directory (removed by a complete report).
pub const MISSING_FILE: &str = "missing.txt";

const PLAN_FORMAT: &str = "robot-experiment-plan";
const RESULT_FORMAT: &str = "robot-experiment-job-result";
/// Raised whenever the shape of `plan.json` or of a result file changes.
const FORMAT_VERSION: u32 = 1;
/// The software that wrote a plan: a plan or a result of another version is refused, since its jobs could learn
/// differently.
const SOFTWARE_VERSION: &str = env!("CARGO_PKG_VERSION");

/// One job of a plan: one learning and the tests of its best controllers, with everything it needs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Job {
    /// The job's index in the plan (`run-job --job N`, `SLURM_ARRAY_TASK_ID`).
    pub index: usize,
    /// The index of its condition in [`ExperimentConfig::conditions`].
    pub condition: usize,
    /// The condition's name (for people reading the plan).
    pub condition_name: String,
    /// The method.
    pub method: Method,
    /// The client's and the world's seed.
    pub seed: u64,
    /// The learning's full settings: the experiment's, with this job's seed, the condition's schedule and the
    /// method's GA.
    pub learning: LearningConfig,
    /// The condition's world (with the raised troubles for a disturbed condition).
    pub world: WorldConfig,
    /// Random starts the best controllers are tested from.
    pub test_starts: usize,
    /// The first test start's seed.
    pub test_seed: u64,
    /// Validation starts that choose the tested controller (0: the best-scoring individual).
    pub validation_starts: usize,
    /// The first validation start's seed.
    pub validation_seed: u64,
}

/// An experiment as its jobs, in the order condition, method, seed (the order of the report's rows).
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    config: ExperimentConfig,
    jobs: Vec<Job>,
    /// Of `config` and `jobs`, computed once: every result read or written names it, and serialising the whole
    /// plan per result made a report or a `status` of the default plan's 160 jobs take a second of CPU.
    fingerprint: String,
}

/// What running one job did.
#[derive(Debug, Clone, PartialEq)]
pub enum JobRun {
    /// The job ran and its result was written.
    Ran(SeedOutcome),
    /// The job's result was already there (and valid); nothing ran.
    AlreadyDone(SeedOutcome),
}

impl JobRun {
    /// The job's outcome, however it was obtained.
    #[must_use]
    pub fn into_outcome(self) -> SeedOutcome {
        match self {
            JobRun::Ran(outcome) | JobRun::AlreadyDone(outcome) => outcome,
        }
    }
}

/// The results of a plan's jobs found in its directory.
#[derive(Debug, Clone, PartialEq)]
pub struct Collected {
    /// The outcomes of the jobs done, in the jobs' order.
    pub results: ExperimentResults,
    /// The indices of the jobs without a result.
    pub missing: Vec<usize>,
}

/// What [`Plan::report`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// The files written.
    pub written: Vec<PathBuf>,
    /// The jobs without a result (empty for a complete report).
    pub missing: Vec<usize>,
    /// The plan's number of jobs.
    pub jobs: usize,
}

/// `plan.json` as written.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanFile {
    format: String,
    format_version: u32,
    software_version: String,
    fingerprint: String,
    job_count: usize,
    experiment: ExperimentConfig,
    jobs: Vec<Job>,
}

/// A job's result file as written.
#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ResultFile {
    format: String,
    format_version: u32,
    software_version: String,
    plan_fingerprint: String,
    job: usize,
    fingerprint: String,
    outcome: SeedOutcome,
}

impl Plan {
    /// The plan of `config`: every (condition, method, seed) a job.
    ///
    /// The plan does not keep `config.threads`: how many threads execute a plan is not part of what it is.
    ///
    /// # Errors
    ///
    /// Any error of [`ExperimentConfig::validate`]; [`ExperimentError::Plan`] should the plan not serialise (it
    /// always does).
    pub fn new(config: &ExperimentConfig) -> Result<Plan, ExperimentError> {
        config.validate()?;
        let config = ExperimentConfig {
            threads: 0,
            ..config.clone()
        };
        let mut jobs = Vec::new();
        for (c, condition) in config.conditions().into_iter().enumerate() {
            let world = config.world_of(condition);
            for &method in &config.methods {
                for i in 0..config.seeds {
                    let seed = config.first_seed + i as u64;
                    jobs.push(Job {
                        index: jobs.len(),
                        condition: c,
                        condition_name: condition.name(),
                        method,
                        seed,
                        learning: LearningConfig {
                            seed,
                            schedule: condition.schedule,
                            ga: method.ga_config(config.learning.ga, config.tournament_size),
                            ..config.learning.clone()
                        },
                        world: world.clone(),
                        test_starts: config.test_starts,
                        test_seed: config.test_seed,
                        validation_starts: config.validation_starts,
                        validation_seed: config.validation_seed,
                    });
                }
            }
        }
        let fingerprint = plan_fingerprint(&config, &jobs)?;
        Ok(Plan {
            config,
            jobs,
            fingerprint,
        })
    }

    /// The experiment's settings.
    #[must_use]
    pub fn config(&self) -> &ExperimentConfig {
        &self.config
    }

    /// Every job, by index.
    #[must_use]
    pub fn jobs(&self) -> &[Job] {
        &self.jobs
    }

    /// Job `index`.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::JobOutOfRange`] beyond the last job.
    pub fn job(&self, index: usize) -> Result<&Job, ExperimentError> {
        self.jobs.get(index).ok_or(ExperimentError::JobOutOfRange {
            job: index,
            jobs: self.jobs.len(),
        })
    }

    /// The plan's fingerprint (16 hexadecimal digits): what a result file names to belong to it.
    #[must_use]
    pub fn fingerprint(&self) -> &str {
        &self.fingerprint
    }

    /// Writes `plan.json` into `dir` (created if missing) and creates `dir/jobs/`; returns the plan file.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::Plan`] when `dir` already holds a plan, [`ExperimentError::Io`] when a file cannot be
    /// written.
    pub fn write(&self, dir: &Path) -> Result<PathBuf, ExperimentError> {
        let path = dir.join(PLAN_FILE);
        if path.exists() {
            return Err(ExperimentError::Plan {
                path,
                reason: "the directory already holds a plan; give a new one".into(),
            });
        }
        let jobs_dir = dir.join(JOBS_DIR);
        std::fs::create_dir_all(&jobs_dir)
            .map_err(|error| ExperimentError::io(&jobs_dir, error))?;
        let file = PlanFile {
            format: PLAN_FORMAT.into(),
            format_version: FORMAT_VERSION,
            software_version: SOFTWARE_VERSION.into(),
            fingerprint: self.fingerprint.clone(),
            job_count: self.jobs.len(),
            experiment: self.config.clone(),
            jobs: self.jobs.clone(),
        };
        let mut text =
            serde_json::to_string_pretty(&file).map_err(|error| ExperimentError::Plan {
                path: path.clone(),
                reason: format!("cannot serialise: {error}"),
            })?;
        text.push('\n');
        write_atomically(&path, text.as_bytes())?;
        Ok(path)
    }

    /// Reads the plan in `dir`, refusing a plan of another format or software version, one edited after it was
    /// written (its fingerprint no longer matches) and one whose jobs are not those of its settings.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::Learning`] ([`ClientError::Io`], or [`ClientError::TooLarge`] past
    /// [`robot_client::MAX_FILE_BYTES`]) when `plan.json` cannot be read, [`ExperimentError::Plan`] naming it and what is
    /// wrong otherwise.
    pub fn read(dir: &Path) -> Result<Plan, ExperimentError> {
        let path = dir.join(PLAN_FILE);
        let refuse = |reason: String| ExperimentError::Plan {
            path: path.clone(),
            reason,
        };
        let text = robot_client::read_bounded(&path, "a plan")?;
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|error| refuse(format!("not JSON: {error}")))?;
        check_header(&value, PLAN_FORMAT).map_err(refuse)?;
        let file: PlanFile = serde_json::from_value(value)
            .map_err(|error| refuse(format!("not a plan of this version: {error}")))?;
        let fingerprint = plan_fingerprint(&file.experiment, &file.jobs)?;
        let plan = Plan {
            config: file.experiment,
            jobs: file.jobs,
            fingerprint,
        };
        if plan.fingerprint != file.fingerprint {
            return Err(refuse(
                "it was changed after `experiment plan` wrote it (its fingerprint does not match its contents); \
                 write a new plan instead of editing one"
                    .into(),
            ));
        }
        if file.job_count != plan.jobs.len() {
            return Err(refuse(format!(
                "it says {} jobs but lists {}",
                file.job_count,
                plan.jobs.len()
            )));
        }
        let expected = Plan::new(&plan.config).map_err(|error| refuse(error.to_string()))?;
        if expected != plan {
            return Err(refuse("its jobs are not the jobs of its settings".into()));
        }
        Ok(plan)
    }

    /// Where job `index`'s result goes in the plan directory `dir`.
    #[must_use]
    pub fn result_path(dir: &Path, index: usize) -> PathBuf {
        dir.join(JOBS_DIR).join(format!("job-{index:05}.json"))
    }

    /// Runs job `index` of the plan in `dir` and writes its result atomically, unless a valid result is already
    /// there. Once `stop` is requested its learning stops at its next run and nothing is written: the job is run
    /// again, whole, by the next run of the plan.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::JobOutOfRange`], [`ExperimentError::Stopped`], an error of the learning or its tests,
    /// [`ExperimentError::JobResult`]
    /// when a result file is there but is not a valid result of this job (it is left as it is),
    /// [`ExperimentError::Io`] when the result cannot be written.
    pub fn run_job(
        &self,
        dir: &Path,
        index: usize,
        stop: &StopFlag,
    ) -> Result<JobRun, ExperimentError> {
        let job = self.job(index)?;
        if let Some(outcome) = self.read_result(dir, index)? {
            return Ok(JobRun::AlreadyDone(outcome));
        }
        let outcome = run_learning(job, stop)?;
        let file = ResultFile {
            format: RESULT_FORMAT.into(),
            format_version: FORMAT_VERSION,
            software_version: SOFTWARE_VERSION.into(),
            plan_fingerprint: self.fingerprint.clone(),
            job: index,
            fingerprint: result_fingerprint(index, &outcome)?,
            outcome,
        };
        let path = Plan::result_path(dir, index);
        let mut text =
            serde_json::to_string(&file).map_err(|error| ExperimentError::JobResult {
                path: path.clone(),
                reason: format!("cannot serialise: {error}"),
            })?;
        text.push('\n');
        write_atomically(&path, text.as_bytes())?;
        Ok(JobRun::Ran(file.outcome))
    }

    /// Job `index`'s result in the plan directory `dir`, or `None` when it has not been written.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::JobOutOfRange`]; [`ExperimentError::JobResult`] for a file of another format,
    /// version, plan or job, or one changed after it was written; [`ExperimentError::Learning`]
    /// ([`ClientError::Io`], or [`ClientError::TooLarge`] past [`robot_client::MAX_FILE_BYTES`]) when it cannot be
    /// read.
    pub fn read_result(
        &self,
        dir: &Path,
        index: usize,
    ) -> Result<Option<SeedOutcome>, ExperimentError> {
        let job = self.job(index)?;
        let path = Plan::result_path(dir, index);
        let refuse = |reason: String| ExperimentError::JobResult {
            path: path.clone(),
            reason,
        };
        let text = match robot_client::read_bounded(&path, "a job result") {
            Ok(text) => text,
            Err(ClientError::Io { error, .. }) if error.kind() == std::io::ErrorKind::NotFound => {
                return Ok(None);
            }
            Err(error) => return Err(error.into()),
        };
        let value: serde_json::Value =
            serde_json::from_str(&text).map_err(|error| refuse(format!("not JSON: {error}")))?;
        check_header(&value, RESULT_FORMAT).map_err(refuse)?;
        let file: ResultFile = serde_json::from_value(value)
            .map_err(|error| refuse(format!("not a job result of this version: {error}")))?;
        if file.plan_fingerprint != self.fingerprint {
            return Err(refuse(format!(
                "it belongs to another plan (fingerprint {}, this plan's is {})",
                file.plan_fingerprint, self.fingerprint
            )));
        }
        if file.job != index {
            return Err(refuse(format!("it is the result of job {}", file.job)));
        }
        if result_fingerprint(index, &file.outcome)? != file.fingerprint {
            return Err(refuse(
                "it was changed after its job wrote it (its fingerprint does not match its contents); delete it \
                 to run the job again"
                    .into(),
            ));
        }
        let outcome = &file.outcome;
        if (outcome.condition, outcome.method, outcome.seed)
            != (job.condition, job.method, job.seed)
        {
            return Err(refuse(format!(
                "it is the outcome of {} {} seed {}, not of this job's {} {} seed {}",
                outcome.condition,
                outcome.method.name(),
                outcome.seed,
                job.condition,
                job.method.name(),
                job.seed
            )));
        }
        Ok(Some(file.outcome))
    }

    /// Every job result in the plan directory `dir`, and the jobs without one.
    ///
    /// # Errors
    ///
    /// Any error of [`Plan::read_result`]: a bad result file is refused, never skipped as if it were missing.
    pub fn collect(&self, dir: &Path) -> Result<Collected, ExperimentError> {
        let mut outcomes = Vec::new();
        let mut missing = Vec::new();
        for job in &self.jobs {
            match self.read_result(dir, job.index)? {
                Some(outcome) => outcomes.push(outcome),
                None => missing.push(job.index),
            }
        }
        Ok(Collected {
            results: ExperimentResults {
                config: self.config.clone(),
                outcomes,
            },
            missing,
        })
    }

    /// Runs every job of the plan in `dir` that has no result yet on `threads` worker threads (0: every core),
    /// telling `on_done` about each (from the worker threads, with the number done so far and the total). Once
    /// `stop` is requested no job starts and the jobs running stop at their next run, writing nothing.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::Stopped`] when `stop` left jobs undone, or the first error of a job (the jobs not yet
    /// started are then skipped; the results written stay).
    pub fn run_locally(
        &self,
        dir: &Path,
        threads: usize,
        stop: &StopFlag,
        on_done: &(dyn Fn(&SeedOutcome, usize, usize) + Sync),
    ) -> Result<(), ExperimentError> {
        let threads = crate::config::thread_count(threads, self.jobs.len());
        run_jobs(
            &self.jobs,
            threads,
            stop,
            |job| self.run_job(dir, job.index, stop).map(JobRun::into_outcome),
            on_done,
        )?;
        Ok(())
    }

    /// Merges the results in the plan directory `dir` into `results.md`, the CSV files and the figures there
    /// (as [`ExperimentResults::write`]).
    ///
    /// With every job done the files are those of the single-machine run of the same settings, byte for byte,
    /// and a `missing.txt` of an earlier partial report is removed. With jobs missing the report still writes
    /// what the jobs done give, `results.md` opening with a notice that it is partial and naming the missing
    /// jobs, and `missing.txt` lists them (index, condition, method, seed).
    ///
    /// # Errors
    ///
    /// Any error of [`Plan::collect`] or [`ExperimentResults::write`].
    pub fn report(&self, dir: &Path) -> Result<Report, ExperimentError> {
        let collected = self.collect(dir)?;
        let missing_path = dir.join(MISSING_FILE);
        let mut written = if collected.missing.is_empty() {
            match std::fs::remove_file(&missing_path) {
                Ok(()) => {}
                Err(error) if error.kind() == std::io::ErrorKind::NotFound => {}
                Err(error) => return Err(ExperimentError::io(&missing_path, error)),
            }
            collected.results.write(dir)?
        } else {
            let notice = format!(
                "> **Partial report**: {} of the plan's {} jobs have no result yet (jobs {}, also listed in \
                 `{MISSING_FILE}`); every table, CSV file and figure here covers only the jobs done. Run the \
                 missing jobs (`robot-client experiment run-job DIR --job N`) and `report` again.",
                collected.missing.len(),
                self.jobs.len(),
                job_ranges(&collected.missing)
            );
            let mut written = collected.results.write_with_notice(dir, Some(&notice))?;
            let mut list = String::from("job,condition,method,seed\n");
            for &index in &collected.missing {
                let job = &self.jobs[index];
                list.push_str(&format!(
                    "{index},{},{},{}\n",
                    job.condition_name,
                    job.method.name(),
                    job.seed
                ));
            }
            write_atomically(&missing_path, list.as_bytes())?;
            written.push(missing_path);
            written
        };
        written.sort();
        Ok(Report {
            written,
            missing: collected.missing,
            jobs: self.jobs.len(),
        })
    }
}

/// `indices` (ascending) as ranges: `0-2, 5, 7-9`.
#[must_use]
pub fn job_ranges(indices: &[usize]) -> String {
    let mut parts: Vec<String> = Vec::new();
    let mut i = 0;
    while i < indices.len() {
        let start = indices[i];
        let mut end = start;
        while i + 1 < indices.len() && indices[i + 1] == end + 1 {
            i += 1;
            end = indices[i];
        }
        parts.push(if start == end {
            start.to_string()
        } else {
            format!("{start}-{end}")
        });
        i += 1;
    }
    parts.join(", ")
}

/// Checks a file's `format`, `format_version` and `software_version` before its body is read, so that a
/// foreign or older file is refused for what it is rather than for a field it lacks.
fn check_header(value: &serde_json::Value, format: &str) -> Result<(), String> {
    let field = |name: &str| value.get(name).cloned().unwrap_or(serde_json::Value::Null);
    if field("format") != format {
        return Err(format!(
            "its format is {}, not \"{format}\"",
            field("format")
        ));
    }
    if field("format_version") != FORMAT_VERSION {
        return Err(format!(
            "its format version is {}, this software reads version {FORMAT_VERSION}",
            field("format_version")
        ));
    }
    if field("software_version") != SOFTWARE_VERSION {
        return Err(format!(
            "it was written by version {} of the software, this is version {SOFTWARE_VERSION}",
            field("software_version")
        ));
    }
    Ok(())
}

/// The fingerprint of a plan of `config` and `jobs`.
fn plan_fingerprint(config: &ExperimentConfig, jobs: &[Job]) -> Result<String, ExperimentError> {
    #[derive(Serialize)]
    struct Covered<'a> {
        format: &'a str,
        format_version: u32,
        software_version: &'a str,
        experiment: &'a ExperimentConfig,
        jobs: &'a [Job],
    }
    fingerprint_of(
        &Covered {
            format: PLAN_FORMAT,
            format_version: FORMAT_VERSION,
            software_version: SOFTWARE_VERSION,
            experiment: config,
            jobs,
        },
        Path::new(PLAN_FILE),
    )
}

/// The fingerprint of job `index`'s outcome.
fn result_fingerprint(index: usize, outcome: &SeedOutcome) -> Result<String, ExperimentError> {
    fingerprint_of(&(index, outcome), Path::new(JOBS_DIR))
}

/// FNV-1a (64 bits) over the compact JSON of `value`, as 16 hexadecimal digits (`what` names the file in an
/// error).
fn fingerprint_of(value: &impl Serialize, what: &Path) -> Result<String, ExperimentError> {
    let bytes = serde_json::to_vec(value).map_err(|error| ExperimentError::Plan {
        path: what.to_owned(),
        reason: format!("cannot serialise: {error}"),
    })?;
    Ok(robot_log::write::fnv1a64(&bytes))
}

/// Writes `bytes` to `path` through a temporary file in the same directory, synced and then renamed, so that
/// `path` is never seen half-written. The temporary name carries the process id and the time, so that two
/// writers (on two machines sharing the directory) never share one.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), ExperimentError> {
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
    let name = path
        .file_name()
        .map_or_else(|| "file".into(), |name| name.to_string_lossy().into_owned());
    // The clock only makes the temporary name unique; nothing written depends on it.
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |elapsed| elapsed.as_nanos());
    let temporary = dir.join(format!(".{name}.{}-{nanos}.tmp", std::process::id()));
    let result = (|| {
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temporary)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temporary, path)
    })();
    result.map_err(|error| {
        let _ = std::fs::remove_file(&temporary);
        ExperimentError::io(path, error)
    })
}
