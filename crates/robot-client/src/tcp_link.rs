//! The body and the monitor over TCP: one `role: robot` connection for the body, a separate `role: observer`
//! connection for the monitor, speaking `monitor_server::protocol` (newline-delimited JSON) on blocking sockets.

use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

use monitor_server::protocol::{
    ErrorCode, PROTOCOL_VERSION, Request, RequestFrame, Response, ResponseFrame, Role,
    SessionFacts, encode,
};
use nalgebra::Point2;
use sim::{OverheadObservation, Pose, RobotId, WalkingCommand};

use crate::{Body, ClientError, Monitor, Sensed, TimedEvent};

/// How a lost connection is retried: a bounded number of attempts with exponential backoff.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ReconnectPolicy {
    /// How many connection attempts are made before giving up (the first is immediate).
    pub attempts: u32,
    /// The wait before the second attempt; it doubles after every failed attempt.
    pub initial_delay: Duration,
    /// The longest wait between two attempts.
    pub max_delay: Duration,
}

impl Default for ReconnectPolicy {
    /// Ten attempts, waiting 100 ms, 200 ms, … up to 2 s between them (about 12 s in all).
    fn default() -> Self {
        ReconnectPolicy {
            attempts: 10,
            initial_delay: Duration::from_millis(100),
            max_delay: Duration::from_secs(2),
        }
    }
}

/// Where and how to connect: the monitor's address, its token, and the reconnection policy.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkConfig {
    /// The monitor server's address.
    pub address: SocketAddr,
    /// The shared token, when the monitor listens beyond loopback.
    pub token: Option<String>,
    /// How a lost connection is retried.
    pub reconnect: ReconnectPolicy,
}

impl LinkConfig {
    /// A link to `address` without a token and with the default reconnection policy.
    #[must_use]
    pub fn new(address: SocketAddr) -> LinkConfig {
        LinkConfig {
            address,
            token: None,
            reconnect: ReconnectPolicy::default(),
        }
    }
}

/// One open session with the monitor: whole frames in, whole frames out.
#[derive(Debug)]
struct Connection {
    address: SocketAddr,
    reader: BufReader<TcpStream>,
    writer: TcpStream,
    next_id: u64,
    line: String,
    keep_events: bool,
    events: Vec<TimedEvent>,
    facts: SessionFacts,
    broken: bool,
}

impl Connection {
    /// Connects and opens the session with `hello`.
    fn open(
        link: &LinkConfig,
        role: Role,
        robot: Option<RobotId>,
    ) -> Result<Connection, ClientError> {
        let address = link.address;
        let lost = |reason: String| ClientError::ConnectionLost {
            address: address.to_string(),
            reason,
        };
        let stream = TcpStream::connect(address).map_err(|error| lost(error.to_string()))?;
        stream
            .set_nodelay(true)
            .map_err(|error| lost(error.to_string()))?;
        let writer = stream
            .try_clone()
            .map_err(|error| lost(error.to_string()))?;
        let placeholder = SessionFacts {
            robot: None,
            robot_count: 0,
            pitch: sim::Pitch::default(),
            control_period_ns: 0,
            clock: monitor_server::protocol::ClockMode::Lockstep,
            step: 0,
            placement_allowed: false,
        };
        let mut connection = Connection {
            address,
            reader: BufReader::new(stream),
            writer,
            next_id: 1,
            line: String::new(),
            keep_events: role == Role::Robot,
            events: Vec::new(),
            facts: placeholder,
            broken: false,
        };
        let hello = Request::Hello {
            version: PROTOCOL_VERSION,
            role,
            token: link.token.clone(),
            robot,
        };
        match connection.request(hello)? {
            Response::Welcome { session, .. } => {
                connection.facts = session;
                Ok(connection)
            }
            other => Err(ClientError::Protocol(format!(
                "expected `welcome`, got {other:?}"
            ))),
        }
    }

    fn lost(&mut self, reason: impl Into<String>) -> ClientError {
        self.broken = true;
        ClientError::ConnectionLost {
            address: self.address.to_string(),
            reason: reason.into(),
        }
    }

