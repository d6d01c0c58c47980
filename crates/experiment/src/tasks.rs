//! A plan's jobs grouped into array tasks: with at most K jobs per task a plan of N jobs is M = ⌈N / K⌉ tasks,
//! and task t runs jobs t, t + M, t + 2M, … (strided, not contiguous: the jobs are ordered by condition and
//! method, so a strided task holds a mix of them and the tasks take about the same time). Every job is in exactly
//! one task, every task holds ⌊N / M⌋ or ⌈N / M⌉ jobs, and K = 1 is one job per task (task t is job t).
//!
//! A scheduler's task is only a way to start several jobs at once: each job still writes its own result, so
//! which K ran a job does not matter to its result, and a plan may be run with one K and resubmitted with another.

use crate::error::ExperimentError;

/// A plan's jobs as array tasks of at most a given number of jobs each; built valid (at least one job per task).
///
/// # Examples
///
/// ```
/// use experiment::Tasks;
///
/// let tasks = Tasks::new(10, 4).unwrap();
/// assert_eq!(tasks.count(), 3);
/// assert_eq!(tasks.jobs_of(0).unwrap(), [0, 3, 6, 9]);
/// assert_eq!(tasks.jobs_of(2).unwrap(), [2, 5, 8]);
/// assert_eq!(tasks.task_of(7), 1);
/// assert!(Tasks::new(10, 0).is_err());
/// assert!(tasks.jobs_of(3).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tasks {
    jobs: usize,
    tasks: usize,
}

impl Tasks {
    /// The tasks of a plan of `jobs` jobs with at most `jobs_per_task` jobs each (more than the plan has is one
    /// task of every job).
    ///
    /// # Errors
    ///
    /// [`ExperimentError::InvalidConfig`] for 0 jobs per task or a plan of no jobs.
    pub fn new(jobs: usize, jobs_per_task: usize) -> Result<Tasks, ExperimentError> {
        if jobs_per_task == 0 {
            return Err(ExperimentError::InvalidConfig {
                field: "jobs-per-task",
                reason: "a task runs at least one job (1: one job per task)".into(),
            });
        }
        if jobs == 0 {
            return Err(ExperimentError::InvalidConfig {
                field: "jobs-per-task",
                reason: "the plan has no jobs to group into tasks".into(),
            });
        }
        Ok(Tasks {
            jobs,
            tasks: jobs.div_ceil(jobs_per_task),
        })
    }

    /// How many tasks: the size of the job array (`--array=0-(count − 1)`).
    #[must_use]
    pub fn count(self) -> usize {
        self.tasks
    }

    /// The jobs of task `task`, ascending.
    ///
    /// # Errors
    ///
    /// [`ExperimentError::TaskOutOfRange`] beyond the last task.
    pub fn jobs_of(self, task: usize) -> Result<Vec<usize>, ExperimentError> {
        if task >= self.tasks {
            return Err(ExperimentError::TaskOutOfRange {
                task,
                tasks: self.tasks,
                jobs: self.jobs,
            });
        }
        Ok((task..self.jobs).step_by(self.tasks).collect())
    }

    /// The task that runs job `job` (of a plan of as many jobs as these tasks were made for).
    #[must_use]
    pub fn task_of(self, job: usize) -> usize {
        job % self.tasks
    }

