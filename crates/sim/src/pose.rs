//! Robot handles, poses and the angle convention shared by every public type of the crate.
//!
//! Units and frames: millimetres and radians; the origin is the pitch centre, x runs along the
//! length towards the opponent goal (the goal at +x), y to the left; a heading is measured
//! counter-clockwise from +x, and an angle relative to a heading is positive to the left. Every
//! angle the crate reports is normalised to (−π, π] by [`normalise_angle`].

use std::f64::consts::{PI, TAU};
use std::fmt;

use nalgebra::Point2;
use serde::{Deserialize, Serialize};

/// A small handle naming one robot of a [`World`](crate::World); robots are `0..robot_count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(transparent)]
pub struct RobotId(pub u32);

impl RobotId {
    /// The id as an index into per-robot lists.
    #[must_use]
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

impl fmt::Display for RobotId {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{}", self.0)
    }
}

/// Where a robot stands: its centre in millimetres and its heading in radians.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// The centre of the robot's footprint, in millimetres.
    pub position: Point2<f64>,
    /// The direction the robot faces, counter-clockwise from +x, in radians.
    pub heading: f64,
}

impl Pose {
    /// Builds a pose from its coordinates in millimetres and its heading in radians.
    ///
    /// # Examples
    /// ```
    /// let pose = sim::Pose::new(-1000.0, 0.0, 0.0);
    /// assert_eq!(pose.position.x, -1000.0);
    /// ```
    #[must_use]
    pub fn new(x: f64, y: f64, heading: f64) -> Self {
        Self {
            position: Point2::new(x, y),
            heading,
        }
    }

    /// The bearing of `target` relative to this pose's heading, positive to the left, in (−π, π].
    ///
    /// # Examples
    /// ```
    /// use nalgebra::Point2;
    /// let pose = sim::Pose::new(0.0, 0.0, 0.0);
    /// let left = pose.bearing_to(Point2::new(0.0, 500.0));
    /// assert!((left - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    /// ```
    #[must_use]
    pub fn bearing_to(&self, target: Point2<f64>) -> f64 {
        let d = target - self.position;
        normalise_angle(d.y.atan2(d.x) - self.heading)
    }

    /// The distance in millimetres from this pose's position to `target`.
    #[must_use]
    pub fn distance_to(&self, target: Point2<f64>) -> f64 {
        (target - self.position).norm()
    }
}

/// Maps any finite angle in radians onto (−π, π].
///
/// # Examples
/// ```
/// use std::f64::consts::PI;
/// assert_eq!(sim::normalise_angle(-PI), PI);
/// assert!((sim::normalise_angle(3.0 * PI / 2.0) + PI / 2.0).abs() < 1e-12);
/// ```
#[must_use]
pub fn normalise_angle(angle: f64) -> f64 {
    let wrapped = angle.rem_euclid(TAU); // [0, 2π)
    if wrapped > PI { wrapped - TAU } else { wrapped }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(input: f64, expected: f64) {
        let got = normalise_angle(input);
        assert!(
            (got - expected).abs() < 1e-12,
            "normalise_angle({input}) = {got}, expected {expected}"
        );
    }

    #[test]
    fn angles_are_normalised_into_the_half_open_interval() {
        check(0.0, 0.0);
        check(PI, PI);
        check(-PI, PI);
        check(TAU + 0.5, 0.5);
        check(-TAU - 0.5, -0.5);
        check(3.0 * PI, PI);
        check(-0.25, -0.25);
    }

    #[test]
    fn bearing_is_positive_to_the_left_of_the_heading() {
        let pose = Pose::new(100.0, 100.0, PI / 2.0);
        // Facing +y; a point at -x is to the left.
        assert!((pose.bearing_to(Point2::new(-900.0, 100.0)) - PI / 2.0).abs() < 1e-12);
        assert!((pose.bearing_to(Point2::new(1100.0, 100.0)) + PI / 2.0).abs() < 1e-12);
        assert!((pose.distance_to(Point2::new(100.0, 600.0)) - 500.0).abs() < 1e-12);
    }
}
