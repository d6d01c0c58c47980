//! The simulated world: the rapier2d pitch, ball and robots, driven one control period at a
//! time by walking commands, with cached sensor readings and a referee.
//!
//! Internally rapier simulates in metres (f32); every public value is in millimetres and
//! radians (f64), in the frame described in the crate docs.
//!
//! The sensors (onboard readings and the overhead camera) are read in the `sensing` submodule.

use nalgebra::{Point2, Vector2};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use rapier2d::math::{Rotation, Vector as RVector};
use rapier2d::prelude::{
    CoefficientCombineRule, ColliderBuilder, ColliderHandle, PhysicsWorld, RigidBodyBuilder,
    RigidBodyHandle,
};
use serde::{Deserialize, Serialize};

use crate::pitch::WallBox;
use crate::{
    BallConfig, OnboardReadings, OverheadObservation, Pitch, Pose, RobotId, RobotsConfig, SimError,
    WalkingCommand, WorldConfig, normalise_angle,
};

mod sensing;

/// Millimetres per metre: rapier works in metres.
const MM_PER_M: f64 = 1000.0;

/// Independent random streams of one seed, so that, e.g., camera noise settings never change
/// the robots' motion.
const MOTION_STREAM: u64 = 0;
const ONBOARD_STREAM: u64 = 1;
const CAMERA_STREAM: u64 = 2;

/// Something that happened during a control period, worth logging.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WorldEvent {
    /// The referee put a stuck (or escaped) ball back at a return spot with zero velocity.
    BallReturned {
        /// Where the ball was, in mm.
        from: Point2<f64>,
        /// Where it was put, in mm.
        to: Point2<f64>,
    },
    /// A robot started touching a wall, a goal or another robot (reported in the first period
    /// of each contact, not again while it lasts).
    RobotBumped {
        /// The robot that bumped.
        robot: RobotId,
    },
}

/// What one [`World::step`] reports.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct StepReport {
    /// The events of the period, in the order they happened.
    pub events: Vec<WorldEvent>,
}

/// One robot's body and walking state.
struct Robot {
    body: RigidBodyHandle,
    collider: ColliderHandle,
    command: WalkingCommand,
    /// Touched a wall, goal or robot during the last period.
    bumped: bool,
}

/// The simulated pitch with its ball and robots.
///
/// A plain synchronous value: [`World::step`] advances exactly one control period, time is the
/// step count × the control period, and the same seed, configuration and calls give bit-identical
/// states. Sensor readings are computed once per period (and at construction and placement) and
/// cached, so reading them never draws random numbers.
///
/// # Examples
/// ```
/// use sim::{RobotId, WalkingCommand, World, WorldConfig};
/// let mut world = World::new(WorldConfig::noiseless(), 42).unwrap();
/// let start = world.robot_pose(RobotId(0)).unwrap();
/// world.set_command(RobotId(0), WalkingCommand::MoveForward).unwrap();
/// for _ in 0..10 {
///     world.step();
/// }
/// let end = world.robot_pose(RobotId(0)).unwrap();
/// assert!((end.position.x - start.position.x - 150.0).abs() < 1.0); // 1 s at 150 mm/s
/// assert_eq!(world.time_ns(), 1_000_000_000);
/// ```
pub struct World {
    config: WorldConfig,
    physics: PhysicsWorld,
    robots: Vec<Robot>,
    ball_body: RigidBodyHandle,
    ball_collider: ColliderHandle,
    walls: Vec<WallBox>,
    motion_rng: ChaCha8Rng,
    onboard_rng: ChaCha8Rng,
    camera_rng: ChaCha8Rng,
    step_count: u64,
    ball_stuck_ns: u64,
    onboard: Vec<OnboardReadings>,
    overhead: OverheadObservation,
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("step_count", &self.step_count)
            .field("robot_count", &self.robots.len())
            .field("ball_position", &self.ball_position())
            .finish_non_exhaustive()
    }
}

fn to_m(p: Point2<f64>) -> RVector {
    RVector::new((p.x / MM_PER_M) as f32, (p.y / MM_PER_M) as f32)
}

fn to_mm(v: RVector) -> Point2<f64> {
    Point2::new(f64::from(v.x) * MM_PER_M, f64::from(v.y) * MM_PER_M)
}

fn stream(seed: u64, stream: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream);
    rng
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    rng.sample(StandardNormal)
}

