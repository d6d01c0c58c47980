//! A user's mistake on the server's command line is one clear line on stderr and a failing exit status, never a
//! stack backtrace, even with `RUST_BACKTRACE=1` set. And what it generates from its flags: completions and its man
//! page.

use std::process::Command;

#[test]
fn a_missing_world_file_is_one_line_naming_it() {
    let output = Command::new(env!("CARGO_BIN_EXE_monitor-server"))
        .args([
            "--world-config",
            "/nonexistent/world.json",
            "--print-world-config",
        ])
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success());
    assert!(!stderr.contains("backtrace"), "no backtrace: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "one line: {stderr}");
    assert!(lines[0].starts_with("error: "), "{stderr}");
    assert!(
        lines[0].contains("/nonexistent/world.json"),
        "names the file: {stderr}"
    );
}

#[test]
fn the_printed_world_reads_back_as_the_world_it_describes() {
    let output = Command::new(env!("CARGO_BIN_EXE_monitor-server"))
        .args(["--slip-probability", "0.3", "--print-world-config"])
        .output()
        .expect("the binary runs");
    assert!(output.status.success());
    let world: sim::WorldConfig = serde_json::from_slice(&output.stdout).unwrap();
    world.validate().unwrap();
    assert_eq!(world.motion.slip.probability, 0.3);
}

#[test]
fn a_speed_without_the_real_time_clock_is_refused() {
    let output = Command::new(env!("CARGO_BIN_EXE_monitor-server"))
        .args(["--speed", "2", "--print-world-config"])
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "refused");
    assert!(
        stderr.starts_with("error: --speed goes with --clock real-time"),
        "{stderr}"
    );
}

/// Every file the server is given is read with a bound: `/dev/zero`, which never ends, is refused with one line
/// naming the file and the bound instead of being read until memory runs out.
#[test]
fn an_endless_file_is_refused_with_the_bound() {
    for (flag, what) in [
        ("--world-config", "a world file"),
        ("--motion-model", "a motion model"),
        ("--motion-samples", "a motion samples file"),
    ] {
        let output = Command::new(env!("CARGO_BIN_EXE_monitor-server"))
            .args([flag, "/dev/zero", "--print-world-config"])
            .env("RUST_BACKTRACE", "1")
            .output()
            .expect("the binary runs");
        let stderr = String::from_utf8_lossy(&output.stderr);
        assert!(!output.status.success(), "{flag} fails: {stderr}");
        assert_eq!(
            stderr.trim_end(),
            format!("error: /dev/zero is larger than 64 MiB, the most {what} takes"),
            "{flag}"
        );
    }
}

/// `--generate` prints a completion script bash parses, and a man page naming the flags.
#[test]
fn completions_and_the_man_page_are_generated_from_the_flags() {
    let generate = |kind: &str| {
        let output = Command::new(env!("CARGO_BIN_EXE_monitor-server"))
            .args(["--generate", kind])
            .output()
            .expect("the binary runs");
        assert!(output.status.success(), "{kind}");
        String::from_utf8(output.stdout).unwrap()
    };
    let script = generate("bash");
    assert!(
        script.contains("--world-config") && script.contains("--clock"),
        "{script}"
    );
    let path = std::env::temp_dir().join(format!("monitor-server-{}.bash", std::process::id()));
    std::fs::write(&path, &script).unwrap();
    let parsed = Command::new("bash").arg("-n").arg(&path).status().unwrap();
    std::fs::remove_file(&path).unwrap();
    assert!(parsed.success(), "bash parses the script");
    let man = generate("man");
    assert!(man.contains(".TH monitor-server 1"), "{man}");
    assert!(
        man.contains("world\\-config"),
        "names --world-config: {man}"
    );
}
