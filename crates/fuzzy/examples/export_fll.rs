//! Writes `controller.fll` and `cases.json` into a directory, for `scripts/check_fll.py` to compare
//! fuzzylite's outputs with ours: `cargo run -p fuzzy --example export_fll -- OUT_DIR [minimum|product]`.

#[path = "shapes/mod.rs"]
mod shapes;

use std::path::PathBuf;

use fuzzy::{Controller, TNorm};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A seed, so the exported consequents are the same on every run.
const SEED: u64 = 2003;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out_dir = PathBuf::from(
        args.next()
            .ok_or("usage: export_fll OUT_DIR [minimum|product]")?,
    );
    let t_norm = match args.next().as_deref() {
        None | Some("minimum") => TNorm::Minimum,
        Some("product") => TNorm::Product,
        Some(other) => return Err(format!("unknown t-norm `{other}`").into()),
    };

    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let singletons = shapes::walking_commands().len();
    let consequents = (0..27).map(|_| rng.random_range(0..singletons)).collect();
    let controller = Controller::new(shapes::ball_chasing(t_norm, consequents))?;

    // A grid over (and beyond) each range, plus some random points.
    let distances = [
        -500.0, 0.0, 150.0, 300.0, 650.0, 1000.0, 1500.0, 2000.0, 2999.0, 4000.0,
    ];
    let angles = [
        -270.0, -180.0, -90.0, -45.0, -20.0, 0.0, 10.0, 45.0, 100.0, 180.0, 200.0,
    ];
    let mut vectors = Vec::new();
    for &d in &distances {
        for &a in &angles {
            for &g in &angles {
                vectors.push([d, a, g]);
            }
        }
    }
    for _ in 0..500 {
        vectors.push([
            rng.random_range(-100.0..3100.0),
            rng.random_range(-190.0..190.0),
            rng.random_range(-190.0..190.0),
        ]);
    }
    let cases: Vec<serde_json::Value> = vectors
        .iter()
        .map(|inputs| {
            let expected = controller.infer(inputs).map(|out| out.as_slice().to_vec());
            serde_json::json!({ "inputs": inputs, "expected": expected })
        })
        .collect();
    let document = serde_json::json!({
        "inputs": controller.inputs().iter().map(|i| i.name.clone()).collect::<Vec<_>>(),
        "outputs": controller.output_dimensions(),
        "cases": cases,
    });

    std::fs::create_dir_all(&out_dir)?;
    std::fs::write(
        out_dir.join("controller.fll"),
        controller.to_fll("ball_chasing"),
    )?;
    std::fs::write(
        out_dir.join("cases.json"),
        serde_json::to_string_pretty(&document)?,
    )?;
    println!("wrote {} cases to {}", vectors.len(), out_dir.display());
    Ok(())
}
