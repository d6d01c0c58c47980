//! End-to-end checks of the review: a short learning over the in-process link writes its log with `robot-log`,
//! the review reads it back (whole, cut short, damaged), draws its figures and prints it.

use std::io::Cursor;
use std::path::Path;

use crate::error::ReviewError;
use crate::review::{Readable, Review};
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{LearningObserver, Schedule};
use robot_log::LogDetail;
use robot_log::schema::topics;
use robot_log::testing::{facts, learning, learning_at, messages_of, short_config};
use robot_log::write::McapLogger;

#[test]
fn the_review_reads_back_the_learnings_statistics() {
    let (bytes, generations) = learning();
    let review = Review::from_bytes(Path::new("learning.mcap"), bytes).unwrap();
    assert_eq!(review.readable, Readable::Whole);
    let read: Vec<_> = review
        .generations
        .iter()
        .map(|g| {
            (
                g.behaviour.clone(),
                g.generation,
                g.mean,
                g.std_dev,
                g.min,
                g.max,
                g.best_index,
                g.best_chromosome.clone(),
            )
        })
        .collect();
    let learned: Vec<_> = generations
        .iter()
        .map(|(b, s)| {
            (
                b.name().to_owned(),
                s.generation,
                s.mean,
                s.std_dev,
                s.min,
                s.max,
                s.best_index,
                s.best_chromosome.genes().to_vec(),
            )
        })
        .collect();
    assert_eq!(read, learned);
    assert_eq!(review.runs.len(), 12);
    assert_eq!(review.config.as_ref(), Some(&short_config()));
    assert_eq!(review.metadata["seed"], "11");
    let table = review.to_string();
    assert!(
        table.contains("ball_chasing") && table.contains("position_reaching"),
        "{table}"
    );
    // Each run's path is the truth of its control periods.
    let run = review.default_run(LearnedBehaviour::BallChasing).unwrap();
    let trajectory = review.trajectory(run);
    assert!(trajectory.truth && trajectory.robot.len() > 1 && !trajectory.ball.is_empty());
}

