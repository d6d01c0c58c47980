//! End-to-end checks of the log: a short learning over the in-process link writes it, the review reads it back.

use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::Path;

use ga::GenerationStats;

use crate::error::LogError;
use crate::review::{Readable, Review};
use crate::truth::{HandedTruth, LocalGroundTruth};
use crate::write::schema::schema_names;
use crate::write::{Channel, LogDetail, McapLogger, ThreadedObserver, topics};
use robot_client::app::InModel;
use robot_client::calibration::ModelSearch;
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{
    CalibratedConfig, Learner, LearningConfig, LearningObserver, Method, Schedule,
};
use robot_client::link::LocalLink;

/// Gathers the generation statistics the learning reports.
#[derive(Default)]
struct Generations(Vec<(LearnedBehaviour, GenerationStats)>);

impl LearningObserver for Generations {
    fn on_generation(&mut self, behaviour: LearnedBehaviour, stats: &GenerationStats) {
        self.0.push((behaviour, stats.clone()));
    }
}

fn short_config() -> LearningConfig {
    LearningConfig {
        seed: 11,
        generations: 2,
        ga: ga::GaConfig {
            population_size: 3,
            ..ga::GaConfig::default()
        },
        schedule: Schedule::Alternating,
        max_run_time_s: 8.0,
        ..LearningConfig::default()
    }
}

/// A learning's log and the generation statistics it reported.
type Learning = (Vec<u8>, Vec<(LearnedBehaviour, GenerationStats)>);

/// Runs a short learning of both behaviours and returns its log and the statistics it reported.
fn short_learning() -> Learning {
    learning_at(LogDetail::Full)
}

/// The short learning, logged at `detail`.
fn learning_at(detail: LogDetail) -> Learning {
    let world = sim::World::new(sim::WorldConfig::default(), 4).unwrap();
    let link = LocalLink::new(world, false);
    let mut bytes = Vec::new();
    let logger = McapLogger::new(Cursor::new(&mut bytes), LocalGroundTruth::new(link.clone()))
        .unwrap()
        .with_detail(detail);
    let mut learner = Learner::new(
        short_config(),
        None,
        link.clone(),
        link,
        (logger, Generations::default()),
        None,
    )
    .unwrap();
    let summary = learner.run().unwrap();
    assert!(summary.finished);
    let generations = learner.observer().1.0.clone();
    assert_eq!(generations.len(), 4, "two generations of each behaviour");
    drop(learner);
    (bytes, generations)
}

/// One learning for all the checks (it is the slow part).
fn learning() -> &'static Learning {
    static LEARNING: std::sync::OnceLock<Learning> = std::sync::OnceLock::new();
    LEARNING.get_or_init(short_learning)
}

/// A short calibrated learning's log (`learn`'s default method): a walk of 3 periods per command, one refit, searches
/// from 2 starts; every channel has messages, `/learning/refit` included.
fn calibrated_learning() -> &'static [u8] {
    static LEARNING: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    LEARNING.get_or_init(|| {
        let search = |first_seed| ModelSearch {
            starts: 2,
            first_seed,
            max_sweeps: 1,
            threads: 2,
        };
        let config = LearningConfig {
            max_run_time_s: 4.0,
            method: Method::Calibrated(CalibratedConfig {
                walk_periods: 3,
                refits: vec![1],
                first_search: search(5_000_000),
                search: search(6_000_000),
                validation_starts: 2,
            }),
            ..short_config()
        };
        let world = sim::World::new(sim::WorldConfig::default(), 4).unwrap();
        let link = LocalLink::new(world, false);
        let mut bytes = Vec::new();
        let logger =
            McapLogger::new(Cursor::new(&mut bytes), LocalGroundTruth::new(link.clone())).unwrap();
        let model = InModel::for_learning(&config).unwrap();
        let mut learner = Learner::new(config, None, link.clone(), link, logger, None)
            .unwrap()
            .with_model_learning(Box::new(model));
        assert!(learner.run().unwrap().finished);
        drop(learner);
        bytes
    })
}

