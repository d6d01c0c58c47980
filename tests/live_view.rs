//! The live view end to end: real WebSocket viewers speaking `foxglove.websocket.v1` to a learning over TCP.
//! A viewer reads the advertisement, subscribes, decodes every binary message frame and checks each payload
//! against the schema its channel advertised; a viewer that never reads and one that leaves mid-run change
//! nothing the learning computes (the checkpoint's bytes are those of the same learning without a viewer). A
//! viewer follows the learning's clock in time frames, and every connection to one learning sees one session.
//! Viewers control the learning through the protocol's parameters: a learning they pause (for longer than the
//! monitor's idle timeout), pace, checkpoint on request and resume is the same learning, and bad requests are
//! refused, changing nothing.

use std::collections::{BTreeMap, HashMap};
use std::net::SocketAddr;
use std::path::Path;
use std::sync::{Arc, mpsc};
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use monitor_server::{BackgroundServer, Config};
use robot_client::learning::{ControlChange, LearningControls, Pace};
use robot_client::{
    LOG_FILE, LearnOptions, LearningObserver, NoopObserver, Schedule, learn_logged,
};
use robot_live::{LiveConfig, LiveServer, SUBPROTOCOL};
use robot_log::write::{LIVE_METADATA, LiveSink};
use robot_log::{LogDetail, McapLogAt};
use tokio::net::TcpStream;
use tokio_tungstenite::WebSocketStream;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

use crate::util::{learn_options, server_config, small_learning, start_server, temporary_dir};

/// A channel as the server advertised it.
struct Advertised {
    topic: String,
    validator: jsonschema::Validator,
}

/// One message a viewer received.
#[derive(Debug)]
struct Received {
    topic: String,
    time_ns: u64,
    value: serde_json::Value,
}

/// One time frame a viewer received: the server's clock, and how many messages came before it.
#[derive(Debug)]
struct TimeFrame {
    time_ns: u64,
    after_messages: usize,
}

/// What a viewer read: the messages and, between them, the time frames.
#[derive(Debug)]
struct Reading {
    messages: Vec<Received>,
    times: Vec<TimeFrame>,
}

/// A Foxglove viewer on a runtime of its own.
struct Viewer {
    runtime: tokio::runtime::Runtime,
    socket: WebSocketStream<TcpStream>,
    /// The server's `serverInfo`.
    info: serde_json::Value,
    channels: HashMap<u32, Advertised>,
    /// Subscription id → topic.
    subscriptions: HashMap<u32, String>,
}

impl Viewer {
    /// Connects to the live view at `address` (with a small receive buffer if `small_buffer`), checks the
    /// subprotocol, `serverInfo` and `advertise`.
    fn connect(address: SocketAddr, small_buffer: bool) -> Viewer {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        let (socket, info, channels) = runtime.block_on(async {
            let tcp = tokio::net::TcpSocket::new_v4().unwrap();
            if small_buffer {
                tcp.set_recv_buffer_size(4096).unwrap();
            }
            let stream = tcp.connect(address).await.unwrap();
            let mut request = format!("ws://{address}").into_client_request().unwrap();
            request
                .headers_mut()
                .insert("sec-websocket-protocol", SUBPROTOCOL.parse().unwrap());
            let (mut socket, response) = tokio_tungstenite::client_async(request, stream)
                .await
                .expect("the handshake succeeds");
            assert_eq!(
                response.headers()["sec-websocket-protocol"],
                SUBPROTOCOL,
                "the server chooses the Foxglove subprotocol"
            );
            let info = text(&mut socket).await;
            assert_eq!(info["op"], "serverInfo", "{info}");
            let advertise = text(&mut socket).await;
            assert_eq!(advertise["op"], "advertise", "{advertise}");
            let channels = advertise["channels"]
                .as_array()
                .unwrap()
                .iter()
                .map(|channel| {
                    assert_eq!(channel["encoding"], "json");
                    assert_eq!(channel["schemaEncoding"], "jsonschema");
                    let schema: serde_json::Value =
                        serde_json::from_str(channel["schema"].as_str().unwrap()).unwrap();
                    let id = u32::try_from(channel["id"].as_u64().unwrap()).unwrap();
                    let advertised = Advertised {
                        topic: channel["topic"].as_str().unwrap().to_owned(),
                        validator: jsonschema::validator_for(&schema)
                            .expect("the advertised schema compiles"),
                    };
                    (id, advertised)
                })
                .collect::<HashMap<_, _>>();
            (socket, info, channels)
        });
        Viewer {
            runtime,
            socket,
            info,
            channels,
            subscriptions: HashMap::new(),
        }
    }

