//! Damaged logs never crash `review`: thousands of damaged copies of a real learning's MCAP log (bit flips, byte
//! overwrites, truncations, records spliced over others, duplicated and removed ranges) each give a clean error
//! naming the file, or a read that says where it stopped, never a panic or an abort.
//!
//! An allocation failure aborts the whole process, so the copies are read in a child process (this test binary
//! again, running the ignored [`damaged_copies_worker`]) under an address-space limit: a damaged length can
//! neither kill the test run nor take the machine's memory. The parent restarts the child after the copy that
//! aborted it, so it reports every copy that crashes, not only the first.

use std::collections::BTreeMap;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::process::Command;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use robot_client::{
    LOG_FILE, LearnOptions, LearningConfig, NoopObserver, Schedule, WorldLink, learn_logged,
};
use robot_log::McapLog;
use robot_review::{Readable, Review};
use sim::WorldConfig;

use crate::util::temporary_dir;

/// How many damaged copies are read.
const COPIES: usize = 2000;
/// The address space the child may map (KiB, as `ulimit -v` takes it): far above what reading a log needs, far
/// below the machine's memory.
const CHILD_ADDRESS_SPACE_KIB: u64 = 2 * 1024 * 1024;
/// The environment variables that hand the sound log to the child and say which copies it reads.
const LOG_VAR: &str = "E2E_DAMAGED_LOG";
const FROM_VAR: &str = "E2E_DAMAGED_FROM";
const TO_VAR: &str = "E2E_DAMAGED_TO";
/// The prefix of the child's progress lines on its stdout.
const TAG: &str = "damaged-copy";

/// The log of a real learning, small for speed: population 2, one generation of each behaviour, runs of at most
/// 3 s, in-process world, written through the binary's entry point.
fn sound_log() -> Vec<u8> {
    let out = temporary_dir("damaged-files-learning");
    let options = LearnOptions {
        config: LearningConfig {
            seed: 5,
            ga: ga::GaConfig {
                population_size: 2,
                ..ga::GaConfig::default()
            },
            generations: 1,
            schedule: Schedule::Alternating,
            max_run_time_s: 3.0,
            ..LearningConfig::default()
        },
        link: WorldLink::InProcess {
            world: WorldConfig::default(),
            seed: 5,
        },
        out: Some(out.clone()),
        resume: None,
        force: false,
        stop_after_runs: None,
        stop: robot_client::learning::StopFlag::default(),
        controls: None,
    };
    let outcome = learn_logged(options, NoopObserver, &McapLog).expect("the learning runs");
    assert!(outcome.summary.finished);
    let bytes = std::fs::read(out.join(LOG_FILE)).expect("the log is written");
    let _ = std::fs::remove_dir_all(&out);
    bytes
}

/// The offsets where the top-level records of a sound log start (opcode u8, length u64 LE, body), footer last.
fn record_starts(log: &[u8]) -> Vec<(usize, usize)> {
    let mut records = Vec::new();
    let mut at = 8;
    while at + 9 <= log.len() - 8 {
        let len = u64::from_le_bytes(log[at + 1..at + 9].try_into().unwrap());
        let len = usize::try_from(len).expect("a sound log's lengths fit");
        records.push((at, 9 + len));
        at += 9 + len;
    }
    assert_eq!(
        at,
        log.len() - 8,
        "the sound log's records end at its end magic"
    );
    records
}

/// A copy that failed, by its index, and how.
type Failure = (usize, String);

/// One way of damaging a copy.
#[derive(Debug, Clone)]
enum Damage {
    /// These bits flipped (offset, bit).
    Flips(Vec<(usize, u8)>),
    /// These bytes written over the copy at an offset.
    Overwrite { at: usize, bytes: Vec<u8> },
    /// The copy cut after this many bytes.
    Truncate(usize),
    /// A range copied over another place (a record pasted over another, or any range).
    Splice { from: usize, len: usize, to: usize },
    /// A range copied and inserted elsewhere.
    Duplicate { from: usize, len: usize, to: usize },
    /// A range removed.
    Remove { at: usize, len: usize },
}

