//! The GA engine: a population evaluated one individual at a time (ask/tell), bred when all
//! are scored.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::breeder::Breeder;
use crate::ga_config::invalid;
use crate::{Candidate, Chromosome, GaConfig, GaError, GenerationStats};

/// The genetic algorithm of the paper's section 3.2, driven one evaluation at a time.
///
/// [`ask`](Engine::ask) hands out the next individual without a fitness; the caller runs it
/// (one robot run) and reports with [`tell`](Engine::tell). The report that completes a
/// generation closes it: its [`GenerationStats`] are recorded in the [`history`](Engine::history)
/// and the next generation is bred (see the crate docs for the steps). Elites are copied
/// unchanged but are evaluated again like everyone else, since a robot's fitness is noisy: every
/// generation costs exactly `population_size` runs, and no fitness carries over.
///
/// The whole state, random generator included, serialises with serde between any two calls; a
/// restored engine continues exactly as the original would have. With JSON, enable
/// `serde_json`'s `float_roundtrip` feature so that fitness values are read back bit for bit.
///
/// # Examples
///
/// ```
/// use ga::{Engine, GaConfig};
///
/// let mut engine = Engine::new(GaConfig::default(), 27, 6, 7).unwrap();
/// while engine.generation() < 3 {
///     let candidate = engine.ask();
///     // Stand-in for a robot run: the share of rules whose consequent is walking command 0.
///     let genes = candidate.chromosome.genes();
///     let fitness = genes.iter().filter(|&&g| g == 0).count() as f64 / genes.len() as f64;
///     engine.tell(candidate.index, fitness).unwrap();
/// }
/// assert_eq!(engine.history().len(), 3);
/// assert_eq!(engine.population().len(), 10);
/// ```
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(try_from = "EngineState")]
pub struct Engine {
    /// The validated settings.
    config: GaConfig,
    /// M, the genes per chromosome.
    gene_count: usize,
    /// K, the alleles per gene.
    allele_count: usize,
    /// The current generation's number.
    generation: usize,
    /// The current generation.
    population: Vec<Chromosome>,
    /// The fitness reported so far for each individual of the current generation.
    fitness: Vec<Option<f64>>,
    /// The statistics of every closed generation.
    history: Vec<GenerationStats>,
    /// The only source of randomness.
    rng: ChaCha8Rng,
    /// The lowest index without a fitness (derived from `fitness`).
    #[serde(skip)]
    next: usize,
    /// Reusable breeding buffers (no state).
    #[serde(skip)]
    breeder: Breeder,
    /// Reusable buffer for the fitness values of a closing generation (no state).
    #[serde(skip)]
    values: Vec<f64>,
}

impl Engine {
    /// Builds an engine whose first generation is drawn uniformly at random: every gene of
    /// every chromosome, in order, an allele drawn uniformly from `0..alleles` by a
    /// `ChaCha8Rng` seeded with `seed` (`SeedableRng::seed_from_u64`).
    ///
    /// # Errors
    ///
    /// [`GaError::InvalidConfig`] when `config` is invalid (see [`GaConfig::validate`]),
    /// `genes` is 0 (field `genes`) or `alleles` is below 2 (field `alleles`).
    pub fn new(config: GaConfig, genes: usize, alleles: usize, seed: u64) -> Result<Self, GaError> {
        check_shape(&config, genes, alleles)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let population = (0..config.population_size)
            .map(|_| Chromosome::new((0..genes).map(|_| rng.random_range(0..alleles)).collect()))
            .collect();
        Ok(Self::assemble(
            config,
            genes,
            alleles,
            0,
            population,
            Vec::new(),
            Vec::new(),
            rng,
        ))
    }

