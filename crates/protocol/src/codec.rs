//! The framing: a line of text into a [`RequestFrame`] (or a [`DecodeFailure`] naming what is wrong, with the id
//! when one could be read), any frame into a line.

use serde::Serialize;

use crate::request::{Request, RequestFrame};
use crate::response::ErrorCode;

/// The default largest frame, in bytes, that either side accepts (a line longer than this closes the connection).
pub const DEFAULT_MAX_FRAME_BYTES: usize = 64 * 1024;

/// Why a line could not be decoded as a request, with the id when one could still be read.
///
/// The crate's one error: every failure carries the same three facts, which the server's error reply repeats.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
#[non_exhaustive]
pub struct DecodeFailure {
    /// The request's id, if the line was an object with a valid id.
    pub id: Option<u64>,
    /// `Malformed` or `BadRequest`.
    pub code: ErrorCode,
    /// What is wrong.
    pub message: String,
}

/// Decodes one line as a request frame.
///
/// The id is read first, so that a request of the wrong shape still gets an error reply carrying its id.
///
/// # Errors
///
/// A [`DecodeFailure`] naming the problem: not JSON, not an object, a missing or non-integer id, an unknown type,
/// a missing, unknown or mistyped field.
pub fn decode_request(line: &str) -> Result<RequestFrame, DecodeFailure> {
    let value: serde_json::Value = serde_json::from_str(line).map_err(|error| DecodeFailure {
        id: None,
        code: ErrorCode::Malformed,
        message: format!("not valid JSON: {error}"),
    })?;
    let serde_json::Value::Object(mut object) = value else {
        return Err(DecodeFailure {
            id: None,
            code: ErrorCode::Malformed,
            message: "a frame must be a JSON object".to_owned(),
        });
    };
    let bad_id = |message: String| DecodeFailure {
        id: None,
        code: ErrorCode::BadRequest,
        message,
    };
    let id = match object.remove("id") {
        Some(serde_json::Value::Number(number)) => number
            .as_u64()
            .ok_or_else(|| bad_id(format!("`id` must be a non-negative integer, got {number}")))?,
        Some(other) => {
            return Err(bad_id(format!(
                "`id` must be a non-negative integer, got {other}"
            )));
        }
        None => return Err(bad_id("missing field `id`".to_owned())),
    };
    // serde's `deny_unknown_fields` does not reach the variants without fields of a tagged enum.
    let extra = object.keys().find(|key| *key != "type").cloned();
    let request: Request =
        serde_json::from_value(serde_json::Value::Object(object)).map_err(|error| {
            DecodeFailure {
                id: Some(id),
                code: ErrorCode::BadRequest,
                message: error.to_string(),
            }
        })?;
    if let Some(field) = extra
        && request.takes_no_fields()
    {
        return Err(DecodeFailure {
            id: Some(id),
            code: ErrorCode::BadRequest,
            message: format!(
                "unknown field `{field}`: `{}` takes no fields",
                request.kind()
            ),
        });
    }
    Ok(RequestFrame { id, request })
}

/// Encodes a frame as one line of JSON, without the newline.
pub fn encode<T: Serialize>(frame: &T) -> String {
    // Our frames hold only maps with string keys and finite numbers, which serde_json always encodes.
    serde_json::to_string(frame).unwrap_or_else(|error| {
        format!(r#"{{"id":null,"type":"error","code":"malformed","message":"unencodable frame: {error}"}}"#)
    })
}

#[cfg(test)]
mod tests {
    use nalgebra::Point2;
    use sim::WalkingCommand;

    use super::*;
    use crate::request::Role;
    use crate::response::{Response, ResponseFrame};

    fn check_bad(line: &str, expected_id: Option<u64>, expected_code: ErrorCode, needle: &str) {
        let failure = decode_request(line).expect_err(line);
        assert_eq!(failure.id, expected_id, "{line}");
        assert_eq!(failure.code, expected_code, "{line}");
        assert!(
            failure.message.contains(needle),
            "{line}: {}",
            failure.message
        );
    }

    #[test]
    fn well_formed_requests_decode() {
        let frame = decode_request(r#"{"id":7,"type":"walk","command":"left_turn"}"#).unwrap();
        assert_eq!(frame.id, 7);
        assert_eq!(
            frame.request,
            Request::Walk {
                command: WalkingCommand::LeftTurn
            }
        );
        let frame =
            decode_request(r#"{"type":"hello","id":1,"version":1,"role":"observer"}"#).unwrap();
        assert_eq!(
            frame.request,
            Request::Hello {
                version: 1,
                role: Role::Observer,
                token: None,
                robot: None
            }
        );
        assert_eq!(
            decode_request(r#"{"id":2,"type":"ping"}"#).unwrap().request,
            Request::Ping
        );
    }

    #[test]
    fn bad_requests_name_the_problem() {
        check_bad("{not json", None, ErrorCode::Malformed, "not valid JSON");
        check_bad("[1,2]", None, ErrorCode::Malformed, "JSON object");
        check_bad(r#"{"type":"ping"}"#, None, ErrorCode::BadRequest, "`id`");
        check_bad(
            r#"{"id":-1,"type":"ping"}"#,
            None,
            ErrorCode::BadRequest,
            "`id`",
        );
        check_bad(
            r#"{"id":"x","type":"ping"}"#,
            None,
            ErrorCode::BadRequest,
            "`id`",
        );
        check_bad(
            r#"{"id":3,"type":"fly"}"#,
            Some(3),
            ErrorCode::BadRequest,
            "fly",
        );
        check_bad(
            r#"{"id":4,"type":"walk"}"#,
            Some(4),
            ErrorCode::BadRequest,
            "command",
        );
        check_bad(
            r#"{"id":5,"type":"walk","command":"jump"}"#,
            Some(5),
            ErrorCode::BadRequest,
            "jump",
        );
        check_bad(
            r#"{"id":6,"type":"subscribe","every_steps":"often"}"#,
            Some(6),
            ErrorCode::BadRequest,
            "invalid type",
        );
        check_bad(
            r#"{"id":8,"type":"walk","command":"stop","speed":3}"#,
            Some(8),
            ErrorCode::BadRequest,
            "speed",
        );
        check_bad(
            r#"{"id":10,"type":"ping","extra":true}"#,
            Some(10),
            ErrorCode::BadRequest,
            "`extra`",
        );
        check_bad(
            r#"{"id":9,"type":"place_ball","position":[1e999,0]}"#,
            None,
            ErrorCode::Malformed,
            "not valid JSON",
        );
    }

    #[test]
    fn frames_round_trip() {
        let frame = RequestFrame {
            id: 11,
            request: Request::PlaceBall {
                position: Point2::new(10.0, -20.5),
            },
        };
        assert_eq!(decode_request(&encode(&frame)).unwrap(), frame);
        let reply = ResponseFrame {
            id: Some(3),
            response: Response::Pong {
                step: 4,
                time_ns: 400_000_000,
            },
        };
        let decoded: ResponseFrame = serde_json::from_str(&encode(&reply)).unwrap();
        assert_eq!(decoded, reply);
        let push = ResponseFrame {
            id: None,
            response: Response::Error {
                code: ErrorCode::IdleTimeout,
                message: "idle".into(),
            },
        };
        assert_eq!(
            encode(&push),
            r#"{"id":null,"type":"error","code":"idle_timeout","message":"idle"}"#
        );
    }
}
