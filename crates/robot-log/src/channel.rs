//! The log's channels, each a topic with its schema: one list that the MCAP file registers and the live view
//! advertises, so the two carry the same topics with the same schemas.

use std::borrow::Cow;

use crate::schema::{
    ControlPeriodMessage, FRAME_TRANSFORMS_SCHEMA, GenerationMessage, LOG_SCHEMA,
    POSE_IN_FRAME_SCHEMA, RefitMessage, RunMessage, SCENE_UPDATE_SCHEMA, own_schema, schema_names,
    topics,
};

/// One channel of the log: a topic, with the schema of its messages (JSON Schema; the messages are JSON).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Channel {
    /// `/pitch`: the pitch drawn once.
    Pitch,
    /// `/bodies`: the robots' and the ball's bodies drawn once.
    Bodies,
    /// `/tf`: the true poses of every control period.
    Tf,
    /// `/monitor/robot`: the robot's pose as the monitor reported it.
    MonitorRobot,
    /// `/monitor/ball`: the ball as the monitor reported it.
    MonitorBall,
    /// `/log`: the learning's log lines.
    Log,
    /// `/learning/control_period`: what the robot sensed and decided in a control period.
    ControlPeriod,
    /// `/learning/run`: one scored run.
    Run,
    /// `/learning/generation`: one closed generation's statistics.
    Generation,
    /// `/learning/refit`: one refit of the calibrated learning's motion model.
    Refit,
}

impl Channel {
    /// Every channel, in the order both sinks register them.
    pub const ALL: [Channel; 10] = [
        Channel::Pitch,
        Channel::Bodies,
        Channel::Tf,
        Channel::MonitorRobot,
        Channel::MonitorBall,
        Channel::Log,
        Channel::ControlPeriod,
        Channel::Run,
        Channel::Generation,
        Channel::Refit,
    ];

    /// The channel's place in [`Channel::ALL`].
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The channel's topic.
    #[must_use]
    pub fn topic(self) -> &'static str {
        match self {
            Channel::Pitch => topics::PITCH,
            Channel::Bodies => topics::BODIES,
            Channel::Tf => topics::TF,
            Channel::MonitorRobot => topics::MONITOR_ROBOT,
            Channel::MonitorBall => topics::MONITOR_BALL,
            Channel::Log => topics::LOG,
            Channel::ControlPeriod => topics::CONTROL_PERIOD,
            Channel::Run => topics::RUN,
            Channel::Generation => topics::GENERATION,
            Channel::Refit => topics::REFIT,
        }
    }

    /// The name of the channel's schema.
    #[must_use]
    pub fn schema_name(self) -> &'static str {
        match self {
            Channel::Pitch | Channel::Bodies => schema_names::SCENE_UPDATE,
            Channel::Tf => schema_names::FRAME_TRANSFORMS,
            Channel::MonitorRobot | Channel::MonitorBall => schema_names::POSE_IN_FRAME,
            Channel::Log => schema_names::LOG,
            Channel::ControlPeriod => schema_names::CONTROL_PERIOD,
            Channel::Run => schema_names::RUN,
            Channel::Generation => schema_names::GENERATION,
            Channel::Refit => schema_names::REFIT,
        }
    }

    /// The channel's JSON Schema, as text.
    #[must_use]
    pub fn schema(self) -> Cow<'static, str> {
        match self {
            Channel::Pitch | Channel::Bodies => Cow::Borrowed(SCENE_UPDATE_SCHEMA),
            Channel::Tf => Cow::Borrowed(FRAME_TRANSFORMS_SCHEMA),
            Channel::MonitorRobot | Channel::MonitorBall => Cow::Borrowed(POSE_IN_FRAME_SCHEMA),
            Channel::Log => Cow::Borrowed(LOG_SCHEMA),
            Channel::ControlPeriod => Cow::Owned(own_schema::<ControlPeriodMessage>()),
            Channel::Run => Cow::Owned(own_schema::<RunMessage>()),
            Channel::Generation => Cow::Owned(own_schema::<GenerationMessage>()),
            Channel::Refit => Cow::Owned(own_schema::<RefitMessage>()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_channel_has_its_own_topic_and_a_schema_that_parses() {
        for (i, channel) in Channel::ALL.into_iter().enumerate() {
            assert_eq!(channel.index(), i);
            let same_topic = Channel::ALL.iter().filter(|c| c.topic() == channel.topic());
            assert_eq!(same_topic.count(), 1, "{}", channel.topic());
            let schema: serde_json::Value = serde_json::from_str(&channel.schema()).unwrap();
            assert_eq!(schema["type"], "object", "{}", channel.topic());
        }
    }

    #[test]
    fn the_foxglove_layout_names_only_channels_the_file_and_the_live_view_carry() {
        let layout: serde_json::Value =
            serde_json::from_str(include_str!("../foxglove/layout.json")).unwrap();
        // Both sinks register `Channel::ALL`, so the layout works on the file and live alike.
        let known = Channel::ALL.map(Channel::topic);
        let mut named = Vec::new();
        for panel in layout["configById"].as_object().unwrap().values() {
            if let Some(topics) = panel["topics"].as_object() {
                named.extend(topics.keys().cloned());
            }
            let x_axis = panel.get("xAxisPath").into_iter();
            for path in panel["paths"]
                .as_array()
                .into_iter()
                .flatten()
                .chain(x_axis)
            {
                let value = path["value"].as_str().unwrap();
                named.push(value[..value.find(['{', '.']).unwrap()].to_owned());
            }
            for key in ["topicToRender", "topicPath"] {
                if let Some(topic) = panel[key].as_str() {
                    named.push(topic.to_owned());
                }
            }
        }
        assert!(named.len() >= 10);
        for topic in named {
            assert!(
                known.contains(&topic.as_str()),
                "{topic} is not a topic of the log"
            );
        }
    }
}
