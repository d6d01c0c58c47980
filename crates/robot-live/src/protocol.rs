//! The Foxglove WebSocket protocol (`foxglove.websocket.v1`), the part a viewer of a learning needs: the server's
//! `serverInfo`, `advertise` and `status` (JSON text frames), its message data (binary frames: opcode 1, the
//! subscription id, the log time, the payload) and its time (opcode 2, the server's clock), and the client's
//! `subscribe` and `unsubscribe`.

use serde::{Deserialize, Serialize};

use robot_log::channel::Channel;

/// The WebSocket subprotocol a Foxglove viewer asks for.
pub const SUBPROTOCOL: &str = "foxglove.websocket.v1";

/// The opcode of a binary message-data frame.
pub(crate) const MESSAGE_DATA: u8 = 1;

/// The bytes of a message-data frame before its payload: opcode, subscription id, log time.
pub(crate) const MESSAGE_DATA_HEADER: usize = 1 + 4 + 8;

/// The opcode of a binary time frame.
pub(crate) const TIME: u8 = 2;

/// The capability `serverInfo` offers: the server publishes time frames, so a viewer runs on the learning's
/// clock (the log time of its messages, simulated time) rather than on its own wall clock.
pub(crate) const TIME_CAPABILITY: &str = "time";

/// A channel id as the live view advertises it: the channel's place in [`Channel::ALL`], from 1.
#[must_use]
pub fn channel_id(channel: Channel) -> u32 {
    channel.index() as u32 + 1
}

/// The channel that `id` names, if any.
pub(crate) fn channel_of_id(id: u32) -> Option<Channel> {
    let index = usize::try_from(id.checked_sub(1)?).ok()?;
    Channel::ALL.get(index).copied()
}

/// The `serverInfo` frame of the learning `session_id`: the only optional capability offered is
/// [`TIME_CAPABILITY`] (the viewer only subscribes; it sets no parameter and calls no service).
pub(crate) fn server_info(session_id: &str) -> String {
    serde_json::json!({
        "op": "serverInfo",
        "name": concat!("robot-client ", env!("CARGO_PKG_VERSION")),
        "capabilities": [TIME_CAPABILITY],
        "supportedEncodings": [],
        "metadata": {},
        "sessionId": session_id,
    })
    .to_string()
}

/// The `advertise` frame of every channel, with its topic, its JSON encoding and its JSON Schema.
pub(crate) fn advertise() -> String {
    let channels: Vec<serde_json::Value> = Channel::ALL
        .into_iter()
        .map(|channel| {
            serde_json::json!({
                "id": channel_id(channel),
                "topic": channel.topic(),
                "encoding": "json",
                "schemaName": channel.schema_name(),
                "schema": channel.schema(),
                "schemaEncoding": "jsonschema",
            })
        })
        .collect();
    serde_json::json!({ "op": "advertise", "channels": channels }).to_string()
}

/// How serious a `status` frame is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StatusLevel {
    /// Something went wrong on the viewer's side (a request the server cannot honour, messages dropped).
    Warning = 1,
    /// The viewer's request was refused.
    Error = 2,
}

/// A `status` frame.
pub(crate) fn status(level: StatusLevel, message: &str) -> String {
    serde_json::json!({ "op": "status", "level": level as u8, "message": message }).to_string()
}

/// The binary frame of one message for subscription `subscription`, logged at `time_ns`.
pub(crate) fn message_data(subscription: u32, time_ns: u64, payload: &[u8]) -> Vec<u8> {
    let mut frame = Vec::with_capacity(MESSAGE_DATA_HEADER + payload.len());
    frame.push(MESSAGE_DATA);
    frame.extend_from_slice(&subscription.to_le_bytes());
    frame.extend_from_slice(&time_ns.to_le_bytes());
    frame.extend_from_slice(payload);
    frame
}

/// The binary time frame that sets a viewer's clock to `time_ns`: opcode, then the time (little-endian).
pub(crate) fn time(time_ns: u64) -> Vec<u8> {
    let mut frame = Vec::with_capacity(1 + 8);
    frame.push(TIME);
    frame.extend_from_slice(&time_ns.to_le_bytes());
    frame
}

/// One subscription a viewer asks for: its own id for it, and the channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub(crate) struct Subscription {
    /// The viewer's id of the subscription, which every message-data frame of it carries.
    pub(crate) id: u32,
    /// The advertised channel.
    pub(crate) channel_id: u32,
}

