//! What a client asks: the [`Request`]s of the session, the monitor, the body and placement, and the
//! [`RequestFrame`] that carries one with its id.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};
use sim::{Pose, RobotId, WalkingCommand};

/// The protocol version this build speaks; a `hello` naming another version is refused.
pub const PROTOCOL_VERSION: u32 = 1;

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
    pub(crate) fn takes_no_fields(&self) -> bool {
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
