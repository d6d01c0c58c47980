//! A test of a saved controller ([`test_controller`]): one run from a given or random start, ended and scored as
//! the learning ends and scores its runs.

use fuzzy::Controller;
use nalgebra::Point2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim::{Pitch, Pose, WalkingCommand};

use super::search_for_the_ball;
use crate::error::ClientError;
use crate::layers::behaviour::{Behaviours, LearnedBehaviour, RunEnd, Situation};
use crate::layers::{CognitionState, WalkingLayer, obstacle_found};
use crate::learning::{Fitness, LearningConfig, detect_end, random_start, robot_pose};
use crate::link::{Body, Monitor, Sensed, WorldLink, with_links};

/// What [`test_controller`] needs.
#[derive(Debug, Clone)]
pub struct TestOptions {
    /// The controller to test (a saved ball-chasing or position-reaching controller).
    pub controller: Controller,
    /// How the robot reaches the world (the monitor must allow placement).
    pub link: WorldLink,
    /// The robot's start; random (from `seed`) when `None`.
    pub start: Option<Pose>,
    /// The ball's position; random (from `seed`) when `None`.
    pub ball: Option<Point2<f64>>,
    /// Position-reaching's target; the first of `config.targets` when `None`.
    pub target: Option<Point2<f64>>,
    /// The seed of the random start.
    pub seed: u64,
    /// The thresholds, maximum run time, search heuristic and placement margin to use.
    pub config: LearningConfig,
}

/// Where a tested controller ended, why, and its fitness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestReport {
    /// The behaviour tested.
    pub behaviour: LearnedBehaviour,
    /// Where the robot was placed.
    pub start_pose: Pose,
    /// Where the ball was placed.
    pub ball_start: Point2<f64>,
    /// The ball (at the end) or the target.
    pub goal: Option<Point2<f64>>,
    /// The robot's pose at the end, as the monitor reported it.
    pub end_pose: Option<Pose>,
    /// Why the run ended.
    pub end: RunEnd,
    /// The fitness of the run, when the monitor detected everything at the end.
    pub fitness: Option<Fitness>,
    /// The robot's path as the monitor reported it, one pose per control period (missed detections left out).
    pub path: Vec<Pose>,
    /// The pitch the monitor's session described, so the test can be drawn on it (a report saved before the
    /// field existed reads as the default pitch).
    #[serde(default)]
    pub pitch: Pitch,
}

/// Runs a saved controller once from a given or random start and reports how it went (the paper's Figs. 7, 9,
/// 11 and 13 are such tests).
///
/// A ball-chasing test first searches for the ball with the ball-searching heuristic (not counted in the run's
/// time), as the cognition layer would.
///
/// # Errors
///
/// [`ClientError::Behaviours`] for a controller that is neither behaviour's, [`ClientError::PlacementNotAllowed`]
/// for a monitor without placement, or any link error.
pub fn test_controller(options: &TestOptions) -> Result<TestReport, ClientError> {
    options.config.validate()?;
    with_links(&options.link, true, None, |body, monitor| {
        run_test(options, body, monitor, None)
    })
}

/// Runs the test of `options` over `body` and `monitor`; with `trace`, pushes the controller's inputs of every
/// control period of the run onto it.
pub(crate) fn run_test(
    options: &TestOptions,
    body: &mut dyn Body,
    monitor: &mut dyn Monitor,
    trace: Option<&mut Vec<Vec<f64>>>,
) -> Result<TestReport, ClientError> {
    let config = &options.config;
    let controller = &options.controller;
    let behaviour = Behaviours::behaviour_of(controller).ok_or_else(|| {
        ClientError::Behaviours(
            "the controller's inputs are neither ball-chasing's nor position-reaching's".into(),
        )
    })?;
    let walking = WalkingLayer::from_singletons(controller.singletons())?;
    let (start_pose, ball_start) = place(options, body, monitor)?;
    let mut sensed = body.sense()?;
    let period_s = body.control_period_ns() as f64 * 1e-9;
    let max_periods = (config.max_run_time_s / period_s).ceil() as u64;
    if CognitionState::episode_start(behaviour) == CognitionState::BallSearching {
        sensed = search_for_the_ball(config, body, monitor, sensed, 4 * max_periods)?.sensed;
    }
    let run = TestRun {
        behaviour,
        controller,
        walking: &walking,
        target: options.target.unwrap_or(config.targets[0]),
        config,
    };
    let start_time_ns = sensed.time_ns;
    let (end, path, sensed) = run.drive(body, monitor, sensed, start_pose, trace)?;
    let elapsed_s = (sensed.time_ns - start_time_ns) as f64 * 1e-9;
    let scored = detect_end(
        monitor,
        body.robot(),
        behaviour,
        run.target,
        config.detection_retries,
        || body.walk(WalkingCommand::Stop).map(drop),
    )?;
    let fitness =
        scored.map(|(pose, goal)| Fitness::at_end(pose, goal, elapsed_s, config.max_run_time_s));
    Ok(TestReport {
        behaviour,
        start_pose,
        ball_start,
        goal: scored.map(|(_, goal)| goal),
        end_pose: scored.map(|(pose, _)| pose),
        end,
        fitness,
        path,
        pitch: monitor.session().pitch.clone(),
    })
}

