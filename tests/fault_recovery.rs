//! Faults of whole processes: the built `monitor-server` and `robot-client` binaries over loopback, one of them
//! frozen with SIGSTOP and continued with SIGCONT. A monitor frozen past the client's link timeout, and one robot
//! of eight stalled past the server's idle timeout: every learning still finishes with all its runs.
//!
//! No test sleeps for timing: each waits for a line a process writes (the server's banner and log, the client's
//! log), with a failsafe so that a regression fails instead of hanging. Every process is killed if the test ends
//! early.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex, OnceLock, PoisonError};
use std::time::{Duration, Instant};

use crate::util::temporary_dir;

/// How long a test waits for a process's line or end before it calls the process stuck: far beyond what the
/// tests take (seconds), so it only fires when something would wait for ever.
const FAILSAFE: Duration = Duration::from_secs(120);

/// The learning both tests run: the paper's GA, 2 generations of 4 for each behaviour (16 runs), no end-of-learning
/// test. `--quiet`: the test reads the log, not the progress lines.
const LEARNING: &[&str] = &[
    "learn",
    "--quiet",
    "--method",
    "ga",
    "--test-starts",
    "0",
    "--population",
    "4",
    "--generations",
    "2",
    "--max-run-time",
    "5",
];

/// The directory of the workspace's binaries, built once per test process in this test's profile: the e2e package
/// cannot name another package's binaries, so it builds them as `cargo build` would (nothing to do when they are
/// fresh) next to its own executable.
fn binaries() -> &'static Path {
    static BUILT: OnceLock<PathBuf> = OnceLock::new();
    BUILT.get_or_init(|| {
        let test = std::env::current_exe().expect("the test's executable");
        // <target>/<profile>/deps/e2e-<hash>
        let profile_dir = test
            .parent()
            .and_then(Path::parent)
            .expect("the test runs from <target>/<profile>/deps")
            .to_owned();
        let target_dir = profile_dir.parent().expect("a target directory");
        let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
        let mut build = Command::new(cargo);
        build
            .args(["build", "--quiet", "--offline", "--bins"])
            .args(["-p", "monitor-server", "-p", "robot-cli"])
            .arg("--manifest-path")
            .arg(concat!(env!("CARGO_MANIFEST_DIR"), "/../Cargo.toml"))
            .arg("--target-dir")
            .arg(target_dir);
        match profile_dir.file_name().and_then(|name| name.to_str()) {
            Some("debug") => {}
            Some(profile) => {
                build.args(["--profile", profile]);
            }
            None => panic!("no profile in {}", profile_dir.display()),
        }
        let status = build.status().expect("cargo runs");
        assert!(status.success(), "building the binaries: {status}");
        profile_dir
    })
}

/// A started process, its stdout and stderr read line by line on threads of their own (so that it never blocks on
/// a full pipe) and copied to a file, and killed when dropped unless it has ended.
struct Process {
    name: String,
    /// Where its lines are copied (kept when a test fails: the directory is removed only at a test's end).
    log: PathBuf,
    child: Child,
    lines: Receiver<String>,
    /// Every line read so far, for the failure messages.
    said: String,
}

impl Process {
    /// Starts `command` as `name`, its lines copied to `log`.
    fn start(name: &str, mut command: Command, log: &Path) -> Process {
        let mut child = command
            .env("NO_COLOR", "1")
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap_or_else(|error| panic!("{name} starts: {error}"));
        let (sender, lines) = mpsc::channel();
        let stdout = child.stdout.take().expect("stdout is piped");
        let stderr = child.stderr.take().expect("stderr is piped");
        let file = Arc::new(Mutex::new(
            std::fs::File::create(log).expect("the process's log file"),
        ));
        forward(stdout, sender.clone(), Arc::clone(&file));
        forward(stderr, sender, file);
        Process {
            name: name.to_owned(),
            log: log.to_owned(),
            child,
            lines,
            said: String::new(),
        }
    }

    /// The next line, kept in `said`; `None` once the process's output has closed. Panics, naming what it waited
    /// for, when no line comes before `deadline`.
    fn next_line(&mut self, deadline: Instant, waiting_for: &str) -> Option<String> {
        match self
            .lines
            .recv_timeout(deadline.saturating_duration_since(Instant::now()))
        {
            Ok(line) => {
                self.said.push_str(&line);
                self.said.push('\n');
                Some(line)
            }
            Err(RecvTimeoutError::Timeout) => panic!(
                "{}: no {waiting_for} in {FAILSAFE:?}:\n{}",
                self.name,
                self.tail()
            ),
            Err(RecvTimeoutError::Disconnected) => None,
        }
    }

    /// Reads lines until one contains `evidence`, and gives it; panics if the process ends first.
    fn wait_for(&mut self, evidence: &str) -> String {
        let deadline = Instant::now() + FAILSAFE;
        let waiting_for = format!("`{evidence}`");
        while let Some(line) = self.next_line(deadline, &waiting_for) {
            if line.contains(evidence) {
                return line;
            }
        }
        panic!("{} ended before `{evidence}`:\n{}", self.name, self.tail())
    }

