//! A plan run by workers that share it: each worker takes the next job that has no result and that no other
//! worker holds, runs it, and goes on until none is left, the way `experiment`'s threads take the next job. Any
//! number of workers on any machines that share the plan directory divide the jobs between them as they go, so a
//! slow worker or one that starts late never leaves the others idle while it finishes a fixed share.
//!
//! A worker holds a job by an exclusive lock on `jobs/job-NNNNN.claim` (`flock` on Unix), which the system
//! releases when the worker's process ends, however it ends: a killed worker's job is free again at once, for a
//! worker still running or for the next one started. The claim file is removed once the job's result is there.
//! The lock only keeps workers from doing the same job twice; it is not what keeps a result whole (the result's
//! write through a rename is), so a filesystem whose locks do not reach every node costs duplicate work, never a
//! wrong result.

use std::fs::{File, OpenOptions, TryLockError};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::error::ExperimentError;
use crate::plan::{JOBS_DIR, Job, JobRun, Plan};
use robot_client::learning::StopFlag;

/// What one worker did with a plan.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct WorkerSummary {
    /// The jobs this worker ran, in the order it ran them.
    pub ran: Vec<usize>,
    /// The jobs that had a result when the worker came to them (done before, or meanwhile by another worker).
    pub done: usize,
    /// The jobs another worker held when this one last looked and that had no result yet: being run elsewhere
    /// (or, should that worker be killed, left to the next worker started).
    pub held_elsewhere: Vec<usize>,
}

impl Plan {
    /// Where the claim of job `index` is held in the plan directory `dir` (while a worker runs it).
    #[must_use]
    pub fn claim_path(dir: &Path, index: usize) -> PathBuf {
        dir.join(JOBS_DIR).join(format!("job-{index:05}.claim"))
    }

    /// Runs, as one of any number of workers sharing the plan in `dir`, every job that has no result and that no
    /// other worker holds, in the plan's order, telling `on_ran` about each job it ran and how long it took.
    ///
    /// After a pass over the plan in which it ran a job, the worker looks again at the jobs it found held: a
    /// worker killed meanwhile has freed its job. It stops after a pass that ran nothing, or once `stop` is
    /// requested (the job it runs then stops at its next run and is left, unclaimed, to the next worker).
    ///
    /// # Errors
    ///
    /// Any error of [`Plan::run_job`] or [`Plan::read_result`] (the worker stops at it; the results written
    /// stay), [`ExperimentError::Stopped`] when `stop` was requested before the plan was done, and
    /// [`ExperimentError::Claim`] when the plan's filesystem cannot lock a claim file.
    pub fn run_as_worker(
        &self,
        dir: &Path,
        stop: &StopFlag,
        on_ran: &mut dyn FnMut(&Job, Duration),
    ) -> Result<WorkerSummary, ExperimentError> {
        let mut summary = WorkerSummary::default();
        let mut pending: Vec<usize> = (0..self.jobs().len()).collect();
        loop {
            let mut held = Vec::new();
            let mut ran_any = false;
            for index in pending {
                if stop.is_requested() {
                    return Err(ExperimentError::Stopped);
                }
                if self.read_result(dir, index)?.is_some() {
                    summary.done += 1;
                    continue;
                }
                let Some(claim) = Claim::take(dir, index)? else {
                    held.push(index);
                    continue;
                };
                let started = Instant::now();
                match self.run_job(dir, index, stop)? {
                    JobRun::Ran(_) => {
                        summary.ran.push(index);
                        ran_any = true;
                        on_ran(self.job(index)?, started.elapsed());
                    }
                    // Finished by a worker that released its claim between this worker's look and its claim.
                    JobRun::AlreadyDone(_) => summary.done += 1,
                }
                claim.release();
            }
            if held.is_empty() || !ran_any {
                summary.held_elsewhere = held;
                return Ok(summary);
            }
            pending = held;
        }
    }
}

/// A worker's hold on one job: an exclusive lock on the job's claim file, released when this is dropped (or the
/// process ends).
struct Claim {
    file: File,
    path: PathBuf,
}

impl Claim {
    /// Claims job `index` of the plan in `dir`; `None` when another worker holds it.
    fn take(dir: &Path, index: usize) -> Result<Option<Claim>, ExperimentError> {
        let path = Plan::claim_path(dir, index);
        let file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(|error| ExperimentError::io(&path, error))?;
        match file.try_lock() {
            Ok(()) => Ok(Some(Claim { file, path })),
            Err(TryLockError::WouldBlock) => Ok(None),
            Err(TryLockError::Error(source)) => Err(ExperimentError::Claim { path, source }),
        }
    }

