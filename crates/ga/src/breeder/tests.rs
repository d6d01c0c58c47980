//! Tests of the breeding operators: observed rates and frequencies against their probabilities.

use rand::SeedableRng;
use rand::distr::Bernoulli;
use rand_chacha::ChaCha8Rng;

use super::*;

/// Pearson's chi-square statistic of observed counts against expected counts.
fn chi_square(observed: &[usize], expected: &[f64]) -> f64 {
    observed
        .iter()
        .zip(expected)
        .map(|(&o, &e)| (o as f64 - e).powi(2) / e)
        .sum()
}

/// Asserts that `successes` of `trials` is within four standard errors of probability `p`.
fn assert_rate(what: &str, successes: usize, trials: usize, p: f64) {
    let observed = successes as f64 / trials as f64;
    let standard_error = (p * (1.0 - p) / trials as f64).sqrt();
    assert!(
        (observed - p).abs() <= 4.0 * standard_error,
        "{what}: observed {observed}, expected {p} ± {}",
        4.0 * standard_error
    );
}

/// Counts how often each index is drawn.
fn histogram(draws: &[usize], bins: usize) -> Vec<usize> {
    let mut counts = vec![0; bins];
    for &d in draws {
        counts[d] += 1;
    }
    counts
}

fn rng() -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(2003)
}

// Chi-square critical values at p = 0.001, by degrees of freedom.
const CHI2_3: f64 = 16.27;
const CHI2_5: f64 = 20.52;
const CHI2_9: f64 = 27.88;
const CHI2_25: f64 = 52.62;

#[test]
fn crossover_happens_at_rate_p_c_with_a_uniform_cut() {
    let mut rng = rng();
    let p_c = Bernoulli::new(0.2).unwrap();
    let trials = 20_000;
    let mut crossed = 0;
    let mut cuts = vec![0; 27];
    for _ in 0..trials {
        let mut first = vec![0; 27];
        let mut second = vec![1; 27];
        if let Some(cut) = crossover(&mut first, &mut second, &p_c, &mut rng) {
            crossed += 1;
            cuts[cut] += 1;
            assert!((1..27).contains(&cut));
            assert!(first[..cut].iter().all(|&g| g == 0) && first[cut..].iter().all(|&g| g == 1));
            assert!(second[..cut].iter().all(|&g| g == 1) && second[cut..].iter().all(|&g| g == 0));
        } else {
            assert_eq!((first, second), (vec![0; 27], vec![1; 27]), "untouched");
        }
    }
    assert_rate("crossover", crossed, trials, 0.2);
    assert_eq!(cuts[0], 0);
    let expected = vec![crossed as f64 / 26.0; 26];
    let chi2 = chi_square(&cuts[1..], &expected);
    assert!(
        chi2 < CHI2_25,
        "cut points not uniform: chi2 {chi2}, {cuts:?}"
    );
}

#[test]
fn crossover_extremes_and_single_gene_chromosomes() {
    let mut rng = rng();
    let never = Bernoulli::new(0.0).unwrap();
    let always = Bernoulli::new(1.0).unwrap();
    for _ in 0..100 {
        assert_eq!(crossover(&mut [0, 0], &mut [1, 1], &never, &mut rng), None);
        assert_eq!(
            crossover(&mut [0, 0], &mut [1, 1], &always, &mut rng),
            Some(1)
        );
        assert_eq!(
            crossover(&mut [0], &mut [1], &always, &mut rng),
            None,
            "M = 1 has no cut"
        );
    }
}

#[test]
fn mutation_redraws_genes_at_rate_p_m_uniformly_over_all_alleles() {
    let mut rng = rng();
    let p_m = Bernoulli::new(0.1).unwrap();
    let chromosomes = 10_000;
    let mut redrawn = 0;
    let mut changed = 0;
    let mut alleles = vec![0; 6];
    for _ in 0..chromosomes {
        let mut genes = vec![3; 27];
        redrawn += mutate(&mut genes, 6, &p_m, &mut rng);
        changed += genes.iter().filter(|&&g| g != 3).count();
        for &g in &genes {
            alleles[g] += 1;
        }
    }
    let trials = chromosomes * 27;
    assert_rate("redraw", redrawn, trials, 0.1);
    assert_rate("change", changed, trials, 0.1 * 5.0 / 6.0);
    // The redrawn genes are uniform over all six alleles, the current one (3) included.
    let mut redraws = alleles.clone();
    redraws[3] -= trials - redrawn;
    let expected = vec![redrawn as f64 / 6.0; 6];
    let chi2 = chi_square(&redraws, &expected);
    assert!(
        chi2 < CHI2_5,
        "replacements not uniform: chi2 {chi2}, {redraws:?}"
    );
}

