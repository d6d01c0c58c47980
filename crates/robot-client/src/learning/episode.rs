//! Random starts for episodes: where the robot and the ball are placed before an episodic run or a test.
//!
//! One function for the learning's episodic schedule and for `test`, so that both draw starts from the same
//! distribution.

use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim::{Pitch, Pose};

use crate::layers::behaviour::LearnedBehaviour;

/// The ball is placed this far from the robot at least and at most, in mm: within the camera's range, not at
/// its feet.
const BALL_DISTANCE_MM: std::ops::RangeInclusive<f64> = 500.0..=2500.0;

/// A random start: the robot's pose (uniform position at least `margin_mm` inside the field's edges, uniform
/// heading) and the ball's position (likewise, redrawn a bounded number of times until it is 500–2500 mm from the
/// robot).
pub(crate) fn random_start(
    rng: &mut impl Rng,
    pitch: &Pitch,
    margin_mm: f64,
) -> (Pose, Point2<f64>) {
    let (hl, hw) = (
        (pitch.length / 2.0 - margin_mm).max(0.0),
        (pitch.width / 2.0 - margin_mm).max(0.0),
    );
    let mut point = || Point2::new(rng.random_range(-hl..=hl), rng.random_range(-hw..=hw));
    let start = point();
    let mut ball = point();
    for _ in 0..100 {
        if BALL_DISTANCE_MM.contains(&(ball - start).norm()) {
            break;
        }
        ball = point();
    }
    let heading = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
    (
        Pose {
            position: start,
            heading,
        },
        ball,
    )
}

/// The generator of a shared start: the same for every individual of one generation of one behaviour that is
/// on its `trial`-th run, so that they are compared from the same starts.
pub(crate) fn shared_start_rng(
    seed: u64,
    behaviour: LearnedBehaviour,
    generation: usize,
    trial: usize,
) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // A stream per (behaviour, generation, trial): no two of them overlap for any realistic learning.
    let stream = ((behaviour.index() as u64) << 56) ^ ((generation as u64) << 24) ^ trial as u64;
    rng.set_stream(stream);
    rng
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn starts_keep_their_margin_and_the_ball_in_range() {
        let pitch = sim::WorldConfig::default().pitch;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..500 {
            let (pose, ball) = random_start(&mut rng, &pitch, 300.0);
            for point in [pose.position, ball] {
                assert!(point.x.abs() <= pitch.length / 2.0 - 300.0, "{point}");
                assert!(point.y.abs() <= pitch.width / 2.0 - 300.0, "{point}");
            }
            assert!(pose.heading.abs() <= std::f64::consts::PI);
            assert!(BALL_DISTANCE_MM.contains(&(ball - pose.position).norm()));
        }
    }

    #[test]
    fn shared_starts_differ_by_generation_and_trial_but_not_by_individual() {
        let pitch = sim::WorldConfig::default().pitch;
        let start = |generation, trial| {
            random_start(
                &mut shared_start_rng(9, LearnedBehaviour::BallChasing, generation, trial),
                &pitch,
                300.0,
            )
        };
        assert_eq!(start(3, 1), start(3, 1));
        assert_ne!(start(3, 1), start(3, 2));
        assert_ne!(start(3, 1), start(4, 1));
        let other = random_start(
            &mut shared_start_rng(9, LearnedBehaviour::PositionReaching, 3, 1),
            &pitch,
            300.0,
        );
        assert_ne!(start(3, 1), other);
    }
}
