//! Wall time of one whole simulated learning: ball-chasing alone, 30 generations × 10 individuals,
//! in lockstep over loopback TCP (an embedded monitor server; its threads anywhere, or the robot's and the server's
//! on one core as `learn` runs them) and over the in-process link.
//!
//! Run briefly: `cargo bench -p robot-client --bench learning -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use monitor_server::BackgroundServer;
use robot_client::link::{TcpBody, TcpMonitor};
use robot_client::{
    LearnedBehaviour, Learner, LearningConfig, LearningSummary, LinkConfig, LocalLink,
    NoopObserver, Schedule,
};
use sim::{World, WorldConfig};

/// The paper's setting (population 10, p_c 0.2, p_m 0.1, 30 generations), ball-chasing alone.
fn experiment() -> LearningConfig {
    LearningConfig {
        schedule: Schedule::Alone {
            behaviour: LearnedBehaviour::BallChasing,
        },
        ..LearningConfig::default()
    }
}

fn over_tcp() -> LearningSummary {
    over_tcp_on(None)
}

/// Over TCP with the robot's and the server's threads on one core, as `learn` runs an embedded monitor.
fn over_tcp_sharing_a_core() -> LearningSummary {
    over_tcp_on(core_affinity::get_core_ids().and_then(|cores| cores.first().copied()))
}

fn over_tcp_on(core: Option<core_affinity::CoreId>) -> LearningSummary {
    // On a thread of its own, so that pinning it (and the server thread it starts) leaves criterion's alone.
    std::thread::spawn(move || {
        if let Some(core) = core {
            core_affinity::set_for_current(core);
        }
        learn_over_tcp()
    })
    .join()
    .expect("the learning thread")
}

fn learn_over_tcp() -> LearningSummary {
    let server = BackgroundServer::start(monitor_server::Config {
        seed: 1,
        ..monitor_server::Config::default()
    })
    .expect("the embedded server starts");
    let link = LinkConfig::new(server.address());
    let body = TcpBody::connect(link.clone(), None).expect("a body");
    let monitor = TcpMonitor::connect(link).expect("a monitor");
    let summary = Learner::new(experiment(), None, body, monitor, NoopObserver, None)
        .expect("a valid setting")
        .run()
        .expect("the learning runs");
    server.stop();
    summary
}

fn in_process() -> LearningSummary {
    let link = LocalLink::new(
        World::new(WorldConfig::default(), 1).expect("a world"),
        false,
    );
    Learner::new(experiment(), None, link.clone(), link, NoopObserver, None)
        .expect("a valid setting")
        .run()
        .expect("the learning runs")
}

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("experiment/ball_chasing_alone_30x10");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    group.bench_function("tcp_lockstep", |b| b.iter(|| black_box(over_tcp())));
    group.bench_function("tcp_lockstep_one_core", |b| {
        b.iter(|| black_box(over_tcp_sharing_a_core()))
    });
    group.bench_function("in_process", |b| b.iter(|| black_box(in_process())));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
