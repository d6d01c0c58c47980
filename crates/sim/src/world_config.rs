//! The configuration of a [`World`](crate::World): every default the paper leaves open, as a
//! documented, validated, serde value with one nested section per part.

use std::time::Duration;

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

use crate::{MotionModel, Pitch, Pose, SimError};

/// The robots: how many, where they start, and their bodies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotsConfig {
    /// How many robots the world holds; their ids are `0..count`.
    pub count: usize,
    /// One start pose per robot (`start_poses.len() == count`).
    pub start_poses: Vec<Pose>,
    /// Footprint length along the heading, in mm (*assumed* 300).
    pub length: f64,
    /// Footprint width across the heading, in mm (*assumed* 180).
    pub width: f64,
    /// Body mass in kg (*assumed* 1.5, an ERS-210), so the ball gives way and walls do not.
    pub mass: f64,
}

impl RobotsConfig {
    /// `count` robots in a row across the own half at x = −1000 mm, 400 mm apart, facing +x.
    ///
    /// # Examples
    /// ```
    /// let robots = sim::RobotsConfig::in_a_row(4);
    /// assert_eq!(robots.start_poses.len(), 4);
    /// ```
    #[must_use]
    pub fn in_a_row(count: usize) -> Self {
        let start_poses = (0..count)
            .map(|i| {
                Pose::new(
                    -1000.0,
                    400.0 * (i as f64 - (count as f64 - 1.0) / 2.0),
                    0.0,
                )
            })
            .collect();
        Self {
            count,
            start_poses,
            length: 300.0,
            width: 180.0,
            mass: 1.5,
        }
    }
}

impl Default for RobotsConfig {
    /// One robot at (−1000, 0) facing the opponent goal.
    fn default() -> Self {
        Self::in_a_row(1)
    }
}

/// The ball: where it starts and how it rolls and bounces.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BallConfig {
    /// Where the ball starts, in mm (default the centre spot).
    pub start: Point2<f64>,
    /// Its radius in mm (*assumed* 40: an 80 mm ball).
    pub radius: f64,
    /// Its mass in kg (*assumed* 0.05).
    pub mass: f64,
    /// Rolling friction as rapier linear damping, in 1/s (*assumed* 0.8: a pushed ball rolls
    /// about a speed × 1.25 s further).
    pub linear_damping: f64,
    /// Restitution of the ball against walls and robots (*assumed* 0.6).
    pub restitution: f64,
}

impl Default for BallConfig {
    fn default() -> Self {
        Self {
            start: Point2::origin(),
            radius: 40.0,
            mass: 0.05,
            linear_damping: 0.8,
            restitution: 0.6,
        }
    }
}

/// The clock: a fixed control period made of a whole number of fixed physics substeps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimingConfig {
    /// The control period in nanoseconds: one [`World::step`](crate::World::step) (*assumed* 100 ms).
    pub control_period_ns: u64,
    /// Physics substeps per control period; the period must divide evenly (default 5 × 20 ms).
    pub substeps: u32,
    /// Rapier solver iterations per substep (default 4).
    pub solver_iterations: u32,
}

impl TimingConfig {
    /// The control period as a [`Duration`].
    #[must_use]
    pub fn control_period(&self) -> Duration {
        Duration::from_nanos(self.control_period_ns)
    }
}

impl Default for TimingConfig {
    fn default() -> Self {
        Self {
            control_period_ns: 100_000_000,
            substeps: 5,
            solver_iterations: 4,
        }
    }
}

