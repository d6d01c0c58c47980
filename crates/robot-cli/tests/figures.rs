//! The figures the binary writes: `test --plot` draws a test run on the pitch as PNG or SVG, one file per run, and
//! never overwrites a file; `review --plots --format svg` writes the review's figures as SVG.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

mod common;

/// The robot's path colour in robot-log's trajectory figure.
const ROBOT: [u8; 3] = [30, 80, 200];

/// A small learning (one generation of two, 2 s runs, fixed seed) with its log, learned once for every test here.
fn learned() -> &'static Path {
    static DIR: OnceLock<PathBuf> = OnceLock::new();
    DIR.get_or_init(|| {
        let dir = std::env::temp_dir().join(format!("robot-cli-figures-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        common::small_learning(&dir, &["--seed", "7", "--max-run-time", "2"]);
        dir
    })
}

/// A fresh directory for one test's figures.
fn figures_dir(name: &str) -> PathBuf {
    let dir = learned().join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// `robot-client test` of the learned position-reaching controller from a fixed start, with `args`.
fn test_run(args: &[&str]) -> Output {
    let controller = learned().join("position_reaching/gen-000.json");
    Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .arg("test")
        .arg(controller)
        .args(["--in-process", "--max-run-time", "3"])
        .args(["--start", "-1000,-500,-90"])
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the binary runs")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// Checks that `svg` is one whole SVG document holding polylines in the robot's colour and the caption `title`.
fn assert_svg(svg: &str, title: &str) {
    assert!(svg.starts_with("<svg "), "{}", &svg[..svg.len().min(80)]);
    assert!(svg.trim_end().ends_with("</svg>"));
    assert!(svg.contains("<polyline"), "lines are drawn");
    assert!(svg.contains(title), "the caption is text: {title}");
}

#[test]
fn test_plot_writes_a_png_of_the_run_on_the_pitch() {
    let file = figures_dir("png").join("test.png");
    let output = test_run(&["--plot", file.to_str().unwrap()]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    assert!(
        text(&output.stdout).contains(&format!("wrote {}", file.display())),
        "{}",
        text(&output.stdout)
    );
    let image = image::open(&file).expect("a PNG").to_rgb8();
    assert_eq!(image.dimensions(), (1000, 720));
    let inked = image.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    assert!(inked > 10_000, "not blank: {inked} pixels drawn");
    let robot = image.pixels().filter(|p| p.0 == ROBOT).count();
    assert!(robot > 100, "the robot's path and start: {robot} pixels");
}

#[test]
fn test_plot_writes_an_svg_titled_with_the_behaviour_end_and_fitness() {
    let file = figures_dir("svg").join("test.svg");
    let output = test_run(&["--format", "svg", "--plot", file.to_str().unwrap()]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let stdout = text(&output.stdout);
    // The summary line says how the run ended; the caption says the same in words, with the fitness.
    let end = ["target_reached", "timed_out", "obstacle"]
        .into_iter()
        .find(|end| stdout.contains(&format!("ended {end}")))
        .expect("an end");
    let svg = std::fs::read_to_string(&file).unwrap();
    assert_svg(&svg, "Position-reaching: test, seed 1");
    assert!(svg.contains(&end.replace('_', " ")), "the end in the title");
    assert!(svg.contains("f = "), "the fitness in the title");
    assert!(svg.contains("target"), "the target in the legend");
}

#[test]
fn test_plot_with_several_runs_writes_one_figure_per_seed() {
    let dir = figures_dir("runs");
    let file = dir.join("fig.png");
    let output = test_run(&[
        "--runs",
        "2",
        "--seed",
        "5",
        "--plot",
        file.to_str().unwrap(),
    ]);
    assert!(output.status.success(), "{}", text(&output.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["fig_seed5.png", "fig_seed6.png"]);
    let a = std::fs::read(dir.join("fig_seed5.png")).unwrap();
    let b = std::fs::read(dir.join("fig_seed6.png")).unwrap();
    assert_ne!(a, b, "two runs, two figures");
}

#[test]
fn test_plot_refuses_an_existing_file_before_running() {
    let dir = figures_dir("existing");
    let file = dir.join("kept.png");
    std::fs::write(&file, "a file of the user's").unwrap();
    let output = test_run(&["--plot", file.to_str().unwrap()]);
    assert!(!output.status.success());
    let stderr = text(&output.stderr);
    assert!(
        stderr.starts_with("error: refusing to overwrite"),
        "{stderr}"
    );
    assert!(
        stderr.contains(file.to_str().unwrap()),
        "names the file: {stderr}"
    );
    assert!(!stderr.contains("backtrace"), "{stderr}");
    assert_eq!(text(&output.stdout), "", "no run was made");
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        "a file of the user's"
    );
    // With several runs, any one existing figure is refused.
    let taken = dir.join("fig_seed2.png");
    std::fs::write(&taken, "taken").unwrap();
    let output = test_run(&[
        "--runs",
        "3",
        "--plot",
        dir.join("fig.png").to_str().unwrap(),
    ]);
    assert!(!output.status.success());
    assert!(
        text(&output.stderr).contains("fig_seed2.png"),
        "{}",
        text(&output.stderr)
    );
    assert!(!dir.join("fig_seed1.png").exists(), "nothing drawn");
}

#[test]
fn test_plot_refuses_a_file_name_of_the_other_format() {
    let file = figures_dir("extension").join("test.svg");
    let output = test_run(&["--plot", file.to_str().unwrap()]);
    assert!(!output.status.success());
    let stderr = text(&output.stderr);
    assert!(
        stderr.contains("test.svg") && stderr.contains("--format svg"),
        "{stderr}"
    );
    assert!(!file.exists());
}

#[test]
fn review_plots_as_svg_writes_svg_figures() {
    let dir = figures_dir("review");
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .arg("review")
        .arg(learned().join("log.mcap"))
        .args(["--plots", dir.to_str().unwrap(), "--format", "svg"])
        .output()
        .expect("the binary runs");
    assert!(output.status.success(), "{}", text(&output.stderr));
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|entry| entry.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "fitness_ball_chasing.svg",
            "fitness_position_reaching.svg",
            "trajectory_ball_chasing.svg",
            "trajectory_position_reaching.svg"
        ]
    );
    for name in &names {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap();
        let title = if name.contains("ball_chasing") {
            "Ball-chasing: "
        } else {
            "Position-reaching: "
        };
        assert_svg(&svg, title);
    }
}

/// `review --run` draws a run that need not be a default one: the streamed review keeps the path of each run
/// chosen (a run whose path it did not keep is refused, not drawn empty).
#[test]
fn review_plots_a_chosen_run() {
    let dir = figures_dir("review-run");
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .arg("review")
        .arg(learned().join("log.mcap"))
        .args([
            "--plots",
            dir.to_str().unwrap(),
            "--run",
            "ball-chasing:0:1",
        ])
        .output()
        .expect("the binary runs");
    assert!(output.status.success(), "{}", text(&output.stderr));
    assert!(dir.join("trajectory_ball_chasing_g0_i1.png").exists());
}

/// `review --run` of a run the log does not hold is an error naming the run and the runs the log holds, with
/// `--plots` or without (where it was once taken silently), and nothing is drawn.
#[test]
fn review_refuses_a_run_that_is_not_in_the_log() {
    let dir = figures_dir("review-missing-run");
    let log = learned().join("log.mcap");
    for plots in [false, true] {
        let mut command = Command::new(env!("CARGO_BIN_EXE_robot-client"));
        command
            .arg("review")
            .arg(&log)
            .args(["--run", "ball-chasing:5:0"]);
        if plots {
            command.arg("--plots").arg(&dir);
        }
        let output = command.output().expect("the binary runs");
        assert!(!output.status.success(), "refused (--plots {plots})");
        assert_eq!(
            text(&output.stderr).trim_end(),
            format!(
                "error: run ball_chasing:5:0 is not in {}: it holds runs ball_chasing:0:0..=1 and \
                 position_reaching:0:0..=1",
                log.display()
            ),
            "--plots {plots}"
        );
    }
    assert_eq!(std::fs::read_dir(&dir).unwrap().count(), 0, "nothing drawn");
}
