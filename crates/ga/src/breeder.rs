//! Breeding one generation from the last: the paper's operators and the buffers they reuse.

use rand::Rng;
use rand::distr::{Bernoulli, Distribution};
use rand_chacha::ChaCha8Rng;

use crate::{Chromosome, GaConfig, Mutation, Selection};

/// Scratch buffers for breeding, kept between generations so that breeding does not allocate
/// once they have grown. They carry no state: a fresh `Breeder` breeds exactly the same
/// generation as a used one.
#[derive(Debug, Clone, Default)]
pub(crate) struct Breeder {
    /// Cumulative roulette weights.
    cumulative: Vec<f64>,
    /// Population indices, best first, for elitism.
    ranking: Vec<usize>,
    /// Population indices of the selected parents, one per offspring.
    parents: Vec<usize>,
    /// The generation being built; swapped with the population at the end.
    next: Vec<Chromosome>,
}

impl Breeder {
    /// Replaces `population` by the next generation, bred from it and its `fitness`.
    ///
    /// The order of the random draws is part of the crate's reproducibility contract (see the
    /// crate docs): selection, then crossover pair by pair, then mutation offspring by offspring.
    pub(crate) fn breed(
        &mut self,
        config: &GaConfig,
        alleles: usize,
        population: &mut Vec<Chromosome>,
        fitness: &[f64],
        rng: &mut ChaCha8Rng,
    ) {
        let n = population.len();
        let elites = config.elite_count;
        let offspring = n - elites;
        // `GaConfig::validate`, run by every constructor, keeps both in [0, 1].
        let p_c = Bernoulli::new(config.crossover_probability).expect("validated probability");
        let p_m = Bernoulli::new(config.mutation_probability).expect("validated probability");

        self.parents.clear();
        match config.selection {
            Selection::Roulette => {
                roulette(
                    fitness,
                    offspring,
                    rng,
                    &mut self.cumulative,
                    &mut self.parents,
                );
            }
            Selection::Tournament { size } => {
                tournament(fitness, size, offspring, rng, &mut self.parents);
            }
        }
        rank_elites(fitness, elites, &mut self.ranking);

        let genes = population[0].genes().len();
        self.next.truncate(n);
        while self.next.len() < n {
            self.next.push(Chromosome::new(Vec::with_capacity(genes)));
        }
        let sources = self.ranking.iter().chain(&self.parents);
        for (slot, &source) in self.next.iter_mut().zip(sources) {
            slot.copy_from(&population[source]);
        }

        for pair in self.next[elites..].chunks_exact_mut(2) {
            let (first, second) = pair.split_at_mut(1);
            crossover(first[0].genes_mut(), second[0].genes_mut(), &p_c, rng);
        }
        for child in &mut self.next[elites..] {
            match config.mutation {
                Mutation::PerGene => {
                    mutate(child.genes_mut(), alleles, &p_m, rng);
                }
                Mutation::OneGenePerOffspring => {
                    mutate_one_gene(child.genes_mut(), alleles, &p_m, rng);
                }
            }
        }
        std::mem::swap(population, &mut self.next);
    }
}

/// Appends `count` roulette draws to `out`: index `i` with probability `fitness[i] / Σ fitness`,
/// or uniformly when every fitness is zero.
///
/// Weights are `fitness / max` (no overflow); a draw is `u · total` with `u` uniform in
/// `[0, 1)`, located by binary search in the cumulative weights, so an individual of zero
/// fitness is never drawn unless all are zero.
pub(crate) fn roulette(
    fitness: &[f64],
    count: usize,
    rng: &mut ChaCha8Rng,
    cumulative: &mut Vec<f64>,
    out: &mut Vec<usize>,
) {
    let max = fitness.iter().copied().fold(0.0, f64::max);
    if max == 0.0 {
        out.extend((0..count).map(|_| rng.random_range(0..fitness.len())));
        return;
    }
    cumulative.clear();
    let mut total = 0.0;
    for &f in fitness {
        total += f / max;
        cumulative.push(total);
    }
    // Rounding can make `u · total` reach `total`; the draw then goes to the last individual
    // with a weight, never to a trailing zero.
    let last = fitness.iter().rposition(|&f| f > 0.0).unwrap_or(0);
    out.extend((0..count).map(|_| {
        let u = rng.random::<f64>() * total;
        cumulative.partition_point(|&c| c <= u).min(last)
    }));
}

/// Appends `count` tournament winners to `out`: each the fittest of `size` indices drawn
/// uniformly with replacement (the first drawn among equals).
pub(crate) fn tournament(
    fitness: &[f64],
    size: usize,
    count: usize,
    rng: &mut ChaCha8Rng,
    out: &mut Vec<usize>,
) {
    let n = fitness.len();
    out.extend((0..count).map(|_| {
        let mut winner = rng.random_range(0..n);
        for _ in 1..size {
            let contestant = rng.random_range(0..n);
            if fitness[contestant] > fitness[winner] {
                winner = contestant;
            }
        }
        winner
    }));
}

/// Leaves in `ranking` the indices of the `count` fittest individuals, best first (the lower
/// index first among equals).
pub(crate) fn rank_elites(fitness: &[f64], count: usize, ranking: &mut Vec<usize>) {
    ranking.clear();
    if count == 0 {
        return;
    }
    ranking.extend(0..fitness.len());
    let better = |a: &usize, b: &usize| fitness[*b].total_cmp(&fitness[*a]).then(a.cmp(b));
    if count < ranking.len() {
        ranking.select_nth_unstable_by(count - 1, better);
        ranking.truncate(count);
    }
    ranking.sort_unstable_by(better);
}

/// One-point crossover with probability `p_c`: swaps the tails `cut..` of two equally long
/// chromosomes, the cut uniform in `1..M`. Returns the cut, or `None` when the pair is left
/// alone (always so for M = 1, which has no cut point; the `p_c` draw is made regardless).
pub(crate) fn crossover(
    first: &mut [usize],
    second: &mut [usize],
    p_c: &Bernoulli,
    rng: &mut ChaCha8Rng,
) -> Option<usize> {
    if !p_c.sample(rng) || first.len() < 2 {
        return None;
    }
    let cut = rng.random_range(1..first.len());
    first[cut..].swap_with_slice(&mut second[cut..]);
    Some(cut)
}

/// Per-gene mutation: each gene, with probability `p_m`, is replaced by an allele drawn
/// uniformly from all of `0..alleles` (possibly the same one). Returns how many genes were
/// redrawn.
pub(crate) fn mutate(
    genes: &mut [usize],
    alleles: usize,
    p_m: &Bernoulli,
    rng: &mut ChaCha8Rng,
) -> usize {
    let mut redrawn = 0;
    for gene in genes {
        if p_m.sample(rng) {
            *gene = rng.random_range(0..alleles);
            redrawn += 1;
        }
    }
    redrawn
}

/// One-gene mutation: with probability `p_m`, one gene chosen uniformly is replaced by an allele drawn uniformly
/// from all of `0..alleles` (possibly the same one). Returns whether a gene was redrawn.
pub(crate) fn mutate_one_gene(
    genes: &mut [usize],
    alleles: usize,
    p_m: &Bernoulli,
    rng: &mut ChaCha8Rng,
) -> bool {
    if genes.is_empty() || !p_m.sample(rng) {
        return false;
    }
    let gene = rng.random_range(0..genes.len());
    genes[gene] = rng.random_range(0..alleles);
    true
}

#[cfg(test)]
mod tests;
