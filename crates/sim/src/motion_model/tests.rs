//! Tests of the motion model: sampling, and rebuilding a model from recorded samples.

use std::fmt::Write as _;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::*;

const PERIOD: Duration = Duration::from_millis(100);

fn header() -> String {
    format!("{}\n", SAMPLE_HEADER.join(","))
}

/// Writes `n` samples per command drawn from `model`, with durations cycling over 0.1–0.5 s.
fn samples_csv(model: &MotionModel, n: usize, seed: u64) -> String {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut text = header();
    for command in WalkingCommand::ALL {
        for i in 0..n {
            let d = model.sample(command, &mut rng);
            // A recording of k periods of length 0.1 s scaled by k: the same per-period value.
            let k = (i % 5 + 1) as f64;
            let duration = 0.1 * k;
            writeln!(
                text,
                "{command},{duration},{},{},{}",
                d.forward * k,
                d.sideways * k,
                d.turning * k
            )
            .unwrap();
        }
    }
    text
}

#[test]
fn a_model_built_from_samples_reproduces_their_mean_and_spread() {
    let mut known = MotionModel::for_period(PERIOD);
    known.slip.probability = 0.0;
    let text = samples_csv(&known, 4000, 7);
    let rebuilt = MotionModel::from_samples_csv(&text, PERIOD).unwrap();
    assert_eq!(rebuilt.control_period_ns, 100_000_000);
    assert_eq!(rebuilt.slip.probability, 0.0);
    for command in WalkingCommand::ALL {
        let (k, r) = (known.command(command), rebuilt.command(command));
        for (name, a, b) in [
            ("forward", k.forward, r.forward),
            ("sideways", k.sideways, r.sideways),
            ("turning", k.turning, r.turning),
        ] {
            // 4000 samples: the mean is within 4 standard errors, the std within 5 %.
            let se = a.std / 4000f64.sqrt();
            assert!(
                (a.mean - b.mean).abs() <= 4.0 * se + 1e-12,
                "{command} {name} mean {} vs {}",
                b.mean,
                a.mean
            );
            assert!(
                (a.std - b.std).abs() <= 0.05 * a.std + 1e-12,
                "{command} {name} std {} vs {}",
                b.std,
                a.std
            );
        }
    }
}

#[test]
fn rows_are_scaled_to_one_control_period() {
    let mut text = header();
    for command in WalkingCommand::ALL {
        writeln!(text, "{command},2.0,300,-20,1.0").unwrap();
    }
    let model = MotionModel::from_samples_csv(&text, PERIOD).unwrap();
    let m = model.command(WalkingCommand::RightTurn);
    assert!((m.forward.mean - 15.0).abs() < 1e-12);
    assert!((m.sideways.mean + 1.0).abs() < 1e-12);
    assert!((m.turning.mean - 0.05).abs() < 1e-12);
    assert_eq!(m.forward.std, 0.0);
}

fn bad_sample(text: &str) -> SimError {
    MotionModel::from_samples_csv(text, PERIOD).unwrap_err()
}

fn full_except(row: &str) -> String {
    let mut text = header();
    for command in WalkingCommand::ALL {
        writeln!(text, "{command},1.0,10,0,0").unwrap();
    }
    text.push_str(row);
    text
}

#[test]
fn bad_sample_files_are_refused_naming_line_and_field() {
    assert_eq!(bad_sample(""), SimError::EmptySamples);
    assert_eq!(bad_sample(&header()), SimError::EmptySamples);
    let check = |text: &str, line: usize, field: &str| match bad_sample(text) {
        SimError::BadSample {
            line: l, field: f, ..
        } => {
            assert_eq!((l, f.as_str()), (line, field), "for {text:?}");
        }
        other => panic!("expected BadSample for {text:?}, got {other:?}"),
    };
    check("cmd,duration_s,dx_mm,dy_mm,dtheta_rad\n", 1, "header");
    check(&full_except("jump,1.0,1,1,1\n"), 8, "command");
    check(&full_except("stop,abc,1,1,1\n"), 8, "duration_s");
    check(&full_except("stop,0,1,1,1\n"), 8, "duration_s");
    check(&full_except("stop,1,1,x,1\n"), 8, "dy_mm");
    check(&full_except("stop,1,1,1,NaN\n"), 8, "dtheta_rad");
    check(&full_except("stop,1,1,1\n"), 8, "row");
}

#[test]
fn a_command_missing_from_the_samples_is_refused() {
    let mut text = header();
    for command in WalkingCommand::ALL
        .into_iter()
        .filter(|c| *c != WalkingCommand::LeftTurn)
    {
        writeln!(text, "{command},1.0,10,0,0").unwrap();
    }
    assert_eq!(
        bad_sample(&text),
        SimError::MissingSamples {
            command: WalkingCommand::LeftTurn
        }
    );
}

#[test]
fn slips_scale_the_displacement_into_the_configured_range() {
    let mut model = MotionModel::for_period(PERIOD).noiseless();
    model.slip.probability = 1.0;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..200 {
        let d = model.sample(WalkingCommand::MoveForward, &mut rng);
        assert!(
            (0.0..=7.5).contains(&d.forward),
            "slipped forward {}",
            d.forward
        );
    }
}

#[test]
fn a_noiseless_model_moves_by_exactly_the_means() {
    let model = MotionModel::default().noiseless();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let d = model.sample(WalkingCommand::LeftForward, &mut rng);
    assert_eq!(d.forward, 12.0);
    assert_eq!(d.sideways, 0.0);
    assert!((d.turning - 30f64.to_radians() * 0.1).abs() < 1e-15);
}

#[test]
fn invalid_models_are_refused_naming_the_field() {
    let mut model = MotionModel::default();
    model.left_turn.turning.std = -1.0;
    match model.validate("motion") {
        Err(SimError::InvalidConfig { field, .. }) => {
            assert_eq!(field, "motion.left_turn.turning.std");
        }
        other => panic!("expected InvalidConfig, got {other:?}"),
    }
    let mut model = MotionModel::default();
    model.slip.probability = 1.5;
    assert!(model.validate("motion").is_err());
    assert!(MotionModel::default().validate("motion").is_ok());
}

#[test]
fn the_model_round_trips_through_json() {
    let model = MotionModel::default();
    let json = serde_json::to_string(&model).unwrap();
    assert_eq!(serde_json::from_str::<MotionModel>(&json).unwrap(), model);
}
