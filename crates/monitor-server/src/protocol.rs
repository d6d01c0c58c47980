//! The wire protocol: every message a client and the monitor exchange, and how a line of text becomes one.
//!
//! Frames are single lines of JSON (see `PROTOCOL.md`). Requests carry an `id` that the reply echoes; frames the
//! server pushes on its own (events, subscribed positions) carry `"id": null`. This module is shared by the server
//! and by clients, so both sides agree on the shapes by construction.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};
use sim::{OnboardReadings, OverheadObservation, Pitch, Pose, RobotId, WalkingCommand, WorldEvent};

/// The protocol version this build speaks; a `hello` naming another version is refused.
pub const PROTOCOL_VERSION: u32 = 1;

/// The default largest frame, in bytes, that either side accepts (a line longer than this closes the connection).
pub const DEFAULT_MAX_FRAME_BYTES: usize = 64 * 1024;

/// What a client is: a robot owns one body and takes part in the clock; an observer only watches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// A robot: owns one simulated body, sends walking commands, reads its onboard sensors.
    Robot,
    /// An observer: reads positions and subscribes to them; commands no body.
    Observer,
}

/// A request from a client, without its id.
///
/// The three services are kept apart: the session (`hello`, `ping`, `bye`), the monitor (`positions`,
/// `subscribe`, `unsubscribe`), and, in simulation only, the body (`walk`, `readings`) and placement
/// (`place_robot`, `place_ball`). A real robot keeps its body local and uses only the first two.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Request {
    /// Opens the session; must be the first request.
    Hello {
        /// The protocol version the client speaks.
        version: u32,
        /// Robot or observer.
        role: Role,
        /// The shared token, required when the server listens beyond loopback.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        token: Option<String>,
        /// The body a robot asks for (to reclaim its own after a reconnect); any free one when absent.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        robot: Option<RobotId>,
    },
    /// Asks for the current step, to check the connection is alive.
    Ping,
    /// Asks the monitor where every robot and the ball are (the overhead camera's latest frame).
    Positions,
    /// Asks the monitor to push positions after every `every_steps` control periods.
    Subscribe {
        /// How many control periods between pushes (at least 1).
        every_steps: u32,
        /// Simulation only: add the world's ground truth to each push (for logging and viewers, never for
        /// learning). Observers only.
        #[serde(default, skip_serializing_if = "std::ops::Not::not")]
        truth: bool,
        /// Write the pushes this many at a time (1 to [`MAX_BATCH`], default 1): they (and the events) are held
        /// back and written with the push of every step that is a multiple of `every_steps × batch`, so a reader
        /// that is not in a hurry, such as a logger, is woken once per batch. Any request of the client first
        /// writes what is held back, so a `ping` answered means every push before it has arrived.
        #[serde(default = "one", skip_serializing_if = "is_one")]
        batch: u32,
    },
    /// Stops a subscription.
    Unsubscribe,
    /// Body: the walking command for the next control period; answered once the world has executed it.
    Walk {
        /// The walking command.
        command: WalkingCommand,
    },
    /// Body: the robot's onboard readings for the current control period.
    Readings,
    /// Placement: puts a robot at a pose (a robot may place only its own body).
    PlaceRobot {
        /// The body to move.
        robot: RobotId,
        /// Its new pose (mm, rad).
        pose: Pose,
    },
    /// Placement: puts the ball at a position (mm), at rest.
    PlaceBall {
        /// The ball's new position.
        position: Point2<f64>,
    },
    /// Closes the session cleanly.
    Bye,
}

impl Request {
    /// Whether the request has no fields but its type.
    fn takes_no_fields(&self) -> bool {
        matches!(
            self,
            Request::Ping
                | Request::Positions
                | Request::Unsubscribe
                | Request::Readings
                | Request::Bye
        )
    }

    /// The request's `type` on the wire, for logs and error messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Request::Hello { .. } => "hello",
            Request::Ping => "ping",
            Request::Positions => "positions",
            Request::Subscribe { .. } => "subscribe",
            Request::Unsubscribe => "unsubscribe",
            Request::Walk { .. } => "walk",
            Request::Readings => "readings",
            Request::PlaceRobot { .. } => "place_robot",
            Request::PlaceBall { .. } => "place_ball",
            Request::Bye => "bye",
        }
    }
}

/// The largest `batch` a subscription may ask for.
pub const MAX_BATCH: u32 = 256;

fn one() -> u32 {
    1
}

/// `skip_serializing_if` passes a reference.
fn is_one(value: &u32) -> bool {
    *value == 1
}

/// A request with the id its reply will echo.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RequestFrame {
    /// Chosen by the client; echoed in the reply.
    pub id: u64,
    /// The request itself.
    #[serde(flatten)]
    pub request: Request,
}

