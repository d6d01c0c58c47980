//! The pitch as data: its size, the goals and the six coloured landmarks (paper 2.1), and the
//! walls the physics builds from them.

use nalgebra::{Point2, Vector2};
use serde::{Deserialize, Serialize};

use crate::SimError;

/// A landmark at the edge of the pitch, painted with two colours (top first).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Landmark {
    /// A unique name, e.g. `opponent_left_corner`.
    pub name: String,
    /// Where it stands, in mm.
    pub position: Point2<f64>,
    /// Its two colours, top then bottom.
    pub colours: [String; 2],
}

/// The playing field: a walled rectangle with a goal centred on each short end.
///
/// The field spans `x ∈ [−length/2, length/2]`, `y ∈ [−width/2, width/2]` (mm); each goal is a
/// `goal_width` wide mouth in the end wall with a box `goal_depth` deep behind the end line, so the
/// ball can go in. The opponent goal is at +x. Walls are `wall_thickness` thick, outside the field.
///
/// # Examples
/// ```
/// use nalgebra::Point2;
/// let pitch = sim::Pitch::default();
/// assert_eq!((pitch.length, pitch.width), (4000.0, 3000.0));
/// assert_eq!(pitch.landmarks.len(), 6);
/// assert!(pitch.contains(Point2::new(2100.0, 0.0))); // inside the opponent goal
/// assert!(!pitch.contains(Point2::new(2100.0, 1000.0))); // behind the end wall
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pitch {
    /// Length along x, in mm (paper: 4000).
    pub length: f64,
    /// Width along y, in mm (paper: 3000).
    pub width: f64,
    /// Width of each goal mouth, in mm (paper: 600).
    pub goal_width: f64,
    /// Depth of each goal box behind the end line, in mm (*assumed* 200).
    pub goal_depth: f64,
    /// Thickness of the walls, in mm (*assumed* 100).
    pub wall_thickness: f64,
    /// The landmarks, as data; by default the paper's six (four corners and both ends of the
    /// halfway line). Colours (*assumed*, after the legged league): pink on top on the left
    /// (+y) side and at the bottom on the right side, paired with yellow at the opponent (+x)
    /// end, sky blue at the own end and green at the halfway line.
    pub landmarks: Vec<Landmark>,
}

impl Default for Pitch {
    fn default() -> Self {
        let (hl, hw) = (2000.0, 1500.0);
        let landmark = |name: &str, x: f64, y: f64, other: &str| {
            let (top, bottom) = if y > 0.0 {
                ("pink", other)
            } else {
                (other, "pink")
            };
            Landmark {
                name: name.to_owned(),
                position: Point2::new(x, y),
                colours: [top.to_owned(), bottom.to_owned()],
            }
        };
        Self {
            length: 2.0 * hl,
            width: 2.0 * hw,
            goal_width: 600.0,
            goal_depth: 200.0,
            wall_thickness: 100.0,
            landmarks: vec![
                landmark("opponent_left_corner", hl, hw, "yellow"),
                landmark("opponent_right_corner", hl, -hw, "yellow"),
                landmark("halfway_left", 0.0, hw, "green"),
                landmark("halfway_right", 0.0, -hw, "green"),
                landmark("own_left_corner", -hl, hw, "sky_blue"),
                landmark("own_right_corner", -hl, -hw, "sky_blue"),
            ],
        }
    }
}

/// An axis-aligned wall block, in mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WallBox {
    /// The block's centre.
    pub(crate) centre: Point2<f64>,
    /// Half its extent along x and y.
    pub(crate) half: Vector2<f64>,
}

impl WallBox {
    /// The distance from `p` to the block (0 inside).
    pub(crate) fn distance(&self, p: Point2<f64>) -> f64 {
        let d = (p - self.centre).abs() - self.half;
        d.sup(&Vector2::zeros()).norm()
    }
}

impl Pitch {
    /// The centre of the opponent goal's mouth, on the +x end line.
    #[must_use]
    pub fn opponent_goal_centre(&self) -> Point2<f64> {
        Point2::new(self.length / 2.0, 0.0)
    }

    /// The centre of the own goal's mouth, on the −x end line.
    #[must_use]
    pub fn own_goal_centre(&self) -> Point2<f64> {
        Point2::new(-self.length / 2.0, 0.0)
    }

    /// Whether `p` lies in the field rectangle shrunk by `margin` mm on every side.
    #[must_use]
    pub fn in_field(&self, p: Point2<f64>, margin: f64) -> bool {
        p.x.abs() <= self.length / 2.0 - margin && p.y.abs() <= self.width / 2.0 - margin
    }

    /// Whether `p` lies inside one of the goal boxes (behind an end line, within the mouth).
    #[must_use]
    pub fn in_goal(&self, p: Point2<f64>) -> bool {
        let hl = self.length / 2.0;
        p.x.abs() > hl && p.x.abs() <= hl + self.goal_depth && p.y.abs() <= self.goal_width / 2.0
    }

    /// Whether `p` lies on the playable surface: the field or a goal box.
    #[must_use]
    pub fn contains(&self, p: Point2<f64>) -> bool {
        self.in_field(p, 0.0) || self.in_goal(p)
    }