/// The chi-square critical value for 8 degrees of freedom at p = 0.001.
const CHI2_8: f64 = 26.12;

#[test]
fn one_gene_mutation_redraws_one_uniform_gene_at_rate_p_m() {
    let mut rng = rng();
    let p_m = Bernoulli::new(0.1).unwrap();
    let chromosomes = 20_000;
    let mut redrawn = 0;
    let mut positions = vec![0usize; 9];
    for _ in 0..chromosomes {
        let mut genes = vec![6; 9];
        if mutate_one_gene(&mut genes, 6, &p_m, &mut rng) {
            redrawn += 1;
        }
        // The redrawn allele is in 0..6, so the one changed gene is the one that is no longer 6.
        let changed: Vec<usize> = (0..9).filter(|&i| genes[i] != 6).collect();
        assert!(changed.len() <= 1, "{genes:?}");
        for i in changed {
            positions[i] += 1;
        }
    }
    assert_rate("redraw", redrawn, chromosomes, 0.1);
    let expected = vec![redrawn as f64 / 9.0; 9];
    let chi2 = chi_square(&positions, &expected);
    assert!(
        chi2 < CHI2_8,
        "mutated positions not uniform: chi2 {chi2}, {positions:?}"
    );
}

#[test]
fn mutation_extremes() {
    let mut rng = rng();
    let mut genes = vec![2; 27];
    assert_eq!(
        mutate(&mut genes, 6, &Bernoulli::new(0.0).unwrap(), &mut rng),
        0
    );
    assert_eq!(genes, vec![2; 27]);
    assert_eq!(
        mutate(&mut genes, 6, &Bernoulli::new(1.0).unwrap(), &mut rng),
        27
    );
    assert!(genes.iter().all(|&g| g < 6));
}

#[test]
fn roulette_frequencies_follow_fitness() {
    let mut rng = rng();
    let fitness = [0.0, 1.0, 2.0, 3.0, 4.0, 0.0];
    let draws = 100_000;
    let mut out = Vec::new();
    roulette(&fitness, draws, &mut rng, &mut Vec::new(), &mut out);
    assert_eq!(out.len(), draws);
    let counts = histogram(&out, fitness.len());
    assert_eq!(
        (counts[0], counts[5]),
        (0, 0),
        "zero fitness is never selected: {counts:?}"
    );
    let expected: Vec<f64> = fitness[1..5]
        .iter()
        .map(|f| f / 10.0 * draws as f64)
        .collect();
    let chi2 = chi_square(&counts[1..5], &expected);
    assert!(
        chi2 < CHI2_3,
        "chi2 {chi2}, counts {counts:?}, expected {expected:?}"
    );
}

#[test]
fn roulette_is_uniform_when_every_fitness_is_zero() {
    let mut rng = rng();
    let draws = 100_000;
    let mut out = Vec::new();
    roulette(&[0.0; 10], draws, &mut rng, &mut Vec::new(), &mut out);
    let counts = histogram(&out, 10);
    let chi2 = chi_square(&counts, &[draws as f64 / 10.0; 10]);
    assert!(chi2 < CHI2_9, "chi2 {chi2}, counts {counts:?}");
}

#[test]
fn roulette_copes_with_huge_and_lone_fitness() {
    let mut rng = rng();
    let mut out = Vec::new();
    roulette(&[f64::MAX; 4], 4_000, &mut rng, &mut Vec::new(), &mut out);
    assert!(
        histogram(&out, 4).iter().all(|&c| c > 800),
        "sum must not overflow"
    );
    out.clear();
    roulette(
        &[0.0, 0.0, 0.7, 0.0],
        1_000,
        &mut rng,
        &mut Vec::new(),
        &mut out,
    );
    assert!(out.iter().all(|&i| i == 2));
}