    /// Sends one request and waits for its reply, keeping the events pushed in between.
    fn request(&mut self, request: Request) -> Result<Response, ClientError> {
        if self.broken {
            return Err(self.lost("the connection broke earlier"));
        }
        let id = self.next_id;
        self.next_id += 1;
        let kind = request.kind();
        let mut text = encode(&RequestFrame { id, request });
        text.push('\n');
        if let Err(error) = self.writer.write_all(text.as_bytes()) {
            return Err(self.lost(error.to_string()));
        }
        loop {
            self.line.clear();
            match self.reader.read_line(&mut self.line) {
                Ok(0) => return Err(self.lost("the monitor closed the connection")),
                Ok(_) => {}
                Err(error) => return Err(self.lost(error.to_string())),
            }
            let frame: ResponseFrame = match serde_json::from_str(self.line.trim_end()) {
                Ok(frame) => frame,
                Err(error) => {
                    return Err(ClientError::Protocol(format!(
                        "undecodable frame {:?}: {error}",
                        self.line.trim_end()
                    )));
                }
            };
            match (frame.id, frame.response) {
                (Some(reply), Response::Error { code, message }) if reply == id => {
                    if closes_connection(code) {
                        return Err(self.lost(message));
                    }
                    return Err(ClientError::Refused {
                        request: kind,
                        code,
                        message,
                    });
                }
                (Some(reply), response) if reply == id => return Ok(response),
                (Some(_), _) => {}
                (
                    None,
                    Response::Event {
                        step,
                        time_ns,
                        event,
                    },
                ) => {
                    if self.keep_events {
                        self.events.push(TimedEvent {
                            step,
                            time_ns,
                            event,
                        });
                    }
                }
                (None, Response::Error { code, message }) if closes_connection(code) => {
                    return Err(self.lost(format!("{code:?}: {message}")));
                }
                (None, other) => tracing::debug!(?other, "ignored a pushed frame"),
            }
        }
    }
}

/// Whether an error with this code means the connection is gone but may come back (the server closes after it).
///
/// A version mismatch or a wrong token also closes, but retrying cannot help, so those are refusals.
fn closes_connection(code: ErrorCode) -> bool {
    matches!(
        code,
        ErrorCode::ShuttingDown | ErrorCode::IdleTimeout | ErrorCode::FrameTooLarge
    )
}

/// Opens a connection again and again, with backoff, until it succeeds or the policy is used up.
fn reconnect(
    link: &LinkConfig,
    role: Role,
    robot: Option<RobotId>,
) -> Result<Connection, ClientError> {
    let policy = link.reconnect;
    let mut delay = policy.initial_delay;
    let mut last = String::from("no attempt was made");
    for attempt in 1..=policy.attempts {
        if attempt > 1 {
            std::thread::sleep(delay);
            delay = (delay * 2).min(policy.max_delay);
        }
        match Connection::open(link, role, robot) {
            Ok(connection) => {
                tracing::info!(attempt, address = %link.address, ?role, "reconnected to the monitor");
                return Ok(connection);
            }
            // The server may not have noticed the old connection's end yet: its body is still owned.
            Err(ClientError::Refused {
                code: ErrorCode::NoBody,
                message,
                ..
            }) => last = message,
            Err(ClientError::ConnectionLost { reason, .. }) => last = reason,
            Err(other) => return Err(other),
        }
        tracing::warn!(attempt, address = %link.address, reason = %last, "reconnecting to the monitor failed");
    }
    Err(ClientError::ReconnectFailed {
        address: link.address.to_string(),
        attempts: policy.attempts,
        reason: last,
    })
}

/// The robot's body in simulation, over a `role: robot` connection to the monitor server.
#[derive(Debug)]
pub struct TcpBody {
    link: LinkConfig,
    connection: Connection,
    robot: RobotId,
}

