//! The GA's settings: population size, operator probabilities, elitism and selection.

use serde::{Deserialize, Serialize};

use crate::GaError;

/// How the parents of the next generation are chosen from a scored generation.
///
/// Serialises as `{"kind": "roulette"}` or `{"kind": "tournament", "size": 2}`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Selection {
    /// Fitness-proportional ("roulette wheel") selection, the paper's operator: individual `i`
    /// is drawn with probability `f_i / Σ f`. When every fitness is zero (a generation whose
    /// runs all timed out) the draw is uniform over the population (*assumed*, see
    /// `PAPER-NOTES.md`).
    Roulette,
    /// Tournament selection, an option beyond the paper: `size` individuals are drawn uniformly
    /// with replacement and the fittest of them (the first drawn among equals) is selected.
    Tournament {
        /// The number of contestants per tournament, at least 1 (1 is uniform selection).
        size: usize,
    },
}

impl Default for Selection {
    /// Roulette, as in the paper.
    fn default() -> Self {
        Self::Roulette
    }
}

/// How an offspring is mutated; the paper's sentence ("the mutation is taken for one gene of an offspring with the
/// mutation probability p_m") reads either way.
///
/// Serialises as `"per_gene"` or `"one_gene_per_offspring"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mutation {
    /// Each gene of an offspring, with probability p_m, is redrawn (on average `p_m · M` genes per offspring).
    #[default]
    PerGene,
    /// With probability p_m, one gene of the offspring, chosen uniformly, is redrawn (at most one gene per
    /// offspring, so a population can converge to identical genes, as the paper observed).
    OneGenePerOffspring,
}

/// The settings of the GA; [`Default`] gives the paper's (section 4.3) where it fixes them.
///
/// The fields have no invariant of their own; an [`Engine`](crate::Engine) validates the whole
/// config (see [`GaConfig::validate`]) when it is built. Missing fields deserialise to their
/// defaults; unknown fields are refused.
///
/// # Examples
///
/// ```
/// use ga::{GaConfig, Selection};
///
/// let config: GaConfig = serde_json::from_str(r#"{"population_size": 30}"#).unwrap();
/// assert_eq!(config.population_size, 30);
/// assert_eq!(config.crossover_probability, 0.2);
/// assert_eq!(config.selection, Selection::Roulette);
/// assert!(config.validate().is_ok());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaConfig {
    /// Individuals per generation (the paper: 10). Every generation costs this many runs.
    pub population_size: usize,
    /// Probability p_c that a pair of selected offspring undergoes one-point crossover (the
    /// paper: 0.2).
    pub crossover_probability: f64,
    /// Probability p_m, per gene of an offspring, that the gene is replaced by an allele drawn
    /// uniformly from all K (the paper: 0.1). The draw may return the current allele, so a gene
    /// actually changes with probability `p_m (K - 1) / K`.
    pub mutation_probability: f64,
    /// How many of the best individuals are copied unchanged into the next generation (the
    /// paper: "the best individual", so 1). At most `population_size`.
    pub elite_count: usize,
    /// How parents are chosen (the paper: fitness-proportional).
    pub selection: Selection,
    /// How p_m is applied: per gene (default) or to one gene per offspring.
    pub mutation: Mutation,
}

impl Default for GaConfig {
    /// Population 10, p_c 0.2, p_m 0.1, one elite, roulette selection (paper, section 4.3).
    fn default() -> Self {
        Self {
            population_size: 10,
            crossover_probability: 0.2,
            mutation_probability: 0.1,
            elite_count: 1,
            selection: Selection::Roulette,
            mutation: Mutation::PerGene,
        }
    }
}

