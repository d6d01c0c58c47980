//! Stalled peers: a client that stops reading, or stops talking, costs only itself. The barrier releases, the
//! others keep their sessions, and the server still stops when told.
//!
//! No test sleeps for timing: each waits for an event (a reply, a closed socket, a thread's end), with a generous
//! failsafe so that a regression fails instead of hanging.

use std::io::Write;
use std::net::TcpStream;
use std::sync::mpsc;
use std::thread;
use std::time::Duration;

use monitor_server::{BackgroundServer, Config};
use protocol::{ErrorCode, Response};
use serde_json::json;

use crate::raw_client::{RawClient, expect_error, noiseless};

/// How long a test waits for an event before it calls the server stuck.
const FAILSAFE: Duration = Duration::from_secs(30);

/// Writes `frame` over and over until the server closes the connection or `limit` frames are written; returns
/// how many were written.
fn flood(mut stream: TcpStream, frame: String, limit: usize) -> usize {
    let line = format!("{frame}\n");
    for written in 0..limit {
        if stream.write_all(line.as_bytes()).is_err() {
            return written;
        }
    }
    limit
}

/// A robot that pipelines walks and never reads its replies is dropped; the other robot's barrier releases.
#[test]
fn a_robot_that_never_reads_is_dropped_and_the_barrier_releases() {
    let config = Config {
        max_queued_bytes: 256 * 1024,
        write_timeout: Duration::from_millis(500),
        ..noiseless(2)
    };
    let server = BackgroundServer::start(config).unwrap();
    let mut good = RawClient::hello(server.address(), "robot");
    let flooder = RawClient::hello_with_small_receive_buffer(server.address(), "robot");
    let stream = flooder.stream();
    let (done, flood_ended) = mpsc::channel();
    thread::spawn(move || {
        let walk = json!({"id": 1, "type": "walk", "command": "stop"}).to_string();
        let _ = done.send(flood(stream, walk, usize::MAX));
    });
    // The good robot walks on while the flooder fills its queue, and after the flooder has been dropped.
    let mut id = 0;
    let mut after_the_drop = 0;
    while after_the_drop < 10 {
        id += 1;
        let walked = good.walk(id, "stop");
        assert!(
            matches!(walked.response, Response::Walked { .. }),
            "walk {id}: {walked:?}"
        );
        if flood_ended.try_recv().is_ok() || after_the_drop > 0 {
            after_the_drop += 1;
        }
    }
}

/// The server stops when told although a client subscribed to the camera never reads its pushes.
#[test]
fn shutdown_completes_while_a_client_never_reads() {
    // Neither the queue nor the write deadline drops the client before the stop.
    let config = Config {
        max_queued_bytes: 256 * 1024 * 1024,
        write_timeout: Duration::from_secs(600),
        ..noiseless(6)
    };
    let server = BackgroundServer::start(config).unwrap();
    let mut robot = RawClient::hello(server.address(), "robot");
    let mut observer = RawClient::hello_with_small_receive_buffer(server.address(), "observer");
    let subscribed =
        observer.request(json!({"id": 1, "type": "subscribe", "every_steps": 1, "truth": true}));
    assert!(
        matches!(subscribed.response, Response::Subscribed { .. }),
        "{subscribed:?}"
    );
    // Some 10 MB of pushes: megabytes more than the sockets' buffers hold, so the server has frames for the
    // observer that it cannot write.
    for id in 0..10_000 {
        let walked = robot.walk(id, "left_turn");
        assert!(
            matches!(walked.response, Response::Walked { .. }),
            "{walked:?}"
        );
    }
    let (stopped, server_stopped) = mpsc::channel();
    thread::spawn(move || {
        server.stop();
        let _ = stopped.send(());
    });
    server_stopped
        .recv_timeout(FAILSAFE)
        .expect("the server stops although a client never reads");
    drop(observer);
}

/// The idle timeout counts a robot's own silence, not the time it waits at the barrier for a silent robot.
#[test]
fn robots_waiting_at_the_barrier_are_not_idle() {
    let config = Config {
        idle_timeout: Duration::from_millis(300),
        ..noiseless(3)
    };
    let server = BackgroundServer::start(config).unwrap();
    let mut waiting = [
        RawClient::hello(server.address(), "robot"),
        RawClient::hello(server.address(), "robot"),
    ];
    let mut silent = RawClient::hello(server.address(), "robot");
    // Each waiting robot walks, and a ping answered means the server has taken its walk.
    for robot in &mut waiting {
        robot.send(json!({"id": 1, "type": "walk", "command": "stop"}));
        let pong = robot.request(json!({"id": 2, "type": "ping"}));
        assert!(matches!(pong.response, Response::Pong { .. }), "{pong:?}");
    }
    // The silent robot spoke last, so under a clock that counted waiting it would outlast the others.
    let pong = silent.request(json!({"id": 3, "type": "ping"}));
    assert!(matches!(pong.response, Response::Pong { .. }), "{pong:?}");
    let notice = silent.receive().expect("an idle-timeout notice");
    expect_error(&notice, None, ErrorCode::IdleTimeout);
    assert!(silent.closed());
    for robot in &mut waiting {
        let walked = robot.reply();
        assert_eq!(walked.id, Some(1), "{walked:?}");
        assert!(
            matches!(walked.response, Response::Walked { step: 1, .. }),
            "{walked:?}"
        );
    }
}

