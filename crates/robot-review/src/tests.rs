//! The streamed review against one that keeps every run's path: the same runs and generations, the default and
//! chosen paths kept and no other, and every path the poses of its run's time span, as a scan of the whole log
//! finds them.

use std::io::Cursor;
use std::path::Path;

use crate::choice::RunChoice;
use crate::review::{Readable, Review};
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{Learner, LearningConfig, Schedule};
use robot_client::link::LocalLink;
use robot_log::schema::{FoxglovePose, FrameTransforms, topics};
use robot_log::truth::LocalGroundTruth;
use robot_log::write::McapLogger;

/// A short learning of both behaviours (two generations of three), logged in full.
fn log() -> Vec<u8> {
    let config = LearningConfig {
        seed: 3,
        generations: 2,
        ga: ga::GaConfig {
            population_size: 3,
            ..ga::GaConfig::default()
        },
        schedule: Schedule::Alternating,
        max_run_time_s: 6.0,
        ..LearningConfig::default()
    };
    let link = LocalLink::new(
        sim::World::new(sim::WorldConfig::default(), 2).unwrap(),
        false,
    );
    let mut bytes = Vec::new();
    let logger =
        McapLogger::new(Cursor::new(&mut bytes), LocalGroundTruth::new(link.clone())).unwrap();
    let mut learner = Learner::new(config, None, link.clone(), link, logger, None).unwrap();
    assert!(learner.run().unwrap().finished);
    drop(learner);
    bytes
}

/// The robot's true poses on `/tf` from `start` to `end` (ns), scanned out of the whole log.
fn scanned_truth(bytes: &[u8], start: u64, end: u64) -> Vec<(u64, sim::Pose)> {
    let mut poses = Vec::new();
    for message in mcap::MessageStream::new(bytes).unwrap() {
        let message = message.unwrap();
        if message.channel.topic != topics::TF || !(start..=end).contains(&message.log_time) {
            continue;
        }
        let frames: FrameTransforms = serde_json::from_slice(&message.data).unwrap();
        if !frames.transforms.iter().any(|t| t.child_frame_id == "ball") {
            continue;
        }
        for transform in frames.transforms {
            if transform.child_frame_id == "robot_0" {
                let pose = FoxglovePose {
                    position: transform.translation,
                    orientation: transform.rotation,
                };
                poses.push((message.log_time, pose.to_pose()));
            }
        }
    }
    poses
}

#[test]
fn a_streamed_review_keeps_the_default_and_chosen_paths_as_a_scan_of_the_log_finds_them() {
    let bytes = log();
    let name = Path::new("learning.mcap");
    let all = Review::from_bytes(name, &bytes).unwrap();
    let first = &all.runs[0];
    let choice = RunChoice {
        behaviour: first.behaviour.parse().unwrap(),
        generation: first.generation,
        individual: first.individual,
    };
    let streamed = Review::from_reader(name, Cursor::new(&bytes), &[choice]).unwrap();
    assert_eq!(streamed.readable, Readable::Whole);
    assert_eq!(streamed.runs, all.runs);
    assert_eq!(streamed.generations, all.generations);
    assert_eq!(streamed.messages, all.messages);
    assert!(streamed.truth && all.truth);

    // Every run's path, all of them kept, is the truth of its span.
    assert_eq!(all.paths.len(), all.runs.len());
    for run in &all.runs {
        let path = all.path(run).unwrap();
        assert!(path.truth_robot.len() > 1 && !path.monitor_robot.is_empty());
        assert_eq!(
            path.truth_robot,
            scanned_truth(&bytes, run.start_time_ns, run.end_time_ns)
        );
    }
    // Streamed: each behaviour's default run and the chosen one, the same paths, and no other.
    let mut kept = vec![streamed.run(choice).unwrap()];
    for behaviour in LearnedBehaviour::ALL {
        kept.push(streamed.default_run(behaviour).unwrap());
    }
    for run in &all.runs {
        let is_kept = kept
            .iter()
            .any(|kept| kept.start_time_ns == run.start_time_ns);
        assert_eq!(streamed.path(run), is_kept.then(|| all.path(run).unwrap()));
        if is_kept {
            assert_eq!(streamed.trajectory(run), all.trajectory(run));
        } else {
            assert!(streamed.trajectory(run).robot.is_empty());
        }
    }
    assert!(streamed.paths.len() < all.paths.len());
}

/// A run not in the log is refused naming it and the runs the log holds, per behaviour in stretches of
/// generations that scored the same individuals: a generation stopped part way reads apart from the whole ones.
#[test]
fn a_chosen_run_not_in_the_log_is_refused_naming_the_runs_it_holds() {
    let path = Path::new("learning.mcap");
    let mut review = Review::from_bytes(path, &log()).unwrap();
    let missing = RunChoice {
        behaviour: LearnedBehaviour::BallChasing,
        generation: 2,
        individual: 0,
    };
    let said = |review: &Review| review.chosen_run(missing).unwrap_err().to_string();
    assert_eq!(
        said(&review),
        "run ball_chasing:2:0 is not in learning.mcap: it holds runs ball_chasing:0..=1:0..=2 and \
         position_reaching:0..=1:0..=2"
    );
    // The last position-reaching run gone: its last generation stopped after two individuals.
    let last = review
        .runs
        .iter()
        .rposition(|run| run.behaviour == LearnedBehaviour::PositionReaching.name())
        .unwrap();
    review.runs.remove(last);
    assert_eq!(
        said(&review),
        "run ball_chasing:2:0 is not in learning.mcap: it holds runs ball_chasing:0..=1:0..=2, \
         position_reaching:0:0..=2 and position_reaching:1:0..=1"
    );
    review.runs.clear();
    assert_eq!(
        said(&review),
        "run ball_chasing:2:0 is not in learning.mcap: it holds no runs"
    );
}