    /// Waits for the process to end (its output closes); its status.
    fn finish(&mut self) -> ExitStatus {
        let deadline = Instant::now() + FAILSAFE;
        while self.next_line(deadline, "end").is_some() {}
        self.child.wait().expect("the process is waited for")
    }

    /// Its last lines read, and where all of them are, for a failure's message.
    fn tail(&self) -> String {
        let lines: Vec<&str> = self.said.lines().collect();
        let last = lines[lines.len().saturating_sub(30)..].join("\n");
        format!(
            "{last}\n(all of {}'s lines are in {})",
            self.name,
            self.log.display()
        )
    }

    /// The lines read that contain `needle`, for a failure's message.
    fn lines_with(&self, needle: &str) -> String {
        let lines: Vec<&str> = self
            .said
            .lines()
            .filter(|line| line.contains(needle))
            .collect();
        format!(
            "{}\n(all of {}'s lines are in {})",
            lines.join("\n"),
            self.name,
            self.log.display()
        )
    }

    /// Sends `signal` (`STOP`, `CONT`) with the `kill` command.
    fn signal(&self, signal: &str) {
        let status = Command::new("kill")
            .args(["-s", signal, &self.child.id().to_string()])
            .status()
            .expect("kill runs");
        assert!(status.success(), "kill -s {signal} {}: {status}", self.name);
    }
}

