//! The experiment on a tiny budget: it completes, every method gets the same budget, and it is deterministic.

use ga::{Engine, GaConfig, GenerationStats, Mutation};
use sim::WorldConfig;

use super::*;
use crate::run::run_from_starts;
use robot_client::layers::behaviour::hand_written_consequents;
use robot_client::learning::StopFlag;
use robot_client::{Behaviours, EpisodeStarts, LearnedBehaviour, LearningConfig, Schedule};

/// Two seeds, two generations of four, a 4 s maximum run time, four test starts, both schedules.
fn tiny(methods: Vec<Method>, disturbance: Option<Disturbance>) -> ExperimentConfig {
    ExperimentConfig {
        seeds: 2,
        learning: LearningConfig {
            generations: 2,
            ga: GaConfig {
                population_size: 4,
                ..GaConfig::default()
            },
            max_run_time_s: 4.0,
            ..LearningConfig::default()
        },
        methods,
        disturbance,
        test_starts: 4,
        threads: 2,
        ..ExperimentConfig::default()
    }
}

#[test]
fn every_method_gets_the_same_budget_and_the_hand_written_flc_never_changes() {
    let config = tiny(Method::ALL.to_vec(), None);
    let results = run_experiment(&config, &|_, _, _| {}).unwrap();
    assert_eq!(
        results.outcomes.len(),
        2 * 4 * 2,
        "conditions × methods × seeds"
    );
    let behaviours = Behaviours::paper_default();
    for outcome in &results.outcomes {
        assert_eq!(outcome.runs_scored, 2 * 2 * 4, "{outcome:?}");
        assert_eq!(outcome.behaviours.len(), 2);
        for b in &outcome.behaviours {
            assert_eq!(b.history.len(), 2);
            assert!((0.0..=1.0).contains(&b.best_fitness));
            assert!(b.test_successes <= 4);
            assert_eq!(
                b.run_ends.total(),
                2 * 4,
                "every scored run is counted once"
            );
            if outcome.method == Method::HandWritten {
                let hand = hand_written_consequents(&behaviours, b.behaviour).unwrap();
                assert_eq!(b.best_chromosome.genes(), &hand[..]);
            }
        }
    }
    // Random search really draws new chromosomes every generation (nothing is inherited).
    let random = results
        .outcomes
        .iter()
        .find(|o| o.method == Method::RandomSearch)
        .unwrap();
    let history = &random.behaviours[0].history;
    assert_ne!(history[0].best_chromosome, history[1].best_chromosome);
}

#[test]
fn the_same_seeds_give_the_same_results_whatever_the_threads() {
    let mut config = tiny(
        vec![Method::Ga, Method::RandomSearch],
        Some(Disturbance::default()),
    );
    config.schedules = vec![Schedule::Episodic { behaviour: None }];
    let one = run_experiment(
        &ExperimentConfig {
            threads: 1,
            ..config.clone()
        },
        &|_, _, _| {},
    )
    .unwrap();
    let two = run_experiment(&config, &|_, _, _| {}).unwrap();
    assert_eq!(one.outcomes, two.outcomes);
    assert_eq!(one.results_markdown(), two.results_markdown());
    assert_eq!(one.generations_csv(), two.generations_csv());
    assert_eq!(
        one.outcomes.len(),
        2 * 2 * 2,
        "plain and disturbed × methods × seeds"
    );
    // The disturbed world is another world: its learnings differ from the plain ones.
    assert_ne!(one.outcomes[0].behaviours, one.outcomes[4].behaviours);
}

#[test]
fn disturbance_and_conditions() {
    let world = WorldConfig::default();
    let disturbed = Disturbance::default().apply(&world);
    assert_eq!(disturbed.camera.position_std_mm, 30.0);
    assert!((disturbed.camera.heading_std - 6f64.to_radians()).abs() < 1e-15);
    assert_eq!(
        (
            disturbed.camera.miss_probability,
            disturbed.motion.slip.probability,
            disturbed.onboard.ball_miss_probability
        ),
        (0.15, 0.10, 0.20)
    );
    let config = ExperimentConfig::default();
    let names: Vec<String> = config.conditions().iter().map(Condition::name).collect();
    assert_eq!(
        names,
        [
            "alternating",
            "episodic",
            "alternating_disturbed",
            "episodic_disturbed"
        ]
    );
    assert_eq!(config.world_of(config.conditions()[3]), disturbed);
    config.validate().unwrap();
    assert_eq!(
        (
            config.seeds,
            config.learning.generations,
            config.learning.ga.population_size
        ),
        (10, 30, 10)
    );
}

