//! `test`: a saved controller run from given or random starts, as the paper's Figs. 7, 9, 11 and 13.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use nalgebra::Point2;
use robot_client::{LearningConfig, RunEnd, TestOptions, test_controller};
use sim::Pose;

use crate::monitor_args::MonitorArgs;
use crate::numbers::{parse_point, parse_pose};

#[derive(Debug, Args)]
pub(crate) struct TestArgs {
    /// The controller file (fuzzy's JSON, e.g. runs/seed-2003/ball_chasing/gen-029.json).
    controller: PathBuf,
    #[command(flatten)]
    monitor: MonitorArgs,
    /// The robot's start X,Y,HEADING (mm, mm, degrees); random when absent.
    #[arg(long, value_name = "X,Y,HEADING", value_parser = parse_pose, allow_hyphen_values = true)]
    start: Option<Pose>,
    /// The ball's position X,Y in mm; random when absent.
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    ball: Option<Point2<f64>>,
    /// Position-reaching's target X,Y in mm (default the first default target).
    #[arg(long, value_name = "X,Y", value_parser = parse_point, allow_hyphen_values = true)]
    target: Option<Point2<f64>>,
    /// The seed of the random start.
    #[arg(long, default_value_t = 1, value_name = "N")]
    seed: u64,
    /// Test from N random starts (seeds seed, seed+1, …) and print a tally.
    #[arg(long, default_value_t = 1, value_name = "N")]
    runs: u64,
    /// T, the maximum time of the run, in seconds of simulated time.
    #[arg(long, default_value_t = 30.0, value_name = "S")]
    max_run_time: f64,
    /// Print the robot's path (the monitor's poses) as CSV: a header line `x_mm,y_mm,heading_deg`, then one line per
    /// pose.
    #[arg(long)]
    path: bool,
}

/// Tests the controller from the starts the flags ask for and prints how each run went.
pub(crate) fn run(args: &TestArgs) -> Result<()> {
    let text = std::fs::read_to_string(&args.controller)
        .with_context(|| format!("cannot read {}", args.controller.display()))?;
    let controller = fuzzy::Controller::from_json(&text)
        .with_context(|| format!("{} is not a controller", args.controller.display()))?;
    let config = LearningConfig {
        max_run_time_s: args.max_run_time,
        ..LearningConfig::default()
    };
    let mut reached = 0;
    let mut fitness_sum = 0.0;
    for run in 0..args.runs {
        let seed = args.seed + run;
        let options = TestOptions {
            controller: controller.clone(),
            link: args.monitor.link(seed)?,
            start: args.start,
            ball: args.ball,
            target: args.target,
            seed,
            config: config.clone(),
        };
        let report = test_controller(&options)?;
        let start = report.start_pose;
        let fitness = report.fitness.map_or(0.0, |f| f.value);
        fitness_sum += fitness;
        if matches!(report.end, RunEnd::BallReached | RunEnd::TargetReached) {
            reached += 1;
        }
        println!(
            "{} from ({:.0}, {:.0}, {:.0}°), ball at ({:.0}, {:.0}): ended {}{} after {:.1} s, fitness {}",
            report.behaviour,
            start.position.x,
            start.position.y,
            start.heading.to_degrees(),
            report.ball_start.x,
            report.ball_start.y,
            report.end.name(),
            report.end_pose.map_or_else(String::new, |p| format!(
                " at ({:.0}, {:.0}, {:.0}°)",
                p.position.x,
                p.position.y,
                p.heading.to_degrees()
            )),
            report.fitness.map_or(0.0, |f| f.time_s),
            report.fitness.map_or_else(
                || "unknown (no detection)".to_owned(),
                |f| format!(
                    "{:.3} (distance {:.3} × angle {:.3} × time {:.3})",
                    f.value, f.distance_factor, f.angle_factor, f.time_factor
                )
            ),
        );
        if args.path {
            println!("x_mm,y_mm,heading_deg");
            for pose in &report.path {
                println!(
                    "{:.1},{:.1},{:.1}",
                    pose.position.x,
                    pose.position.y,
                    pose.heading.to_degrees()
                );
            }
        }
    }
    if args.runs > 1 {
        println!(
            "reached {reached} of {} starts within {} s; mean fitness {:.3}",
            args.runs,
            args.max_run_time,
            fitness_sum / args.runs as f64
        );
    }
    Ok(())
}