#[test]
fn the_levels_of_detail_keep_every_run_and_generation_and_thin_only_the_periods() {
    let (full, full_generations) = learning();
    let full_messages = messages_of(full);
    let per_period = [
        topics::TF,
        topics::MONITOR_ROBOT,
        topics::MONITOR_BALL,
        topics::CONTROL_PERIOD,
    ];
    let kept = |messages: &[(String, u64, Vec<u8>)]| -> Vec<(String, u64, Vec<u8>)> {
        messages
            .iter()
            .filter(|(topic, _, _)| !per_period.contains(&topic.as_str()))
            .cloned()
            .collect()
    };
    let count = |messages: &[(String, u64, Vec<u8>)], on: &str| {
        messages.iter().filter(|(topic, _, _)| topic == on).count()
    };
    for detail in [LogDetail::Summary, LogDetail::Runs] {
        let (bytes, generations) = learning_at(detail);
        // The log is an observer: the learning is the same at every level.
        assert_eq!(&generations, full_generations, "{detail:?}");
        let messages = messages_of(&bytes);
        // The scene, the runs, the generations and the log lines are those of the full log, byte for byte.
        assert_eq!(kept(&messages), kept(&full_messages), "{detail:?}");
        assert!(
            bytes.len() < full.len(),
            "{detail:?}: {} bytes",
            bytes.len()
        );
        let review = Review::from_bytes(Path::new("learning.mcap"), &bytes).unwrap();
        assert_eq!(review.metadata["log_detail"], detail.name());
        assert_eq!(review.runs.len(), 12);
        match detail {
            LogDetail::Summary => {
                for topic in per_period {
                    assert_eq!(count(&messages, topic), 0, "{topic}");
                }
            }
            _ => {
                // Every period of a learned behaviour, with its frames, as in full.
                let learned = |messages: &[(String, u64, Vec<u8>)]| -> Vec<(String, u64, Vec<u8>)> {
                    let times: std::collections::BTreeSet<u64> = messages
                        .iter()
                        .filter(|(topic, _, data)| {
                            topic == topics::CONTROL_PERIOD && {
                                let value: serde_json::Value =
                                    serde_json::from_slice(data).unwrap();
                                ["ball_chasing", "position_reaching"]
                                    .contains(&value["behaviour"].as_str().unwrap())
                            }
                        })
                        .map(|(_, time, _)| *time)
                        .collect();
                    messages
                        .iter()
                        .filter(|(topic, time, _)| {
                            per_period.contains(&topic.as_str()) && times.contains(time)
                        })
                        .cloned()
                        .collect()
                };
                let in_runs = learned(&messages);
                assert!(!in_runs.is_empty());
                // The monitor's reports only of the periods in which the robot asked the monitor.
                let asked: std::collections::BTreeSet<u64> = full_messages
                    .iter()
                    .filter(|(topic, _, data)| {
                        topic == topics::CONTROL_PERIOD
                            && serde_json::from_slice::<serde_json::Value>(data).unwrap()
                                ["monitor_pose"]
                                .is_object()
                    })
                    .map(|(_, time, _)| *time)
                    .collect();
                let expected: Vec<_> = learned(&full_messages)
                    .into_iter()
                    .filter(|(topic, time, _)| {
                        ![topics::MONITOR_ROBOT, topics::MONITOR_BALL].contains(&topic.as_str())
                            || asked.contains(time)
                    })
                    .collect();
                assert_eq!(in_runs, expected);
                assert!(
                    count(&in_runs, topics::MONITOR_ROBOT) > 0
                        && count(&in_runs, topics::MONITOR_ROBOT)
                            < count(&in_runs, topics::CONTROL_PERIOD),
                    "some reports, not every period's"
                );
                assert_eq!(
                    count(&messages, topics::CONTROL_PERIOD),
                    count(&in_runs, topics::CONTROL_PERIOD),
                    "no period of another behaviour"
                );
                // Elsewhere a trail of frames, at most one per simulated second, and at least one in each second
                // the full log has frames of.
                let seconds = |messages: &[(String, u64, Vec<u8>)]| -> Vec<u64> {
                    messages
                        .iter()
                        .filter(|(topic, _, _)| topic == topics::TF)
                        .filter(|message| !in_runs.contains(message))
                        .map(|(_, time, _)| time / 1_000_000_000)
                        .collect()
                };
                let trail = seconds(&messages);
                let mut distinct = trail.clone();
                distinct.dedup();
                assert_eq!(trail, distinct, "one frame a second");
                let mut full_seconds = seconds(&full_messages);
                full_seconds.dedup();
                assert!(full_seconds.iter().all(|second| {
                    trail.contains(second)
                        || in_runs.iter().any(|(topic, time, _)| {
                            topic == topics::TF && time / 1_000_000_000 == *second
                        })
                }));
                let run = review.default_run(LearnedBehaviour::BallChasing).unwrap();
                assert!(review.trajectory(run).robot.len() > 1);
            }
        }
    }
}

#[test]
fn a_truncated_copy_is_read_up_to_its_last_complete_chunk() {
    let (bytes, _) = learning();
    let whole = Review::from_bytes(Path::new("whole.mcap"), bytes).unwrap();
    let mut previous_runs = 0;
    for percent in (5..100).step_by(5) {
        let cut = &bytes[..bytes.len() * percent / 100];
        match Review::from_bytes(Path::new("cut.mcap"), cut) {
            Ok(review) => {
                assert!(
                    matches!(review.readable, Readable::Sequential { .. }),
                    "{percent}%"
                );
                assert_eq!(
                    review.runs[..],
                    whole.runs[..review.runs.len()],
                    "{percent}%: a prefix of the runs"
                );
                assert_eq!(
                    review.generations[..],
                    whole.generations[..review.generations.len()]
                );
                assert!(review.runs.len() >= previous_runs);
                previous_runs = review.runs.len();
            }
            Err(error) => assert!(
                matches!(error, ReviewError::NotALearningLog { .. }),
                "{percent}%: {error}"
            ),
        }
    }
    assert!(
        previous_runs >= 10,
        "a copy cut at 95% keeps most runs ({previous_runs})"
    );
    // Cut a few bytes short of the end: everything but the summary is there (the attachments too).
    let review = Review::from_bytes(Path::new("cut.mcap"), &bytes[..bytes.len() - 30]).unwrap();
    assert_eq!(review.generations, whole.generations);
    assert_eq!(review.attachments, whole.attachments);
    assert!(review.to_string().contains("read sequentially"));
}

