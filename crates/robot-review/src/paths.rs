//! The paths of the runs a review can draw, kept while the log streams by. A pose waits, with the others of the
//! last stretch of the log, until the run it belongs to ends (its `/learning/run` message); then only the paths
//! of the runs the review may draw stay: each behaviour's default run (its last closed generation's best
//! individual, its last run; before any generation closed, the best run so far) and the runs asked for. So the
//! poses held are at most a generation's paths and the last [`MAX_RUN_TIME_S`] of the log, whatever the file's
//! size. A log already held in memory keeps every run's path instead.

use std::collections::{BTreeMap, VecDeque};

use nalgebra::Point2;
use robot_client::learning::MAX_RUN_TIME_S;
use sim::Pose;

use crate::choice::RunChoice;
use robot_log::schema::{GenerationMessage, RunMessage};

/// The poses logged during one scored run, from its start to its end time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct RunPath {
    /// The run's start time (ns, the simulation clock).
    pub start_time_ns: u64,
    /// The run's end time (ns).
    pub end_time_ns: u64,
    /// The robot's true poses with their times (ns).
    pub truth_robot: Vec<(u64, Pose)>,
    /// The ball's true positions with their times (ns).
    pub truth_ball: Vec<(u64, Point2<f64>)>,
    /// The robot's poses as the monitor reported them, with their times (ns).
    pub monitor_robot: Vec<(u64, Pose)>,
    /// The ball's positions as the monitor reported them, with their times (ns).
    pub monitor_ball: Vec<(u64, Point2<f64>)>,
}

impl RunPath {
    /// Whether this is the path of `run` (the same start and end time: runs never overlap).
    #[must_use]
    pub fn is_of(&self, run: &RunMessage) -> bool {
        self.start_time_ns == run.start_time_ns && self.end_time_ns == run.end_time_ns
    }
}

/// The poses no run has claimed yet, in log-time order.
#[derive(Debug, Default)]
struct Pending {
    truth_robot: VecDeque<(u64, Pose)>,
    truth_ball: VecDeque<(u64, Point2<f64>)>,
    monitor_robot: VecDeque<(u64, Pose)>,
    monitor_ball: VecDeque<(u64, Point2<f64>)>,
}

/// The poses of `pending` from `start` to `end`: those before `end` are moved out of it, those at `end` copied,
/// as the next run may start at the very time this one ended.
fn claim<T: Copy>(pending: &mut VecDeque<(u64, T)>, start: u64, end: u64) -> Vec<(u64, T)> {
    let mut claimed = Vec::new();
    while pending.front().is_some_and(|(time, _)| *time < end) {
        let (time, pose) = pending.pop_front().expect("a front");
        if time >= start {
            claimed.push((time, pose));
        }
    }
    claimed.extend(
        pending
            .iter()
            .take_while(|(time, _)| *time == end && end >= start),
    );
    claimed
}

/// Drops the poses of `pending` logged before `oldest`.
fn forget<T>(pending: &mut VecDeque<(u64, T)>, oldest: u64) {
    while pending.front().is_some_and(|(time, _)| *time < oldest) {
        pending.pop_front();
    }
}

/// What one behaviour's runs leave to draw.
#[derive(Debug, Default)]
struct BehaviourPaths {
    /// The last run of each individual of the generations not closed yet, by generation and individual.
    open: BTreeMap<(usize, usize), RunPath>,
    /// Once a generation closed: the last run of the best individual of the last one closed, if the log has it.
    closed: Option<Option<RunPath>>,
    /// The best run so far (the last of the best, as [`Review::default_run`](crate::Review::default_run) picks it), with its fitness.
    best: Option<(f64, RunPath)>,
}

/// Which runs' paths a review keeps.
#[derive(Debug, Clone, Copy)]
pub(super) enum Keep<'a> {
    /// Each behaviour's default run and the last run of each individual chosen.
    Drawn(&'a [RunChoice]),
    /// Every run's.
    All,
}

/// Keeps the paths a review may draw as the poses, runs and generations stream by.
#[derive(Debug)]
pub(super) struct PathKeeper {
    /// The runs asked for, besides the default ones.
    chosen: Vec<RunChoice>,
    /// Every run's path, when all are kept.
    all: Option<Vec<RunPath>>,
    pending: Pending,
    /// By behaviour name.
    behaviours: BTreeMap<String, BehaviourPaths>,
    /// The last run of each chosen individual, by its place in `chosen`.
    chosen_paths: BTreeMap<usize, RunPath>,
}

