//! `test`: a saved controller run from given or random starts, as the paper's Figs. 7, 9, 11 and 13, and with
//! `--plot` drawn on the pitch as those figures are.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use nalgebra::Point2;
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::{LearningConfig, TestOptions, TestReport, test_controller};
use robot_plots::{FigureFormat, TrajectoryFigure, draw_trajectory, title};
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
    /// Test from N random starts (seeds seed, seed+1, …) and print a tally (1 to 1 000 000).
    #[arg(long, default_value_t = 1, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
    runs: u64,
    /// T, the maximum time of the run, in seconds of simulated time.
    #[arg(long, default_value_t = 30.0, value_name = "S")]
    max_run_time: f64,
    /// Print the robot's path (the monitor's poses) as CSV: a header line `x_mm,y_mm,heading_deg`, then one line per
    /// pose.
    #[arg(long)]
    path: bool,
    /// Draw the run on the pitch into FILE (the monitor's path, start and end, the ball, the target): the paper's
    /// Figs. 7, 9, 11 and 13. With `--runs N` above 1, one figure per run, named after its seed: `fig.png` becomes
    /// `fig_seed1.png`, `fig_seed2.png`, … An existing file is never overwritten; FILE must end in the format's
    /// extension (`.png` or `.svg`).
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// The format of the `--plot` figure: png (a bitmap) or svg (vector, for papers; the text is left to the
    /// viewer's sans-serif font).
    #[arg(long, default_value_t = FigureFormat::Png, value_name = "FORMAT", value_parser = parse_format, requires = "plot")]
    format: FigureFormat,
    /// Print the test as one JSON document instead of text, for scripts: every run (its seed, start, ball, end, time
    /// and fitness; its path with `--path`, its figure with `--plot`) and the tally (docs/robot-client.md gives the
    /// shape).
    #[arg(long)]
    json: bool,
}

/// Parses `png` or `svg`.
pub(crate) fn parse_format(text: &str) -> Result<FigureFormat, String> {
    text.parse()
}

/// The figure files of `--plot FILE`: FILE itself for one run, else FILE with `_seed<S>` before its extension for
/// each run's seed; refused when FILE does not end in the format's extension, its directory is missing, or any of
/// them exists (checked before the runs, which take time).
fn figure_files(file: &Path, format: FigureFormat, seeds: &[u64]) -> Result<Vec<PathBuf>> {
    let ext = format.extension();
    let stem = match (file.file_stem(), file.extension()) {
        (Some(stem), Some(found)) if found.eq_ignore_ascii_case(ext) => stem.to_owned(),
        _ => bail!(
            "--plot {}: the file name must end in .{ext} for --format {format} (the other format: --format {})",
            file.display(),
            match format {
                FigureFormat::Png => "svg",
                FigureFormat::Svg => "png",
            }
        ),
    };
    let files: Vec<PathBuf> = if let [_] = seeds {
        vec![file.to_owned()]
    } else {
        seeds
            .iter()
            .map(|seed| {
                let mut name = stem.clone();
                name.push(format!("_seed{seed}.{ext}"));
                file.with_file_name(name)
            })
            .collect()
    };
    let dir = match file.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        bail!(
            "--plot {}: the directory {} does not exist",
            file.display(),
            dir.display()
        );
    }
    for path in &files {
        if path.exists() {
            bail!(
                "refusing to overwrite {}: it exists (remove it or choose another --plot name)",
                path.display()
            );
        }
    }
    Ok(files)
}

/// The figure of one test run: the monitor's path from the start, the ball (where it was placed and, for
/// ball-chasing, where the monitor saw it at the end) and position-reaching's target.
fn test_figure(report: &TestReport, target: Point2<f64>, seed: u64) -> TrajectoryFigure<'_> {
    let behaviour = report.behaviour;
    let outcome = match report.fitness {
        Some(f) => format!("after {:.1} s, f = {:.3}", f.time_s, f.value),
        None => "fitness unknown (no detection at the end)".to_owned(),
    };
    let caption = format!(
        "{}: test, seed {seed} — {} {outcome}",
        title(behaviour),
        report.end.name().replace('_', " ")
    );
    let goal = match behaviour {
        LearnedBehaviour::BallChasing => report.goal,
        LearnedBehaviour::PositionReaching => Some(report.goal.unwrap_or(target)),
    };
    let ball = match (behaviour, report.goal) {
        (LearnedBehaviour::BallChasing, Some(end)) => vec![report.ball_start, end],
        _ => vec![report.ball_start],
    };
    TrajectoryFigure {
        pitch: &report.pitch,
        caption,
        behaviour,
        // The start, then the monitor's path: the figure draws it from the start in 40 mm steps.
        robot: std::iter::once(report.start_pose)
            .chain(report.path.iter().copied())
            .collect(),
        truth: false,
        start: Some(report.start_pose),
        // Where the monitor scored the end; without that detection, where it last saw the robot.
        end: report
            .end_pose
            .or_else(|| report.path.last().copied())
            .unwrap_or(report.start_pose),
        ball,
        goal,
    }
}

