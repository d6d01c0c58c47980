//! `experiment`: the paper's experiments over many seeds with baselines; its flags, the run on this machine that
//! prints progress and the wall time, and the same experiment as a plan of jobs (`plan`, `run-job`, `report`,
//! `status`) for a cluster's scheduler.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result, bail};
use clap::{Args, Subcommand, ValueEnum};
use experiment::{
    Disturbance, ExperimentConfig, ExperimentError, Job, JobRun, MISSING_FILE, Method, PLAN_FILE,
    Plan, SeedOutcome, Tasks, job_ranges,
};
use robot_client::learning::StopFlag;
use robot_client::{LearningConfig, Schedule};

use crate::ga_args::GaArgs;
use crate::monitor_args::read_world;
use crate::signals::{StopOnSignal, StopSignal};

/// What `experiment` and `run-job` say they are doing when a signal stops them.
const STOPPING: &str =
    "stopping: no job starts, the jobs running stop at their next run and are redone next time";

/// `experiment`: with no subcommand, the whole experiment on this machine's cores (its plan, every job, the
/// report, into `--out`); with one, a step of the same experiment run as a plan of jobs.
#[derive(Debug, Args)]
pub(crate) struct ExperimentCommand {
    #[command(subcommand)]
    action: Option<ExperimentAction>,
    #[command(flatten)]
    args: ExperimentArgs,
}

/// The steps of an experiment run as a plan of independent jobs (a Slurm job array, GNU parallel, …).
#[derive(Debug, Subcommand)]
enum ExperimentAction {
    /// Write the plan of the experiment the flags describe into `--out` (plan.json: every job with its full
    /// settings and seed), and run nothing.
    #[command(allow_negative_numbers = true)]
    Plan(Box<ExperimentArgs>),
    /// Run one job of a plan (one learning and its tests), with --jobs-per-task the jobs of one array task one
    /// after the other, or with --worker every job no other worker holds, and write each result into DIR/jobs/;
    /// a job already done is skipped.
    RunJob(RunJobArgs),
    /// Merge the plan's job results into results.md, the CSV files and the figures in DIR; with jobs missing, write
    /// what there is, marked partial, list the missing jobs and fail.
    Report(PlanDirArgs),
    /// Print the plan's number of jobs, how many are done and which are missing (with --jobs-per-task, also the
    /// number of array tasks and those that hold a missing job).
    Status(StatusArgs),
}

/// The flags of `experiment run-job`.
#[derive(Debug, Args)]
struct RunJobArgs {
    /// The plan directory (written by `experiment plan`).
    #[arg(value_name = "DIR")]
    dir: PathBuf,
    /// The job's index, 0 to the number of jobs − 1 [default: the SLURM_ARRAY_TASK_ID environment variable].
    #[arg(long, value_name = "N", conflicts_with_all = ["jobs_per_task", "task", "worker"])]
    job: Option<usize>,
    /// Run an array task of at most K jobs instead of one job: the plan's N jobs make M = ⌈N / K⌉ tasks, and
    /// task T runs jobs T, T + M, T + 2M, … one after the other (1: task T is job T).
    #[arg(long, value_name = "K", conflicts_with = "worker")]
    jobs_per_task: Option<usize>,
    /// The task's index, 0 to M − 1 [default: the SLURM_ARRAY_TASK_ID environment variable].
    #[arg(long, value_name = "T", requires = "jobs_per_task")]
    task: Option<usize>,
    /// Run as one of any number of workers sharing the plan (on this machine or on any that shares DIR): take
    /// the next job that has no result and that no other worker holds (a lock on DIR/jobs/job-N.claim, released
    /// when the worker ends, however it ends), run it, and go on until none is left.
    #[arg(long)]
    worker: bool,
    /// No progress line.
    #[arg(long, short)]
    quiet: bool,
}

/// A plan directory.
#[derive(Debug, Args)]
struct PlanDirArgs {
    /// The plan directory (written by `experiment plan`).
    #[arg(value_name = "DIR")]
    dir: PathBuf,
}

/// The flags of `experiment status`.
#[derive(Debug, Args)]
struct StatusArgs {
    /// The plan directory (written by `experiment plan`).
    #[arg(value_name = "DIR")]
    dir: PathBuf,
    /// Also print the array tasks of at most K jobs (as `run-job --jobs-per-task K` runs them): how many, and
    /// which hold a job without a result.
    #[arg(long, value_name = "K")]
    jobs_per_task: Option<usize>,
}

