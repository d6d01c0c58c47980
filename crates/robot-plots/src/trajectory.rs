//! One run's trajectory on the drawn pitch, with the ball and the run's goal (the paper's Figs. 7, 9, 11, 13):
//! what the review draws for a logged run, and `test --plot` and the experiment for a test.
//!
//! The legend stands where it leaves every landmark and both goals in sight and hides the least of the run
//! ([`legend_place`]): a fixed corner would hide the corner landmark there.

use std::path::Path;

use nalgebra::Point2;
use plotters::coord::Shift;
use plotters::prelude::*;
use robot_client::layers::behaviour::LearnedBehaviour;
use sim::{Pitch, Pose, named_colour};

use crate::chart::{draw_legend, legend_size};
use crate::error::PlotError;
use crate::figure::{FONT, Figure, FigureFormat, save, title};
use crate::placement::{PixelRect, legend_place, lower_right};

/// The font size of the legend's labels.
const LEGEND_FONT: u32 = 15;
/// The radius of a landmark's outer disc (its bottom colour), in pixels; the inner one is 5.
const LANDMARK_RADIUS: i32 = 9;
/// The width of a goal's lines, in pixels.
const GOAL_LINE: u32 = 4;
/// The clearance the legend's box keeps from a landmark or a goal, in pixels.
const CLEARANCE: i32 = 4;
/// What hiding a marker (start, end, ball, goal) costs against hiding one sample of a drawn line when the legend is
/// placed, for each of the nine points taken over the marker: a marker is a point the figure is about, a few pixels
/// of a line are not.
const MARKER_WEIGHT: u64 = 25;
/// How far a marker reaches from its centre, in pixels: the largest (the end's triangle, the goal's cross) are 9.
const MARKER_REACH: i32 = 10;
/// The spacing of the samples taken along a drawn line for the legend's placement, in pixels: less than the
/// grid the places are tried on, so a line crossing a place is always seen.
const SAMPLE_EVERY: f64 = 3.0;

/// One run's trajectory on the pitch, as plain data: what the review draws for a logged run and the experiment
/// for a test.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryFigure<'a> {
    /// The pitch to draw (outline, goals, landmarks).
    pub pitch: &'a Pitch,
    /// The figure's caption ([`run_caption`] for a run).
    pub caption: String,
    /// The behaviour run, which names its goal in the legend.
    pub behaviour: LearnedBehaviour,
    /// The robot's path (mm, rad); it is drawn in 40 mm steps.
    pub robot: Vec<Pose>,
    /// Whether the path is the true one (else the monitor's).
    pub truth: bool,
    /// Where the robot started (default: the path's first pose).
    pub start: Option<Pose>,
    /// Where the robot ended, drawn with its heading.
    pub end: Pose,
    /// The ball's positions during the run (mm).
    pub ball: Vec<Point2<f64>>,
    /// The run's goal: the ball at the end, or the target (mm); `None` when it is not known (a ball-chasing test
    /// whose end the monitor could not score).
    pub goal: Option<Point2<f64>>,
}

/// The caption of a run's trajectory: behaviour, generation, individual, fitness and how it ended (a
/// [`RunEnd`](robot_client::RunEnd)'s name).
#[must_use]
pub fn run_caption(
    behaviour: LearnedBehaviour,
    generation: usize,
    individual: usize,
    fitness: f64,
    end: &str,
) -> String {
    format!(
        "{}: generation {generation}, individual {individual} — f = {fitness:.3} ({})",
        title(behaviour),
        end.replace('_', " ")
    )
}

/// Draws a trajectory figure into the file `path` in `format` (an existing file is replaced).
///
/// # Errors
///
/// [`PlotError::Plot`] when the figure cannot be drawn or saved.
pub fn draw_trajectory(
    path: &Path,
    figure: &TrajectoryFigure<'_>,
    format: FigureFormat,
) -> Result<(), PlotError> {
    save(path, format, figure)
}