impl PathKeeper {
    /// A keeper of the paths `keep` says.
    pub(super) fn new(keep: Keep<'_>) -> Self {
        let (chosen, all) = match keep {
            Keep::Drawn(chosen) => (chosen.to_vec(), None),
            Keep::All => (Vec::new(), Some(Vec::new())),
        };
        PathKeeper {
            chosen,
            all,
            pending: Pending::default(),
            behaviours: BTreeMap::new(),
            chosen_paths: BTreeMap::new(),
        }
    }

    /// Forgets the poses older than the longest run before `now` (ns): no run can claim them any more.
    fn forget_before(&mut self, now: u64) {
        // The bound on a run's length, whatever the learning's configuration, and one second for the run's ends.
        let window = (MAX_RUN_TIME_S as u64 + 1) * 1_000_000_000;
        let oldest = now.saturating_sub(window);
        forget(&mut self.pending.truth_robot, oldest);
        forget(&mut self.pending.truth_ball, oldest);
        forget(&mut self.pending.monitor_robot, oldest);
        forget(&mut self.pending.monitor_ball, oldest);
    }

    /// Takes the robot's true pose at `time` (ns).
    pub(super) fn truth_robot(&mut self, time: u64, pose: Pose) {
        self.pending.truth_robot.push_back((time, pose));
        self.forget_before(time);
    }

    /// Takes the ball's true position at `time` (ns).
    pub(super) fn truth_ball(&mut self, time: u64, ball: Point2<f64>) {
        self.pending.truth_ball.push_back((time, ball));
        self.forget_before(time);
    }

    /// Takes the robot's pose the monitor reported at `time` (ns).
    pub(super) fn monitor_robot(&mut self, time: u64, pose: Pose) {
        self.pending.monitor_robot.push_back((time, pose));
        self.forget_before(time);
    }

    /// Takes the ball's position the monitor reported at `time` (ns).
    pub(super) fn monitor_ball(&mut self, time: u64, ball: Point2<f64>) {
        self.pending.monitor_ball.push_back((time, ball));
        self.forget_before(time);
    }

    /// Takes a scored run: the poses pending up to its end are claimed by it, and its path kept if it may be
    /// drawn.
    pub(super) fn run(&mut self, run: &RunMessage) {
        let (start, end) = (run.start_time_ns, run.end_time_ns);
        let path = RunPath {
            start_time_ns: start,
            end_time_ns: end,
            truth_robot: claim(&mut self.pending.truth_robot, start, end),
            truth_ball: claim(&mut self.pending.truth_ball, start, end),
            monitor_robot: claim(&mut self.pending.monitor_robot, start, end),
            monitor_ball: claim(&mut self.pending.monitor_ball, start, end),
        };
        if let Some(all) = &mut self.all {
            all.push(path);
            return;
        }
        for (index, choice) in self.chosen.iter().enumerate() {
            if run.behaviour == choice.behaviour.name()
                && run.generation == choice.generation
                && run.individual == choice.individual
            {
                self.chosen_paths.insert(index, path.clone());
            }
        }
        let paths = self.behaviours.entry(run.behaviour.clone()).or_default();
        let value = run.fitness.value;
        if paths
            .best
            .as_ref()
            .is_none_or(|(best, _)| value.total_cmp(best).is_ge())
        {
            paths.best = Some((value, path.clone()));
        }
        paths.open.insert((run.generation, run.individual), path);
    }

    /// Takes a closed generation: its best individual's last run becomes its behaviour's default path.
    pub(super) fn generation(&mut self, generation: &GenerationMessage) {
        let paths = self
            .behaviours
            .entry(generation.behaviour.clone())
            .or_default();
        paths.closed = Some(
            paths
                .open
                .remove(&(generation.generation, generation.best_index)),
        );
        paths
            .open
            .retain(|(open, _), _| *open > generation.generation);
    }

    /// The paths kept: each behaviour's default run and the chosen ones (or all), in log order.
    pub(super) fn into_paths(self) -> Vec<RunPath> {
        if let Some(all) = self.all {
            return all;
        }
        let mut paths: Vec<RunPath> = self
            .behaviours
            .into_values()
            .filter_map(|paths| match paths.closed {
                Some(closed) => closed,
                None => paths.best.map(|(_, path)| path),
            })
            .chain(self.chosen_paths.into_values())
            .collect();
        paths.sort_by_key(|path| (path.start_time_ns, path.end_time_ns));
        paths.dedup_by_key(|path| (path.start_time_ns, path.end_time_ns));
        paths
    }
}
