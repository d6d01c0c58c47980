//! Transfer and the noise-robust evaluation, over real TCP: a learning seeded from another's run directory starts
//! from that learning's last population and its checkpoint and log say so; with the mean of every evaluation, the
//! GA is told the mean of all runs a chromosome has had.

use std::collections::HashMap;
use std::sync::mpsc::{Sender, channel};

use robot_client::learning::{Evaluation, SeedKind, SeedPopulation};
use robot_client::{
    Behaviours, Checkpoint, LearnedBehaviour, LearningObserver, RunRecord, learn, learn_logged,
};
use robot_log::McapLog;

use crate::util::{BALL_CHASING_ALONE, learn_options, small_learning, start_server, temporary_dir};

/// Forwards every scored run to the test.
struct Recorder(Sender<RunRecord>);

impl LearningObserver for Recorder {
    fn on_run(&mut self, record: &RunRecord) {
        self.0.send(record.clone()).unwrap();
    }
}

#[test]
fn a_learning_seeded_from_a_run_directory_starts_from_its_last_population() {
    let server = start_server(41, false);
    let dir = temporary_dir("seed-source");
    let source = dir.join("source");
    learn(
        learn_options(
            small_learning(5, 2, BALL_CHASING_ALONE),
            server.address(),
            source.clone(),
        ),
        robot_client::NoopObserver,
    )
    .unwrap();
    let last = Checkpoint::load(&source.join("checkpoint.json"))
        .unwrap()
        .state
        .engine(LearnedBehaviour::BallChasing)
        .unwrap()
        .population()
        .to_vec();

    let mut config = small_learning(6, 1, BALL_CHASING_ALONE);
    let behaviours = config.validate().unwrap();
    let seed = SeedPopulation::load(std::slice::from_ref(&source), &config, &behaviours).unwrap();
    assert_eq!(seed.sources[0].kind, SeedKind::LastPopulation);
    config.seed_population = Some(seed);
    let (runs, records) = channel();
    let target = dir.join("target");
    let outcome = learn_logged(
        learn_options(config, server.address(), target.clone()),
        Recorder(runs),
        &McapLog,
    )
    .unwrap();
    let first_generation: Vec<_> = records
        .try_iter()
        .filter(|record| record.generation == 0)
        .map(|record| record.chromosome)
        .collect();
    assert_eq!(
        first_generation, last,
        "the first generation is the source's last population"
    );
    // The run directory and the log say where the seed came from.
    let checkpoint = Checkpoint::load(&target.join("checkpoint.json")).unwrap();
    let recorded = checkpoint.config.seed_population.unwrap();
    assert_eq!(recorded.sources[0].path, source);
    let log = std::fs::read(outcome.log.unwrap()).unwrap();
    let needle = source.display().to_string();
    assert!(
        log.windows(needle.len())
            .any(|window| window == needle.as_bytes()),
        "the log's configuration names the source"
    );
}

#[test]
fn with_the_mean_of_evaluations_the_ga_is_told_every_run_of_a_chromosome() {
    let server = start_server(42, false);
    let dir = temporary_dir("mean-of-evaluations");
    // A population of copies: every chromosome is evaluated again and again.
    let mut config = small_learning(7, 3, BALL_CHASING_ALONE);
    let behaviours: Behaviours = config.validate().unwrap();
    let rules = behaviours.rule_count(LearnedBehaviour::BallChasing);
    config.evaluation = Evaluation::MeanOfEvaluations;
    config.ga.mutation_probability = 0.0;
    config.ga.crossover_probability = 0.0;
    config.seed_population = Some(SeedPopulation {
        sources: Vec::new(),
        populations: robot_client::PerBehaviour::from_fn(|behaviour| {
            (behaviour == LearnedBehaviour::BallChasing)
                .then(|| vec![ga::Chromosome::new(vec![1; rules]); config.ga.population_size])
        }),
    });
    let (runs, records) = channel();
    learn(
        learn_options(config, server.address(), dir.join("run")),
        Recorder(runs),
    )
    .unwrap();
    let mut sums: HashMap<Vec<usize>, (f64, u32)> = HashMap::new();
    let mut checked = 0;
    for record in records.try_iter() {
        let entry = sums.entry(record.chromosome.genes().to_vec()).or_default();
        entry.0 += record.fitness.value;
        entry.1 += 1;
        let mean = entry.0 / f64::from(entry.1);
        let told = record.individual_fitness.unwrap();
        assert!(
            (told - mean).abs() < 1e-12,
            "told {told}, mean of its runs {mean}"
        );
        if entry.1 > 1 {
            checked += 1;
        }
    }
    assert!(
        checked >= 10,
        "chromosomes were evaluated again ({checked} repeats)"
    );
}
