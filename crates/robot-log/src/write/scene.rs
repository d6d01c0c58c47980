//! The static scene of the log: the pitch (ground, lines, goals, landmarks, targets) and the bodies (robots and
//! ball, attached to their frames), as Foxglove scene entities in metres.

use std::borrow::Cow;

use nalgebra::Point2;
use sim::{Landmark, Pitch, RobotId, named_colour};

use crate::schema::{
    Color, CubePrimitive, CylinderPrimitive, FoxglovePose, LinePrimitive, Point3, SceneEntity,
    SpherePrimitive, TextPrimitive, Vector3,
};

/// The world frame every pose is given in.
pub(super) const WORLD_FRAME: &str = "world";
/// The ball's frame.
pub(super) const BALL_FRAME: &str = "ball";
/// The robot's footprint (*assumed* ~300 × 180 mm, PAPER-NOTES.md) and height, in metres, for drawing only.
const ROBOT_SIZE: (f64, f64, f64) = (0.30, 0.18, 0.15);
/// The ball's diameter (*assumed* ~80 mm), in metres, for drawing only.
const BALL_DIAMETER: f64 = 0.08;
/// The goals' height (paper: 30 cm), in metres.
const GOAL_HEIGHT: f64 = 0.30;

/// The frames of the first robots, so that naming them every period allocates nothing.
const ROBOT_FRAMES: [&str; 8] = [
    "robot_0", "robot_1", "robot_2", "robot_3", "robot_4", "robot_5", "robot_6", "robot_7",
];

/// The frame of robot `id`.
pub(super) fn robot_frame(id: RobotId) -> Cow<'static, str> {
    ROBOT_FRAMES.get(id.index()).map_or_else(
        || Cow::Owned(format!("robot_{}", id.0)),
        |name| Cow::Borrowed(*name),
    )
}

fn point(x_mm: f64, y_mm: f64, z: f64) -> Point3 {
    Point3 {
        x: x_mm / 1000.0,
        y: y_mm / 1000.0,
        z,
    }
}

fn line(kind: u8, points: Vec<Point3>, thickness: f64, color: Color) -> LinePrimitive {
    LinePrimitive {
        kind,
        pose: FoxglovePose::on_pitch(0.0, 0.0, 0.0, 0.0),
        thickness,
        scale_invariant: false,
        points,
        color,
        colors: Vec::new(),
        indices: Vec::new(),
    }
}

/// The pitch as scene entities in the world frame, in metres: ground, outline, halfway line, goals, landmarks,
/// targets.
pub(super) fn pitch_entities(
    time_ns: u64,
    pitch: &Pitch,
    targets: &[Point2<f64>],
) -> Vec<SceneEntity> {
    let mut entities = vec![field_entity(time_ns, pitch)];
    entities.extend(goal_entities(time_ns, pitch));
    entities.extend(
        pitch
            .landmarks
            .iter()
            .map(|landmark| landmark_entity(time_ns, landmark)),
    );
    entities.extend(
        targets
            .iter()
            .enumerate()
            .map(|(k, target)| target_entity(time_ns, k, *target)),
    );
    entities
}

/// The ground, the outline and the halfway line.
fn field_entity(time_ns: u64, pitch: &Pitch) -> SceneEntity {
    let (hl, hw) = (pitch.length / 2.0, pitch.width / 2.0);
    let white = Color::rgb(1.0, 1.0, 1.0);
    let mut field = SceneEntity::new(time_ns, WORLD_FRAME, "field", false);
    field.cubes.push(CubePrimitive {
        pose: FoxglovePose::on_pitch(0.0, 0.0, 0.0, -0.005),
        size: Vector3 {
            x: pitch.length / 1000.0 + 0.2,
            y: pitch.width / 1000.0 + 0.2,
            z: 0.01,
        },
        color: Color::rgb(0.2, 0.55, 0.25),
    });
    let corners = vec![
        point(hl, hw, 0.001),
        point(-hl, hw, 0.001),
        point(-hl, -hw, 0.001),
        point(hl, -hw, 0.001),
    ];
    field.lines.push(line(1, corners, 0.02, white));
    field.lines.push(line(
        2,
        vec![point(0.0, -hw, 0.001), point(0.0, hw, 0.001)],
        0.02,
        white,
    ));
    field
}

