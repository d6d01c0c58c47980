//! The review's figures: what a log holds, handed to `robot-plots` as plain data (each behaviour's fitness per
//! generation, a run's trajectory on the pitch), under the file names `review --plots` writes.

use std::path::{Path, PathBuf};

use nalgebra::Point2;
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_log::schema::{PoseMm, RunMessage};
use robot_plots::{
    FigureFormat, FitnessCurve, FitnessPoint, TrajectoryFigure, draw_fitness, draw_trajectory,
    run_caption,
};

use crate::choice::RunChoice;
use crate::error::ReviewError;
use crate::review::Review;

/// Writes the figures of `review` into `dir` as PNGs: [`write_plots_as`] in [`FigureFormat::Png`].
///
/// # Errors
///
/// As [`write_plots_as`].
pub fn write_plots(
    review: &Review,
    dir: &Path,
    choices: &[RunChoice],
) -> Result<Vec<PathBuf>, ReviewError> {
    write_plots_as(review, dir, choices, FigureFormat::Png)
}

/// Writes the figures of `review` into `dir` (created if missing) in `format` (`EXT` its extension):
/// `fitness_<behaviour>.EXT` for each behaviour with a closed generation, and
/// `trajectory_<behaviour>[_g<G>_i<I>].EXT` for each chosen run (by default each behaviour's best individual of its
/// last generation, its last run). Returns the files written.
///
/// # Errors
///
/// [`ReviewError::Io`] when the directory cannot be created, [`ReviewError::Figure`] when a figure cannot be drawn or
/// saved, [`ReviewError::Plot`] when a chosen run is not in the log or its path was not kept (see [`Review::paths`]).
pub fn write_plots_as(
    review: &Review,
    dir: &Path,
    choices: &[RunChoice],
    format: FigureFormat,
) -> Result<Vec<PathBuf>, ReviewError> {
    std::fs::create_dir_all(dir).map_err(|error| ReviewError::io(dir, error))?;
    let ext = format.extension();
    let mut written = Vec::new();
    for behaviour in review.behaviours() {
        if !review.generations_of(behaviour).is_empty() {
            let path = dir.join(format!("fitness_{behaviour}.{ext}"));
            draw_fitness(&path, &fitness_curve(review, behaviour), format)?;
            written.push(path);
        }
    }
    let mut runs: Vec<(PathBuf, &RunMessage)> = Vec::new();
    if choices.is_empty() {
        for behaviour in review.behaviours() {
            if let Some(run) = review.default_run(behaviour) {
                runs.push((dir.join(format!("trajectory_{behaviour}.{ext}")), run));
            }
        }
    } else {
        for choice in choices {
            let path = dir.join(format!(
                "trajectory_{}_g{}_i{}.{ext}",
                choice.behaviour, choice.generation, choice.individual
            ));
            let run = review.chosen_run(*choice)?;
            if review.path(run).is_none() {
                return Err(ReviewError::Plot {
                    path,
                    reason: format!(
                        "the review kept no path of {} generation {} individual {}: read the log with \
                         `Review::read_for` and this run",
                        choice.behaviour, choice.generation, choice.individual
                    ),
                });
            }
            runs.push((path, run));
        }
    }
    for (path, run) in runs {
        trajectory_figure(review, run, &path, format)?;
        written.push(path);
    }
    Ok(written)
}

/// The fitness per generation of `behaviour` in `review`, as the plots take it.
#[must_use]
pub fn fitness_curve(review: &Review, behaviour: LearnedBehaviour) -> FitnessCurve {
    FitnessCurve {
        behaviour,
        generations: review
            .generations_of(behaviour)
            .into_iter()
            .map(|g| FitnessPoint {
                generation: g.generation,
                mean: g.mean,
                std_dev: g.std_dev,
                max: g.max,
            })
            .collect(),
    }
}

/// A logged run's trajectory from the review: the true path where the log has it, else the monitor's.
fn trajectory_figure(
    review: &Review,
    run: &RunMessage,
    path: &Path,
    format: FigureFormat,
) -> Result<(), ReviewError> {
    let behaviour: LearnedBehaviour =
        run.behaviour
            .parse()
            .map_err(|reason: String| ReviewError::Plot {
                path: path.to_owned(),
                reason,
            })?;
    let trajectory = review.trajectory(run);
    let figure = TrajectoryFigure {
        pitch: &review.pitch,
        caption: run_caption(
            behaviour,
            run.generation,
            run.individual,
            run.fitness.value,
            &run.end,
        ),
        behaviour,
        robot: trajectory.robot,
        truth: trajectory.truth,
        start: run.start_pose.map(PoseMm::to_pose),
        end: run.end_pose.to_pose(),
        ball: trajectory.ball,
        goal: Some(Point2::new(run.goal.x_mm, run.goal.y_mm)),
    };
    Ok(draw_trajectory(path, &figure, format)?)
}
