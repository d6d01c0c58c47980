//! Several runs per individual and shared episode starts, over real TCP: the GA is told the mean of an
//! individual's runs, every individual of a generation starts from the same places, and a learning stopped between
//! two runs of one individual resumes to the same end.

use std::sync::mpsc::{Sender, channel};

use ga::GenerationStats;
use robot_client::{
    Checkpoint, EpisodeStarts, LearnOptions, LearnedBehaviour, LearningConfig, LearningObserver,
    NoopObserver, RunRecord, Schedule, WorldLink, learn,
};

use monitor_server::BackgroundServer;
use sim::WorldConfig;

use crate::util::{
    learn_options, link, server_config, small_learning, start_server, temporary_dir,
};

/// Ball-chasing alone, episodic, two runs per individual from shared starts.
fn config(seed: u64, generations: usize) -> LearningConfig {
    LearningConfig {
        runs_per_individual: 2,
        episode_starts: EpisodeStarts::Shared,
        ..small_learning(
            seed,
            generations,
            Schedule::Episodic {
                behaviour: Some(LearnedBehaviour::BallChasing),
            },
        )
    }
}

/// Forwards every scored run and closed generation to the test.
struct Recorder {
    runs: Sender<RunRecord>,
    generations: Sender<GenerationStats>,
}

impl LearningObserver for Recorder {
    fn on_run(&mut self, record: &RunRecord) {
        self.runs.send(record.clone()).unwrap();
    }

    fn on_generation(&mut self, _behaviour: LearnedBehaviour, stats: &GenerationStats) {
        self.generations.send(stats.clone()).unwrap();
    }
}

#[test]
fn the_ga_is_told_the_mean_of_an_individuals_runs_from_shared_starts() {
    // A noiseless world: no missed detection leaves a run without its start pose.
    let server = BackgroundServer::start(monitor_server::Config {
        world: WorldConfig::noiseless(),
        ..server_config(31, true)
    })
    .expect("the server starts");
    let (runs, run_records) = channel();
    let (generations, generation_stats) = channel();
    let options = learn_options(config(31, 2), server.address(), temporary_dir("trials"));
    let outcome = learn(options, Recorder { runs, generations }).expect("the learning runs");
    assert!(outcome.summary.finished);
    let runs: Vec<RunRecord> = run_records.try_iter().collect();
    let generations: Vec<GenerationStats> = generation_stats.try_iter().collect();
    assert_eq!(
        runs.len(),
        2 * 4 * 2,
        "2 generations × 4 individuals × 2 runs"
    );
    assert_eq!(outcome.summary.runs_scored, 16);
    assert_eq!(generations.len(), 2);

    for pair in runs.chunks_exact(2) {
        let (first, second) = (&pair[0], &pair[1]);
        assert_eq!(
            (first.generation, first.individual),
            (second.generation, second.individual)
        );
        assert_eq!(first.chromosome, second.chromosome);
        assert_eq!((first.trial, second.trial), (0, 1));
        assert_eq!(first.individual_fitness, None);
        let mean = (first.fitness.value + second.fitness.value) / 2.0;
        let told = second
            .individual_fitness
            .expect("the last run carries the mean");
        assert!((told - mean).abs() < 1e-12, "{told} vs {mean}");
    }
    for stats in &generations {
        let told: Vec<f64> = runs
            .iter()
            .filter(|run| run.generation == stats.generation)
            .filter_map(|run| run.individual_fitness)
            .collect();
        assert_eq!(told.len(), 4);
        let mean = told.iter().sum::<f64>() / 4.0;
        assert!((stats.mean - mean).abs() < 1e-9, "{stats:?} vs {mean}");
    }

    // Shared starts: the robot is placed at the same spot for every individual's k-th run of a generation (as the
    // monitor reports it after ball-searching turned on the spot), and elsewhere for the next run.
    let start = |generation: usize, individual: usize, trial: usize| {
        runs.iter()
            .find(|r| (r.generation, r.individual, r.trial) == (generation, individual, trial))
            .and_then(|r| r.start_pose)
            .expect("a start pose")
            .position
    };
    for generation in 0..2 {
        for trial in 0..2 {
            for individual in 1..4 {
                let apart =
                    (start(generation, individual, trial) - start(generation, 0, trial)).norm();
                assert!(
                    apart < 100.0,
                    "gen {generation} trial {trial}: {apart} mm apart"
                );
            }
        }
        let apart = (start(generation, 0, 0) - start(generation, 0, 1)).norm();
        assert!(
            apart > 100.0,
            "two runs of one individual from one start ({apart} mm)"
        );
    }
    std::fs::remove_dir_all(outcome.directory).unwrap();
}

#[test]
fn a_learning_stopped_between_two_runs_of_an_individual_resumes_to_the_same_end() {
    let interrupted = temporary_dir("trials-interrupted");
    let uninterrupted = temporary_dir("trials-uninterrupted");
    let options = |address, out: &std::path::Path, resume: bool, stop_after_runs| LearnOptions {
        config: config(32, 2),
        link: WorldLink::Remote(link(address)),
        out: (!resume).then(|| out.to_owned()),
        force: false,
        resume: resume.then(|| out.to_owned()),
        stop_after_runs,
        stop: robot_client::learning::StopFlag::default(),
        controls: None,
    };
    let server = start_server(32, true);
    let first = learn(
        options(server.address(), &interrupted, false, Some(3)),
        NoopObserver,
    )
    .unwrap();
    assert_eq!(
        first.summary.runs_scored, 3,
        "stopped after the first run of an individual"
    );
    let checkpoint = Checkpoint::load(&interrupted.join("checkpoint.json")).unwrap();
    assert_eq!(
        checkpoint.state.trials[LearnedBehaviour::BallChasing].runs,
        1
    );
    let resumed = learn(
        options(server.address(), &interrupted, true, None),
        NoopObserver,
    )
    .unwrap();
    assert!(resumed.summary.finished);
    drop(server);

    let fresh = start_server(32, true);
    let whole = learn(
        options(fresh.address(), &uninterrupted, false, None),
        NoopObserver,
    )
    .unwrap();
    assert_eq!(resumed.summary, whole.summary);
    let engine = |dir: &std::path::Path| {
        let checkpoint = Checkpoint::load(&dir.join("checkpoint.json")).unwrap();
        serde_json::to_string(&checkpoint.state.ball_chasing).unwrap()
    };
    assert_eq!(engine(&interrupted), engine(&uninterrupted));
    std::fs::remove_dir_all(interrupted).unwrap();
    std::fs::remove_dir_all(uninterrupted).unwrap();
}
