//! The live view as the logger's second sink: a short learning logged with a feed plugged in.

use std::io::Cursor;
use std::sync::Arc;

use robot_client::learning::Learner;
use robot_client::link::LocalLink;
use robot_log::LogDetail;
use robot_log::channel::Channel;
use robot_log::schema::topics;
use robot_log::testing::{learning_at, messages_of, short_config};
use robot_log::truth::LocalGroundTruth;
use robot_log::write::McapLogger;

use crate::feed::LiveFeed;

#[test]
fn the_live_view_gets_every_period_whatever_the_files_level_and_the_same_messages() {
    let feed = LiveFeed::new(usize::MAX, 4);
    let viewer = feed.test_viewer(&[Channel::Tf, Channel::Generation]);
    let world = sim::World::new(sim::WorldConfig::default(), 4).unwrap();
    let link = LocalLink::new(world, false);
    let mut bytes = Vec::new();
    let logger = McapLogger::new(Cursor::new(&mut bytes), LocalGroundTruth::new(link.clone()))
        .unwrap()
        .with_detail(LogDetail::Summary)
        .with_live(Arc::new(feed.clone()));
    let mut learner = Learner::new(short_config(), None, link.clone(), link, logger, None).unwrap();
    learner.run().unwrap();
    drop(learner);
    let mut frames = Vec::new();
    feed.take_frames(viewer, &mut frames);
    let (times, messages): (Vec<_>, Vec<_>) = frames
        .into_iter()
        .partition(|frame| frame[0] == crate::protocol::TIME);
    let live: Vec<(u32, u64, serde_json::Value)> = messages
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
    // The queue was taken once, at the end: one time frame, at the learning's end, which is the last period's
    // time or, when the summary's time is past it, no more than one period later.
    let last_frame = full_frames.last().unwrap().0;
    let period_ns = sim::WorldConfig::default().timing.control_period_ns;
    assert_eq!(times.len(), 1, "one time frame per take");
    let end = u64::from_le_bytes(times[0][1..9].try_into().unwrap());
    assert!(
        end >= last_frame && end - last_frame <= period_ns,
        "the time frame at {end} ns, the last period at {last_frame} ns"
    );
}
