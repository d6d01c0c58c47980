//! The monitor server over real TCP: the handshake, the services, the clock, and every kind of bad input.

use std::net::SocketAddr;
use std::time::Duration;

use monitor_server::{BackgroundServer, Config, ServerError};
use protocol::{ClockMode, ErrorCode, Response, ResponseFrame};
use serde_json::json;

use crate::raw_client::{RawClient, expect_error, noiseless};

fn robot_x(frame: &ResponseFrame, robot: usize) -> f64 {
    match &frame.response {
        Response::Positions { observation, .. } => {
            observation.robots[robot].pose.unwrap().position.x
        }
        other => panic!("expected positions, got {other:?}"),
    }
}

/// The welcome carries the session's facts: body, pitch, control period, clock.
#[test]
fn handshake_answers_with_the_session_facts() {
    let server = BackgroundServer::start(noiseless(2)).unwrap();
    let mut client = RawClient::connect(server.address());
    let welcome = client.request(json!({"id": 41, "type": "hello", "version": 1, "role": "robot"}));
    assert_eq!(welcome.id, Some(41));
    let Response::Welcome {
        version, session, ..
    } = welcome.response
    else {
        panic!("{welcome:?}")
    };
    assert_eq!(version, 1);
    assert_eq!(session.robot, Some(sim::RobotId(0)));
    assert_eq!(session.robot_count, 2);
    assert_eq!(session.pitch.length, 4000.0);
    assert_eq!(session.pitch.landmarks.len(), 6);
    assert_eq!(session.control_period_ns, 100_000_000);
    assert_eq!(session.clock, ClockMode::Lockstep);
    assert!(!session.placement_allowed);
    let mut second = RawClient::connect(server.address());
    let welcome = second.request(json!({"id": 1, "type": "hello", "version": 1, "role": "robot"}));
    let Response::Welcome { session, .. } = welcome.response else {
        panic!()
    };
    assert_eq!(session.robot, Some(sim::RobotId(1)));
}

/// A client speaking another protocol version gets a clear error and a clean close.
#[test]
fn version_mismatch_is_refused_and_closed() {
    let server = BackgroundServer::start(noiseless(1)).unwrap();
    let mut client = RawClient::connect(server.address());
    let reply = client.request(json!({"id": 1, "type": "hello", "version": 2, "role": "robot"}));
    let message = expect_error(&reply, Some(1), ErrorCode::VersionMismatch);
    assert!(
        message.contains("version 1") && message.contains('2'),
        "{message}"
    );
    assert!(client.closed());
}

/// Walking commands move the robot, as the monitor then reports.
#[test]
fn walking_forward_moves_the_robot() {
    let server = BackgroundServer::start(noiseless(1)).unwrap();
    let mut robot = RawClient::hello(server.address(), "robot");
    let start = robot_x(&robot.request(json!({"id": 1, "type": "positions"})), 0);
    for id in 0..10 {
        let reply = robot.walk(10 + id, "move_forward");
        let Response::Walked {
            step,
            time_ns,
            readings,
        } = reply.response
        else {
            panic!("{reply:?}")
        };
        assert_eq!(step, id + 1);
        assert_eq!(time_ns, (id + 1) * 100_000_000);
        assert!(readings.ball.is_some(), "the ball ahead is seen");
    }
    let end = robot_x(&robot.request(json!({"id": 2, "type": "positions"})), 0);
    // The default walk is 150 mm/s: ten 100 ms periods make about 150 mm.
    assert!(
        (end - start - 150.0).abs() < 15.0,
        "moved {} mm",
        end - start
    );
}