/// What the robot senses itself: the ball through its camera, the goal through
/// self-localisation, and obstacles through the infrared range sensor and bumps.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OnboardSensorConfig {
    /// Half the field of regard around the heading within which the ball is seen, in rad
    /// (*assumed* 120°: the ERS-210's 57.6° camera with the head panning).
    pub ball_half_angle: f64,
    /// The farthest ball distance (centre to centre) that is seen, in mm (*assumed* 3000).
    pub ball_range: f64,
    /// Ball distance noise std as a fraction of the distance (*assumed* 0.03).
    pub ball_distance_std_fraction: f64,
    /// Ball distance noise std added regardless of distance, in mm (*assumed* 5).
    pub ball_distance_std_mm: f64,
    /// Ball bearing noise std, in rad (*assumed* 2°).
    pub ball_bearing_std: f64,
    /// Opponent-goal bearing noise std (self-localisation), in rad (*assumed* 5°).
    pub goal_bearing_std: f64,
    /// The shortest infrared range reported, in mm; nearer hits are clamped to it (*assumed* 100).
    pub infrared_min: f64,
    /// The longest infrared range; beyond it nothing is in range (*assumed* 900).
    pub infrared_max: f64,
    /// Infrared range noise std, in mm (*assumed* 5).
    pub infrared_std_mm: f64,
    /// Whether the infrared beam sees the ball (*assumed* false: the ball passes under it).
    pub infrared_sees_ball: bool,
    /// Probability per control period that the camera misses a ball it has in view (*assumed* 0.05: a blurred
    /// frame, a colour threshold missed). Other robots between the camera and the ball hide it regardless.
    #[serde(default = "default_ball_miss_probability")]
    pub ball_miss_probability: f64,
}

fn default_ball_miss_probability() -> f64 {
    0.05
}

impl Default for OnboardSensorConfig {
    fn default() -> Self {
        Self {
            ball_half_angle: 120f64.to_radians(),
            ball_range: 3000.0,
            ball_distance_std_fraction: 0.03,
            ball_distance_std_mm: 5.0,
            ball_bearing_std: 2f64.to_radians(),
            goal_bearing_std: 5f64.to_radians(),
            infrared_min: 100.0,
            infrared_max: 900.0,
            infrared_std_mm: 5.0,
            infrared_sees_ball: false,
            ball_miss_probability: default_ball_miss_probability(),
        }
    }
}

/// The overhead camera of the global monitor, with its noise and tracking failures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OverheadCameraConfig {
    /// Position noise std per axis, in mm (*assumed* 10).
    pub position_std_mm: f64,
    /// Heading noise std, in rad (*assumed* 2°).
    pub heading_std: f64,
    /// Probability per reading per object of a missed detection (*assumed* 0.02).
    pub miss_probability: f64,
}

impl Default for OverheadCameraConfig {
    fn default() -> Self {
        Self {
            position_std_mm: 10.0,
            heading_std: 2f64.to_radians(),
            miss_probability: 0.02,
        }
    }
}

/// The referee that keeps the pitch playable while nobody repositions anything.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RefereeConfig {
    /// How long the ball may stay stuck before it is returned, in nanoseconds (*assumed* 3 s).
    pub stuck_timeout_ns: u64,
    /// Below this speed the ball counts as slow, in mm/s (*assumed* 20).
    pub stuck_speed: f64,
    /// Within this gap between the ball's surface and a wall the ball counts as against the
    /// wall, in mm (*assumed* 30).
    pub wall_margin: f64,
    /// Where a stuck ball is put back, in order of preference; a spot that a robot covers is
    /// skipped (default the centre, then 500 mm to either side of it).
    pub return_spots: Vec<Point2<f64>>,
}

impl Default for RefereeConfig {
    fn default() -> Self {
        Self {
            stuck_timeout_ns: 3_000_000_000,
            stuck_speed: 20.0,
            wall_margin: 30.0,
            return_spots: vec![
                Point2::origin(),
                Point2::new(0.0, 500.0),
                Point2::new(0.0, -500.0),
            ],
        }
    }
}

/// Everything a [`World`](crate::World) is built from, one section per part.
///
/// # Examples
/// ```
/// let config = sim::WorldConfig::default();
/// config.validate().unwrap();
/// assert_eq!(config.timing.control_period_ns, 100_000_000);
/// let quiet = sim::WorldConfig::noiseless();
/// assert_eq!(quiet.camera.miss_probability, 0.0);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct WorldConfig {
    /// The pitch geometry.
    pub pitch: Pitch,
    /// The robots.
    pub robots: RobotsConfig,
    /// The ball.
    pub ball: BallConfig,
    /// The fixed control period and physics substeps.
    pub timing: TimingConfig,
    /// The walking layer's motion model; its period must equal `timing.control_period_ns`.
    pub motion: MotionModel,
    /// The onboard sensors.
    pub onboard: OnboardSensorConfig,
    /// The overhead camera.
    pub camera: OverheadCameraConfig,
    /// The referee.
    pub referee: RefereeConfig,
}