impl Drop for Process {
    fn drop(&mut self) {
        // SIGKILL ends a stopped process too.
        if matches!(self.child.try_wait(), Ok(None)) {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

/// Sends every line `stream` gives to `sender` and writes it to `log`, on a thread of its own.
fn forward(
    stream: impl std::io::Read + Send + 'static,
    sender: mpsc::Sender<String>,
    log: Arc<Mutex<std::fs::File>>,
) {
    std::thread::spawn(move || {
        use std::io::{BufRead as _, Write as _};
        for line in std::io::BufReader::new(stream).lines() {
            let Ok(line) = line else { break };
            let _ = writeln!(log.lock().unwrap_or_else(PoisonError::into_inner), "{line}");
            if sender.send(line).is_err() {
                break;
            }
        }
    });
}

/// A lockstep `monitor-server` on a free loopback port with `args`, its lines copied to `dir/monitor-server.log`,
/// and its address from the banner.
fn monitor(dir: &Path, args: &[&str]) -> (Process, String) {
    let mut command = Command::new(binaries().join("monitor-server"));
    command.args(["--listen", "127.0.0.1:0"]).args(args);
    let mut server = Process::start("monitor-server", command, &dir.join("monitor-server.log"));
    let banner = server.wait_for("listening on");
    let address = banner
        .split_whitespace()
        .find(|word| word.starts_with("127.0.0.1:"))
        .unwrap_or_else(|| panic!("no address in {banner:?}"))
        .to_owned();
    (server, address)
}

/// `robot-client` running [`LEARNING`] with `seed` into `out`, then `extra`, its debug lines copied to
/// `out.log`.
fn learning(name: &str, seed: u64, out: &Path, extra: &[&str]) -> Process {
    let mut command = Command::new(binaries().join("robot-client"));
    command
        .args(LEARNING)
        .args(["--seed", &seed.to_string()])
        .arg("--out")
        .arg(out)
        .args(extra)
        .env("RUST_LOG", "warn,robot_client=debug");
    Process::start(name, command, &out.with_extension("log"))
}

/// The `summary.json` of the learning in `out`.
fn summary(out: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(out.join("summary.json"))
        .unwrap_or_else(|error| panic!("{}/summary.json: {error}", out.display()));
    serde_json::from_str(&text).expect("the summary is JSON")
}

/// The body the learning in `out` owns, as its checkpoint says.
fn robot(out: &Path) -> u64 {
    let text = std::fs::read_to_string(out.join("checkpoint.json"))
        .unwrap_or_else(|error| panic!("{}/checkpoint.json: {error}", out.display()));
    let checkpoint: serde_json::Value =
        serde_json::from_str(&text).expect("the checkpoint is JSON");
    checkpoint["state"]["robot"]
        .as_u64()
        .unwrap_or_else(|| panic!("no robot in the checkpoint: {}", checkpoint["state"]))
}

/// How many runs the same learning (with `extra`) scores uninterrupted, in-process.
fn runs_uninterrupted(seed: u64, dir: &Path, extra: &[&str]) -> u64 {
    let out = dir.join(format!("uninterrupted-{seed}"));
    let mut args = vec!["--in-process"];
    args.extend(extra);
    let mut reference = learning("the uninterrupted learning", seed, &out, &args);
    let status = reference.finish();
    assert!(status.success(), "{status}:\n{}", reference.tail());
    summary(&out)["runs_scored"].as_u64().expect("runs_scored")
}

/// A monitor frozen (SIGSTOP) mid-learning until the client has counted its link as lost and failed to reconnect,
/// then continued: the client takes its own robot back (the old connection is still open at the monitor) and the
/// learning finishes with every run scored, the one the freeze cut short run again.
#[test]
fn a_monitor_frozen_past_the_link_timeout_then_continued_lets_the_learning_finish() {
    let dir = temporary_dir("frozen-monitor");
    let (server, address) = monitor(&dir, &["--seed", "7"]);
    let out = dir.join("learning");
    let mut client = learning(
        "robot-client",
        7,
        &out,
        &[
            "--monitor",
            &address,
            "--heartbeat-ms",
            "100",
            "--link-timeout-ms",
            "500",
            "--reconnect-attempts",
            "100",
            "--reconnect-delay-ms",
            "50",
            "--reconnect-max-delay-ms",
            "200",
        ],
    );
    client.wait_for("run started");
    server.signal("STOP");
    client.wait_for("the link to the monitor dropped");
    // An attempt failed against the frozen monitor: the old connection is still open there.
    client.wait_for("reconnecting to the monitor failed");
    server.signal("CONT");
    let status = client.finish();
    assert!(status.success(), "{status}:\n{}", client.tail());
    assert!(
        client.said.contains("reconnected to the monitor"),
        "{}",
        client.tail()
    );
    let written = summary(&out);
    assert_eq!(written["finished"], true);
    assert_eq!(
        written["runs_scored"].as_u64(),
        Some(runs_uninterrupted(7, &dir, &[]))
    );
    assert!(written["runs_discarded"].as_u64() >= Some(1), "{written}");
    drop(server);
    std::fs::remove_dir_all(dir).unwrap();
}

/// Eight robots in one lockstep world, one of them stalled (SIGSTOP) until the monitor has closed its robot's
/// connection for idleness, then continued: the seven others wait at the barrier meanwhile and finish without a
/// discarded run, and the stalled one reconnects, takes its body back and finishes too.
#[test]
fn one_robot_of_eight_stalled_past_the_idle_timeout_costs_the_others_nothing_and_rejoins() {
    const ROBOTS: usize = 8;
    const STALLED: usize = 3;
    let dir = temporary_dir("stalled-robot");
    // Episodic: each robot places itself and the ball before each of its runs, so that no run waits on a search
    // for a ball that seven other robots crowd or hide (which can last minutes); the schedule changes nothing in
    // how the link and the barrier behave.
    let (mut server, address) = monitor(
        &dir,
        &[
            "--robots",
            "8",
            "--idle-timeout-s",
            "2",
            "--allow-placement",
            "--seed",
            "11",
        ],
    );
    let schedule = ["--schedule", "episodic"];
    let outs: Vec<PathBuf> = (0..ROBOTS)
        .map(|i| dir.join(format!("robot-{i}")))
        .collect();
    let mut clients: Vec<Process> = outs
        .iter()
        .enumerate()
        .map(|(i, out)| {
            learning(
                &format!("robot-client {i}"),
                100 + i as u64,
                out,
                &["--monitor", &address, schedule[0], schedule[1]],
            )
        })
        .collect();
    for client in &mut clients {
        client.wait_for("run started");
    }
    // Its body, as the monitor handed it out (the checkpoint is written before the first run).
    let body = robot(&outs[STALLED]);
    clients[STALLED].signal("STOP");
    server.wait_for(&format!("closed robot {body}: nothing arrived"));
    clients[STALLED].signal("CONT");

    let expected = runs_uninterrupted(100, &dir, &schedule);
    for (i, client) in clients.iter_mut().enumerate() {
        let status = client.finish();
        assert!(
            status.success(),
            "robot-client {i}: {status}:\n{}",
            client.tail()
        );
        let written = summary(&outs[i]);
        assert_eq!(written["finished"], true, "robot-client {i}: {written}");
        assert_eq!(
            written["runs_scored"].as_u64(),
            Some(expected),
            "robot-client {i}"
        );
        if i == STALLED {
            let rejoined = client.said.lines().any(|line| {
                line.contains("reconnected to the monitor") && line.contains("role=Robot")
            });
            assert!(
                rejoined
                    && written["runs_discarded"].as_u64() >= Some(1)
                    && robot(&outs[i]) == body,
                "the stalled robot takes its body back and runs its cut run again: {written}\n{}",
                client.tail()
            );
        } else {
            assert_eq!(
                written["runs_discarded"],
                0,
                "robot-client {i} lost a run to the stalled robot:\n{}",
                client.lines_with(" WARN ")
            );
            assert!(
                !client.said.contains("without the ground truth"),
                "robot-client {i}'s log lost its ground truth:\n{}",
                client.lines_with(" WARN ")
            );
        }
    }
    drop(server);
    std::fs::remove_dir_all(dir).unwrap();
}