/// A killed learning's log (a copy cut anywhere) holds the best controller of every generation it says closed,
/// and the attachments it holds are the whole log's first ones.
#[test]
fn a_cut_log_holds_the_controller_of_every_generation_it_says_closed() {
    let (bytes, _) = learning();
    let whole = Review::from_bytes(Path::new("whole.mcap"), bytes).unwrap();
    let mut seen_generations = 0;
    for permille in (10..1000).step_by(10) {
        let cut = &bytes[..bytes.len() * permille / 1000];
        let Ok(review) = Review::from_bytes(Path::new("cut.mcap"), cut) else {
            continue;
        };
        assert_eq!(
            review.attachments[..],
            whole.attachments[..review.attachments.len()],
            "{permille}‰: a prefix of the attachments"
        );
        for generation in &review.generations {
            let behaviour: LearnedBehaviour = generation.behaviour.parse().unwrap();
            let name = robot_log::write::generation_best_name(behaviour, generation.generation);
            assert!(
                review.attachment(&name).is_ok(),
                "{permille}‰: generation {} of {behaviour} closed, its controller {name} is missing",
                generation.generation
            );
        }
        seen_generations = seen_generations.max(review.generations.len());
    }
    assert!(seen_generations >= 3, "the cuts keep generations");
}

/// Every closed generation's best controller is attached (the same controller the behaviours make of its best
/// chromosome), and at the end each behaviour's last population and its best as FLL.
#[test]
fn the_log_attaches_every_generations_best_its_last_population_and_the_final_fll() {
    use robot_log::write::{
        FLL_MEDIA_TYPE, JSON_MEDIA_TYPE, PopulationAttachment, best_fll_name, generation_best_name,
        population_name,
    };
    let (bytes, generations) = learning();
    let review = Review::from_bytes(Path::new("learning.mcap"), bytes).unwrap();
    let behaviours =
        robot_client::layers::behaviour::Behaviours::from_file(short_config().behaviours).unwrap();
    let mut expected = Vec::new();
    for (behaviour, stats) in generations {
        let name = generation_best_name(*behaviour, stats.generation);
        let attachment = review.attachment(&name).unwrap();
        assert_eq!(attachment.media_type, JSON_MEDIA_TYPE);
        let text = std::str::from_utf8(&attachment.data).unwrap();
        let loaded =
            fuzzy::Controller::from_json(text).expect("the attachment loads as a controller");
        let made = behaviours
            .controller(*behaviour, stats.best_chromosome.genes())
            .unwrap();
        assert_eq!(loaded.to_json_pretty(), made.to_json_pretty(), "{name}");
        assert_eq!(
            text,
            made.to_json_pretty(),
            "{name}: the run directory's bytes"
        );
        expected.push(name);
    }
    for behaviour in LearnedBehaviour::ALL {
        let last = generations
            .iter()
            .filter(|(b, _)| *b == behaviour)
            .map(|(_, stats)| stats)
            .next_back()
            .unwrap();
        let population = review.attachment(&population_name(behaviour)).unwrap();
        assert_eq!(population.media_type, JSON_MEDIA_TYPE);
        let population: PopulationAttachment = serde_json::from_slice(&population.data).unwrap();
        assert_eq!(population.behaviour, behaviour.name());
        assert_eq!(population.generation, last.generation);
        let indices: Vec<usize> = population.individuals.iter().map(|i| i.index).collect();
        assert_eq!(indices, [0, 1, 2], "the whole population");
        let best = &population.individuals[last.best_index];
        assert_eq!(best.chromosome, last.best_chromosome.genes());
        assert_eq!(best.fitness, last.max);
        let mean = population
            .individuals
            .iter()
            .map(|i| i.fitness)
            .sum::<f64>()
            / 3.0;
        assert!((mean - last.mean).abs() < 1e-12, "{mean} vs {}", last.mean);
        let fll = review.attachment(&best_fll_name(behaviour)).unwrap();
        assert_eq!(fll.media_type, FLL_MEDIA_TYPE);
        let fll = std::str::from_utf8(&fll.data).unwrap();
        let made = behaviours
            .controller(behaviour, last.best_chromosome.genes())
            .unwrap()
            .to_fll(&format!("{}_gen_{:03}", behaviour.name(), last.generation));
        assert!(fll.starts_with("Engine: "), "{fll}");
        assert_eq!(fll, made);
        expected.push(population_name(behaviour));
        expected.push(best_fll_name(behaviour));
    }
    let mut names: Vec<String> = review.attachments.iter().map(|a| a.name.clone()).collect();
    names.sort();
    expected.sort();
    assert_eq!(names, expected, "nothing else is attached");
    let listing = review.to_string();
    assert!(listing.contains("attachments (8;"), "{listing}");
    assert!(listing.contains("ball_chasing/gen-001.json"), "{listing}");
}