    /// Subscribes to `topics` and returns when the server has taken the subscriptions: a request it does not
    /// offer is sent after them, and its `status` answer read (the server answers in order).
    fn subscribe(&mut self, topics: &[&str]) {
        let mut subscriptions = Vec::new();
        for (index, topic) in topics.iter().enumerate() {
            let (channel, _) = self
                .channels
                .iter()
                .find(|(_, advertised)| advertised.topic == *topic)
                .unwrap_or_else(|| panic!("{topic} is advertised"));
            let id = 100 + index as u32;
            subscriptions.push(serde_json::json!({ "id": id, "channelId": channel }));
            self.subscriptions.insert(id, (*topic).to_owned());
        }
        let subscribe = serde_json::json!({ "op": "subscribe", "subscriptions": subscriptions });
        let socket = &mut self.socket;
        self.runtime.block_on(async {
            socket
                .send(Message::text(subscribe.to_string()))
                .await
                .unwrap();
            socket
                .send(Message::text(r#"{"op":"subscribeConnectionGraph"}"#))
                .await
                .unwrap();
            loop {
                match socket.next().await {
                    Some(Ok(Message::Text(reply))) => {
                        let reply: serde_json::Value = serde_json::from_str(&reply).unwrap();
                        assert_eq!(reply["op"], "status", "{reply}");
                        assert!(
                            reply["message"]
                                .as_str()
                                .unwrap()
                                .contains("`subscribeConnectionGraph` is not offered"),
                            "{reply}"
                        );
                        break;
                    }
                    // Message frames of the subscriptions may come first (the scene kept for late joiners).
                    Some(Ok(Message::Binary(_))) => {}
                    other => panic!("the server answers: {other:?}"),
                }
            }
        });
    }

    /// Reads message frames and time frames until the server closes, checking every payload against its
    /// channel's schema; with `until`, stops (and drops the connection) after the first message on that topic.
    fn read(mut self, until: Option<&str>) -> Reading {
        let mut received = Vec::new();
        let mut times = Vec::new();
        let socket = &mut self.socket;
        let subscriptions = &self.subscriptions;
        let channels = &self.channels;
        self.runtime.block_on(async {
            while let Some(frame) = socket.next().await {
                let bytes = match frame {
                    Ok(Message::Binary(bytes)) => bytes,
                    Ok(Message::Close(_)) | Err(_) => break,
                    Ok(Message::Text(text)) => panic!("an unexpected text frame: {text}"),
                    Ok(_) => continue,
                };
                if bytes[0] == 2 {
                    assert_eq!(bytes.len(), 9, "a time frame is its opcode and a u64");
                    times.push(TimeFrame {
                        time_ns: u64::from_le_bytes(bytes[1..9].try_into().unwrap()),
                        after_messages: received.len(),
                    });
                    continue;
                }
                assert_eq!(bytes[0], 1, "a message-data frame");
                let subscription = u32::from_le_bytes(bytes[1..5].try_into().unwrap());
                let time_ns = u64::from_le_bytes(bytes[5..13].try_into().unwrap());
                let topic = subscriptions[&subscription].clone();
                let value: serde_json::Value =
                    serde_json::from_slice(&bytes[13..]).expect("a JSON payload");
                let advertised = channels.values().find(|c| c.topic == topic).unwrap();
                if let Err(error) = advertised.validator.validate(&value) {
                    panic!(
                        "a {topic} message does not match its advertised schema: {error}\n{value}"
                    );
                }
                let done = until == Some(topic.as_str());
                received.push(Received {
                    topic,
                    time_ns,
                    value,
                });
                if done {
                    break;
                }
            }
        });
        Reading {
            messages: received,
            times,
        }
    }
}

/// The next frame of `socket`, a text frame, as JSON.
async fn text(socket: &mut WebSocketStream<TcpStream>) -> serde_json::Value {
    match socket.next().await {
        Some(Ok(Message::Text(text))) => serde_json::from_str(&text).unwrap(),
        other => panic!("expected a text frame, got {other:?}"),
    }
}

/// The alternating schedule, population 4, two generations: 16 scored runs.
const RUNS: usize = 16;

/// Runs the small learning of seed 7 over TCP into `out`, its log at `runs` detail feeding `live` if any, and
/// returns its checkpoint's bytes.
fn learning(out: &Path, live: Option<&LiveServer>) -> Vec<u8> {
    let server = start_server(7, false);
    let options = learn_options(
        small_learning(7, 2, Schedule::Alternating),
        server.address(),
        out.to_owned(),
    );
    let log = McapLogAt {
        live: live.map(|server| Arc::new(server.feed()) as Arc<dyn LiveSink>),
        ..McapLogAt::new(LogDetail::Runs)
    };
    let outcome = learn_logged(options, NoopObserver, &log).expect("the learning runs");
    assert!(outcome.summary.finished);
    std::fs::read(out.join("checkpoint.json")).expect("the checkpoint is written")
}

/// The `/log` lines of the log in `dir` and its live metadata record.
fn live_lines_and_totals(dir: &Path) -> (Vec<String>, BTreeMap<String, String>) {
    let bytes = std::fs::read(dir.join(LOG_FILE)).unwrap();
    let lines = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|message| message.unwrap())
        .filter(|message| message.channel.topic == "/log")
        .map(|message| serde_json::from_slice::<serde_json::Value>(&message.data).unwrap())
        .filter(|line| line["name"] == "live")
        .map(|line| line["message"].as_str().unwrap().to_owned())
        .collect();
    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    let index = summary
        .metadata_indexes
        .iter()
        .find(|index| index.name == LIVE_METADATA)
        .expect("a learning watched live has a live metadata record");
    let totals = mcap::read::metadata(&bytes, index).unwrap().metadata;
    (lines, totals)
}

/// A live view on a free loopback port that takes `controls`.
fn controlled_live_server(controls: &LearningControls) -> LiveServer {
    LiveServer::start_with_controls(
        &LiveConfig {
            address: "127.0.0.1:0".parse().unwrap(),
            ..LiveConfig::default()
        },
        controls.clone(),
    )
    .expect("the live view starts")
}

fn live_server(max_queued_bytes: usize) -> LiveServer {
    LiveServer::start(&LiveConfig {
        address: "127.0.0.1:0".parse().unwrap(),
        max_queued_bytes,
        ..LiveConfig::default()
    })
    .expect("the live view starts")
}

#[test]
fn a_viewer_sees_the_learning_live_every_message_as_its_channel_advertised_it() {
    let without = learning(&temporary_dir("live-baseline"), None);

    let live = live_server(LiveConfig::default().max_queued_bytes);
    let address = live.address();
    let (ready, subscribed) = mpsc::channel();
    let viewer = std::thread::spawn(move || {
        let mut viewer = Viewer::connect(address, false);
        viewer.subscribe(&["/tf", "/learning/run", "/learning/generation", "/pitch"]);
        ready.send(()).unwrap();
        viewer.read(None)
    });
    subscribed.recv().expect("the viewer subscribes");
    let out = temporary_dir("live-watched");
    let with = learning(&out, Some(&live));
    live.stop();
    let received = viewer.join().expect("the viewer reads to the end").messages;

    assert_eq!(
        with, without,
        "watching changes nothing the learning computes"
    );
    let on = |topic: &'static str| received.iter().filter(move |m| m.topic == topic);
    assert_eq!(on("/pitch").count(), 1, "the scene once");
    assert_eq!(on("/learning/run").count(), RUNS);
    let generations: Vec<(String, u64)> = on("/learning/generation")
        .map(|m| {
            (
                m.value["behaviour"].as_str().unwrap().to_owned(),
                m.value["generation"].as_u64().unwrap(),
            )
        })
        .collect();
    for behaviour in ["ball_chasing", "position_reaching"] {
        let numbers: Vec<u64> = generations
            .iter()
            .filter(|(b, _)| b == behaviour)
            .map(|(_, g)| *g)
            .collect();
        assert_eq!(numbers, [0, 1], "{behaviour}'s generations, in order");
    }
    let frames: Vec<u64> = on("/tf").map(|m| m.time_ns).collect();
    assert!(
        frames.len() > 100,
        "every control period's frames: {}",
        frames.len()
    );
    assert!(
        frames.windows(2).all(|w| w[0] <= w[1]),
        "frames in time order"
    );
    let (lines, totals) = live_lines_and_totals(&out);
    assert_eq!(totals["viewers"], "1");
    assert!(
        lines.iter().any(|line| line.contains("connected")),
        "{lines:?}"
    );
}

#[test]
fn a_viewer_that_never_reads_and_one_that_leaves_change_nothing_and_the_drops_are_logged() {
    let without = learning(&temporary_dir("live-stall-baseline"), None);

    // A small queue, so the viewer that never reads loses messages early.
    let live = live_server(64 * 1024);
    let address = live.address();
    let mut stalled = Viewer::connect(address, true);
    stalled.subscribe(&[
        "/pitch",
        "/bodies",
        "/tf",
        "/monitor/robot",
        "/monitor/ball",
        "/log",
        "/learning/control_period",
        "/learning/run",
        "/learning/generation",
    ]);
    let (ready, subscribed) = mpsc::channel();
    let leaver = std::thread::spawn(move || {
        let mut viewer = Viewer::connect(address, false);
        viewer.subscribe(&["/tf", "/learning/run"]);
        ready.send(()).unwrap();
        viewer.read(Some("/learning/run"))
    });
    subscribed.recv().expect("the second viewer subscribes");
    let out = temporary_dir("live-stall");
    let with = learning(&out, Some(&live));
    let left = leaver.join().expect("the second viewer reads a run");
    live.stop();
    drop(stalled);

    assert_eq!(with, without, "slow and leaving viewers change nothing");
    assert_eq!(left.messages.last().unwrap().topic, "/learning/run");
    let (lines, totals) = live_lines_and_totals(&out);
    assert_eq!(totals["viewers"], "2");
    assert!(
        lines.iter().any(|line| line.contains("left")),
        "the viewer that left is in the log: {lines:?}"
    );
    let dropped: u64 = totals["messages_dropped"].parse().unwrap();
    assert!(
        dropped > 0,
        "the viewer that never reads lost messages: {totals:?}"
    );
    assert!(
        lines
            .iter()
            .any(|line| line.contains("oldest messages were dropped")),
        "the drops are in the log: {lines:?}"
    );
}

#[test]
fn a_viewer_follows_the_learnings_clock_in_time_frames_stamped_as_the_latest_message() {
    let live = live_server(LiveConfig::default().max_queued_bytes);
    let address = live.address();
    let (ready, subscribed) = mpsc::channel();
    let viewer = std::thread::spawn(move || {
        let mut viewer = Viewer::connect(address, false);
        let capabilities = viewer.info["capabilities"].clone();
        viewer.subscribe(&["/pitch", "/tf", "/learning/run"]);
        ready.send(()).unwrap();
        (capabilities, viewer.read(None))
    });
    subscribed.recv().expect("the viewer subscribes");
    learning(&temporary_dir("live-clock"), Some(&live));
    live.stop();
    let (capabilities, reading) = viewer.join().expect("the viewer reads to the end");

    assert!(
        capabilities
            .as_array()
            .is_some_and(|offered| offered.contains(&serde_json::json!("time"))),
        "the server says it publishes its time: {capabilities}"
    );
    assert!(!reading.times.is_empty(), "time frames are sent");
    let period_ns = sim::WorldConfig::default().timing.control_period_ns;
    for time in &reading.times {
        let latest = reading.messages[..time.after_messages]
            .iter()
            .map(|message| message.time_ns)
            .max()
            .expect("the learning's first message (the pitch) comes before its first time");
        assert!(
            time.time_ns >= latest && time.time_ns - latest <= period_ns,
            "a time frame at {} ns, the latest message before it at {latest} ns: they agree within one control \
             period ({period_ns} ns)",
            time.time_ns
        );
    }
    assert!(
        reading
            .times
            .windows(2)
            .all(|w| w[0].time_ns < w[1].time_ns),
        "the clock only moves on, and a time frame is sent only when it moved"
    );
    let frames = reading.messages.iter().filter(|m| m.topic == "/tf").count();
    assert!(
        reading.times.len() <= frames + 1,
        "at most one time frame per control period, not one per message: {} time frames, {frames} periods",
        reading.times.len()
    );
    let last_message = reading.messages.iter().map(|m| m.time_ns).max().unwrap();
    let last_time = reading.times.last().unwrap().time_ns;
    assert!(
        last_time >= last_message && last_time - last_message <= period_ns,
        "the last time frame is the learning's end ({last_time} ns; the last message at {last_message} ns)"
    );
}

#[test]
fn every_connection_to_one_learning_sees_one_session_and_another_learning_another() {
    let live = live_server(LiveConfig::default().max_queued_bytes);
    let before = Viewer::connect(live.address(), false);
    let session = before.info["sessionId"].clone();
    assert!(
        session.as_str().is_some_and(|id| !id.is_empty()),
        "serverInfo names its session: {}",
        before.info
    );
    drop(before);
    learning(&temporary_dir("live-session"), Some(&live));
    // A viewer that reconnects after the learning ran: the same learning, so the same session.
    let after = Viewer::connect(live.address(), false);
    assert_eq!(
        after.info["sessionId"], session,
        "a reconnection to the same learning sees its session"
    );
    drop(after);
    live.stop();
    let other = live_server(LiveConfig::default().max_queued_bytes);
    let another = Viewer::connect(other.address(), false);
    assert_ne!(
        another.info["sessionId"], session,
        "another learning is another session"
    );
}

/// How long a test of the controls may take in all before it fails (every wait is for an event, bounded by this).
const CONTROLS_TIMEOUT: Duration = Duration::from_secs(180);

/// What a viewer of a controlled learning has been told so far.
#[derive(Debug, Default)]
struct Told {
    /// Every parameter's latest value, from any `parameterValues`.
    parameters: BTreeMap<String, serde_json::Value>,
    /// The `parameterValues` answers, by their request's id.
    answers: HashMap<String, serde_json::Value>,
    /// The `status` frames.
    statuses: Vec<serde_json::Value>,
    /// The time frames.
    times: Vec<u64>,
    /// The messages.
    messages: Vec<Received>,
}

/// A viewer that reads every frame as it comes, text and binary, keeping what it was told.
struct Watcher {
    viewer: Viewer,
    told: Told,
    deadline: tokio::time::Instant,
}

impl Watcher {
    fn connect(address: SocketAddr, deadline: tokio::time::Instant) -> Watcher {
        Watcher {
            viewer: Viewer::connect(address, false),
            told: Told::default(),
            deadline,
        }
    }

