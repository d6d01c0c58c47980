//! Protocol round trips: one request and its reply against a bare tokio line echo over the same loopback, and the
//! throughput and tail latency of 64 robot clients at once.
//!
//! Run with `cargo bench -p monitor-server`. Besides criterion's figures it prints the ratio of the monitor's
//! round trip to the echo's, measured interleaved in one run, and the 64-client latency percentiles.

use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

use criterion::{Criterion, criterion_group, criterion_main};
use monitor_server::{BackgroundServer, Config};
use tokio::io::{AsyncBufReadExt, AsyncWriteExt};

/// A blocking line client, as the robot client uses.
struct LineClient {
    reader: BufReader<TcpStream>,
    writer: TcpStream,
    line: String,
}

impl LineClient {
    fn connect(address: SocketAddr) -> LineClient {
        let stream = TcpStream::connect(address).unwrap();
        stream.set_nodelay(true).unwrap();
        LineClient {
            reader: BufReader::new(stream.try_clone().unwrap()),
            writer: stream,
            line: String::new(),
        }
    }

    fn round_trip(&mut self, request: &[u8]) -> usize {
        self.writer.write_all(request).unwrap();
        self.line.clear();
        self.reader.read_line(&mut self.line).unwrap()
    }

    fn hello(address: SocketAddr, role: &str) -> LineClient {
        let mut client = LineClient::connect(address);
        let hello = format!("{{\"id\":0,\"type\":\"hello\",\"version\":1,\"role\":\"{role}\"}}\n");
        client.round_trip(hello.as_bytes());
        assert!(client.line.contains("welcome"), "{}", client.line);
        client
    }
}

/// A bare tokio echo of lines on its own thread: the floor any line protocol over loopback stands on.
fn start_echo() -> SocketAddr {
    let (sender, receiver) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap();
        runtime.block_on(async move {
            let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
            sender.send(listener.local_addr().unwrap()).unwrap();
            loop {
                let (stream, _) = listener.accept().await.unwrap();
                stream.set_nodelay(true).unwrap();
                tokio::spawn(async move {
                    let (read, mut write) = stream.into_split();
                    let mut lines = tokio::io::BufReader::new(read);
                    let mut line = String::new();
                    while lines.read_line(&mut line).await.unwrap_or(0) > 0 {
                        if write.write_all(line.as_bytes()).await.is_err() {
                            break;
                        }
                        line.clear();
                    }
                });
            }
        });
    });
    receiver.recv().unwrap()
}

const PING: &[u8] = b"{\"id\":1,\"type\":\"ping\"}\n";
const POSITIONS: &[u8] = b"{\"id\":2,\"type\":\"positions\"}\n";

fn round_trips(c: &mut Criterion) {
    let echo = start_echo();
    let server = BackgroundServer::start(Config::default()).unwrap();
    let mut echo_client = LineClient::connect(echo);
    let mut monitor = LineClient::hello(server.address(), "robot");

    let mut group = c.benchmark_group("round_trip");
    group.bench_function("tokio_echo", |b| b.iter(|| echo_client.round_trip(PING)));
    group.bench_function("monitor_ping", |b| b.iter(|| monitor.round_trip(PING)));
    group.bench_function("monitor_positions", |b| {
        b.iter(|| monitor.round_trip(POSITIONS))
    });
    group.bench_function("monitor_walk_lockstep", |b| {
        b.iter(|| monitor.round_trip(b"{\"id\":3,\"type\":\"walk\",\"command\":\"left_turn\"}\n"))
    });
    group.finish();

    // The ratio, interleaved so both see the same machine load.
    let rounds = 20_000;
    let (mut echo_times, mut ping_times) = (Vec::with_capacity(rounds), Vec::with_capacity(rounds));
    for _ in 0..rounds {
        let start = Instant::now();
        echo_client.round_trip(PING);
        echo_times.push(start.elapsed());
        let start = Instant::now();
        monitor.round_trip(PING);
        ping_times.push(start.elapsed());
    }
    let (echo_median, ping_median) = (
        percentile(&mut echo_times, 0.5),
        percentile(&mut ping_times, 0.5),
    );
    println!(
        "interleaved medians over {rounds} round trips: echo {:.1} µs, monitor ping {:.1} µs, ratio {:.2}",
        micros(echo_median),
        micros(ping_median),
        ping_median.as_secs_f64() / echo_median.as_secs_f64()
    );
}