/// Two servers with the same seed, given the same commands, answer byte for byte the same (with all noise on).
#[test]
fn lockstep_is_deterministic_for_a_seed() {
    fn transcript(seed: u64) -> Vec<String> {
        let server = BackgroundServer::start(Config {
            seed,
            ..Config::default()
        })
        .unwrap();
        let mut robot = RawClient::hello(server.address(), "robot");
        let commands = [
            "move_forward",
            "left_turn",
            "left_forward",
            "right_forward",
            "right_turn",
            "stop",
        ];
        let mut lines = Vec::new();
        for id in 0..120u64 {
            let command = commands[(id as usize * 7 + id as usize / 5) % commands.len()];
            lines.push(format!("{:?}", robot.walk(id, command)));
            lines.push(format!(
                "{:?}",
                robot.request(json!({"id": 1000 + id, "type": "positions"}))
            ));
        }
        lines
    }
    let first = transcript(7);
    assert_eq!(first, transcript(7));
    assert_ne!(first, transcript(8), "another seed draws other noise");
}

/// In lockstep the world waits for every robot's command; a robot that has walked gets its reply only then.
#[test]
fn lockstep_barrier_waits_for_every_robot() {
    let server = BackgroundServer::start(noiseless(2)).unwrap();
    let mut a = RawClient::hello(server.address(), "robot");
    let mut b = RawClient::hello(server.address(), "robot");
    a.send(json!({"id": 1, "type": "walk", "command": "move_forward"}));
    // The ping is answered before the walk: the world has not stepped without b.
    let pong = a.request(json!({"id": 2, "type": "ping"}));
    assert_eq!(pong.id, Some(2));
    assert!(
        matches!(pong.response, Response::Pong { step: 0, .. }),
        "{pong:?}"
    );
    let second = a.request(json!({"id": 3, "type": "walk", "command": "stop"}));
    expect_error(&second, Some(3), ErrorCode::OutOfOrder);
    let b_walked = b.walk(4, "stop");
    assert!(
        matches!(b_walked.response, Response::Walked { step: 1, .. }),
        "{b_walked:?}"
    );
    let a_walked = a.reply();
    assert_eq!(a_walked.id, Some(1));
    assert!(
        matches!(a_walked.response, Response::Walked { step: 1, .. }),
        "{a_walked:?}"
    );
    // When b leaves, the barrier no longer waits for it.
    drop(b);
    let mut steps = 0;
    for id in 10..13 {
        if let Response::Walked { step, .. } = a.walk(id, "stop").response {
            steps = step;
        }
    }
    assert_eq!(steps, 4);
}

/// A robot walks only its own body; observers walk none; a taken body cannot be claimed.
#[test]
fn a_robot_cannot_drive_another_robots_body() {
    let mut config = noiseless(2);
    config.allow_placement = true;
    let server = BackgroundServer::start(config).unwrap();
    let mut a = RawClient::hello(server.address(), "robot");
    let mut b = RawClient::hello(server.address(), "robot");
    let mut observer = RawClient::hello(server.address(), "observer");
    let before = observer.request(json!({"id": 1, "type": "positions"}));
    for id in 0..10 {
        a.send(json!({"id": id, "type": "walk", "command": "move_forward"}));
        b.walk(id, "stop");
        a.reply();
    }
    let after = observer.request(json!({"id": 2, "type": "positions"}));
    assert!(robot_x(&after, 0) - robot_x(&before, 0) > 100.0);
    assert!(
        (robot_x(&after, 1) - robot_x(&before, 1)).abs() < 1.0,
        "b's body stood still"
    );
    let placed = b.request(json!({"id": 3, "type": "place_robot", "robot": 0,
        "pose": {"position": [0.0, 0.0], "heading": 0.0}}));
    expect_error(&placed, Some(3), ErrorCode::Forbidden);
    let walked = observer.request(json!({"id": 4, "type": "walk", "command": "move_forward"}));
    expect_error(&walked, Some(4), ErrorCode::Forbidden);
    let mut thief = RawClient::connect(server.address());
    let refused =
        thief.request(json!({"id": 5, "type": "hello", "version": 1, "role": "robot", "robot": 0}));
    expect_error(&refused, Some(5), ErrorCode::NoBody);
}

