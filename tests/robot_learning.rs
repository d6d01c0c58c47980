//! A short learning over real TCP: populations, statistics, controllers and a checkpoint come out.

use robot_client::{Checkpoint, LearnedBehaviour, NoopObserver, Schedule, learn};

use crate::util::{learn_options, small_learning, start_server, temporary_dir};

/// The paper's alternating schedule, population 4, two generations each, against a monitor server over TCP.
#[test]
fn a_short_learning_produces_populations_statistics_controllers_and_a_checkpoint() {
    let server = start_server(5, false);
    let out = temporary_dir("learning");
    let options = learn_options(
        small_learning(5, 2, Schedule::Alternating),
        server.address(),
        out.clone(),
    );
    let outcome = learn(options, NoopObserver).expect("the learning runs");
    assert!(outcome.summary.finished);
    assert_eq!(
        outcome.summary.runs_scored, 16,
        "2 behaviours × 2 generations × 4 individuals"
    );
    for behaviour in LearnedBehaviour::ALL {
        let summary = outcome
            .summary
            .behaviour(behaviour)
            .expect("both are learned");
        assert_eq!(summary.generations, 2);
        assert!(
            summary
                .best_fitness
                .is_some_and(|f| (0.0..=1.0).contains(&f))
        );
        for generation in 0..2 {
            let path = out
                .join(behaviour.name())
                .join(format!("gen-{generation:03}.json"));
            let text = std::fs::read_to_string(&path)
                .expect("the best controller of each generation is saved");
            let controller =
                fuzzy::Controller::from_json(&text).expect("in fuzzy's controller format");
            let rules = if behaviour == LearnedBehaviour::BallChasing {
                27
            } else {
                9
            };
            assert_eq!(controller.rule_count(), rules);
        }
        assert!(out.join(behaviour.name()).join("history.json").exists());
    }
    let checkpoint = Checkpoint::load(&out.join("checkpoint.json")).expect("the checkpoint loads");
    for behaviour in LearnedBehaviour::ALL {
        let engine = checkpoint
            .state
            .engine(behaviour)
            .expect("both engines are checkpointed");
        assert_eq!(engine.history().len(), 2);
        assert_eq!(engine.population().len(), 4);
    }
    assert_eq!(checkpoint.state.runs_scored, 16);
    assert!(out.join("summary.json").exists());
    std::fs::remove_dir_all(out).unwrap();
}
