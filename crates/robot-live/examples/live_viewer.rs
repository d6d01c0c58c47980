//! A headless viewer of a learning's live view: connects to `robot-client --live` as Foxglove would
//! (`foxglove.websocket.v1`), subscribes to every advertised channel, reads until the server closes and prints
//! how many messages and bytes each topic brought, the session, and how many time frames set its clock and to
//! what time last. Useful to check a live view without the app, and as the
//! reading client of the live view's benchmark (BENCHMARKS.md).
//!
//! `cargo run --release -p robot-live --example live_viewer -- [ws://127.0.0.1:8765] [--wait-s 30]`: it retries
//! connecting for up to `--wait-s` seconds, so it can be started before the learning.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut url = "ws://127.0.0.1:8765".to_owned();
    let mut wait = Duration::from_secs(30);
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        if arg == "--wait-s" {
            let seconds: f64 = args.next().ok_or("--wait-s needs a number")?.parse()?;
            wait = Duration::from_secs_f64(seconds);
        } else {
            url = arg;
        }
    }
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()?;
    runtime.block_on(view(&url, wait))
}

async fn view(url: &str, wait: Duration) -> Result<(), Box<dyn std::error::Error>> {
    let address = url.trim_start_matches("ws://").trim_end_matches('/');
    let started = Instant::now();
    let stream = loop {
        match tokio::net::TcpStream::connect(address).await {
            Ok(stream) => break stream,
            Err(error) if started.elapsed() > wait => {
                return Err(format!("cannot reach {url}: {error}").into());
            }
            // Not listening yet: the learning is still starting.
            Err(_) => tokio::time::sleep(Duration::from_millis(20)).await,
        }
    };
    let mut request = url.into_client_request()?;
    request
        .headers_mut()
        .insert("sec-websocket-protocol", robot_live::SUBPROTOCOL.parse()?);
    let (mut socket, _) = tokio_tungstenite::client_async(request, stream).await?;
    let mut topics: BTreeMap<u32, String> = BTreeMap::new();
    let mut counts: BTreeMap<String, (u64, u64)> = BTreeMap::new();
    let mut session = String::new();
    let (mut times, mut last_time_ns) = (0_u64, None);
    while let Some(frame) = socket.next().await {
        match frame? {
            Message::Text(text) => {
                let op: serde_json::Value = serde_json::from_str(&text)?;
                if op["op"] == "serverInfo" {
                    session = op["sessionId"].as_str().unwrap_or_default().to_owned();
                } else if op["op"] == "advertise" {
                    let mut subscriptions = Vec::new();
                    for channel in op["channels"].as_array().ok_or("no channels")? {
                        let id = channel["id"].as_u64().ok_or("a channel without id")?;
                        let id = u32::try_from(id)?;
                        topics.insert(id, channel["topic"].as_str().unwrap_or("?").to_owned());
                        subscriptions.push(serde_json::json!({ "id": id, "channelId": id }));
                    }
                    let subscribe =
                        serde_json::json!({ "op": "subscribe", "subscriptions": subscriptions });
                    socket.send(Message::text(subscribe.to_string())).await?;
                } else if op["op"] == "status" {
                    eprintln!("status: {}", op["message"]);
                }
            }
            Message::Binary(bytes) if bytes.len() >= 13 && bytes[0] == 1 => {
                let subscription = u32::from_le_bytes(bytes[1..5].try_into()?);
                let topic = topics.get(&subscription).cloned().unwrap_or_default();
                let entry = counts.entry(topic).or_default();
                entry.0 += 1;
                entry.1 += (bytes.len() - 13) as u64;
            }
            Message::Binary(bytes) if bytes.len() == 9 && bytes[0] == 2 => {
                times += 1;
                last_time_ns = Some(u64::from_le_bytes(bytes[1..9].try_into()?));
            }
            Message::Close(_) => break,
            _ => {}
        }
    }
    for (topic, (messages, bytes)) in &counts {
        println!("{topic}: {messages} messages, {bytes} bytes");
    }
    println!("session {session}");
    match last_time_ns {
        Some(time_ns) => println!(
            "clock: {times} time frames, the last at {:.1} s",
            time_ns as f64 * 1e-9
        ),
        None => println!("clock: no time frame"),
    }
    Ok(())
}