/// The pitch's walls and goal boxes, fixed colliders.
fn insert_walls(physics: &mut PhysicsWorld, walls: &[WallBox]) {
    for w in walls {
        let collider =
            ColliderBuilder::cuboid((w.half.x / MM_PER_M) as f32, (w.half.y / MM_PER_M) as f32)
                .translation(to_m(w.centre))
                .restitution(0.0)
                .friction(0.2);
        physics.insert_collider(collider, None);
    }
}

/// The robots' bodies at their start poses, in id order.
fn insert_robots(physics: &mut PhysicsWorld, r: &RobotsConfig) -> Vec<Robot> {
    r.start_poses
        .iter()
        .map(|pose| {
            let body = RigidBodyBuilder::dynamic()
                .translation(to_m(pose.position))
                .rotation(pose.heading as f32)
                .lock_rotations()
                .can_sleep(false);
            let collider = ColliderBuilder::cuboid(
                (r.length / 2.0 / MM_PER_M) as f32,
                (r.width / 2.0 / MM_PER_M) as f32,
            )
            .mass(r.mass as f32)
            .restitution(0.0)
            .friction(0.2)
            .friction_combine_rule(CoefficientCombineRule::Min);
            let (body, collider) = physics.insert(body, collider);
            Robot {
                body,
                collider,
                command: WalkingCommand::Stop,
                bumped: false,
            }
        })
        .collect()
}

/// The ball at its start, at rest.
fn insert_ball(physics: &mut PhysicsWorld, b: &BallConfig) -> (RigidBodyHandle, ColliderHandle) {
    physics.insert(
        RigidBodyBuilder::dynamic()
            .translation(to_m(b.start))
            .linear_damping(b.linear_damping as f32)
            .lock_rotations()
            .can_sleep(false),
        ColliderBuilder::ball((b.radius / MM_PER_M) as f32)
            .mass(b.mass as f32)
            .restitution(b.restitution as f32)
            .restitution_combine_rule(CoefficientCombineRule::Max)
            .friction(0.1)
            .friction_combine_rule(CoefficientCombineRule::Min),
    )
}

impl World {
    /// Builds a world from a configuration and a seed for all its randomness.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] if `config` does not [validate](WorldConfig::validate).
    pub fn new(config: WorldConfig, seed: u64) -> Result<World, SimError> {
        config.validate()?;
        let mut physics = PhysicsWorld::new();
        physics.gravity = RVector::ZERO;
        let substeps = config.timing.substeps;
        physics.integration_parameters.dt =
            (config.timing.control_period_ns as f64 / 1e9 / f64::from(substeps)) as f32;
        physics.integration_parameters.num_solver_iterations =
            config.timing.solver_iterations as usize;

        let walls = config.pitch.walls();
        insert_walls(&mut physics, &walls);
        let robots = insert_robots(&mut physics, &config.robots);
        let (ball_body, ball_collider) = insert_ball(&mut physics, &config.ball);
        let mut world = World {
            overhead: OverheadObservation {
                step: 0,
                time_ns: 0,
                robots: Vec::new(),
                ball: None,
            },
            onboard: Vec::new(),
            motion_rng: stream(seed, MOTION_STREAM),
            onboard_rng: stream(seed, ONBOARD_STREAM),
            camera_rng: stream(seed, CAMERA_STREAM),
            config,
            physics,
            robots,
            ball_body,
            ball_collider,
            walls,
            step_count: 0,
            ball_stuck_ns: 0,
        };
        world.sense();
        Ok(world)
    }

    /// The configuration the world was built from.
    #[must_use]
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// How many robots there are; their ids are `0..robot_count()`.
    #[must_use]
    pub fn robot_count(&self) -> usize {
        self.robots.len()
    }

    /// The pitch geometry, as data.
    #[must_use]
    pub fn pitch(&self) -> &Pitch {
        &self.config.pitch
    }

    /// The number of control periods stepped so far.
    #[must_use]
    pub fn step_count(&self) -> u64 {
        self.step_count
    }

    /// The simulated time: step count × control period, in nanoseconds.
    #[must_use]
    pub fn time_ns(&self) -> u64 {
        self.step_count * self.config.timing.control_period_ns
    }

    /// The fixed control period, in nanoseconds.
    #[must_use]
    pub fn control_period_ns(&self) -> u64 {
        self.config.timing.control_period_ns
    }

