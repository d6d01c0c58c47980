//! The one error type of the crate.

/// Everything the GA refuses: bad settings, bad fitness reports and inconsistent populations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum GaError {
    /// A setting (a [`GaConfig`](crate::GaConfig) field, or the gene or allele count) is out of range.
    #[error("invalid GA setting `{field}` = {value}: expected {expected}")]
    InvalidConfig {
        /// The name of the setting, e.g. `population_size`.
        field: &'static str,
        /// The refused value, as written by `Debug`.
        value: String,
        /// What the setting must be.
        expected: &'static str,
    },
    /// A reported fitness is negative, NaN or infinite.
    #[error(
        "fitness {fitness} of individual {index} in generation {generation} is refused: \
         a fitness must be finite and non-negative"
    )]
    InvalidFitness {
        /// The individual's index in the population.
        index: usize,
        /// The generation it belongs to.
        generation: usize,
        /// The refused value.
        fitness: f64,
    },
    /// A fitness was reported for an index outside the population.
    #[error("there is no individual {index}: the population has {population_size} individuals")]
    NoSuchIndividual {
        /// The refused index.
        index: usize,
        /// The number of individuals in the population.
        population_size: usize,
    },
    /// A fitness was reported twice for the same individual of the same generation.
    #[error("individual {index} of generation {generation} already has a fitness")]
    AlreadyEvaluated {
        /// The individual's index in the population.
        index: usize,
        /// The current generation.
        generation: usize,
    },
    /// An explicit initial population does not have `population_size` chromosomes.
    #[error("expected {expected} chromosomes (the population size), got {found}")]
    PopulationSizeMismatch {
        /// The configured population size.
        expected: usize,
        /// The number of chromosomes given.
        found: usize,
    },
    /// A chromosome does not have the same number of genes as the others.
    #[error("chromosome {index} has {found} genes, expected {expected}")]
    GeneCountMismatch {
        /// The chromosome's index in the population.
        index: usize,
        /// The gene count of the population.
        expected: usize,
        /// The chromosome's gene count.
        found: usize,
    },
    /// A gene is not an allele index in `0..alleles`.
    #[error("gene {gene} of chromosome {index} is allele {allele}, outside 0..{alleles}")]
    AlleleOutOfRange {
        /// The chromosome's index in the population.
        index: usize,
        /// The gene's position in the chromosome.
        gene: usize,
        /// The refused allele index.
        allele: usize,
        /// The number of alleles K.
        alleles: usize,
    },
    /// A deserialised engine state contradicts itself (e.g. fitness and population lengths differ).
    #[error("inconsistent engine state: {0}")]
    InconsistentState(&'static str),
}