/// The environment variable a Slurm array task's index comes in.
const ARRAY_TASK_ID: &str = "SLURM_ARRAY_TASK_ID";

/// A schedule of the experiment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum ExperimentSchedule {
    /// The paper's embodied evolution: ball-chasing and position-reaching runs alternate, both learned.
    Alternating,
    /// The robot and the ball placed at random before each run, both behaviours learned.
    Episodic,
}

/// The flags of `experiment`; a flag left out takes the library's default (the paper's setting).
#[derive(Debug, Args)]
pub(crate) struct ExperimentArgs {
    /// The output directory (plan.json, jobs/, results.md, generations.csv, seeds.csv, figures/, timing.txt).
    #[arg(long, default_value = "results", value_name = "DIR")]
    out: PathBuf,
    /// Seeds per method and condition.
    #[arg(long, default_value_t = 10, value_name = "N")]
    seeds: usize,
    /// The first seed (seeds first, first+1, …; each seeds a learning's client and world).
    #[arg(long, default_value_t = 1, value_name = "N")]
    first_seed: u64,
    #[command(flatten)]
    ga: GaArgs,
    /// A schedule to run (repeat for several; default both).
    #[arg(long = "schedule", value_enum, value_name = "SCHEDULE")]
    schedules: Vec<ExperimentSchedule>,
    /// A method to compare: ga, ga_tournament, random_search, hand_written (repeat for several; default all).
    #[arg(long = "method", value_name = "METHOD")]
    methods: Vec<Method>,
    /// Leave out the robustness study (the conditions with raised noise).
    #[arg(long)]
    no_robustness: bool,
    /// Robustness study: the monitor's position noise, std per axis in mm.
    #[arg(long, default_value_t = Disturbance::default().camera_position_std_mm, value_name = "MM")]
    camera_noise_mm: f64,
    /// Robustness study: the monitor's heading noise, std in degrees.
    #[arg(long, default_value_t = Disturbance::default().camera_heading_std_deg, value_name = "DEG")]
    camera_heading_noise_deg: f64,
    /// Robustness study: the probability of a missed detection per object and monitor frame.
    #[arg(long, default_value_t = Disturbance::default().miss_probability, value_name = "P")]
    miss_probability: f64,
    /// Robustness study: the probability of a slip per control period.
    #[arg(long, default_value_t = Disturbance::default().slip_probability, value_name = "P")]
    slip_probability: f64,
    /// Robustness study: the probability that the robot's own camera misses a ball in view, per control period.
    #[arg(long, default_value_t = Disturbance::default().ball_miss_probability, value_name = "P")]
    ball_miss_probability: f64,
    /// The world the learnings and tests run in (JSON, the `sim::WorldConfig` shape), e.g.
    /// `worlds/real-robot.json` [default: the simulator's nominal world].
    #[arg(long, value_name = "FILE")]
    world: Option<PathBuf>,
    /// Random test starts per best controller.
    #[arg(long, default_value_t = 100, value_name = "N")]
    test_starts: usize,
    /// Choose the tested controller on N validation starts (not the paper's rule): of every generation's best
    /// individual, the one with the best mean fitness from them; 0 tests the learning's best-scoring individual.
    #[arg(long, default_value_t = 0, value_name = "N")]
    validation_starts: usize,
    /// Contestants per tournament (ga_tournament).
    #[arg(long, default_value_t = 2, value_name = "N")]
    tournament_size: usize,
    /// Worker threads (default: every core).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// No progress lines.
    #[arg(long, short)]
    quiet: bool,
}

impl ExperimentArgs {
    fn config(&self) -> Result<ExperimentConfig> {
        let defaults = ExperimentConfig::default();
        let world = match &self.world {
            Some(path) => read_world(path)?,
            None => defaults.world.clone(),
        };
        let learning = self.ga.apply(LearningConfig::default());
        let schedules = if self.schedules.is_empty() {
            defaults.schedules.clone()
        } else {
            self.schedules
                .iter()
                .map(|schedule| match schedule {
                    ExperimentSchedule::Alternating => Schedule::Alternating,
                    ExperimentSchedule::Episodic => Schedule::Episodic { behaviour: None },
                })
                .collect()
        };
        Ok(ExperimentConfig {
            seeds: self.seeds,
            first_seed: self.first_seed,
            learning,
            world,
            schedules,
            methods: if self.methods.is_empty() {
                defaults.methods.clone()
            } else {
                self.methods.clone()
            },
            disturbance: (!self.no_robustness).then_some(Disturbance {
                camera_position_std_mm: self.camera_noise_mm,
                camera_heading_std_deg: self.camera_heading_noise_deg,
                miss_probability: self.miss_probability,
                slip_probability: self.slip_probability,
                ball_miss_probability: self.ball_miss_probability,
            }),
            test_starts: self.test_starts,
            validation_starts: self.validation_starts,
            tournament_size: self.tournament_size,
            threads: self.threads.unwrap_or(0),
            ..defaults
        })
    }
}