impl Damage {
    fn apply(&self, log: &[u8]) -> Vec<u8> {
        let mut copy = log.to_vec();
        match self {
            Damage::Flips(flips) => {
                for &(at, bit) in flips {
                    copy[at] ^= 1 << bit;
                }
            }
            Damage::Overwrite { at, bytes } => {
                let end = (*at + bytes.len()).min(copy.len());
                copy[*at..end].copy_from_slice(&bytes[..end - at]);
            }
            Damage::Truncate(len) => copy.truncate(*len),
            Damage::Splice { from, len, to } => {
                let len = (*len).min(copy.len() - to).min(copy.len() - from);
                copy.copy_within(*from..from + len, *to);
            }
            Damage::Duplicate { from, len, to } => {
                let len = (*len).min(log.len() - from);
                let range = log[*from..from + len].to_vec();
                copy.splice(*to..*to, range);
            }
            Damage::Remove { at, len } => {
                let end = (at + len).min(copy.len());
                copy.drain(*at..end);
            }
        }
        copy
    }
}

/// The damaged copies' recipes, always the same ones: half the offsets fall anywhere, half in the first bytes of
/// a record (its opcode, its length, a chunk's header), where a lie costs the most.
fn damages(log: &[u8]) -> Vec<Damage> {
    let records = record_starts(log);
    let mut rng = ChaCha8Rng::seed_from_u64(15);
    let offset = |rng: &mut ChaCha8Rng| -> usize {
        if rng.random_bool(0.5) {
            rng.random_range(0..log.len())
        } else {
            let (start, len) = records[rng.random_range(0..records.len())];
            (start + rng.random_range(0..len.min(64))).min(log.len() - 1)
        }
    };
    let length = |rng: &mut ChaCha8Rng| -> usize {
        if rng.random_bool(0.5) {
            rng.random_range(1..64)
        } else {
            rng.random_range(1..8192)
        }
    };
    let mut damages = Vec::with_capacity(COPIES);
    // Truncations at evenly spread offsets, then the rest at random.
    let cuts = 200;
    for i in 0..cuts {
        damages.push(Damage::Truncate(8 + (log.len() - 8) * i / cuts));
    }
    while damages.len() < COPIES {
        let damage = match rng.random_range(0..10) {
            0..=3 => {
                let flips = rng.random_range(1..=4);
                Damage::Flips(
                    (0..flips)
                        .map(|_| (offset(&mut rng), rng.random_range(0..8)))
                        .collect(),
                )
            }
            4 | 5 => {
                let at = offset(&mut rng);
                let len = rng.random_range(1..=16);
                let fill = rng.random_range(0..3);
                let bytes = (0..len)
                    .map(|_| match fill {
                        0 => 0x00,
                        1 => 0xff,
                        _ => rng.random(),
                    })
                    .collect();
                Damage::Overwrite { at, bytes }
            }
            6 => Damage::Truncate(offset(&mut rng)),
            7 => {
                // Mostly a whole record pasted at another record's start.
                let (from, len) = records[rng.random_range(0..records.len())];
                let (to, _) = records[rng.random_range(0..records.len())];
                if rng.random_bool(0.7) {
                    Damage::Splice { from, len, to }
                } else {
                    Damage::Splice {
                        from: offset(&mut rng),
                        len: length(&mut rng),
                        to: offset(&mut rng),
                    }
                }
            }
            8 => {
                let (from, len) = records[rng.random_range(0..records.len())];
                if rng.random_bool(0.5) {
                    let (to, _) = records[rng.random_range(0..records.len())];
                    Damage::Duplicate { from, len, to }
                } else {
                    Damage::Duplicate {
                        from: offset(&mut rng),
                        len: length(&mut rng),
                        to: offset(&mut rng),
                    }
                }
            }
            _ => {
                if rng.random_bool(0.5) {
                    let (at, len) = records[rng.random_range(0..records.len())];
                    Damage::Remove { at, len }
                } else {
                    Damage::Remove {
                        at: offset(&mut rng),
                        len: length(&mut rng),
                    }
                }
            }
        };
        damages.push(damage);
    }
    damages
}