#[test]
fn bad_settings_are_refused_by_name() {
    let check = |edit: &dyn Fn(&mut ExperimentConfig), field: &str| {
        let mut config = ExperimentConfig::default();
        edit(&mut config);
        let error = config.validate().unwrap_err().to_string();
        assert!(error.contains(field), "{error} should name {field}");
    };
    check(&|c| c.seeds = 0, "seeds");
    check(&|c| c.methods.clear(), "methods");
    check(&|c| c.schedules.clear(), "schedules");
    check(&|c| c.test_starts = 0, "test_starts");
    check(&|c| c.tournament_size = 0, "tournament_size");
    check(&|c| c.first_seed = u64::MAX, "first_seed");
    check(&|c| c.learning.generations = 0, "generations");
    check(
        &|c| {
            c.disturbance = Some(Disturbance {
                miss_probability: 2.0,
                ..Disturbance::default()
            })
        },
        "miss_probability",
    );
}

#[test]
fn methods_parse_by_name() {
    for method in Method::ALL {
        assert_eq!(method.name().parse::<Method>(), Ok(method));
    }
    assert_eq!("random-search".parse::<Method>(), Ok(Method::RandomSearch));
    assert!(
        "annealing"
            .parse::<Method>()
            .unwrap_err()
            .contains("annealing")
    );
}

/// Random search inherits nothing, even from a GA set to mutate one gene per offspring: after one generation no
/// chromosome shares more than 16 of its 27 genes with any parent (two uniform chromosomes share 1/K = 1/6 on
/// average), whereas the paper GA's offspring are near-copies of their parents.
#[test]
fn random_search_redraws_every_gene_whatever_the_mutation_mode() {
    let base = GaConfig {
        population_size: 30,
        mutation: Mutation::OneGenePerOffspring,
        ..GaConfig::default()
    };
    let closest_parent = |method: Method| {
        let mut engine = Engine::new(method.ga_config(base, 2), 27, 6, 7).unwrap();
        let parents = engine.population().to_vec();
        for index in 0..30 {
            engine.tell(index, 0.5).unwrap();
        }
        engine
            .population()
            .iter()
            .map(|child| {
                parents
                    .iter()
                    .map(|parent| {
                        parent
                            .genes()
                            .iter()
                            .zip(child.genes())
                            .filter(|(a, b)| a == b)
                            .count()
                    })
                    .max()
                    .unwrap()
            })
            .max()
            .unwrap()
    };
    let random = closest_parent(Method::RandomSearch);
    assert!(random <= 16, "{random}");
    assert!(
        closest_parent(Method::Ga) >= 25,
        "the GA's offspring inherit"
    );
}

#[test]
fn shared_starts_are_checked_against_each_schedule() {
    let mut config = ExperimentConfig {
        schedules: vec![Schedule::Episodic { behaviour: None }],
        ..ExperimentConfig::default()
    };
    config.learning.episode_starts = EpisodeStarts::Shared;
    config.validate().unwrap();
    config.schedules.push(Schedule::Alternating);
    let error = config.validate().unwrap_err().to_string();
    assert!(error.contains("episode_starts"), "{error}");
}

#[test]
fn validation_tests_the_generation_best_that_did_best_from_the_validation_starts() {
    let mut config = tiny(vec![Method::RandomSearch], None);
    config.schedules = vec![Schedule::Episodic { behaviour: None }];
    config.seeds = 1;
    config.learning.generations = 3;
    let plain = run_experiment(&config, &|_, _, _| {}).unwrap();
    config.validation_starts = 3;
    let validated = run_experiment(&config, &|_, _, _| {}).unwrap();
    let behaviours = Behaviours::paper_default();
    let world = config.world_of(config.conditions()[0]);
    for (p, v) in plain.outcomes[0]
        .behaviours
        .iter()
        .zip(&validated.outcomes[0].behaviours)
    {
        assert_eq!(p.validation_mean_fitness, None);
        assert_eq!(
            p.history, v.history,
            "validation does not touch the learning"
        );
        let learning = LearningConfig {
            seed: 1,
            schedule: config.schedules[0],
            ..config.learning.clone()
        };
        let means: Vec<f64> = v
            .history
            .iter()
            .map(|stats| {
                let controller = behaviours
                    .controller(v.behaviour, stats.best_chromosome.genes())
                    .unwrap();
                run_from_starts(&controller, &world, &learning, config.validation_seed, 3)
                    .unwrap()
                    .mean_fitness
            })
            .collect();
        let best = means.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let chosen = v
            .history
            .iter()
            .position(|stats| stats.best_chromosome == v.best_chromosome)
            .expect("the tested controller is a generation's best");
        assert_eq!(v.validation_mean_fitness, Some(means[chosen]));
        assert_eq!(means[chosen], best, "{means:?}");
    }
    let error = ExperimentConfig {
        validation_seed: config.test_seed + 2,
        ..config
    }
    .validate()
    .unwrap_err()
    .to_string();
    assert!(error.contains("validation_seed"), "{error}");
}

