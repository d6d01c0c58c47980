//! The chart pieces every figure shares: a fitness-per-generation chart and the legend box, so the review's and
//! the experiment's figures are drawn alike.

use plotters::coord::Shift;
use plotters::coord::types::{RangedCoordf64, RangedCoordi32};
use plotters::element::MultiLineText;
use plotters::prelude::*;

use crate::figure::FONT;

/// The layout of a fitness-per-generation chart: its caption, its y-axis description and its text sizes (pixels).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GenerationAxes<'a> {
    /// The chart's caption.
    pub caption: &'a str,
    /// The caption's font size.
    pub caption_size: u32,
    /// The margin around the chart.
    pub margin: u32,
    /// The height of the x axis' label area.
    pub x_label_area: u32,
    /// The width of the y axis' label area.
    pub y_label_area: u32,
    /// What the y axis shows.
    pub y_desc: &'a str,
    /// The tick labels' font size.
    pub label_size: u32,
    /// The axis descriptions' font size.
    pub axis_desc_size: u32,
}

/// A chart of fitness (0–1) against the generation (0 to `last`).
pub type GenerationChart<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<RangedCoordi32, RangedCoordf64>>;

/// Builds a fitness-per-generation chart on `area`, with its mesh drawn (at most 16 generation labels).
///
/// # Errors
///
/// The drawing backend's error.
pub fn generation_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    last: i32,
    axes: &GenerationAxes<'_>,
) -> Result<GenerationChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
    let mut chart = ChartBuilder::on(area)
        .caption(axes.caption, (FONT, f64::from(axes.caption_size)))
        .margin(axes.margin)
        .x_label_area_size(axes.x_label_area)
        .y_label_area_size(axes.y_label_area)
        .build_cartesian_2d(0..last, 0.0..1.0)?;
    chart
        .configure_mesh()
        .x_labels((last as usize + 1).min(16))
        .light_line_style(WHITE)
        .x_desc("generation")
        .y_desc(axes.y_desc)
        .label_style((FONT, f64::from(axes.label_size)))
        .axis_desc_style((FONT, f64::from(axes.axis_desc_size)))
        .draw()?;
    Ok(chart)
}

/// The width of a legend entry's symbol, left of its label (pixels).
const LEGEND_SYMBOL: i32 = 30;
/// The margin inside a legend's box, around its entries (pixels).
const LEGEND_MARGIN: i32 = 10;

/// Draws the legend of `chart`'s labelled series in a white, black-bordered box at `position`.
///
/// # Errors
///
/// The drawing backend's error.
pub fn draw_legend<'a, DB: DrawingBackend + 'a, CT: CoordTranslate>(
    chart: &mut ChartContext<'a, DB, CT>,
    font_size: u32,
    position: SeriesLabelPosition,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    chart
        .configure_series_labels()
        .label_font((FONT, f64::from(font_size)))
        .legend_area_size(LEGEND_SYMBOL)
        .margin(LEGEND_MARGIN)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .position(position)
        .draw()
}

/// The size (width, height, pixels) of the box [`draw_legend`] draws for entries labelled `labels` at
/// `font_size`, measured as plotters measures it: the labels' lines, the symbols' column and the margin all
/// round. `None` when the font cannot measure them (drawing the legend then fails with the font's error).
pub(crate) fn legend_size(labels: &[String], font_size: u32) -> Option<(i32, i32)> {
    let style = TextStyle::from((FONT, f64::from(font_size)).into_font());
    let mut lines = MultiLineText::<(i32, i32), &str>::new((0, 0), &style);
    for label in labels {
        lines.push_line(label.as_str());
    }
    let (width, height) = lines.estimate_dimension().ok()?;
    Some((
        width + LEGEND_SYMBOL + 2 * LEGEND_MARGIN,
        height + 2 * LEGEND_MARGIN,
    ))
}
