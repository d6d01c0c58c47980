//! SIGINT and SIGTERM through the binary, sent as real signals once the work shows progress: a learning
//! (embedded, over TCP, watched live) stops at its next run's checkpoint with its log indexed, its lock gone and
//! the documented status (130, 143), and `--resume` ends it with exactly the runs of one never stopped; a second
//! SIGINT ends it at once, its log then recoverable; a learning paused by its viewer still stops; `experiment` and
//! `transfer` keep the jobs they finished and the same command does the rest, to the files of a run never stopped.

mod common;

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read};
use std::net::SocketAddr;
use std::os::unix::process::ExitStatusExt as _;
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStderr, ChildStdout, Command, ExitStatus, Output, Stdio};

use futures_util::{SinkExt, StreamExt};
use monitor_server::{BackgroundServer, Config};
use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;
use protocol::ClockMode;
use robot_log::schema::RunMessage;
use robot_review::{Readable, Review};
use tokio_tungstenite::WebSocketStream;
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

use common::{files_where, fresh_path, stderr};

/// A short learning of the paper's GA, both behaviours alternating: 2 × 4 × 4 = 32 runs.
const SHORT: &[&str] = &[
    "--method",
    "ga",
    "--test-starts",
    "0",
    "--seed",
    "7",
    "--population",
    "4",
    "--generations",
    "4",
    "--max-run-time",
    "5",
];

fn robot_client() -> Command {
    let mut command = Command::new(env!("CARGO_BIN_EXE_robot-client"));
    command.env("NO_COLOR", "1");
    command
}

/// Starts `robot-client args`, its stdout and stderr piped.
fn start(args: &[&str]) -> Child {
    robot_client()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the binary starts")
}

/// Reads `child`'s stderr line by line until one contains `evidence` (the progress the test waits for), and
/// gives the rest of the stream to read later.
fn wait_for(child: &mut Child, evidence: &str) -> BufReader<ChildStderr> {
    let mut lines = BufReader::new(child.stderr.take().expect("stderr is piped"));
    let mut seen = String::new();
    loop {
        let mut line = String::new();
        let read = lines.read_line(&mut line).unwrap();
        assert!(read > 0, "the process ended before `{evidence}`: {seen}");
        seen.push_str(&line);
        if line.contains(evidence) {
            return lines;
        }
    }
}

fn send(child: &Child, signal: Signal) {
    kill(Pid::from_raw(i32::try_from(child.id()).unwrap()), signal).unwrap();
}

/// Waits for `child` to end; its status, stdout and the rest of its stderr.
fn finish(mut child: Child, mut rest: BufReader<ChildStderr>) -> (ExitStatus, String, String) {
    let mut stdout = String::new();
    child
        .stdout
        .take()
        .unwrap()
        .read_to_string(&mut stdout)
        .unwrap();
    let mut err = String::new();
    rest.read_to_string(&mut err).unwrap();
    (child.wait().unwrap(), stdout, err)
}

fn run(args: &[&str]) -> Output {
    robot_client().args(args).output().expect("the binary runs")
}

/// `args`, then `--out out`.
fn into(args: &[&str], out: &Path) -> Vec<String> {
    let mut args: Vec<String> = args.iter().map(|a| (*a).to_owned()).collect();
    args.extend(["--out".to_owned(), out.display().to_string()]);
    args
}

/// The args of [`SHORT`] into `out`, then `extra`.
fn short(out: &Path, extra: &[&str]) -> Vec<String> {
    let mut args = into(SHORT, out);
    args.extend(extra.iter().map(|a| (*a).to_owned()));
    args
}

fn strs(args: &[String]) -> Vec<&str> {
    args.iter().map(String::as_str).collect()
}

/// The checks of a learning stopped cleanly: its log reads whole through its summary and indexes (our review and
/// the `mcap` crate), no lock file is left, and its summary says it is not finished; gives its runs scored.
fn check_stopped_cleanly(out: &Path) -> u64 {
    let log = out.join("log.mcap");
    let review = Review::read(&log).expect("the log reads");
    assert_eq!(review.readable, Readable::Whole, "the log is finished");
    let bytes = std::fs::read(&log).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("the log has a summary");
    assert!(!summary.chunk_indexes.is_empty(), "and chunk indexes");
    assert!(!out.join("learner.lock").exists(), "no lock file is left");
    let written: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(written["finished"], false);
    let runs = written["runs_scored"].as_u64().unwrap();
    assert_eq!(
        review.runs.len() as u64,
        runs,
        "the log holds every run scored"
    );
    runs
}

/// Every run in the logs of `out` (`log.mcap`, then `log-1.mcap`, …), in order.
fn runs(out: &Path) -> Vec<RunMessage> {
    let mut runs = Vec::new();
    let mut path = out.join("log.mcap");
    let mut part = 0;
    while path.exists() {
        runs.extend(Review::read(&path).unwrap().runs);
        part += 1;
        path = out.join(format!("log-{part}.mcap"));
    }
    runs
}