fn concurrent_robots(_: &mut Criterion) {
    const READINGS: &[u8] = b"{\"id\":4,\"type\":\"readings\"}\n";
    const WALK: &[u8] = b"{\"id\":5,\"type\":\"walk\",\"command\":\"left_turn\"}\n";
    concurrent(
        "monitor and sensor requests (positions, readings)",
        &[POSITIONS, READINGS],
    );
    concurrent(
        "lockstep walks (every walk waits for all 64 robots, then the world steps)",
        &[WALK],
    );
}

/// 64 robot clients sending `mix` in turn, back to back, as fast as the server answers.
fn concurrent(label: &str, mix: &'static [&'static [u8]]) {
    const ROBOTS: usize = 64;
    const REQUESTS: usize = 2_000;
    let mut config = Config::default();
    config.world.robots = sim::RobotsConfig::in_a_row(ROBOTS);
    config.world.robots.start_poses = (0..ROBOTS)
        .map(|i| {
            sim::Pose::new(
                -1800.0 + 120.0 * (i % 30) as f64,
                1300.0 - 400.0 * (i / 30) as f64,
                0.0,
            )
        })
        .collect();
    let server = BackgroundServer::start(config).unwrap();
    let address = server.address();
    // The 64 robots are tasks on one client thread, so the server keeps the other core.
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let (mut all, elapsed) = runtime.block_on(async move {
        let mut robots = Vec::new();
        for _ in 0..ROBOTS {
            let stream = tokio::net::TcpStream::connect(address).await.unwrap();
            stream.set_nodelay(true).unwrap();
            let (read, write) = stream.into_split();
            let mut robot = (tokio::io::BufReader::new(read), write, String::new());
            async_round_trip(
                &mut robot,
                b"{\"id\":0,\"type\":\"hello\",\"version\":1,\"role\":\"robot\"}\n",
            )
            .await;
            robots.push(robot);
        }
        let began = Instant::now();
        let tasks: Vec<_> = robots
            .into_iter()
            .map(|mut robot| {
                tokio::spawn(async move {
                    let mut latencies = Vec::with_capacity(REQUESTS);
                    for i in 0..REQUESTS {
                        let start = Instant::now();
                        async_round_trip(&mut robot, mix[i % mix.len()]).await;
                        latencies.push(start.elapsed());
                    }
                    latencies
                })
            })
            .collect();
        let mut all = Vec::new();
        for task in tasks {
            all.extend(task.await.unwrap());
        }
        (all, began.elapsed())
    });
    println!(
        "{ROBOTS} robots × {REQUESTS} {label}: {:.0} requests/s, latency p50 {:.0} µs, p99 {:.0} µs, \
         p99.9 {:.0} µs",
        all.len() as f64 / elapsed.as_secs_f64(),
        micros(percentile(&mut all, 0.5)),
        micros(percentile(&mut all, 0.99)),
        micros(percentile(&mut all, 0.999)),
    );
}

type AsyncLineClient = (
    tokio::io::BufReader<tokio::net::tcp::OwnedReadHalf>,
    tokio::net::tcp::OwnedWriteHalf,
    String,
);

async fn async_round_trip(client: &mut AsyncLineClient, request: &[u8]) {
    client.1.write_all(request).await.unwrap();
    client.2.clear();
    client.0.read_line(&mut client.2).await.unwrap();
}

fn percentile(samples: &mut [Duration], quantile: f64) -> Duration {
    samples.sort_unstable();
    samples[((samples.len() - 1) as f64 * quantile).round() as usize]
}

fn micros(duration: Duration) -> f64 {
    duration.as_secs_f64() * 1e6
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(Duration::from_secs(1)).measurement_time(Duration::from_secs(3));
    targets = round_trips, concurrent_robots
}
criterion_main!(benches);