/// The two goals: an outline on the ground and a translucent box, in the goals' colours.
fn goal_entities(time_ns: u64, pitch: &Pitch) -> Vec<SceneEntity> {
    let hl = pitch.length / 2.0;
    [
        ("opponent_goal", 1.0, "yellow"),
        ("own_goal", -1.0, "sky_blue"),
    ]
    .into_iter()
    .map(|(id, sign, colour)| {
        let (r, g, b) = named_colour(colour);
        let mut goal = SceneEntity::new(time_ns, WORLD_FRAME, id, false);
        let (x0, x1, gw) = (
            sign * hl,
            sign * (hl + pitch.goal_depth),
            pitch.goal_width / 2.0,
        );
        goal.lines.push(line(
            0,
            vec![
                point(x0, -gw, 0.002),
                point(x1, -gw, 0.002),
                point(x1, gw, 0.002),
                point(x0, gw, 0.002),
            ],
            0.03,
            Color::rgb(r, g, b),
        ));
        goal.cubes.push(CubePrimitive {
            pose: FoxglovePose::on_pitch((x0 + x1) / 2.0, 0.0, 0.0, GOAL_HEIGHT / 2.0),
            size: Vector3 {
                x: pitch.goal_depth / 1000.0,
                y: pitch.goal_width / 1000.0,
                z: GOAL_HEIGHT,
            },
            color: Color { r, g, b, a: 0.35 },
        });
        goal
    })
    .collect()
}

/// A two-coloured landmark post with its name.
fn landmark_entity(time_ns: u64, landmark: &Landmark) -> SceneEntity {
    let mut entity = SceneEntity::new(
        time_ns,
        WORLD_FRAME,
        &format!("landmark:{}", landmark.name),
        false,
    );
    let (x, y) = (landmark.position.x, landmark.position.y);
    for (k, colour) in landmark.colours.iter().enumerate() {
        let (r, g, b) = named_colour(colour);
        // The top colour first: k = 0 is the upper half.
        let z = if k == 0 { 0.15 } else { 0.05 };
        entity.cylinders.push(CylinderPrimitive {
            pose: FoxglovePose::on_pitch(x, y, 0.0, z),
            size: Vector3 {
                x: 0.1,
                y: 0.1,
                z: 0.1,
            },
            bottom_scale: 1.0,
            top_scale: 1.0,
            color: Color::rgb(r, g, b),
        });
    }
    entity.texts.push(TextPrimitive {
        pose: FoxglovePose::on_pitch(x, y, 0.0, 0.3),
        billboard: true,
        font_size: 12.0,
        scale_invariant: true,
        color: Color::rgb(1.0, 1.0, 1.0),
        text: landmark.name.clone(),
    });
    entity
}

/// Position-reaching's target `k`: a red cross with its number.
fn target_entity(time_ns: u64, k: usize, target: Point2<f64>) -> SceneEntity {
    let mut entity = SceneEntity::new(time_ns, WORLD_FRAME, &format!("target:{k}"), false);
    let (x, y, d) = (target.x, target.y, 100.0);
    let red = Color::rgb(0.9, 0.1, 0.1);
    entity.lines.push(line(
        2,
        vec![
            point(x - d, y - d, 0.003),
            point(x + d, y + d, 0.003),
            point(x - d, y + d, 0.003),
            point(x + d, y - d, 0.003),
        ],
        0.02,
        red,
    ));
    entity.texts.push(TextPrimitive {
        pose: FoxglovePose::on_pitch(x, y, 0.0, 0.15),
        billboard: true,
        font_size: 12.0,
        scale_invariant: true,
        color: red,
        text: format!("target {k}"),
    });
    entity
}

/// Every robot's body (a box with a nose showing the heading; this robot's blue, the others grey) and the ball,
/// each attached to its own frame.
pub(super) fn body_entities(time_ns: u64, robot_count: usize, own: RobotId) -> Vec<SceneEntity> {
    let mut entities: Vec<SceneEntity> = (0..robot_count)
        .map(|i| {
            let frame = robot_frame(RobotId(i as u32));
            let mut body = SceneEntity::new(time_ns, &frame, &frame, true);
            let (l, w, h) = ROBOT_SIZE;
            body.cubes.push(CubePrimitive {
                pose: FoxglovePose::on_pitch(0.0, 0.0, 0.0, h / 2.0),
                size: Vector3 { x: l, y: w, z: h },
                color: if i == own.index() {
                    Color::rgb(0.1, 0.3, 0.9)
                } else {
                    Color::rgb(0.5, 0.5, 0.5)
                },
            });
            // A nose showing the heading.
            body.cubes.push(CubePrimitive {
                pose: FoxglovePose::on_pitch(l * 500.0, 0.0, 0.0, h),
                size: Vector3 {
                    x: 0.06,
                    y: 0.06,
                    z: 0.04,
                },
                color: Color::rgb(1.0, 1.0, 1.0),
            });
            body
        })
        .collect();
    let mut ball = SceneEntity::new(time_ns, BALL_FRAME, BALL_FRAME, true);
    ball.spheres.push(SpherePrimitive {
        pose: FoxglovePose::on_pitch(0.0, 0.0, 0.0, BALL_DIAMETER / 2.0),
        size: Vector3 {
            x: BALL_DIAMETER,
            y: BALL_DIAMETER,
            z: BALL_DIAMETER,
        },
        color: Color::rgb(1.0, 0.45, 0.0),
    });
    entities.push(ball);
    entities
}
