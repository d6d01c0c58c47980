//! Checks of the log as written: a short learning over the in-process link writes it, and the `mcap` crate reads
//! it back (the review's own reading is `robot-review`'s to test); the ground truth's gaps and the log's clock
//! from a scripted truth.

use std::collections::BTreeMap;
use std::io::Cursor;

use crate::schema::{schema_names, topics};
use crate::testing::{PERIOD_NS, facts, learning, short_config};
use crate::truth::{HandedTruth, LocalGroundTruth};
use crate::write::{McapLogger, ThreadedObserver};
use robot_client::app::InModel;
use robot_client::calibration::ModelSearch;
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{CalibratedConfig, Learner, LearningConfig, LearningObserver, Method};
use robot_client::link::LocalLink;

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
                last_search: search(7_000_000),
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
        for refusal in crate::schema::viewer::viewer_refusals(&schema) {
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

#[test]
fn a_message_of_the_wrong_shape_fails_validation() {
    // The check above can fail: a Log without its level is refused by Foxglove's schema.
    let schema: serde_json::Value = serde_json::from_str(crate::schema::LOG_SCHEMA).unwrap();
    let validator = jsonschema::validator_for(&schema).unwrap();
    let bad = serde_json::json!({"timestamp": {"sec": 1, "nsec": 0}, "message": "x", "name": "", "file": "", "line": 0});
    assert!(validator.validate(&bad).is_err());
    // And a control period with a `null` where a value is absent (what the viewer cannot read) is refused.
    let schema: serde_json::Value = serde_json::from_str(&crate::schema::own_schema::<
        crate::schema::ControlPeriodMessage,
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
