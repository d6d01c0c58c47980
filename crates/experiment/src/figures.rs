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
use robot_log::schema::PoseMm;
use robot_plots::{
    FONT, FigureFormat, GenerationAxes, PlotError, TrajectoryFigure, draw_legend, draw_trajectory,
    generation_chart, register_font, run_caption, std_band, title,
};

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

pub(crate) fn figure_error(path: &Path, reason: &dyn std::fmt::Display) -> ExperimentError {
    ExperimentError::Figure(PlotError::Plot {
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
            let series: Vec<Series> = config
                .methods
                .iter()
                .map(|&method| Series {
                    label: method.label().to_owned(),
                    colour: colour(method),
                    curves: curves(&results.cell(c, behaviour, method)),
                })
                .filter(|series| !series.curves.mean.is_empty())
                .collect();
            let path = dir.join(format!("fitness_{}_{behaviour}.png", condition.name()));
            let title = format!(
                "{}, {} ({} seeds)",
                title(behaviour),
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

/// One line of a fitness figure: a method's, or a condition's.
pub(crate) struct Series {
    /// The legend's label.
    pub(crate) label: String,
    /// The line's colour.
    pub(crate) colour: RGBColor,
    /// Its values per generation across seeds.
    pub(crate) curves: Curves,
}

/// Two panels: above, each series' mean fitness per generation (mean across seeds ± one std band); below, the
/// best fitness so far (likewise).
pub(crate) fn fitness_figure(
    path: &Path,
    title: &str,
    series: &[Series],
) -> Result<(), ExperimentError> {
    let error = |e: &dyn std::fmt::Display| figure_error(path, e);
    let root = BitMapBackend::new(path, SIZE).into_drawing_area();
    root.fill(&WHITE).map_err(|e| error(&e))?;
    let root = root.titled(title, (FONT, 24)).map_err(|e| error(&e))?;
    let (upper, lower) = root.split_vertically(SIZE.1 / 2 - 20);
    let last = series
        .iter()
        .map(|series| series.curves.mean.len())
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
        let axes = GenerationAxes {
            caption,
            caption_size: 18,
            margin: 12,
            x_label_area: 40,
            y_label_area: 60,
            y_desc: "fitness f (0–1)",
            label_size: 14,
            axis_desc_size: 15,
        };
        let mut chart = generation_chart(area, last, &axes).map_err(|e| error(&e))?;
        for Series {
            label,
            colour: c,
            curves,
        } in series
        {
            let points = if best_so_far {
                &curves.best_so_far
            } else {
                &curves.mean
            };
            let c = *c;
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
                .label(label.as_str())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(3))
                });
        }
        // One legend, in the lower panel's lower right, which the rising best-so-far curves leave free.
        if best_so_far {
            draw_legend(&mut chart, 14, SeriesLabelPosition::LowerRight).map_err(|e| error(&e))?;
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
        // The start, then the monitor's path: the figure draws it from the start in 40 mm steps.
        robot: std::iter::once(report.start_pose)
            .chain(report.path.iter().copied())
            .collect(),
        truth: false,
        // As the log rounds them, so that a test draws like a logged run.
        start: Some(PoseMm::from(report.start_pose).to_pose()),
        end: PoseMm::from(end_pose).to_pose(),
        // The ball where it was placed, and for ball-chasing where the monitor saw it at the end.
        ball: match outcome.behaviour {
            LearnedBehaviour::BallChasing => vec![report.ball_start, goal],
            LearnedBehaviour::PositionReaching => vec![report.ball_start],
        },
        goal: Some(goal),
    };
    draw_trajectory(path, &figure, FigureFormat::Png)?;
    Ok(true)
}
