//! The Foxglove WebSocket protocol (`foxglove.websocket.v1`), the part a viewer of a learning needs: the server's
//! `serverInfo`, `advertise`, `status` and `parameterValues` (JSON text frames), its message data (binary frames:
//! opcode 1, the subscription id, the log time, the payload) and its time (opcode 2, the server's clock), and the
//! client's `subscribe` and `unsubscribe`, and, when the server takes the learning's controls, `getParameters`,
//! `setParameters`, `subscribeParameterUpdates` and `unsubscribeParameterUpdates`.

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

/// The capabilities a server that takes the learning's controls offers besides [`TIME_CAPABILITY`]: a viewer gets
/// and sets the controls as parameters, and subscribes to their changes.
pub(crate) const PARAMETER_CAPABILITIES: [&str; 2] = ["parameters", "parametersSubscribe"];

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

/// The `serverInfo` frame of the learning `session_id`: the optional capabilities offered are
/// [`TIME_CAPABILITY`] and, when the server takes the learning's controls (`controlled`),
/// [`PARAMETER_CAPABILITIES`] (no service, no publishing by the viewer).
pub(crate) fn server_info(session_id: &str, controlled: bool) -> String {
    let mut capabilities = vec![TIME_CAPABILITY];
    if controlled {
        capabilities.extend(PARAMETER_CAPABILITIES);
    }
    serde_json::json!({
        "op": "serverInfo",
        "name": concat!("robot-client ", env!("CARGO_PKG_VERSION")),
        "capabilities": capabilities,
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
    /// A request answered in part (a `getParameters` naming parameters that do not exist).
    Warning = 1,
    /// The viewer's request was refused.
    Error = 2,
}

/// A `status` frame.
pub(crate) fn status(level: StatusLevel, message: &str) -> String {
    serde_json::json!({ "op": "status", "level": level as u8, "message": message }).to_string()
}

/// A `parameterValues` frame of `parameters` (each `{name, value, type?}`), with the `id` of the request it
/// answers, if any.
pub(crate) fn parameter_values(parameters: &[serde_json::Value], id: Option<&str>) -> String {
    let mut frame = serde_json::json!({ "op": "parameterValues", "parameters": parameters });
    if let Some(id) = id {
        frame["id"] = id.into();
    }
    frame.to_string()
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

/// One parameter of a `setParameters` request, as sent: its name, its value (none: unset it) and its type, if
/// given. The value is checked against the parameter (`parameters.rs`), not here.
#[derive(Debug, Clone, PartialEq, Eq, Deserialize)]
pub(crate) struct ParameterSetting {
    /// The parameter's name.
    pub(crate) name: String,
    /// The value asked for; absent asks for the parameter to be unset.
    #[serde(default)]
    pub(crate) value: Option<serde_json::Value>,
    /// `byte_array`, `float64` or `float64_array`, if given.
    #[serde(default, rename = "type")]
    pub(crate) kind: Option<String>,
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
    /// The values of parameters (all of them when none is named).
    #[serde(rename_all = "camelCase")]
    GetParameters {
        /// The parameters asked for.
        #[serde(default)]
        parameter_names: Vec<String>,
        /// The request's id, which the `parameterValues` answer carries.
        #[serde(default)]
        id: Option<String>,
    },
    /// Set parameters.
    SetParameters {
        /// The parameters and their new values.
        parameters: Vec<ParameterSetting>,
        /// The request's id: when given, a `parameterValues` with it answers (the values after the request).
        #[serde(default)]
        id: Option<String>,
    },
    /// Hear of every change of parameters (all of them when none is named).
    #[serde(rename_all = "camelCase")]
    SubscribeParameterUpdates {
        /// The parameters.
        #[serde(default)]
        parameter_names: Vec<String>,
    },
    /// Hear no more of parameters' changes (of any when none is named).
    #[serde(rename_all = "camelCase")]
    UnsubscribeParameterUpdates {
        /// The parameters.
        #[serde(default)]
        parameter_names: Vec<String>,
    },
}

impl ClientOp {
    /// Whether the op is one of the parameters capabilities', which a server without the learning's controls
    /// does not offer.
    pub(crate) fn is_about_parameters(&self) -> bool {
        matches!(
            self,
            ClientOp::GetParameters { .. }
                | ClientOp::SetParameters { .. }
                | ClientOp::SubscribeParameterUpdates { .. }
                | ClientOp::UnsubscribeParameterUpdates { .. }
        )
    }

    /// The op's name on the wire.
    pub(crate) fn name(&self) -> &'static str {
        match self {
            ClientOp::Subscribe { .. } => "subscribe",
            ClientOp::Unsubscribe { .. } => "unsubscribe",
            ClientOp::GetParameters { .. } => "getParameters",
            ClientOp::SetParameters { .. } => "setParameters",
            ClientOp::SubscribeParameterUpdates { .. } => "subscribeParameterUpdates",
            ClientOp::UnsubscribeParameterUpdates { .. } => "unsubscribeParameterUpdates",
        }
    }
}

/// The ops a server offers: those of [`ClientOp`], the parameters' only when it takes the learning's controls.
pub(crate) fn offered_ops(controlled: bool) -> &'static str {
    if controlled {
        "subscribe, unsubscribe, getParameters, setParameters, subscribeParameterUpdates and \
         unsubscribeParameterUpdates"
    } else {
        "subscribe and unsubscribe"
    }
}

/// Parses a viewer's text frame for a server that takes the learning's controls (`controlled`) or not; `Err`
/// says why it is not understood (an op the live view does not offer, or JSON that is not a request at all), for
/// a `status` back.
pub(crate) fn parse_client_op(text: &str, controlled: bool) -> Result<ClientOp, String> {
    let not_offered = |op: &str| {
        format!(
            "`{op}` is not offered by this server (only {})",
            offered_ops(controlled)
        )
    };
    match serde_json::from_str::<ClientOp>(text) {
        Ok(op) if op.is_about_parameters() && !controlled => Err(not_offered(op.name())),
        Ok(op) => Ok(op),
        Err(error) => {
            let op = serde_json::from_str::<serde_json::Value>(text)
                .ok()
                .and_then(|value| value.get("op")?.as_str().map(str::to_owned));
            let known = [
                "subscribe",
                "unsubscribe",
                "getParameters",
                "setParameters",
                "subscribeParameterUpdates",
                "unsubscribeParameterUpdates",
            ];
            Err(match op {
                Some(op) if !known.contains(&op.as_str()) => not_offered(&op),
                Some(op) if !controlled && known[2..].contains(&op.as_str()) => not_offered(&op),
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
        let info: serde_json::Value =
            serde_json::from_str(&server_info("learning-7", false)).unwrap();
        assert_eq!(info["op"], "serverInfo");
        assert_eq!(info["capabilities"], serde_json::json!(["time"]));
        assert_eq!(info["sessionId"], "learning-7");
        let info: serde_json::Value =
            serde_json::from_str(&server_info("learning-7", true)).unwrap();
        assert_eq!(
            info["capabilities"],
            serde_json::json!(["time", "parameters", "parametersSubscribe"])
        );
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
            parse_client_op(
                r#"{"op":"subscribe","subscriptions":[{"id":3,"channelId":2}]}"#,
                false
            ),
            Ok(ClientOp::Subscribe {
                subscriptions: vec![Subscription {
                    id: 3,
                    channel_id: 2
                }]
            })
        );
        assert_eq!(
            parse_client_op(r#"{"op":"unsubscribe","subscriptionIds":[3]}"#, false),
            Ok(ClientOp::Unsubscribe {
                subscription_ids: vec![3]
            })
        );
        let refused = parse_client_op(r#"{"op":"advertise","channels":[]}"#, true).unwrap_err();
        assert!(refused.contains("`advertise` is not offered"), "{refused}");
        let refused = parse_client_op(r#"{"op":"subscribe"}"#, false).unwrap_err();
        assert!(refused.contains("cannot read"), "{refused}");
        assert!(parse_client_op("not json", true).is_err());
        assert!(parse_client_op("[]", true).is_err());
    }

    #[test]
    fn the_parameter_ops_parse_only_for_a_server_with_controls() {
        let get = r#"{"op":"getParameters","parameterNames":["paused"],"id":"g"}"#;
        assert_eq!(
            parse_client_op(get, true),
            Ok(ClientOp::GetParameters {
                parameter_names: vec!["paused".into()],
                id: Some("g".into())
            })
        );
        let refused = parse_client_op(get, false).unwrap_err();
        assert!(
            refused.contains("`getParameters` is not offered"),
            "{refused}"
        );
        let set = r#"{"op":"setParameters","parameters":[{"name":"pace","value":2,"type":"float64"},{"name":"x"}]}"#;
        assert_eq!(
            parse_client_op(set, true),
            Ok(ClientOp::SetParameters {
                parameters: vec![
                    ParameterSetting {
                        name: "pace".into(),
                        value: Some(2.into()),
                        kind: Some("float64".into())
                    },
                    ParameterSetting {
                        name: "x".into(),
                        value: None,
                        kind: None
                    }
                ],
                id: None
            })
        );
        assert_eq!(
            parse_client_op(r#"{"op":"subscribeParameterUpdates"}"#, true),
            Ok(ClientOp::SubscribeParameterUpdates {
                parameter_names: Vec::new()
            })
        );
        let refused = parse_client_op(
            r#"{"op":"setParameters","parameters":{"paused":true}}"#,
            true,
        )
        .unwrap_err();
        assert!(refused.contains("cannot read"), "{refused}");
        let refused = parse_client_op(
            r#"{"op":"setParameters","parameters":{"paused":true}}"#,
            false,
        )
        .unwrap_err();
        assert!(refused.contains("not offered"), "{refused}");
        let values: serde_json::Value = serde_json::from_str(&parameter_values(
            &[serde_json::json!({"name": "paused", "value": true})],
            Some("r"),
        ))
        .unwrap();
        assert_eq!(values["op"], "parameterValues");
        assert_eq!(values["id"], "r");
        assert_eq!(values["parameters"][0]["value"], true);
    }
}
