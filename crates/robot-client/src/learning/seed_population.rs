//! Where a learning's first generation comes from when it is not drawn at random: the last population of another
//! learning (a simulation's, to be refined on-line on the robot: the paper's section 5, "transfer the results
//! evolved in the simulation to real robots"), or a saved controller and mutants of it.

use std::path::{Path, PathBuf};

use ga::Chromosome;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{Checkpoint, LearningConfig};
use crate::error::ClientError;
use crate::layers::behaviour::{Behaviours, LearnedBehaviour, PerBehaviour};

/// How a seed population was made from its source.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SeedKind {
    /// The source learning's current population (the generation it would have evaluated next), best first.
    LastPopulation,
    /// A saved controller's consequents, and mutants of it for the rest of the population.
    BestAndMutants,
}

/// One source of a seed population and what was taken from it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SeedSource {
    /// The run directory or controller file, as given.
    pub path: PathBuf,
    /// How the population was made from it.
    pub kind: SeedKind,
    /// The behaviours it seeded.
    pub behaviours: Vec<LearnedBehaviour>,
}

/// The first generation of each learned behaviour that does not start from random chromosomes, and where it came
/// from; saved in the learning's configuration, so that the checkpoint and the log say how the learning began.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedPopulation {
    /// Where the chromosomes came from.
    pub sources: Vec<SeedSource>,
    /// Per learned behaviour, its first generation (`None`: drawn at random as usual).
    pub populations: PerBehaviour<Option<Vec<Chromosome>>>,
}

impl SeedPopulation {
    /// Reads a seed population from `sources`: each a run directory (its `checkpoint.json`: every behaviour that
    /// learning learned, its current population) or a controller file (its behaviour: the controller and
    /// mutants of it, each gene redrawn with the GA's mutation probability). The populations are fitted to the
    /// learning's population size: the first ones kept (best first), or mutants of the first added.
    ///
    /// # Errors
    ///
    /// [`ClientError::SeedPopulation`] for a source that cannot be read, that is neither, that seeds a behaviour
    /// another source seeds already, or whose chromosomes do not fit `behaviours` (rule count, walking commands).
    pub fn load(
        sources: &[PathBuf],
        config: &LearningConfig,
        behaviours: &Behaviours,
    ) -> Result<SeedPopulation, ClientError> {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed ^ 0x5eed_5eed);
        let mut seed = SeedPopulation {
            sources: Vec::new(),
            populations: PerBehaviour::default(),
        };
        for path in sources {
            let bad = |reason: String| ClientError::SeedPopulation {
                path: path.clone(),
                reason,
            };
            let (kind, found) = read_source(path).map_err(bad)?;
            let mut seeded = Vec::new();
            for (behaviour, chromosomes) in found {
                if seed.populations[behaviour].is_some() {
                    return Err(bad(format!(
                        "{behaviour} is seeded by an earlier source already"
                    )));
                }
                check_fits(&chromosomes, behaviour, behaviours).map_err(bad)?;
                let population = fit_to_size(chromosomes, config, behaviours, &mut rng);
                seed.populations[behaviour] = Some(population);
                seeded.push(behaviour);
            }
            seed.sources.push(SeedSource {
                path: path.clone(),
                kind,
                behaviours: seeded,
            });
        }
        Ok(seed)
    }

    /// The sources in words, e.g. for the start of a learning's output.
    #[must_use]
    pub fn describe(&self) -> String {
        self.sources
            .iter()
            .map(|source| {
                let names: Vec<&str> = source.behaviours.iter().map(|b| b.name()).collect();
                let how = match source.kind {
                    SeedKind::LastPopulation => "its last population",
                    SeedKind::BestAndMutants => "the controller and mutants of it",
                };
                format!(
                    "{} from {} ({how})",
                    names.join(" and "),
                    source.path.display()
                )
            })
            .collect::<Vec<_>>()
            .join("; ")
    }
}

/// The chromosomes a source holds, per behaviour.
type Found = Vec<(LearnedBehaviour, Vec<Chromosome>)>;

fn read_source(path: &Path) -> Result<(SeedKind, Found), String> {
    if path.is_dir() {
        let checkpoint = Checkpoint::load(&path.join("checkpoint.json")).map_err(|error| {
            format!("not a run directory with a readable checkpoint.json ({error})")
        })?;
        let found: Found = LearnedBehaviour::ALL
            .into_iter()
            .filter_map(|behaviour| {
                let engine = checkpoint.state.engine(behaviour)?;
                Some((behaviour, engine.population().to_vec()))
            })
            .collect();
        if found.is_empty() {
            return Err("the learning there learned no behaviour".into());
        }
        return Ok((SeedKind::LastPopulation, found));
    }
    let text = crate::read_bounded(path, "a controller file").map_err(|error| error.to_string())?;
    let controller = fuzzy::Controller::from_json(&text)
        .map_err(|error| format!("neither a run directory nor a controller file ({error})"))?;
    let behaviour = Behaviours::behaviour_of(&controller).ok_or_else(|| {
        "the controller's inputs are neither ball-chasing's nor position-reaching's".to_owned()
    })?;
    let chromosome = Chromosome::new(controller.consequents().to_vec());
    Ok((
        SeedKind::BestAndMutants,
        vec![(behaviour, vec![chromosome])],
    ))
}

