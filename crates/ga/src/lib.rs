//! The genetic algorithm of Gu, Hu, Reynolds and Tsang, *GA-based Learning in Behaviour Based
//! Robotics* (CIRA 2003), section 3.2: it evolves the rule consequents of a fuzzy logic
//! controller (FLC), one behaviour at a time.
//!
//! An individual is an FLC; its [`Chromosome`] has M genes, gene `m` the consequent of rule
//! `m`, an allele index in `0..K` (one of the K fuzzy singletons, i.e. walking commands). The
//! [`Engine`] is driven one evaluation at a time, since on the robot one evaluation is one run
//! of up to a minute: [`Engine::ask`] hands out the next individual, the caller runs it and
//! reports its fitness with [`Engine::tell`]. [`Engine::run`] does the same loop with a fitness
//! function, for offline use.
//!
//! # One generation
//!
//! The first generation is drawn uniformly: every gene an allele uniform in `0..K`. When the
//! last individual of a generation of N is told its fitness, the generation closes:
//!
//! 1. **Statistics.** Mean, population standard deviation, min, max and the best individual
//!    are recorded as a [`GenerationStats`] in the [`history`](Engine::history).
//! 2. **Selection.** N − E parents are drawn (E = `elite_count`), with replacement, from the
//!    whole generation: by roulette (probability proportional to fitness; uniform when every
//!    fitness is 0, *assumed*) or, optionally, by tournament. See [`Selection`].
//! 3. **Pairing and crossover.** The copies of the selected parents are paired in draw order,
//!    (1st, 2nd), (3rd, 4th), …; an odd last one stays unpaired. Each pair, with probability
//!    p_c, exchanges the tails of its chromosomes after a cut point uniform in `1..M`
//!    (one-point crossover).
//! 4. **Mutation.** Each gene of each offspring, with probability p_m, is replaced by an allele
//!    drawn uniformly from all K — "randomly chooses one fuzzy singleton from the allowed set";
//!    the draw may return the current allele, so a gene changes with probability
//!    `p_m (K − 1) / K`. With [`Mutation::OneGenePerOffspring`] instead, each offspring, with
//!    probability p_m, has one gene (chosen uniformly) redrawn: the other reading of the paper's
//!    "the mutation is taken for one gene of an offspring with the mutation probability p_m".
//! 5. **Elitism.** The next generation is the E best individuals, best first (the lower index
//!    among equal fitness), copied unchanged into slots `0..E`, followed by the N − E
//!    offspring. The elites are evaluated again in the next generation like everyone else: a
//!    robot's fitness is noisy, so no fitness is carried over, and every generation costs
//!    exactly N runs.
//!
//! # Reproducibility
//!
//! All randomness comes from one `ChaCha8Rng` (rand_chacha; a portable, specified stream
//! cipher generator) seeded with `seed_from_u64(seed)`, drawn in a fixed order: the initial
//! genes individual by individual; then per generation the selection draws, each pair's
//! crossover draw (and cut), each offspring's per-gene mutation draws (and alleles). Integer
//! ranges use rand's portable uniform sampling and the roulette uses only IEEE-exact
//! arithmetic, so the same seed and the same fitness reports give the same evolution on any
//! machine. The engine's whole state, generator included, serialises with serde between any
//! two calls, and a restored engine continues exactly where the original would have.
//!
//! The crate does no IO, spawns no threads and reads no clock.
//!
//! # Examples
//!
//! ```
//! use ga::{Engine, GaConfig};
//!
//! // OneMax-like: the share of genes equal to a target chromosome.
//! let target: Vec<usize> = (0..27).map(|m| m % 6).collect();
//! let share = |c: &ga::Chromosome| {
//!     c.genes().iter().zip(&target).filter(|(g, t)| g == t).count() as f64 / 27.0
//! };
//! let config = GaConfig { population_size: 30, ..GaConfig::default() };
//! let mut engine = Engine::new(config, 27, 6, 2003).unwrap();
//! let history = engine.run(40, share).unwrap();
//! assert!(history[39].mean > history[0].mean);
//! ```

mod breeder;
mod candidate;
mod chromosome;
mod engine;
mod ga_config;
mod ga_error;
mod generation_stats;

pub use self::candidate::Candidate;
pub use self::chromosome::Chromosome;
pub use self::engine::Engine;
pub use self::ga_config::{GaConfig, Mutation, Selection};
pub use self::ga_error::GaError;
pub use self::generation_stats::GenerationStats;