/// Every kind of bad input gets an error naming the problem, and another client is served meanwhile.
#[test]
fn bad_input_gets_errors_and_disturbs_nobody() {
    let mut config = noiseless(2);
    config.allow_placement = true;
    config.max_frame_bytes = 4096;
    let server = BackgroundServer::start(config).unwrap();
    let mut good = RawClient::hello(server.address(), "robot");
    let mut bad = RawClient::connect(server.address());

    let early = bad.request(json!({"id": 1, "type": "positions"}));
    assert!(expect_error(&early, Some(1), ErrorCode::OutOfOrder).contains("hello"));
    bad.send_raw(b"{\"id\": 2, \"type\": \"hel\n");
    expect_error(&bad.receive().unwrap(), None, ErrorCode::Malformed);
    bad.send_raw(b"\xff\xfe\n");
    expect_error(&bad.receive().unwrap(), None, ErrorCode::Malformed);
    bad.send_raw(b"{\"id\": 3, \"type\": \"place_ball\", \"position\": [NaN, 0]}\n");
    expect_error(&bad.receive().unwrap(), None, ErrorCode::Malformed);
    let hello = bad.request(json!({"id": 4, "type": "hello", "version": 1, "role": "robot"}));
    assert!(matches!(hello.response, Response::Welcome { .. }));
    let cases = [
        (
            json!({"id": 5, "type": "teleport"}),
            ErrorCode::BadRequest,
            "teleport",
        ),
        (
            json!({"id": 6, "type": "walk", "command": 3}),
            ErrorCode::BadRequest,
            "invalid type",
        ),
        (
            json!({"id": 7, "type": "walk"}),
            ErrorCode::BadRequest,
            "command",
        ),
        (
            json!({"id": 8, "type": "subscribe", "every_steps": 0}),
            ErrorCode::OutOfRange,
            "every_steps",
        ),
        (
            json!({"id": 9, "type": "subscribe", "every_steps": -3}),
            ErrorCode::BadRequest,
            "invalid value",
        ),
        (
            json!({"id": 10, "type": "place_ball", "position": [1e300, 0.0]}),
            ErrorCode::OutOfRange,
            "",
        ),
        (
            json!({"id": 11, "type": "hello", "version": 1, "role": "robot"}),
            ErrorCode::OutOfOrder,
            "already open",
        ),
    ];
    for (frame, code, needle) in cases {
        let reply = bad.request(frame.clone());
        let message = expect_error(&reply, frame["id"].as_u64(), code);
        assert!(message.contains(needle), "{frame}: {message}");
        // The well-behaved robot is still served between the bad frames.
        let pong = good.request(json!({"id": 99, "type": "ping"}));
        assert!(matches!(pong.response, Response::Pong { .. }));
    }
    // An oversized frame is answered, then the connection is closed; the other client is untouched.
    let huge = format!(
        "{{\"id\": 12, \"type\": \"ping\", \"pad\": \"{}\"}}\n",
        "x".repeat(10_000)
    );
    bad.send_raw(huge.as_bytes());
    expect_error(&bad.receive().unwrap(), None, ErrorCode::FrameTooLarge);
    assert!(bad.closed());
    // A truncated frame followed by a close does not disturb the server.
    let mut truncated = RawClient::connect(server.address());
    truncated.send_raw(b"{\"id\": 13, \"type\": \"hel");
    drop(truncated);
    // The bad client's body was freed, so the barrier needs only the good robot.
    let walked = good.walk(100, "stop");
    assert!(
        matches!(walked.response, Response::Walked { step: 1, .. }),
        "{walked:?}"
    );
}

/// A connection that sends nothing is told so and closed.
#[test]
fn idle_connections_time_out() {
    let config = Config {
        idle_timeout: Duration::from_millis(200),
        ..noiseless(1)
    };
    let server = BackgroundServer::start(config).unwrap();
    let mut idle = RawClient::hello(server.address(), "observer");
    let notice = idle.receive().expect("an idle-timeout notice");
    expect_error(&notice, None, ErrorCode::IdleTimeout);
    assert!(idle.closed());
}

/// Stopping the server tells every client and closes the connections.
#[test]
fn shutdown_is_graceful() {
    let server = BackgroundServer::start(noiseless(1)).unwrap();
    let mut robot = RawClient::hello(server.address(), "robot");
    server.stop();
    expect_error(&robot.receive().unwrap(), None, ErrorCode::ShuttingDown);
    assert!(robot.closed());
}

