//! The flags of the GA and of the evaluation budget, shared by `learn` and `experiment`: a flag left out keeps
//! the learning's default (the paper's setting).

use clap::{Args, ValueEnum};
use robot_client::learning::Evaluation;
use robot_client::{EpisodeStarts, LearningConfig};

/// The GA's settings and the evaluation budget.
#[derive(Debug, Clone, Args)]
pub(crate) struct GaArgs {
    /// Generations per learned behaviour [default: 30, the paper's in simulation].
    #[arg(long, value_name = "N")]
    generations: Option<usize>,
    /// Runs that evaluate one individual; the GA gets their mean fitness [default: 1, the paper's].
    #[arg(long, value_name = "N")]
    runs_per_individual: Option<usize>,
    /// Individuals per generation [default: 10, the paper's].
    #[arg(long, value_name = "N")]
    population: Option<usize>,
    /// Crossover probability p_c [default: 0.2, the paper's].
    #[arg(long, value_name = "P")]
    crossover: Option<f64>,
    /// Mutation probability p_m [default: 0.1, the paper's].
    #[arg(long, value_name = "P")]
    mutation: Option<f64>,
    /// How many of the best individuals are copied unchanged into the next generation [default: 1, the
    /// paper's].
    #[arg(long, value_name = "N")]
    elite: Option<usize>,
    /// How p_m is applied: to every gene of an offspring (`per-gene`), or to one gene of each offspring
    /// (`one-gene-per-offspring`); the paper's sentence reads either way [default: per-gene].
    #[arg(long, value_enum, value_name = "MODE")]
    mutation_scheme: Option<MutationScheme>,
    /// With the episodic schedule only: a start of its own for every run, or the same starts for every individual
    /// of a generation (not the paper's: it has no episodes) [default: independent].
    #[arg(long, value_enum, value_name = "MODE")]
    episode_starts: Option<EpisodeStartsArg>,
    /// T, the maximum time of one run, in seconds of simulated time [default: 30].
    #[arg(long, value_name = "S")]
    max_run_time: Option<f64>,
    /// How the GA is told an individual's fitness: its own run's (`paper`), or the mean of every run its
    /// chromosome has had so far (`mean-of-evaluations`, noise-robust, not the paper's) [default: paper].
    #[arg(long, value_name = "MODE")]
    evaluation: Option<Evaluation>,
}

impl GaArgs {
    /// The flags given (by their names), for `learn --resume`, which continues with the checkpointed settings
    /// and so refuses them.
    pub(crate) fn given(&self) -> Vec<&'static str> {
        [
            ("--generations", self.generations.is_some()),
            ("--runs-per-individual", self.runs_per_individual.is_some()),
            ("--population", self.population.is_some()),
            ("--crossover", self.crossover.is_some()),
            ("--mutation", self.mutation.is_some()),
            ("--elite", self.elite.is_some()),
            ("--mutation-scheme", self.mutation_scheme.is_some()),
            ("--episode-starts", self.episode_starts.is_some()),
            ("--max-run-time", self.max_run_time.is_some()),
            ("--evaluation", self.evaluation.is_some()),
        ]
        .into_iter()
        .filter_map(|(name, given)| given.then_some(name))
        .collect()
    }

    /// `config` with the flags given applied to it.
    pub(crate) fn apply(&self, config: LearningConfig) -> LearningConfig {
        LearningConfig {
            generations: self.generations.unwrap_or(config.generations),
            runs_per_individual: self
                .runs_per_individual
                .unwrap_or(config.runs_per_individual),
            ga: ga::GaConfig {
                population_size: self.population.unwrap_or(config.ga.population_size),
                crossover_probability: self.crossover.unwrap_or(config.ga.crossover_probability),
                mutation_probability: self.mutation.unwrap_or(config.ga.mutation_probability),
                elite_count: self.elite.unwrap_or(config.ga.elite_count),
                mutation: self
                    .mutation_scheme
                    .map_or(config.ga.mutation, MutationScheme::into_ga),
                ..config.ga
            },
            episode_starts: self
                .episode_starts
                .map_or(config.episode_starts, EpisodeStartsArg::into_starts),
            max_run_time_s: self.max_run_time.unwrap_or(config.max_run_time_s),
            evaluation: self.evaluation.unwrap_or(config.evaluation),
            ..config
        }
    }
}

