//! The paper's figures, drawn from plain data only (this crate never opens a log):
//!
//! - the fitness per generation of one behaviour, its mean with a band of ± one standard deviation and its best
//!   ([`FitnessCurve`], Figs. 6, 8, 10, 12);
//! - one run's trajectory on the drawn pitch with the ball and the goal ([`TrajectoryFigure`], Figs. 7, 9, 11,
//!   13), its legend placed where it hides no landmark or goal and the least of the run;
//! - the chart pieces other figures share ([`generation_chart`], [`draw_legend`]).
//!
//! Each figure is drawn once, generic over plotters' `DrawingBackend`, and saved as PNG or SVG
//! ([`FigureFormat`]). PNG text uses DejaVu Sans, embedded in the binary, so no system font is needed; SVG text is
//! `<text>` elements in the `sans-serif` family, so the viewer's fonts draw it. The review fills these from a log,
//! `test --plot` and the experiment from a test.

mod chart;
mod error;
mod figure;
mod fitness;
mod placement;
mod trajectory;

pub use self::chart::{GenerationAxes, GenerationChart, draw_legend, generation_chart};
pub use self::error::PlotError;
pub use self::figure::{FONT, FigureFormat, register_font, title};
pub use self::fitness::{FitnessCurve, FitnessPoint, draw_fitness, std_band};
pub use self::trajectory::{TrajectoryFigure, draw_trajectory, run_caption, thinned};