/// The same short learning logged on a thread of its own, the truth read on the learning's thread and handed
/// over, as `learn --in-process` does; the log's bytes.
fn threaded_learning(name: &str) -> Vec<u8> {
    let world = sim::World::new(sim::WorldConfig::default(), 4).unwrap();
    let link = LocalLink::new(world, false);
    let path = std::env::temp_dir().join(format!(
        "robot-client-threaded-{name}-{}.mcap",
        std::process::id()
    ));
    let handed = HandedTruth::new();
    let logger = McapLogger::create(&path, handed.clone()).unwrap();
    let logger =
        ThreadedObserver::spawn_with_truth(LocalGroundTruth::new(link.clone()), handed, || logger);
    let mut learner = Learner::new(short_config(), None, link.clone(), link, logger, None).unwrap();
    assert!(learner.run().unwrap().finished);
    learner.into_observer().join().finish().unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let _ = std::fs::remove_file(&path);
    bytes
}

#[test]
fn the_same_seed_writes_the_same_bytes_on_either_thread() {
    let (bytes, _) = learning();
    let first = threaded_learning("first");
    assert!(
        first == *bytes,
        "the logger's thread changed the log ({} bytes against {})",
        first.len(),
        bytes.len()
    );
    assert!(
        first == threaded_learning("second"),
        "the same seed, another log"
    );
}

#[test]
fn the_summary_lists_every_topic_with_its_schema() {
    let bytes = calibrated_learning();
    let summary = mcap::read::Summary::read(bytes)
        .unwrap()
        .expect("a summary section");
    let listed: BTreeMap<String, (String, String, String)> = summary
        .channels
        .values()
        .map(|channel| {
            let schema = channel.schema.as_ref().expect("every channel has a schema");
            (
                channel.topic.clone(),
                (
                    schema.name.clone(),
                    schema.encoding.clone(),
                    channel.message_encoding.clone(),
                ),
            )
        })
        .collect();
    let expected = [
        (topics::PITCH, schema_names::SCENE_UPDATE),
        (topics::BODIES, schema_names::SCENE_UPDATE),
        (topics::TF, schema_names::FRAME_TRANSFORMS),
        (topics::MONITOR_ROBOT, schema_names::POSE_IN_FRAME),
        (topics::MONITOR_BALL, schema_names::POSE_IN_FRAME),
        (topics::LOG, schema_names::LOG),
        (topics::CONTROL_PERIOD, schema_names::CONTROL_PERIOD),
        (topics::RUN, schema_names::RUN),
        (topics::GENERATION, schema_names::GENERATION),
        (topics::REFIT, schema_names::REFIT),
    ];
    assert_eq!(listed.len(), expected.len(), "{listed:?}");
    for (topic, schema) in expected {
        assert_eq!(
            listed[topic],
            (
                schema.to_owned(),
                "jsonschema".to_owned(),
                "json".to_owned()
            ),
            "{topic}"
        );
    }
    let stats = summary.stats.expect("statistics");
    let counts = &stats.channel_message_counts;
    for channel in summary.channels.values() {
        assert!(
            counts.get(&channel.id).copied().unwrap_or(0) > 0,
            "no message on {}",
            channel.topic
        );
    }
    // Chunks closed at least once per generation (here after every run), zstd-compressed, and indexed.
    assert!(summary.chunk_indexes.len() >= 4 * 3);
    assert!(
        summary
            .chunk_indexes
            .iter()
            .all(|chunk| chunk.compression == "zstd")
    );
    assert_eq!(summary.metadata_indexes.len(), 1);
}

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
fn every_message_validates_against_its_schema_and_follows_the_simulation_clock() {
    let (bytes, _) = learning();
    let mut validators = BTreeMap::new();
    let mut count = 0;
    for message in mcap::MessageStream::new(bytes).unwrap() {
        let message = message.unwrap();
        let channel = &message.channel;
        let validator = validators.entry(channel.id).or_insert_with(|| {
            let schema = channel.schema.as_ref().unwrap();
            let schema: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
            jsonschema::validator_for(&schema).unwrap()
        });
        let value: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
        if let Err(error) = validator.validate(&value) {
            panic!(
                "{} message does not match its schema: {error}\n{value}",
                channel.topic
            );
        }
        assert_eq!(message.log_time, message.publish_time);
        let stamp = value
            .get("timestamp")
            .or_else(|| value.pointer("/transforms/0/timestamp"))
            .or_else(|| value.pointer("/entities/0/timestamp"));
        let stamp = stamp.unwrap_or_else(|| panic!("{} has no timestamp", channel.topic));
        let ns = stamp["sec"].as_u64().unwrap() * 1_000_000_000 + stamp["nsec"].as_u64().unwrap();
        assert_eq!(ns, message.log_time, "{}", channel.topic);
        count += 1;
    }
    assert!(count > 1000, "{count} messages");
}