#[test]
fn tournament_of_two_favours_the_fitter() {
    let mut rng = rng();
    // Distinct fitness: with two contestants drawn with replacement, the individual of rank r
    // (r others below it) wins with probability ((r + 1)² − r²) / n².
    let fitness = [0.5, 0.1, 0.9, 0.3];
    let rank = [2.0, 0.0, 3.0, 1.0];
    let draws = 100_000;
    let mut out = Vec::new();
    tournament(&fitness, 2, draws, &mut rng, &mut out);
    let counts = histogram(&out, 4);
    let expected: Vec<f64> = rank
        .iter()
        .map(|r: &f64| ((r + 1.0).powi(2) - r.powi(2)) / 16.0 * draws as f64)
        .collect();
    let chi2 = chi_square(&counts, &expected);
    assert!(
        chi2 < CHI2_3,
        "chi2 {chi2}, counts {counts:?}, expected {expected:?}"
    );
}

#[test]
fn tournament_of_one_is_uniform() {
    let mut rng = rng();
    let draws = 100_000;
    let mut out = Vec::new();
    tournament(
        &[9.0, 0.0, 1.0, 5.0, 2.0, 7.0],
        1,
        draws,
        &mut rng,
        &mut out,
    );
    let chi2 = chi_square(&histogram(&out, 6), &[draws as f64 / 6.0; 6]);
    assert!(chi2 < CHI2_5, "chi2 {chi2}");
}

#[test]
fn elites_are_ranked_best_first_lower_index_first_among_equals() {
    let fitness = [0.3, 0.9, 0.1, 0.9, 0.5, 0.0];
    let mut ranking = Vec::new();
    for (count, expected) in [
        (0, &[][..]),
        (1, &[1][..]),
        (2, &[1, 3][..]),
        (3, &[1, 3, 4][..]),
        (6, &[1, 3, 4, 0, 2, 5][..]),
    ] {
        rank_elites(&fitness, count, &mut ranking);
        assert_eq!(ranking, expected, "count {count}");
    }
}

/// A population of `n` chromosomes of `genes` genes, individual `i` all `i % alleles`.
fn striped(n: usize, genes: usize, alleles: usize) -> Vec<Chromosome> {
    (0..n)
        .map(|i| Chromosome::new(vec![i % alleles; genes]))
        .collect()
}

#[test]
fn breeding_puts_elites_first_and_copies_of_parents_after() {
    let config = GaConfig {
        population_size: 6,
        elite_count: 2,
        crossover_probability: 0.0,
        mutation_probability: 0.0,
        ..GaConfig::default()
    };
    let old = striped(6, 5, 6);
    let mut population = old.clone();
    let fitness = [0.1, 0.0, 0.8, 0.3, 0.9, 0.0];
    Breeder::default().breed(&config, 6, &mut population, &fitness, &mut rng());
    assert_eq!(population.len(), 6);
    assert_eq!(population[0], old[4], "the best first");
    assert_eq!(population[1], old[2]);
    for child in &population[2..] {
        let parent = child.genes()[0];
        assert!(fitness[parent] > 0.0, "a zero-fitness parent was selected");
        assert_eq!(child, &old[parent], "no crossover or mutation at p = 0");
    }
}

#[test]
fn breeding_does_not_depend_on_reused_buffers() {
    let config = GaConfig {
        population_size: 7,
        crossover_probability: 0.7,
        mutation_probability: 0.3,
        ..GaConfig::default()
    };
    let fitness = [0.4, 0.1, 0.7, 0.2, 0.0, 0.9, 0.5];
    let mut used = Breeder::default();
    let mut warm_up = striped(7, 9, 6);
    used.breed(&config, 6, &mut warm_up, &fitness, &mut rng());
    let mut with_used = striped(7, 9, 6);
    let mut with_fresh = striped(7, 9, 6);
    used.breed(&config, 6, &mut with_used, &fitness, &mut rng());
    Breeder::default().breed(&config, 6, &mut with_fresh, &fitness, &mut rng());
    assert_eq!(with_used, with_fresh);
    assert_ne!(
        with_used,
        striped(7, 9, 6),
        "breeding at these rates changes something"
    );
}

#[test]
fn breeding_with_every_individual_an_elite_keeps_the_population_ranked() {
    let config = GaConfig {
        population_size: 3,
        elite_count: 3,
        mutation_probability: 1.0,
        ..GaConfig::default()
    };
    let old = striped(3, 4, 6);
    let mut population = old.clone();
    Breeder::default().breed(&config, 6, &mut population, &[0.2, 0.5, 0.1], &mut rng());
    assert_eq!(
        population,
        vec![old[1].clone(), old[0].clone(), old[2].clone()]
    );
}
