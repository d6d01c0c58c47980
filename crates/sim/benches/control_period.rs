//! Wall time of one control period (100 ms of simulated time: 5 physics substeps, the motion
//! model, the referee and every sensor) with one and with four walking robots and the ball in
//! play, and the real-time factor that follows from it.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sim::{BallConfig, RobotId, RobotsConfig, WalkingCommand, World, WorldConfig};

/// A world with `robots` robots walking towards the ball near the centre.
fn world(robots: usize) -> World {
    let config = WorldConfig {
        robots: RobotsConfig::in_a_row(robots),
        ball: BallConfig {
            start: Point2::new(-600.0, 0.0),
            ..BallConfig::default()
        },
        ..WorldConfig::default()
    };
    World::new(config, 11).unwrap()
}

fn control_period(c: &mut Criterion) {
    let mut group = c.benchmark_group("control_period");
    for robots in [1usize, 4] {
        group.bench_function(format!("{robots}_robots"), |b| {
            let mut world = world(robots);
            let mut commands = ChaCha8Rng::seed_from_u64(3);
            let mut periods = 0u64;
            b.iter(|| {
                // A new random walking command every second, mostly walking.
                if periods.is_multiple_of(10) {
                    for i in 0..world.robot_count() {
                        let c = WalkingCommand::ALL[commands.random_range(0..5)];
                        world.set_command(RobotId(i as u32), c).unwrap();
                    }
                }
                periods += 1;
                black_box(world.step())
            });
        });
    }
    group.finish();
}

/// Prints the real-time factor: simulated seconds per wall second over 20 000 periods.
fn real_time_factor(_c: &mut Criterion) {
    for robots in [1usize, 4] {
        let mut world = world(robots);
        for i in 0..robots {
            world
                .set_command(RobotId(i as u32), WalkingCommand::LeftForward)
                .unwrap();
        }
        let periods = 20_000u32;
        let start = std::time::Instant::now();
        for _ in 0..periods {
            black_box(world.step());
        }
        let wall = start.elapsed();
        let simulated = Duration::from_nanos(world.time_ns());
        println!(
            "real-time factor, {robots} robot(s): {:.0} (simulated {:.0} s in {:.3} s wall, {:.2} µs per period)",
            simulated.as_secs_f64() / wall.as_secs_f64(),
            simulated.as_secs_f64(),
            wall.as_secs_f64(),
            wall.as_secs_f64() * 1e6 / f64::from(periods)
        );
    }
}

criterion_group!(benches, control_period, real_time_factor);
criterion_main!(benches);