/// A walk that waited at the barrier for longer than the idle timeout leaves its robot the whole timeout to say its
/// next word: the silence counts from the world's answer, not from the walk.
#[test]
fn a_robot_answered_after_a_long_wait_at_the_barrier_has_the_whole_idle_timeout_to_speak() {
    let config = Config {
        idle_timeout: Duration::from_millis(300),
        ..noiseless(2)
    };
    let server = BackgroundServer::start(config).unwrap();
    // The silent robot spoke first: it is closed, and the barrier released, before the waiting robot's own word is
    // a timeout old.
    let mut silent = RawClient::hello(server.address(), "robot");
    let mut waiting = RawClient::hello(server.address(), "robot");
    waiting.send(json!({"id": 1, "type": "walk", "command": "stop"}));
    let pong = waiting.request(json!({"id": 2, "type": "ping"}));
    assert!(matches!(pong.response, Response::Pong { .. }), "{pong:?}");
    // Its idle notice comes a timeout after the waiting robot's last word, and before a timeout after the answer.
    let mut clock = RawClient::hello(server.address(), "observer");
    let notice = silent.receive().expect("an idle-timeout notice");
    expect_error(&notice, None, ErrorCode::IdleTimeout);
    let walked = waiting.reply();
    assert!(
        matches!(walked.response, Response::Walked { step: 1, .. }),
        "{walked:?}"
    );
    let notice = clock.receive().expect("the clock's idle-timeout notice");
    expect_error(&notice, None, ErrorCode::IdleTimeout);
    let pong = waiting.request(json!({"id": 3, "type": "ping"}));
    assert!(
        matches!(pong.response, Response::Pong { .. }),
        "the robot answered after its wait was closed: {pong:?}"
    );
}

/// A subscriber waits for the world: while a lockstep world stands still it hears nothing and has nothing to say,
/// and is not idle; an observer that subscribed to nothing is.
#[test]
fn a_subscriber_is_not_idle_while_the_world_stands_still() {
    let config = Config {
        idle_timeout: Duration::from_millis(300),
        ..noiseless(1)
    };
    let server = BackgroundServer::start(config).unwrap();
    let mut subscriber = RawClient::hello(server.address(), "observer");
    let subscribed = subscriber.request(json!({"id": 1, "type": "subscribe", "every_steps": 1}));
    assert!(
        matches!(subscribed.response, Response::Subscribed { .. }),
        "{subscribed:?}"
    );
    // Opened after the subscriber's last word, so its idle notice comes after the subscriber's would.
    let mut quiet = RawClient::hello(server.address(), "observer");
    let notice = quiet.receive().expect("an idle-timeout notice");
    expect_error(&notice, None, ErrorCode::IdleTimeout);
    assert!(quiet.closed());
    let pong = subscriber.request(json!({"id": 2, "type": "ping"}));
    assert!(
        matches!(pong.response, Response::Pong { .. }),
        "the subscriber was closed: {pong:?}"
    );
}

/// A connection that never says `hello` is closed at the hello deadline, whatever it sends instead.
#[test]
fn a_connection_that_never_says_hello_is_closed() {
    let config = Config {
        hello_timeout: Duration::from_millis(200),
        ..noiseless(1)
    };
    let server = BackgroundServer::start(config).unwrap();
    let mut mute = RawClient::connect(server.address());
    let (done, blank_lines_ended) = mpsc::channel();
    let stream = mute.stream();
    // Blank lines are not frames: they must not keep a connection alive.
    thread::spawn(move || {
        let _ = done.send(flood(stream, String::new(), usize::MAX));
    });
    let notice = mute.receive().expect("a notice before the close");
    let message = expect_error(&notice, None, ErrorCode::IdleTimeout);
    assert!(message.contains("hello"), "{message}");
    assert!(mute.closed());
    blank_lines_ended
        .recv_timeout(FAILSAFE)
        .expect("the server closed the connection");
}

/// Connections beyond the cap of those waiting to say `hello` are refused; one that says it makes room.
#[test]
fn connections_waiting_for_hello_are_capped() {
    let config = Config {
        max_unopened: 3,
        ..noiseless(1)
    };
    let server = BackgroundServer::start(config).unwrap();
    let mut waiting: Vec<RawClient> = (0..3)
        .map(|_| RawClient::connect(server.address()))
        .collect();
    // A ping answered (with an out-of-order error) means the server counts the connection.
    for (id, client) in waiting.iter_mut().enumerate() {
        let refused = client.request(json!({"id": id, "type": "ping"}));
        expect_error(&refused, Some(id as u64), ErrorCode::OutOfOrder);
    }
    let mut one_too_many = RawClient::connect(server.address());
    let refusal = one_too_many.receive().expect("a refusal");
    let message = expect_error(&refusal, None, ErrorCode::Forbidden);
    assert!(message.contains("hello"), "{message}");
    assert!(one_too_many.closed());
    // Once one of them opens its session, a new connection is served.
    let welcome =
        waiting[0].request(json!({"id": 9, "type": "hello", "version": 1, "role": "observer"}));
    assert!(
        matches!(welcome.response, Response::Welcome { .. }),
        "{welcome:?}"
    );
    let mut late = RawClient::connect(server.address());
    let refused = late.request(json!({"id": 10, "type": "ping"}));
    expect_error(&refused, Some(10), ErrorCode::OutOfOrder);
}
