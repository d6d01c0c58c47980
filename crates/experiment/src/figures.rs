//! The experiment's PNG figures, after the paper's: per condition and behaviour, every method's fitness per
//! generation with a ± one standard deviation band across seeds (Figs. 6, 8, 10, 12), and a test run of the
//! paper GA's best controller on the pitch (Figs. 7, 11).
//!
//! Both use the review's plotting stack (plotters with the embedded DejaVu Sans); the trajectory is the review's
//! own [`TrajectoryFigure`], so a test looks exactly like a logged run.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use crate::config::Method;
use crate::error::ExperimentError;
use crate::outcome::{BehaviourOutcome, ExperimentResults};
use crate::report::{Curves, curves};
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_log::LogError;
use robot_log::plots::{
    FONT, TrajectoryFigure, draw_trajectory, register_font, run_caption, std_band, thinned,
};
use robot_log::write::PoseMm;

/// The fitness figure's size, in pixels: two panels, one above the other.
const SIZE: (u32, u32) = (760, 720);

fn colour(method: Method) -> RGBColor {
    match method {
        Method::Ga => RGBColor(40, 90, 200),
        Method::GaTournament => RGBColor(30, 150, 70),
        Method::RandomSearch => RGBColor(230, 120, 20),
        Method::HandWritten => RGBColor(190, 30, 40),
    }
}

/// The trajectory keeps a monitor pose only once the robot is this far from the last kept one, in mm.
const PATH_STEP_MM: f64 = 40.0;

fn figure_error(path: &Path, reason: &dyn std::fmt::Display) -> ExperimentError {
    ExperimentError::Figure(LogError::Plot {
        path: path.to_owned(),
        reason: reason.to_string(),
    })
}

/// Writes every figure of `results` into `dir`; returns the files written.
pub(crate) fn write_figures(
    results: &ExperimentResults,
    dir: &Path,
) -> Result<Vec<PathBuf>, ExperimentError> {
    register_font();
    std::fs::create_dir_all(dir).map_err(|error| ExperimentError::io(dir, error))?;
    let mut written = Vec::new();
    let config = &results.config;
    for (c, condition) in config.conditions().iter().enumerate() {
        for behaviour in results.behaviours_of(c) {
            let series: Vec<(Method, Curves)> = config
                .methods
                .iter()
                .map(|&method| (method, curves(&results.cell(c, behaviour, method))))
                .filter(|(_, curves)| !curves.mean.is_empty())
                .collect();
            let path = dir.join(format!("fitness_{}_{behaviour}.png", condition.name()));
            let title = format!(
                "{}, {} ({} seeds)",
                behaviour_title(behaviour),
                condition.title(),
                config.seeds
            );
            fitness_figure(&path, &title, &series)?;
            written.push(path);
            // The paper GA's best controller (the seed whose controller reached most test starts), else the first
            // method's.
            let method = if config.methods.contains(&Method::Ga) {
                Method::Ga
            } else {
                config.methods[0]
            };
            let cell = results.cell(c, behaviour, method);
            let best = cell.iter().enumerate().max_by(|(i, a), (j, b)| {
                a.1.test_successes.cmp(&b.1.test_successes).then(j.cmp(i))
            });
            if let Some((_, (_, outcome))) = best {
                let path = dir.join(format!("trajectory_{}_{behaviour}.png", condition.name()));
                if trajectory_figure(results, outcome, &path)? {
                    written.push(path);
                }
            }
        }
    }
    Ok(written)
}

fn behaviour_title(behaviour: LearnedBehaviour) -> &'static str {
    match behaviour {
        LearnedBehaviour::BallChasing => "Ball-chasing",
        LearnedBehaviour::PositionReaching => "Position-reaching",
    }
}

