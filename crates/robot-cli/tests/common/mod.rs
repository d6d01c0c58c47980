//! Helpers shared by the binary's tests: fresh temporary paths, a command's stderr, a directory's files, and a small
//! learning to test, review or draw.

#![allow(dead_code)] // Each test file uses the helpers it needs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// What a finished command wrote on stderr.
pub(crate) fn stderr(output: &Output) -> String {
    String::from_utf8_lossy(&output.stderr).into_owned()
}

/// A path under the system's temporary directory that does not exist yet, unique to this test process.
pub(crate) fn fresh_path(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("robot-cli-{suite}-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// Every file under `dir` whose name `keep` accepts, with its bytes, by its path relative to `dir`.
pub(crate) fn files_where(dir: &Path, keep: impl Fn(&str) -> bool) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut pending = vec![dir.to_owned()];
    while let Some(next) = pending.pop() {
        for entry in std::fs::read_dir(&next).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else if keep(path.file_name().unwrap().to_str().unwrap()) {
                let bytes = std::fs::read(&path).unwrap();
                files.insert(path.strip_prefix(dir).unwrap().to_owned(), bytes);
            }
        }
    }
    files
}

/// The flags of a small learning: in-process, the paper's GA, one generation of two, no end-of-learning test.
pub(crate) const SMALL_LEARNING: &[&str] = &[
    "--quiet",
    "--method",
    "ga",
    "--test-starts",
    "0",
    "--in-process",
    "--generations",
    "1",
    "--population",
    "2",
];

/// A small learning ([`SMALL_LEARNING`]) into `out`, with `extra` flags; panics unless it succeeds.
pub(crate) fn small_learning(out: &Path, extra: &[&str]) -> Output {
    let output = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(SMALL_LEARNING)
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .expect("the binary runs");
    assert!(output.status.success(), "{output:?}");
    output
}