/// The largest heading, either way, a placement may give: one turn beyond a half turn, so any
/// angle a program computes by adding a turn to a heading in (−π, π] is accepted as it is.
const MAX_HEADING_RAD: f64 = 2.0 * std::f64::consts::PI;

fn check(ok: bool, field: &str, reason: &str) -> Result<(), SimError> {
    if ok {
        Ok(())
    } else {
        Err(SimError::InvalidConfig {
            field: field.to_owned(),
            reason: reason.to_owned(),
        })
    }
}

/// The largest magnitude a size, mass or spread of the world may have (1 km in mm). The physics
/// runs in f32: beyond such values its numbers overflow or lose every digit that matters.
pub(crate) const MAX_QUANTITY: f64 = 1e6;

fn non_negative(v: f64, field: &str) -> Result<(), SimError> {
    check(
        v.is_finite() && (0.0..=MAX_QUANTITY).contains(&v),
        field,
        "must be a number in [0, 1e6]",
    )
}

fn positive(v: f64, field: &str) -> Result<(), SimError> {
    check(
        v.is_finite() && v > 0.0 && v <= MAX_QUANTITY,
        field,
        "must be a positive number at most 1e6",
    )
}

impl WorldConfig {
    /// The default configuration with every noise, slip and miss probability set to zero, so
    /// that motion follows the model's means and every reading is exact.
    #[must_use]
    pub fn noiseless() -> Self {
        Self::default().without_noise()
    }

    /// This configuration with every noise, slip and miss probability set to zero.
    #[must_use]
    pub fn without_noise(mut self) -> Self {
        self.motion = self.motion.noiseless();
        let o = &mut self.onboard;
        o.ball_distance_std_fraction = 0.0;
        o.ball_distance_std_mm = 0.0;
        o.ball_bearing_std = 0.0;
        o.goal_bearing_std = 0.0;
        o.infrared_std_mm = 0.0;
        o.ball_miss_probability = 0.0;
        self.camera.position_std_mm = 0.0;
        self.camera.heading_std = 0.0;
        self.camera.miss_probability = 0.0;
        self
    }

    /// Checks every value of every section.
    ///
    /// # Errors
    /// [`SimError::InvalidConfig`] naming the first offending field by its dotted path, e.g.
    /// `timing.substeps`.
    pub fn validate(&self) -> Result<(), SimError> {
        // One section after the other, in this order, so that the first offending field is
        // always the same one.
        self.pitch.validate("pitch")?;
        self.validate_robots()?;
        self.validate_ball()?;
        self.validate_timing()?;
        self.validate_motion()?;
        self.validate_onboard()?;
        self.validate_camera()?;
        self.validate_referee()
    }

    /// Checks the `robots` section; the start poses come last, as they need the robot's width.
    fn validate_robots(&self) -> Result<(), SimError> {
        let r = &self.robots;
        check(r.count >= 1, "robots.count", "must be at least 1")?;
        check(
            r.start_poses.len() == r.count,
            "robots.start_poses",
            "must hold exactly `robots.count` poses",
        )?;
        positive(r.length, "robots.length")?;
        positive(r.width, "robots.width")?;
        positive(r.mass, "robots.mass")?;
        for (i, pose) in r.start_poses.iter().enumerate() {
            check(
                self.robot_pose_allowed(pose),
                &format!("robots.start_poses[{i}]"),
                "must be inside the field, with a heading within [-2π, 2π] rad",
            )?;
        }
        Ok(())
    }

    /// Checks the `ball` section; the start comes last, as it needs the ball's radius.
    fn validate_ball(&self) -> Result<(), SimError> {
        let b = &self.ball;
        positive(b.radius, "ball.radius")?;
        positive(b.mass, "ball.mass")?;
        non_negative(b.linear_damping, "ball.linear_damping")?;
        check(
            b.restitution.is_finite() && (0.0..=1.0).contains(&b.restitution),
            "ball.restitution",
            "must be in [0, 1]",
        )?;
        check(
            self.ball_position_allowed(b.start),
            "ball.start",
            "must be finite and on the pitch",
        )
    }