/// Tests the controller from the starts the flags ask for and prints how each run went.
pub(crate) fn run(args: &TestArgs) -> Result<()> {
    let text = robot_client::read_bounded(&args.controller, "a controller file")?;
    let controller = fuzzy::Controller::from_json(&text)
        .with_context(|| format!("{} is not a controller", args.controller.display()))?;
    let config = LearningConfig {
        max_run_time_s: args.max_run_time,
        ..LearningConfig::default()
    };
    config.validate().context("--max-run-time")?;
    let seeds: Vec<u64> = (0..args.runs).map(|run| args.seed + run).collect();
    let figures = match &args.plot {
        Some(file) => Some(figure_files(file, args.format, &seeds)?),
        None => None,
    };
    let target = args.target.unwrap_or(config.targets[0]);
    let mut reached = 0;
    let mut fitness_sum = 0.0;
    let mut runs = Vec::new();
    let mut behaviour = None;
    for (run, &seed) in seeds.iter().enumerate() {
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
        if report.end.reached_goal() {
            reached += 1;
        }
        behaviour.get_or_insert(report.behaviour);
        let figure = match &figures {
            Some(files) => {
                let file = &files[run];
                // Checked again just before drawing: another program may have written it meanwhile.
                if file.exists() {
                    bail!("refusing to overwrite {}: it exists", file.display());
                }
                draw_trajectory(file, &test_figure(&report, target, seed), args.format)?;
                Some(file)
            }
            None => None,
        };
        if args.json {
            runs.push(run_json(&report, seed, args.path, figure));
            continue;
        }
        outln!(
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
            outln!("x_mm,y_mm,heading_deg");
            for pose in &report.path {
                outln!(
                    "{:.1},{:.1},{:.1}",
                    pose.position.x,
                    pose.position.y,
                    pose.heading.to_degrees()
                );
            }
        }
        if let Some(file) = figure {
            outln!("wrote {}", file.display());
        }
    }
    if args.json {
        let document = serde_json::json!({
            "controller": args.controller,
            "behaviour": behaviour.map(|b| b.to_string()),
            "max_run_time_s": args.max_run_time,
            "starts": args.runs,
            "reached": reached,
            "mean_fitness": fitness_sum / args.runs as f64,
            "runs": runs,
        });
        outln!("{}", serde_json::to_string_pretty(&document)?);
    } else if args.runs > 1 {
        outln!(
            "reached {reached} of {} starts within {} s; mean fitness {:.3}",
            args.runs,
            args.max_run_time,
            fitness_sum / args.runs as f64
        );
    }
    Ok(())
}

/// A pose as JSON: millimetres and degrees, as the text prints it.
fn pose_json(pose: &Pose) -> serde_json::Value {
    serde_json::json!({
        "x_mm": pose.position.x,
        "y_mm": pose.position.y,
        "heading_deg": pose.heading.to_degrees(),
    })
}

/// One run of `test --json`: its seed, start, ball, goal (the ball at the end, or the target), how and where it ended, its time and fitness (`null` without a
/// detection at its end), its path with `--path`, and its figure with `--plot`.
fn run_json(
    report: &TestReport,
    seed: u64,
    with_path: bool,
    figure: Option<&PathBuf>,
) -> serde_json::Value {
    let mut run = serde_json::json!({
        "seed": seed,
        "behaviour": report.behaviour.to_string(),
        "start": pose_json(&report.start_pose),
        "ball": { "x_mm": report.ball_start.x, "y_mm": report.ball_start.y },
        "goal": report.goal.map(|g| serde_json::json!({ "x_mm": g.x, "y_mm": g.y })),
        "end": report.end.name(),
        "end_pose": report.end_pose.as_ref().map(pose_json),
        "fitness": report.fitness.map(|f| serde_json::json!({
            "value": f.value,
            "distance_factor": f.distance_factor,
            "angle_factor": f.angle_factor,
            "time_factor": f.time_factor,
            "time_s": f.time_s,
        })),
    });
    if with_path {
        run["path"] = report.path.iter().map(pose_json).collect();
    }
    if let Some(figure) = figure {
        run["figure"] = serde_json::json!(figure);
    }
    run
}
