//! `monitor-server` stops cleanly on SIGINT (Ctrl-C) and on SIGTERM (what `kill`, systemd and Slurm send): it says
//! it stopped and exits with success.

use std::io::{BufRead, BufReader, Read};
use std::process::{Command, Stdio};

use nix::sys::signal::{Signal, kill};
use nix::unistd::Pid;

#[test]
fn sigint_and_sigterm_stop_the_server_cleanly() {
    for signal in [Signal::SIGINT, Signal::SIGTERM] {
        let mut server = Command::new(env!("CARGO_BIN_EXE_monitor-server"))
            .args(["--listen", "127.0.0.1:0"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("the server starts");
        let mut stdout = BufReader::new(server.stdout.take().unwrap());
        let mut banner = String::new();
        stdout.read_line(&mut banner).unwrap();
        assert!(banner.contains("listening on"), "{banner}");
        let pid = Pid::from_raw(i32::try_from(server.id()).unwrap());
        kill(pid, signal).unwrap();
        let status = server.wait().unwrap();
        let mut rest = String::new();
        stdout.read_to_string(&mut rest).unwrap();
        assert!(status.success(), "{signal}: {status}");
        assert!(rest.contains("monitor-server stopped"), "{signal}: {rest}");
    }
}