    /// The tasks that run any of `jobs`, ascending and each once: what to resubmit when those jobs are missing.
    #[must_use]
    pub fn tasks_of(self, jobs: &[usize]) -> Vec<usize> {
        let mut tasks: Vec<usize> = jobs.iter().map(|&job| self.task_of(job)).collect();
        tasks.sort_unstable();
        tasks.dedup();
        tasks
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// For plans of every size up to 40 and every K up to beyond the plan: every job is in exactly one task,
    /// the task `task_of` names, the tasks are ⌈N / K⌉, none holds more than K jobs and their sizes differ by
    /// at most one.
    #[test]
    fn every_job_is_in_exactly_one_task_of_at_most_k_jobs() {
        for jobs in 1..=40 {
            for per_task in 1..=jobs + 2 {
                let tasks = Tasks::new(jobs, per_task).unwrap();
                assert_eq!(
                    tasks.count(),
                    jobs.div_ceil(per_task),
                    "{jobs} jobs, K {per_task}"
                );
                let mut seen = vec![0; jobs];
                let mut sizes = Vec::new();
                for task in 0..tasks.count() {
                    let of_task = tasks.jobs_of(task).unwrap();
                    assert!(of_task.windows(2).all(|pair| pair[0] < pair[1]));
                    for &job in &of_task {
                        seen[job] += 1;
                        assert_eq!(tasks.task_of(job), task);
                    }
                    sizes.push(of_task.len());
                }
                assert!(
                    seen.iter().all(|&count| count == 1),
                    "{jobs} jobs, K {per_task}: {seen:?}"
                );
                let (smallest, largest) =
                    (sizes.iter().min().unwrap(), sizes.iter().max().unwrap());
                assert!(
                    *smallest >= 1 && *largest <= per_task,
                    "{jobs} jobs, K {per_task}: {sizes:?}"
                );
                assert!(
                    largest - smallest <= 1,
                    "{jobs} jobs, K {per_task}: {sizes:?}"
                );
            }
        }
    }

    #[test]
    fn one_job_per_task_is_task_t_for_job_t() {
        let tasks = Tasks::new(5, 1).unwrap();
        assert_eq!(tasks.count(), 5);
        for job in 0..5 {
            assert_eq!(tasks.jobs_of(job).unwrap(), [job]);
        }
    }

    /// The default experiment's 160 jobs in tasks of 20: eight tasks, the first of jobs 0, 8, …, 152.
    #[test]
    fn tasks_are_strided_over_the_plan() {
        let tasks = Tasks::new(160, 20).unwrap();
        assert_eq!(tasks.count(), 8);
        assert_eq!(
            tasks.jobs_of(0).unwrap(),
            (0..160).step_by(8).collect::<Vec<_>>()
        );
        assert_eq!(tasks.jobs_of(7).unwrap().last(), Some(&159));
        assert_eq!(Tasks::new(7, 3).unwrap().jobs_of(2).unwrap(), [2, 5]);
    }

    #[test]
    fn no_jobs_per_task_and_an_empty_plan_are_refused() {
        for (jobs, per_task) in [(10, 0), (0, 1), (0, 0)] {
            let error = Tasks::new(jobs, per_task).unwrap_err();
            assert!(
                matches!(
                    error,
                    ExperimentError::InvalidConfig {
                        field: "jobs-per-task",
                        ..
                    }
                ),
                "{jobs} jobs, K {per_task}: {error}"
            );
        }
    }

    #[test]
    fn a_task_beyond_the_last_is_an_error_naming_the_range() {
        let tasks = Tasks::new(10, 4).unwrap();
        for task in [3, 4, usize::MAX] {
            let error = tasks.jobs_of(task).unwrap_err();
            assert!(
                matches!(error, ExperimentError::TaskOutOfRange { task: t, tasks: 3, jobs: 10 } if t == task),
                "{error}"
            );
        }
        assert_eq!(
            tasks.jobs_of(3).unwrap_err().to_string(),
            "task 3 is out of range: the plan's 10 jobs make tasks 0 to 2"
        );
    }

    #[test]
    fn the_tasks_of_missing_jobs_are_each_named_once() {
        let tasks = Tasks::new(10, 4).unwrap();
        assert_eq!(tasks.tasks_of(&[]), Vec::<usize>::new());
        assert_eq!(tasks.tasks_of(&[9, 0, 3, 4]), [0, 1]);
        assert_eq!(tasks.tasks_of(&[1, 2, 5, 8]), [1, 2]);
    }
}
