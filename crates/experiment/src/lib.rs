//! The paper's simulated experiments (section 4.3) reproduced over many seeds, with baselines: the learning of
//! ball-chasing and position-reaching by the paper's GA, by the GA with tournament selection, by random search
//! over the consequents and by a hand-written FLC, on the same evaluation budget, the same seeds and the same
//! test starts, under the alternating and the episodic schedule, with the monitor's and the walk's troubles at
//! their defaults and raised (a robustness study).
//!
//! Every learning of one method, condition and seed is a job: a [`Learner`](robot_client::Learner) over the in-process [`LocalLink`](robot_client::LocalLink) of
//! a world of its own, followed by tests of its best controller from the same seeded random starts
//! ([`test_controller`](robot_client::test_controller)). The jobs run on `std::thread::available_parallelism` worker threads. The in-process link
//! is used rather than an embedded server over TCP because it runs the very same learning loop (the robot reaches
//! the world only through its [`Body`](robot_client::Body) and [`Monitor`](robot_client::Monitor) traits) about four times
//! faster (no lockstep round trip per control period, see `BENCHMARKS.md`), and needs no port per worker; the TCP
//! path is covered by the end-to-end tests. Each job depends only on its seeds, so the results do not depend on
//! the number of threads or their timing.
//!
//! [`ExperimentResults::write`] writes `results.md` (the table, with a Mann–Whitney U test of the GA against
//! random search), `generations.csv` (per generation, the mean across seeds and its spread), `seeds.csv` (one line
//! per learning) and the figures (`figures/`).
//!
//! The same experiment also runs as a [`Plan`] of independent jobs (one learning and its tests each), written to
//! a directory, run one job at a time by any machine that shares it (a Slurm job array), and merged by
//! [`Plan::report`] into the very same files; workers sharing the directory can also divide its jobs as they
//! go ([`Plan::run_as_worker`]).

pub mod calibration;
mod config;
mod error;
mod figures;
mod mann_whitney;
mod outcome;
mod plan;
mod report;
mod run;
mod tasks;
#[cfg(test)]
mod tests;
pub mod transfer;
mod worker;

pub use self::config::{
    Condition, Disturbance, ExperimentConfig, MAX_SEEDS, MAX_TEST_STARTS, Method,
};
pub use self::error::ExperimentError;
pub use self::mann_whitney::MannWhitney;
pub use self::outcome::{BehaviourOutcome, ExperimentResults, RunEnds, SeedOutcome};
pub use self::plan::{
    Collected, JOBS_DIR, Job, JobRun, MISSING_FILE, PLAN_FILE, Plan, Report, job_ranges,
};
pub use self::report::{median, median_range};
pub use self::run::run_experiment;
pub use self::tasks::Tasks;
pub use self::worker::WorkerSummary;