/// How the review of one damaged copy went: `Ok` with its kind (`error`, `partial` or `whole`), or `Err` with
/// what is wrong: a panic, an error that does not name the file, or a read that claims the whole file but differs
/// from the sound log's.
fn check_copy(sound: &Review, name: &Path, copy: &[u8]) -> Result<&'static str, String> {
    let outcome = match catch_unwind(AssertUnwindSafe(|| Review::from_bytes(name, copy))) {
        Ok(outcome) => outcome,
        Err(panic) => {
            let message = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| (*s).to_owned()))
                .unwrap_or_default();
            return Err(format!("panicked: {message}"));
        }
    };
    match outcome {
        Err(error) => {
            let text = error.to_string();
            if text.contains(&*name.to_string_lossy()) {
                Ok("error")
            } else {
                Err(format!("an error that does not name the file: {text}"))
            }
        }
        Ok(review) => match &review.readable {
            Readable::Sequential { stopped } if stopped.is_empty() => {
                Err("a partial read that does not say why it stopped".to_owned())
            }
            Readable::Sequential { .. } => Ok("partial"),
            Readable::Whole
                if review.metadata != sound.metadata
                    || review.generations != sound.generations
                    || review.runs != sound.runs
                    || review.paths != sound.paths
                    || review.messages != sound.messages =>
            {
                Err("read as whole, but not what the sound log holds".to_owned())
            }
            Readable::Whole => Ok("whole"),
        },
    }
}

/// Reads the damaged copies `range`, printing a progress line before each and a line for each that fails; returns
/// the failures.
fn read_copies(log: &[u8], range: std::ops::Range<usize>) -> Vec<Failure> {
    let name = Path::new("damaged-copy.mcap");
    let sound = Review::from_bytes(name, log).expect("the sound log reads");
    assert_eq!(sound.readable, Readable::Whole);
    let mut failures = Vec::new();
    let damages = damages(log);
    for (index, damage) in damages.iter().enumerate().take(range.end).skip(range.start) {
        let copy = damage.apply(log);
        if copy == log {
            continue;
        }
        println!("{TAG} begin {index}");
        match check_copy(&sound, name, &copy) {
            Ok(kind) => println!("{TAG} read {kind}"),
            Err(failure) => {
                println!("{TAG} failed {index}: {failure} ({damage:?})");
                failures.push((index, failure));
            }
        }
    }
    println!("{TAG} done");
    failures
}

/// The child's side: reads the copies of the log the parent handed over (or, run alone, of a fresh one) and fails
/// on the first panic or wrong read. Run alone, an abort takes the whole test process with it.
#[test]
#[ignore = "run in a child process by the_review_survives_thousands_of_damaged_copies"]
fn damaged_copies_worker() {
    let log = match std::env::var_os(LOG_VAR) {
        Some(path) => std::fs::read(path).expect("the parent's log"),
        None => sound_log(),
    };
    let index = |var: &str, default: usize| {
        std::env::var(var).map_or(default, |index| index.parse().expect("a copy index"))
    };
    let failures = read_copies(&log, index(FROM_VAR, 0)..index(TO_VAR, COPIES));
    assert!(failures.is_empty(), "{} copies failed", failures.len());
}

/// What the children reported: the failed copies, the copies that killed a child, how many copies read as what.
#[derive(Debug, Default)]
struct Tally {
    failures: Vec<Failure>,
    aborts: Vec<Failure>,
    kinds: BTreeMap<String, usize>,
}

impl Tally {
    fn merge(&mut self, other: Tally) {
        self.failures.extend(other.failures);
        self.aborts.extend(other.aborts);
        for (kind, count) in other.kinds {
            *self.kinds.entry(kind).or_default() += count;
        }
    }
}

