//! The cost of the MCAP log: the paper's whole simulated experiment (both behaviours alternating, 30 generations ×
//! 10 individuals each, 600 runs) over the in-process link, without a log and with the full MCAP log and its
//! ground truth, written to a file; prints the file's size per run once.
//!
//! Run briefly: `cargo bench -p robot-client --bench mcap_logging -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use robot_client::{
    Learner, LearningConfig, LearningSummary, LocalGroundTruth, LocalLink, McapLogger, NoopObserver,
};
use sim::{World, WorldConfig};

fn link() -> LocalLink {
    LocalLink::new(
        World::new(WorldConfig::default(), 1).expect("a world"),
        false,
    )
}

fn without_log() -> LearningSummary {
    let link = link();
    Learner::new(
        LearningConfig::default(),
        None,
        link.clone(),
        link,
        NoopObserver,
        None,
    )
    .expect("a valid setting")
    .run()
    .expect("the learning runs")
}

fn with_log(path: &Path) -> LearningSummary {
    let link = link();
    let logger =
        McapLogger::create(path, LocalGroundTruth::new(link.clone())).expect("the log file");
    let mut learner = Learner::new(
        LearningConfig::default(),
        None,
        link.clone(),
        link,
        logger,
        None,
    )
    .expect("a valid setting");
    learner.run().expect("the learning runs")
}

fn bench(c: &mut Criterion) {
    let path = std::env::temp_dir().join(format!("robot-client-bench-{}.mcap", std::process::id()));
    let summary = with_log(&path);
    let bytes = std::fs::metadata(&path).expect("the log was written").len();
    eprintln!(
        "mcap log of the whole experiment: {bytes} bytes for {} runs ({:.1} KiB per run, {:.0} s simulated)",
        summary.runs_scored,
        bytes as f64 / summary.runs_scored as f64 / 1024.0,
        summary.simulated_time_s
    );
    let mut group = c.benchmark_group("mcap_logging/paper_experiment_600_runs");
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    group.bench_function("without_log", |b| b.iter(|| black_box(without_log())));
    group.bench_function("with_mcap_log", |b| b.iter(|| black_box(with_log(&path))));
    group.finish();
    let _ = std::fs::remove_file(&path);
}

criterion_group!(benches, bench);
criterion_main!(benches);
