//! The ball-searching heuristic finds the ball in bounded time wherever it lies: in each corner, against each wall
//! and behind each goal post, with the robot at the far side of the pitch facing away, in the default (noisy)
//! world, over several world seeds. Driven as the learning drives it, through the in-process link.

use nalgebra::{Point2, Vector2};
use robot_client::app::search_for_the_ball;
use robot_client::{Body, LearningConfig, LocalLink, Monitor};
use sim::{Pitch, Pose, World, WorldConfig};

/// The bound the issue sets: 30 s of simulated time, at the 100 ms control period.
const MAX_PERIODS: u64 = 300;

/// Where the test puts the ball: each corner, the middle of each wall (and the end walls beside the goals), and
/// the back corners of each goal box, behind the posts.
fn ball_spots(pitch: &Pitch, radius: f64) -> Vec<Point2<f64>> {
    let (hl, hw) = (pitch.length / 2.0, pitch.width / 2.0);
    // 5 mm from a wall: against it. The corners are 60 mm from both walls.
    let (x, y) = (hl - radius - 5.0, hw - radius - 5.0);
    let (cx, cy) = (hl - radius - 60.0, hw - radius - 60.0);
    let mut spots = Vec::new();
    for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
        spots.push(Point2::new(sx * cx, sy * cy));
        spots.push(Point2::new(
            sx * (hl + pitch.goal_depth - radius - 5.0),
            sy * (pitch.goal_width / 2.0 - radius - 5.0),
        ));
        spots.push(Point2::new(sx * x, sy * 1000.0));
    }
    spots.push(Point2::new(0.0, y));
    spots.push(Point2::new(0.0, -y));
    spots
}

/// The robot at the far side from `ball`, facing away from it.
fn far_side(ball: Point2<f64>) -> Pose {
    let position = Point2::new(-ball.x.signum() * 1700.0, -ball.y.signum() * 1200.0);
    let away: Vector2<f64> = position - ball;
    Pose {
        position,
        heading: away.y.atan2(away.x),
    }
}

fn world(ball: Point2<f64>, seed: u64) -> World {
    let mut config = WorldConfig::default();
    config.robots.start_poses = vec![far_side(ball)];
    config.ball.start = ball;
    // The referee would return a ball left against a wall or in a goal after 3 s: keep it where it was put.
    config.referee.stuck_timeout_ns = 3_600_000_000_000;
    World::new(config, seed).expect("a valid world")
}

/// Periods the search took, or `None` if it did not find the ball within the bound.
fn search(link: &mut LocalLink) -> Option<u64> {
    search_with_bound(link, MAX_PERIODS)
}

#[test]
fn the_search_finds_the_ball_anywhere_within_30_seconds() {
    let pitch = Pitch::default();
    let spots = ball_spots(&pitch, WorldConfig::default().ball.radius);
    let mut longest = 0;
    let mut failures = Vec::new();
    for seed in 1..=4 {
        for &ball in &spots {
            let mut link = LocalLink::new(world(ball, seed), false);
            assert!(
                link.sense().unwrap().readings.ball.is_none(),
                "the ball at {ball} starts out of sight"
            );
            match search(&mut link) {
                Some(periods) => longest = longest.max(periods),
                None => failures.push((seed, ball)),
            }
        }
    }
    assert!(
        failures.is_empty(),
        "not found within {MAX_PERIODS} periods (seed, ball): {failures:?}"
    );
    // The far corner takes a walk across the pitch: the bound is not met by a ball found at once.
    assert!(longest > 100, "longest search {longest} periods");
    eprintln!("the longest search took {longest} periods");
}

#[test]
fn a_robot_hiding_the_ball_from_the_centre_sends_the_search_on_to_the_quarters() {
    let ball = Point2::new(1900.0, 1400.0);
    // Robot 1 stands still on the line from the centre (and from the nearest quarter's middle) to the ball.
    let mut config = WorldConfig {
        robots: sim::RobotsConfig::in_a_row(2),
        ..WorldConfig::default()
    };
    config.robots.start_poses = vec![far_side(ball), Pose::new(1450.0, 1070.0, 0.6)];
    config.ball.start = ball;
    let world = World::new(config, 7).unwrap();
    let mut link = LocalLink::new(world, false);
    let periods = search_with_bound(&mut link, 3 * MAX_PERIODS);
    let periods = periods.expect("found from another vantage point");
    assert!(
        periods > 200,
        "hidden from the centre, so found only later: {periods} periods"
    );
}

/// Periods the search took, or `None` if it did not find the ball within `max_periods`.
fn search_with_bound(link: &mut LocalLink, max_periods: u64) -> Option<u64> {
    let config = LearningConfig::default();
    let mut body = link.clone();
    let sensed = body.sense().unwrap();
    let monitor: &mut dyn Monitor = link;
    let outcome = search_for_the_ball(&config, &mut body, monitor, sensed, max_periods).unwrap();
    outcome.found.then_some(outcome.periods)
}
