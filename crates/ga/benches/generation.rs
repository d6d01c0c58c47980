//! The GA's own cost per generation, fitness excluded: telling a whole generation its
//! precomputed fitness values, which closes it (statistics) and breeds the next (selection,
//! crossover, mutation, elitism). Paper settings (roulette, p_c 0.2, p_m 0.1, one elite),
//! M = 27 genes, K = 6 alleles, populations of 10 and 1000.

use std::hint::black_box;

use criterion::{BatchSize, BenchmarkId, Criterion, criterion_group, criterion_main};
use ga::{Engine, GaConfig};

/// M and K of the ball-chasing behaviour.
const GENES: usize = 27;
const ALLELES: usize = 6;

fn generation(c: &mut Criterion) {
    let mut group = c.benchmark_group("generation");
    for population_size in [10, 1000] {
        let config = GaConfig {
            population_size,
            ..GaConfig::default()
        };
        let mut engine = Engine::new(config, GENES, ALLELES, 1).unwrap();
        // Fitness values in [0, 1) with no structure, fixed once.
        let fitness: Vec<f64> = (0..population_size)
            .map(|i| ((i * 7919) % 1000) as f64 / 1000.0)
            .collect();
        // A few generations first, so the breeding buffers have grown as in a long run.
        for _ in 0..3 {
            for (i, &f) in fitness.iter().enumerate() {
                engine.tell(i, f).unwrap();
            }
        }
        group.bench_with_input(
            BenchmarkId::from_parameter(population_size),
            &fitness,
            |b, fitness| {
                b.iter_batched_ref(
                    || engine.clone(),
                    |engine| {
                        let mut closed = None;
                        for (i, &f) in fitness.iter().enumerate() {
                            closed = engine.tell(i, black_box(f)).unwrap();
                        }
                        black_box(closed)
                    },
                    BatchSize::SmallInput,
                );
            },
        );
    }
    group.finish();
}

criterion_group!(benches, generation);
criterion_main!(benches);
