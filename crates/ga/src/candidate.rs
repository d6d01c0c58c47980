//! The individual handed out for evaluation.

use serde::{Deserialize, Serialize};

use crate::Chromosome;

/// An individual waiting for its fitness: run it, then report with
/// [`Engine::tell`](crate::Engine::tell)`(index, fitness)`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Candidate {
    /// Its index in the population, the `index` to pass to `tell`.
    pub index: usize,
    /// The generation it belongs to, counting from 0.
    pub generation: usize,
    /// Its chromosome: the consequents of the FLC to run.
    pub chromosome: Chromosome,
}
