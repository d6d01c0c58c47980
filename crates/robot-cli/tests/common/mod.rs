//! Helpers shared by the binary's tests: fresh temporary paths, a command's stderr, and a directory's files.

#![allow(dead_code)] // Each test file uses the helpers it needs.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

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