    fn send(&mut self, request: &str) {
        let socket = &mut self.viewer.socket;
        self.viewer
            .runtime
            .block_on(socket.send(Message::text(request.to_owned())))
            .expect("the request is sent");
    }

    /// Subscribes to `topics` (ids from `first_id`), without waiting.
    fn subscribe(&mut self, topics: &[&str], first_id: u32) {
        let mut subscriptions = Vec::new();
        for (id, topic) in (first_id..).zip(topics) {
            let channel = self
                .viewer
                .channels
                .iter()
                .find(|(_, advertised)| advertised.topic == *topic)
                .map(|(channel, _)| *channel)
                .unwrap_or_else(|| panic!("{topic} is advertised"));
            subscriptions.push(serde_json::json!({ "id": id, "channelId": channel }));
            self.viewer.subscriptions.insert(id, (*topic).to_owned());
        }
        let request = serde_json::json!({ "op": "subscribe", "subscriptions": subscriptions });
        self.send(&request.to_string());
    }

    /// Reads frames until `done` says what was told is enough; `what` names it for the failure.
    fn until(&mut self, what: &str, mut done: impl FnMut(&Told) -> bool) {
        while !done(&self.told) {
            let socket = &mut self.viewer.socket;
            let deadline = self.deadline;
            let frame = self
                .viewer
                .runtime
                .block_on(async { tokio::time::timeout_at(deadline, socket.next()).await })
                .unwrap_or_else(|_| panic!("timed out waiting for {what}: {:?}", self.told));
            match frame {
                Some(Ok(Message::Text(text))) => {
                    let frame: serde_json::Value = serde_json::from_str(&text).unwrap();
                    match frame["op"].as_str() {
                        Some("parameterValues") => {
                            for parameter in frame["parameters"].as_array().unwrap() {
                                let name = parameter["name"].as_str().unwrap().to_owned();
                                self.told
                                    .parameters
                                    .insert(name, parameter["value"].clone());
                            }
                            if let Some(id) = frame["id"].as_str() {
                                self.told.answers.insert(id.to_owned(), frame.clone());
                            }
                        }
                        Some("status") => self.told.statuses.push(frame),
                        _ => panic!("an unexpected text frame: {frame}"),
                    }
                }
                Some(Ok(Message::Binary(bytes))) if bytes[0] == 2 => {
                    self.told
                        .times
                        .push(u64::from_le_bytes(bytes[1..9].try_into().unwrap()));
                }
                Some(Ok(Message::Binary(bytes))) => {
                    assert_eq!(bytes[0], 1, "a message-data frame");
                    let subscription = u32::from_le_bytes(bytes[1..5].try_into().unwrap());
                    self.told.messages.push(Received {
                        topic: self.viewer.subscriptions[&subscription].clone(),
                        time_ns: u64::from_le_bytes(bytes[5..13].try_into().unwrap()),
                        value: serde_json::from_slice(&bytes[13..]).expect("a JSON payload"),
                    });
                }
                Some(Ok(Message::Close(_)) | Err(_)) | None => {
                    panic!("the connection ended waiting for {what}: {:?}", self.told)
                }
                Some(Ok(_)) => {}
            }
        }
    }