    /// Checks the `timing` section.
    fn validate_timing(&self) -> Result<(), SimError> {
        let t = &self.timing;
        check(
            t.control_period_ns > 0,
            "timing.control_period_ns",
            "must be positive",
        )?;
        check(t.substeps >= 1, "timing.substeps", "must be at least 1")?;
        check(
            t.control_period_ns.is_multiple_of(u64::from(t.substeps)),
            "timing.substeps",
            "must divide the control period into whole nanoseconds",
        )?;
        check(
            t.solver_iterations >= 1,
            "timing.solver_iterations",
            "must be at least 1",
        )
    }

    /// Checks the `motion` section, and that its period is the clock's.
    fn validate_motion(&self) -> Result<(), SimError> {
        self.motion.validate("motion")?;
        check(
            self.motion.control_period_ns == self.timing.control_period_ns,
            "motion.control_period_ns",
            "must equal timing.control_period_ns",
        )
    }

    /// Checks the `onboard` section.
    fn validate_onboard(&self) -> Result<(), SimError> {
        let o = &self.onboard;
        check(
            o.ball_half_angle.is_finite()
                && o.ball_half_angle >= 0.0
                && o.ball_half_angle <= std::f64::consts::PI,
            "onboard.ball_half_angle",
            "must be in [0, π]",
        )?;
        non_negative(o.ball_range, "onboard.ball_range")?;
        non_negative(
            o.ball_distance_std_fraction,
            "onboard.ball_distance_std_fraction",
        )?;
        non_negative(o.ball_distance_std_mm, "onboard.ball_distance_std_mm")?;
        non_negative(o.ball_bearing_std, "onboard.ball_bearing_std")?;
        non_negative(o.goal_bearing_std, "onboard.goal_bearing_std")?;
        non_negative(o.infrared_min, "onboard.infrared_min")?;
        check(
            o.infrared_max.is_finite() && o.infrared_max > o.infrared_min,
            "onboard.infrared_max",
            "must be finite and above infrared_min",
        )?;
        non_negative(o.infrared_std_mm, "onboard.infrared_std_mm")?;
        check(
            (0.0..=1.0).contains(&o.ball_miss_probability),
            "onboard.ball_miss_probability",
            "must be in [0, 1]",
        )
    }

    /// Checks the `camera` section.
    fn validate_camera(&self) -> Result<(), SimError> {
        let c = &self.camera;
        non_negative(c.position_std_mm, "camera.position_std_mm")?;
        non_negative(c.heading_std, "camera.heading_std")?;
        check(
            (0.0..=1.0).contains(&c.miss_probability),
            "camera.miss_probability",
            "must be in [0, 1]",
        )
    }

    /// Checks the `referee` section; a return spot must leave room for the whole ball.
    fn validate_referee(&self) -> Result<(), SimError> {
        let f = &self.referee;
        check(
            f.stuck_timeout_ns > 0,
            "referee.stuck_timeout_ns",
            "must be positive",
        )?;
        non_negative(f.stuck_speed, "referee.stuck_speed")?;
        non_negative(f.wall_margin, "referee.wall_margin")?;
        check(
            !f.return_spots.is_empty(),
            "referee.return_spots",
            "must hold at least one spot",
        )?;
        for (i, spot) in f.return_spots.iter().enumerate() {
            check(
                self.pitch.in_field(*spot, self.ball.radius)
                    && spot.x.is_finite()
                    && spot.y.is_finite(),
                &format!("referee.return_spots[{i}]"),
                "must be inside the field, with a heading within [-2π, 2π] rad",
            )?;
        }
        Ok(())
    }

    /// Whether a robot may be placed at `pose`: a heading in [−2π, 2π], and a finite centre inside
    /// the field shrunk by half the robot's width.
    pub(crate) fn robot_pose_allowed(&self, pose: &Pose) -> bool {
        self.robot_pose_refusal(pose).is_none()
    }

    /// Why a robot may not be placed at `pose`, naming the offending part; `None` when it may.
    pub(crate) fn robot_pose_refusal(&self, pose: &Pose) -> Option<String> {
        // The physics holds angles as f32: a finite f64 such as 1e39 would become infinite there,
        // and its rotation NaN.
        if !(pose.heading.is_finite() && pose.heading.abs() <= MAX_HEADING_RAD) {
            return Some(format!(
                "heading {} is not an angle in radians within [-2π, 2π]",
                pose.heading
            ));
        }
        let p = pose.position;
        if !(p.x.is_finite() && p.y.is_finite()) {
            return Some(format!("position ({}, {}) is not finite", p.x, p.y));
        }
        if !self.pitch.in_field(p, self.robots.width / 2.0) {
            return Some(format!(
                "position ({}, {}) is outside the field (the robot's centre must lie {} mm inside it)",
                p.x,
                p.y,
                self.robots.width / 2.0
            ));
        }
        None
    }

