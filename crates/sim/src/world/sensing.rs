//! The world's sensors: every robot's onboard readings and the overhead camera's frame, read
//! once per period (and at construction and placement) from their own random streams.

use nalgebra::Vector2;
use rand::Rng;
use rapier2d::math::Vector as RVector;
use rapier2d::prelude::{Ray, RigidBodyHandle};

use super::{MM_PER_M, World, normal, to_m};
use crate::{
    BallSighting, OnboardReadings, OverheadObservation, Pose, RobotId, RobotSighting,
    normalise_angle,
};

impl World {
    /// The distance in metres along `ray` to the nearest collider other than `robot`'s own body
    /// (and the ball, unless the infrared sees it), if within `max`.
    ///
    /// Casts against every collider at its body's current pose rather than through rapier's
    /// query pipeline, whose acceleration structure is only refreshed by a physics step: this
    /// way readings taken right after construction or placement see the placed bodies.
    fn infrared_hit(&self, ray: &Ray, robot: RigidBodyHandle, max: f32) -> Option<f32> {
        let sees_ball = self.config.onboard.infrared_sees_ball;
        self.physics
            .colliders
            .iter()
            .filter(|(handle, c)| {
                c.parent() != Some(robot) && (sees_ball || *handle != self.ball_collider)
            })
            .filter_map(|(_, c)| {
                let pose = match c.parent() {
                    Some(parent) => *self.physics.bodies[parent].position(),
                    None => *c.position(),
                };
                c.shape().cast_ray(&pose, ray, max, true)
            })
            .min_by(f32::total_cmp)
    }

    /// Whether another robot's body stands between `robot`'s centre at `from` and the ball at `ball`, hiding it
    /// from the onboard camera.
    fn ball_hidden(&self, robot: usize, from: &Pose, ball: nalgebra::Point2<f64>) -> bool {
        let offset = ball - from.position;
        let distance = offset.norm();
        if distance <= f64::EPSILON {
            return false;
        }
        let direction = offset / distance;
        let ray = Ray::new(
            to_m(from.position),
            RVector::new(direction.x as f32, direction.y as f32),
        );
        let max = (distance / MM_PER_M) as f32;
        self.robots
            .iter()
            .enumerate()
            .filter(|&(other, _)| other != robot)
            .any(|(_, other)| {
                let collider = &self.physics.colliders[other.collider];
                let pose = *self.physics.bodies[other.body].position();
                collider.shape().intersects_ray(&pose, &ray, max)
            })
    }

    /// Reads every sensor once, in a fixed order, and caches the readings.
    pub(super) fn sense(&mut self) {
        let ball = self.ball_position();
        let poses: Vec<Pose> = (0..self.robots.len())
            .map(|i| {
                self.robot_pose(RobotId(i as u32))
                    .expect("robot ids are in range")
            })
            .collect();
        let o = &self.config.onboard;
        let goal = self.config.pitch.opponent_goal_centre();
        let mut onboard = Vec::with_capacity(poses.len());
        for (i, (r, pose)) in self.robots.iter().zip(&poses).enumerate() {
            let rng = &mut self.onboard_rng;
            let (z_distance, z_bearing, z_goal, z_infrared) =
                (normal(rng), normal(rng), normal(rng), normal(rng));
            // Drawn whether the ball is in view or not, so that the stream does not depend on where things are.
            let missed = rng.random::<f64>() < o.ball_miss_probability;
            let distance = pose.distance_to(ball);
            let bearing = pose.bearing_to(ball);
            let seen = distance <= o.ball_range
                && bearing.abs() <= o.ball_half_angle
                && !missed
                && !self.ball_hidden(i, pose, ball);
            let ball_sighting = seen.then(|| BallSighting {
                distance: (distance
                    + (o.ball_distance_std_fraction * distance + o.ball_distance_std_mm)
                        * z_distance)
                    .max(0.0),
                bearing: normalise_angle(bearing + o.ball_bearing_std * z_bearing),
            });
            let goal_bearing = normalise_angle(pose.bearing_to(goal) + o.goal_bearing_std * z_goal);

            let (sin, cos) = pose.heading.sin_cos();
            let ahead = Vector2::new(cos, sin);
            let front = pose.position + ahead * (self.config.robots.length / 2.0);
            let ray = Ray::new(to_m(front), RVector::new(cos as f32, sin as f32));
            let infrared_range = self
                .infrared_hit(&ray, r.body, (o.infrared_max / MM_PER_M) as f32)
                .map(|toi| {
                    (f64::from(toi) * MM_PER_M + o.infrared_std_mm * z_infrared)
                        .clamp(o.infrared_min, o.infrared_max)
                });
            onboard.push(OnboardReadings {
                ball: ball_sighting,
                goal_bearing,
                infrared_range,
                bumped: r.bumped,
            });
        }
        self.onboard = onboard;

        let c = &self.config.camera;
        let rng = &mut self.camera_rng;
        let robots = poses
            .iter()
            .enumerate()
            .map(|(i, pose)| {
                let missed = rng.random::<f64>() < c.miss_probability;
                let (zx, zy, zh) = (normal(rng), normal(rng), normal(rng));
                RobotSighting {
                    robot: RobotId(i as u32),
                    pose: (!missed).then(|| Pose {
                        position: pose.position + Vector2::new(zx, zy) * c.position_std_mm,
                        heading: normalise_angle(pose.heading + c.heading_std * zh),
                    }),
                }
            })
            .collect();
        let missed = rng.random::<f64>() < c.miss_probability;
        let (zx, zy) = (normal(rng), normal(rng));
        self.overhead = OverheadObservation {
            step: self.step_count,
            time_ns: self.time_ns(),
            robots,
            ball: (!missed).then(|| ball + Vector2::new(zx, zy) * c.position_std_mm),
        };
    }
}