/// Observers can subscribe to positions pushed at a rate of control periods.
#[test]
fn subscriptions_push_positions() {
    let server = BackgroundServer::start(noiseless(1)).unwrap();
    let mut robot = RawClient::hello(server.address(), "robot");
    let mut observer = RawClient::hello(server.address(), "observer");
    let subscribed = observer.request(json!({"id": 1, "type": "subscribe", "every_steps": 2}));
    assert!(matches!(
        subscribed.response,
        Response::Subscribed { every_steps: 2 }
    ));
    for id in 0..6 {
        robot.walk(id, "move_forward");
    }
    let ping = observer.request(json!({"id": 2, "type": "ping"}));
    let mut steps = Vec::new();
    // The pushes arrived before the ping's answer, because they were sent first.
    let mut frame = ping;
    while frame.id.is_none() {
        let Response::Positions { observation, .. } = frame.response else {
            panic!("{frame:?}")
        };
        steps.push(observation.step);
        frame = observer.receive().unwrap();
    }
    assert_eq!(steps, [2, 4, 6]);
}

/// A batching subscription writes its pushes `batch` at a time, and any request writes the ones held back
/// before its reply; a batch outside 1 ..= 256 is refused.
#[test]
fn batched_subscriptions_write_every_push_in_order() {
    let server = BackgroundServer::start(noiseless(1)).unwrap();
    let mut robot = RawClient::hello(server.address(), "robot");
    let mut observer = RawClient::hello(server.address(), "observer");
    for (id, batch) in [(1, 0), (2, 257)] {
        let refused = observer.request(
            json!({"id": id, "type": "subscribe", "every_steps": 1, "truth": true, "batch": batch}),
        );
        let message = expect_error(&refused, Some(id), ErrorCode::OutOfRange);
        assert!(message.contains("batch"), "{message}");
    }
    let subscribed = observer.request(
        json!({"id": 3, "type": "subscribe", "every_steps": 1, "truth": true, "batch": 4}),
    );
    assert!(
        matches!(subscribed.response, Response::Subscribed { every_steps: 1 }),
        "{subscribed:?}"
    );
    let mut steps = Vec::new();
    let mut push = |frame: ResponseFrame| match frame.response {
        Response::Positions {
            observation,
            truth: Some(_),
        } => steps.push(observation.step),
        Response::Event { .. } => {}
        other => panic!("{other:?}"),
    };
    // Two whole batches arrive without being asked for.
    for id in 0..8 {
        robot.walk(10 + id, "move_forward");
    }
    for _ in 0..8 {
        push(observer.receive().unwrap());
    }
    // Half a batch is written before the ping's answer.
    for id in 0..2 {
        robot.walk(20 + id, "move_forward");
    }
    observer.send(json!({"id": 4, "type": "ping"}));
    let mut frame = observer.receive().unwrap();
    while frame.id.is_none() {
        push(frame);
        frame = observer.receive().unwrap();
    }
    assert!(
        matches!(frame.response, Response::Pong { step: 10, .. }),
        "{frame:?}"
    );
    assert_eq!(steps, (1..=10).collect::<Vec<_>>());
}

/// The referee's events reach the robot, before the `walked` reply of their step.
#[test]
fn referee_events_reach_the_robot() {
    let mut config = noiseless(1);
    config.allow_placement = true;
    let server = BackgroundServer::start(config).unwrap();
    let mut robot = RawClient::hello(server.address(), "robot");
    // A ball at rest against the side wall is stuck; the referee returns it after 3 s (30 periods).
    let placed = robot.request(json!({"id": 1, "type": "place_ball", "position": [500.0, 1455.0]}));
    assert!(
        matches!(placed.response, Response::Placed { .. }),
        "{placed:?}"
    );
    let mut event_step = None;
    for id in 0..60 {
        robot.send(json!({"id": 10 + id, "type": "walk", "command": "stop"}));
        loop {
            let frame = robot.receive().unwrap();
            match frame.response {
                Response::Event {
                    step,
                    event: sim::WorldEvent::BallReturned { .. },
                    ..
                } => event_step = Some(step),
                Response::Walked { step, .. } => {
                    if let Some(event) = event_step {
                        assert_eq!(event, step, "the event comes before its step's reply");
                    }
                    break;
                }
                _ => {}
            }
        }
        if event_step.is_some() {
            break;
        }
    }
    assert!(
        event_step.is_some_and(|step| (30..=40).contains(&step)),
        "{event_step:?}"
    );
}

