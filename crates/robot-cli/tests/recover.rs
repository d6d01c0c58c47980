//! `review FILE --recover OUT` on the log of a learning killed with SIGKILL mid-run: the copy is whole and
//! indexed (the `mcap` crate reads it through its summary and chunk indexes), holds what the cut log held, and an
//! existing OUT, or the input itself, is refused and left as it was.

mod common;

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::Duration;

use robot_review::{Readable, Review};

use common::{fresh_path, stderr};

/// How many bytes the killed learning's log has grown to when it is killed: a few generations' runs.
const GROWN_TO: u64 = 256 * 1024;
/// How many times the log's size is looked at, 20 ms apart, before the test gives up.
const ATTEMPTS: usize = 3000;

/// `robot-client review FILE --recover OUT`.
fn recover(file: &Path, out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .arg("review")
        .arg(file)
        .arg("--recover")
        .arg(out)
        .output()
        .expect("the binary runs")
}

/// Checks that recovering `file` into `out` fails saying `says`, and changes neither file (an absent `out` stays
/// absent).
fn check_refused(file: &Path, out: &Path, says: &str) {
    let before = (std::fs::read(file).ok(), std::fs::read(out).ok());
    let output = recover(file, out);
    assert!(!output.status.success(), "{says}: refused");
    assert!(stderr(&output).contains(says), "{}", stderr(&output));
    assert_eq!(
        (std::fs::read(file).ok(), std::fs::read(out).ok()),
        before,
        "{says}: nothing changed"
    );
}

/// Starts a learning far too long to finish into `out`, waits until its log has grown past [`GROWN_TO`] bytes
/// and kills it with SIGKILL; returns its log.
fn killed_learning(out: &Path) -> std::path::PathBuf {
    let mut child = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .args(["--seed", "7", "--population", "4", "--generations", "50"])
        .args(["--quiet", "--method", "ga", "--test-starts", "0", "--out"])
        .arg(out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("the learning starts");
    let log = out.join("log.mcap");
    let grown = (0..ATTEMPTS).any(|_| {
        if std::fs::metadata(&log).is_ok_and(|m| m.len() > GROWN_TO) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
        false
    });
    assert!(
        child.try_wait().unwrap().is_none(),
        "the learning is still running"
    );
    // `Child::kill` is SIGKILL on Unix: the learning gets no chance to close its log.
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(grown, "the log grew past {GROWN_TO} bytes");
    log
}

/// A learning killed with SIGKILL mid-run: its log, cut, recovers into a copy that our review reads whole and the
/// `mcap` crate reads through its indexes, with all the cut log held; nothing existing is overwritten.
#[test]
fn a_killed_learnings_log_recovers_into_a_whole_indexed_copy_and_nothing_is_overwritten() {
    let dir = fresh_path("recover", "killed");
    let log = killed_learning(&dir.join("run"));
    let cut = Review::read(&log).expect("the cut log reads");
    assert!(
        matches!(cut.readable, Readable::Sequential { .. }),
        "a killed learning's log has no summary: {:?}",
        cut.readable
    );
    assert!(!cut.generations.is_empty() && !cut.attachments.is_empty());

    let copy = dir.join("recovered.mcap");
    let output = recover(&log, &copy);
    assert!(output.status.success(), "{}", stderr(&output));
    let printed = String::from_utf8_lossy(&output.stdout);
    assert!(
        printed.contains(&format!("messages      {}", cut.messages))
            && printed.contains(&format!("attachments   {}", cut.attachments.len()))
            && printed.contains("channels      10 (8 schemas)")
            && printed.contains("reading stopped: "),
        "{printed}"
    );

    // Our review reads the copy whole, with everything the cut log held.
    let recovered = Review::read(&copy).expect("the copy reads");
    assert_eq!(recovered.readable, Readable::Whole);
    assert_eq!(recovered.metadata, cut.metadata);
    assert_eq!(recovered.generations, cut.generations);
    assert_eq!(recovered.runs, cut.runs);
    assert_eq!(recovered.attachments, cut.attachments);
    assert_eq!(recovered.paths, cut.paths);
    assert_eq!(recovered.messages, cut.messages);

    // The `mcap` crate reads it through its summary: statistics, every channel, and the messages of every chunk
    // its chunk indexes point at.
    let bytes = std::fs::read(&copy).unwrap();
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("the copy has a summary");
    let stats = summary.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count, cut.messages);
    assert_eq!(summary.channels.len(), 10);
    assert_eq!(stats.attachment_count as usize, cut.attachments.len());
    assert_eq!(summary.attachment_indexes.len(), cut.attachments.len());
    assert!(!summary.metadata_indexes.is_empty());
    // Each chunk's message indexes list its messages (a chunk of schemas and channels alone has none).
    let mut indexed = 0;
    for chunk in &summary.chunk_indexes {
        let mut messages = 0;
        for message in summary.stream_chunk(&bytes, chunk).unwrap() {
            message.unwrap();
            messages += 1;
        }
        if messages > 0 {
            let entries: usize = summary
                .read_message_indexes(&bytes, chunk)
                .unwrap()
                .values()
                .map(Vec::len)
                .sum();
            assert_eq!(entries, messages);
        }
        indexed += messages as u64;
    }
    assert_eq!(indexed, cut.messages);

    // An existing OUT is refused and left as it was; so is the input itself.
    check_refused(&log, &copy, "exists already");
    check_refused(&log, &log, "is the log being recovered");

    // A whole log recovers into a copy of the same, and says nothing was lost.
    let second = dir.join("second.mcap");
    let output = recover(&copy, &second);
    assert!(output.status.success(), "{}", stderr(&output));
    assert!(String::from_utf8_lossy(&output.stdout).contains("the whole file was read"));
    let second = Review::read(&second).unwrap();
    assert_eq!(second.readable, Readable::Whole);
    assert_eq!(second.runs, cut.runs);

    // A file that is not MCAP is an error naming it, and leaves no OUT behind.
    let notes = dir.join("notes.txt");
    std::fs::write(&notes, "not an MCAP file").unwrap();
    check_refused(&notes, &dir.join("none.mcap"), "is not an MCAP file");
    std::fs::remove_dir_all(&dir).unwrap();
}
