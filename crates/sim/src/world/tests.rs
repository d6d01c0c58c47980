//! Tests of the world: motion, contacts, sensors, determinism, the referee and placement.

use std::f64::consts::{FRAC_PI_2, PI};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::*;
use crate::{BallConfig, RobotsConfig};

const R0: RobotId = RobotId(0);

/// A noiseless world with one robot at `pose` and the ball at `ball`.
fn world_with(pose: Pose, ball: Point2<f64>) -> World {
    let mut config = WorldConfig::noiseless();
    config.robots.start_poses = vec![pose];
    config.ball.start = ball;
    World::new(config, 1).unwrap()
}

fn run(
    world: &mut World,
    robot: RobotId,
    command: WalkingCommand,
    periods: usize,
) -> Vec<StepReport> {
    world.set_command(robot, command).unwrap();
    (0..periods).map(|_| world.step()).collect()
}

#[test]
fn walking_forward_moves_about_n_times_the_mean() {
    let mut world = world_with(Pose::new(-1500.0, 0.0, 0.0), Point2::new(0.0, 1000.0));
    run(&mut world, R0, WalkingCommand::MoveForward, 100);
    let pose = world.robot_pose(R0).unwrap();
    // 100 periods × 15 mm = 1500 mm, straight along +x.
    assert!(
        (pose.position.x - 0.0).abs() < 2.0,
        "x = {}",
        pose.position.x
    );
    assert!(pose.position.y.abs() < 0.5, "y = {}", pose.position.y);
    assert!(pose.heading.abs() < 1e-4, "heading = {}", pose.heading);
    assert_eq!(world.step_count(), 100);
    assert_eq!(world.time_ns(), 10_000_000_000);
}

#[test]
fn walking_follows_the_heading() {
    let mut world = world_with(Pose::new(0.0, -1000.0, FRAC_PI_2), Point2::new(1500.0, 0.0));
    run(&mut world, R0, WalkingCommand::MoveForward, 50);
    let pose = world.robot_pose(R0).unwrap();
    assert!(
        (pose.position.y - -250.0).abs() < 1.5,
        "y = {}",
        pose.position.y
    );
    assert!(pose.position.x.abs() < 0.5, "x = {}", pose.position.x);
}

#[test]
fn turning_changes_the_heading_as_modelled() {
    let mut world = world_with(Pose::new(0.0, 0.0, 0.0), Point2::new(1500.0, 1000.0));
    // 15 periods of 6° = 90° to the left, on the spot.
    run(&mut world, R0, WalkingCommand::LeftTurn, 15);
    let pose = world.robot_pose(R0).unwrap();
    assert!(
        (pose.heading - FRAC_PI_2).abs() < 1e-3,
        "heading = {}",
        pose.heading
    );
    assert!(pose.position.coords.norm() < 0.5);
    run(&mut world, R0, WalkingCommand::RightTurn, 30);
    let pose = world.robot_pose(R0).unwrap();
    assert!(
        (pose.heading - -PI / 2.0).abs() < 2e-3,
        "heading = {}",
        pose.heading
    );
    // Left forward: 10 periods = 120 mm of walking and 30° of turn.
    let mut world = world_with(Pose::new(0.0, 0.0, 0.0), Point2::new(1500.0, 1000.0));
    run(&mut world, R0, WalkingCommand::LeftForward, 10);
    let pose = world.robot_pose(R0).unwrap();
    assert!(
        (pose.heading - 30f64.to_radians()).abs() < 1e-3,
        "heading = {}",
        pose.heading
    );
    assert!(
        pose.position.y > 10.0,
        "a left forward arc ends to the left: {}",
        pose.position.y
    );
    assert!((pose.position.coords.norm() - 120.0).abs() < 3.0);
}

#[test]
fn stop_stands_still() {
    let mut world = world_with(Pose::new(100.0, 200.0, 1.0), Point2::new(1500.0, 1000.0));
    run(&mut world, R0, WalkingCommand::Stop, 20);
    let pose = world.robot_pose(R0).unwrap();
    assert!((pose.position - Point2::new(100.0, 200.0)).norm() < 0.01);
    assert!((pose.heading - 1.0).abs() < 1e-5);
}

