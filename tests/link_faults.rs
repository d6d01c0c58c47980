//! The client's link against monitors that fail without closing: one that accepts and never answers, one that
//! goes silent mid-exchange (a frozen process, a half-open link), and one whose reply legitimately waits (the
//! lockstep barrier) while it still answers pings. Each fake monitor is a std `TcpListener` thread in the test.
//! And the log's ground-truth connection across a monitor restarted on the same port.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::mpsc;
use std::time::Duration;

use monitor_server::BackgroundServer;
use protocol::{
    ClockMode, PROTOCOL_VERSION, Request, Response, ResponseFrame, SessionFacts, decode_request,
    encode,
};
use robot_client::link::{Body, TcpBody};
use robot_client::{
    ClientError, ControlPeriodRecord, Heartbeat, LOG_FILE, LearningObserver, LinkConfig,
    NoopObserver, ReconnectPolicy, WorldLink, learn_logged,
};
use robot_log::McapLog;
use sim::{OnboardReadings, RobotId, WalkingCommand};

use crate::util::{
    BALL_CHASING_ALONE, learn_options, server_config, small_learning, temporary_dir,
};

/// How long a test waits for the client before it calls the client stuck: far beyond the test's link settings, so
/// it only fires when the client would block for ever.
const FAILSAFE: Duration = Duration::from_secs(30);

/// A link to a fake monitor at `address`: one reconnection attempt, a ping after 20 ms of quiet, lost after
/// 200 ms of silence.
fn fake_link(address: SocketAddr) -> LinkConfig {
    LinkConfig {
        reconnect: ReconnectPolicy {
            attempts: 1,
            initial_delay: Duration::from_millis(1),
            max_delay: Duration::from_millis(1),
        },
        heartbeat: Heartbeat {
            interval: Duration::from_millis(20),
            timeout: Duration::from_millis(200),
        },
        ..LinkConfig::new(address)
    }
}

/// The session facts a fake monitor welcomes a robot with.
fn facts() -> SessionFacts {
    SessionFacts {
        robot: Some(RobotId(0)),
        robot_count: 1,
        pitch: sim::Pitch::default(),
        control_period_ns: 100_000_000,
        clock: ClockMode::Lockstep,
        step: 0,
        placement_allowed: false,
    }
}

/// One request read by a fake monitor: its id and what it asked.
fn read_request(reader: &mut BufReader<TcpStream>) -> Option<(u64, Request)> {
    let mut line = String::new();
    match reader.read_line(&mut line) {
        Ok(0) | Err(_) => None,
        Ok(_) => {
            let frame = decode_request(line.trim_end()).expect("the client sends valid frames");
            Some((frame.id, frame.request))
        }
    }
}

/// Writes one reply of a fake monitor.
fn reply(stream: &mut TcpStream, id: u64, response: Response) {
    let mut text = encode(&ResponseFrame {
        id: Some(id),
        response,
    });
    text.push('\n');
    stream
        .write_all(text.as_bytes())
        .expect("the reply is written");
}

/// Reads a `hello` and answers it with a welcome.
fn welcome(reader: &mut BufReader<TcpStream>, stream: &mut TcpStream) {
    let (id, request) = read_request(reader).expect("a hello");
    assert!(matches!(request, Request::Hello { .. }), "{request:?}");
    reply(
        stream,
        id,
        Response::Welcome {
            version: PROTOCOL_VERSION,
            server: "fake monitor".into(),
            session: facts(),
        },
    );
}

/// Reads (and drops) whatever the client sends until it closes, never answering: a frozen monitor whose kernel
/// still acknowledges the bytes.
fn never_answer(mut reader: BufReader<TcpStream>) {
    while read_request(&mut reader).is_some() {}
}

/// Runs `job` on a thread and waits for its result, at most [`FAILSAFE`].
fn bounded<T: Send + 'static>(job: impl FnOnce() -> T + Send + 'static) -> T {
    let (done, result) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = done.send(job());
    });
    result
        .recv_timeout(FAILSAFE)
        .expect("the client gave up instead of blocking for ever")
}

fn listener() -> (TcpListener, SocketAddr) {
    let listener = TcpListener::bind("127.0.0.1:0").expect("a free port");
    let address = listener.local_addr().expect("its address");
    (listener, address)
}

#[test]
fn a_monitor_that_accepts_and_never_answers_fails_the_connect() {
    let (listener, address) = listener();
    std::thread::spawn(move || {
        for stream in listener.incoming().flatten() {
            let reader = BufReader::new(stream);
            std::thread::spawn(move || never_answer(reader));
        }
    });
    let result = bounded(move || TcpBody::connect(fake_link(address), None).map(drop));
    assert!(
        matches!(result, Err(ClientError::ConnectionLost { .. })),
        "{result:?}"
    );
}

