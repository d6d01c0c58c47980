//! Runs in a fitted model per second per core: the calibrated learning's inner loop. One thread scores a controller
//! from 16 seeded starts in a world like the target one (its motion model is `worlds/real-robot.json`'s), each start
//! a whole run with its recording of every period's rule strengths, for the hand-written FLC of each behaviour: in
//! the model world as the learner builds it (one physics step per control period) and, for comparison, with the
//! monitor's five.
//!
//! `cargo bench -p robot-client --bench in_model -- --warm-up-time 1 --measurement-time 5`; runs per second per
//! core = 16 / the time of one iteration.

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use robot_client::app::ModelRuns;
use robot_client::calibration::ModelSearch;
use robot_client::layers::behaviour::hand_written_consequents;
use robot_client::learning::MODEL_SUBSTEPS;
use robot_client::{Behaviours, LearnedBehaviour, LearningConfig};
use sim::WorldConfig;

fn bench(c: &mut Criterion) {
    let world: WorldConfig = serde_json::from_str(include_str!("../../../worlds/real-robot.json"))
        .expect("the target world");
    let config = LearningConfig::default();
    let behaviours = Behaviours::paper_default();
    let search = ModelSearch {
        starts: 16,
        first_seed: 1_000_000,
        max_sweeps: 0,
        threads: 1,
    };
    let mut model = world.clone();
    model.timing.substeps = MODEL_SUBSTEPS;
    for (name, world) in [("model_world", &model), ("five_substeps", &world)] {
        let mut group = c.benchmark_group(format!("in_model/16_runs_one_thread/{name}"));
        group
            .sample_size(10)
            .warm_up_time(Duration::from_secs(1))
            .measurement_time(Duration::from_secs(5));
        for behaviour in LearnedBehaviour::ALL {
            let genes =
                hand_written_consequents(&behaviours, behaviour).expect("the hand-written FLC");
            let runs = ModelRuns {
                world,
                config: &config,
                behaviours: &behaviours,
                behaviour,
                search: &search,
            };
            group.bench_function(behaviour.name(), |b| {
                b.iter(|| black_box(runs.score(&genes).expect("the runs")))
            });
        }
        group.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
