//! What every figure shares: the embedded font, the file formats, and the drawing of one figure on either
//! plotters backend into its file.

use std::fmt;
use std::path::Path;
use std::str::FromStr;
use std::sync::Once;

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;
use robot_client::layers::behaviour::LearnedBehaviour;

use crate::error::PlotError;

/// The figures' size, in pixels.
pub(crate) const SIZE: (u32, u32) = (1000, 720);
/// The font family the figures use (DejaVu Sans, registered from the embedded bytes by [`register_font`]).
pub const FONT: &str = "sans-serif";

/// Registers the embedded font under [`FONT`], once: a clean machine may have no system fonts.
pub fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The embedded DejaVu Sans is a valid TrueType font; a failure would only lose the text.
        let _ = plotters::style::register_font(FONT, FontStyle::Normal, dejavu::sans::regular());
    });
}

/// The file format of a figure: PNG (the default, a 1000 × 720 bitmap) or SVG (vector, for papers).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FigureFormat {
    /// A PNG bitmap.
    #[default]
    Png,
    /// An SVG drawing: lines stay sharp at any size, and the text stays text.
    Svg,
}

impl FigureFormat {
    /// The file name extension of the format, without the dot: `png` or `svg`.
    #[must_use]
    pub fn extension(self) -> &'static str {
        match self {
            FigureFormat::Png => "png",
            FigureFormat::Svg => "svg",
        }
    }
}

impl fmt::Display for FigureFormat {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.extension())
    }
}

impl FromStr for FigureFormat {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "png" => Ok(FigureFormat::Png),
            "svg" => Ok(FigureFormat::Svg),
            other => Err(format!(
                "unknown figure format `{other}` (expected png or svg)"
            )),
        }
    }
}

/// A figure drawn on any plotters backend, so that PNG and SVG share one drawing.
pub(crate) trait Figure {
    /// Draws the figure on `root`, already filled white.
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>;
}

/// Draws `figure` into the file `path` in `format`.
pub(crate) fn save(
    path: &Path,
    format: FigureFormat,
    figure: &impl Figure,
) -> Result<(), PlotError> {
    register_font();
    let error = plot_error(path);
    match format {
        FigureFormat::Png => {
            let root = BitMapBackend::new(path, SIZE).into_drawing_area();
            root.fill(&WHITE).map_err(|e| error(&e))?;
            figure.draw(&root).map_err(|e| error(&e))?;
            root.present().map_err(|e| error(&e))
        }
        FigureFormat::Svg => {
            let root = SVGBackend::new(path, SIZE).into_drawing_area();
            root.fill(&WHITE).map_err(|e| error(&e))?;
            figure.draw(&root).map_err(|e| error(&e))?;
            root.present().map_err(|e| error(&e))
        }
    }
}

fn plot_error(path: &Path) -> impl Fn(&dyn std::fmt::Display) -> PlotError + '_ {
    move |error| PlotError::Plot {
        path: path.to_owned(),
        reason: error.to_string(),
    }
}

/// The behaviour's name in a figure's title.
#[must_use]
pub fn title(behaviour: LearnedBehaviour) -> &'static str {
    match behaviour {
        LearnedBehaviour::BallChasing => "Ball-chasing",
        LearnedBehaviour::PositionReaching => "Position-reaching",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_parse_from_their_extensions_only() {
        for format in [FigureFormat::Png, FigureFormat::Svg] {
            assert_eq!(format.to_string().parse(), Ok(format));
        }
        assert_eq!(FigureFormat::default(), FigureFormat::Png);
        let error = "pdf".parse::<FigureFormat>().unwrap_err();
        assert!(
            error.contains("`pdf`") && error.contains("png or svg"),
            "{error}"
        );
    }
}
