//! The chromosome: one FLC's rule consequents, one gene per rule.

use serde::{Deserialize, Serialize};

/// A chromosome of M genes: gene `m` is the consequent of rule `m`, an allele index in `0..K`
/// (the index of one of the K fuzzy singletons, i.e. walking commands).
///
/// The type itself does not know K; an [`Engine`](crate::Engine) checks every chromosome it is
/// given against its allele count. It serialises as a plain array of indices.
///
/// # Examples
///
/// ```
/// use ga::Chromosome;
///
/// let chromosome = Chromosome::new(vec![0, 5, 2]);
/// assert_eq!(chromosome.genes(), &[0, 5, 2]);
/// assert_eq!(serde_json::to_string(&chromosome).unwrap(), "[0,5,2]");
/// ```
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Chromosome(Vec<usize>);

impl Chromosome {
    /// Wraps the given genes (allele indices, gene `m` for rule `m`) as a chromosome.
    #[must_use]
    pub const fn new(genes: Vec<usize>) -> Self {
        Self(genes)
    }

    /// Returns the genes: entry `m` is the allele index of rule `m`'s consequent.
    #[must_use]
    pub fn genes(&self) -> &[usize] {
        &self.0
    }

    /// Unwraps the chromosome into its genes.
    #[must_use]
    pub fn into_genes(self) -> Vec<usize> {
        self.0
    }

    /// Gives the breeding operators write access to the genes.
    pub(crate) fn genes_mut(&mut self) -> &mut [usize] {
        &mut self.0
    }

    /// Overwrites this chromosome with a copy of `other`, reusing the allocation.
    pub(crate) fn copy_from(&mut self, other: &Self) {
        self.0.clone_from(&other.0);
    }
}

impl From<Vec<usize>> for Chromosome {
    fn from(genes: Vec<usize>) -> Self {
        Self(genes)
    }
}
