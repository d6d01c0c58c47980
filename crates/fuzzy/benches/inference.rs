//! Time per inference of the paper's two learned controller shapes (ball-chasing: 3 inputs,
//! 27 rules; position-reaching: 2 inputs, 9 rules; 6 walking-command singletons), cycling
//! through a seeded spread of inputs, some outside the ranges.

#[path = "../examples/shapes/mod.rs"]
mod shapes;

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use fuzzy::{Controller, TNorm};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// How many input vectors each benchmark cycles through (a power of two).
const SPREAD: usize = 1024;

fn random_inputs<const N: usize>(rng: &mut ChaCha8Rng) -> Vec<[f64; N]> {
    (0..SPREAD)
        .map(|_| {
            std::array::from_fn(|i| {
                if i == 0 {
                    rng.random_range(-200.0..3200.0)
                } else {
                    rng.random_range(-190.0..190.0)
                }
            })
        })
        .collect()
}

fn bench_one<const N: usize>(
    c: &mut Criterion,
    name: &str,
    controller: &Controller,
    inputs: &[[f64; N]],
) {
    c.bench_function(name, |b| {
        let mut i = 0;
        b.iter(|| {
            i = (i + 1) & (SPREAD - 1);
            controller.infer(black_box(&inputs[i]))
        });
    });
}

fn inference(c: &mut Criterion) {
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let singletons = shapes::walking_commands().len();
    for t_norm in [TNorm::Minimum, TNorm::Product] {
        let consequents = (0..27).map(|_| rng.random_range(0..singletons)).collect();
        let ball_chasing = Controller::new(shapes::ball_chasing(t_norm, consequents))
            .expect("the ball-chasing shape is valid");
        let inputs = random_inputs::<3>(&mut rng);
        bench_one(
            c,
            &format!("ball_chasing_27_rules_{t_norm:?}"),
            &ball_chasing,
            &inputs,
        );

        let consequents = (0..9).map(|_| rng.random_range(0..singletons)).collect();
        let position_reaching = Controller::new(shapes::position_reaching(t_norm, consequents))
            .expect("the position-reaching shape is valid");
        let inputs = random_inputs::<2>(&mut rng);
        bench_one(
            c,
            &format!("position_reaching_9_rules_{t_norm:?}"),
            &position_reaching,
            &inputs,
        );
    }
}

criterion_group!(benches, inference);
criterion_main!(benches);
