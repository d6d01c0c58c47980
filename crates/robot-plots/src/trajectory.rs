//! One run's trajectory on the drawn pitch, with the ball and the run's goal (the paper's Figs. 7, 9, 11, 13):
//! what the review draws for a logged run, and `test --plot` and the experiment for a test.

use std::path::Path;

use nalgebra::Point2;
use plotters::coord::Shift;
use plotters::prelude::*;
use robot_client::layers::behaviour::LearnedBehaviour;
use sim::{Pitch, Pose, named_colour};

use crate::chart::draw_legend;
use crate::error::PlotError;
use crate::figure::{FONT, Figure, FigureFormat, save, title};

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

impl Figure for TrajectoryFigure<'_> {
    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        let pitch = self.pitch;
        let (xr, yr) = (
            (pitch.length / 2.0 + pitch.goal_depth) / 1000.0 + 0.15,
            pitch.width / 2000.0 + 0.15,
        );
        let mut chart = ChartBuilder::on(root)
            .caption(&self.caption, (FONT, 24))
            .margin(20)
            .x_label_area_size(55)
            .y_label_area_size(65)
            .build_cartesian_2d(-xr..xr, -yr..yr)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc("x (m), towards the opponent goal")
            .y_desc("y (m), to the left")
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 18))
            .draw()?;
        draw_pitch(&mut chart, pitch)?;
        draw_robot(&mut chart, self)?;
        draw_ball_and_goal(&mut chart, self)?;
        draw_legend(&mut chart, 15, SeriesLabelPosition::LowerRight)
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
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let robot_colour = RGBColor(30, 80, 200);
    let source = if figure.truth {
        "true path"
    } else {
        "monitor's path"
    };
    // 40 mm steps: longer than the monitor's noise, so a turn on the spot draws no spikes.
    let path = match figure.robot.split_first() {
        Some((&first, rest)) => thinned(first, rest, 40.0),
        None => Vec::new(),
    };
    let points: Vec<(f64, f64)> = path
        .iter()
        .map(|p| metres(p.position.x, p.position.y))
        .collect();
    // One element per step rather than one thick polyline: plotters joins a thick polyline's segments with
    // unlimited mitres, so a sharp reversal (a noisy detection, a turn on the spot) draws a long spike.
    chart
        .draw_series(
            points
                .windows(2)
                .map(|step| PathElement::new(step.to_vec(), robot_colour.stroke_width(3))),
        )?
        .label(format!("robot ({source})"))
        .legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 24, y)], robot_colour.stroke_width(3))
        });
    let start = figure
        .start
        .map(|p| metres(p.position.x, p.position.y))
        .or_else(|| points.first().copied());
    if let Some(start) = start {
        chart
            .draw_series(std::iter::once(Circle::new(
                start,
                7,
                robot_colour.filled(),
            )))?
            .label("start")
            .legend(move |(x, y)| Circle::new((x + 12, y), 6, robot_colour.filled()));
    }
    let end = figure.end;
    let (ex, ey) = metres(end.position.x, end.position.y);
    let heading = end.heading;
    let nose = (ex + 0.25 * heading.cos(), ey + 0.25 * heading.sin());
    chart.draw_series([PathElement::new(
        vec![(ex, ey), nose],
        BLACK.stroke_width(3),
    )])?;
    chart
        .draw_series(std::iter::once(TriangleMarker::new(
            (ex, ey),
            9,
            BLACK.filled(),
        )))?
        .label("end (line: heading)")
        .legend(move |(x, y)| TriangleMarker::new((x + 12, y), 6, BLACK.filled()));
    Ok(())
}

/// The ball's positions during the run and the run's goal.
fn draw_ball_and_goal<DB: DrawingBackend>(
    chart: &mut PitchChart<'_, DB>,
    figure: &TrajectoryFigure<'_>,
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
            .label("ball")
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
        .label(goal_label)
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
            rgb(named_colour(colour)).stroke_width(4),
        )))?;
    }
    for landmark in &pitch.landmarks {
        let centre = (landmark.position.x / 1000.0, landmark.position.y / 1000.0);
        let top = rgb(named_colour(&landmark.colours[0]));
        let bottom = rgb(named_colour(&landmark.colours[1]));
        chart.draw_series([
            Circle::new(centre, 9, bottom.filled()),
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
    /// legend, which also holds that colour, is in the lower right).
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