/// One child run over the copies `range`, its report added to `tally`. Returns `None` when the child read them
/// all, or the copy it died on (recorded in `tally.aborts` with its last words).
fn run_child(log: &Path, range: std::ops::Range<usize>, tally: &mut Tally) -> Option<usize> {
    let test_binary = std::env::current_exe().expect("the test binary");
    let output = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "ulimit -v {CHILD_ADDRESS_SPACE_KIB} && exec \"$0\" \"$@\""
        ))
        .arg(&test_binary)
        .args([
            "damaged_files::damaged_copies_worker",
            "--exact",
            "--ignored",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(LOG_VAR, log)
        .env(FROM_VAR, range.start.to_string())
        .env(TO_VAR, range.end.to_string())
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("the child runs");
    let stdout = String::from_utf8_lossy(&output.stdout);
    let mut last_begun = None;
    for line in stdout.lines() {
        // The harness may print the test's name on the same line as the first progress line.
        let Some(rest) = line.find(TAG).map(|at| &line[at + TAG.len()..]) else {
            continue;
        };
        if let Some(index) = rest.strip_prefix(" begin ") {
            last_begun = Some(index.parse::<usize>().expect("an index"));
        } else if let Some(kind) = rest.strip_prefix(" read ") {
            *tally.kinds.entry(kind.to_owned()).or_default() += 1;
        } else if let Some(failure) = rest.strip_prefix(" failed ") {
            let (index, what) = failure.split_once(": ").expect("index: failure");
            tally
                .failures
                .push((index.parse().expect("an index"), what.to_owned()));
        } else if rest == " done" {
            return None;
        }
    }
    let stderr = String::from_utf8_lossy(&output.stderr);
    let last_words = stderr
        .lines()
        .rev()
        .find(|line| !line.trim().is_empty() && !line.starts_with("note:"))
        .unwrap_or("");
    let index = last_begun.unwrap_or_else(|| {
        panic!(
            "the child died before its first copy ({}): {stderr}",
            output.status
        )
    });
    tally
        .aborts
        .push((index, format!("{} ({last_words})", output.status)));
    Some(index)
}

/// Thousands of damaged copies of a real log, read as `review` reads them: each gives a clean error naming the
/// file or a read that says where it stopped; none panics, aborts or claims to be whole when it is not.
#[test]
fn the_review_survives_thousands_of_damaged_copies() {
    let log = sound_log();
    let dir = temporary_dir("damaged-files");
    let path: PathBuf = dir.join("sound.mcap");
    std::fs::write(&path, &log).expect("the log is saved for the child");
    // One child per core, each over its share of the copies, restarted after a copy that kills it.
    let children = std::thread::available_parallelism().map_or(1, |n| n.get().clamp(1, 4));
    let mut tally = Tally::default();
    std::thread::scope(|scope| {
        let runs: Vec<_> = (0..children)
            .map(|child| {
                let share = COPIES * child / children..COPIES * (child + 1) / children;
                let path = &path;
                scope.spawn(move || {
                    let mut tally = Tally::default();
                    let mut from = share.start;
                    while let Some(died) = run_child(path, from..share.end, &mut tally) {
                        from = died + 1;
                    }
                    tally
                })
            })
            .collect();
        for run in runs {
            tally.merge(run.join().expect("a child's runner"));
        }
    });
    let _ = std::fs::remove_dir_all(&dir);
    eprintln!("{COPIES} damaged copies read: {:?}", tally.kinds);
    let mut report = String::new();
    for (index, how) in &tally.aborts {
        report.push_str(&format!("\n  copy {index}: the process died: {how}"));
    }
    for (index, what) in tally.failures.iter().take(40) {
        report.push_str(&format!("\n  copy {index}: {what}"));
    }
    let panics = tally
        .failures
        .iter()
        .filter(|(_, what)| what.starts_with("panicked"))
        .count();
    assert!(
        tally.aborts.is_empty() && tally.failures.is_empty(),
        "of {COPIES} damaged copies of a {}-byte log, {} killed the process, {panics} panicked and {} were read \
         wrong:{report}",
        log.len(),
        tally.aborts.len(),
        tally.failures.len() - panics
    );
    // The copies reach both of the review's outcomes for damage, not only one.
    let kind = |kind: &str| tally.kinds.get(kind).copied().unwrap_or(0);
    assert!(
        kind("error") > 0 && kind("partial") > COPIES / 10,
        "{:?}",
        tally.kinds
    );
}