/// The metadata says the binary's commit and command line (as the log's options carry them) and the hash of the
/// behaviour definitions; without provenance, `unknown` and `[]`.
#[test]
fn the_metadata_holds_the_provenance() {
    let config = short_config();
    let hash = robot_log::write::fnv1a64(&serde_json::to_vec(&config.behaviours).unwrap());
    let (bytes, _) = learning();
    let review = Review::from_bytes(Path::new("learning.mcap"), bytes).unwrap();
    assert_eq!(review.metadata["commit"], "unknown");
    assert_eq!(review.metadata["command_line"], "[]");
    assert_eq!(review.metadata["behaviours_fnv1a64"], hash);

    let mut bytes = Vec::new();
    let provenance = robot_log::write::Provenance {
        commit: Some("0123abcd-dirty".to_owned()),
        command_line: vec![
            "robot-client".to_owned(),
            "learn".to_owned(),
            "--out".to_owned(),
            "a b".to_owned(),
        ],
    };
    let mut logger = McapLogger::new(Cursor::new(&mut bytes), robot_log::truth::NoGroundTruth)
        .unwrap()
        .with_provenance(provenance);
    let mut other = config.clone();
    other.behaviours.ball_chasing.inputs[0].name.push('x');
    logger.on_session(&facts(0), &other);
    logger.finish().unwrap();
    let review = Review::from_bytes(Path::new("provenance.mcap"), &bytes).unwrap();
    assert_eq!(review.metadata["commit"], "0123abcd-dirty");
    let words: Vec<String> = serde_json::from_str(&review.metadata["command_line"]).unwrap();
    assert_eq!(words, ["robot-client", "learn", "--out", "a b"]);
    assert_ne!(
        review.metadata["behaviours_fnv1a64"], hash,
        "other definitions, another hash"
    );
    let listing = review.to_string();
    assert!(
        listing.contains("commit        0123abcd-dirty"),
        "{listing}"
    );
    assert!(
        listing.contains("robot-client learn --out a b"),
        "{listing}"
    );
}

#[test]
fn foreign_and_corrupt_files_give_clear_errors() {
    let error = Review::from_bytes(Path::new("notes.txt"), b"hello, not an mcap file").unwrap_err();
    assert!(matches!(error, ReviewError::NotMcap { .. }), "{error}");
    assert!(error.to_string().contains("notes.txt"));
    let (bytes, _) = learning();
    let mut corrupt = bytes.clone();
    for byte in &mut corrupt[8..400] {
        *byte ^= 0x5a;
    }
    let error = Review::from_bytes(Path::new("corrupt.mcap"), &corrupt).unwrap_err();
    assert!(
        matches!(error, ReviewError::NotALearningLog { .. }),
        "{error}"
    );
    let error = Review::read(Path::new("/nonexistent/learning.mcap")).unwrap_err();
    assert!(matches!(error, ReviewError::Io { .. }), "{error}");
}

#[cfg(unix)]
#[test]
fn a_device_that_never_ends_is_refused_not_read_forever() {
    let error = Review::read(Path::new("/dev/zero")).unwrap_err();
    assert!(matches!(error, ReviewError::Io { .. }), "{error}");
    assert_eq!(error.to_string(), "/dev/zero: not a regular file");
}

/// How many distinct colours a PNG has, and which share of its pixels are not white.
fn variety(path: &Path) -> (usize, f64) {
    let image = image::open(path).unwrap().to_rgb8();
    let colours: std::collections::HashSet<[u8; 3]> = image.pixels().map(|p| p.0).collect();
    let coloured = image.pixels().filter(|p| p.0 != [255, 255, 255]).count();
    (
        colours.len(),
        coloured as f64 / f64::from(image.width() * image.height()),
    )
}