/// Checks that `chromosomes` are `behaviour`'s under `behaviours`: at least one, each with one gene per rule and
/// every gene a walking command.
pub(crate) fn check_fits(
    chromosomes: &[Chromosome],
    behaviour: LearnedBehaviour,
    behaviours: &Behaviours,
) -> Result<(), String> {
    let rules = behaviours.rule_count(behaviour);
    let commands = behaviours.singleton_count();
    if chromosomes.is_empty() {
        return Err(format!("no {behaviour} chromosome"));
    }
    for chromosome in chromosomes {
        let genes = chromosome.genes();
        if genes.len() != rules {
            return Err(format!(
                "a {behaviour} chromosome has {} genes, the learning's {behaviour} has {rules} rules",
                genes.len()
            ));
        }
        if genes.iter().any(|&gene| gene >= commands) {
            return Err(format!(
                "a {behaviour} chromosome names a walking command beyond the learning's {commands}"
            ));
        }
    }
    Ok(())
}

/// Keeps the first `population_size` chromosomes, or adds mutants of the first until there are that many.
fn fit_to_size(
    mut chromosomes: Vec<Chromosome>,
    config: &LearningConfig,
    behaviours: &Behaviours,
    rng: &mut ChaCha8Rng,
) -> Vec<Chromosome> {
    let size = config.ga.population_size;
    chromosomes.truncate(size);
    let commands = behaviours.singleton_count();
    let best = chromosomes[0].clone();
    while chromosomes.len() < size {
        let genes = best
            .genes()
            .iter()
            .map(|&gene| {
                if rng.random::<f64>() < config.ga.mutation_probability {
                    // Another walking command, uniformly.
                    let other = rng.random_range(0..commands - 1);
                    if other >= gene { other + 1 } else { other }
                } else {
                    gene
                }
            })
            .collect();
        chromosomes.push(Chromosome::new(genes));
    }
    chromosomes
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(population_size: usize) -> LearningConfig {
        LearningConfig {
            ga: ga::GaConfig {
                population_size,
                mutation_probability: 0.5,
                ..ga::GaConfig::default()
            },
            ..LearningConfig::default()
        }
    }

    fn temporary(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("robot-client-seed-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_controller_file_seeds_its_behaviour_with_mutants() {
        let behaviours = Behaviours::paper_default();
        let genes = vec![2; behaviours.rule_count(LearnedBehaviour::PositionReaching)];
        let controller = behaviours
            .controller(LearnedBehaviour::PositionReaching, &genes)
            .unwrap();
        let dir = temporary("controller");
        let path = dir.join("gen-029.json");
        std::fs::write(&path, controller.to_json_pretty()).unwrap();
        let seed =
            SeedPopulation::load(std::slice::from_ref(&path), &config(6), &behaviours).unwrap();
        assert!(seed.populations[LearnedBehaviour::BallChasing].is_none());
        let population = seed.populations[LearnedBehaviour::PositionReaching]
            .as_ref()
            .unwrap();
        assert_eq!(population.len(), 6);
        assert_eq!(
            population[0].genes(),
            &genes[..],
            "the controller itself first"
        );
        assert!(
            population[1..].iter().all(|c| c.genes() != &genes[..]),
            "then mutants"
        );
        assert_eq!(seed.sources[0].kind, SeedKind::BestAndMutants);
        assert!(seed.describe().contains("position_reaching from"));
        // Twice the same behaviour is refused.
        let twice = SeedPopulation::load(&[path.clone(), path], &config(6), &behaviours);
        assert!(matches!(twice, Err(ClientError::SeedPopulation { .. })));
    }

    #[test]
    fn a_run_directory_seeds_every_behaviour_it_learned_with_its_last_population() {
        let behaviours = Behaviours::paper_default();
        let source = config(4);
        let state = crate::learning::LearningState::new(&source, &behaviours).unwrap();
        let dir = temporary("run");
        Checkpoint::new(source.clone(), state.clone())
            .save(&dir.join("checkpoint.json"))
            .unwrap();
        let seed =
            SeedPopulation::load(std::slice::from_ref(&dir), &config(3), &behaviours).unwrap();
        for behaviour in LearnedBehaviour::ALL {
            let expected = &state.engine(behaviour).unwrap().population()[..3];
            assert_eq!(seed.populations[behaviour].as_deref(), Some(expected));
        }
        assert_eq!(seed.sources[0].kind, SeedKind::LastPopulation);
    }

    #[test]
    fn what_is_neither_is_refused_naming_the_path() {
        let behaviours = Behaviours::paper_default();
        let dir = temporary("neither");
        let error =
            SeedPopulation::load(std::slice::from_ref(&dir), &config(3), &behaviours).unwrap_err();
        assert!(error.to_string().contains("checkpoint.json"), "{error}");
        let file = dir.join("notes.txt");
        std::fs::write(&file, "hello").unwrap();
        let error = SeedPopulation::load(&[file], &config(3), &behaviours).unwrap_err();
        assert!(
            error.to_string().contains("neither a run directory"),
            "{error}"
        );
    }
}
