//! The MCAP log of a short learning over TCP, written through the same entry point the binary uses, reads back
//! with the statistics the run directory holds.

use robot_client::{LOG_FILE, LearnedBehaviour, NoopObserver, Schedule, learn_logged};
use robot_log::McapLog;
use robot_review::{Readable, Review};

use crate::util::{learn_options, small_learning, start_server, temporary_dir};

/// The alternating schedule, population 4, two generations each, against a monitor server over TCP, logged.
#[test]
fn a_short_learning_over_tcp_writes_a_log_that_reviews_as_its_history() {
    let server = start_server(7, false);
    let out = temporary_dir("log");
    let options = learn_options(
        small_learning(7, 2, Schedule::Alternating),
        server.address(),
        out.clone(),
    );
    let outcome = learn_logged(options, NoopObserver, &McapLog).expect("the learning runs");
    assert!(outcome.summary.finished);
    let path = out.join(LOG_FILE);
    assert_eq!(outcome.log.as_deref(), Some(path.as_path()));
    assert!(path.exists(), "{} is written", path.display());

    let review = Review::read(&path).expect("the log reads back");
    assert_eq!(review.readable, Readable::Whole);
    assert_eq!(review.metadata["seed"], "7");
    assert_eq!(review.runs.len(), 16, "2 behaviours × 2 generations × 4");
    let path = review
        .default_run(LearnedBehaviour::BallChasing)
        .and_then(|run| review.path(run))
        .expect("the default run's path is kept");
    assert!(
        review.truth && !path.truth_robot.is_empty() && !path.truth_ball.is_empty(),
        "a simulated monitor serves the ground truth"
    );
    assert!(!path.monitor_robot.is_empty());
    for behaviour in LearnedBehaviour::ALL {
        let text = std::fs::read_to_string(out.join(behaviour.name()).join("history.json"))
            .expect("the history is written");
        let history: Vec<ga::GenerationStats> =
            serde_json::from_str(&text).expect("the history parses");
        let logged: Vec<_> = review
            .generations
            .iter()
            .filter(|g| g.behaviour == behaviour.name())
            .collect();
        assert_eq!(
            logged.len(),
            history.len(),
            "{behaviour}: one message per generation"
        );
        assert_eq!(history.len(), 2);
        for (message, stats) in logged.iter().zip(&history) {
            assert_eq!(message.generation, stats.generation);
            assert_eq!(message.mean, stats.mean);
            assert_eq!(message.std_dev, stats.std_dev);
            assert_eq!(message.min, stats.min);
            assert_eq!(message.max, stats.max);
            assert_eq!(message.best_index, stats.best_index);
            assert_eq!(message.best_chromosome, stats.best_chromosome.genes());
        }
    }
}

/// The same seeds over TCP, against two fresh monitors, write the same log byte for byte (the ground truth read
/// over the logger's own batched subscription included).
#[test]
fn the_same_seeds_over_tcp_write_the_same_log() {
    let logs: Vec<Vec<u8>> = ["same-1", "same-2"]
        .into_iter()
        .map(|name| {
            let server = start_server(9, false);
            let out = temporary_dir(name);
            let options = learn_options(
                small_learning(9, 2, Schedule::Alternating),
                server.address(),
                out.clone(),
            );
            assert!(
                learn_logged(options, NoopObserver, &McapLog)
                    .expect("the learning runs")
                    .summary
                    .finished
            );
            std::fs::read(out.join(LOG_FILE)).expect("the log is written")
        })
        .collect();
    assert!(logs[0].len() > 10_000, "{} bytes", logs[0].len());
    assert!(
        logs[0] == logs[1],
        "{} bytes against {}",
        logs[0].len(),
        logs[1].len()
    );
}
