//! The `positions` frame's encoder against the hand-written frame the hub wrote before it moved here, and against
//! serde's encoding of the same [`ResponseFrame`]: byte for byte, for missed detections, several robots, negative
//! numbers, replies and pushes, with and without the truth, alone and batched.

use nalgebra::Point2;
use sim::{OverheadObservation, Pose, RobotId, RobotSighting};

use super::*;
use crate::response::{Response, ResponseFrame};

/// The hub's hand-written frame as it was (`monitor-server/src/hub.rs`, `write_positions_frame`), kept verbatim
/// as the reference the encoder must match.
fn old_write_positions_frame(
    out: &mut String,
    id: Option<u64>,
    observation: &str,
    truth: Option<&str>,
) {
    use std::fmt::Write;
    out.push_str(r#"{"id":"#);
    match id {
        // Writing into a `String` cannot fail.
        Some(id) => {
            let _ = write!(out, "{id}");
        }
        None => out.push_str("null"),
    }
    out.push_str(r#","type":"positions","observation":"#);
    out.push_str(observation);
    if let Some(truth) = truth {
        out.push_str(r#","truth":"#);
        out.push_str(truth);
    }
    out.push('}');
}

/// The hub's `positions_frame` as it was.
fn old_positions_frame(id: Option<u64>, observation: &str, truth: Option<&str>) -> String {
    let mut line = String::new();
    old_write_positions_frame(&mut line, id, observation, truth);
    line
}

fn sighting(robot: u32, pose: Option<(f64, f64, f64)>) -> RobotSighting {
    RobotSighting {
        robot: RobotId(robot),
        pose: pose.map(|(x, y, heading)| Pose::new(x, y, heading)),
    }
}

/// Camera frames: one robot seen, the ball missed; several robots with negative numbers, one missed; nothing seen.
fn observations() -> Vec<OverheadObservation> {
    vec![
        OverheadObservation {
            step: 1,
            time_ns: 100_000_000,
            robots: vec![sighting(0, Some((-984.999_895_095_825_2, 0.0, 0.0)))],
            ball: None,
        },
        OverheadObservation {
            step: 12_345,
            time_ns: 1_234_500_000_000,
            robots: vec![
                sighting(0, Some((-1_999.25, -1_499.875, -std::f64::consts::PI))),
                sighting(1, None),
                sighting(2, Some((1_234.567_890_123_4, -0.001, 2.5e-7))),
                sighting(3, Some((-0.0, 17.0, -1.0e-12))),
            ],
            ball: Some(Point2::new(-511.062_5, -73.333_333_333_333_33)),
        },
        OverheadObservation {
            step: u64::MAX,
            time_ns: 0,
            robots: vec![sighting(0, None), sighting(1, None)],
            ball: None,
        },
    ]
}

fn truth_of(observation: &OverheadObservation) -> GroundTruth {
    GroundTruth {
        robots: (0..observation.robots.len())
            .map(|index| Pose::new(-100.5 * index as f64, -2_000.0 / 3.0, -0.5))
            .collect(),
        ball: Point2::new(-1_200.0, 0.1 + 0.2),
    }
}

/// Checks one frame: the encoder, the old hand-written frame and serde's encoding of the frame agree.
fn check(id: Option<u64>, observation: &OverheadObservation, truth: Option<&GroundTruth>) {
    let encoded = EncodedObservation::new(observation);
    let encoded_truth = truth.map(EncodedTruth::new);
    let line = positions_frame(id, &encoded, encoded_truth.as_ref());
    let old = old_positions_frame(
        id,
        &serde_json::to_string(observation).unwrap(),
        truth
            .map(|truth| serde_json::to_string(truth).unwrap())
            .as_deref(),
    );
    assert_eq!(line, old, "the old hand-written frame");
    let frame = ResponseFrame {
        id,
        response: Response::Positions {
            observation: observation.clone(),
            truth: truth.cloned(),
        },
    };
    assert_eq!(line, encode(&frame), "serde's encoding of the frame");
    let decoded: ResponseFrame = serde_json::from_str(&line).unwrap();
    assert_eq!(decoded.id, id);
}

#[test]
fn the_frames_are_the_old_hand_written_ones() {
    for observation in observations() {
        let truth = truth_of(&observation);
        for id in [None, Some(0), Some(7), Some(u64::MAX)] {
            check(id, &observation, None);
            check(id, &observation, Some(&truth));
        }
    }
}

#[test]
fn batched_frames_are_the_old_batch() {
    // The hub holds a batching subscription's pushes in one text, a newline between two frames.
    let (mut new, mut old) = (String::new(), String::new());
    for (index, observation) in observations().iter().enumerate() {
        let truth = (index % 2 == 0).then(|| truth_of(observation));
        if index > 0 {
            new.push('\n');
            old.push('\n');
        }
        write_positions_frame(
            &mut new,
            None,
            &EncodedObservation::new(observation),
            truth.as_ref().map(EncodedTruth::new).as_ref(),
        );
        old_write_positions_frame(
            &mut old,
            None,
            &serde_json::to_string(observation).unwrap(),
            truth
                .map(|truth| serde_json::to_string(&truth).unwrap())
                .as_deref(),
        );
    }
    assert_eq!(new, old);
    assert_eq!(new.lines().count(), 3);
}

#[test]
fn a_frame_reads_as_written() {
    let observation = &observations()[1];
    let line = positions_frame(Some(3), &EncodedObservation::new(observation), None);
    assert_eq!(
        line,
        concat!(
            r#"{"id":3,"type":"positions","observation":{"step":12345,"time_ns":1234500000000,"robots":["#,
            r#"{"robot":0,"pose":{"position":[-1999.25,-1499.875],"heading":-3.141592653589793}},"#,
            r#"{"robot":1,"pose":null},"#,
            r#"{"robot":2,"pose":{"position":[1234.5678901234,-0.001],"heading":2.5e-7}},"#,
            r#"{"robot":3,"pose":{"position":[-0.0,17.0],"heading":-1e-12}}],"#,
            r#""ball":[-511.0625,-73.33333333333333]}}"#
        )
    );
}
