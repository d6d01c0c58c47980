//! The fitness of one run (paper 4.2): f = (1 − d/3000)(1 − a/180)(1 − t/T), from the monitor's global positions.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};
use sim::Pose;

/// The normalising distance of the fitness, in millimetres (paper: 3000).
pub const FITNESS_DISTANCE_MM: f64 = 3000.0;

/// The fitness of one run and its three factors (all logged).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fitness {
    /// The product of the three factors, in [0, 1].
    pub value: f64,
    /// 1 − d/3000 mm, clamped to [0, 1]; d the final distance to the ball (or target).
    pub distance_factor: f64,
    /// 1 − a/180°, clamped to [0, 1]; a the final angle between the heading and the line to the ball (or target).
    pub angle_factor: f64,
    /// 1 − t/T, clamped to [0, 1]; t the time spent in the run, T the maximum time per run.
    pub time_factor: f64,
    /// The final distance d, in mm.
    pub distance_mm: f64,
    /// The final angle a, in degrees (its magnitude).
    pub angle_deg: f64,
    /// The time spent t, in seconds of simulated time.
    pub time_s: f64,
}

impl Fitness {
    /// Evaluates the fitness from the final distance (mm), the final angle (degrees, either sign), the time spent
    /// and the maximum time (seconds).
    ///
    /// Each factor is clamped to [0, 1], so a distance beyond 3000 mm or a time beyond the maximum gives 0, and a
    /// non-finite quantity gives a factor of 0 (never a NaN fitness).
    ///
    /// # Examples
    ///
    /// ```
    /// use robot_client::Fitness;
    ///
    /// let f = Fitness::evaluate(1500.0, -45.0, 10.0, 40.0);
    /// assert_eq!((f.distance_factor, f.angle_factor, f.time_factor), (0.5, 0.75, 0.75));
    /// assert_eq!(f.value, 0.5 * 0.75 * 0.75);
    /// ```
    #[must_use]
    pub fn evaluate(distance_mm: f64, angle_deg: f64, time_s: f64, max_time_s: f64) -> Fitness {
        let factor = |x: f64| {
            if x.is_finite() {
                x.clamp(0.0, 1.0)
            } else {
                0.0
            }
        };
        let distance_factor = factor(1.0 - distance_mm / FITNESS_DISTANCE_MM);
        let angle_factor = factor(1.0 - angle_deg.abs() / 180.0);
        let time_factor = factor(1.0 - time_s / max_time_s);
        Fitness {
            value: distance_factor * angle_factor * time_factor,
            distance_factor,
            angle_factor,
            time_factor,
            distance_mm,
            angle_deg: angle_deg.abs(),
            time_s,
        }
    }
}

impl Fitness {
    /// The fitness of a run that ended at `pose` with its goal at `goal`, after `time_s` of at most `max_time_s`
    /// seconds, from the distance and the bearing from the robot to the goal.
    #[must_use]
    pub fn at_end(pose: Pose, goal: Point2<f64>, time_s: f64, max_time_s: f64) -> Fitness {
        Fitness::evaluate(
            pose.distance_to(goal),
            pose.bearing_to(goal).to_degrees(),
            time_s,
            max_time_s,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(d: f64, a: f64, t: f64, max: f64, factors: (f64, f64, f64)) {
        let f = Fitness::evaluate(d, a, t, max);
        let got = (f.distance_factor, f.angle_factor, f.time_factor);
        let close = |x: f64, y: f64| (x - y).abs() < 1e-12;
        assert!(
            close(got.0, factors.0) && close(got.1, factors.1) && close(got.2, factors.2),
            "d={d} a={a} t={t}: {got:?}, expected {factors:?}"
        );
        assert!(close(f.value, factors.0 * factors.1 * factors.2), "{f:?}");
    }

    #[test]
    fn hand_computed_cases() {
        check(0.0, 0.0, 0.0, 30.0, (1.0, 1.0, 1.0));
        check(250.0, 18.0, 12.0, 30.0, (1.0 - 250.0 / 3000.0, 0.9, 0.6));
        check(3000.0, 0.0, 0.0, 30.0, (0.0, 1.0, 1.0));
        check(600.0, 90.0, 15.0, 30.0, (0.8, 0.5, 0.5));
        check(600.0, -90.0, 15.0, 30.0, (0.8, 0.5, 0.5));
        check(1200.0, 180.0, 3.0, 30.0, (0.6, 0.0, 0.9));
    }

    #[test]
    fn factors_are_clamped_to_the_unit_interval() {
        check(
            4500.0,
            10.0,
            1.0,
            30.0,
            (0.0, 1.0 - 10.0 / 180.0, 1.0 - 1.0 / 30.0),
        );
        check(100.0, 0.0, 31.0, 30.0, (1.0 - 100.0 / 3000.0, 1.0, 0.0));
        check(100.0, 270.0, 0.0, 30.0, (1.0 - 100.0 / 3000.0, 0.0, 1.0));
        check(-50.0, 0.0, -1.0, 30.0, (1.0, 1.0, 1.0));
        check(f64::NAN, 0.0, 0.0, 30.0, (0.0, 1.0, 1.0));
        assert_eq!(
            Fitness::evaluate(100.0, 0.0, 30.0, 30.0).value,
            0.0,
            "a timed-out run scores 0"
        );
    }
}