#[test]
fn walls_stop_bodies_and_bumps_are_sensed_and_reported_once() {
    let mut world = world_with(
        Pose::new(1500.0, 1000.0, FRAC_PI_2),
        Point2::new(-1500.0, -1000.0),
    );
    let reports = run(&mut world, R0, WalkingCommand::MoveForward, 200);
    let pose = world.robot_pose(R0).unwrap();
    // The front of the body stops at the side wall (y = 1500); the centre 150 mm short of it.
    assert!(
        pose.position.y <= 1500.0 - 150.0 + 5.0,
        "y = {}",
        pose.position.y
    );
    assert!(pose.position.y > 1300.0, "y = {}", pose.position.y);
    assert!(world.onboard_readings(R0).unwrap().bumped);
    let bumps = reports
        .iter()
        .flat_map(|r| &r.events)
        .filter(|e| **e == WorldEvent::RobotBumped { robot: R0 })
        .count();
    assert_eq!(bumps, 1);
    // Infrared, right at the wall: clamped to the minimum range.
    assert_eq!(
        world.onboard_readings(R0).unwrap().infrared_range,
        Some(100.0)
    );
    // Walking into a corner diagonally: still inside.
    let mut world = world_with(
        Pose::new(1500.0, -1000.0, -PI / 4.0),
        Point2::new(-1500.0, 1000.0),
    );
    run(&mut world, R0, WalkingCommand::MoveForward, 300);
    let pose = world.robot_pose(R0).unwrap();
    assert!(
        world.pitch().in_field(pose.position, 80.0),
        "escaped to {pose:?}"
    );
}

#[test]
fn robots_are_stopped_by_each_other() {
    let mut config = WorldConfig::noiseless();
    config.robots = RobotsConfig::in_a_row(2);
    config.robots.start_poses = vec![Pose::new(-500.0, 0.0, 0.0), Pose::new(0.0, 0.0, PI)];
    config.ball.start = Point2::new(0.0, 1000.0);
    let mut world = World::new(config, 1).unwrap();
    world
        .set_command(RobotId(1), WalkingCommand::MoveForward)
        .unwrap();
    run(&mut world, R0, WalkingCommand::MoveForward, 60);
    let (a, b) = (
        world.robot_pose(R0).unwrap(),
        world.robot_pose(RobotId(1)).unwrap(),
    );
    // Face to face they cannot get closer than one body length.
    assert!(b.position.x - a.position.x >= 300.0 - 5.0, "{a:?} {b:?}");
    assert!(world.onboard_readings(R0).unwrap().bumped);
    assert!(world.onboard_readings(RobotId(1)).unwrap().bumped);
}

#[test]
fn the_ball_is_pushed_away() {
    let mut world = world_with(Pose::new(-500.0, 0.0, 0.0), Point2::new(0.0, 0.0));
    run(&mut world, R0, WalkingCommand::MoveForward, 60);
    let ball = world.ball_position();
    let robot = world.robot_pose(R0).unwrap();
    assert!(ball.x > 300.0, "ball at {ball}");
    assert!(
        ball.x - robot.position.x >= 150.0 + 40.0 - 5.0,
        "ball {ball} robot {robot:?}"
    );
    // Touching the ball is not a bump.
    assert!(!world.onboard_readings(R0).unwrap().bumped);
}

#[test]
fn the_ball_bounces_off_walls() {
    let mut world = world_with(Pose::new(-1500.0, 0.0, 0.0), Point2::new(0.0, 1300.0));
    world.physics.bodies[world.ball_body].set_linvel(RVector::new(0.0, 0.5), true);
    let mut max_y: f64 = 0.0;
    for _ in 0..10 {
        world.step();
        max_y = max_y.max(world.ball_position().y);
    }
    assert!(max_y <= 1500.0 - 40.0 + 2.0, "max y {max_y}");
    assert!(
        world.ball_velocity().y < 0.0,
        "the ball came back: {:?}",
        world.ball_velocity()
    );
    // Friction slows it down.
    let before = world.ball_velocity().norm();
    world.step();
    assert!(world.ball_velocity().norm() < before);
}