/// The labels of a figure's legend, in the order its series are labelled: noted as they are given, so that the
/// legend's box can be measured and placed before it is drawn.
#[derive(Debug, Default)]
struct Labels(Vec<String>);

impl Labels {
    /// Notes `label` and hands it back for its series.
    fn add(&mut self, label: impl Into<String>) -> String {
        let label = label.into();
        self.0.push(label.clone());
        label
    }
}

impl TrajectoryFigure<'_> {
    /// The robot's path as drawn, in metres: from its first pose, in 40 mm steps.
    fn drawn_path(&self) -> Vec<(f64, f64)> {
        // 40 mm steps: longer than the monitor's noise, so a turn on the spot draws no spikes.
        let path = match self.robot.split_first() {
            Some((&first, rest)) => thinned(first, rest, 40.0),
            None => Vec::new(),
        };
        path.iter()
            .map(|p| metres(p.position.x, p.position.y))
            .collect()
    }

    /// Where the start is marked, in metres: the start given, else the path's first point.
    fn start_point(&self, path: &[(f64, f64)]) -> Option<(f64, f64)> {
        self.start
            .map(|p| metres(p.position.x, p.position.y))
            .or_else(|| path.first().copied())
    }

    /// Where the run ended and the tip of the line showing its heading, a quarter of a metre on, in metres.
    fn end_and_heading(&self) -> ((f64, f64), (f64, f64)) {
        let (x, y) = metres(self.end.position.x, self.end.position.y);
        let heading = self.end.heading;
        ((x, y), (x + 0.25 * heading.cos(), y + 0.25 * heading.sin()))
    }

    /// Draws the figure on `root` and says where its legend's box went, in the figure's pixels (`None` when the
    /// font could not measure it: it then stands in the lower right corner, and drawing it fails with the font's
    /// error).
    fn draw_laid_out<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<Option<PixelRect>, DrawingAreaErrorKind<DB::ErrorType>> {
        let mut chart = self.chart(root)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m), towards the opponent goal")
            .y_desc("y (m), to the left")
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 18))
            .draw()?;
        let mut labels = Labels::default();
        draw_pitch(&mut chart, self.pitch)?;
        draw_robot(&mut chart, self, &mut labels)?;
        draw_ball_and_goal(&mut chart, self, &mut labels)?;
        let legend = self.legend_box(&chart, &labels.0);
        let position = match legend {
            Some(legend) => {
                let (x, y) = chart.plotting_area().get_base_pixel();
                SeriesLabelPosition::Coordinate(legend.left - x, legend.top - y)
            }
            None => SeriesLabelPosition::LowerRight,
        };
        draw_legend(&mut chart, LEGEND_FONT, position)?;
        Ok(legend)
    }

    /// What the legend leaves in sight on `chart`, by name, in the figure's pixels: each landmark's disc and each
    /// goal, with the clearance.
    fn keep_visible<DB: DrawingBackend>(
        &self,
        chart: &PitchChart<'_, DB>,
    ) -> Vec<(String, PixelRect)> {
        let pitch = self.pitch;
        let mut kept: Vec<(String, PixelRect)> = pitch
            .landmarks
            .iter()
            .map(|landmark| {
                let centre = chart.backend_coord(&metres(landmark.position.x, landmark.position.y));
                let disc = PixelRect::spanning(centre, centre, LANDMARK_RADIUS + CLEARANCE);
                (landmark.name.clone(), disc)
            })
            .collect();
        let (hl, gw, depth) = (
            pitch.length / 2000.0,
            pitch.goal_width / 2000.0,
            pitch.goal_depth / 1000.0,
        );
        for (sign, name) in [(1.0, "opponent goal"), (-1.0, "own goal")] {
            let mouth = chart.backend_coord(&(sign * hl, -gw));
            let back = chart.backend_coord(&(sign * (hl + depth), gw));
            let by = GOAL_LINE as i32 / 2 + CLEARANCE;
            kept.push((name.to_owned(), PixelRect::spanning(mouth, back, by)));
        }
        kept
    }

    /// Where the legend of `labels` goes on `chart`, in the figure's pixels: the place [`legend_place`] finds,
    /// clear of what [`TrajectoryFigure::keep_visible`] names and hiding the least of the run, or the lower right
    /// corner if the pitch leaves no such place; `None` when the font cannot measure the labels.
    fn legend_box<DB: DrawingBackend>(
        &self,
        chart: &PitchChart<'_, DB>,
        labels: &[String],
    ) -> Option<PixelRect> {
        let size = legend_size(labels, LEGEND_FONT)?;
        let area = chart.plotting_area();
        let base = area.get_base_pixel();
        let (width, height) = area.dim_in_pixel();
        let area_size = (width as i32, height as i32);
        // In the plotting area's pixels, where the legend's place is counted from.
        let pixel = |(x, y): (f64, f64)| {
            let (px, py) = chart.backend_coord(&(x, y));
            (px - base.0, py - base.1)
        };
        let kept: Vec<PixelRect> = self
            .keep_visible(chart)
            .into_iter()
            .map(|(_, rect)| rect.shifted((-base.0, -base.1)))
            .collect();
        let data = self.drawn_points(pixel);
        let place = legend_place(area_size, size, &kept, &data)
            .unwrap_or_else(|| PixelRect::sized(lower_right(area_size, size), size));
        Some(place.shifted(base))
    }

    /// What the figure draws of the run, as pixels (`pixel` maps the chart's metres) weighed for the legend's
    /// placement: samples along the path, the heading and the ball's line, and the markers over their extent.
    fn drawn_points(&self, pixel: impl Fn((f64, f64)) -> (i32, i32)) -> Vec<((i32, i32), u64)> {
        let mut data = Vec::new();
        let mut line = |points: &[(f64, f64)]| {
            for step in points.windows(2) {
                let (a, b) = (pixel(step[0]), pixel(step[1]));
                let length = f64::from((b.0 - a.0).pow(2) + (b.1 - a.1).pow(2)).sqrt();
                let samples = (length / SAMPLE_EVERY).ceil().max(1.0) as i32;
                for i in 0..=samples {
                    let t = f64::from(i) / f64::from(samples);
                    let x = f64::from(a.0) + t * f64::from(b.0 - a.0);
                    let y = f64::from(a.1) + t * f64::from(b.1 - a.1);
                    data.push(((x.round() as i32, y.round() as i32), 1));
                }
            }
        };
        let path = self.drawn_path();
        let (end, heading) = self.end_and_heading();
        let balls: Vec<(f64, f64)> = self.ball.iter().map(|p| metres(p.x, p.y)).collect();
        line(&path);
        line(&[end, heading]);
        line(&balls);
        let markers = self
            .start_point(&path)
            .into_iter()
            .chain([end])
            .chain(balls.first().copied())
            .chain(balls.last().copied())
            .chain(self.goal.map(|goal| metres(goal.x, goal.y)));
        // Its centre, its corners and its sides, so that the legend stays off the whole of it.
        for (x, y) in markers.map(pixel) {
            for dx in [-MARKER_REACH, 0, MARKER_REACH] {
                for dy in [-MARKER_REACH, 0, MARKER_REACH] {
                    data.push(((x + dx, y + dy), MARKER_WEIGHT));
                }
            }
        }
        data
    }

    /// The chart on `root` that the figure is drawn in: the pitch in metres with a margin around it, under the
    /// caption, with room for the axes.
    fn chart<'a, DB: DrawingBackend>(
        &self,
        root: &'a DrawingArea<DB, Shift>,
    ) -> Result<PitchChart<'a, DB>, DrawingAreaErrorKind<DB::ErrorType>> {
        let pitch = self.pitch;
        let (xr, yr) = (
            (pitch.length / 2.0 + pitch.goal_depth) / 1000.0 + 0.15,
            pitch.width / 2000.0 + 0.15,
        );
        ChartBuilder::on(root)
            .caption(&self.caption, (FONT, 24))
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(65)
            .build_cartesian_2d(-xr..xr, -yr..yr)
    }
}

