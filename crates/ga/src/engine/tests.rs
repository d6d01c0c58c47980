//! Tests of the engine: ask/tell, refusals, elitism, convergence and restore.

use super::*;
use crate::{Mutation, Selection};

/// M and K of the paper's ball-chasing behaviour: 27 rules, 6 walking commands.
const M: usize = 27;
const K: usize = 6;

/// The OneMax-style target problem: the share of genes equal to a fixed target chromosome.
fn share_of_target(chromosome: &Chromosome) -> f64 {
    let hits = chromosome
        .genes()
        .iter()
        .enumerate()
        .filter(|&(m, &g)| g == (m * 5 + 1) % K)
        .count();
    hits as f64 / chromosome.genes().len() as f64
}

fn engine(population_size: usize, seed: u64) -> Engine {
    let config = GaConfig {
        population_size,
        ..GaConfig::default()
    };
    Engine::new(config, M, K, seed).unwrap()
}

#[test]
fn ask_hands_out_the_same_individual_until_told() {
    let mut engine = engine(4, 1);
    let first = engine.ask();
    assert_eq!((first.index, first.generation), (0, 0));
    assert_eq!(first.chromosome, engine.population()[0]);
    assert_eq!(engine.ask(), first);
    assert_eq!(engine.tell(0, 0.5), Ok(None));
    assert_eq!(engine.ask().index, 1);
    // Out of order: 2 and 3 first; 1 is still the one asked for.
    assert_eq!(engine.tell(3, 0.1), Ok(None));
    assert_eq!(engine.tell(2, 0.2), Ok(None));
    assert_eq!(engine.ask().index, 1);
    assert_eq!(engine.fitness(), &[Some(0.5), None, Some(0.2), Some(0.1)]);
    let stats = engine
        .tell(1, 0.9)
        .unwrap()
        .expect("the last report closes the generation");
    assert_eq!(
        (stats.generation, stats.best_index, stats.max, stats.min),
        (0, 1, 0.9, 0.1)
    );
    assert_eq!(engine.generation(), 1);
    assert_eq!(engine.history(), &[stats]);
    assert_eq!(engine.fitness(), &[None; 4]);
    assert_eq!((engine.ask().index, engine.ask().generation), (0, 1));
}

#[test]
fn bad_fitness_is_refused_naming_value_and_individual() {
    let mut engine = engine(3, 1);
    engine.tell(0, 0.25).unwrap();
    for bad in [
        f64::NAN,
        f64::INFINITY,
        f64::NEG_INFINITY,
        -0.5,
        -f64::MIN_POSITIVE,
    ] {
        let error = engine.tell(2, bad).unwrap_err();
        assert!(
            matches!(error, GaError::InvalidFitness { index: 2, generation: 0, fitness }
                if fitness.to_bits() == bad.to_bits()),
            "{error:?}"
        );
        let message = error.to_string();
        assert!(message.contains(&format!("fitness {bad}")), "{message}");
        assert!(message.contains("individual 2"), "{message}");
    }
    assert_eq!(
        engine.fitness(),
        &[Some(0.25), None, None],
        "refusals change nothing"
    );
    assert_eq!(engine.ask().index, 1);
    assert_eq!(
        engine.tell(3, 0.5),
        Err(GaError::NoSuchIndividual {
            index: 3,
            population_size: 3
        })
    );
    assert_eq!(
        engine.tell(0, 0.5),
        Err(GaError::AlreadyEvaluated {
            index: 0,
            generation: 0
        })
    );
    assert_eq!(engine.tell(1, 0.0), Ok(None), "zero is a valid fitness");
}

