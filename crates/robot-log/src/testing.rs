//! What the tests of the log, of its review and of its live view share: a short learning of both behaviours over
//! the in-process link, logged (once per test binary at full detail, or at any level of detail), and the messages
//! of a log read back with the `mcap` crate. Built for this crate's tests and, with the `test-support` feature, for
//! the other log crates' tests; never for the binary.

use std::io::Cursor;

use ga::GenerationStats;
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{Learner, LearningConfig, LearningObserver, Schedule};
use robot_client::link::LocalLink;

use crate::truth::LocalGroundTruth;
use crate::write::{LogDetail, McapLogger};

/// Gathers the generation statistics the learning reports.
#[derive(Default)]
pub struct Generations(
    /// Each behaviour's statistics, in the order reported.
    pub Vec<(LearnedBehaviour, GenerationStats)>,
);

impl LearningObserver for Generations {
    fn on_generation(&mut self, behaviour: LearnedBehaviour, stats: &GenerationStats) {
        self.0.push((behaviour, stats.clone()));
    }
}

/// The short learning's settings: two generations of three individuals per behaviour, the behaviours
/// alternating, runs of at most 8 s.
#[must_use]
pub fn short_config() -> LearningConfig {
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
pub type Learning = (Vec<u8>, Vec<(LearnedBehaviour, GenerationStats)>);

/// The short learning, logged at `detail`.
///
/// # Panics
///
/// When the learning fails or does not report two generations of each behaviour.
#[must_use]
pub fn learning_at(detail: LogDetail) -> Learning {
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

/// One learning for all the checks (it is the slow part), at full detail.
#[must_use]
pub fn learning() -> &'static Learning {
    static LEARNING: std::sync::OnceLock<Learning> = std::sync::OnceLock::new();
    LEARNING.get_or_init(|| learning_at(LogDetail::Full))
}

/// Every message of a log: its topic, log time and bytes.
///
/// # Panics
///
/// When the log cannot be read.
#[must_use]
pub fn messages_of(bytes: &[u8]) -> Vec<(String, u64, Vec<u8>)> {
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

/// The control period of [`facts`]: 100 ms.
pub const PERIOD_NS: u64 = 100_000_000;

/// The facts of a session of one robot on the default pitch in lockstep, at world step `step`.
#[must_use]
pub fn facts(step: u64) -> protocol::SessionFacts {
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