impl Figure for TrajectoryFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        self.draw_laid_out(root).map(|_| ())
    }
}

/// A chart on the pitch, in metres.
type PitchChart<'a, DB> = ChartContext<
    'a,
    DB,
    Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
>;

/// Millimetres on the pitch to the chart's metres.
fn metres(x: f64, y: f64) -> (f64, f64) {
    (x / 1000.0, y / 1000.0)
}

/// The robot's path (in 40 mm steps), its start and its end with the heading.
fn draw_robot<DB: DrawingBackend>(
    chart: &mut PitchChart<'_, DB>,
    figure: &TrajectoryFigure<'_>,
    labels: &mut Labels,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let robot_colour = RGBColor(30, 80, 200);
    let source = if figure.truth {
        "true path"
    } else {
        "monitor's path"
    };
    let points = figure.drawn_path();
    // One element per step rather than one thick polyline: plotters joins a thick polyline's segments with
    // unlimited mitres, so a sharp reversal (a noisy detection, a turn on the spot) draws a long spike.
    chart
        .draw_series(
            points
                .windows(2)
                .map(|step| PathElement::new(step.to_vec(), robot_colour.stroke_width(3))),
        )?
        .label(labels.add(format!("robot ({source})")))
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 24, y)], robot_colour.stroke_width(3))
        });
    if let Some(start) = figure.start_point(&points) {
        chart
            .draw_series(std::iter::once(Circle::new(
                start,
                7,
                robot_colour.filled(),
            )))?
            .label(labels.add("start"))
            .legend(move |(x, y)| Circle::new((x + 12, y), 6, robot_colour.filled()));
    }
    let (end, nose) = figure.end_and_heading();
    chart.draw_series([PathElement::new(vec![end, nose], BLACK.stroke_width(3))])?;
    chart
        .draw_series(std::iter::once(TriangleMarker::new(end, 9, BLACK.filled())))?
        .label(labels.add("end (line: heading)"))
        .legend(move |(x, y)| TriangleMarker::new((x + 12, y), 6, BLACK.filled()));
    Ok(())
}