#[test]
fn run_stops_at_a_bad_fitness_leaving_the_engine_where_it_was() {
    let mut engine = engine(5, 3);
    let mut calls = 0;
    let result = engine.run(2, |_| {
        calls += 1;
        if calls == 8 { f64::NAN } else { 0.5 }
    });
    assert!(matches!(
        result,
        Err(GaError::InvalidFitness {
            index: 2,
            generation: 1,
            ..
        })
    ));
    assert_eq!(engine.generation(), 1);
    assert_eq!(engine.fitness(), &[Some(0.5), Some(0.5), None, None, None]);
    assert_eq!(engine.run(1, |_| 0.5).unwrap().len(), 1);
    assert_eq!(engine.generation(), 2);
}

/// Checks which setting `Engine::new` refuses for a config change, gene and allele count.
fn check_refused(change: impl FnOnce(&mut GaConfig), genes: usize, alleles: usize, field: &str) {
    let mut config = GaConfig::default();
    change(&mut config);
    match Engine::new(config, genes, alleles, 0) {
        Err(GaError::InvalidConfig { field: refused, .. }) => assert_eq!(refused, field),
        other => panic!("expected `{field}` refused, got {other:?}"),
    }
}

#[test]
fn bad_settings_are_refused_by_name() {
    check_refused(|_| {}, 0, K, "genes");
    check_refused(|_| {}, M, 1, "alleles");
    check_refused(|_| {}, M, 0, "alleles");
    check_refused(|c| c.population_size = 0, M, K, "population_size");
    check_refused(|c| c.elite_count = 11, M, K, "elite_count");
    check_refused(
        |c| c.crossover_probability = f64::NAN,
        M,
        K,
        "crossover_probability",
    );
    check_refused(
        |c| c.mutation_probability = 1.5,
        M,
        K,
        "mutation_probability",
    );
    check_refused(
        |c| c.selection = Selection::Tournament { size: 0 },
        M,
        K,
        "selection.size",
    );
    let error = Engine::new(GaConfig::default(), M, 1, 0).unwrap_err();
    assert_eq!(
        error.to_string(),
        "invalid GA setting `alleles` = 1: expected at least 2"
    );
    assert!(
        Engine::new(GaConfig::default(), 1, 2, 0).is_ok(),
        "the smallest valid shape"
    );
}

#[test]
fn explicit_populations_are_checked() {
    let config = GaConfig {
        population_size: 2,
        ..GaConfig::default()
    };
    let chromosome = |genes: &[usize]| Chromosome::new(genes.to_vec());
    let check = |chromosomes: Vec<Chromosome>, expected: GaError| {
        assert_eq!(
            Engine::with_population(config, K, chromosomes, 0).unwrap_err(),
            expected
        );
    };
    check(
        vec![chromosome(&[0, 1])],
        GaError::PopulationSizeMismatch {
            expected: 2,
            found: 1,
        },
    );
    check(
        vec![chromosome(&[0, 1]), chromosome(&[0, 1, 2])],
        GaError::GeneCountMismatch {
            index: 1,
            expected: 2,
            found: 3,
        },
    );
    check(
        vec![chromosome(&[0, 1]), chromosome(&[5, 6])],
        GaError::AlleleOutOfRange {
            index: 1,
            gene: 1,
            allele: 6,
            alleles: K,
        },
    );
    assert!(matches!(
        Engine::with_population(config, K, vec![chromosome(&[]), chromosome(&[])], 0),
        Err(GaError::InvalidConfig { field: "genes", .. })
    ));
    let engine =
        Engine::with_population(config, K, vec![chromosome(&[0, 1]), chromosome(&[5, 0])], 0)
            .unwrap();
    assert_eq!((engine.gene_count(), engine.allele_count()), (2, K));
}

#[test]
fn the_first_generation_is_uniform_over_the_alleles() {
    let engine = engine(1000, 9);
    let mut counts = [0usize; K];
    for chromosome in engine.population() {
        assert_eq!(chromosome.genes().len(), M);
        for &g in chromosome.genes() {
            counts[g] += 1;
        }
    }
    let expected = (1000 * M) as f64 / K as f64;
    let chi2: f64 = counts
        .iter()
        .map(|&c| (c as f64 - expected).powi(2) / expected)
        .sum();
    assert!(
        chi2 < 20.52,
        "chi2 {chi2} (df 5, p = 0.001), counts {counts:?}"
    );
}