/// Runs `experiment` as its subcommand (or its absence) asks; gives the signal that stopped it, if one did (the
/// jobs it finished kept).
pub(crate) fn run(command: &ExperimentCommand) -> Result<Option<StopSignal>> {
    match &command.action {
        None => run_here(&command.args),
        Some(ExperimentAction::Plan(args)) => write_plan(args).map(|()| None),
        Some(ExperimentAction::RunJob(args)) => run_job(args),
        Some(ExperimentAction::Report(args)) => report(&args.dir).map(|()| None),
        Some(ExperimentAction::Status(args)) => status(args).map(|()| None),
    }
}

/// The signal that stopped a run of the plan in `dir` that ended in `result`, saying so and what is kept; `None`
/// when it was not stopped (its error, if any, is passed on).
fn stopped_by(
    result: Result<()>,
    signals: &StopOnSignal,
    dir: &Path,
    continue_with: &str,
) -> Result<Option<StopSignal>> {
    let Err(error) = result else {
        return Ok(None);
    };
    let stopped = error
        .chain()
        .any(|cause| matches!(cause.downcast_ref(), Some(ExperimentError::Stopped)));
    match signals.received() {
        Some(signal) if stopped => {
            let plan = Plan::read(dir)?;
            let missing = plan.collect(dir)?.missing.len();
            outln!(
                "stopped on {}: {} of the plan's {} jobs are done, their results kept in {}; {continue_with}",
                signal.name(),
                plan.jobs().len() - missing,
                plan.jobs().len(),
                dir.join(experiment::JOBS_DIR).display()
            );
            Ok(Some(signal))
        }
        _ => Err(error),
    }
}

/// Runs the whole experiment on this machine: writes its plan into `--out`, runs every job on the local cores,
/// writes the report and prints where it is and how long it took. Over the plan of the same settings left by a
/// run that did not finish (no `timing.txt`), it runs only the jobs without a result.
fn run_here(args: &ExperimentArgs) -> Result<Option<StopSignal>> {
    let signals = StopOnSignal::install(STOPPING)?;
    let config = args.config()?;
    let plan = Plan::new(&config)?;
    let resumed = unfinished_run(&args.out, &plan)?;
    if resumed.is_none() {
        refuse_used_output(&args.out, "experiment")?;
        plan.write(&args.out)?;
    }
    let conditions = config.conditions();
    let started = Instant::now();
    let quiet = args.quiet;
    let progress = |outcome: &SeedOutcome, done: usize, total: usize| {
        if !quiet {
            eprintln!(
                "[{done:>4}/{total}] {:.0} s: {} {} seed {} done",
                started.elapsed().as_secs_f64(),
                conditions[outcome.condition].name(),
                outcome.method.name(),
                outcome.seed
            );
        }
    };
    let ran = plan.run_locally(&args.out, config.threads, &signals.flag(), &progress);
    let continue_with = "the same command continues with the rest";
    if let Some(signal) = stopped_by(ran.map_err(Into::into), &signals, &args.out, continue_with)? {
        return Ok(Some(signal));
    }
    let elapsed = started.elapsed().as_secs_f64();
    let report = plan.report(&args.out)?;
    if !report.missing.is_empty() {
        bail!(
            "jobs {} of the plan in {} have no result after the run",
            job_ranges(&report.missing),
            args.out.display()
        );
    }
    let threads = if config.threads == 0 {
        std::thread::available_parallelism().map_or(1, std::num::NonZero::get)
    } else {
        config.threads
    };
    let timing = args.out.join("timing.txt");
    std::fs::write(
        &timing,
        format!(
            "{} learnings ({} conditions × {} methods × {} seeds) and their tests took {elapsed:.1} s of wall time \
             on {threads} worker threads{}\n",
            report.jobs,
            conditions.len(),
            config.methods.len(),
            config.seeds,
            resumed.map_or_else(String::new, |done| format!(
                " (resumed: {done} of them were done before)"
            ))
        ),
    )
    .with_context(|| format!("cannot write {}", timing.display()))?;
    let results = args.out.join("results.md");
    let table = robot_client::read_bounded(&results, "a results table")?;
    outln!("{table}");
    outln!(
        "{} files written to {} in {elapsed:.1} s (wall time, {threads} threads), beside the plan and its {} job \
         results",
        report.written.len() + 1,
        args.out.display(),
        report.jobs
    );
    Ok(signals.nothing_left_to_save())
}