/// The learning learns: with five runs per individual from shared starts, 15 generations of position-reaching
/// (750 runs) raise the generation mean well above the first generation's, and the last generation's best reaches
/// the target from more test starts than the first generation's best.
#[test]
fn a_less_noisy_evaluation_learns_position_reaching() {
    let config = ExperimentConfig {
        seeds: 1,
        learning: LearningConfig {
            generations: 15,
            runs_per_individual: 5,
            episode_starts: EpisodeStarts::Shared,
            ga: GaConfig {
                mutation_probability: 0.05,
                ..GaConfig::default()
            },
            ..LearningConfig::default()
        },
        schedules: vec![Schedule::Episodic {
            behaviour: Some(LearnedBehaviour::PositionReaching),
        }],
        methods: vec![Method::Ga],
        disturbance: None,
        test_starts: 20,
        ..ExperimentConfig::default()
    };
    let results = run_experiment(&config, &|_, _, _| {}).unwrap();
    let outcome = &results.outcomes[0].behaviours[0];
    assert_eq!(outcome.behaviour, LearnedBehaviour::PositionReaching);
    let history = &outcome.history;
    let (first, last) = (history[0].mean, history[history.len() - 1].mean);
    assert!(
        last >= 0.15 && last >= 2.0 * first,
        "generation mean {first:.3} → {last:.3}"
    );
    let successes = |stats: &GenerationStats| {
        let behaviours = Behaviours::paper_default();
        let controller = behaviours
            .controller(outcome.behaviour, stats.best_chromosome.genes())
            .unwrap();
        let learning = LearningConfig {
            seed: config.first_seed,
            schedule: config.schedules[0],
            ..config.learning.clone()
        };
        run_from_starts(&controller, &config.world, &learning, config.test_seed, 20)
            .unwrap()
            .successes
    };
    let (before, after) = (
        successes(&history[0]),
        successes(&history[history.len() - 1]),
    );
    assert!(
        after >= 10 && after >= before + 5,
        "test successes of the generation best: {before} → {after} of 20"
    );
}

/// A transfer experiment small enough for a test: two seeds, a few generations of four.
fn tiny_transfer(threads: usize) -> transfer::TransferConfig {
    let mut config = transfer::TransferConfig::new(WorldConfig::default().without_noise());
    config.seeds = 2;
    for learning in [&mut config.simulation, &mut config.online] {
        learning.ga.population_size = 4;
        learning.generations = 2;
        learning.max_run_time_s = 4.0;
    }
    config.simulation.runs_per_individual = 1;
    config.test_starts = 3;
    config.threads = threads;
    config
}

#[test]
fn the_transfer_seeds_the_on_line_learning_with_the_simulations_population_whatever_the_threads() {
    let one = transfer::run_transfer(&tiny_transfer(1), &|_, _, _| {}).unwrap();
    let two = transfer::run_transfer(&tiny_transfer(2), &|_, _, _| {}).unwrap();
    assert_eq!(one.seeds_csv(), two.seeds_csv());
    assert_eq!(one.results_markdown(), two.results_markdown());
    // 6 conditions × 2 seeds; the unrefined simulation controller runs nothing on-line.
    assert_eq!(one.outcomes.len(), 12);
    for outcome in &one.outcomes {
        let simulation = one
            .simulations
            .iter()
            .find(|s| s.seed == outcome.seed)
            .unwrap();
        for behaviour in LearnedBehaviour::ALL {
            let online = outcome.behaviour(behaviour).unwrap();
            let simulated = simulation.behaviour(behaviour).unwrap();
            match outcome.condition {
                transfer::TransferCondition::Simulation => {
                    assert_eq!(outcome.runs_scored, 0);
                    assert_eq!(online.tested, simulated.controller);
                    assert_eq!(online.test, simulated.in_target);
                }
                condition => {
                    assert_eq!(outcome.runs_scored, 2 * 2 * 4, "{condition:?}");
                    let first = &online.history[0];
                    // A seeded learning's first generation is the simulation's last population; the others are not.
                    let seeded = simulated.population.contains(&first.best_chromosome);
                    assert_eq!(seeded, condition.seeded(), "{condition:?}");
                }
            }
        }
    }
}

