//! The workspace's manifest keeps the README's promises: `cargo build --release` at the root builds both
//! binaries (the monitor server and the robot client), and `cargo run --release` runs the robot client, because
//! cargo runs the one `default-run` among the default members. And the robot's build keeps ARCHITECTURE.md's:
//! no server, no tokio and no clap among `robot-client`'s dependencies, however indirect.

use std::collections::BTreeSet;
use std::process::Command;

/// The workspace's manifest.
const MANIFEST: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../Cargo.toml");

/// The output of `cargo ARGS` on the workspace, offline.
fn cargo(args: &[&str]) -> Vec<u8> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let output = Command::new(cargo)
        .args(args)
        .args(["--offline", "--manifest-path", MANIFEST])
        .output()
        .expect("cargo runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output.stdout
}

#[test]
fn a_plain_build_builds_both_binaries_and_a_plain_run_runs_the_robot_client() {
    let metadata: serde_json::Value =
        serde_json::from_slice(&cargo(&["metadata", "--no-deps", "--format-version", "1"]))
            .unwrap();
    let default_ids: Vec<&serde_json::Value> = metadata["workspace_default_members"]
        .as_array()
        .expect("cargo lists the default members")
        .iter()
        .collect();
    let defaults: Vec<&serde_json::Value> = metadata["packages"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|package| default_ids.contains(&&package["id"]))
        .collect();
    let has_bin = |package: &serde_json::Value, name: &str| {
        package["targets"].as_array().unwrap().iter().any(|target| {
            target["name"] == name
                && target["kind"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .any(|k| k == "bin")
        })
    };
    for binary in ["monitor-server", "robot-client"] {
        assert!(
            defaults.iter().any(|package| has_bin(package, binary)),
            "`cargo build` builds {binary}"
        );
    }
    let default_runs: Vec<&str> = defaults
        .iter()
        .filter_map(|package| package["default_run"].as_str())
        .collect();
    assert_eq!(
        default_runs,
        ["robot-client"],
        "`cargo run` runs the robot client"
    );
}

/// `cargo tree -p robot-client -e normal`: the packages the robot's build compiles, by name.
#[test]
fn the_robots_build_has_no_server_no_tokio_and_no_clap() {
    let tree = cargo(&[
        "tree",
        "-p",
        "robot-client",
        "-e",
        "normal",
        "--prefix",
        "none",
    ]);
    let names: BTreeSet<&str> = std::str::from_utf8(&tree)
        .unwrap()
        .lines()
        .filter_map(|line| line.split_whitespace().next())
        .collect();
    assert!(names.contains("protocol"), "{names:?}");
    for absent in [
        "monitor-server",
        "tokio",
        "clap",
        "anyhow",
        "tracing-subscriber",
    ] {
        assert!(
            !names.contains(absent),
            "robot-client's build needs {absent}: {names:?}"
        );
    }
}