#[test]
fn every_channels_schema_follows_the_viewers_rules() {
    // The `jsonschema` crate accepts type unions and references; the Foxglove viewer drops such a channel.
    let (bytes, _) = learning();
    let summary = mcap::read::Summary::read(bytes)
        .unwrap()
        .expect("a summary section");
    assert_eq!(summary.channels.len(), 10);
    let mut refused = Vec::new();
    for channel in summary.channels.values() {
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        let schema: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
        for refusal in crate::write::schema::viewer::viewer_refusals(&schema) {
            refused.push(format!("{}: {refusal}", channel.topic));
        }
    }
    assert!(refused.is_empty(), "{refused:#?}");
}

/// The values that a plot's message path of the layout selects in `messages` (topic and JSON), one per message it
/// selects, in the log's order: `None` for a selected message where the path holds no number. Only the syntax the
/// layout uses is known (`/topic`, an optional `{field=="text"}` filter, `.field` after `.field`); anything else
/// fails the test, so that a path this cannot check is not taken for a good one.
fn plot_values(path: &str, messages: &[(String, serde_json::Value)]) -> Vec<Option<f64>> {
    let end = path.find(['{', '.']).unwrap_or(path.len());
    let (topic, mut rest) = path.split_at(end);
    let mut filter = None;
    if let Some(inner) = rest.strip_prefix('{') {
        let close = inner
            .find('}')
            .unwrap_or_else(|| panic!("{path}: an unclosed filter"));
        let (field, text) = inner[..close]
            .split_once("==")
            .unwrap_or_else(|| panic!("{path}: a filter other than =="));
        let text = text
            .strip_prefix('"')
            .and_then(|text| text.strip_suffix('"'))
            .unwrap_or_else(|| panic!("{path}: a filter on something other than a string"));
        filter = Some((field.to_owned(), text.to_owned()));
        rest = &inner[close + 1..];
    }
    let fields: Vec<&str> = rest
        .strip_prefix('.')
        .unwrap_or_else(|| panic!("{path}: no field after the topic"))
        .split('.')
        .collect();
    // A field, or a field and one index into its array (`commands[2]`), as Foxglove's message paths write them.
    let steps: Vec<(&str, Option<usize>)> = fields
        .iter()
        .map(|field| {
            let (name, index) = match field.split_once('[') {
                Some((name, index)) => {
                    let index = index
                        .strip_suffix(']')
                        .and_then(|index| index.parse().ok())
                        .unwrap_or_else(|| panic!("{path}: an index this check does not know"));
                    (name, Some(index))
                }
                None => (*field, None),
            };
            assert!(
                !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_'),
                "{path}: a syntax this check does not know"
            );
            (name, index)
        })
        .collect();
    messages
        .iter()
        .filter(|(on, _)| on == topic)
        .filter(|(_, message)| {
            filter
                .as_ref()
                .is_none_or(|(field, text)| message[field.as_str()] == text.as_str())
        })
        .map(|(_, message)| {
            steps
                .iter()
                .try_fold(message, |value, (name, index)| {
                    let value = value.get(name)?;
                    match index {
                        Some(index) => value.get(index),
                        None => Some(value),
                    }
                })
                .and_then(serde_json::Value::as_f64)
        })
        .collect()
}

