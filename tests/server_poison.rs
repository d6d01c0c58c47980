//! Poison: no number a client sends can put a non-finite or impossible value into the world, and no request
//! carries fields the protocol does not define.

use monitor_server::BackgroundServer;
use protocol::{ErrorCode, Response};
use serde_json::json;

use crate::raw_client::{RawClient, expect_error, noiseless};

/// A placement the physics cannot hold is refused naming the field, and every client goes on reading whole
/// frames (no `null` where a number belongs).
#[test]
fn placements_the_physics_cannot_hold_are_refused() {
    let config = monitor_server::Config {
        allow_placement: true,
        ..noiseless(2)
    };
    let server = BackgroundServer::start(config).unwrap();
    let mut robot = RawClient::hello(server.address(), "robot");
    let mut other = RawClient::hello(server.address(), "robot");
    let refused = [
        (json!({"position": [0.0, 0.0], "heading": 1e308}), "heading"),
        (json!({"position": [0.0, 0.0], "heading": -1e39}), "heading"),
        (
            json!({"position": [1e308, 0.0], "heading": 0.0}),
            "position",
        ),
        (
            json!({"position": [0.0, -1e300], "heading": 0.0}),
            "position",
        ),
    ];
    for (id, (pose, field)) in refused.into_iter().enumerate() {
        let reply =
            robot.request(json!({"id": id, "type": "place_robot", "robot": 0, "pose": pose}));
        let message = expect_error(&reply, Some(id as u64), ErrorCode::OutOfRange);
        assert!(message.contains(field), "{message}");
    }
    let reply = robot.request(json!({"id": 10, "type": "place_ball", "position": [1e308, 1e308]}));
    expect_error(&reply, Some(10), ErrorCode::OutOfRange);
    // Both robots still walk and read the camera; a NaN would have been encoded as `null` and refused here.
    for id in 11..15 {
        robot.send(json!({"id": id, "type": "walk", "command": "left_turn"}));
        let walked = other.walk(id, "move_forward");
        assert!(
            matches!(walked.response, Response::Walked { .. }),
            "{walked:?}"
        );
        assert!(matches!(robot.reply().response, Response::Walked { .. }));
    }
    let positions = other.request(json!({"id": 20, "type": "positions"}));
    let Response::Positions { observation, .. } = positions.response else {
        panic!("{positions:?}");
    };
    for sighting in observation.robots {
        let pose = sighting.pose.expect("a noiseless camera sees every robot");
        assert!(
            pose.heading.is_finite() && pose.position.x.is_finite(),
            "{pose:?}"
        );
    }
}

/// Every request refuses a field it does not define, those without fields included.
#[test]
fn unknown_fields_are_refused_on_every_request() {
    let server = BackgroundServer::start(noiseless(1)).unwrap();
    let mut robot = RawClient::hello(server.address(), "robot");
    let requests = [
        json!({"id": 1, "type": "ping", "extra": 1}),
        json!({"id": 2, "type": "positions", "extra": 1}),
        json!({"id": 3, "type": "unsubscribe", "extra": 1}),
        json!({"id": 4, "type": "readings", "extra": 1}),
        json!({"id": 5, "type": "bye", "extra": 1}),
        json!({"id": 6, "type": "walk", "command": "stop", "extra": 1}),
        json!({"id": 7, "type": "subscribe", "every_steps": 1, "extra": 1}),
    ];
    for request in requests {
        let id = request["id"].as_u64();
        let reply = robot.request(request);
        let message = expect_error(&reply, id, ErrorCode::BadRequest);
        assert!(message.contains("extra"), "{message}");
    }
    // The refused `bye` did not close the session.
    let pong = robot.request(json!({"id": 8, "type": "ping"}));
    assert!(matches!(pong.response, Response::Pong { .. }), "{pong:?}");
}