/// How the GA applies its mutation probability.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum MutationScheme {
    /// Each gene of an offspring is redrawn with probability p_m.
    PerGene,
    /// With probability p_m, one gene of the offspring is redrawn.
    OneGenePerOffspring,
}

impl MutationScheme {
    fn into_ga(self) -> ga::Mutation {
        match self {
            MutationScheme::PerGene => ga::Mutation::PerGene,
            MutationScheme::OneGenePerOffspring => ga::Mutation::OneGenePerOffspring,
        }
    }
}

/// Where the episodic schedule's starts come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum EpisodeStartsArg {
    /// Every run gets a start of its own.
    Independent,
    /// Every individual of a generation gets the same starts, so individuals are compared on equal terms.
    Shared,
}

impl EpisodeStartsArg {
    fn into_starts(self) -> EpisodeStarts {
        match self {
            EpisodeStartsArg::Independent => EpisodeStarts::Independent,
            EpisodeStartsArg::Shared => EpisodeStarts::Shared,
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::{CommandFactory, Parser};

    use super::*;

    #[derive(Debug, Parser)]
    struct Flags {
        #[command(flatten)]
        ga: GaArgs,
    }

    /// The help of each flag names the default it leaves in place: the learning's own.
    #[test]
    fn the_help_names_the_learnings_defaults() {
        let defaults = LearningConfig::default();
        let expected = [
            ("generations", defaults.generations.to_string()),
            (
                "runs_per_individual",
                defaults.runs_per_individual.to_string(),
            ),
            ("population", defaults.ga.population_size.to_string()),
            ("crossover", defaults.ga.crossover_probability.to_string()),
            ("mutation", defaults.ga.mutation_probability.to_string()),
            ("elite", defaults.ga.elite_count.to_string()),
            ("max_run_time", format!("{}", defaults.max_run_time_s)),
        ];
        let command = Flags::command();
        for (id, value) in expected {
            let argument = command
                .get_arguments()
                .find(|argument| argument.get_id() == id)
                .unwrap_or_else(|| panic!("no flag {id}"));
            let help = argument
                .get_help()
                .map(ToString::to_string)
                .unwrap_or_default();
            let named = [format!("[default: {value},"), format!("[default: {value}]")];
            assert!(
                named.iter().any(|text| help.contains(text.as_str())),
                "--{id}: `{help}` should name the default {value}"
            );
        }
        assert_eq!(defaults.ga.mutation, ga::Mutation::PerGene);
        assert_eq!(defaults.episode_starts, EpisodeStarts::Independent);
    }

    /// No flag given leaves the learning as it is; each flag given sets its own setting.
    #[test]
    fn flags_set_their_own_settings_only() {
        let defaults = LearningConfig::default();
        let none = Flags::parse_from(["robot-client"]);
        assert_eq!(none.ga.apply(defaults.clone()), defaults);
        let some = Flags::parse_from([
            "robot-client",
            "--crossover",
            "0.3",
            "--mutation",
            "0.05",
            "--mutation-scheme",
            "one-gene-per-offspring",
            "--episode-starts",
            "shared",
        ]);
        let applied = some.ga.apply(defaults.clone());
        assert_eq!(applied.ga.crossover_probability, 0.3);
        assert_eq!(applied.ga.mutation_probability, 0.05);
        assert_eq!(applied.ga.mutation, ga::Mutation::OneGenePerOffspring);
        assert_eq!(applied.episode_starts, EpisodeStarts::Shared);
        assert_eq!(applied.ga.population_size, defaults.ga.population_size);
        assert_eq!(applied.generations, defaults.generations);
    }
}