#[test]
fn the_same_seed_gives_the_same_evolution() {
    let mut a = engine(10, 77);
    let mut b = engine(10, 77);
    let mut c = engine(10, 78);
    assert_eq!(a.population(), b.population());
    assert_ne!(a.population(), c.population());
    a.run(10, share_of_target).unwrap();
    b.run(10, share_of_target).unwrap();
    c.run(10, share_of_target).unwrap();
    assert_eq!(a.population(), b.population());
    assert_eq!(a.history(), b.history());
    assert_ne!(a.history(), c.history());
}

#[test]
fn elitism_keeps_the_best_unchanged() {
    for (elite_count, selection) in [
        (1, Selection::Roulette),
        (3, Selection::Roulette),
        (2, Selection::Tournament { size: 2 }),
    ] {
        let config = GaConfig {
            population_size: 10,
            elite_count,
            crossover_probability: 0.9,
            mutation_probability: 0.5,
            selection,
            mutation: if elite_count == 3 {
                Mutation::OneGenePerOffspring
            } else {
                Mutation::PerGene
            },
        };
        let mut engine = Engine::new(config, M, K, 5).unwrap();
        for _ in 0..30 {
            let before = engine.population().to_vec();
            let mut fitness: Vec<f64> = before.iter().map(share_of_target).collect();
            // Some ties, so that the lower index must win them.
            fitness[7] = fitness[2];
            for (i, &f) in fitness.iter().enumerate() {
                engine.tell(i, f).unwrap();
            }
            let mut ranked: Vec<usize> = (0..10).collect();
            ranked.sort_by(|&a, &b| fitness[b].total_cmp(&fitness[a]).then(a.cmp(&b)));
            let stats = engine.history().last().unwrap();
            assert_eq!(stats.best_chromosome, before[ranked[0]]);
            assert_eq!(
                engine.population()[0],
                stats.best_chromosome,
                "the best survives"
            );
            for (slot, &i) in ranked[..elite_count].iter().enumerate() {
                assert_eq!(
                    engine.population()[slot],
                    before[i],
                    "elite {slot} unchanged"
                );
            }
        }
    }
}

#[test]
fn one_max_converges() {
    let mut engine = engine(30, 2003);
    let history = engine.run(60, share_of_target).unwrap();
    let first = history[0].mean;
    let last = history[59].mean;
    assert!(first < 0.3, "a random start scores about 1/6: {first}");
    // With the paper's p_m = 0.1 a gene is knocked off target about once in twelve breedings,
    // so the mean levels off near 0.5 (seeds 0 to 7 end between 0.40 and 0.53).
    assert!(
        last > 2.0 * first && last > first + 0.2,
        "mean went from {first} to {last}"
    );
    assert!(
        history[59].max > 0.55,
        "best of the last generation: {}",
        history[59].max
    );
}

#[test]
fn all_zero_fitness_still_evolves() {
    let mut engine = engine(10, 4);
    let start = engine.population().to_vec();
    let history = engine.run(5, |_| 0.0).unwrap();
    assert!(
        history
            .iter()
            .all(|s| s.mean == 0.0 && s.std_dev == 0.0 && s.best_index == 0)
    );
    assert_ne!(engine.population(), &start[..]);
}

#[test]
fn best_ever_is_the_highest_best_so_far() {
    let mut engine = engine(3, 8);
    assert!(engine.best_ever().is_none());
    let scores = [
        [0.1, 0.4, 0.2],
        [0.6, 0.3, 0.0],
        [0.6, 0.1, 0.2],
        [0.0, 0.2, 0.5],
    ];
    for generation in scores {
        for (i, f) in generation.into_iter().enumerate() {
            engine.tell(i, f).unwrap();
        }
    }
    let best = engine.best_ever().unwrap();
    assert_eq!(
        (best.generation, best.best_index, best.max),
        (1, 0, 0.6),
        "earliest of equals"
    );
    assert_eq!(best.best_chromosome, engine.history()[1].best_chromosome);
}