#[test]
fn a_monitor_that_goes_silent_mid_exchange_is_lost_and_reconnected() {
    let (listener, address) = listener();
    std::thread::spawn(move || {
        let mut connections = listener.incoming().flatten();
        // The first connection: welcomed, then silence (the walk is never answered).
        let first = connections.next().expect("a first connection");
        let mut reader = BufReader::new(first.try_clone().unwrap());
        welcome(&mut reader, &mut first.try_clone().unwrap());
        std::thread::spawn(move || never_answer(reader));
        // The second: welcomed, and its walk answered (pings answered too, as a monitor does).
        let mut second = connections.next().expect("a reconnection");
        let mut reader = BufReader::new(second.try_clone().unwrap());
        welcome(&mut reader, &mut second);
        while let Some((id, request)) = read_request(&mut reader) {
            match request {
                Request::Ping => reply(
                    &mut second,
                    id,
                    Response::Pong {
                        step: 0,
                        time_ns: 0,
                    },
                ),
                Request::Walk { .. } => reply(
                    &mut second,
                    id,
                    Response::Walked {
                        step: 1,
                        time_ns: 100_000_000,
                        readings: OnboardReadings {
                            ball: None,
                            goal_bearing: 0.0,
                            infrared_range: None,
                            bumped: false,
                        },
                    },
                ),
                Request::Bye => {
                    reply(&mut second, id, Response::Goodbye);
                    break;
                }
                _ => {}
            }
        }
    });
    let (lost, walked) = bounded(move || {
        let mut body = TcpBody::connect(fake_link(address), None).expect("the fake welcomes");
        let lost = body.walk(WalkingCommand::MoveForward);
        body.reconnect().expect("the fake accepts again");
        let walked = body.walk(WalkingCommand::MoveForward);
        (lost.map(drop), walked)
    });
    assert!(
        matches!(lost, Err(ClientError::ConnectionLost { .. })),
        "{lost:?}"
    );
    let walked = walked.expect("the reconnected body walks");
    assert_eq!(walked.step, 1);
}

/// Pauses the learning at one control period until the test has restarted the monitor.
struct PauseAt {
    period: u64,
    seen: u64,
    paused: mpsc::Sender<()>,
    resume: mpsc::Receiver<()>,
}

impl LearningObserver for PauseAt {
    fn on_control_period(&mut self, _record: &ControlPeriodRecord) {
        self.seen += 1;
        if self.seen == self.period {
            self.paused.send(()).unwrap();
            self.resume.recv().unwrap();
        }
    }
}

/// One message of a log: its topic, log time and JSON.
struct Logged {
    topic: String,
    log_time: u64,
    value: serde_json::Value,
}

/// Every message of the log at `path`, in file order, and its `truth_gap` metadata records.
fn read_log(path: &std::path::Path) -> (Vec<Logged>, Vec<BTreeMap<String, String>>) {
    let bytes = std::fs::read(path).expect("the log is written");
    let messages = mcap::MessageStream::new(&bytes)
        .expect("an MCAP file")
        .map(|message| {
            let message = message.expect("a sound message");
            Logged {
                topic: message.channel.topic.clone(),
                log_time: message.log_time,
                value: serde_json::from_slice(&message.data).expect("JSON"),
            }
        })
        .collect();
    let summary = mcap::read::Summary::read(&bytes)
        .expect("a summary")
        .expect("a summary section");
    let gaps = summary
        .metadata_indexes
        .iter()
        .filter(|index| index.name == "truth_gap")
        .map(|index| {
            mcap::read::metadata(&bytes, index)
                .expect("the metadata reads")
                .metadata
        })
        .collect();
    (messages, gaps)
}

