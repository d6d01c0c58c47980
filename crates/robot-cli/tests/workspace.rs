//! The workspace's manifest keeps the README's promises: `cargo build --release` at the root builds both
//! binaries (the monitor server and the robot client), and `cargo run --release` runs the robot client, because
//! cargo runs the one `default-run` among the default members.

use std::process::Command;

#[test]
fn a_plain_build_builds_both_binaries_and_a_plain_run_runs_the_robot_client() {
    let manifest = concat!(env!("CARGO_MANIFEST_DIR"), "/../../Cargo.toml");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let output = Command::new(cargo)
        .args([
            "metadata",
            "--no-deps",
            "--offline",
            "--format-version",
            "1",
        ])
        .args(["--manifest-path", manifest])
        .output()
        .expect("cargo metadata runs");
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let metadata: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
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