    fn robot(&self, robot: RobotId) -> Result<&Robot, SimError> {
        self.robots
            .get(robot.index())
            .ok_or(SimError::UnknownRobot {
                robot,
                count: self.robots.len(),
            })
    }

    /// Sets the walking command `robot` executes from the next step on; it holds until changed
    /// (every robot starts with [`WalkingCommand::Stop`]).
    ///
    /// # Errors
    /// [`SimError::UnknownRobot`] for an id outside `0..robot_count()`.
    pub fn set_command(&mut self, robot: RobotId, command: WalkingCommand) -> Result<(), SimError> {
        self.robot(robot)?;
        self.robots[robot.index()].command = command;
        Ok(())
    }

    /// The walking command `robot` is executing.
    ///
    /// # Errors
    /// [`SimError::UnknownRobot`] for an id outside `0..robot_count()`.
    pub fn command(&self, robot: RobotId) -> Result<WalkingCommand, SimError> {
        Ok(self.robot(robot)?.command)
    }

    /// The true pose of `robot` (ground truth, no noise).
    ///
    /// # Errors
    /// [`SimError::UnknownRobot`] for an id outside `0..robot_count()`.
    pub fn robot_pose(&self, robot: RobotId) -> Result<Pose, SimError> {
        let body = &self.physics.bodies[self.robot(robot)?.body];
        Ok(Pose {
            position: to_mm(body.translation()),
            heading: normalise_angle(f64::from(body.rotation().angle())),
        })
    }

    /// The true position of the ball's centre (ground truth, no noise), in mm.
    #[must_use]
    pub fn ball_position(&self) -> Point2<f64> {
        to_mm(self.physics.bodies[self.ball_body].translation())
    }

    /// The true velocity of the ball, in mm/s.
    #[must_use]
    pub fn ball_velocity(&self) -> Vector2<f64> {
        to_mm(self.physics.bodies[self.ball_body].linvel()).coords
    }

    /// What `robot` sensed at the end of the last period (or at construction or placement).
    ///
    /// # Errors
    /// [`SimError::UnknownRobot`] for an id outside `0..robot_count()`.
    pub fn onboard_readings(&self, robot: RobotId) -> Result<&OnboardReadings, SimError> {
        self.robot(robot)?;
        Ok(&self.onboard[robot.index()])
    }

    /// The overhead camera's frame taken at the end of the last period (or at construction or
    /// placement).
    #[must_use]
    pub fn overhead_observation(&self) -> &OverheadObservation {
        &self.overhead
    }

    /// Puts `robot` at `pose` at rest, and senses again.
    ///
    /// # Errors
    /// [`SimError::UnknownRobot`] for an id outside `0..robot_count()`;
    /// [`SimError::BadPlacement`], naming what is wrong, if the heading is not within [−2π, 2π]
    /// rad, or the centre is not finite and inside the field shrunk by half the robot's width.
    pub fn set_robot_pose(&mut self, robot: RobotId, pose: Pose) -> Result<(), SimError> {
        self.robot(robot)?;
        if let Some(reason) = self.config.robot_pose_refusal(&pose) {
            return Err(SimError::BadPlacement {
                reason: format!("robot pose: {reason}"),
            });
        }
        let r = &mut self.robots[robot.index()];
        r.bumped = false;
        let body = &mut self.physics.bodies[r.body];
        body.set_translation(to_m(pose.position), true);
        body.set_rotation(Rotation::new(pose.heading as f32), true);
        body.set_linvel(RVector::ZERO, true);
        body.set_angvel(0.0, true);
        self.sense();
        Ok(())
    }

    /// Puts the ball at `position` at rest, and senses again.
    ///
    /// # Errors
    /// [`SimError::BadPlacement`] if the position is non-finite or the ball would not lie wholly
    /// on the pitch (the field or a goal box).
    pub fn set_ball_position(&mut self, position: Point2<f64>) -> Result<(), SimError> {
        if !self.config.ball_position_allowed(position) {
            return Err(SimError::BadPlacement {
                reason: format!(
                    "ball position ({}, {}) is non-finite or off the pitch",
                    position.x, position.y
                ),
            });
        }
        self.place_ball(position);
        self.sense();
        Ok(())
    }

    fn place_ball(&mut self, position: Point2<f64>) {
        let body = &mut self.physics.bodies[self.ball_body];
        body.set_translation(to_m(position), true);
        body.set_linvel(RVector::ZERO, true);
        body.set_angvel(0.0, true);
        self.ball_stuck_ns = 0;
    }