/// The ball's positions during the run and the run's goal.
fn draw_ball_and_goal<DB: DrawingBackend>(
    chart: &mut PitchChart<'_, DB>,
    figure: &TrajectoryFigure<'_>,
    labels: &mut Labels,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let ball_colour = RGBColor(240, 120, 0);
    let goal_colour = RGBColor(200, 0, 0);
    let balls: Vec<(f64, f64)> = figure.ball.iter().map(|p| metres(p.x, p.y)).collect();
    if let (Some(first), Some(last)) = (balls.first().copied(), balls.last().copied()) {
        // Where the ball started, hollow, when it moved: a ball-chasing test's ball at the end is the filled one.
        if balls.len() > 1 {
            chart.draw_series(std::iter::once(Circle::new(
                first,
                6,
                ball_colour.stroke_width(2),
            )))?;
        }
        chart
            .draw_series(LineSeries::new(balls, ball_colour.stroke_width(2)))?
            .label(labels.add("ball"))
            .legend(move |(x, y)| Circle::new((x + 12, y), 5, ball_colour.filled()));
        chart.draw_series(std::iter::once(Circle::new(last, 6, ball_colour.filled())))?;
    }
    let Some(goal) = figure.goal else {
        return Ok(());
    };
    let goal = metres(goal.x, goal.y);
    let goal_label = match figure.behaviour {
        LearnedBehaviour::BallChasing => "ball at the end (monitor)",
        LearnedBehaviour::PositionReaching => "target",
    };
    chart
        .draw_series(std::iter::once(Cross::new(
            goal,
            9,
            goal_colour.stroke_width(3),
        )))?
        .label(labels.add(goal_label))
        .legend(move |(x, y)| Cross::new((x + 12, y), 6, goal_colour.stroke_width(3)));
    Ok(())
}

