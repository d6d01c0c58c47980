//! What the log attaches besides its messages, and the provenance its metadata gains: each closed generation's
//! best controller (fuzzy's controller JSON), the last closed generation's population and the final best
//! controller as FLL, named per behaviour (`ball_chasing/gen-003.json`, `ball_chasing/population.json`,
//! `ball_chasing/best.fll`); the commit and command line of the binary ([`Provenance`]), and the hash of the
//! behaviour definitions the learning used.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use ga::GenerationStats;
use robot_client::layers::behaviour::{Behaviours, LearnedBehaviour};
use robot_client::learning::RunRecord;

/// The media type of the JSON attachments.
pub const JSON_MEDIA_TYPE: &str = "application/json";

/// The media type of the FLL attachment (FuzzyLite's language is plain text).
pub const FLL_MEDIA_TYPE: &str = "text/plain";

/// Where the binary that writes the log came from, for the `learning` metadata: the log's options carry it (the
/// library cannot know the binary's commit, nor which command line started it).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Provenance {
    /// The commit the binary was built from (`git describe --always --dirty`), `None` when it was not built from
    /// a git checkout (the metadata then says `unknown`).
    pub commit: Option<String>,
    /// The whole command line, program first (empty: not known; the metadata then holds `[]`).
    pub command_line: Vec<String>,
}

impl Provenance {
    /// This process's command line, with the commit `commit` (as a build script found it; `unknown` or empty
    /// means none).
    #[must_use]
    pub fn of_this_process(commit: &str) -> Provenance {
        let commit = commit.trim();
        Provenance {
            commit: (!commit.is_empty() && commit != "unknown").then(|| commit.to_owned()),
            command_line: std::env::args_os()
                .map(|arg| arg.to_string_lossy().into_owned())
                .collect(),
        }
    }
}

/// The name of the attachment holding the best controller of `behaviour` in `generation`: the same path as the
/// run directory's file of it (`ball_chasing/gen-003.json`).
#[must_use]
pub fn generation_best_name(behaviour: LearnedBehaviour, generation: usize) -> String {
    format!("{}/gen-{generation:03}.json", behaviour.name())
}

/// The name of the attachment holding the last closed generation's population of `behaviour`.
#[must_use]
pub fn population_name(behaviour: LearnedBehaviour) -> String {
    format!("{}/population.json", behaviour.name())
}

/// The name of the attachment holding the final best controller of `behaviour` as FLL.
#[must_use]
pub fn best_fll_name(behaviour: LearnedBehaviour) -> String {
    format!("{}/best.fll", behaviour.name())
}

/// FNV-1a (64 bits) of `bytes` as 16 hexadecimal digits, the hash `experiment`'s plan uses too: it identifies
/// definitions, it is no protection against a forger.
#[must_use]
pub fn fnv1a64(bytes: &[u8]) -> String {
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for &byte in bytes {
        hash ^= u64::from(byte);
        hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{hash:016x}")
}

/// One evaluated individual of a population attachment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IndividualEntry {
    /// Its index in the population.
    pub index: usize,
    /// Its chromosome: the consequent of every rule.
    pub chromosome: Vec<usize>,
    /// The fitness the GA was told (the mean over its runs).
    pub fitness: f64,
}

/// The population attachment: a closed generation of one behaviour, every individual with the fitness the GA was
/// told.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PopulationAttachment {
    /// The behaviour (`ball_chasing`).
    pub behaviour: String,
    /// The generation, from 0.
    pub generation: usize,
    /// Every individual, by index.
    pub individuals: Vec<IndividualEntry>,
}

/// Gathers each behaviour's populations from its scored runs: the log is told each individual's chromosome and
/// fitness with its last run, and a generation's close says the population is complete.
#[derive(Debug, Default)]
struct Populations {
    /// The generation under way of each behaviour: its number and the individuals told so far, by index.
    open: BTreeMap<&'static str, (usize, BTreeMap<usize, IndividualEntry>)>,
    /// The last closed generation of each behaviour whose every individual this log saw.
    closed: BTreeMap<&'static str, PopulationAttachment>,
}

impl Populations {
    /// Takes a scored run: on an individual's last run (the one with the fitness the GA was told) it joins its
    /// generation.
    fn run(&mut self, record: &RunRecord) {
        let Some(fitness) = record.individual_fitness else {
            return;
        };
        let (generation, individuals) = self
            .open
            .entry(record.behaviour.name())
            .or_insert_with(|| (record.generation, BTreeMap::new()));
        if *generation != record.generation {
            *generation = record.generation;
            individuals.clear();
        }
        individuals.insert(
            record.individual,
            IndividualEntry {
                index: record.individual,
                chromosome: record.chromosome.genes().to_vec(),
                fitness,
            },
        );
    }

    /// A generation of `behaviour` closed with `population_size` individuals: it is kept when this log saw every
    /// one of them (a resumed learning's log may have joined it midway).
    fn close(&mut self, behaviour: LearnedBehaviour, generation: usize, population_size: usize) {
        let Some((open, individuals)) = self.open.remove(behaviour.name()) else {
            return;
        };
        let complete = (0..population_size).all(|i| individuals.contains_key(&i));
        if open == generation && complete {
            self.closed.insert(
                behaviour.name(),
                PopulationAttachment {
                    behaviour: behaviour.name().to_owned(),
                    generation,
                    individuals: individuals.into_values().collect(),
                },
            );
        }
    }