    /// Advances exactly one control period: every robot executes its walking command (one draw
    /// from the motion model, held over the period's physics substeps), the referee looks at the
    /// ball, and the sensors are read.
    pub fn step(&mut self) -> StepReport {
        let mut report = StepReport::default();
        let period_s = self.config.timing.control_period_ns as f64 / 1e9;
        // Body-frame velocities for this period: (forward, left) in m/s and turn rate in rad/s.
        let velocities: Vec<(f32, f32, f32)> = self
            .robots
            .iter()
            .map(|r| {
                let d = self.config.motion.sample(r.command, &mut self.motion_rng);
                (
                    (d.forward / MM_PER_M / period_s) as f32,
                    (d.sideways / MM_PER_M / period_s) as f32,
                    (d.turning / period_s) as f32,
                )
            })
            .collect();
        let mut bumped = vec![false; self.robots.len()];
        for _ in 0..self.config.timing.substeps {
            for (r, &(forward, left, turn)) in self.robots.iter().zip(&velocities) {
                let body = &mut self.physics.bodies[r.body];
                let (sin, cos) = body.rotation().angle().sin_cos();
                body.set_linvel(
                    RVector::new(forward * cos - left * sin, forward * sin + left * cos),
                    true,
                );
                body.set_angvel(turn, true);
            }
            self.physics.step();
            for (r, b) in self.robots.iter().zip(bumped.iter_mut()) {
                *b |= self.physics.contact_pairs_with(r.collider).any(|pair| {
                    pair.collider1 != self.ball_collider
                        && pair.collider2 != self.ball_collider
                        && pair.has_any_active_contact()
                });
            }
        }
        for (i, (r, now)) in self.robots.iter_mut().zip(bumped).enumerate() {
            if now && !r.bumped {
                report.events.push(WorldEvent::RobotBumped {
                    robot: RobotId(i as u32),
                });
            }
            r.bumped = now;
        }
        self.step_count += 1;
        if let Some(event) = self.referee() {
            report.events.push(event);
        }
        self.sense();
        report
    }

    /// Returns the ball to a free spot if it escaped the pitch or stayed stuck too long.
    fn referee(&mut self) -> Option<WorldEvent> {
        let from = self.ball_position();
        let radius = self.config.ball.radius;
        let f = &self.config.referee;
        let escaped = !self.config.pitch.contains(from);
        let slow = self.ball_velocity().norm() < f.stuck_speed;
        let against_wall = self
            .walls
            .iter()
            .any(|w| w.distance(from) - radius < f.wall_margin);
        if slow && (against_wall || self.config.pitch.in_goal(from)) {
            self.ball_stuck_ns += self.config.timing.control_period_ns;
        } else {
            self.ball_stuck_ns = 0;
        }
        if !escaped && self.ball_stuck_ns <= f.stuck_timeout_ns {
            return None;
        }
        let to = self.free_return_spot();
        self.place_ball(to);
        Some(WorldEvent::BallReturned { from, to })
    }

    /// The first return spot no robot covers; if all are covered, the one farthest from every
    /// robot's centre.
    fn free_return_spot(&self) -> Point2<f64> {
        let r = &self.config.robots;
        let ball = self.config.ball.radius;
        let poses: Vec<Pose> = (0..self.robots.len())
            .map(|i| {
                self.robot_pose(RobotId(i as u32))
                    .expect("robot ids are in range")
            })
            .collect();
        let covered = |spot: Point2<f64>| {
            poses.iter().any(|p| {
                let d = spot - p.position;
                let (sin, cos) = p.heading.sin_cos();
                let (along, across) = (d.x * cos + d.y * sin, -d.x * sin + d.y * cos);
                along.abs() <= r.length / 2.0 + ball && across.abs() <= r.width / 2.0 + ball
            })
        };
        let spots = &self.config.referee.return_spots;
        spots
            .iter()
            .copied()
            .find(|s| !covered(*s))
            .unwrap_or_else(|| {
                let clearance = |s: &Point2<f64>| {
                    poses
                        .iter()
                        .map(|p| p.distance_to(*s))
                        .fold(f64::INFINITY, f64::min)
                };
                spots
                    .iter()
                    .copied()
                    .fold((spots[0], f64::NEG_INFINITY), |best, s| {
                        let c = clearance(&s);
                        if c > best.1 { (s, c) } else { best }
                    })
                    .0
            })
    }
}

#[cfg(test)]
mod tests;