/// A fitness for the restore test with many significant digits, so that JSON must round-trip
/// floats exactly.
fn noisy_share(chromosome: &Chromosome) -> f64 {
    share_of_target(chromosome) * 0.987_654_321_234_567_9 + 1.0 / 3.0
}

#[test]
fn a_restored_engine_continues_exactly() {
    let generations = 12;
    let mut uninterrupted = engine(10, 11);
    uninterrupted.run(generations, noisy_share).unwrap();

    // Interrupted halfway through generation 5, restored, and continued by ask/tell with a
    // save and restore after every report.
    let mut engine = engine(10, 11);
    engine.run(5, noisy_share).unwrap();
    for _ in 0..5 {
        let candidate = engine.ask();
        engine
            .tell(candidate.index, noisy_share(&candidate.chromosome))
            .unwrap();
    }
    let json = serde_json::to_string(&engine).unwrap();
    let mut restored: Engine = serde_json::from_str(&json).unwrap();
    assert_eq!(restored.ask(), engine.ask());
    assert_eq!(restored.fitness(), engine.fitness());
    while restored.generation() < generations {
        let candidate = restored.ask();
        restored
            .tell(candidate.index, noisy_share(&candidate.chromosome))
            .unwrap();
        restored = serde_json::from_str(&serde_json::to_string(&restored).unwrap()).unwrap();
    }

    assert_eq!(restored.population(), uninterrupted.population());
    assert_eq!(restored.history(), uninterrupted.history());
    let bits = |engine: &Engine| -> Vec<[u64; 4]> {
        engine
            .history()
            .iter()
            .map(|s| [s.mean, s.std_dev, s.min, s.max].map(f64::to_bits))
            .collect()
    };
    assert_eq!(bits(&restored), bits(&uninterrupted));
    assert_eq!(
        serde_json::to_string(&restored).unwrap(),
        serde_json::to_string(&uninterrupted).unwrap(),
        "the whole state, generator included"
    );
    // And both go on drawing the same future.
    restored.run(3, noisy_share).unwrap();
    uninterrupted.run(3, noisy_share).unwrap();
    assert_eq!(restored.population(), uninterrupted.population());
}

#[test]
fn inconsistent_saved_states_are_refused() {
    let mut engine = engine(3, 2);
    engine.run(2, share_of_target).unwrap();
    engine.tell(1, 0.5).unwrap();
    let state: serde_json::Value = serde_json::to_value(&engine).unwrap();
    assert!(serde_json::from_value::<Engine>(state.clone()).is_ok());

    let check = |change: &dyn Fn(&mut serde_json::Value), expected: &str| {
        let mut bad = state.clone();
        change(&mut bad);
        let error = serde_json::from_value::<Engine>(bad)
            .unwrap_err()
            .to_string();
        assert!(
            error.contains(expected),
            "{error} should mention {expected}"
        );
    };
    check(&|s| s["population"][0][3] = 6.into(), "outside 0..6");
    check(
        &|s| s["population"][2] = serde_json::json!([0]),
        "chromosome 2 has 1 genes",
    );
    check(
        &|s| s["fitness"] = serde_json::json!([null, 0.5]),
        "lengths differ",
    );
    check(
        &|s| s["fitness"] = serde_json::json!([0.1, 0.5, 0.2]),
        "not closed",
    );
    check(&|s| s["fitness"][0] = (-1.0).into(), "fitness -1");
    check(&|s| s["generation"] = 3.into(), "history length");
    check(&|s| s["config"]["elite_count"] = 4.into(), "elite_count");
    check(&|s| s["allele_count"] = 1.into(), "alleles");
}