/// Places the robot and the ball where `options` says, or at a random start drawn from its seed.
fn place(
    options: &TestOptions,
    body: &mut dyn Body,
    monitor: &mut dyn Monitor,
) -> Result<(Pose, Point2<f64>), ClientError> {
    let pitch = monitor.session().pitch.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let margin = options.config.placement_margin_mm;
    let (random_pose, random_ball) = random_start(&mut rng, &pitch, margin);
    let start_pose = options.start.unwrap_or(random_pose);
    let ball_start = options.ball.unwrap_or(random_ball);
    if !monitor.session().placement_allowed {
        return Err(ClientError::PlacementNotAllowed {
            address: "the monitor".into(),
        });
    }
    monitor.place_robot(body.robot(), start_pose)?;
    monitor.place_ball(ball_start)?;
    Ok((start_pose, ball_start))
}

/// The tested controller and what its run needs.
struct TestRun<'a> {
    behaviour: LearnedBehaviour,
    controller: &'a Controller,
    walking: &'a WalkingLayer,
    /// Position-reaching's target.
    target: Point2<f64>,
    config: &'a LearningConfig,
}

impl TestRun<'_> {
    /// Runs the controller from `sensed` until the run ends; gives back why, the monitor's path of the robot
    /// (missed detections left out) and what the body sensed last.
    fn drive(
        &self,
        body: &mut dyn Body,
        monitor: &mut dyn Monitor,
        mut sensed: Sensed,
        start_pose: Pose,
        mut trace: Option<&mut Vec<Vec<f64>>>,
    ) -> Result<(RunEnd, Vec<Pose>, Sensed), ClientError> {
        let robot = body.robot();
        let start_time_ns = sensed.time_ns;
        let mut last_ball = sensed.readings.ball;
        let mut estimate = robot_pose(&monitor.positions()?, robot).or(Some(start_pose));
        let mut path = Vec::new();
        loop {
            let before = Situation {
                readings: &sensed.readings,
                last_ball,
                pose_estimate: estimate,
                target: self.target,
            };
            let inputs = (self.behaviour.spec().feature_states)(&before);
            let command = self.walking.command(self.controller, &inputs);
            if let Some(trace) = trace.as_deref_mut() {
                trace.push(inputs);
            }
            sensed = body.walk(command)?;
            let readings = sensed.readings;
            if readings.ball.is_some() {
                last_ball = readings.ball;
            }
            if let Some(pose) = robot_pose(&monitor.positions()?, robot) {
                estimate = Some(pose);
                path.push(pose);
            }
            let elapsed_s = (sensed.time_ns - start_time_ns) as f64 * 1e-9;
            let situation = Situation {
                readings: &readings,
                last_ball,
                pose_estimate: estimate,
                target: self.target,
            };
            if let Some(end) = self.end(&situation, elapsed_s) {
                return Ok((end, path, sensed));
            }
        }
    }

    /// Why the run ends after a period in `situation`, if it does: its goal reached, an obstacle, or its time up
    /// (in that order, as the cognition layer decides).
    fn end(&self, situation: &Situation<'_>, elapsed_s: f64) -> Option<RunEnd> {
        let config = self.config;
        let spec = self.behaviour.spec();
        if (spec.reached)(situation, &config.nearness()) {
            Some(spec.reached_end)
        } else if obstacle_found(situation.readings, config.obstacle_range_mm) {
            Some(RunEnd::Obstacle)
        } else if elapsed_s >= config.max_run_time_s {
            Some(RunEnd::TimedOut)
        } else {
            None
        }
    }
}