    /// Builds an engine whose first generation is the given chromosomes (a hand-written
    /// baseline, or a test's), with a `ChaCha8Rng` seeded with `seed` for the breeding.
    ///
    /// # Errors
    ///
    /// [`GaError::InvalidConfig`] as for [`Engine::new`] (the gene count is that of the first
    /// chromosome); [`GaError::PopulationSizeMismatch`] unless there are exactly
    /// `population_size` chromosomes; [`GaError::GeneCountMismatch`] when their lengths differ;
    /// [`GaError::AlleleOutOfRange`] for a gene outside `0..alleles`.
    ///
    /// # Examples
    ///
    /// ```
    /// use ga::{Chromosome, Engine, GaConfig};
    ///
    /// let config = GaConfig { population_size: 2, ..GaConfig::default() };
    /// let chromosomes = vec![Chromosome::new(vec![0, 1, 2]), Chromosome::new(vec![2, 1, 0])];
    /// let engine = Engine::with_population(config, 3, chromosomes.clone(), 1).unwrap();
    /// assert_eq!(engine.population(), &chromosomes[..]);
    /// assert!(Engine::with_population(config, 2, chromosomes, 1).is_err()); // allele 2 of 0..2
    /// ```
    pub fn with_population(
        config: GaConfig,
        alleles: usize,
        chromosomes: Vec<Chromosome>,
        seed: u64,
    ) -> Result<Self, GaError> {
        config.validate()?;
        let genes = chromosomes.first().map_or(0, |c| c.genes().len());
        check_population(&config, genes, alleles, &chromosomes)?;
        let rng = ChaCha8Rng::seed_from_u64(seed);
        Ok(Self::assemble(
            config,
            genes,
            alleles,
            0,
            chromosomes,
            Vec::new(),
            Vec::new(),
            rng,
        ))
    }

    /// Puts together a checked state, deriving what is not stored.
    #[allow(clippy::too_many_arguments)]
    fn assemble(
        config: GaConfig,
        gene_count: usize,
        allele_count: usize,
        generation: usize,
        population: Vec<Chromosome>,
        fitness: Vec<Option<f64>>,
        history: Vec<GenerationStats>,
        rng: ChaCha8Rng,
    ) -> Self {
        let fitness = if fitness.is_empty() {
            vec![None; population.len()]
        } else {
            fitness
        };
        let next = fitness
            .iter()
            .position(Option::is_none)
            .unwrap_or(fitness.len());
        Self {
            config,
            gene_count,
            allele_count,
            generation,
            population,
            fitness,
            history,
            rng,
            next,
            breeder: Breeder::default(),
            values: Vec::new(),
        }
    }

    /// Returns the next individual without a fitness: the lowest such index of the current
    /// generation. It stays the same until its fitness is told.
    ///
    /// There always is one: the report that completes a generation also breeds the next.
    #[must_use]
    pub fn ask(&self) -> Candidate {
        Candidate {
            index: self.next,
            generation: self.generation,
            chromosome: self.population[self.next].clone(),
        }
    }

    /// Reports the fitness of individual `index` of the current generation, in any order.
    ///
    /// Returns `Some(stats)` when this report completed the generation: the statistics were
    /// recorded, the next generation was bred and [`generation`](Engine::generation) moved on.
    ///
    /// # Errors
    ///
    /// [`GaError::NoSuchIndividual`] for an index outside the population,
    /// [`GaError::InvalidFitness`] for a negative, NaN or infinite fitness, and
    /// [`GaError::AlreadyEvaluated`] for a second report on the same individual. A refused
    /// report changes nothing.
    pub fn tell(&mut self, index: usize, fitness: f64) -> Result<Option<GenerationStats>, GaError> {
        if index >= self.population.len() {
            return Err(GaError::NoSuchIndividual {
                index,
                population_size: self.population.len(),
            });
        }
        if !fitness.is_finite() || fitness < 0.0 {
            return Err(GaError::InvalidFitness {
                index,
                generation: self.generation,
                fitness,
            });
        }
        if self.fitness[index].is_some() {
            return Err(GaError::AlreadyEvaluated {
                index,
                generation: self.generation,
            });
        }
        self.fitness[index] = Some(fitness);
        while self.next < self.fitness.len() && self.fitness[self.next].is_some() {
            self.next += 1;
        }
        if self.next < self.fitness.len() {
            return Ok(None);
        }
        Ok(Some(self.close_generation()))
    }