#[test]
fn transfer_settings_are_checked() {
    let mut config = tiny_transfer(1);
    config.online.ga.population_size = 5;
    let error = config.validate().unwrap_err().to_string();
    assert!(error.contains("population"), "{error}");
    let mut config = tiny_transfer(1);
    config.conditions.clear();
    assert!(
        config
            .validate()
            .unwrap_err()
            .to_string()
            .contains("conditions")
    );
}

#[test]
fn saved_simulation_learnings_give_the_same_transfer_and_other_settings_are_refused() {
    let config = tiny_transfer(2);
    let first = transfer::run_transfer(&config, &|_, _, _| {}).unwrap();
    let saved = transfer::SavedSimulations {
        simulation: config.simulation.clone(),
        simulation_world: config.simulation_world.clone(),
        simulations: first.simulations.clone(),
    };
    let again = transfer::run_transfer_from(&config, Some(saved.clone()), &|_, _, _| {}).unwrap();
    assert_eq!(again.seeds_csv(), first.seeds_csv());
    let mut other = config.clone();
    other.first_seed = 5;
    let error = transfer::run_transfer_from(&other, Some(saved), &|_, _, _| {}).unwrap_err();
    assert!(error.to_string().contains("simulations"), "{error}");
}

/// A fresh, empty directory under the system's temporary directory.
pub(crate) fn fresh_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("experiment-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Every file under `dir` (but the plan's own and the jobs' results) with its bytes, by path relative to `dir`.
fn report_files(dir: &std::path::Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    let mut files = std::collections::BTreeMap::new();
    let mut pending = vec![dir.to_owned()];
    while let Some(next) = pending.pop() {
        for entry in std::fs::read_dir(&next).unwrap() {
            let path = entry.unwrap().path();
            let relative = path
                .strip_prefix(dir)
                .unwrap()
                .to_string_lossy()
                .into_owned();
            if relative == PLAN_FILE || relative == JOBS_DIR {
                continue;
            }
            if path.is_dir() {
                pending.push(path);
            } else {
                files.insert(relative, std::fs::read(&path).unwrap());
            }
        }
    }
    files
}

/// Both schedules' plain and disturbed worlds are in the jobs; the GA and the hand-written FLC, two seeds.
pub(crate) fn tiny_plan_config() -> ExperimentConfig {
    let mut config = tiny(
        vec![Method::Ga, Method::HandWritten],
        Some(Disturbance::default()),
    );
    config.schedules = vec![Schedule::Episodic { behaviour: None }];
    config
}

#[test]
fn a_plan_run_job_by_job_reports_the_single_machine_files_byte_for_byte() {
    let config = tiny_plan_config();
    let single = fresh_dir("single");
    run_experiment(&config, &|_, _, _| {})
        .unwrap()
        .write(&single)
        .unwrap();

    let dir = fresh_dir("plan");
    let plan = Plan::new(&config).unwrap();
    assert_eq!(plan.jobs().len(), 2 * 2 * 2, "conditions × methods × seeds");
    assert_eq!(plan.job(3).unwrap().index, 3);
    // The disturbed condition's jobs carry its world, not the nominal one.
    assert_eq!(plan.jobs()[4].condition_name, "episodic_disturbed");
    assert_eq!(
        plan.jobs()[4].world,
        config.world_of(config.conditions()[1])
    );
    assert_ne!(plan.jobs()[4].world, plan.jobs()[0].world);
    plan.write(&dir).unwrap();
    // Every job from the plan as read back, as separate machines would; in reverse, to show order is no matter.
    let read = Plan::read(&dir).unwrap();
    assert_eq!(read, plan);
    for index in (0..read.jobs().len()).rev() {
        assert!(matches!(
            read.run_job(&dir, index, &StopFlag::default()).unwrap(),
            JobRun::Ran(_)
        ));
    }
    let report = Plan::read(&dir).unwrap().report(&dir).unwrap();
    assert!(report.missing.is_empty());
    let expected = report_files(&single);
    assert!(expected.contains_key("results.md") && expected.contains_key("seeds.csv"));
    assert!(expected.keys().any(|name| name.ends_with(".png")));
    assert_eq!(
        report_files(&dir),
        expected,
        "results.md, the CSV files and the figures are the single-machine run's"
    );

    // A finished job is skipped, its result untouched.
    let result = Plan::result_path(&dir, 5);
    let before = std::fs::read(&result).unwrap();
    assert!(matches!(
        plan.run_job(&dir, 5, &StopFlag::default()).unwrap(),
        JobRun::AlreadyDone(_)
    ));
    assert_eq!(std::fs::read(&result).unwrap(), before);

    // Two jobs lost (and a killed run's stray temporary file): the report says so and still writes what it can.
    std::fs::remove_file(Plan::result_path(&dir, 2)).unwrap();
    std::fs::remove_file(Plan::result_path(&dir, 3)).unwrap();
    std::fs::write(dir.join(JOBS_DIR).join(".job-00002.json.1-2.tmp"), "{\"cut").unwrap();
    let partial = plan.report(&dir).unwrap();
    assert_eq!(partial.missing, vec![2, 3]);
    let results = std::fs::read_to_string(dir.join("results.md")).unwrap();
    assert!(
        results.starts_with(
            "> **Partial report**: 2 of the plan's 8 jobs have no result yet (jobs 2-3"
        ),
        "{results}"
    );
    let missing = std::fs::read_to_string(dir.join(MISSING_FILE)).unwrap();
    assert_eq!(
        missing,
        "job,condition,method,seed\n2,episodic,hand_written,1\n3,episodic,hand_written,2\n"
    );
    assert_eq!(
        std::fs::read_to_string(dir.join("seeds.csv"))
            .unwrap()
            .lines()
            .count(),
        1 + 6 * 2,
        "the six jobs done, two behaviours each"
    );
    // The lost jobs run again (the same bytes as before) and the complete report is the single-machine one.
    plan.run_job(&dir, 2, &StopFlag::default()).unwrap();
    plan.run_job(&dir, 3, &StopFlag::default()).unwrap();
    assert!(plan.report(&dir).unwrap().missing.is_empty());
    let mut after = report_files(&dir);
    assert!(
        !after.contains_key(MISSING_FILE),
        "the stale list is removed"
    );
    after.retain(|name, _| !name.starts_with(JOBS_DIR));
    assert_eq!(after, expected);
    let _ = std::fs::remove_dir_all(&single);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn job_ranges_are_compact() {
    assert_eq!(job_ranges(&[]), "");
    assert_eq!(job_ranges(&[4]), "4");
    assert_eq!(job_ranges(&[0, 1, 2, 5, 7, 8, 9]), "0-2, 5, 7-9");
}

#[test]
fn edited_foreign_and_misplaced_plan_files_are_refused_by_name() {
    let mut config = tiny(vec![Method::HandWritten], None);
    config.seeds = 2;
    config.schedules = vec![Schedule::Episodic {
        behaviour: Some(LearnedBehaviour::PositionReaching),
    }];
    let dir = fresh_dir("refused");
    let plan = Plan::new(&config).unwrap();
    plan.write(&dir).unwrap();
    let error = plan.write(&dir).unwrap_err().to_string();
    assert!(error.contains("already holds a plan"), "{error}");
    let out_of_range = plan.run_job(&dir, 2, &StopFlag::default()).unwrap_err();
    assert!(
        matches!(
            out_of_range,
            ExperimentError::JobOutOfRange { job: 2, jobs: 2 }
        ),
        "{out_of_range}"
    );
    assert_eq!(
        out_of_range.to_string(),
        "job 2 is out of range: the plan has 2 jobs, 0 to 1"
    );
    plan.run_job(&dir, 0, &StopFlag::default()).unwrap();
    let plan_path = dir.join(PLAN_FILE);
    let original = std::fs::read_to_string(&plan_path).unwrap();

    let refused = |text: &str| {
        std::fs::write(&plan_path, text).unwrap();
        let error = Plan::read(&dir).unwrap_err();
        assert!(matches!(error, ExperimentError::Plan { .. }), "{error}");
        let message = error.to_string();
        assert!(
            message.contains(&plan_path.display().to_string()),
            "{message}"
        );
        message
    };
    // An edited number: the fingerprint no longer matches.
    let edited = original.replacen("\"test_starts\": 4", "\"test_starts\": 5", 1);
    assert_ne!(edited, original);
    assert!(refused(&edited).contains("changed after"));
    let foreign = original.replacen(env!("CARGO_PKG_VERSION"), "0.0.1-other", 1);
    assert!(refused(&foreign).contains("version \"0.0.1-other\""));
    let other_format = original.replacen("\"format_version\": 1", "\"format_version\": 99", 1);
    assert!(refused(&other_format).contains("format version is 99"));
    assert!(refused("{\"a\":").contains("not JSON"));
    assert!(refused("{\"format\": \"something else\"}").contains("its format is"));
    std::fs::write(&plan_path, &original).unwrap();
    let plan = Plan::read(&dir).unwrap();

    // A result edited, or put in another job's place, or of another plan, is refused and left in place.
    let result_path = Plan::result_path(&dir, 0);
    let result = std::fs::read_to_string(&result_path).unwrap();
    let result_refused = |path: &std::path::Path, text: &str, index: usize| {
        std::fs::write(path, text).unwrap();
        let error = plan.run_job(&dir, index, &StopFlag::default()).unwrap_err();
        assert!(
            matches!(error, ExperimentError::JobResult { .. }),
            "{error}"
        );
        assert_eq!(
            std::fs::read_to_string(path).unwrap(),
            text,
            "left as it was"
        );
        let message = plan.report(&dir).unwrap_err().to_string();
        assert!(message.contains(&path.display().to_string()), "{message}");
        message
    };
    let seed_edited = result.replacen("\"seed\":1,", "\"seed\":7,", 1);
    assert_ne!(seed_edited, result);
    assert!(result_refused(&result_path, &seed_edited, 0).contains("changed after"));
    std::fs::write(&result_path, &result).unwrap();
    let elsewhere = Plan::result_path(&dir, 1);
    assert!(result_refused(&elsewhere, &result, 1).contains("result of job 0"));
    std::fs::remove_file(&elsewhere).unwrap();
    let other = Plan::new(&ExperimentConfig {
        test_starts: 3,
        ..config.clone()
    })
    .unwrap();
    let other_dir = fresh_dir("refused-other");
    other.write(&other_dir).unwrap();
    std::fs::write(Plan::result_path(&other_dir, 0), &result).unwrap();
    let error = other
        .run_job(&other_dir, 0, &StopFlag::default())
        .unwrap_err()
        .to_string();
    assert!(error.contains("belongs to another plan"), "{error}");
    std::fs::write(&result_path, &result).unwrap();
    assert!(matches!(
        plan.run_job(&dir, 0, &StopFlag::default()).unwrap(),
        JobRun::AlreadyDone(_)
    ));
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(&other_dir);
}

/// A plan stopped while its jobs run keeps the jobs it finished, writes nothing for the one it stopped, and the
/// next run does the rest: the report is the single-machine run's, byte for byte.
#[test]
fn a_stopped_plan_keeps_its_finished_jobs_and_the_next_run_does_the_rest() {
    let config = tiny_plan_config();
    let single = fresh_dir("stopped-single");
    run_experiment(&config, &|_, _, _| {})
        .unwrap()
        .write(&single)
        .unwrap();

    let dir = fresh_dir("stopped");
    let plan = Plan::new(&config).unwrap();
    plan.write(&dir).unwrap();
    let stop = StopFlag::default();
    // Asked when the first job is done, while the other thread is in the middle of the next.
    let error = plan
        .run_locally(&dir, 2, &stop, &|_, _, _| stop.request())
        .unwrap_err();
    assert!(matches!(error, ExperimentError::Stopped), "{error}");
    let missing = plan.collect(&dir).unwrap().missing;
    let jobs = plan.jobs().len();
    assert!(
        !missing.is_empty() && missing.len() < jobs,
        "some jobs done, some not: {missing:?}"
    );

    plan.run_locally(&dir, 2, &StopFlag::default(), &|_, _, _| {})
        .unwrap();
    assert!(plan.report(&dir).unwrap().missing.is_empty());
    assert_eq!(report_files(&dir), report_files(&single));
    let _ = std::fs::remove_dir_all(&single);
    let _ = std::fs::remove_dir_all(&dir);
}
