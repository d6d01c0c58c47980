//! The live view end to end: real WebSocket viewers speaking `foxglove.websocket.v1` to a learning over TCP.
//! A viewer reads the advertisement, subscribes, decodes every binary message frame and checks each payload
//! against the schema its channel advertised; a viewer that never reads and one that leaves mid-run change
//! nothing the learning computes (the checkpoint's bytes are those of the same learning without a viewer). A
//! viewer follows the learning's clock in time frames, and every connection to one learning sees one session.

use std::collections::{BTreeMap, HashMap};
use std::net::SocketAddr;
use std::path::Path;
use std::sync::{Arc, mpsc};

use futures_util::{SinkExt, StreamExt};
use robot_client::{LOG_FILE, NoopObserver, Schedule, learn_logged};
use robot_live::{LiveConfig, LiveServer, SUBPROTOCOL};
use robot_log::write::{LIVE_METADATA, LiveSink};
use robot_log::{LogDetail, McapLogAt};
use tokio::net::TcpStream;
use tokio_tungstenite::WebSocketStream;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

use crate::util::{learn_options, small_learning, start_server, temporary_dir};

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
                .send(Message::text(
                    r#"{"op":"subscribeParameterUpdates","parameterNames":[]}"#,
                ))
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
                                .contains("`subscribeParameterUpdates` is not offered"),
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
