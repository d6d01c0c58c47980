//! What the server answers or pushes: the [`Response`]s, the [`ResponseFrame`] that carries one with the id it
//! answers, and the values only responses hold ([`SessionFacts`], [`ClockMode`], [`GroundTruth`], [`ErrorCode`]).

use nalgebra::Point2;
use serde::{Deserialize, Serialize};
use sim::{OnboardReadings, OverheadObservation, Pitch, Pose, RobotId, WorldEvent};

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
    /// A value was out of range (placement outside the pitch, `every_steps` 0, `batch` 0 or above
    /// [`MAX_BATCH`](crate::MAX_BATCH)).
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