#[test]
fn the_logs_ground_truth_reconnects_to_a_restarted_monitor_and_says_when_it_was_missing() {
    let server = BackgroundServer::start(server_config(3, false)).unwrap();
    let address = server.address();
    let out = temporary_dir("truth-reconnect");
    let (paused_tx, paused) = mpsc::channel();
    let (resume, resume_rx) = mpsc::channel();
    let observer = PauseAt {
        period: 150,
        seen: 0,
        paused: paused_tx,
        resume: resume_rx,
    };
    let options = learn_options(
        small_learning(3, 2, BALL_CHASING_ALONE),
        address,
        out.clone(),
    );
    let client = std::thread::spawn(move || learn_logged(options, observer, &McapLog));
    paused
        .recv_timeout(FAILSAFE)
        .expect("the client reaches the pause");
    server.stop();
    let restarted =
        BackgroundServer::start_on(address, server_config(3, false)).expect("the same port again");
    resume.send(()).unwrap();
    let outcome = client
        .join()
        .unwrap()
        .expect("the learning finishes after reconnecting");
    assert!(outcome.summary.finished && outcome.summary.runs_discarded >= 1);
    let (messages, gaps) = read_log(&out.join(LOG_FILE));

    // One clock for the whole file: the restarted monitor's time starts at 0 again, the log's does not.
    for pair in messages.windows(2) {
        assert!(
            pair[0].log_time <= pair[1].log_time,
            "{} at {} ns after {} at {} ns",
            pair[1].topic,
            pair[1].log_time,
            pair[0].topic,
            pair[0].log_time
        );
    }
    let reopened = messages
        .iter()
        .find(|m| {
            m.topic == "/log"
                && m.value["name"] == "session"
                && m.value["message"]
                    .as_str()
                    .is_some_and(|text| text.contains("reopened"))
        })
        .expect("the log says the session reopened")
        .log_time;

    // Which control periods have the truth (a `/tf` with the ball frame at their time).
    let truth_times: std::collections::BTreeSet<u64> = messages
        .iter()
        .filter(|m| {
            m.topic == "/tf"
                && m.value["transforms"]
                    .as_array()
                    .is_some_and(|frames| frames.iter().any(|f| f["child_frame_id"] == "ball"))
        })
        .map(|m| m.log_time)
        .collect();
    let periods: Vec<u64> = messages
        .iter()
        .filter(|m| m.topic == "/learning/control_period")
        .map(|m| m.log_time)
        .collect();
    let after: Vec<u64> = periods.iter().copied().filter(|&t| t > reopened).collect();
    assert!(!after.is_empty(), "the learning went on after the restart");
    assert!(
        after.iter().all(|t| truth_times.contains(t)),
        "every period after the restart has its truth ({} of {})",
        after.iter().filter(|t| truth_times.contains(t)).count(),
        after.len()
    );

    // The truth the old monitor never sent is a gap the log records, and nothing else is missing.
    assert!(!gaps.is_empty(), "the log records the missing truth");
    let mut missing_in_gaps = 0;
    for gap in &gaps {
        let start: u64 = gap["start_ns"].parse().expect("start_ns");
        let end: u64 = gap["end_ns"].parse().expect("the truth came back: end_ns");
        assert!(
            start <= reopened && reopened < end,
            "the gap {start}..{end} spans the restart at {reopened}"
        );
        let inside = periods
            .iter()
            .filter(|&&t| (start..end).contains(&t))
            .count();
        assert_eq!(gap["periods"], inside.to_string(), "{gap:?}");
        missing_in_gaps += inside;
        assert!(gap["reason"].contains("lost"), "{gap:?}");
    }
    let missing = periods.iter().filter(|t| !truth_times.contains(t)).count();
    assert_eq!(
        missing, missing_in_gaps,
        "every period without truth is in a gap"
    );
    drop(restarted);
    std::fs::remove_dir_all(out).unwrap();
}

/// A walk that waits at the barrier for far longer than the link's timeout survives, because the monitor answers
/// the pings meanwhile; the pongs are not taken for the walk's reply.
#[test]
fn a_walk_that_waits_long_at_the_barrier_is_not_lost() {
    /// The fake answers the walk only after this many pings: 10 intervals of 20 ms, longer than the 200 ms timeout.
    const PINGS_BEFORE_THE_REPLY: u32 = 10;
    let (listener, address) = listener();
    let (pinged, pings) = mpsc::channel();
    std::thread::spawn(move || {
        let (mut stream, _) = listener.accept().expect("a connection");
        let mut reader = BufReader::new(stream.try_clone().unwrap());
        welcome(&mut reader, &mut stream);
        let mut walk = None;
        let mut count = 0;
        while let Some((id, request)) = read_request(&mut reader) {
            match request {
                Request::Walk { .. } => walk = Some(id),
                Request::Ping => {
                    count += 1;
                    reply(
                        &mut stream,
                        id,
                        Response::Pong {
                            step: 0,
                            time_ns: 0,
                        },
                    );
                    if count == PINGS_BEFORE_THE_REPLY
                        && let Some(walk) = walk
                    {
                        reply(
                            &mut stream,
                            walk,
                            Response::Walked {
                                step: 1,
                                time_ns: 100_000_000,
                                readings: OnboardReadings {
                                    ball: None,
                                    goal_bearing: 0.0,
                                    infrared_range: None,
                                    bumped: false,
                                },
                            },
                        );
                    }
                }
                Request::Bye => {
                    reply(&mut stream, id, Response::Goodbye);
                    break;
                }
                _ => {}
            }
        }
        let _ = pinged.send(count);
    });
    let walked = bounded(move || {
        let mut body = TcpBody::connect(fake_link(address), None).expect("the fake welcomes");
        body.walk(WalkingCommand::MoveForward)
    });
    let walked = walked.expect("the walk is answered, not lost");
    assert_eq!(walked.step, 1);
    let pings = pings.recv_timeout(FAILSAFE).expect("the fake counted");
    assert!(
        pings >= PINGS_BEFORE_THE_REPLY,
        "{pings} pings while the walk waited"
    );
}

