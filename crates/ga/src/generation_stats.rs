//! The statistics recorded when a generation closes.

use serde::{Deserialize, Serialize};

use crate::Chromosome;

/// The fitness statistics of one fully evaluated generation (what the paper plots in Fig. 6).
///
/// `max` is the generation's best fitness; `best_index` and `best_chromosome` name the
/// individual that scored it (the lowest index among equals). `std_dev` is the *population*
/// standard deviation (divided by N, not N − 1): the generation is the whole population, not a
/// sample of it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GenerationStats {
    /// The generation's number, counting from 0.
    pub generation: usize,
    /// The mean fitness.
    pub mean: f64,
    /// The population standard deviation of the fitness.
    pub std_dev: f64,
    /// The lowest fitness.
    pub min: f64,
    /// The highest fitness: the generation's best.
    pub max: f64,
    /// The population index of the best individual (the lowest among equals).
    pub best_index: usize,
    /// The chromosome of the best individual.
    pub best_chromosome: Chromosome,
}

impl GenerationStats {
    /// Computes the statistics of `generation` from its (non-empty, finite, non-negative)
    /// fitness values and its population.
    ///
    /// Values are divided by the maximum before summing, so the sums cannot overflow whatever
    /// the scale of the fitness.
    pub(crate) fn compute(generation: usize, population: &[Chromosome], fitness: &[f64]) -> Self {
        let mut best_index = 0;
        let mut max = fitness[0];
        let mut min = fitness[0];
        for (i, &f) in fitness.iter().enumerate() {
            if f > max {
                max = f;
                best_index = i;
            }
            min = min.min(f);
        }
        let scale = if max > 0.0 { max } else { 1.0 };
        let n = fitness.len() as f64;
        let mean_scaled = fitness.iter().map(|&f| f / scale).sum::<f64>() / n;
        let variance_scaled = fitness
            .iter()
            .map(|&f| {
                let d = f / scale - mean_scaled;
                d * d
            })
            .sum::<f64>()
            / n;
        Self {
            generation,
            mean: mean_scaled * scale,
            std_dev: variance_scaled.sqrt() * scale,
            min,
            max,
            best_index,
            best_chromosome: population[best_index].clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn population(n: usize) -> Vec<Chromosome> {
        (0..n).map(|i| Chromosome::new(vec![i])).collect()
    }

    #[test]
    fn statistics_match_hand_computed_values() {
        let stats = GenerationStats::compute(4, &population(4), &[0.2, 0.8, 0.4, 0.8]);
        assert_eq!(stats.generation, 4);
        assert!((stats.mean - 0.55).abs() < 1e-12, "{stats:?}");
        // Deviations -0.35, 0.25, -0.15, 0.25: squares sum to 0.27, /4 = 0.0675.
        assert!(
            (stats.std_dev - 0.0675f64.sqrt()).abs() < 1e-12,
            "{stats:?}"
        );
        assert_eq!(stats.min, 0.2);
        assert_eq!(stats.max, 0.8);
        assert_eq!(stats.best_index, 1, "the lowest index among equals");
        assert_eq!(stats.best_chromosome.genes(), &[1]);
    }

    #[test]
    fn all_zero_and_huge_fitness_give_finite_statistics() {
        let zero = GenerationStats::compute(0, &population(3), &[0.0; 3]);
        assert_eq!(
            (zero.mean, zero.std_dev, zero.max, zero.best_index),
            (0.0, 0.0, 0.0, 0)
        );
        let huge = GenerationStats::compute(0, &population(2), &[f64::MAX, f64::MAX]);
        assert_eq!(huge.mean, f64::MAX);
        assert_eq!(huge.std_dev, 0.0);
    }
}
