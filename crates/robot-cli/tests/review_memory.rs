//! `review` streams its file: a log larger than the address space the process may map is still reviewed whole,
//! which no reader holding the file in memory can do. The log is a short real learning's, grown by the test to
//! [`GROWN_TO`] bytes with copies of its control periods (uncompressed chunks, so that the bytes come cheap), and
//! reviewed by the binary in a child process under `ulimit -v` [`LIMIT_KIB`].

mod common;

use std::borrow::Cow;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::process::Command;

use mcap::records::{MessageHeader, Record};
use mcap::{Attachment, WriteOptions};
use robot_review::Review;

use common::{SMALL_LEARNING, fresh_path, stderr};

/// The address space the reviewing process may map (KiB, as `ulimit -v` takes it): the binary needs about 40 MiB
/// to review a small log.
const LIMIT_KIB: u64 = 96 * 1024;
/// The size the log is grown to: more than the limit.
const GROWN_TO: u64 = 112 * 1024 * 1024;

/// Writes `small` (a learning's log) into `out` with every record it holds, ids and times kept, then appends
/// copies of its `/learning/control_period` messages, later and later, until the file holds [`GROWN_TO`] bytes;
/// returns how many messages it holds.
fn grow(small: &[u8], out: &Path) -> u64 {
    let options = WriteOptions::new()
        .compression(None)
        .chunk_size(Some(1024 * 1024));
    let mut writer = options
        .create(BufWriter::new(File::create(out).unwrap()))
        .unwrap();
    let mut control = None;
    let mut periods = Vec::new();
    let mut messages = 0;
    let mut end = 0;
    for record in mcap::read::ChunkFlattener::new(small).unwrap() {
        match record.unwrap() {
            Record::Schema { header, data } => {
                writer
                    .add_schema_with_id(header.id, &header.name, &header.encoding, &data)
                    .unwrap();
            }
            Record::Channel(channel) => {
                writer
                    .add_channel_with_id(
                        channel.id,
                        channel.schema_id,
                        &channel.topic,
                        &channel.message_encoding,
                        &channel.metadata,
                    )
                    .unwrap();
                if channel.topic == "/learning/control_period" {
                    control = Some(channel.id);
                }
            }
            Record::Message { header, data } => {
                writer.write_to_known_channel(&header, &data).unwrap();
                messages += 1;
                end = end.max(header.log_time);
                if Some(header.channel_id) == control {
                    periods.push((header, data.into_owned()));
                }
            }
            Record::Metadata(metadata) => writer.write_metadata(&metadata).unwrap(),
            Record::Attachment { header, data, .. } => writer
                .attach(&Attachment {
                    log_time: header.log_time,
                    create_time: header.create_time,
                    name: header.name,
                    media_type: header.media_type,
                    data: Cow::Borrowed(&data),
                })
                .unwrap(),
            _ => {}
        }
    }
    assert!(!periods.is_empty(), "the small log has control periods");
    let span = end - periods[0].0.log_time + 1;
    let bytes_per_round: u64 = periods.iter().map(|(_, data)| data.len() as u64 + 40).sum();
    let rounds = GROWN_TO.div_ceil(bytes_per_round);
    for round in 1..=rounds {
        for (header, data) in &periods {
            let header = MessageHeader {
                log_time: header.log_time + round * span,
                publish_time: header.publish_time + round * span,
                ..*header
            };
            writer.write_to_known_channel(&header, data).unwrap();
            messages += 1;
        }
    }
    writer.finish().unwrap();
    messages
}

/// A log larger than the address space the reviewing process may map is reviewed whole: runs, messages, no
/// stop.
#[test]
fn a_log_larger_than_the_memory_allowed_is_reviewed_whole() {
    let dir = fresh_path("review-memory", "grown");
    let run = dir.join("run");
    let learned = Command::new(env!("CARGO_BIN_EXE_robot-client"))
        .arg("learn")
        .args(SMALL_LEARNING)
        .args(["--seed", "5", "--max-run-time", "2"])
        .args(["--log-detail", "full", "--out"])
        .arg(&run)
        .output()
        .unwrap();
    assert!(learned.status.success(), "{}", stderr(&learned));
    let small = std::fs::read(run.join("log.mcap")).unwrap();
    let grown = dir.join("grown.mcap");
    let messages = grow(&small, &grown);
    let len = std::fs::metadata(&grown).unwrap().len();
    assert!(len > LIMIT_KIB * 1024, "{len} bytes: more than the limit");

    let output = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {LIMIT_KIB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_robot-client"))
        .arg("review")
        .arg(&grown)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{} ({})",
        stderr(&output),
        output.status
    );
    let printed = String::from_utf8_lossy(&output.stdout);
    let sound = Review::from_bytes(Path::new("small.mcap"), &small).unwrap();
    assert!(
        printed.contains(&format!(
            "runs          {} scored, {messages} messages",
            sound.runs.len()
        )) && !printed.contains("read sequentially"),
        "{printed}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
