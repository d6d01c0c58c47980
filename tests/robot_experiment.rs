//! The experiment on a tiny budget: it completes, writes its table, CSV files and figures, and two runs with the
//! same seeds write identical tables and CSV files.

use experiment::{ExperimentConfig, Method, run_experiment};
use robot_client::LearningConfig;

use crate::util::temporary_dir;

/// Two seeds, two generations of four, a 3 s maximum run time, two test starts; every method, both schedules
/// (the robustness study's conditions are covered by the unit tests).
fn tiny() -> ExperimentConfig {
    ExperimentConfig {
        seeds: 2,
        learning: LearningConfig {
            generations: 2,
            ga: ga::GaConfig {
                population_size: 4,
                ..ga::GaConfig::default()
            },
            max_run_time_s: 3.0,
            ..LearningConfig::default()
        },
        methods: Method::ALL.to_vec(),
        disturbance: None,
        test_starts: 2,
        ..ExperimentConfig::default()
    }
}

/// The whole experiment machinery end to end, twice, into two directories.
#[test]
fn a_tiny_experiment_writes_its_table_and_figures_deterministically() {
    let config = tiny();
    let mut outputs = Vec::new();
    for attempt in ["a", "b"] {
        let dir = temporary_dir(&format!("experiment-{attempt}"));
        let results = run_experiment(&config, &|_, _, _| {}).expect("the experiment runs");
        assert_eq!(
            results.outcomes.len(),
            2 * 4 * 2,
            "conditions × methods × seeds"
        );
        let written = results.write(&dir).expect("the results are written");
        let read = |name: &str| {
            std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
        };
        let table = read("results.md");
        for needle in [
            "| ball_chasing | GA, roulette (paper) |",
            "| position_reaching | hand-written FLC |",
            "random search",
            "GA, tournament",
            "## episodic schedule",
            "Mann–Whitney",
            "figures/fitness_alternating_ball_chasing.png",
        ] {
            assert!(table.contains(needle), "results.md lacks {needle:?}");
        }
        let generations = read("generations.csv");
        // Header + 2 conditions × 2 behaviours × 4 methods × 2 generations.
        assert_eq!(generations.lines().count(), 1 + 2 * 2 * 4 * 2);
        assert_eq!(read("seeds.csv").lines().count(), 1 + 2 * 4 * 2 * 2);
        let figures: Vec<_> = written
            .iter()
            .filter(|p| p.extension().is_some_and(|e| e == "png"))
            .collect();
        assert_eq!(
            figures.len(),
            2 * 2 * 2,
            "a fitness figure and a trajectory per condition and behaviour"
        );
        for figure in figures {
            let bytes = std::fs::read(figure).expect("the figure exists");
            assert!(
                bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
                "{} is a PNG",
                figure.display()
            );
        }
        outputs.push((table, generations, read("seeds.csv")));
        std::fs::remove_dir_all(&dir).expect("clean up");
    }
    assert_eq!(
        outputs[0], outputs[1],
        "the same seeds give the same table and CSV files"
    );
}