/// What a viewer sends that the live view understands.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
#[serde(tag = "op", rename_all = "camelCase")]
pub(crate) enum ClientOp {
    /// Start receiving channels.
    Subscribe {
        /// The subscriptions.
        subscriptions: Vec<Subscription>,
    },
    /// Stop receiving subscriptions.
    #[serde(rename_all = "camelCase")]
    Unsubscribe {
        /// The ids of the subscriptions to end.
        subscription_ids: Vec<u32>,
    },
}

/// Parses a viewer's text frame; `Err` says why it is not understood (an op the live view does not offer, or
/// JSON that is not a request at all), for a `status` back.
pub(crate) fn parse_client_op(text: &str) -> Result<ClientOp, String> {
    match serde_json::from_str::<ClientOp>(text) {
        Ok(op) => Ok(op),
        Err(error) => {
            let op = serde_json::from_str::<serde_json::Value>(text)
                .ok()
                .and_then(|value| value.get("op")?.as_str().map(str::to_owned));
            Err(match op {
                Some(op) if op != "subscribe" && op != "unsubscribe" => {
                    format!("`{op}` is not offered by this server (only subscribe and unsubscribe)")
                }
                _ => format!("a request the server cannot read: {error}"),
            })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn channel_ids_name_every_channel_and_nothing_else() {
        for channel in Channel::ALL {
            assert_eq!(channel_of_id(channel_id(channel)), Some(channel));
        }
        assert_eq!(channel_of_id(0), None);
        assert_eq!(channel_of_id(Channel::ALL.len() as u32 + 1), None);
        assert_eq!(channel_of_id(u32::MAX), None);
    }

    #[test]
    fn a_message_data_frame_is_opcode_subscription_time_payload() {
        let frame = message_data(7, 0x0102_0304_0506_0708, b"{}");
        assert_eq!(
            frame,
            [1, 7, 0, 0, 0, 8, 7, 6, 5, 4, 3, 2, 1, b'{', b'}'].to_vec()
        );
    }

    #[test]
    fn a_time_frame_is_opcode_and_time() {
        assert_eq!(
            time(0x0102_0304_0506_0708),
            [2, 8, 7, 6, 5, 4, 3, 2, 1].to_vec()
        );
    }

    #[test]
    fn the_server_info_offers_time_and_names_the_session() {
        let info: serde_json::Value = serde_json::from_str(&server_info("learning-7")).unwrap();
        assert_eq!(info["op"], "serverInfo");
        assert_eq!(info["capabilities"], serde_json::json!(["time"]));
        assert_eq!(info["sessionId"], "learning-7");
    }

    #[test]
    fn the_advertisement_lists_every_channel_with_its_schema() {
        let advertise: serde_json::Value = serde_json::from_str(&advertise()).unwrap();
        assert_eq!(advertise["op"], "advertise");
        let channels = advertise["channels"].as_array().unwrap();
        assert_eq!(channels.len(), Channel::ALL.len());
        for (channel, advertised) in Channel::ALL.into_iter().zip(channels) {
            assert_eq!(advertised["topic"], channel.topic());
            assert_eq!(advertised["schemaEncoding"], "jsonschema");
            let schema: serde_json::Value =
                serde_json::from_str(advertised["schema"].as_str().unwrap()).unwrap();
            assert_eq!(schema["type"], "object");
        }
    }

    #[test]
    fn requests_parse_and_the_rest_is_refused_by_name() {
        assert_eq!(
            parse_client_op(r#"{"op":"subscribe","subscriptions":[{"id":3,"channelId":2}]}"#),
            Ok(ClientOp::Subscribe {
                subscriptions: vec![Subscription {
                    id: 3,
                    channel_id: 2
                }]
            })
        );
        assert_eq!(
            parse_client_op(r#"{"op":"unsubscribe","subscriptionIds":[3]}"#),
            Ok(ClientOp::Unsubscribe {
                subscription_ids: vec![3]
            })
        );
        let refused = parse_client_op(r#"{"op":"advertise","channels":[]}"#).unwrap_err();
        assert!(refused.contains("`advertise` is not offered"), "{refused}");
        let refused = parse_client_op(r#"{"op":"subscribe"}"#).unwrap_err();
        assert!(refused.contains("cannot read"), "{refused}");
        assert!(parse_client_op("not json").is_err());
    }
}