#[test]
fn every_plot_of_the_layout_has_a_number_on_each_path_for_each_message_of_its_x_axis() {
    let bytes = calibrated_learning();
    let messages: Vec<(String, serde_json::Value)> = mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|message| {
            let message = message.unwrap();
            let value = serde_json::from_slice(&message.data).unwrap();
            (message.channel.topic.clone(), value)
        })
        .collect();
    let layout: serde_json::Value =
        serde_json::from_str(include_str!("../../../foxglove/layout.json")).unwrap();
    let mut x_axes = Vec::new();
    for (id, panel) in layout["configById"].as_object().unwrap() {
        let Some(series) = panel["paths"].as_array() else {
            continue;
        };
        // The viewer pairs a custom x axis with each series by their values' order: every path of a plot must
        // select the same messages, each holding a number there, or the points are paired wrongly.
        assert_eq!(
            panel["xAxisVal"], "custom",
            "{id}: not against a message path"
        );
        let x_path = panel["xAxisPath"]["value"].as_str().unwrap();
        let x = plot_values(x_path, &messages);
        assert!(!x.is_empty(), "{id}: {x_path} selects no message");
        assert!(x.iter().all(Option::is_some), "{id}: {x_path}: {x:?}");
        for path in series {
            let path = path["value"].as_str().unwrap();
            let y = plot_values(path, &messages);
            assert_eq!(y.len(), x.len(), "{id}: {path} against {x_path}");
            assert!(y.iter().all(Option::is_some), "{id}: {path}: {y:?}");
        }
        x_axes.push((
            x_path.to_owned(),
            x.into_iter().flatten().collect::<Vec<f64>>(),
        ));
    }
    assert_eq!(
        x_axes.len(),
        5,
        "per behaviour: fitness by generation, by run; the fitted turns by refit"
    );
    for (path, x) in x_axes {
        // The x axes count from 0 in steps of 1: two generations of each behaviour, three runs in each; the
        // refits come after the calibration walk (generation 0) and after generation 1.
        let counted: Vec<f64> = if path.starts_with("/learning/refit") {
            vec![0.0, 1.0]
        } else {
            let expected = if path.ends_with(".generation") { 2 } else { 6 };
            (0..expected).map(|k| k as f64).collect()
        };
        assert_eq!(x, counted, "{path}");
    }
}

/// Every message of a log: its topic, log time and bytes.
fn messages_of(bytes: &[u8]) -> Vec<(String, u64, Vec<u8>)> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(|message| {
            let message = message.unwrap();
            (
                message.channel.topic.clone(),
                message.log_time,
                message.data.into_owned(),
            )
        })
        .collect()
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
fn the_live_view_gets_every_period_whatever_the_files_level_and_the_same_messages() {
    let feed = crate::live::LiveFeed::new(usize::MAX, 4);
    let viewer = feed.test_viewer(&[Channel::Tf, Channel::Generation]);
    let world = sim::World::new(sim::WorldConfig::default(), 4).unwrap();
    let link = LocalLink::new(world, false);
    let mut bytes = Vec::new();
    let logger = McapLogger::new(Cursor::new(&mut bytes), LocalGroundTruth::new(link.clone()))
        .unwrap()
        .with_detail(LogDetail::Summary)
        .with_live(feed.clone());
    let mut learner = Learner::new(short_config(), None, link.clone(), link, logger, None).unwrap();
    learner.run().unwrap();
    drop(learner);
    let mut frames = Vec::new();
    feed.take_frames(viewer, &mut frames);
    let live: Vec<(u32, u64, serde_json::Value)> = frames
        .iter()
        .map(|frame| {
            (
                u32::from_le_bytes(frame[1..5].try_into().unwrap()),
                u64::from_le_bytes(frame[5..13].try_into().unwrap()),
                serde_json::from_slice(&frame[13..]).unwrap(),
            )
        })
        .collect();
    let file = messages_of(&bytes);
    assert!(
        file.iter().all(|(topic, _, _)| topic != topics::TF),
        "the summary file has no frames"
    );
    let (full, _) = learning_at(LogDetail::Full);
    let full_frames: Vec<(u64, serde_json::Value)> = messages_of(&full)
        .into_iter()
        .filter(|(topic, _, _)| topic == topics::TF)
        .map(|(_, time, data)| (time, serde_json::from_slice(&data).unwrap()))
        .collect();
    let live_frames: Vec<(u64, serde_json::Value)> = live
        .iter()
        .filter(|(subscription, _, _)| *subscription == 0)
        .map(|(_, time, value)| (*time, value.clone()))
        .collect();
    assert_eq!(
        live_frames, full_frames,
        "the view gets the frames a full file holds, message for message"
    );
    let file_generations: Vec<serde_json::Value> = file
        .iter()
        .filter(|(topic, _, _)| topic == topics::GENERATION)
        .map(|(_, _, data)| serde_json::from_slice(data).unwrap())
        .collect();
    let live_generations: Vec<serde_json::Value> = live
        .iter()
        .filter(|(subscription, _, _)| *subscription == 1)
        .map(|(_, _, value)| value.clone())
        .collect();
    assert_eq!(live_generations, file_generations);
    assert_eq!(live_generations.len(), 4);
}