    /// Sends `request` with the id `id` and returns its `parameterValues` answer.
    fn ask(&mut self, id: &str, request: serde_json::Value) -> serde_json::Value {
        let mut request = request;
        request["id"] = id.into();
        self.send(&request.to_string());
        self.until(&format!("the answer {id}"), |told| {
            told.answers.contains_key(id)
        });
        self.told.answers[id].clone()
    }

    /// Sets `parameters` (name, value pairs) and returns the answer's values by name.
    fn set(
        &mut self,
        id: &str,
        parameters: &[(&str, serde_json::Value)],
    ) -> BTreeMap<String, serde_json::Value> {
        let parameters: Vec<serde_json::Value> = parameters
            .iter()
            .map(|(name, value)| serde_json::json!({ "name": name, "value": value }))
            .collect();
        let answer = self.ask(
            id,
            serde_json::json!({ "op": "setParameters", "parameters": parameters }),
        );
        values_by_name(&answer)
    }

    /// Every parameter's value, from a `getParameters` round trip.
    fn get(&mut self, id: &str) -> BTreeMap<String, serde_json::Value> {
        let answer = self.ask(
            id,
            serde_json::json!({ "op": "getParameters", "parameterNames": [] }),
        );
        values_by_name(&answer)
    }

    /// Sends a request that must be refused and returns the `status` error it brought.
    fn refused(&mut self, request: &str) -> String {
        let before = self.told.statuses.len();
        self.send(request);
        self.until(&format!("the refusal of {request}"), |told| {
            told.statuses.len() > before
        });
        let status = &self.told.statuses[before];
        assert_eq!(status["level"], 2, "an error: {status}");
        status["message"].as_str().unwrap().to_owned()
    }
}

/// A `parameterValues` frame's values, by name.
fn values_by_name(frame: &serde_json::Value) -> BTreeMap<String, serde_json::Value> {
    frame["parameters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["name"].as_str().unwrap().to_owned(), p["value"].clone()))
        .collect()
}

/// Tells the test every time the learning holds (paused), as the log's thread is told to keep its connection.
struct Holds(mpsc::Sender<()>);

impl LearningObserver for Holds {
    fn on_hold(&mut self) {
        let _ = self.0.send(());
    }
}

/// Every message of the log in `dir` but the live view's own `/log` lines: topic, log time, payload.
fn log_messages(dir: &Path) -> Vec<(String, u64, Vec<u8>)> {
    let bytes = std::fs::read(dir.join(LOG_FILE)).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|message| message.unwrap())
        .filter(|message| {
            message.channel.topic != "/log"
                || serde_json::from_slice::<serde_json::Value>(&message.data).unwrap()["name"]
                    != "live"
        })
        .map(|message| {
            (
                message.channel.topic.clone(),
                message.log_time,
                message.data.into_owned(),
            )
        })
        .collect()
}

/// A viewer asks for a checkpoint and a pause before the learning starts: the learning pauses right after the
/// checkpoint of its first run, whose files on disk then hold that run; it stays paused, its clock still, for
/// longer than the monitor's idle timeout (its connections kept alive), while another viewer connects, is
/// served, sets the pace (bad values refused) and resumes it; the learning then ends with the same checkpoint
/// bytes and the same log as the one nobody paused.
#[test]
fn a_learning_paused_checkpointed_and_resumed_by_viewers_is_the_same_learning() {
    let baseline = temporary_dir("live-controls-baseline");
    let without = learning(&baseline, None);
    let deadline = tokio::time::Instant::now() + CONTROLS_TIMEOUT;

    let controls = LearningControls::new();
    let live = controlled_live_server(&controls);
    let mut first = Watcher::connect(live.address(), deadline);
    let capabilities = first.viewer.info["capabilities"].clone();
    for capability in ["time", "parameters", "parametersSubscribe"] {
        assert!(
            capabilities
                .as_array()
                .unwrap()
                .contains(&capability.into()),
            "{capability} is offered: {capabilities}"
        );
    }
    first.send(r#"{"op":"subscribeParameterUpdates","parameterNames":[]}"#);
    first.until("the parameters' first values", |told| {
        told.parameters
            .get("state")
            .is_some_and(|state| state == "starting")
    });
    first.subscribe(&["/tf"], 1);
    let asked = first.set(
        "ask",
        &[("checkpoint", true.into()), ("paused", true.into())],
    );
    assert_eq!(asked["checkpoint"], true);
    assert_eq!(asked["paused"], true);

    // The monitor closes a connection idle for 2 s; the learning is paused for longer.
    let server = BackgroundServer::start(Config {
        idle_timeout: Duration::from_secs(2),
        ..server_config(7, false)
    })
    .expect("the server starts");
    let out = temporary_dir("live-controls");
    let (held, holds) = mpsc::channel();
    let learning = {
        let options = LearnOptions {
            controls: Some(controls.clone()),
            ..learn_options(
                small_learning(7, 2, Schedule::Alternating),
                server.address(),
                out.clone(),
            )
        };
        let log = McapLogAt {
            live: Some(Arc::new(live.feed()) as Arc<dyn LiveSink>),
            controls: Some(controls.clone()),
            ..McapLogAt::new(LogDetail::Runs)
        };
        std::thread::spawn(move || learn_logged(options, Holds(held), &log).map(|o| o.summary))
    };

    first.until("the pause after the checkpoint", |told| {
        told.parameters
            .get("state")
            .is_some_and(|state| state == "paused")
    });
    let paused = first.told.parameters.clone();
    assert_eq!(paused["checkpoint"], false, "the checkpoint is taken");
    assert_eq!(paused["checkpointsTaken"], 1);
    let runs = paused["checkpointRuns"].as_u64().unwrap();
    assert_eq!(runs, 1, "the checkpoint of the first run");
    assert_eq!(paused["runsScored"], runs);
    // The run directory is as the checkpoint says, and stays so while paused: the checkpoint and the log on disk
    // (not finished, read as `review` reads it) hold the same runs.
    let checkpoint: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    assert_eq!(checkpoint["state"]["runs_scored"], runs);
    let review = robot_review::Review::read(&out.join(LOG_FILE)).expect("the log on disk reads");
    assert_eq!(
        review.runs.len() as u64,
        runs,
        "the log holds the runs the checkpoint holds"
    );

    let before = first.get("before");
    assert_eq!(before["state"], "paused");
    let paused_ns = (before["simulatedSeconds"].as_f64().unwrap() * 1e9).round() as u64;
    // The monitor's idle timeout passes while the learning holds: the learning keeps its connections.
    for _ in 0..4 {
        holds
            .recv_timeout(CONTROLS_TIMEOUT)
            .expect("the learning holds and keeps its connections alive");
    }

    // Another viewer, while paused: it connects, subscribes, and is served the scene and the runs so far.
    let mut second = Watcher::connect(live.address(), deadline);
    second.subscribe(&["/pitch", "/learning/run"], 1);
    second.until("the scene and the runs so far", |told| {
        told.messages.len() as u64 == 1 + runs
    });
    assert!(second.told.messages.iter().any(|m| m.topic == "/pitch"));
    let revision = controls.revision();
    let refusals = [
        (
            r#"{"op":"setParameters","parameters":[{"name":"pace","value":20000}],"id":"r1"}"#,
            "at most 10000",
        ),
        (
            r#"{"op":"setParameters","parameters":[{"name":"pace","value":-1,"type":"float64"}]}"#,
            "at most 10000",
        ),
        (
            r#"{"op":"setParameters","parameters":[{"name":"paused","value":"no"}]}"#,
            "true or false",
        ),
        (
            r#"{"op":"setParameters","parameters":[{"name":"paused","value":false},{"name":"speed","value":1}]}"#,
            "no parameter `speed`",
        ),
        (
            r#"{"op":"setParameters","parameters":[{"name":"runsScored","value":0}]}"#,
            "read-only",
        ),
        (
            r#"{"op":"setParameters","parameters":{"paused":false}}"#,
            "cannot read",
        ),
        (
            r#"{"op":"subscribeParameterUpdates","parameterNames":["nope"]}"#,
            "no parameter `nope`",
        ),
        (r#"{"op":"setParameters""#, "cannot read"),
        (r#"{"op":"callService"}"#, "not offered"),
    ];
    for (request, reason) in refusals {
        let refused = second.refused(request);
        assert!(refused.contains(reason), "{request}: {refused}");
    }
    assert_eq!(
        second.told.answers["r1"]["parameters"],
        serde_json::json!([{ "name": "pace", "value": 0.0, "type": "float64" }]),
        "a refused request answers with the values unchanged"
    );
    assert_eq!(controls.revision(), revision, "bad requests change nothing");
    let paced = second.set("pace", &[("pace", 2000.into())]);
    assert_eq!(paced["pace"], 2000.0);
    first.until("the new pace", |told| {
        told.parameters
            .get("pace")
            .is_some_and(|pace| pace == 2000.0)
    });

    // Still paused: the clock has not moved, nothing was sent beyond it, and the first viewer was told of no time
    // past it (the paused period's time, or the detection after the run, within its retries).
    let after = first.get("after");
    assert_eq!(after["state"], "paused");
    assert_eq!(after["simulatedSeconds"], before["simulatedSeconds"]);
    assert_eq!(after["runsScored"], runs);
    let period_ns = sim::WorldConfig::default().timing.control_period_ns;
    let last_time = *first
        .told
        .times
        .last()
        .expect("a time frame before the pause");
    assert!(
        last_time <= paused_ns && paused_ns - last_time <= 6 * period_ns,
        "the viewer's clock is the paused learning's: {last_time} ns, paused at {paused_ns} ns"
    );
    assert!(first.told.times.iter().all(|time| *time <= paused_ns));
    assert!(first.told.messages.iter().all(|m| m.time_ns <= paused_ns));

    // The second viewer resumes the learning: the first sees it run on, then end.
    let resumed = second.set("go", &[("paused", false.into())]);
    assert_eq!(resumed["paused"], false);
    first.until("the clock moving on", |told| {
        told.times.last().is_some_and(|time| *time > paused_ns)
    });
    first.until("the end", |told| {
        told.parameters
            .get("state")
            .is_some_and(|state| state == "finished")
    });
    let summary = learning.join().unwrap().expect("the learning runs");
    assert!(summary.finished);
    assert_eq!(first.told.parameters["runsScored"], RUNS as u64);
    let refused =
        second.refused(r#"{"op":"setParameters","parameters":[{"name":"paused","value":true}]}"#);
    assert!(refused.contains("finished"), "{refused}");
    live.stop();

    let with = std::fs::read(out.join("checkpoint.json")).unwrap();
    assert_eq!(
        String::from_utf8_lossy(&with),
        String::from_utf8_lossy(&without),
        "pausing, pacing and a checkpoint asked for change nothing the learning computes"
    );
    assert!(
        log_messages(&out) == log_messages(&baseline),
        "nor anything the log holds"
    );
}

/// Parameters without a learning: what a viewer reads, what it sets, what it hears of, and what it is refused.
#[test]
fn a_viewer_reads_sets_and_follows_the_parameters_and_bad_requests_change_nothing() {
    let deadline = tokio::time::Instant::now() + CONTROLS_TIMEOUT;
    let controls = LearningControls::new();
    let live = controlled_live_server(&controls);
    let mut viewer = Watcher::connect(live.address(), deadline);
    let all = viewer.get("all");
    let names: Vec<&str> = all.keys().map(String::as_str).collect();
    assert_eq!(
        names,
        [
            "checkpoint",
            "checkpointRuns",
            "checkpointsTaken",
            "pace",
            "paused",
            "runsScored",
            "simulatedSeconds",
            "state"
        ]
    );
    assert_eq!(all["state"], "starting");
    let some = viewer.ask(
        "some",
        serde_json::json!({ "op": "getParameters", "parameterNames": ["pace", "nothing"] }),
    );
    assert_eq!(
        some["parameters"],
        serde_json::json!([{ "name": "pace", "value": 0.0, "type": "float64" }])
    );
    assert!(
        viewer
            .told
            .statuses
            .iter()
            .any(|s| s["level"] == 1 && s["message"].as_str().unwrap().contains("`nothing`")),
        "{:?}",
        viewer.told.statuses
    );

    viewer.send(r#"{"op":"subscribeParameterUpdates","parameterNames":["paused","pace"]}"#);
    let set = viewer.set("both", &[("paused", true.into()), ("pace", 1.5.into())]);
    assert_eq!(
        (set["paused"].clone(), set["pace"].clone()),
        (true.into(), 1.5.into())
    );
    assert_eq!(controls.snapshot().pace.map(Pace::speed), Some(1.5));
    // A change by another: the subscriber hears of it, of nothing it did not subscribe to.
    controls
        .change(ControlChange {
            pace: Some(None),
            checkpoint: Some(true),
            ..ControlChange::default()
        })
        .unwrap();
    viewer.until("the pace set elsewhere", |told| {
        told.parameters.get("pace").is_some_and(|pace| pace == 0.0)
    });
    let checkpoint_seen = viewer.told.parameters["checkpoint"].clone();
    assert_eq!(checkpoint_seen, false, "not subscribed: as last read");
    viewer.send(r#"{"op":"unsubscribeParameterUpdates","parameterNames":[]}"#);
    let quiet = viewer.get("quiet");
    assert_eq!(quiet["checkpoint"], true);

    let revision = controls.revision();
    for (request, reason) in [
        (
            r#"{"op":"setParameters","parameters":[{"name":"pace","value":1e308,"type":"float64"}]}"#,
            "at most 10000",
        ),
        (
            r#"{"op":"setParameters","parameters":[{"name":"pace","value":[1,2],"type":"float64_array"}]}"#,
            "float64_array",
        ),
        (
            r#"{"op":"setParameters","parameters":[{"name":"checkpoint"}]}"#,
            "cannot be unset",
        ),
        (
            r#"{"op":"setParameters","parameters":[{"name":"state","value":"finished"}]}"#,
            "read-only",
        ),
        (
            r#"{"op":"getParameters","parameterNames":"all"}"#,
            "cannot read",
        ),
        ("not json", "cannot read"),
    ] {
        let refused = viewer.refused(request);
        assert!(refused.contains(reason), "{request}: {refused}");
    }
    let binary = {
        let socket = &mut viewer.viewer.socket;
        viewer
            .viewer
            .runtime
            .block_on(socket.send(Message::binary(vec![2, 0, 0])))
    };
    binary.expect("a binary frame is sent");
    viewer.until("the binary frame's refusal", |told| {
        told.statuses
            .iter()
            .any(|s| s["message"].as_str().unwrap().contains("no binary"))
    });
    assert_eq!(controls.revision(), revision, "bad requests change nothing");
    assert_eq!(viewer.get("still")["pace"], 0.0, "the server still answers");
    live.stop();
}