#[test]
fn zero_noise_gives_exact_readings() {
    let world = world_with(Pose::new(-1000.0, 0.0, 0.0), Point2::new(0.0, 1000.0));
    let r = world.onboard_readings(R0).unwrap();
    let ball = r.ball.unwrap();
    assert!((ball.distance - 2f64.sqrt() * 1000.0).abs() < 1e-3);
    assert!((ball.bearing - PI / 4.0).abs() < 1e-6);
    // The goal centre (2000, 0) is straight ahead.
    assert!(r.goal_bearing.abs() < 1e-6);
    assert_eq!(r.infrared_range, None);
    assert!(!r.bumped);
    let o = world.overhead_observation();
    assert_eq!((o.step, o.time_ns), (0, 0));
    assert_eq!(o.robots[0].pose, Some(world.robot_pose(R0).unwrap()));
    assert_eq!(o.ball, Some(world.ball_position()));
}

#[test]
fn infrared_reports_the_range_to_a_wall_ahead() {
    // Front at x = 1650, the end wall beside the goal at x = 2000: 350 mm.
    let world = world_with(Pose::new(1500.0, 800.0, 0.0), Point2::new(0.0, 0.0));
    let range = world.onboard_readings(R0).unwrap().infrared_range.unwrap();
    assert!((range - 350.0).abs() < 0.5, "range {range}");
    // Through the goal mouth to the goal back at 2200: 550 mm.
    let world = world_with(Pose::new(1500.0, 0.0, 0.0), Point2::new(0.0, 1000.0));
    let range = world.onboard_readings(R0).unwrap().infrared_range.unwrap();
    assert!((range - 550.0).abs() < 0.5, "range {range}");
    // The ball ahead is not an obstacle by default.
    let world = world_with(Pose::new(0.0, 800.0, 0.0), Point2::new(400.0, 800.0));
    assert_eq!(world.onboard_readings(R0).unwrap().infrared_range, None);
}

#[test]
fn the_ball_is_seen_only_inside_the_field_of_regard_and_range() {
    let check = |ball: Point2<f64>, seen: bool| {
        let world = world_with(Pose::new(0.0, 0.0, 0.0), ball);
        assert_eq!(
            world.onboard_readings(R0).unwrap().ball.is_some(),
            seen,
            "ball at {ball}"
        );
    };
    check(Point2::new(1000.0, 0.0), true);
    check(Point2::new(0.0, 1000.0), true); // 90° left
    let at = |deg: f64| {
        Point2::new(
            1000.0 * deg.to_radians().cos(),
            1000.0 * deg.to_radians().sin(),
        )
    };
    check(at(119.0), true);
    check(at(-119.0), true);
    check(at(121.0), false);
    check(at(-121.0), false);
    check(Point2::new(-1000.0, 0.0), false); // behind
    // Beyond 3000 mm: not seen, even straight ahead.
    let world = world_with(
        Pose::new(-1900.0, -1300.0, 0.0),
        Point2::new(1900.0, 1300.0),
    );
    assert!(world.onboard_readings(R0).unwrap().ball.is_none());
}

#[test]
fn another_robot_between_the_camera_and_the_ball_hides_it() {
    let mut config = WorldConfig::noiseless();
    config.robots = RobotsConfig::in_a_row(2);
    config.robots.start_poses = vec![Pose::new(-1000.0, 0.0, 0.0), Pose::new(0.0, 0.0, FRAC_PI_2)];
    config.ball.start = Point2::new(1000.0, 0.0);
    let mut world = World::new(config, 1).unwrap();
    assert!(
        world.onboard_readings(R0).unwrap().ball.is_none(),
        "robot 1 stands on the line from robot 0 to the ball"
    );
    assert!(
        world.onboard_readings(RobotId(1)).unwrap().ball.is_some(),
        "nothing between robot 1 and the ball"
    );
    world
        .set_robot_pose(RobotId(1), Pose::new(0.0, 600.0, FRAC_PI_2))
        .unwrap();
    assert!(
        world.onboard_readings(R0).unwrap().ball.is_some(),
        "robot 1 moved aside"
    );
}

