//! The fitness of one behaviour per generation: the mean with a band of ± one standard deviation, and the best
//! of each generation (the paper's Figs. 6, 8, 10, 12).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;
use robot_client::layers::behaviour::LearnedBehaviour;

use crate::chart::{GenerationAxes, draw_legend, generation_chart};
use crate::error::PlotError;
use crate::figure::{Figure, FigureFormat, save, title};

/// One generation's fitness statistics.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitnessPoint {
    /// The generation's number.
    pub generation: usize,
    /// The mean fitness.
    pub mean: f64,
    /// The fitness's standard deviation.
    pub std_dev: f64,
    /// The best fitness.
    pub max: f64,
}

/// One behaviour's fitness per generation, as plain data: what the review draws from a log's generations.
#[derive(Debug, Clone, PartialEq)]
pub struct FitnessCurve {
    /// The behaviour that learned.
    pub behaviour: LearnedBehaviour,
    /// Its closed generations, in order.
    pub generations: Vec<FitnessPoint>,
}

/// The outline of a mean ± one standard deviation band over generations, clamped to fitness's [0, 1]: the upper
/// edge forwards, then the lower edge back.
pub fn std_band(points: &[(i32, f64, f64)]) -> Vec<(i32, f64)> {
    let upper = points
        .iter()
        .map(|&(g, mean, std)| (g, (mean + std).min(1.0)));
    let lower = points
        .iter()
        .rev()
        .map(|&(g, mean, std)| (g, (mean - std).max(0.0)));
    upper.chain(lower).collect()
}

/// Draws a fitness figure into the file `path` in `format` (an existing file is replaced).
///
/// # Errors
///
/// [`PlotError::Plot`] when the figure cannot be drawn or saved.
pub fn draw_fitness(
    path: &Path,
    curve: &FitnessCurve,
    format: FigureFormat,
) -> Result<(), PlotError> {
    save(path, format, curve)
}

impl Figure for FitnessCurve {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let behaviour = self.behaviour;
        let generations = &self.generations;
        let last = generations.last().map_or(1, |g| g.generation as i32).max(1);
        let caption = format!(
            "{}: fitness per generation (mean ± 1 std)",
            title(behaviour)
        );
        let axes = GenerationAxes {
            caption: &caption,
            caption_size: 28,
            margin: 20,
            x_label_area: 55,
            y_label_area: 70,
            y_desc: "fitness f (dimensionless, 0–1)",
            label_size: 16,
            axis_desc_size: 18,
        };
        let mut chart = generation_chart(root, last, &axes)?;
        let band_colour = RGBColor(70, 110, 200);
        let band: Vec<_> = generations
            .iter()
            .map(|g| (g.generation as i32, g.mean, g.std_dev))
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                std_band(&band),
                band_colour.mix(0.25).filled(),
            )))?
            .label("mean ± 1 std")
            .legend(move |(x, y)| {
                Rectangle::new(
                    [(x, y - 6), (x + 24, y + 6)],
                    band_colour.mix(0.25).filled(),
                )
            });
        chart
            .draw_series(LineSeries::new(
                generations.iter().map(|g| (g.generation as i32, g.mean)),
                band_colour.stroke_width(3),
            ))?
            .label("mean")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], band_colour.stroke_width(3))
            });
        let best = RGBColor(200, 60, 40);
        chart
            .draw_series(LineSeries::new(
                generations.iter().map(|g| (g.generation as i32, g.max)),
                best.stroke_width(1),
            ))?
            .label("best (max)")
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 24, y)], best.stroke_width(1))
            });
        draw_legend(&mut chart, 16, SeriesLabelPosition::UpperLeft)
    }
}