/// What identifies a run: its behaviour, generation, individual and trial.
fn identities(runs: &[RunMessage]) -> Vec<(String, usize, usize, usize)> {
    runs.iter()
        .map(|r| (r.behaviour.clone(), r.generation, r.individual, r.trial))
        .collect()
}

/// What a finished learning's directory holds but its logs and lock: checkpoint, summary, controllers, histories.
fn results(out: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    files_where(out, |name| {
        !name.ends_with(".mcap") && name != "learner.lock"
    })
}

/// A learning on the embedded monitor, stopped by SIGINT once a generation has closed: exit 130 at the next
/// run's checkpoint, its log indexed, no lock; `--resume` scores the remaining runs, none lost or doubled.
#[test]
fn sigint_stops_an_embedded_learning_at_a_run_and_resume_scores_each_run_once() {
    let out = fresh_path("signals", "embedded");
    let mut child = start(&strs(&short(&out, &[])));
    let rest = wait_for(&mut child, "generation 1/4");
    send(&child, Signal::SIGINT);
    let (status, stdout, err) = finish(child, rest);
    assert_eq!(status.code(), Some(130), "{status}: {err}");
    assert!(err.contains("SIGINT: stopping"), "{err}");
    assert!(
        stdout.contains("stopped on SIGINT after ") && stdout.contains("--resume"),
        "{stdout}"
    );
    let stopped = check_stopped_cleanly(&out);
    assert!((4..32).contains(&stopped), "{stopped} runs");

    let out_arg = out.display().to_string();
    let resumed = run(&[
        "--quiet",
        "--test-starts",
        "0",
        "--resume",
        out_arg.as_str(),
    ]);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    let whole = fresh_path("signals", "embedded-whole");
    assert!(run(&strs(&short(&whole, &["--quiet"]))).status.success());
    assert_eq!(identities(&runs(&out)), identities(&runs(&whole)));
    for dir in [out, whole] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// The lockstep monitor the learnings over TCP reach: it keeps its world between a stopped learning and its
/// resume, as a real monitor would.
fn monitor() -> BackgroundServer {
    BackgroundServer::start(Config {
        seed: 7,
        clock: ClockMode::Lockstep,
        ..Config::default()
    })
    .expect("the monitor starts")
}

/// A learning over TCP stopped by SIGTERM once a generation has closed: exit 143, its log indexed, no lock; resumed
/// against the same monitor it ends with exactly the runs, controllers, histories, checkpoint and summary of the
/// same learning never stopped.
#[test]
fn sigterm_stops_a_learning_over_tcp_and_resume_ends_exactly_as_one_never_stopped() {
    let server = monitor();
    let address = server.address().to_string();
    let out = fresh_path("signals", "tcp");
    let mut child = start(&strs(&short(&out, &["--monitor", &address])));
    let rest = wait_for(&mut child, "generation 1/4");
    send(&child, Signal::SIGTERM);
    let (status, stdout, err) = finish(child, rest);
    assert_eq!(status.code(), Some(143), "{status}: {err}");
    assert!(stdout.contains("stopped on SIGTERM after "), "{stdout}");
    check_stopped_cleanly(&out);
    let out_arg = out.display().to_string();
    let resumed = run(&[
        "--quiet",
        "--test-starts",
        "0",
        "--monitor",
        &address,
        "--resume",
        &out_arg,
    ]);
    assert!(resumed.status.success(), "{}", stderr(&resumed));
    server.stop();

    let fresh = monitor();
    let whole = fresh_path("signals", "tcp-whole");
    let address = fresh.address().to_string();
    let uninterrupted = run(&strs(&short(&whole, &["--quiet", "--monitor", &address])));
    assert!(uninterrupted.status.success(), "{}", stderr(&uninterrupted));
    fresh.stop();
    assert_eq!(runs(&out), runs(&whole), "the same runs, scored once each");
    assert_eq!(results(&out), results(&whole));
    for dir in [out, whole] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// A second SIGINT while the first waits for the run in progress ends the learning at once (killed by the
/// signal): its log is cut, and `review --recover` makes it whole.
#[test]
fn a_second_sigint_ends_the_learning_at_once_and_its_log_recovers() {
    let out = fresh_path("signals", "twice");
    // Paced to a twentieth of the dog's speed, a control period takes two wall seconds: the run that started is
    // still in progress when the second signal comes, milliseconds after the first.
    let mut child = robot_client()
        .args(strs(&short(&out, &["--pace", "0.05"])))
        .env("RUST_LOG", "robot_client=debug")
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = wait_for(&mut child, "run started");
    send(&child, Signal::SIGINT);
    let mut seen = String::new();
    while !seen.contains("SIGINT: stopping") {
        seen.clear();
        assert!(
            lines.read_line(&mut seen).unwrap() > 0,
            "the learning ended"
        );
    }
    send(&child, Signal::SIGINT);
    let (status, _, err) = finish(child, lines);
    assert_eq!(
        status.signal(),
        Some(Signal::SIGINT as i32),
        "{status}: {err}"
    );
    let log = out.join("log.mcap");
    let cut = Review::read(&log).expect("the cut log reads");
    assert!(
        matches!(cut.readable, Readable::Sequential { .. }),
        "{:?}",
        cut.readable
    );
    let copy = out.with_extension("recovered.mcap");
    let recovered = robot_client()
        .arg("review")
        .arg(&log)
        .arg("--recover")
        .arg(&copy)
        .output()
        .unwrap();
    assert!(recovered.status.success(), "{}", stderr(&recovered));
    assert_eq!(Review::read(&copy).unwrap().readable, Readable::Whole);
    std::fs::remove_file(copy).unwrap();
    std::fs::remove_dir_all(out).unwrap();
}

/// The live view's address, from the first line `child` prints, and the rest of its stdout.
fn live_address(child: &mut Child) -> (SocketAddr, BufReader<ChildStdout>) {
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut banner = String::new();
    stdout.read_line(&mut banner).unwrap();
    let address = banner
        .split_whitespace()
        .find_map(|word| word.strip_prefix("ws://")?.parse().ok())
        .unwrap_or_else(|| panic!("no address in {banner:?}"));
    (address, stdout)
}

/// A Foxglove viewer connected to the live view at `address`.
async fn connect_viewer(address: SocketAddr) -> WebSocketStream<tokio::net::TcpStream> {
    let mut request = format!("ws://{address}").into_client_request().unwrap();
    request.headers_mut().insert(
        "sec-websocket-protocol",
        robot_live::SUBPROTOCOL.parse().unwrap(),
    );
    let stream = tokio::net::TcpStream::connect(address).await.unwrap();
    tokio_tungstenite::client_async(request, stream)
        .await
        .unwrap()
        .0
}

/// A watched learning stopped by SIGINT closes its viewers with a reason that says so and how it continues.
#[test]
fn a_stopped_learning_closes_its_live_viewers_saying_why() {
    let out = fresh_path("signals", "live");
    let mut child = start(&strs(&short(
        &out,
        &["--live", "127.0.0.1:0", "--pace", "20"],
    )));
    let (address, _stdout) = live_address(&mut child);
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let reason = runtime.block_on(async {
        let mut socket = connect_viewer(address).await;
        // serverInfo, then the advertisement: the viewer has joined a learning that runs.
        for _ in 0..2 {
            assert!(matches!(socket.next().await, Some(Ok(Message::Text(_)))));
        }
        send(&child, Signal::SIGINT);
        loop {
            match socket.next().await {
                Some(Ok(Message::Close(Some(frame)))) => break frame.reason.to_string(),
                Some(Ok(_)) => {}
                other => panic!("no close frame: {other:?}"),
            }
        }
    });
    assert!(
        reason.contains("SIGINT") && reason.contains("--resume"),
        "{reason}"
    );
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status}");
    check_stopped_cleanly(&out);
    std::fs::remove_dir_all(out).unwrap();
}

/// A learning started paused (`--start-paused`), its viewer told so through the parameters, still stops on
/// SIGINT: the signal lifts the pause (`state` reads `stopping`), the run in progress ends, and the learning stops
/// at its checkpoint with the documented status, its viewer closed saying why.
#[test]
fn a_paused_learning_still_stops_on_sigint_at_the_end_of_its_run() {
    let out = fresh_path("signals", "paused");
    let mut child = start(&strs(&short(
        &out,
        &["--live", "127.0.0.1:0", "--start-paused"],
    )));
    let (address, mut stdout) = live_address(&mut child);
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    let (states, reason) = runtime.block_on(async {
        let mut socket = connect_viewer(address).await;
        socket
            .send(Message::text(
                r#"{"op":"subscribeParameterUpdates","parameterNames":["state"]}"#,
            ))
            .await
            .unwrap();
        let mut states = Vec::new();
        let mut signalled = false;
        let within = std::time::Duration::from_secs(120);
        loop {
            let frame = tokio::time::timeout(within, socket.next())
                .await
                .unwrap_or_else(|_| panic!("timed out: states {states:?}"));
            match frame {
                Some(Ok(Message::Text(text))) => {
                    let frame: serde_json::Value = serde_json::from_str(&text).unwrap();
                    if frame["op"] == "parameterValues" {
                        for parameter in frame["parameters"].as_array().unwrap() {
                            states.push(parameter["value"].as_str().unwrap().to_owned());
                        }
                    }
                }
                Some(Ok(Message::Close(Some(frame)))) => break (states, frame.reason.to_string()),
                Some(Ok(_)) => {}
                other => panic!("no close frame: {other:?} (states {states:?})"),
            }
            if !signalled && states.last().is_some_and(|state| state == "paused") {
                // Paused at its first control period, in its first run.
                send(&child, Signal::SIGINT);
                signalled = true;
            }
        }
    });
    assert!(states.contains(&"paused".to_owned()), "{states:?}");
    let stopping = states.iter().position(|state| state == "stopping");
    assert!(
        stopping.is_some_and(|at| !states[at..].contains(&"paused".to_owned())),
        "the signal lifts the pause for good: {states:?}"
    );
    assert!(
        reason.contains("SIGINT") && reason.contains("--resume"),
        "{reason}"
    );
    let mut printed = String::new();
    stdout.read_to_string(&mut printed).unwrap();
    let status = child.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{status}");
    assert!(
        printed.contains("stopped on SIGINT after 1 runs"),
        "{printed}"
    );
    assert_eq!(
        check_stopped_cleanly(&out),
        1,
        "the run in progress, then the stop"
    );
    std::fs::remove_dir_all(out).unwrap();
}

/// The files of an experiment's report (results, CSV files, figures), not its plan, jobs or timing.
fn report(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    files_where(dir, |name| {
        !name.ends_with(".json") && !name.ends_with(".claim") && name != "timing.txt"
    })
}

/// `experiment` stopped by SIGTERM once a job is done: exit 143 with the jobs done kept; the same command does
/// the rest, and the report is that of a run never stopped.
#[test]
fn sigterm_stops_an_experiment_keeping_its_finished_jobs_and_the_same_command_does_the_rest() {
    let experiment = |out: &Path| {
        let mut args = vec!["experiment", "--seeds", "4", "--method", "ga", "--schedule"];
        args.extend(["episodic", "--no-robustness", "--test-starts", "1"]);
        args.extend(["--threads", "1", "--population", "2", "--generations", "2"]);
        args.extend(["--max-run-time", "5"]);
        into(&args, out)
    };
    let out = fresh_path("signals", "experiment");
    let mut child = start(&strs(&experiment(&out)));
    let rest = wait_for(&mut child, "seed 1 done");
    send(&child, Signal::SIGTERM);
    let (status, stdout, err) = finish(child, rest);
    assert_eq!(status.code(), Some(143), "{status}: {err}");
    assert!(stdout.contains("stopped on SIGTERM: "), "{stdout}");
    assert!(!out.join("timing.txt").exists());
    let again = run(&strs(&experiment(&out)));
    assert!(again.status.success(), "{}", stderr(&again));
    let timing = std::fs::read_to_string(out.join("timing.txt")).unwrap();
    assert!(timing.contains("(resumed: "), "{timing}");

    let whole = fresh_path("signals", "experiment-whole");
    assert!(run(&strs(&experiment(&whole))).status.success());
    assert_eq!(report(&out), report(&whole));
    for dir in [out, whole] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// `transfer` stopped by SIGINT once its simulation learning is done: exit 130 with it kept; the same command
/// does the rest, and the results are those of a run never stopped.
#[test]
fn sigint_stops_a_transfer_keeping_its_finished_learnings_and_the_same_command_does_the_rest() {
    let transfer = |out: &Path| {
        let mut args = vec!["transfer", "--seeds", "1", "--simulation-generations", "1"];
        args.extend([
            "--simulation-runs-per-individual",
            "1",
            "--generations",
            "1",
        ]);
        args.extend(["--condition", "scratch", "--condition", "transfer"]);
        args.extend(["--test-starts", "1", "--threads", "1"]);
        into(&args, out)
    };
    let out = fresh_path("signals", "transfer");
    let mut child = start(&strs(&transfer(&out)));
    let rest = wait_for(&mut child, "the simulation learning of seed 1 done");
    send(&child, Signal::SIGINT);
    let (status, stdout, err) = finish(child, rest);
    assert_eq!(status.code(), Some(130), "{status}: {err}");
    assert!(
        stdout.contains("stopped on SIGINT: 1 of 1 simulation") && stdout.contains(" of 2 on-line"),
        "{stdout}"
    );
    let again = run(&strs(&transfer(&out)));
    assert!(again.status.success(), "{}", stderr(&again));
    let said = String::from_utf8_lossy(&again.stdout);
    assert!(said.contains("1 simulation and "), "{said}");
    assert!(
        !out.join("progress.json").exists(),
        "done: nothing left to continue"
    );

    let whole = fresh_path("signals", "transfer-whole");
    assert!(run(&strs(&transfer(&whole))).status.success());
    assert_eq!(report(&out), report(&whole));
    for dir in [out, whole] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}