    /// Whether the ball may be placed at `p`: finite and on the pitch (field or goal) with its
    /// whole radius inside.
    pub(crate) fn ball_position_allowed(&self, p: Point2<f64>) -> bool {
        let r = self.ball.radius;
        let hl = self.pitch.length / 2.0;
        let in_goal = p.x.abs() > hl
            && p.x.abs() <= hl + self.pitch.goal_depth - r
            && p.y.abs() <= self.pitch.goal_width / 2.0 - r;
        p.x.is_finite() && p.y.is_finite() && (self.pitch.in_field(p, r) || in_goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_the_physics_cannot_hold_are_refused() {
        assert_eq!(refused_field(|c| c.robots.mass = 1e308), "robots.mass");
        assert_eq!(refused_field(|c| c.pitch.length = 1e39), "pitch.length");
        assert_eq!(
            refused_field(|c| c.camera.position_std_mm = 1e308),
            "camera.position_std_mm"
        );
    }

    fn refused_field(edit: impl FnOnce(&mut WorldConfig)) -> String {
        let mut config = WorldConfig::default();
        edit(&mut config);
        match config.validate() {
            Err(SimError::InvalidConfig { field, .. }) => field,
            other => panic!("expected InvalidConfig, got {other:?}"),
        }
    }

    #[test]
    fn the_defaults_and_the_noiseless_config_are_valid() {
        WorldConfig::default().validate().unwrap();
        WorldConfig::noiseless().validate().unwrap();
        let four = WorldConfig {
            robots: RobotsConfig::in_a_row(4),
            ..WorldConfig::default()
        };
        four.validate().unwrap();
    }

    #[test]
    fn invalid_configs_are_refused_naming_the_field() {
        assert_eq!(refused_field(|c| c.robots.count = 2), "robots.start_poses");
        assert_eq!(refused_field(|c| c.robots.count = 0), "robots.count");
        assert_eq!(
            refused_field(|c| c.robots.start_poses[0] = Pose::new(5000.0, 0.0, 0.0)),
            "robots.start_poses[0]"
        );
        assert_eq!(refused_field(|c| c.timing.substeps = 0), "timing.substeps");
        assert_eq!(refused_field(|c| c.timing.substeps = 3), "timing.substeps");
        assert_eq!(
            refused_field(|c| c.timing.control_period_ns = 200_000_000),
            "motion.control_period_ns"
        );
        assert_eq!(refused_field(|c| c.ball.radius = -1.0), "ball.radius");
        assert_eq!(
            refused_field(|c| c.ball.start = Point2::new(0.0, 2000.0)),
            "ball.start"
        );
        assert_eq!(
            refused_field(|c| c.camera.miss_probability = 2.0),
            "camera.miss_probability"
        );
        assert_eq!(
            refused_field(|c| c.onboard.ball_miss_probability = f64::NAN),
            "onboard.ball_miss_probability"
        );
        assert_eq!(
            refused_field(|c| c.onboard.infrared_max = 50.0),
            "onboard.infrared_max"
        );
        assert_eq!(
            refused_field(|c| c.referee.return_spots.clear()),
            "referee.return_spots"
        );
        assert_eq!(refused_field(|c| c.pitch.width = 0.0), "pitch.width");
        assert_eq!(
            refused_field(|c| c.motion.stop.forward.std = f64::NAN),
            "motion.stop.forward.std"
        );
    }

    #[test]
    fn the_config_round_trips_through_json() {
        let config = WorldConfig::default();
        let json = serde_json::to_string(&config).unwrap();
        assert_eq!(serde_json::from_str::<WorldConfig>(&json).unwrap(), config);
        // A file written before the onboard camera could miss the ball reads with the default.
        let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
        value["onboard"]
            .as_object_mut()
            .unwrap()
            .remove("ball_miss_probability");
        let older: WorldConfig = serde_json::from_value(value).unwrap();
        assert_eq!(older.onboard.ball_miss_probability, 0.05);
    }
}