    /// Records the statistics of the fully scored generation and breeds the next.
    fn close_generation(&mut self) -> GenerationStats {
        self.values.clear();
        self.values
            .extend(self.fitness.iter().map(|f| f.unwrap_or(0.0)));
        let stats = GenerationStats::compute(self.generation, &self.population, &self.values);
        self.history.push(stats.clone());
        self.breeder.breed(
            &self.config,
            self.allele_count,
            &mut self.population,
            &self.values,
            &mut self.rng,
        );
        self.fitness.fill(None);
        self.next = 0;
        self.generation += 1;
        stats
    }

    /// Evaluates individuals with `fitness`, in index order, until `generations` more
    /// generations have closed (finishing the current one first if it is partly scored).
    /// Returns the statistics of the generations closed by this call.
    ///
    /// # Errors
    ///
    /// [`GaError::InvalidFitness`] when `fitness` returns a negative, NaN or infinite value;
    /// the engine then stands where it was before that evaluation.
    ///
    /// # Examples
    ///
    /// ```
    /// use ga::{Engine, GaConfig};
    ///
    /// let mut engine = Engine::new(GaConfig::default(), 9, 6, 42).unwrap();
    /// let stats = engine.run(5, |c| c.genes().iter().sum::<usize>() as f64).unwrap();
    /// assert_eq!(stats.len(), 5);
    /// assert_eq!(stats[4].generation, 4);
    /// ```
    pub fn run(
        &mut self,
        generations: usize,
        mut fitness: impl FnMut(&Chromosome) -> f64,
    ) -> Result<&[GenerationStats], GaError> {
        let start = self.history.len();
        while self.history.len() < start + generations {
            let index = self.next;
            let value = fitness(&self.population[index]);
            self.tell(index, value)?;
        }
        Ok(&self.history[start..])
    }

    /// Replaces the current generation, before any of it was evaluated, by `chromosomes`: a
    /// learner that chooses its candidates by other means (a search in a fitted model) keeps the
    /// engine's bookkeeping of generations, statistics and history.
    ///
    /// # Errors
    ///
    /// [`GaError::AlreadyEvaluated`] when an individual of the current generation already has a
    /// fitness (for the first such one); otherwise as [`Engine::with_population`]. A refused
    /// replacement changes nothing.
    ///
    /// # Examples
    ///
    /// ```
    /// use ga::{Chromosome, Engine, GaConfig};
    ///
    /// let config = GaConfig { population_size: 2, ..GaConfig::default() };
    /// let mut engine = Engine::new(config, 3, 2, 1).unwrap();
    /// let chosen = vec![Chromosome::new(vec![1, 1, 1]); 2];
    /// engine.replace_population(chosen.clone()).unwrap();
    /// assert_eq!(engine.population(), &chosen[..]);
    /// engine.tell(0, 0.5).unwrap();
    /// assert!(engine.replace_population(chosen).is_err());
    /// ```
    pub fn replace_population(&mut self, chromosomes: Vec<Chromosome>) -> Result<(), GaError> {
        if let Some(index) = self.fitness.iter().position(Option::is_some) {
            return Err(GaError::AlreadyEvaluated {
                index,
                generation: self.generation,
            });
        }
        check_population(
            &self.config,
            self.gene_count,
            self.allele_count,
            &chromosomes,
        )?;
        self.population = chromosomes;
        Ok(())
    }

    /// Returns the current generation's number, counting from 0 (= the number of closed
    /// generations).
    #[must_use]
    pub const fn generation(&self) -> usize {
        self.generation
    }

    /// Returns the current generation's chromosomes, in index order. After elitism the first
    /// `elite_count` are the previous generation's best, best first.
    #[must_use]
    pub fn population(&self) -> &[Chromosome] {
        &self.population
    }

    /// Returns the fitness reported so far for each individual of the current generation.
    #[must_use]
    pub fn fitness(&self) -> &[Option<f64>] {
        &self.fitness
    }

