//! How the GA is told an individual's fitness: the paper's way (its own run), or the mean of every run its
//! chromosome has had so far, which averages a noisy fitness at no cost in runs, since a converging population
//! evaluates the same chromosomes again and again (the elite every generation, and the copies selection makes).

use ga::Chromosome;
use serde::{Deserialize, Serialize};

/// How the GA is told an individual's fitness.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Evaluation {
    /// The paper's: the fitness of the individual's own run (or the mean of its runs, with several per
    /// individual).
    #[default]
    Paper,
    /// Not the paper's: the mean fitness of every run its chromosome has had in this learning so far, this one
    /// included (noise-robust; off by default).
    MeanOfEvaluations,
}

impl Evaluation {
    /// The name on the command line and in files (`paper`, `mean-of-evaluations`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Evaluation::Paper => "paper",
            Evaluation::MeanOfEvaluations => "mean-of-evaluations",
        }
    }
}

impl std::str::FromStr for Evaluation {
    type Err = String;

    fn from_str(text: &str) -> Result<Evaluation, String> {
        [Evaluation::Paper, Evaluation::MeanOfEvaluations]
            .into_iter()
            .find(|evaluation| evaluation.name() == text.replace('_', "-"))
            .ok_or_else(|| {
                format!("unknown evaluation `{text}` (expected paper or mean-of-evaluations)")
            })
    }
}

/// One chromosome's runs so far.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Remembered {
    /// The chromosome.
    pub chromosome: Chromosome,
    /// How many runs it had.
    pub runs: u32,
    /// The sum of their fitness values.
    pub fitness_sum: f64,
}

impl Remembered {
    /// The mean fitness of its runs.
    #[must_use]
    pub fn mean(&self) -> f64 {
        self.fitness_sum / f64::from(self.runs.max(1))
    }
}

/// Every run's fitness, per chromosome, of one behaviour's learning (kept sorted by genes).
///
/// # Examples
///
/// ```
/// use ga::Chromosome;
/// use robot_client::learning::FitnessMemory;
///
/// let mut memory = FitnessMemory::default();
/// let a = Chromosome::new(vec![0, 1]);
/// assert_eq!(memory.add(&a, 0.8), 0.8);
/// assert_eq!(memory.add(&a, 0.2), 0.5);
/// memory.add(&Chromosome::new(vec![1, 1]), 0.9);
/// assert_eq!(memory.best(2).unwrap().chromosome, a, "the other had one run only");
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct FitnessMemory {
    entries: Vec<Remembered>,
}

impl FitnessMemory {
    /// Adds a run of `chromosome` and returns the mean of all its runs so far.
    pub fn add(&mut self, chromosome: &Chromosome, fitness: f64) -> f64 {
        let index = match self
            .entries
            .binary_search_by(|entry| entry.chromosome.genes().cmp(chromosome.genes()))
        {
            Ok(index) => index,
            Err(index) => {
                self.entries.insert(
                    index,
                    Remembered {
                        chromosome: chromosome.clone(),
                        runs: 0,
                        fitness_sum: 0.0,
                    },
                );
                index
            }
        };
        let entry = &mut self.entries[index];
        entry.runs += 1;
        entry.fitness_sum += fitness;
        entry.mean()
    }

    /// The chromosome with the best mean fitness among those with at least `min_runs` runs (the one with more
    /// runs on a tie), if any.
    #[must_use]
    pub fn best(&self, min_runs: u32) -> Option<&Remembered> {
        self.entries
            .iter()
            .filter(|entry| entry.runs >= min_runs)
            .reduce(|best, entry| {
                let better = entry.mean() > best.mean()
                    || (entry.mean() == best.mean() && entry.runs > best.runs);
                if better { entry } else { best }
            })
    }
}
