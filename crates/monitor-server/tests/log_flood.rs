//! A client that does not read cannot flood the server's log: dropped pushes are counted and reported once per
//! period, not once per drop.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Opens a session in `role` and returns the stream once the welcome has arrived.
fn hello(stream: TcpStream, role: &str) -> (BufReader<TcpStream>, TcpStream) {
    stream
        .set_read_timeout(Some(Duration::from_secs(20)))
        .unwrap();
    // One write per frame, sent at once: no wait for a delayed acknowledgement.
    stream.set_nodelay(true).unwrap();
    let mut writer = stream.try_clone().unwrap();
    let mut reader = BufReader::new(stream);
    writeln!(
        writer,
        r#"{{"id":0,"type":"hello","version":1,"role":"{role}"}}"#
    )
    .unwrap();
    let mut welcome = String::new();
    reader.read_line(&mut welcome).unwrap();
    assert!(welcome.contains("welcome"), "{welcome}");
    (reader, writer)
}

/// A connection whose receive buffer holds a few kilobytes, so that the server's queue for it fills at once.
fn connect_with_small_receive_buffer(address: SocketAddr) -> TcpStream {
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .build()
        .unwrap();
    let stream = runtime.block_on(async {
        let socket = tokio::net::TcpSocket::new_v4().unwrap();
        socket.set_recv_buffer_size(4096).unwrap();
        socket.connect(address).await.unwrap()
    });
    let stream = stream.into_std().unwrap();
    stream.set_nonblocking(false).unwrap();
    stream
}

#[test]
fn dropped_pushes_are_reported_as_counts_not_one_line_each() {
    let started = Instant::now();
    let mut server = Command::new(env!("CARGO_BIN_EXE_monitor-server"))
        .args([
            "--listen",
            "127.0.0.1:0",
            "--robots",
            "6",
            "--max-frame-bytes",
            "4096",
            "--max-queued-bytes",
            "16384",
            "--write-timeout-s",
            "600",
        ])
        .env("RUST_LOG", "info")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the server starts");
    let mut stdout = BufReader::new(server.stdout.take().unwrap());
    let mut banner = String::new();
    stdout.read_line(&mut banner).unwrap();
    let address: SocketAddr = banner
        .split_whitespace()
        .find_map(|word| word.parse().ok())
        .unwrap_or_else(|| panic!("no address in {banner:?}"));

    let (mut robot_reader, mut robot) = hello(TcpStream::connect(address).unwrap(), "robot");
    let (_observer_reader, mut observer) =
        hello(connect_with_small_receive_buffer(address), "observer");
    writeln!(
        observer,
        r#"{{"id":1,"type":"subscribe","every_steps":1,"truth":true}}"#
    )
    .unwrap();
    // Thousands of pushes the observer never reads: most are dropped.
    let steps = 3500;
    let mut line = String::new();
    for id in 2..2 + steps {
        let walk = format!("{{\"id\":{id},\"type\":\"walk\",\"command\":\"left_turn\"}}\n");
        robot.write_all(walk.as_bytes()).unwrap();
        loop {
            line.clear();
            robot_reader.read_line(&mut line).unwrap();
            if line.contains(r#""type":"walked""#) {
                break;
            }
        }
    }
    drop((robot, robot_reader, observer));
    // Ctrl-C, as a user would stop it.
    let interrupted = Command::new("kill")
        .args(["-INT", &server.id().to_string()])
        .status()
        .unwrap();
    assert!(interrupted.success());
    let status = server.wait().unwrap();
    assert!(status.success(), "{status}");
    let mut stderr = String::new();
    server
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut stderr)
        .unwrap();
    let reports: Vec<&str> = stderr.lines().filter(|l| l.contains("dropped")).collect();
    assert!(!reports.is_empty(), "the drops are reported: {stderr}");
    // One report per 10 s and one at the close, however many pushes were dropped.
    let allowed = started.elapsed().as_secs() as usize / 10 + 1;
    assert!(
        reports.len() <= allowed,
        "{} lines about drops in {:?}:\n{}",
        reports.len(),
        started.elapsed(),
        reports.join("\n")
    );
    assert!(
        reports.iter().any(|l| l.contains("dropped=")),
        "each report counts its drops: {reports:?}"
    );
}