    /// The last complete closed generation of `behaviour`.
    fn last(&self, behaviour: LearnedBehaviour) -> Option<&PopulationAttachment> {
        self.closed.get(behaviour.name())
    }
}

/// One attachment to write: its name, media type and bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Attached {
    /// Its name (`ball_chasing/gen-003.json`).
    pub(super) name: String,
    /// Its media type.
    pub(super) media_type: &'static str,
    /// Its bytes.
    pub(super) data: Vec<u8>,
}

/// What the log attaches, gathered as the learning goes: the behaviour definitions that turn a chromosome into
/// a controller, each behaviour's populations, and each behaviour's last closed generation with its best.
/// `Err` in what it hands back is a warning for the log: a controller the definitions cannot make.
#[derive(Debug, Default)]
pub(super) struct Attachments {
    /// The behaviour definitions of the learning (from its configuration, told with the first session).
    behaviours: Option<Behaviours>,
    /// Each behaviour's populations, gathered from its runs for the population attachment.
    populations: Populations,
    /// Each behaviour's last closed generation: its number and best chromosome (the final FLL's controller).
    last_best: BTreeMap<&'static str, (usize, Vec<usize>)>,
}

impl Attachments {
    /// The definitions that make the controllers attached (none: no controller is attached).
    pub(super) fn set_behaviours(&mut self, behaviours: Option<Behaviours>) {
        self.behaviours = behaviours;
    }

    /// Takes a scored run, for the populations.
    pub(super) fn run(&mut self, record: &RunRecord) {
        self.populations.run(record);
    }

    /// The controller of `behaviour` that `genes` make; `None` without definitions.
    fn controller(
        &self,
        behaviour: LearnedBehaviour,
        genes: &[usize],
    ) -> Option<Result<fuzzy::Controller, String>> {
        let made = self.behaviours.as_ref()?.controller(behaviour, genes);
        Some(made.map_err(|error| format!("no controller attached for {behaviour}: {error}")))
    }

    /// A generation of `behaviour` closed (of `population_size` individuals, if the learning said): its best
    /// controller to attach, and the generation kept for the end.
    pub(super) fn generation(
        &mut self,
        behaviour: LearnedBehaviour,
        stats: &GenerationStats,
        population_size: Option<usize>,
    ) -> Option<Result<Attached, String>> {
        let genes = stats.best_chromosome.genes();
        let best = self.controller(behaviour, genes).map(|made| {
            made.map(|controller| Attached {
                name: generation_best_name(behaviour, stats.generation),
                media_type: JSON_MEDIA_TYPE,
                data: controller.to_json_pretty().into_bytes(),
            })
        });
        if let Some(population_size) = population_size {
            self.populations
                .close(behaviour, stats.generation, population_size);
        }
        self.last_best
            .insert(behaviour.name(), (stats.generation, genes.to_vec()));
        best
    }

    /// The attachments of the learning's end, in order: per behaviour, its last complete population and its last
    /// generation's best as FLL.
    pub(super) fn at_the_end(&self) -> Vec<Result<Attached, String>> {
        let mut attached = Vec::new();
        for behaviour in LearnedBehaviour::ALL {
            if let Some(population) = self.populations.last(behaviour) {
                let text = serde_json::to_string_pretty(population).unwrap_or_default();
                attached.push(Ok(Attached {
                    name: population_name(behaviour),
                    media_type: JSON_MEDIA_TYPE,
                    data: text.into_bytes(),
                }));
            }
            let Some((generation, genes)) = self.last_best.get(behaviour.name()) else {
                continue;
            };
            if let Some(made) = self.controller(behaviour, genes) {
                attached.push(made.map(|controller| {
                    Attached {
                        name: best_fll_name(behaviour),
                        media_type: FLL_MEDIA_TYPE,
                        data: controller
                            .to_fll(&format!("{}_gen_{generation:03}", behaviour.name()))
                            .into_bytes(),
                    }
                }));
            }
        }
        attached
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a64_matches_the_published_vectors() {
        // The FNV reference's test vectors for FNV-1a 64.
        assert_eq!(fnv1a64(b""), "cbf29ce484222325");
        assert_eq!(fnv1a64(b"a"), "af63dc4c8601ec8c");
        assert_eq!(fnv1a64(b"foobar"), "85944171f73967e8");
    }

    #[test]
    fn names_follow_the_run_directory() {
        assert_eq!(
            generation_best_name(LearnedBehaviour::BallChasing, 3),
            "ball_chasing/gen-003.json"
        );
        assert_eq!(
            population_name(LearnedBehaviour::PositionReaching),
            "position_reaching/population.json"
        );
        assert_eq!(
            best_fll_name(LearnedBehaviour::BallChasing),
            "ball_chasing/best.fll"
        );
    }

    #[test]
    fn provenance_without_a_commit_says_none() {
        assert_eq!(Provenance::of_this_process("unknown").commit, None);
        assert_eq!(Provenance::of_this_process(" ").commit, None);
        assert_eq!(
            Provenance::of_this_process("abc-dirty").commit.as_deref(),
            Some("abc-dirty")
        );
        assert!(!Provenance::of_this_process("").command_line.is_empty());
    }
}