/// In real-time mode the world runs on its own timer; walks are answered after the period that executed them.
#[test]
fn real_time_mode_steps_on_its_own() {
    let config = Config {
        clock: ClockMode::RealTime { speed: 50.0 },
        ..noiseless(1)
    };
    let server = BackgroundServer::start(config).unwrap();
    let mut robot = RawClient::hello(server.address(), "robot");
    let mut last = 0;
    for id in 0..5 {
        let Response::Walked { step, .. } = robot.walk(id, "move_forward").response else {
            panic!()
        };
        assert!(step > last);
        last = step;
    }
    // Without any command the world still advances: a later ping sees a later step.
    let readings = robot.request(json!({"id": 10, "type": "readings"}));
    assert!(matches!(readings.response, Response::Readings { .. }));
    let mut observer = RawClient::hello(server.address(), "observer");
    observer.request(json!({"id": 1, "type": "subscribe", "every_steps": 1}));
    let pushed = observer.receive().unwrap();
    let Response::Positions { observation, .. } = pushed.response else {
        panic!("{pushed:?}")
    };
    assert!(
        observation.step > last,
        "the world moved on without a command"
    );
}

/// Beyond loopback the server refuses to start without a token, and then refuses a wrong one.
#[test]
fn a_token_is_required_beyond_loopback() {
    let any = SocketAddr::from(([0, 0, 0, 0], 0));
    let refused = BackgroundServer::start_on(any, noiseless(1)).unwrap_err();
    assert!(
        matches!(refused, ServerError::TokenRequired(_)),
        "{refused}"
    );
    let config = Config {
        token: Some("s3cret".into()),
        ..noiseless(1)
    };
    let server = BackgroundServer::start_on(any, config).unwrap();
    let address = SocketAddr::from(([127, 0, 0, 1], server.address().port()));
    for token in [None, Some("wrong")] {
        let mut client = RawClient::connect(address);
        let mut hello = json!({"id": 1, "type": "hello", "version": 1, "role": "observer"});
        if let Some(token) = token {
            hello["token"] = json!(token);
        }
        expect_error(&client.request(hello), Some(1), ErrorCode::Unauthorized);
        assert!(client.closed());
    }
    let mut client = RawClient::connect(address);
    let hello =
        json!({"id": 1, "type": "hello", "version": 1, "role": "observer", "token": "s3cret"});
    assert!(matches!(
        client.request(hello).response,
        Response::Welcome { .. }
    ));
}

/// In simulation an observer may ask for the ground truth with its pushes (for logs); a robot may not.
#[test]
fn ground_truth_is_for_observers_only() {
    let server = BackgroundServer::start(Config::default()).unwrap();
    let mut robot = RawClient::hello(server.address(), "robot");
    let refused =
        robot.request(json!({"id": 1, "type": "subscribe", "every_steps": 1, "truth": true}));
    expect_error(&refused, Some(1), ErrorCode::Forbidden);
    let mut observer = RawClient::hello(server.address(), "observer");
    observer.request(json!({"id": 2, "type": "subscribe", "every_steps": 1, "truth": true}));
    robot.walk(3, "move_forward");
    let pushed = observer.receive().unwrap();
    let Response::Positions {
        observation,
        truth: Some(truth),
    } = pushed.response
    else {
        panic!("{pushed:?}")
    };
    assert_eq!(observation.step, 1);
    assert_eq!(truth.robots.len(), 1);
    // The camera is noisy by default, the truth is not: they differ a little, never a lot.
    if let Some(seen) = observation.robots[0].pose {
        let error = (seen.position - truth.robots[0].position).norm();
        assert!(error > 0.0 && error < 100.0, "{error}");
    }
}