/// With `out` holding the plan of `plan`'s settings from a run that did not finish (it has no `timing.txt`), the
/// number of its jobs done; `None` when `out` holds no plan or a finished run (which [`refuse_used_output`]
/// then refuses).
fn unfinished_run(out: &Path, plan: &Plan) -> Result<Option<usize>> {
    if !out.join(PLAN_FILE).exists() || out.join("timing.txt").exists() {
        return Ok(None);
    }
    let existing = Plan::read(out)?;
    if existing != *plan {
        bail!(
            "{} holds the plan of other settings: give a new directory, or finish that plan with `experiment \
             run-job` and `experiment report`",
            out.display()
        );
    }
    let missing = existing.collect(out)?.missing.len();
    Ok(Some(plan.jobs().len() - missing))
}

/// `experiment plan`: writes the plan into `--out` and says how to run it.
fn write_plan(args: &ExperimentArgs) -> Result<()> {
    if args.threads.is_some() {
        anyhow::bail!(
            "`experiment plan` runs no job, so --threads means nothing to it: give it to `experiment` itself, or \
             run the jobs with `run-job`"
        );
    }
    let plan = Plan::new(&args.config()?)?;
    refuse_used_output(&args.out, "experiment")?;
    let path = plan.write(&args.out)?;
    let jobs = plan.jobs().len();
    if args.quiet {
        return Ok(());
    }
    outln!(
        "{jobs} jobs planned in {}; run each with `robot-client experiment run-job {} --job N` (N = 0 … {}), \
         then `robot-client experiment report {}`",
        path.display(),
        args.out.display(),
        jobs - 1,
        args.out.display()
    );
    Ok(())
}

/// A job's or a task's index (`what`, with its flag `flag`): the flag's value, or the Slurm array task's.
fn array_index(given: Option<usize>, what: &str, flag: &str) -> Result<usize> {
    if let Some(index) = given {
        return Ok(index);
    }
    match std::env::var(ARRAY_TASK_ID) {
        Ok(text) => text.trim().parse().with_context(|| {
            format!("{ARRAY_TASK_ID} is `{text}`, not a {what} index (a whole number from 0)")
        }),
        Err(std::env::VarError::NotPresent) => bail!(
            "which {what}? give {flag}, or run it as a Slurm array task (which sets {ARRAY_TASK_ID})"
        ),
        Err(std::env::VarError::NotUnicode(_)) => bail!("{ARRAY_TASK_ID} is not a {what} index"),
    }
}

/// `experiment run-job`: runs one job of a plan, or one array task's jobs in turn, skipping those done. A task
/// stops at its first failing job (the results written stay; the rest run when the task is run again).
fn run_job(args: &RunJobArgs) -> Result<Option<StopSignal>> {
    let signals = StopOnSignal::install(STOPPING)?;
    let stop = signals.flag();
    let ran = if args.worker {
        run_worker(&args.dir, &stop, args.quiet)
    } else if let Some(jobs_per_task) = args.jobs_per_task {
        run_task(args, jobs_per_task, &stop)
    } else {
        let index = array_index(args.job, "job", "--job N")?;
        let plan = Plan::read(&args.dir)?;
        run_one_job(&plan, &args.dir, index, &stop, args.quiet)
    };
    let continue_with = "the same command runs the rest";
    if let Some(signal) = stopped_by(ran, &signals, &args.dir, continue_with)? {
        return Ok(Some(signal));
    }
    Ok(signals.nothing_left_to_save())
}

/// `experiment run-job --jobs-per-task K`: the jobs of one array task, one after the other.
fn run_task(args: &RunJobArgs, jobs_per_task: usize, stop: &StopFlag) -> Result<()> {
    let task = array_index(args.task, "task", "--task T")?;
    let plan = Plan::read(&args.dir)?;
    let tasks = Tasks::new(plan.jobs().len(), jobs_per_task)?;
    for index in tasks.jobs_of(task)? {
        run_one_job(&plan, &args.dir, index, stop, args.quiet)
            .with_context(|| format!("task {task} of {} stopped at job {index}", tasks.count()))?;
    }
    Ok(())
}