/// `start` and the poses of `path` that are at least `step_mm` from the last kept pose, and the last pose.
///
/// The monitor's noise (10 mm per axis by default) makes the path of a robot turning on the spot zigzag back and
/// forth; paths drawn as thick lines whose joins turn such reversals into long spikes. Thinning the path
/// to steps longer than the noise keeps its shape and drops the zigzag.
pub fn thinned(start: Pose, path: &[Pose], step_mm: f64) -> Vec<Pose> {
    let mut kept = vec![start];
    for pose in path {
        if kept
            .last()
            .is_some_and(|last| (pose.position - last.position).norm() >= step_mm)
        {
            kept.push(*pose);
        }
    }
    if let Some(&last) = path.last()
        && kept.last() != Some(&last)
    {
        kept.push(last);
    }
    kept
}

fn rgb((r, g, b): (f64, f64, f64)) -> RGBColor {
    let byte = |c: f64| (c.clamp(0.0, 1.0) * 255.0).round() as u8;
    RGBColor(byte(r), byte(g), byte(b))
}

/// The pitch (outline, halfway line, goals, landmarks) on a chart in metres.
fn draw_pitch<DB: DrawingBackend>(
    chart: &mut PitchChart<'_, DB>,
    pitch: &Pitch,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (hl, hw) = (pitch.length / 2000.0, pitch.width / 2000.0);
    let line = RGBColor(60, 60, 60);
    chart.draw_series(std::iter::once(Rectangle::new(
        [(-hl, -hw), (hl, hw)],
        line.stroke_width(2),
    )))?;
    chart.draw_series(std::iter::once(PathElement::new(
        vec![(0.0, -hw), (0.0, hw)],
        line.stroke_width(1),
    )))?;
    let (gw, depth) = (pitch.goal_width / 2000.0, pitch.goal_depth / 1000.0);
    for (sign, colour) in [(1.0, "yellow"), (-1.0, "sky_blue")] {
        let (x0, x1) = (sign * hl, sign * (hl + depth));
        let points = vec![(x0, -gw), (x1, -gw), (x1, gw), (x0, gw)];
        chart.draw_series(std::iter::once(PathElement::new(
            points,
            rgb(named_colour(colour)).stroke_width(GOAL_LINE),
        )))?;
    }
    for landmark in &pitch.landmarks {
        let centre = (landmark.position.x / 1000.0, landmark.position.y / 1000.0);
        let top = rgb(named_colour(&landmark.colours[0]));
        let bottom = rgb(named_colour(&landmark.colours[1]));
        chart.draw_series([
            Circle::new(centre, LANDMARK_RADIUS, bottom.filled()),
            Circle::new(centre, 5, top.filled()),
        ])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::figure::{SIZE, register_font};

    /// The robot's colour in [`draw_robot`].
    const ROBOT: [u8; 3] = [30, 80, 200];

    fn figure(pitch: &Pitch, robot: Vec<Pose>) -> TrajectoryFigure<'_> {
        TrajectoryFigure {
            pitch,
            caption: "Position-reaching: a <test> & its caption".to_owned(),
            behaviour: LearnedBehaviour::PositionReaching,
            end: *robot.last().unwrap(),
            robot,
            truth: false,
            start: None,
            ball: vec![Point2::new(300.0, -600.0)],
            goal: Some(Point2::new(1000.0, 700.0)),
        }
    }

    /// The bounding box (left, top, right, bottom) of the robot's colour in the upper half of the figure (the
    /// legend, which also holds that colour, stays in the lower right region, which these paths leave free).
    fn robot_pixels(figure: &TrajectoryFigure<'_>) -> (u32, u32, u32, u32) {
        register_font();
        let mut buffer = vec![0; (SIZE.0 * SIZE.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
            root.fill(&WHITE).unwrap();
            figure.draw(&root).unwrap();
            root.present().unwrap();
        }
        (0..SIZE.1 / 2)
            .flat_map(|y| (0..SIZE.0).map(move |x| (x, y)))
            .filter(|&(x, y)| {
                let i = ((y * SIZE.0 + x) * 3) as usize;
                buffer[i..i + 3] == ROBOT
            })
            .fold((u32::MAX, u32::MAX, 0, 0), |(l, t, r, b), (x, y)| {
                (l.min(x), t.min(y), r.max(x), b.max(y))
            })
    }

    /// What a figure drawn as its PNG would be shows of the pitch, in its pixels.
    struct Seen {
        /// Each landmark by name, and whether it is drawn whole.
        landmarks: Vec<(String, bool)>,
        /// Where the legend's box went.
        legend: Option<PixelRect>,
        /// What the legend was to leave in sight.
        keep_visible: Vec<(String, PixelRect)>,
    }

    /// Draws `figure` as its PNG would be, and says for each landmark whether it is drawn whole (its top colour
    /// at its centre and its bottom colour around it, nothing over either), where the legend went and what it was
    /// to keep clear of.
    fn landmarks_seen(figure: &TrajectoryFigure<'_>) -> Seen {
        register_font();
        let mut buffer = vec![0; (SIZE.0 * SIZE.1 * 3) as usize];
        let legend = {
            let root = BitMapBackend::with_buffer(&mut buffer, SIZE).into_drawing_area();
            root.fill(&WHITE).unwrap();
            let legend = figure.draw_laid_out(&root).unwrap();
            root.present().unwrap();
            legend
        };
        // The same chart on a scratch bitmap, for where the pitch's points land in pixels.
        let mut scratch = vec![0; (SIZE.0 * SIZE.1 * 3) as usize];
        let root = BitMapBackend::with_buffer(&mut scratch, SIZE).into_drawing_area();
        let chart = figure.chart(&root).unwrap();
        let pixel = |(x, y): (i32, i32)| {
            let i = ((y as u32 * SIZE.0 + x as u32) * 3) as usize;
            [buffer[i], buffer[i + 1], buffer[i + 2]]
        };
        let landmarks = figure
            .pitch
            .landmarks
            .iter()
            .map(|landmark| {
                let (x, y) = chart.backend_coord(&metres(landmark.position.x, landmark.position.y));
                let RGBColor(r, g, b) = rgb(named_colour(&landmark.colours[0]));
                let top = [r, g, b];
                let RGBColor(r, g, b) = rgb(named_colour(&landmark.colours[1]));
                let bottom = [r, g, b];
                let whole = (-3..=3).all(|d| pixel((x + d, y)) == top && pixel((x, y + d)) == top)
                    && [
                        (-7, 0),
                        (7, 0),
                        (0, -7),
                        (0, 7),
                        (-5, -5),
                        (5, 5),
                        (-5, 5),
                        (5, -5),
                    ]
                    .into_iter()
                    .all(|(dx, dy)| pixel((x + dx, y + dy)) == bottom);
                (landmark.name.clone(), whole)
            })
            .collect();
        Seen {
            landmarks,
            legend,
            keep_visible: figure.keep_visible(&chart),
        }
    }

    /// The legend never hides a landmark: not for a path away from every corner, nor for one along the lower
    /// edge (where the legend used to stand), nor with the longest goal label.
    #[test]
    fn the_legend_leaves_every_landmark_of_the_pitch_visible() {
        let pitch = Pitch::default();
        let upper: Vec<Pose> = (0..20)
            .map(|i| pose(-1500.0 + 100.0 * f64::from(i), 500.0 + 20.0 * f64::from(i)))
            .collect();
        let lower: Vec<Pose> = (0..30)
            .map(|i| {
                pose(
                    -1800.0 + 120.0 * f64::from(i),
                    -1200.0 + 10.0 * f64::from(i),
                )
            })
            .collect();
        let mut chasing = figure(&pitch, upper.clone());
        chasing.behaviour = LearnedBehaviour::BallChasing;
        chasing.truth = true;
        chasing.ball = vec![Point2::new(300.0, -600.0), Point2::new(900.0, -300.0)];
        for (case, figure) in [
            ("a path in the upper half", figure(&pitch, upper)),
            ("a path along the lower edge", figure(&pitch, lower)),
            ("ball-chasing, the longest labels", chasing),
        ] {
            let Seen {
                landmarks,
                legend,
                keep_visible,
            } = landmarks_seen(&figure);
            let hidden: Vec<String> = landmarks
                .into_iter()
                .filter(|(_, whole)| !whole)
                .map(|(name, _)| name)
                .collect();
            assert!(hidden.is_empty(), "{case}: the legend hides {hidden:?}");
            // The same from the layout: the legend's box, as measured, clear of every landmark and goal.
            let legend = legend.expect("the font measures the legend");
            let covered: Vec<&String> = keep_visible
                .iter()
                .filter(|(_, kept)| kept.overlaps(&legend))
                .map(|(name, _)| name)
                .collect();
            assert!(
                covered.is_empty(),
                "{case}: the legend's box {legend:?} covers {covered:?}"
            );
            assert_eq!(keep_visible.len(), pitch.landmarks.len() + 2);
        }
    }

    /// A robot turning on the spot under the monitor's noise: 40 mm steps back and forth (three poses of a real
    /// test's path, mirrored into the upper half). Drawn as one thick polyline, the reversal's mitre reached a
    /// metre away.
    #[test]
    fn a_reversal_on_the_spot_draws_no_spike() {
        let pitch = Pitch::default();
        let out = vec![pose(-719.2, 723.2), pose(-685.5, 700.4)];
        let mut back = out.clone();
        back.push(pose(-721.1, 725.0));
        let (l0, t0, r0, b0) = robot_pixels(&figure(&pitch, out));
        let (l1, t1, r1, b1) = robot_pixels(&figure(&pitch, back));
        assert!(
            l1 + 4 >= l0 && t1 + 4 >= t0 && r1 <= r0 + 4 && b1 <= b0 + 4,
            "the turn covers {:?}, the step alone {:?}",
            (l1, t1, r1, b1),
            (l0, t0, r0, b0)
        );
    }

    #[test]
    fn a_figure_is_written_as_png_and_as_svg() {
        let dir = std::env::temp_dir().join(format!("robot-log-figures-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let pitch = Pitch::default();
        let path: Vec<Pose> = (0..20)
            .map(|i| pose(-1500.0 + 100.0 * f64::from(i), -500.0 + 30.0 * f64::from(i)))
            .collect();
        let figure = figure(&pitch, path);
        let png = dir.join("trajectory.png");
        draw_trajectory(&png, &figure, FigureFormat::Png).unwrap();
        let image = image::open(&png).unwrap().to_rgb8();
        assert_eq!(image.dimensions(), SIZE);
        let robot = image.pixels().filter(|p| p.0 == ROBOT).count();
        assert!(robot > 500, "the path is drawn: {robot} pixels");
        let svg_file = dir.join("trajectory.svg");
        draw_trajectory(&svg_file, &figure, FigureFormat::Svg).unwrap();
        let svg = std::fs::read_to_string(&svg_file).unwrap();
        assert!(svg.starts_with("<svg "), "{}", &svg[..80]);
        assert!(svg.trim_end().ends_with("</svg>"));
        // The path: one line per 40 mm step or more, in the robot's colour.
        let steps = svg
            .lines()
            .filter(|l| l.starts_with("<polyline") && l.contains("stroke=\"#1E50C8\""))
            .count();
        assert!(steps >= 19, "{steps} steps of the path");
        // The caption is text, escaped as XML needs.
        assert!(svg.contains("a &lt;test&gt; &amp; its caption"), "{svg}");
        let _ = std::fs::remove_dir_all(&dir);
    }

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