/// Two panels: above, each method's mean fitness per generation (mean across seeds ± one std band); below, the
/// best fitness so far (likewise).
fn fitness_figure(
    path: &Path,
    title: &str,
    series: &[(Method, Curves)],
) -> Result<(), ExperimentError> {
    let error = |e: &dyn std::fmt::Display| figure_error(path, e);
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| error(&e))?;
    let root = root.titled(title, (FONT, 24)).map_err(|e| error(&e))?;
    let (upper, lower) = root.split_vertically(SIZE.1 / 2 - 20);
    let last = series
        .iter()
        .map(|(_, c)| c.mean.len())
        .max()
        .unwrap_or(1)
        .saturating_sub(1)
        .max(1) as i32;
    for (area, caption, best_so_far) in [
        (
            &upper,
            "mean fitness of the generation (mean ± 1 std across seeds)",
            false,
        ),
        (
            &lower,
            "best fitness so far (mean ± 1 std across seeds)",
            true,
        ),
    ] {
        let mut chart = ChartBuilder::on(area)
            .caption(caption, (FONT, 18))
            .margin(12)
            .x_label_area_size(40)
            .y_label_area_size(60)
            .build_cartesian_2d(0..last, 0.0..1.0)
            .map_err(|e| error(&e))?;
        chart
            .configure_mesh()
            .x_labels((last as usize + 1).min(16))
            .light_line_style(WHITE)
            .x_desc("generation")
            .y_desc("fitness f (0–1)")
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .draw()
            .map_err(|e| error(&e))?;
        for (method, curves) in series {
            let points = if best_so_far {
                &curves.best_so_far
            } else {
                &curves.mean
            };
            let c = colour(*method);
            let band: Vec<_> = points
                .iter()
                .enumerate()
                .map(|(g, &(m, s))| (g as i32, m, s))
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(
                    std_band(&band),
                    c.mix(0.15).filled(),
                )))
                .map_err(|e| error(&e))?;
            chart
                .draw_series(LineSeries::new(
                    points.iter().enumerate().map(|(g, (m, _))| (g as i32, *m)),
                    c.stroke_width(3),
                ))
                .map_err(|e| error(&e))?
                .label(method.label())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                });
        }
        // One legend, in the lower panel's lower right, which the rising best-so-far curves leave free.
        if best_so_far {
            chart
                .configure_series_labels()
                .label_font((FONT, 14))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .position(SeriesLabelPosition::LowerRight)
                .draw()
                .map_err(|e| error(&e))?;
        }
    }
    root.present().map_err(|e| error(&e))
}

/// The first test run of `outcome`'s controller, drawn as the review draws a logged run; `false` when the monitor
/// could not score that run (nothing drawn).
fn trajectory_figure(
    results: &ExperimentResults,
    outcome: &BehaviourOutcome,
    path: &Path,
) -> Result<bool, ExperimentError> {
    let report = &outcome.first_test;
    let (Some(end_pose), Some(goal), Some(fitness)) =
        (report.end_pose, report.goal, report.fitness)
    else {
        return Ok(false);
    };
    let (generation, individual) = outcome
        .history
        .iter()
        .filter(|s| s.max == outcome.best_fitness)
        .map(|s| (s.generation, s.best_index))
        .next()
        .unwrap_or((0, 0));
    let figure = TrajectoryFigure {
        pitch: &results.config.world.pitch,
        caption: run_caption(
            outcome.behaviour,
            generation,
            individual,
            fitness.value,
            report.end.name(),
        ),
        behaviour: outcome.behaviour,
        robot: thinned(report.start_pose, &report.path, PATH_STEP_MM),
        truth: false,
        // As the log rounds them, so that a test draws like a logged run.
        start: Some(PoseMm::from(report.start_pose).to_pose()),
        end: PoseMm::from(end_pose).to_pose(),
        // The ball where it was placed, and for ball-chasing where the monitor saw it at the end.
        ball: match outcome.behaviour {
            LearnedBehaviour::BallChasing => vec![report.ball_start, goal],
            LearnedBehaviour::PositionReaching => vec![report.ball_start],
        },
        goal,
    };
    draw_trajectory(path, &figure)?;
    Ok(true)
}

#[cfg(test)]
mod tests {
    use nalgebra::Point2;

    use super::*;
    use sim::Pose;

    fn pose(x: f64, y: f64) -> Pose {
        Pose {
            position: Point2::new(x, y),
            heading: 0.0,
        }
    }

    #[test]
    fn a_zigzag_on_the_spot_is_thinned_away_and_the_walk_kept() {
        let jitter = [pose(5.0, 0.0), pose(-6.0, 3.0), pose(4.0, -5.0)];
        let walk = [
            pose(50.0, 0.0),
            pose(60.0, 0.0),
            pose(100.0, 0.0),
            pose(110.0, 2.0),
        ];
        let path: Vec<Pose> = jitter.iter().chain(&walk).copied().collect();
        let kept: Vec<f64> = thinned(pose(0.0, 0.0), &path, 40.0)
            .iter()
            .map(|p| p.position.x)
            .collect();
        assert_eq!(kept, [0.0, 50.0, 100.0, 110.0]);
        assert_eq!(thinned(pose(1.0, 1.0), &[], 40.0), [pose(1.0, 1.0)]);
    }
}