    /// The wall blocks enclosing the field and the goal boxes.
    pub(crate) fn walls(&self) -> Vec<WallBox> {
        let (hl, hw, hg, d, t) = (
            self.length / 2.0,
            self.width / 2.0,
            self.goal_width / 2.0,
            self.goal_depth,
            self.wall_thickness,
        );
        let block = |cx: f64, cy: f64, hx: f64, hy: f64| WallBox {
            centre: Point2::new(cx, cy),
            half: Vector2::new(hx, hy),
        };
        let mut walls = Vec::with_capacity(10);
        for s in [1.0, -1.0] {
            // Side wall, running past both goal boxes so every corner is closed.
            walls.push(block(0.0, s * (hw + t / 2.0), hl + d + t, t / 2.0));
        }
        for e in [1.0, -1.0] {
            for s in [1.0, -1.0] {
                // End wall beside the goal mouth, up to the side wall.
                walls.push(block(
                    e * (hl + t / 2.0),
                    s * (hg + hw + t) / 2.0,
                    t / 2.0,
                    (hw + t - hg) / 2.0,
                ));
                // Goal side.
                walls.push(block(
                    e * (hl + d / 2.0),
                    s * (hg + t / 2.0),
                    d / 2.0,
                    t / 2.0,
                ));
            }
            // Goal back.
            walls.push(block(e * (hl + d + t / 2.0), 0.0, t / 2.0, hg + t));
        }
        walls
    }

    /// Checks every value; `prefix` is the field path of this pitch in its config.
    pub(crate) fn validate(&self, prefix: &str) -> Result<(), SimError> {
        let positive = [
            ("length", self.length),
            ("width", self.width),
            ("goal_width", self.goal_width),
            ("goal_depth", self.goal_depth),
            ("wall_thickness", self.wall_thickness),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0 && v <= crate::world_config::MAX_QUANTITY) {
                return Err(SimError::InvalidConfig {
                    field: format!("{prefix}.{name}"),
                    reason: format!("must be a positive number at most 1e6 mm, found {v}"),
                });
            }
        }
        if self.goal_width >= self.width {
            return Err(SimError::InvalidConfig {
                field: format!("{prefix}.goal_width"),
                reason: "must be smaller than the width".into(),
            });
        }
        for (i, l) in self.landmarks.iter().enumerate() {
            let bound = |v: f64| v.is_finite() && v.abs() <= crate::world_config::MAX_QUANTITY;
            if !(bound(l.position.x) && bound(l.position.y)) {
                return Err(SimError::InvalidConfig {
                    field: format!("{prefix}.landmarks[{i}].position"),
                    reason: "must be finite, within 1e6 mm of the centre".into(),
                });
            }
        }
        Ok(())
    }
}

/// A landmark or goal colour by its name in the pitch file, as red, green and blue in [0, 1]; grey for a name
/// it does not know. The log's scene and the figures paint the pitch with it.
#[must_use]
pub fn named_colour(name: &str) -> (f64, f64, f64) {
    match name {
        "pink" => (1.0, 0.41, 0.71),
        "yellow" => (1.0, 0.85, 0.0),
        "sky_blue" => (0.35, 0.75, 1.0),
        "green" => (0.0, 0.65, 0.25),
        "blue" => (0.1, 0.3, 0.9),
        "orange" => (1.0, 0.55, 0.0),
        "white" => (1.0, 1.0, 1.0),
        _ => (0.5, 0.5, 0.5),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn landmarks_are_unique_and_at_the_corners_and_halfway_line() {
        let pitch = Pitch::default();
        let mut names: Vec<_> = pitch.landmarks.iter().map(|l| l.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 6);
        for l in &pitch.landmarks {
            assert_eq!(l.position.y.abs(), 1500.0);
            assert!([0.0, 2000.0].contains(&l.position.x.abs()), "{}", l.name);
            assert_ne!(l.colours[0], l.colours[1]);
            assert!(l.colours.contains(&"pink".to_owned()));
        }
    }

    #[test]
    fn walls_surround_the_field_and_leave_the_goal_mouths_open() {
        let pitch = Pitch::default();
        let walls = pitch.walls();
        let clear = |p: Point2<f64>| walls.iter().all(|w| w.distance(p) > 0.0);
        assert!(clear(Point2::new(0.0, 0.0)));
        assert!(clear(Point2::new(1990.0, 1490.0)));
        // The goal mouth and the inside of the goal box are open.
        assert!(clear(Point2::new(2000.0, 0.0)));
        assert!(clear(Point2::new(2150.0, 250.0)));
        // The end wall beside the mouth, the goal back and the side walls are solid.
        assert!(!clear(Point2::new(2050.0, 800.0)));
        assert!(!clear(Point2::new(-2250.0, 0.0)));
        assert!(!clear(Point2::new(0.0, -1550.0)));
        // Every corner is closed: a point just outside a corner is in a wall.
        assert!(!clear(Point2::new(2050.0, 1550.0)));
        assert_eq!(walls[0].distance(Point2::new(0.0, 1400.0)), 100.0);
    }

    #[test]
    fn invalid_pitches_are_refused_naming_the_field() {
        let mut pitch = Pitch {
            goal_depth: f64::NAN,
            ..Pitch::default()
        };
        match pitch.validate("pitch") {
            Err(SimError::InvalidConfig { field, .. }) => assert_eq!(field, "pitch.goal_depth"),
            other => panic!("expected InvalidConfig, got {other:?}"),
        }
        pitch.goal_depth = 200.0;
        pitch.goal_width = 4000.0;
        assert!(pitch.validate("pitch").is_err());
    }
}
