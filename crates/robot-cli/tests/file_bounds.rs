//! Every file the user names is read with a bound: given `/dev/zero`, which never ends, each flag and argument that
//! names a file is refused with one line naming the file and the bound, and a failing exit status, instead of
//! being read until memory runs out.

use std::process::Command;

/// Runs `robot-client` with `args` and checks it fails with one line that ends saying `/dev/zero` is larger than
/// the bound for `what`.
fn check(args: &[&str], what: &str) {
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "{args:?} fails: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{args:?}: one line: {stderr}");
    assert!(lines[0].starts_with("error: "), "{args:?}: {stderr}");
    let bound = format!("/dev/zero is larger than 64 MiB, the most {what} takes");
    assert!(lines[0].ends_with(&bound), "{args:?}: {stderr}");
}

#[test]
fn an_endless_world_file_is_refused() {
    check(&["--world", "/dev/zero", "--in-process"], "a world file");
    // `experiment` reads the world before it makes its output directory, so nothing is left behind.
    let out = std::env::temp_dir().join(format!("file-bounds-{}", std::process::id()));
    check(
        &[
            "experiment",
            "--world",
            "/dev/zero",
            "--out",
            out.to_str().unwrap(),
        ],
        "a world file",
    );
    assert!(!out.exists(), "no output directory made");
}

#[test]
fn an_endless_behaviours_file_is_refused() {
    check(
        &["--behaviours", "/dev/zero", "--in-process", "--no-log"],
        "a behaviours file",
    );
}

#[test]
fn an_endless_seed_population_is_refused() {
    check(
        &[
            "--method",
            "ga",
            "--seed-population",
            "/dev/zero",
            "--in-process",
            "--no-log",
        ],
        "a controller file",
    );
}

#[test]
fn an_endless_controller_is_refused_by_test_and_show() {
    check(&["test", "/dev/zero"], "a controller file");
    check(&["show", "/dev/zero"], "a controller file");
}

/// The files of a plan directory the user names are bounded too: a `plan.json` that is `/dev/zero` (a link to it)
/// is refused by `experiment status`, naming the file and the bound.
#[test]
fn an_endless_plan_is_refused() {
    let dir = std::env::temp_dir().join(format!("file-bounds-plan-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let plan = dir.join("plan.json");
    std::os::unix::fs::symlink("/dev/zero", &plan).unwrap();
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(["experiment", "status"])
        .arg(&dir)
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    std::fs::remove_dir_all(&dir).unwrap();
    assert!(!output.status.success(), "{stderr}");
    assert_eq!(
        stderr.trim_end(),
        format!(
            "error: {} is larger than 64 MiB, the most a plan takes",
            plan.display()
        )
    );
}