#[test]
fn the_onboard_camera_misses_a_ball_in_view_as_configured() {
    let sightings = |probability: f64| {
        let mut config = WorldConfig::noiseless();
        config.onboard.ball_miss_probability = probability;
        config.ball.start = Point2::new(0.0, 0.0);
        let mut world = World::new(config, 3).unwrap();
        (0..400)
            .filter(|_| {
                world.step();
                world.onboard_readings(R0).unwrap().ball.is_some()
            })
            .count()
    };
    assert_eq!(sightings(0.0), 400);
    assert_eq!(sightings(1.0), 0);
    let seen = sightings(0.25);
    assert!((260..=340).contains(&seen), "about 300 of 400 seen: {seen}");
}

#[test]
fn readings_are_cached_and_reading_does_not_draw() {
    let mut a = World::new(WorldConfig::default(), 9).unwrap();
    let mut b = World::new(WorldConfig::default(), 9).unwrap();
    for _ in 0..5 {
        let _ = a.onboard_readings(R0).unwrap();
        let _ = a.overhead_observation();
    }
    a.step();
    b.step();
    assert_eq!(
        a.onboard_readings(R0).unwrap(),
        b.onboard_readings(R0).unwrap()
    );
    assert_eq!(a.overhead_observation(), b.overhead_observation());
    assert_eq!(a.overhead_observation().step, 1);
    assert_eq!(a.overhead_observation().time_ns, 100_000_000);
}

/// Everything observable after one period: true poses, true ball, readings, camera frame.
type Snapshot = (
    Vec<Pose>,
    Point2<f64>,
    Vec<OnboardReadings>,
    OverheadObservation,
);

/// Runs 500 periods of seeded random commands for four robots and records everything.
fn random_run(seed: u64, config: WorldConfig) -> Vec<Snapshot> {
    let mut world = World::new(config, seed).unwrap();
    let mut commands = ChaCha8Rng::seed_from_u64(1234);
    (0..500)
        .map(|_| {
            for i in 0..world.robot_count() {
                let c = WalkingCommand::ALL[commands.random_range(0..6)];
                world.set_command(RobotId(i as u32), c).unwrap();
            }
            world.step();
            let ids = (0..world.robot_count()).map(|i| RobotId(i as u32));
            (
                ids.clone()
                    .map(|id| world.robot_pose(id).unwrap())
                    .collect(),
                world.ball_position(),
                ids.map(|id| *world.onboard_readings(id).unwrap()).collect(),
                world.overhead_observation().clone(),
            )
        })
        .collect()
}

fn four_robots() -> WorldConfig {
    WorldConfig {
        robots: RobotsConfig::in_a_row(4),
        ball: BallConfig {
            start: Point2::new(-700.0, 0.0),
            ..BallConfig::default()
        },
        ..WorldConfig::default()
    }
}

#[test]
fn same_seed_and_commands_give_bit_identical_runs_and_other_seeds_differ() {
    let a = random_run(5, four_robots());
    let b = random_run(5, four_robots());
    // Bit-identical: compare the exact bits of every pose.
    let bits = |run: &[Snapshot]| {
        run.iter()
            .flat_map(|(poses, ..)| {
                poses.iter().flat_map(|p| {
                    [
                        p.position.x.to_bits(),
                        p.position.y.to_bits(),
                        p.heading.to_bits(),
                    ]
                })
            })
            .collect::<Vec<u64>>()
    };
    assert_eq!(bits(&a), bits(&b));
    assert!(
        a == b,
        "readings and observations differ between equal runs"
    );
    let c = random_run(6, four_robots());
    assert_ne!(bits(&a), bits(&c));
    assert!(a.last().unwrap().3 != c.last().unwrap().3);
}

#[test]
fn the_referee_returns_a_ball_stuck_against_a_wall() {
    let mut world = world_with(
        Pose::new(-1500.0, 0.0, 0.0),
        Point2::new(500.0, 1500.0 - 41.0),
    );
    let mut returned = Vec::new();
    for step in 1..=40u64 {
        for e in world.step().events {
            returned.push((step, e));
        }
    }
    // Stuck for longer than 3 s: returned in the 31st period (3.1 s), once.
    assert_eq!(returned.len(), 1, "{returned:?}");
    let (step, event) = returned[0];
    assert_eq!(step, 31);
    match event {
        WorldEvent::BallReturned { from, to } => {
            assert!(
                (from - Point2::new(500.0, 1459.0)).norm() < 1.0,
                "from {from}"
            );
            assert_eq!(to, Point2::origin());
        }
        other => panic!("expected BallReturned, got {other:?}"),
    }
    assert!(world.ball_position().coords.norm() < 1e-3);
    assert!(world.ball_velocity().norm() < 1e-6);
}