/// How the world's clock runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum ClockMode {
    /// The world advances one control period when every connected robot has sent its walking command.
    Lockstep,
    /// The world advances on a timer; `speed` 1.0 is real time, 10.0 ten times faster.
    RealTime {
        /// Simulated seconds per wall second.
        speed: f64,
    },
}

/// The facts of a session, sent in the `welcome` reply.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SessionFacts {
    /// The body this robot owns; `None` for an observer.
    pub robot: Option<RobotId>,
    /// How many bodies the world has.
    pub robot_count: usize,
    /// The pitch geometry, landmarks included.
    pub pitch: Pitch,
    /// The control period in nanoseconds.
    pub control_period_ns: u64,
    /// Lockstep or real time.
    pub clock: ClockMode,
    /// The world's step when the session opened.
    pub step: u64,
    /// Whether placement requests are allowed.
    pub placement_allowed: bool,
}

/// Where everything really is (simulation only): what the overhead camera would see without noise or misses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroundTruth {
    /// Every robot's true pose, by robot id.
    pub robots: Vec<Pose>,
    /// The ball's true position.
    pub ball: Point2<f64>,
}

/// Why a request failed; stable snake_case codes a program can match on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ErrorCode {
    /// The line was not JSON, or not a JSON object.
    Malformed,
    /// Valid JSON of the wrong shape: unknown type, missing or unknown field, wrong type, bad id.
    BadRequest,
    /// The `hello` named another protocol version; the server closes.
    VersionMismatch,
    /// The token was missing or wrong; the server closes.
    Unauthorized,
    /// The request came out of order (anything before `hello`, or a second `hello`).
    OutOfOrder,
    /// The client's role or the server's settings do not allow this request.
    Forbidden,
    /// The robot asked for is taken, or every body is taken.
    NoBody,
    /// A value was out of range (placement outside the pitch, `every_steps` 0, `batch` 0 or above [`MAX_BATCH`]).
    OutOfRange,
    /// A frame was longer than the server accepts; the server closes.
    FrameTooLarge,
    /// Nothing arrived for too long; the server closes.
    IdleTimeout,
    /// The server is shutting down.
    ShuttingDown,
}

/// A message from the server, without its id.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
pub enum Response {
    /// The answer to `hello`.
    Welcome {
        /// The protocol version the server speaks.
        version: u32,
        /// The server program and its version.
        server: String,
        /// The session's facts.
        session: SessionFacts,
    },
    /// The answer to `ping`.
    Pong {
        /// The world's current step.
        step: u64,
        /// The world's current time in nanoseconds.
        time_ns: u64,
    },
    /// The overhead camera's latest frame: the answer to `positions`, and the subscription's pushes.
    Positions {
        /// Every robot's pose and the ball's position, each possibly missed this frame.
        observation: OverheadObservation,
        /// The world's ground truth at the same step, in pushes of a subscription that asked for it.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        truth: Option<GroundTruth>,
    },
    /// The answer to `subscribe`.
    Subscribed {
        /// The period of the pushes, in control periods.
        every_steps: u32,
    },
    /// The answer to `unsubscribe`.
    Unsubscribed,
    /// The answer to `walk`: the world has executed the command for one control period.
    ///
    /// It carries the body's onboard readings after that period, so a robot's control loop needs one round trip
    /// per period.
    Walked {
        /// The world's step after the period.
        step: u64,
        /// The world's time after the period, in nanoseconds.
        time_ns: u64,
        /// The body's onboard readings after the period.
        readings: OnboardReadings,
    },
    /// The answer to `readings`.
    Readings {
        /// The step the readings belong to.
        step: u64,
        /// The robot's onboard sensors.
        readings: OnboardReadings,
    },
    /// The answer to a placement.
    Placed {
        /// The step at which the placement took effect.
        step: u64,
    },
    /// Something happened in the world (pushed to every client, before the `walked` replies of its step).
    Event {
        /// The step after which it happened.
        step: u64,
        /// The world's time after that step, in nanoseconds.
        time_ns: u64,
        /// What happened.
        event: WorldEvent,
    },
    /// A request failed; the connection stays open unless the code says it closes.
    Error {
        /// A stable code.
        code: ErrorCode,
        /// What is wrong, for a person.
        message: String,
    },
    /// The answer to `bye`; the server closes after it.
    Goodbye,
}

/// A server message with the id of the request it answers, `None` for pushes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ResponseFrame {
    /// The id of the request answered; `None` for frames the server pushes on its own.
    pub id: Option<u64>,
    /// The message.
    #[serde(flatten)]
    pub response: Response,
}

/// Why a line could not be decoded as a request, with the id when one could still be read.
#[derive(Debug, Clone, PartialEq)]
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
    use super::*;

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