impl TcpBody {
    /// Connects as a robot, asking for body `robot` (any free one when `None`).
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the monitor cannot be reached, [`ClientError::Refused`] when it has no
    /// body to give (or refuses the token or version).
    pub fn connect(link: LinkConfig, robot: Option<RobotId>) -> Result<TcpBody, ClientError> {
        let connection = Connection::open(&link, Role::Robot, robot)?;
        let robot = connection
            .facts
            .robot
            .ok_or_else(|| ClientError::Protocol("the welcome of a robot names no body".into()))?;
        Ok(TcpBody {
            link,
            connection,
            robot,
        })
    }

    /// The facts of the body's session.
    #[must_use]
    pub fn session(&self) -> &SessionFacts {
        &self.connection.facts
    }
}

impl Body for TcpBody {
    fn walk(&mut self, command: WalkingCommand) -> Result<Sensed, ClientError> {
        match self.connection.request(Request::Walk { command })? {
            Response::Walked {
                step,
                time_ns,
                readings,
            } => Ok(Sensed {
                step,
                time_ns,
                readings,
            }),
            other => Err(ClientError::Protocol(format!(
                "expected `walked`, got {other:?}"
            ))),
        }
    }

    fn sense(&mut self) -> Result<Sensed, ClientError> {
        match self.connection.request(Request::Readings)? {
            Response::Readings { step, readings } => Ok(Sensed {
                step,
                time_ns: step * self.connection.facts.control_period_ns,
                readings,
            }),
            other => Err(ClientError::Protocol(format!(
                "expected `readings`, got {other:?}"
            ))),
        }
    }

    fn drain_events(&mut self) -> Vec<TimedEvent> {
        std::mem::take(&mut self.connection.events)
    }

    fn robot(&self) -> RobotId {
        self.robot
    }

    fn control_period_ns(&self) -> u64 {
        self.connection.facts.control_period_ns
    }

    fn reconnect(&mut self) -> Result<(), ClientError> {
        self.connection = reconnect(&self.link, Role::Robot, Some(self.robot))?;
        Ok(())
    }
}

impl Drop for TcpBody {
    fn drop(&mut self) {
        let _ = self.connection.request(Request::Bye);
    }
}

/// The global monitor over a `role: observer` connection.
#[derive(Debug)]
pub struct TcpMonitor {
    link: LinkConfig,
    connection: Connection,
}

impl TcpMonitor {
    /// Connects as an observer.
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the monitor cannot be reached, [`ClientError::Refused`] when it
    /// refuses the session.
    pub fn connect(link: LinkConfig) -> Result<TcpMonitor, ClientError> {
        let connection = Connection::open(&link, Role::Observer, None)?;
        Ok(TcpMonitor { link, connection })
    }

    fn placed(&mut self, request: Request) -> Result<(), ClientError> {
        if !self.connection.facts.placement_allowed {
            return Err(ClientError::PlacementNotAllowed {
                address: self.link.address.to_string(),
            });
        }
        match self.connection.request(request)? {
            Response::Placed { .. } => Ok(()),
            other => Err(ClientError::Protocol(format!(
                "expected `placed`, got {other:?}"
            ))),
        }
    }
}

impl Monitor for TcpMonitor {
    fn positions(&mut self) -> Result<OverheadObservation, ClientError> {
        match self.connection.request(Request::Positions)? {
            Response::Positions { observation, .. } => Ok(observation),
            other => Err(ClientError::Protocol(format!(
                "expected `positions`, got {other:?}"
            ))),
        }
    }

    fn place_robot(&mut self, robot: RobotId, pose: Pose) -> Result<(), ClientError> {
        self.placed(Request::PlaceRobot { robot, pose })
    }

    fn place_ball(&mut self, position: Point2<f64>) -> Result<(), ClientError> {
        self.placed(Request::PlaceBall { position })
    }

    fn session(&self) -> &SessionFacts {
        &self.connection.facts
    }

    fn reconnect(&mut self) -> Result<(), ClientError> {
        self.connection = reconnect(&self.link, Role::Observer, None)?;
        Ok(())
    }
}

impl Drop for TcpMonitor {
    fn drop(&mut self) {
        let _ = self.connection.request(Request::Bye);
    }
}