#[test]
fn a_heartbeat_that_cannot_work_is_refused_naming_the_setting() {
    let (_listener, address) = listener();
    let mut link = fake_link(address);
    link.heartbeat.timeout = link.heartbeat.interval;
    let error = TcpBody::connect(link, None).unwrap_err();
    assert!(
        matches!(
            error,
            ClientError::InvalidConfig {
                field: "heartbeat.timeout",
                ..
            }
        ),
        "{error}"
    );
}

/// Pings touch no world: the same seeds with a heartbeat so short that every wait pings write the same log, byte
/// for byte, as with the default one.
#[test]
fn the_heartbeat_changes_nothing_in_the_learning_or_its_log() {
    let logs: Vec<Vec<u8>> = [None, Some(Duration::from_millis(1))]
        .into_iter()
        .enumerate()
        .map(|(i, interval)| {
            let server = BackgroundServer::start(server_config(9, false)).unwrap();
            let out = temporary_dir(&format!("heartbeat-{i}"));
            let mut options = learn_options(
                small_learning(9, 1, BALL_CHASING_ALONE),
                server.address(),
                out.clone(),
            );
            if let (Some(interval), WorldLink::Remote(link)) = (interval, &mut options.link) {
                link.heartbeat.interval = interval;
            }
            let outcome = learn_logged(options, NoopObserver, &McapLog).expect("the learning runs");
            assert!(outcome.summary.finished);
            let bytes = std::fs::read(out.join(LOG_FILE)).expect("the log is written");
            std::fs::remove_dir_all(out).unwrap();
            bytes
        })
        .collect();
    assert!(logs[0] == logs[1], "the heartbeat changed the log");
}

/// What the heartbeat relies on, against the real monitor: a robot whose `walk` waits at the lockstep barrier (the
/// other robot has not walked) is answered a `ping` at once, and the walk once the other robot walks.
#[test]
fn the_monitor_answers_a_ping_while_a_walk_waits_at_the_barrier() {
    let mut world = sim::WorldConfig::noiseless();
    world.robots = sim::RobotsConfig::in_a_row(2);
    let server = BackgroundServer::start(monitor_server::Config {
        world,
        ..monitor_server::Config::default()
    })
    .unwrap();
    // Robot 0 over a raw connection, so that the test sees every frame it gets.
    let stream = TcpStream::connect(server.address()).unwrap();
    let mut reader = BufReader::new(stream.try_clone().unwrap());
    let mut writer = stream;
    let mut next_reply = move || -> ResponseFrame {
        loop {
            let mut text = String::new();
            reader.read_line(&mut text).expect("a frame");
            let frame: ResponseFrame = serde_json::from_str(&text).expect("a frame");
            if frame.id.is_some() {
                return frame;
            }
        }
    };
    let mut send = move |text: &str| writer.write_all(format!("{text}\n").as_bytes()).unwrap();
    send(r#"{"id": 1, "type": "hello", "version": 1, "role": "robot", "robot": 0}"#);
    assert!(matches!(next_reply().response, Response::Welcome { .. }));
    let mut other =
        TcpBody::connect(fake_link(server.address()), Some(RobotId(1))).expect("robot 1");

    send(r#"{"id": 2, "type": "walk", "command": "move_forward"}"#);
    send(r#"{"id": 3, "type": "ping"}"#);
    // Robot 1 has not walked, so the walk cannot be answered: the first reply is the pong.
    let pong = next_reply();
    assert_eq!(pong.id, Some(3), "{pong:?}");
    assert!(
        matches!(pong.response, Response::Pong { step: 0, .. }),
        "{pong:?}"
    );
    let sensed = other.walk(WalkingCommand::Stop).expect("robot 1 walks");
    assert_eq!(sensed.step, 1);
    let walked = next_reply();
    assert_eq!(walked.id, Some(2), "{walked:?}");
    assert!(
        matches!(walked.response, Response::Walked { step: 1, .. }),
        "{walked:?}"
    );
}