    /// Removes the claim file, its job's result being written, and then lets go of the lock. Removing it while
    /// holding the lock is safe: a worker that still opens the old file finds the result once it has the lock.
    fn release(self) {
        // A claim file left behind (a removal refused) is harmless: the next worker finds the result.
        let _ = std::fs::remove_file(&self.path);
        drop(self.file);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::tests::{fresh_dir, tiny_plan_config};

    /// Two workers at once on one plan: every job is run by exactly one of them, a job one of them found held is
    /// one the other ran, no claim file is left, and a third worker afterwards finds nothing to do.
    #[test]
    fn two_workers_share_a_plan_and_run_every_job_once() {
        let dir = fresh_dir("workers");
        let plan = Plan::new(&tiny_plan_config()).unwrap();
        plan.write(&dir).unwrap();
        let (first, second) = std::thread::scope(|scope| {
            let worker = || {
                scope.spawn(|| {
                    Plan::read(&dir)
                        .unwrap()
                        .run_as_worker(&dir, &StopFlag::default(), &mut |_, _| {})
                        .unwrap()
                })
            };
            let first = worker();
            let second = worker();
            (first.join().unwrap(), second.join().unwrap())
        });
        let mut ran: Vec<usize> = first.ran.iter().chain(&second.ran).copied().collect();
        ran.sort_unstable();
        assert_eq!(
            ran,
            (0..plan.jobs().len()).collect::<Vec<_>>(),
            "{first:?} {second:?}"
        );
        // A worker that ends while the other still runs a job says so: that job is the other's.
        assert!(
            first
                .held_elsewhere
                .iter()
                .all(|job| second.ran.contains(job))
        );
        assert!(
            second
                .held_elsewhere
                .iter()
                .all(|job| first.ran.contains(job))
        );
        assert!(plan.collect(&dir).unwrap().missing.is_empty());
        for index in 0..plan.jobs().len() {
            assert!(
                !Plan::claim_path(&dir, index).exists(),
                "claim of job {index} left"
            );
        }
        let third = plan
            .run_as_worker(&dir, &StopFlag::default(), &mut |_, _| {})
            .unwrap();
        assert_eq!(
            third,
            WorkerSummary {
                ran: Vec::new(),
                done: plan.jobs().len(),
                held_elsewhere: Vec::new(),
            }
        );
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A job another worker holds is left to it; once that worker is gone (its lock released, as when its process
    /// is killed, leaving its claim file behind) the next worker runs exactly that job.
    #[test]
    fn a_held_job_is_left_to_its_holder_and_run_once_the_holder_is_gone() {
        let dir = fresh_dir("held");
        let plan = Plan::new(&tiny_plan_config()).unwrap();
        plan.write(&dir).unwrap();
        let holder = Claim::take(&dir, 2).unwrap().unwrap();
        assert!(
            Claim::take(&dir, 2).unwrap().is_none(),
            "a second claim of a held job"
        );
        let mut reported = Vec::new();
        let summary = plan
            .run_as_worker(&dir, &StopFlag::default(), &mut |job, _| {
                reported.push(job.index)
            })
            .unwrap();
        let all_but_2: Vec<usize> = (0..plan.jobs().len()).filter(|&i| i != 2).collect();
        assert_eq!(summary.ran, all_but_2);
        assert_eq!(reported, all_but_2);
        assert_eq!(summary.held_elsewhere, vec![2]);
        assert_eq!(plan.collect(&dir).unwrap().missing, vec![2]);
        // The holder dies without a result: its lock goes with it, its claim file stays.
        drop(holder.file);
        assert!(Plan::claim_path(&dir, 2).exists());
        let next = plan
            .run_as_worker(&dir, &StopFlag::default(), &mut |_, _| {})
            .unwrap();
        assert_eq!(next.ran, vec![2]);
        assert_eq!(next.done, plan.jobs().len() - 1);
        assert!(plan.collect(&dir).unwrap().missing.is_empty());
        assert!(!Plan::claim_path(&dir, 2).exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    /// A worker that found a job held looks again after its pass: a holder gone meanwhile (here, while the worker
    /// ran the next job) has freed it, and the same worker runs it.
    #[test]
    fn a_worker_takes_a_job_whose_holder_left_during_its_pass() {
        let dir = fresh_dir("freed");
        let plan = Plan::new(&tiny_plan_config()).unwrap();
        plan.write(&dir).unwrap();
        let mut holder = Some(Claim::take(&dir, 2).unwrap().unwrap());
        let summary = plan
            .run_as_worker(&dir, &StopFlag::default(), &mut |job, _| {
                if job.index == 3 {
                    holder = None;
                }
            })
            .unwrap();
        let mut expected: Vec<usize> = (0..plan.jobs().len()).filter(|&i| i != 2).collect();
        expected.push(2);
        assert_eq!(summary.ran, expected);
        assert!(summary.held_elsewhere.is_empty());
        assert!(holder.is_none());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
