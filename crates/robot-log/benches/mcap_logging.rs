//! The cost of the MCAP log: the paper's whole simulated experiment (both behaviours alternating, 30 generations ×
//! 10 individuals each, 600 runs) over the in-process link, without a log and with the full MCAP log and its
//! ground truth, written to a file: on a thread of its own (as `robot-client --in-process` runs it) and on the
//! robot's thread (the logger's whole cost, for reference); prints the file's size per run once.
//!
//! Run briefly: `cargo bench -p robot-client --bench mcap_logging -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;
use std::path::Path;
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use robot_client::{
    Learner, LearningConfig, LearningObserver, LearningSummary, LocalLink, NoopObserver,
};
use robot_log::threaded_local_log;
use robot_log::truth::LocalGroundTruth;
use robot_log::write::McapLogger;
use sim::{World, WorldConfig};

fn link() -> LocalLink {
    LocalLink::new(
        World::new(WorldConfig::default(), 1).expect("a world"),
        false,
    )
}

/// The paper's learning over `link`, reported to `observer`.
fn paper_learner<O: LearningObserver>(
    link: LocalLink,
    observer: O,
) -> Learner<LocalLink, LocalLink, O> {
    Learner::new(
        LearningConfig::default(),
        None,
        link.clone(),
        link,
        observer,
        None,
    )
    .expect("a valid setting")
}

fn without_log() -> LearningSummary {
    let link = link();
    paper_learner(link, NoopObserver)
        .run()
        .expect("the learning runs")
}

/// The log on the robot's thread.
fn with_log_on_this_thread(path: &Path) -> LearningSummary {
    let link = link();
    let logger =
        McapLogger::create(path, LocalGroundTruth::new(link.clone())).expect("the log file");
    let mut learner = paper_learner(link, logger);
    learner.run().expect("the learning runs")
}

/// The log on a thread of its own, the truth read on the robot's thread and handed over, as `learn` writes it.
fn with_log(path: &Path) -> LearningSummary {
    let link = link();
    let logger = threaded_local_log(path, &link).expect("the log file");
    let mut learner = paper_learner(link, logger);
    let summary = learner.run().expect("the learning runs");
    learner
        .into_observer()
        .join()
        .finish()
        .expect("the log is complete");
    summary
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
    group.bench_function("with_mcap_log_on_the_robots_thread", |b| {
        b.iter(|| black_box(with_log_on_this_thread(&path)));
    });
    group.finish();
    // Not when criterion only profiles one variant (`--profile-time`).
    if !std::env::args().any(|argument| argument == "--profile-time") {
        interleaved(&path);
    }
    let _ = std::fs::remove_file(&path);
}

/// How many rounds of the three variants the interleaved measurement takes.
const ROUNDS: usize = 7;

/// The three variants in turn, [`ROUNDS`] times, so that all see the same machine load (others' builds come and
/// go on the shared machine); prints the median wall time of each, and the log's share on top as the median of the
/// rounds' own ratios (a round's three runs are seconds apart, so they share the load best).
fn interleaved(path: &Path) {
    let mut times: [Vec<f64>; 3] = Default::default();
    for _ in 0..ROUNDS {
        let start = Instant::now();
        black_box(without_log());
        times[0].push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        black_box(with_log(path));
        times[1].push(start.elapsed().as_secs_f64());
        let start = Instant::now();
        black_box(with_log_on_this_thread(path));
        times[2].push(start.elapsed().as_secs_f64());
    }
    let median = |mut samples: Vec<f64>| {
        samples.sort_by(f64::total_cmp);
        samples[samples.len() / 2]
    };
    let on_top = |variant: usize| {
        let ratios = times[variant]
            .iter()
            .zip(&times[0])
            .map(|(with, without)| (with / without - 1.0) * 100.0);
        median(ratios.collect())
    };
    let (own, robots) = (on_top(1), on_top(2));
    let [without, with, on_robots] = times.map(median);
    eprintln!(
        "interleaved, {ROUNDS} rounds: medians without a log {without:.3} s, with the log on its own thread {with:.3} s, \
         on the robot's thread {on_robots:.3} s; the log on top (median of the rounds): {own:+.1} % on its own thread, \
         {robots:+.1} % on the robot's thread"
    );
}

criterion_group!(benches, bench);
criterion_main!(benches);