/// `experiment run-job --worker`: runs the jobs of the plan in `dir` that no other worker holds until none is
/// left, saying what each took and, at the end, what was left to other workers.
fn run_worker(dir: &Path, stop: &StopFlag, quiet: bool) -> Result<()> {
    let plan = Plan::read(dir)?;
    let jobs = plan.jobs().len();
    let summary = plan.run_as_worker(dir, stop, &mut |job, took| {
        if !quiet {
            outln!("{}", job_done(job, jobs, dir, took));
        }
    })?;
    if !quiet {
        let held = if summary.held_elsewhere.is_empty() {
            String::new()
        } else {
            format!(
                "; jobs {} were being run by other workers",
                job_ranges(&summary.held_elsewhere)
            )
        };
        outln!(
            "worker done: ran {} of the plan's {jobs} jobs, {} were done by others or before{held}",
            summary.ran.len(),
            summary.done
        );
    }
    Ok(())
}

/// Runs job `index` of `plan` (in `dir`), unless it is done, and says so unless `quiet`.
fn run_one_job(plan: &Plan, dir: &Path, index: usize, stop: &StopFlag, quiet: bool) -> Result<()> {
    let job = plan.job(index)?;
    let jobs = plan.jobs().len();
    let started = Instant::now();
    let run = plan.run_job(dir, index, stop)?;
    if !quiet {
        match run {
            JobRun::Ran(_) => outln!("{}", job_done(job, jobs, dir, started.elapsed())),
            JobRun::AlreadyDone(_) => {
                outln!("{} was already done; nothing ran", job_name(job, jobs));
            }
        }
    }
    Ok(())
}

/// A job of a plan of `jobs` jobs as the progress lines name it: `job 3 of 160 (episodic ga seed 4)`.
fn job_name(job: &Job, jobs: usize) -> String {
    format!(
        "job {} of {jobs} ({} {} seed {})",
        job.index,
        job.condition_name,
        job.method.name(),
        job.seed
    )
}

/// The progress line of a job of the plan in `dir` that ran and took `took`: its name, its time, its result file.
fn job_done(job: &Job, jobs: usize, dir: &Path, took: std::time::Duration) -> String {
    format!(
        "{} done in {:.1} s (wall time): {}",
        job_name(job, jobs),
        took.as_secs_f64(),
        Plan::result_path(dir, job.index).display()
    )
}

/// `experiment report`: merges the results there are; fails, after writing them, when jobs are missing.
fn report(dir: &Path) -> Result<()> {
    let plan = Plan::read(dir)?;
    let report = plan.report(dir)?;
    if report.missing.is_empty() {
        outln!(
            "the report of all {} jobs is in {} ({} files)",
            report.jobs,
            dir.join("results.md").display(),
            report.written.len()
        );
        Ok(())
    } else {
        bail!(
            "partial report: {} of {} jobs have no result (jobs {}, listed in {}); what the others give is in {}, \
             marked partial",
            report.missing.len(),
            report.jobs,
            job_ranges(&report.missing),
            dir.join(MISSING_FILE).display(),
            dir.join("results.md").display()
        )
    }
}

/// `experiment status`: the plan's jobs, those done, those missing, one `name value` line each; with
/// `--jobs-per-task`, then its tasks and those holding a missing job (`missing_tasks`, in the same ranges, which
/// are Slurm's `--array` syntax once the spaces are gone).
fn status(args: &StatusArgs) -> Result<()> {
    let dir = &args.dir;
    let plan = Plan::read(dir)?;
    let jobs = plan.jobs().len();
    let tasks = args
        .jobs_per_task
        .map(|per_task| Tasks::new(jobs, per_task))
        .transpose()?;
    let collected = plan.collect(dir)?;
    outln!("plan {}", dir.join(PLAN_FILE).display());
    outln!("jobs {jobs}");
    outln!("done {}", jobs - collected.missing.len());
    outln!("missing {}", job_ranges(&collected.missing));
    if let Some(tasks) = tasks {
        outln!("tasks {}", tasks.count());
        outln!(
            "missing_tasks {}",
            job_ranges(&tasks.tasks_of(&collected.missing))
        );
    }
    Ok(())
}

/// Refuses an output directory that exists and is not empty (or is not a directory), before hours of work rather
/// than after: the experiments never overwrite results (`what` names the command in the message).
pub(crate) fn refuse_used_output(out: &std::path::Path, what: &str) -> Result<()> {
    let used =
        out.exists() && std::fs::read_dir(out).map_or(true, |mut entries| entries.next().is_some());
    if used {
        anyhow::bail!(
            "{} is not a new or empty directory: give a new one (the {what} experiment does not overwrite results)",
            out.display()
        );
    }
    Ok(())
}