impl GaConfig {
    /// Checks every field against its allowed range.
    ///
    /// # Errors
    ///
    /// [`GaError::InvalidConfig`] naming the first offending field: `population_size` of 0,
    /// `elite_count` above `population_size`, a probability outside `[0, 1]` or NaN, or a
    /// tournament `size` of 0.
    pub fn validate(&self) -> Result<(), GaError> {
        if self.population_size == 0 {
            return Err(invalid(
                "population_size",
                self.population_size,
                "at least 1",
            ));
        }
        check_probability("crossover_probability", self.crossover_probability)?;
        check_probability("mutation_probability", self.mutation_probability)?;
        if self.elite_count > self.population_size {
            return Err(invalid(
                "elite_count",
                self.elite_count,
                "at most population_size",
            ));
        }
        if let Selection::Tournament { size: 0 } = self.selection {
            return Err(invalid("selection.size", 0, "at least 1"));
        }
        Ok(())
    }
}

/// Refuses a probability outside `[0, 1]`, NaN included.
fn check_probability(field: &'static str, p: f64) -> Result<(), GaError> {
    if (0.0..=1.0).contains(&p) {
        Ok(())
    } else {
        Err(invalid(field, p, "a probability in [0, 1]"))
    }
}

/// Builds an [`GaError::InvalidConfig`].
pub(crate) fn invalid(
    field: &'static str,
    value: impl std::fmt::Debug,
    expected: &'static str,
) -> GaError {
    GaError::InvalidConfig {
        field,
        value: format!("{value:?}"),
        expected,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Applies `change` to the default config and checks which field, if any, is refused.
    fn check(change: impl FnOnce(&mut GaConfig), refused: Option<&str>) {
        let mut config = GaConfig::default();
        change(&mut config);
        match (config.validate(), refused) {
            (Ok(()), None) => {}
            (Err(GaError::InvalidConfig { field, .. }), Some(expected)) => {
                assert_eq!(field, expected, "{config:?}");
            }
            (result, _) => panic!("{config:?}: got {result:?}, expected {refused:?} refused"),
        }
    }

    #[test]
    fn bad_settings_are_refused_by_name() {
        check(|_| {}, None);
        check(|c| c.population_size = 0, Some("population_size"));
        check(|c| c.population_size = 1, None);
        check(|c| c.elite_count = 11, Some("elite_count"));
        check(|c| c.elite_count = 10, None);
        check(|c| c.elite_count = 0, None);
        check(
            |c| c.crossover_probability = -0.01,
            Some("crossover_probability"),
        );
        check(
            |c| c.crossover_probability = 1.01,
            Some("crossover_probability"),
        );
        check(
            |c| c.crossover_probability = f64::NAN,
            Some("crossover_probability"),
        );
        check(|c| c.crossover_probability = 1.0, None);
        check(
            |c| c.mutation_probability = f64::NAN,
            Some("mutation_probability"),
        );
        check(
            |c| c.mutation_probability = f64::INFINITY,
            Some("mutation_probability"),
        );
        check(
            |c| c.mutation_probability = -1.0,
            Some("mutation_probability"),
        );
        check(|c| c.mutation_probability = 0.0, None);
        check(
            |c| c.selection = Selection::Tournament { size: 0 },
            Some("selection.size"),
        );
        check(|c| c.selection = Selection::Tournament { size: 1 }, None);
    }

    #[test]
    fn defaults_are_the_papers() {
        let config = GaConfig::default();
        assert_eq!(config.population_size, 10);
        assert_eq!(config.crossover_probability, 0.2);
        assert_eq!(config.mutation_probability, 0.1);
        assert_eq!(config.elite_count, 1);
        assert_eq!(config.selection, Selection::Roulette);
    }

    #[test]
    fn config_round_trips_through_json_and_refuses_typos() {
        let config = GaConfig {
            selection: Selection::Tournament { size: 3 },
            ..GaConfig::default()
        };
        let json = serde_json::to_string(&config).unwrap();
        assert!(
            json.contains(r#""selection":{"kind":"tournament","size":3}"#),
            "{json}"
        );
        assert_eq!(serde_json::from_str::<GaConfig>(&json).unwrap(), config);
        assert!(serde_json::from_str::<GaConfig>(r#"{"population":10}"#).is_err());
    }
}