#[test]
fn the_referee_returns_a_ball_in_a_goal_to_the_next_free_spot() {
    // A robot covers the centre spot, so the ball goes to the next spot.
    let mut world = world_with(Pose::new(0.0, 0.0, 0.0), Point2::new(2100.0, 0.0));
    let events: Vec<_> = (0..35).flat_map(|_| world.step().events).collect();
    assert_eq!(
        events,
        vec![WorldEvent::BallReturned {
            from: events.first().map_or(Point2::origin(), |e| match e {
                WorldEvent::BallReturned { from, .. } => *from,
                WorldEvent::RobotBumped { .. } => Point2::origin(),
            }),
            to: Point2::new(0.0, 500.0),
        }]
    );
    assert!(world.pitch().in_goal(match events[0] {
        WorldEvent::BallReturned { from, .. } => from,
        WorldEvent::RobotBumped { .. } => Point2::origin(),
    }));
    assert!((world.ball_position() - Point2::new(0.0, 500.0)).norm() < 1e-3);
}

#[test]
fn a_ball_in_open_play_is_left_alone() {
    let mut world = world_with(Pose::new(-1500.0, 0.0, 0.0), Point2::new(500.0, 500.0));
    assert!((0..50).all(|_| world.step().events.is_empty()));
    assert!((world.ball_position() - Point2::new(500.0, 500.0)).norm() < 1e-3);
}

#[test]
fn placement_outside_the_pitch_or_non_finite_is_refused() {
    let mut world = World::new(WorldConfig::noiseless(), 1).unwrap();
    for pose in [
        Pose::new(2500.0, 0.0, 0.0),
        Pose::new(0.0, 1450.0, 0.0),
        Pose::new(f64::NAN, 0.0, 0.0),
        Pose::new(0.0, 0.0, f64::INFINITY),
    ] {
        assert!(
            matches!(
                world.set_robot_pose(R0, pose),
                Err(SimError::BadPlacement { .. })
            ),
            "{pose:?}"
        );
    }
    for p in [
        Point2::new(0.0, 1490.0),
        Point2::new(2100.0, 900.0),
        Point2::new(f64::NAN, 0.0),
    ] {
        assert!(
            matches!(
                world.set_ball_position(p),
                Err(SimError::BadPlacement { .. })
            ),
            "{p}"
        );
    }
    assert_eq!(
        world.set_robot_pose(RobotId(1), Pose::new(0.0, 0.0, 0.0)),
        Err(SimError::UnknownRobot {
            robot: RobotId(1),
            count: 1
        })
    );
    assert!(world.set_command(RobotId(3), WalkingCommand::Stop).is_err());
    assert!(world.robot_pose(RobotId(1)).is_err());
    assert!(world.onboard_readings(RobotId(1)).is_err());
}

#[test]
fn placement_moves_bodies_and_senses_again() {
    let mut world = World::new(WorldConfig::noiseless(), 1).unwrap();
    world
        .set_robot_pose(R0, Pose::new(1500.0, 800.0, 0.0))
        .unwrap();
    assert!((world.robot_pose(R0).unwrap().position - Point2::new(1500.0, 800.0)).norm() < 1e-3);
    let r = world.onboard_readings(R0).unwrap();
    assert!((r.infrared_range.unwrap() - 350.0).abs() < 0.5);
    world.set_ball_position(Point2::new(2100.0, 0.0)).unwrap();
    assert!((world.ball_position() - Point2::new(2100.0, 0.0)).norm() < 1e-3);
    let seen = world.onboard_readings(R0).unwrap().ball.unwrap();
    assert!((seen.distance - (600f64.powi(2) + 800f64.powi(2)).sqrt()).abs() < 1e-2);
    assert_eq!(
        world.overhead_observation().ball,
        Some(world.ball_position())
    );
}

