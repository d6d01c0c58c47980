//! Finds the commit the binary is built from, for the MCAP log's provenance and `--version`: `git describe
//! --always --abbrev=40` (the full hash), with `-dirty` when a tracked file differs from HEAD, passed as
//! `ROBOT_CLIENT_COMMIT`; `unknown` without git or outside a checkout. It reruns when HEAD moves (a checkout or a
//! commit), when the branch it names moves, and when the index changes (staging or committing).
//!
//! Git runs with `--no-optional-locks`, and the dirty check is `status`, not `describe --dirty`: `describe
//! --dirty` refreshes and rewrites the index it is watched by, so the build after a fresh clone's first one ran
//! this script again and relinked the binary.

use std::process::Command;

/// The trimmed output of `git ARGS` in the crate's directory, `None` when git is missing, fails or prints
/// nothing. Git writes nothing: no index refresh.
fn git(args: &[&str]) -> Option<String> {
    let output = Command::new("git")
        .arg("--no-optional-locks")
        .args(args)
        .output()
        .ok()?;
    if !output.status.success() {
        return None;
    }
    let text = String::from_utf8(output.stdout).ok()?;
    let text = text.trim();
    (!text.is_empty()).then(|| text.to_owned())
}

fn main() {
    let commit = match git(&["describe", "--always", "--abbrev=40"]) {
        Some(commit) if git(&["status", "--porcelain", "--untracked-files=no"]).is_some() => {
            format!("{commit}-dirty")
        }
        Some(commit) => commit,
        None => "unknown".to_owned(),
    };
    println!("cargo:rustc-env=ROBOT_CLIENT_COMMIT={commit}");
    // `--git-path` resolves the files inside a worktree's or the common git directory alike.
    let mut watched = vec![
        "HEAD".to_owned(),
        "index".to_owned(),
        "packed-refs".to_owned(),
    ];
    if let Some(branch) = git(&["symbolic-ref", "-q", "HEAD"]) {
        watched.push(branch);
    }
    for file in watched {
        if let Some(path) = git(&["rev-parse", "--git-path", &file]) {
            let path = std::path::Path::new(&path);
            // A relative path is relative to where git ran: the crate's directory.
            if path.exists() {
                println!("cargo:rerun-if-changed={}", path.display());
            }
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