    /// Returns the statistics of every closed generation, oldest first.
    #[must_use]
    pub fn history(&self) -> &[GenerationStats] {
        &self.history
    }

    /// Returns the statistics of the closed generation whose best fitness was the highest (the
    /// earliest among equals), whose `best_chromosome` is the best individual ever evaluated;
    /// `None` before the first generation closes. With a noisy fitness this is one lucky run,
    /// not necessarily the best controller.
    #[must_use]
    pub fn best_ever(&self) -> Option<&GenerationStats> {
        self.history
            .iter()
            .reduce(|best, stats| if stats.max > best.max { stats } else { best })
    }

    /// Returns the settings.
    #[must_use]
    pub const fn config(&self) -> &GaConfig {
        &self.config
    }

    /// Returns M, the number of genes per chromosome.
    #[must_use]
    pub const fn gene_count(&self) -> usize {
        self.gene_count
    }

    /// Returns K, the number of alleles per gene.
    #[must_use]
    pub const fn allele_count(&self) -> usize {
        self.allele_count
    }
}

/// Refuses an invalid config, gene count or allele count.
fn check_shape(config: &GaConfig, genes: usize, alleles: usize) -> Result<(), GaError> {
    config.validate()?;
    if genes == 0 {
        return Err(invalid("genes", genes, "at least 1"));
    }
    if alleles < 2 {
        return Err(invalid("alleles", alleles, "at least 2"));
    }
    Ok(())
}

/// Refuses a population that does not fit the config, gene count and allele count.
fn check_population(
    config: &GaConfig,
    genes: usize,
    alleles: usize,
    population: &[Chromosome],
) -> Result<(), GaError> {
    check_shape(config, genes, alleles)?;
    if population.len() != config.population_size {
        return Err(GaError::PopulationSizeMismatch {
            expected: config.population_size,
            found: population.len(),
        });
    }
    for (index, chromosome) in population.iter().enumerate() {
        if chromosome.genes().len() != genes {
            return Err(GaError::GeneCountMismatch {
                index,
                expected: genes,
                found: chromosome.genes().len(),
            });
        }
        if let Some((gene, &allele)) = chromosome
            .genes()
            .iter()
            .enumerate()
            .find(|&(_, &allele)| allele >= alleles)
        {
            return Err(GaError::AlleleOutOfRange {
                index,
                gene,
                allele,
                alleles,
            });
        }
    }
    Ok(())
}

/// The serialised form of an [`Engine`], checked before it becomes one.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EngineState {
    config: GaConfig,
    gene_count: usize,
    allele_count: usize,
    generation: usize,
    population: Vec<Chromosome>,
    fitness: Vec<Option<f64>>,
    history: Vec<GenerationStats>,
    rng: ChaCha8Rng,
}

impl TryFrom<EngineState> for Engine {
    type Error = GaError;

    fn try_from(state: EngineState) -> Result<Self, GaError> {
        check_population(
            &state.config,
            state.gene_count,
            state.allele_count,
            &state.population,
        )?;
        if state.fitness.len() != state.population.len() {
            return Err(GaError::InconsistentState(
                "fitness and population lengths differ",
            ));
        }
        if state.fitness.iter().all(Option::is_some) {
            return Err(GaError::InconsistentState(
                "a fully scored generation was not closed",
            ));
        }
        for (index, fitness) in state.fitness.iter().enumerate() {
            if let Some(fitness) = *fitness
                && (!fitness.is_finite() || fitness < 0.0)
            {
                return Err(GaError::InvalidFitness {
                    index,
                    generation: state.generation,
                    fitness,
                });
            }
        }
        if state.history.len() != state.generation {
            return Err(GaError::InconsistentState(
                "history length differs from the generation number",
            ));
        }
        Ok(Self::assemble(
            state.config,
            state.gene_count,
            state.allele_count,
            state.generation,
            state.population,
            state.fitness,
            state.history,
            state.rng,
        ))
    }
}

#[cfg(test)]
mod tests;