#[test]
fn invalid_config_is_refused() {
    let mut config = WorldConfig::default();
    config.timing.substeps = 7;
    assert!(matches!(
        World::new(config, 1),
        Err(SimError::InvalidConfig { .. })
    ));
}

#[test]
fn the_camera_misses_and_noise_follow_the_config() {
    let mut config = WorldConfig::noiseless();
    config.camera.miss_probability = 1.0;
    let world = World::new(config, 1).unwrap();
    assert_eq!(world.overhead_observation().ball, None);
    assert_eq!(world.overhead_observation().robots[0].pose, None);
    let mut world = World::new(WorldConfig::default(), 2).unwrap();
    let mut errors = Vec::new();
    for _ in 0..200 {
        world.step();
        if let Some(ball) = world.overhead_observation().ball {
            errors.push((ball - world.ball_position()).x);
        }
    }
    let n = errors.len() as f64;
    let std = (errors.iter().map(|e| e * e).sum::<f64>() / n).sqrt();
    assert!((std - 10.0).abs() < 2.0, "camera x std {std}");
    assert!(n < 200.0 && n > 180.0, "about 2 % missed: {n} of 200 seen");
}

/// Every number the world reports after adversarial placements and steps is finite.
fn assert_all_finite(world: &World, context: &str) {
    for index in 0..world.robot_count() {
        let robot = RobotId(index as u32);
        let pose = world.robot_pose(robot).unwrap();
        assert!(
            pose.position.x.is_finite() && pose.position.y.is_finite() && pose.heading.is_finite(),
            "{context}: robot {index} at {pose:?}"
        );
        let readings = world.onboard_readings(robot).unwrap();
        assert!(readings.goal_bearing.is_finite(), "{context}: {readings:?}");
        assert!(
            readings.infrared_range.is_none_or(f64::is_finite),
            "{context}: {readings:?}"
        );
        if let Some(ball) = readings.ball {
            assert!(
                ball.distance.is_finite() && ball.bearing.is_finite(),
                "{context}: {readings:?}"
            );
        }
    }
    let ball = world.ball_position();
    assert!(
        ball.x.is_finite() && ball.y.is_finite(),
        "{context}: ball at {ball:?}"
    );
    let observation = world.overhead_observation();
    for sighting in &observation.robots {
        if let Some(pose) = sighting.pose {
            assert!(
                pose.position.x.is_finite()
                    && pose.position.y.is_finite()
                    && pose.heading.is_finite(),
                "{context}: seen at {pose:?}"
            );
        }
    }
    if let Some(ball) = observation.ball {
        assert!(
            ball.x.is_finite() && ball.y.is_finite(),
            "{context}: ball seen at {ball:?}"
        );
    }
}

#[test]
fn no_placement_can_put_a_non_finite_number_into_the_world() {
    let extremes = [
        0.0,
        -0.0,
        1.0,
        -500.0,
        7.0,
        1e6,
        1e30,
        1e39,
        1e308,
        -1e308,
        f64::MAX,
        f64::MIN,
        f64::MIN_POSITIVE,
        f64::EPSILON,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
    ];
    let mut world = World::new(WorldConfig::default(), 7).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut accepted = 0;
    for &x in &extremes {
        for &y in &extremes {
            for &heading in &extremes {
                let pose = Pose {
                    position: Point2::new(x, y),
                    heading,
                };
                if world.set_robot_pose(R0, pose).is_ok() {
                    accepted += 1;
                }
                let _ = world.set_ball_position(Point2::new(heading, x));
                let command = WalkingCommand::ALL[rng.random_range(0..WalkingCommand::ALL.len())];
                world.set_command(R0, command).unwrap();
                world.step();
                assert_all_finite(&world, &format!("after placing at {pose:?}"));
            }
        }
    }
    // Sane values are still accepted: the check refuses only what would poison the world.
    assert!(accepted > 0);
    assert!(
        world
            .set_robot_pose(R0, Pose::new(0.0, 0.0, 1e308))
            .unwrap_err()
            .to_string()
            .contains("heading"),
        "the refusal names the heading"
    );
}