#[test]
fn a_message_of_the_wrong_shape_fails_validation() {
    // The check above can fail: a Log without its level is refused by Foxglove's schema.
    let schema: serde_json::Value = serde_json::from_str(crate::write::schema::LOG_SCHEMA).unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let bad = serde_json::json!({"timestamp": {"sec": 1, "nsec": 0}, "message": "x", "name": "", "file": "", "line": 0});
    assert!(validator.validate(&bad).is_err());
    // And a control period with a `null` where a value is absent (what the viewer cannot read) is refused.
    let schema: serde_json::Value = serde_json::from_str(&crate::write::schema::own_schema::<
        crate::write::ControlPeriodMessage,
    >())
    .unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let period = serde_json::json!({
        "timestamp": {"sec": 1, "nsec": 0}, "step": 10, "behaviour": "ball_chasing", "command": "stop",
        "command_index": 5, "inputs": {"ball_distance": 1.0, "ball_angle": 2.0, "goal_angle": 3.0},
        "readings": {"ball_seen": false, "goal_bearing_deg": 0.0, "bumped": false},
    });
    assert!(validator.validate(&period).is_ok());
    let mut bad = period.clone();
    bad["monitor_pose"] = serde_json::Value::Null;
    assert!(validator.validate(&bad).is_err());
    let mut bad = period;
    bad["inputs"]["not_an_input"] = serde_json::json!(1.0);
    assert!(validator.validate(&bad).is_err());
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
                matches!(error, LogError::NotALearningLog { .. }),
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
            let name = crate::write::generation_best_name(behaviour, generation.generation);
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
    use crate::write::{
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
    let hash = crate::write::fnv1a64(&serde_json::to_vec(&config.behaviours).unwrap());
    let (bytes, _) = learning();
    let review = Review::from_bytes(Path::new("learning.mcap"), bytes).unwrap();
    assert_eq!(review.metadata["commit"], "unknown");
    assert_eq!(review.metadata["command_line"], "[]");
    assert_eq!(review.metadata["behaviours_fnv1a64"], hash);

    let mut bytes = Vec::new();
    let provenance = crate::write::Provenance {
        commit: Some("0123abcd-dirty".to_owned()),
        command_line: vec![
            "robot-client".to_owned(),
            "learn".to_owned(),
            "--out".to_owned(),
            "a b".to_owned(),
        ],
    };
    let mut logger = McapLogger::new(Cursor::new(&mut bytes), crate::truth::NoGroundTruth)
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
    assert!(matches!(error, LogError::NotMcap { .. }), "{error}");
    assert!(error.to_string().contains("notes.txt"));
    let (bytes, _) = learning();
    let mut corrupt = bytes.clone();
    for byte in &mut corrupt[8..400] {
        *byte ^= 0x5a;
    }
    let error = Review::from_bytes(Path::new("corrupt.mcap"), &corrupt).unwrap_err();
    assert!(matches!(error, LogError::NotALearningLog { .. }), "{error}");
    let error = Review::read(Path::new("/nonexistent/learning.mcap")).unwrap_err();
    assert!(matches!(error, LogError::Io { .. }), "{error}");
}

#[cfg(unix)]
#[test]
fn a_device_that_never_ends_is_refused_not_read_forever() {
    let error = Review::read(Path::new("/dev/zero")).unwrap_err();
    assert!(matches!(error, LogError::Io { .. }), "{error}");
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
    let written = crate::plots::write_plots(&review, &dir, &[]).unwrap();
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
    let chosen = crate::plots::write_plots(&review, &dir, &[choice]).unwrap();
    assert!(chosen[2].ends_with("trajectory_position_reaching_g1_i2.png"));
    let missing = "ball-chasing:9:0".parse().unwrap();
    assert!(matches!(
        crate::plots::write_plots(&review, &dir, &[missing]),
        Err(LogError::Plot { .. })
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn run_choices_parse() {
    let choice: crate::review::RunChoice = "ball_chasing:29:3".parse().unwrap();
    assert_eq!(
        (choice.behaviour, choice.generation, choice.individual),
        (LearnedBehaviour::BallChasing, 29, 3)
    );
    assert!(
        "ball_chasing:29"
            .parse::<crate::review::RunChoice>()
            .is_err()
    );
    assert!("kicking:1:2".parse::<crate::review::RunChoice>().is_err());
}

/// A ground truth that answers from a script: the truth of every step asked for, except that its connection is
/// lost at `lost_at` (until it reconnects); it remembers what it was asked.
struct ScriptedTruth {
    lost_at: u64,
    connected: bool,
    asked: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
}

impl crate::truth::GroundTruth for ScriptedTruth {
    fn truth_at(
        &mut self,
        step: u64,
    ) -> Result<Option<crate::truth::TruthFrame>, robot_client::ClientError> {
        self.asked.lock().unwrap().push(format!("truth {step}"));
        if self.connected && step == self.lost_at {
            self.connected = false;
        }
        if !self.connected {
            return Err(robot_client::ClientError::ConnectionLost {
                address: "127.0.0.1:1".into(),
                reason: "the monitor closed the connection".into(),
            });
        }
        Ok(Some(crate::truth::TruthFrame {
            step,
            time_ns: step * PERIOD_NS,
            robots: vec![sim::Pose::new(1.0, 2.0, 0.0)],
            ball: nalgebra::Point2::new(3.0, 4.0),
            observation: sim::OverheadObservation {
                step,
                time_ns: step * PERIOD_NS,
                robots: Vec::new(),
                ball: None,
            },
        }))
    }

    fn reconnect(&mut self) -> Result<(), robot_client::ClientError> {
        self.asked.lock().unwrap().push("reconnect".into());
        self.connected = true;
        Ok(())
    }
}

const PERIOD_NS: u64 = 100_000_000;

fn facts(step: u64) -> protocol::SessionFacts {
    protocol::SessionFacts {
        robot: Some(sim::RobotId(0)),
        robot_count: 1,
        pitch: sim::Pitch::default(),
        control_period_ns: PERIOD_NS,
        clock: protocol::ClockMode::Lockstep,
        step,
        placement_allowed: false,
    }
}

fn period(step: u64) -> robot_client::ControlPeriodRecord {
    robot_client::ControlPeriodRecord {
        step,
        time_ns: step * PERIOD_NS,
        behaviour: robot_client::layers::behaviour::Behaviour::BallSearching,
        inputs: Vec::new(),
        command: sim::WalkingCommand::Stop,
        readings: sim::OnboardReadings {
            ball: None,
            goal_bearing: 0.0,
            infrared_range: None,
            bumped: false,
        },
        monitor_pose: None,
    }
}

/// A truth connection lost at step 6 of a monitor's world, and that monitor restarted (its clock at 0 again): the
/// log records the gap from the first period without truth to the first with it again, asks the truth source for
/// nothing while it is lost, reconnects it when the session reopens, and its clock never goes back.
#[test]
fn a_lost_truth_is_a_recorded_gap_and_the_log_time_goes_on_after_a_restart() {
    let asked = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let truth = ScriptedTruth {
        lost_at: 6,
        connected: true,
        asked: asked.clone(),
    };
    let mut bytes = Vec::new();
    let mut logger = McapLogger::new(Cursor::new(&mut bytes), truth).unwrap();
    logger.on_session(&facts(0), &short_config());
    for step in 1..=8 {
        logger.on_control_period(&period(step));
    }
    // The monitor restarted: its world begins again at step 0.
    logger.on_session(&facts(0), &short_config());
    for step in 1..=3 {
        logger.on_control_period(&period(step));
    }
    logger.finish().unwrap();

    let asked: Vec<String> = asked.lock().unwrap().clone();
    let expected: Vec<String> = (1..=6)
        .map(|step| format!("truth {step}"))
        .chain(["reconnect".to_owned()])
        .chain((1..=3).map(|step| format!("truth {step}")))
        .collect();
    assert_eq!(asked, expected, "nothing asked while lost");

    let summary = mcap::read::Summary::read(&bytes).unwrap().unwrap();
    let gaps: Vec<BTreeMap<String, String>> = summary
        .metadata_indexes
        .iter()
        .filter(|index| index.name == crate::write::TRUTH_GAP_METADATA)
        .map(|index| mcap::read::metadata(&bytes, index).unwrap().metadata)
        .collect();
    assert_eq!(gaps.len(), 1, "{gaps:?}");
    // Steps 6, 7, 8 had no truth; the restarted world's step 1 comes at 0.8 s + 0.1 s on the log's clock.
    assert_eq!(gaps[0]["start_ns"], (6 * PERIOD_NS).to_string());
    assert_eq!(gaps[0]["end_ns"], (9 * PERIOD_NS).to_string());
    assert_eq!(gaps[0]["periods"], "3");
    assert!(gaps[0]["reason"].contains("lost"), "{gaps:?}");

    let mut last = 0;
    let mut periods = Vec::new();
    let mut truth_times = Vec::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        assert!(
            message.log_time >= last,
            "{} went back",
            message.channel.topic
        );
        last = message.log_time;
        match message.channel.topic.as_str() {
            topics::CONTROL_PERIOD => periods.push(message.log_time / PERIOD_NS),
            topics::TF => truth_times.push(message.log_time / PERIOD_NS),
            _ => {}
        }
    }
    assert_eq!(periods, (1..=11).collect::<Vec<_>>());
    assert_eq!(truth_times, [1, 2, 3, 4, 5, 9, 10, 11]);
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
    use crate::review::schedule_words;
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

/// A run scored after the monitor was asked again (its end at step 7, the retry's walk at step 8, in which the
/// referee saw a bump): the run is logged when it was scored, after the bump, so the file's log times never go
/// back, while its message still says when the run ended.
#[test]
fn a_run_scored_after_a_retry_is_logged_when_it_was_scored_and_says_when_it_ended() {
    let truth = ScriptedTruth {
        lost_at: u64::MAX,
        connected: true,
        asked: std::sync::Arc::default(),
    };
    let mut bytes = Vec::new();
    let mut logger = McapLogger::new(Cursor::new(&mut bytes), truth).unwrap();
    logger.on_session(&facts(0), &short_config());
    for step in 1..=7 {
        logger.on_control_period(&period(step));
    }
    logger.on_event(&robot_client::link::TimedEvent {
        step: 8,
        time_ns: 8 * PERIOD_NS,
        event: sim::WorldEvent::RobotBumped {
            robot: sim::RobotId(0),
        },
    });
    let end_pose = sim::Pose::new(0.5, 0.0, 0.0);
    let goal = nalgebra::Point2::new(1.0, 0.0);
    logger.on_run(&robot_client::RunRecord {
        behaviour: LearnedBehaviour::PositionReaching,
        generation: 0,
        individual: 0,
        trial: 0,
        chromosome: ga::Chromosome::new(vec![0; 27]),
        fitness: robot_client::Fitness::at_end(end_pose, goal, 0.6, 8.0),
        individual_fitness: None,
        end: robot_client::RunEnd::Obstacle,
        start_pose: None,
        end_pose,
        goal,
        start_time_ns: PERIOD_NS,
        end_time_ns: 7 * PERIOD_NS,
    });
    logger.finish().unwrap();

    let mut last = 0;
    let mut run = None;
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        assert!(
            message.log_time >= last,
            "{} at {} after {last}",
            message.channel.topic,
            message.log_time
        );
        last = message.log_time;
        if message.channel.topic == topics::RUN {
            let value: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
            run = Some((message.log_time, value));
        }
    }
    let (log_time, value) = run.expect("the run is in the log");
    assert_eq!(log_time, 8 * PERIOD_NS, "logged when it was scored");
    assert_eq!(value["timestamp"]["sec"], 0);
    assert_eq!(value["timestamp"]["nsec"], 8 * PERIOD_NS);
    assert_eq!(value["end_time_ns"], 7 * PERIOD_NS, "it ended at step 7");
}