#[test]
fn the_plots_are_written_and_not_blank() {
    let (bytes, _) = learning();
    let review = Review::from_bytes(Path::new("learning.mcap"), bytes).unwrap();
    let dir = std::env::temp_dir().join(format!("robot-client-plots-{}", std::process::id()));
    let written = crate::figures::write_plots(&review, &dir, &[]).unwrap();
    let names: Vec<String> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "fitness_ball_chasing.png",
            "fitness_position_reaching.png",
            "trajectory_ball_chasing.png",
            "trajectory_position_reaching.png"
        ]
    );
    for path in &written {
        let (colours, coloured) = variety(path);
        assert!(
            colours > 20 && coloured > 0.02,
            "{}: {colours} colours, {coloured:.3} coloured",
            path.display()
        );
    }
    let choice = "position-reaching:1:2".parse().unwrap();
    let chosen = crate::figures::write_plots(&review, &dir, &[choice]).unwrap();
    assert!(chosen[2].ends_with("trajectory_position_reaching_g1_i2.png"));
    let missing = "ball-chasing:9:0".parse().unwrap();
    assert!(matches!(
        crate::figures::write_plots(&review, &dir, &[missing]),
        Err(ReviewError::NoSuchRun { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn run_choices_parse() {
    let choice: crate::choice::RunChoice = "ball_chasing:29:3".parse().unwrap();
    assert_eq!(
        (choice.behaviour, choice.generation, choice.individual),
        (LearnedBehaviour::BallChasing, 29, 3)
    );
    assert!(
        "ball_chasing:29"
            .parse::<crate::choice::RunChoice>()
            .is_err()
    );
    assert!("kicking:1:2".parse::<crate::choice::RunChoice>().is_err());
}

/// The top-level records of a sound log: offset, opcode, whole length (head and body).
fn records_of(bytes: &[u8]) -> Vec<(usize, u8, usize)> {
    let mut records = Vec::new();
    let mut at = mcap::MAGIC.len();
    while at < bytes.len() - mcap::MAGIC.len() {
        let len = u64::from_le_bytes(bytes[at + 1..at + 9].try_into().unwrap());
        let len = 9 + usize::try_from(len).unwrap();
        records.push((at, bytes[at], len));
        at += len;
    }
    records
}

/// The campaign's abort: a record length that asks for 56 PB.
const LYING_LENGTH: u64 = 56_301_031_339_687_225;

#[test]
fn a_chunk_that_lies_about_its_length_stops_the_reading_there_and_says_where() {
    let (bytes, _) = learning();
    let whole = Review::from_bytes(Path::new("whole.mcap"), bytes).unwrap();
    let chunks: Vec<_> = records_of(bytes)
        .into_iter()
        .filter(|&(_, opcode, _)| opcode == mcap::records::op::CHUNK)
        .collect();
    assert!(chunks.len() > 2, "{} chunks", chunks.len());
    // The length of the record, then the chunk's uncompressed size: both lies are refused before any reserving.
    for (field, what) in [(1, "claims"), (9 + 16, "once decompressed")] {
        let (at, _, _) = chunks[chunks.len() / 2];
        let mut damaged = bytes.clone();
        damaged[at + field..at + field + 8].copy_from_slice(&LYING_LENGTH.to_le_bytes());
        let review = Review::from_bytes(Path::new("lying.mcap"), &damaged).unwrap();
        let Readable::Sequential { stopped } = &review.readable else {
            panic!("a damaged file read as whole");
        };
        assert!(
            stopped.contains(&format!("chunk at byte {at}"))
                || stopped.contains(&format!("record at byte {at}")),
            "{stopped}"
        );
        assert!(stopped.contains(what), "{stopped}");
        assert!(!review.runs.is_empty() && review.runs.len() < whole.runs.len());
        assert_eq!(
            review.runs[..],
            whole.runs[..review.runs.len()],
            "a prefix, nothing invented"
        );
        assert!(
            review.to_string().contains(stopped.as_str()),
            "the review prints where it stopped"
        );
    }
}

#[test]
fn a_summary_that_lost_a_chunk_index_is_not_called_whole_and_loses_no_run() {
    let (bytes, _) = learning();
    let whole = Review::from_bytes(Path::new("whole.mcap"), bytes).unwrap();
    let (at, _, len) = records_of(bytes)
        .into_iter()
        .find(|&(_, opcode, _)| opcode == mcap::records::op::CHUNK_INDEX)
        .unwrap();
    let mut damaged = bytes.clone();
    damaged.drain(at..at + len);
    let review = Review::from_bytes(Path::new("no-index.mcap"), &damaged).unwrap();
    let Readable::Sequential { stopped } = &review.readable else {
        panic!(
            "read as whole with {} of {} runs",
            review.runs.len(),
            whole.runs.len()
        );
    };
    assert!(stopped.contains("summary"), "{stopped}");
    assert_eq!(review.runs, whole.runs);
    assert_eq!(review.generations, whole.generations);
}

#[test]
fn a_damaged_metadata_value_is_caught_by_the_data_sections_checksum() {
    let (bytes, _) = learning();
    // The `seed` field of the learning's metadata: key "seed", value "11", each after its u32 length.
    let field = b"\x04\x00\x00\x00seed\x02\x00\x00\x0011";
    let at = bytes
        .windows(field.len())
        .position(|window| window == field)
        .expect("the seed's field");
    let mut damaged = bytes.clone();
    damaged[at + field.len() - 1] = b'2';
    let review = Review::from_bytes(Path::new("seed.mcap"), &damaged).unwrap();
    assert_eq!(review.metadata["seed"], "12");
    let Readable::Sequential { stopped } = &review.readable else {
        panic!("a damaged seed read as whole");
    };
    assert!(stopped.contains("checksum"), "{stopped}");
}

#[test]
fn the_review_prints_the_schedule_in_words() {
    let (bytes, _) = learning();
    let text = Review::from_bytes(Path::new("learning.mcap"), bytes)
        .unwrap()
        .to_string();
    let line = text
        .lines()
        .find(|line| line.trim_start().starts_with("schedule"))
        .unwrap();
    assert_eq!(
        line,
        "  schedule      alternating: ball-chasing and position-reaching runs alternate, both learned"
    );
    use crate::text::schedule_words;
    assert_eq!(
        schedule_words(Schedule::Alone {
            behaviour: LearnedBehaviour::PositionReaching
        }),
        "alone: position-reaching learned, ball-chasing runs driven by a hand-written heuristic"
    );
    assert_eq!(
        schedule_words(Schedule::Episodic { behaviour: None }),
        "episodic: robot and ball placed at random before each run, both behaviours learned"
    );
    assert_eq!(
        schedule_words(Schedule::Episodic {
            behaviour: Some(LearnedBehaviour::BallChasing)
        }),
        "episodic: robot and ball placed at random before each run, ball-chasing learned"
    );
}

/// An attachment whose data length lies, or whose bytes no longer match its CRC, stops the reading at it, says
/// so, and keeps the attachments before it.
#[test]
fn a_damaged_attachment_stops_the_reading_there_and_says_why() {
    let (bytes, _) = learning();
    let whole = Review::from_bytes(Path::new("whole.mcap"), bytes).unwrap();
    let (at, _, len) = records_of(bytes)
        .into_iter()
        .filter(|&(_, opcode, _)| opcode == mcap::records::op::ATTACHMENT)
        .nth(1)
        .unwrap();
    let first = &whole.attachments[0];
    // The record's head (9), log and create time (16), name and media type (each a u32 length and its bytes).
    let second = &whole.attachments[1];
    let data_length_at = at + 9 + 16 + 4 + second.name.len() + 4 + second.media_type.len();
    assert_eq!(
        bytes[data_length_at..data_length_at + 8],
        (second.data.len() as u64).to_le_bytes(),
        "the data length is where the layout says"
    );
    let mut lying = bytes.clone();
    lying[data_length_at..data_length_at + 8].copy_from_slice(&LYING_LENGTH.to_le_bytes());
    let mut flipped = bytes.clone();
    flipped[at + len - 4 - 10] ^= 0x20;
    for (damaged, why) in [(lying, "data claims"), (flipped, "does not match its CRC")] {
        let review = Review::from_bytes(Path::new("damaged.mcap"), &damaged).unwrap();
        let Readable::Sequential { stopped } = &review.readable else {
            panic!("a damaged file read as whole");
        };
        assert!(
            stopped.contains(&format!("attachment record at byte {at}")) && stopped.contains(why),
            "{stopped}"
        );
        assert_eq!(
            review.attachments,
            std::slice::from_ref(first),
            "the attachment before it is kept"
        );
    }
}
