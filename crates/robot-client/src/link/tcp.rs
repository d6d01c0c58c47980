//! The body and the monitor over TCP: one `role: robot` connection for the body, a separate `role: observer`
//! connection for the monitor, speaking the `protocol` crate's frames (newline-delimited JSON) on blocking sockets.

use std::net::SocketAddr;
use std::time::Duration;

use nalgebra::Point2;
use protocol::{Request, Response, Role, SessionFacts};
use sim::{OverheadObservation, Pose, RobotId, WalkingCommand};

use super::session::{IgnorePushes, JsonLinesSession, Pushes, SessionOptions};
use super::{Body, Monitor, Sensed, TimedEvent};
use crate::error::ClientError;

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

/// How a session tells a silent monitor from a busy one: while it waits for anything from the monitor, it sends a
/// `ping` after every `interval` of quiet, and gives the connection up as lost after `timeout` without a byte.
///
/// A lockstep `walk` may wait at the barrier for other robots for as long as they take; the monitor answers the
/// pings meanwhile, so only a frozen monitor or a broken link goes silent. Pings change nothing in the world, so
/// the same seed still gives the same learning and the same log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Heartbeat {
    /// The quiet after which a waiting session pings the monitor.
    pub interval: Duration,
    /// The silence (no reply, no pong, no push) after which the connection counts as lost.
    pub timeout: Duration,
}

impl Default for Heartbeat {
    /// A ping after 2 s of quiet; lost after 10 s of silence (five unanswered pings).
    fn default() -> Self {
        Heartbeat {
            interval: Duration::from_secs(2),
            timeout: Duration::from_secs(10),
        }
    }
}

impl Heartbeat {
    /// Checks that the interval is positive and shorter than the timeout (so a ping can be answered in time).
    ///
    /// # Errors
    ///
    /// [`ClientError::InvalidConfig`] naming the setting that is out of range.
    pub fn validate(&self) -> Result<(), ClientError> {
        if self.interval.is_zero() {
            return Err(ClientError::InvalidConfig {
                field: "heartbeat.interval",
                reason: "must be more than 0".into(),
            });
        }
        if self.timeout <= self.interval {
            return Err(ClientError::InvalidConfig {
                field: "heartbeat.timeout",
                reason: format!(
                    "{:?} must be longer than the heartbeat interval ({:?})",
                    self.timeout, self.interval
                ),
            });
        }
        Ok(())
    }
}

/// Where and how to connect: the monitor's address, its token, the reconnection policy and the heartbeat.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkConfig {
    /// The monitor server's address.
    pub address: SocketAddr,
    /// The shared token, when the monitor listens beyond loopback.
    pub token: Option<String>,
    /// How a lost connection is retried.
    pub reconnect: ReconnectPolicy,
    /// How a silent monitor is noticed.
    pub heartbeat: Heartbeat,
}

impl LinkConfig {
    /// A link to `address` without a token and with the default reconnection policy and heartbeat.
    #[must_use]
    pub fn new(address: SocketAddr) -> LinkConfig {
        LinkConfig {
            address,
            token: None,
            reconnect: ReconnectPolicy::default(),
            heartbeat: Heartbeat::default(),
        }
    }
}

/// The pushes of a robot's session: the world's events are kept for [`Body::drain_events`].
#[derive(Debug, Default)]
struct KeepEvents {
    events: Vec<TimedEvent>,
}

impl Pushes for KeepEvents {
    fn push(&mut self, response: Response) {
        match response {
            Response::Event {
                step,
                time_ns,
                event,
            } => self.events.push(TimedEvent {
                step,
                time_ns,
                event,
            }),
            other => tracing::debug!(?other, "ignored a pushed frame"),
        }
    }
}

/// The robot's body in simulation, over a `role: robot` connection to the monitor server.
#[derive(Debug)]
pub struct TcpBody {
    link: LinkConfig,
    session: JsonLinesSession,
    pushes: KeepEvents,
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
        let mut pushes = KeepEvents::default();
        let session =
            JsonLinesSession::open(&link, SessionOptions::new(Role::Robot, robot), &mut pushes)?;
        let robot = session
            .facts()
            .robot
            .ok_or_else(|| ClientError::Protocol("the welcome of a robot names no body".into()))?;
        Ok(TcpBody {
            link,
            session,
            pushes,
            robot,
        })
    }

    /// The facts of the body's session.
    #[must_use]
    pub fn session(&self) -> &SessionFacts {
        self.session.facts()
    }

    fn request(&mut self, request: Request) -> Result<Response, ClientError> {
        self.session.request(request, &mut self.pushes)
    }
}

impl Body for TcpBody {
    fn walk(&mut self, command: WalkingCommand) -> Result<Sensed, ClientError> {
        match self.request(Request::Walk { command })? {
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
        match self.request(Request::Readings)? {
            Response::Readings { step, readings } => Ok(Sensed {
                step,
                time_ns: step * self.session.facts().control_period_ns,
                readings,
            }),
            other => Err(ClientError::Protocol(format!(
                "expected `readings`, got {other:?}"
            ))),
        }
    }

    fn drain_events(&mut self) -> Vec<TimedEvent> {
        std::mem::take(&mut self.pushes.events)
    }

    fn robot(&self) -> RobotId {
        self.robot
    }

    fn control_period_ns(&self) -> u64 {
        self.session.facts().control_period_ns
    }

    fn reconnect(&mut self) -> Result<(), ClientError> {
        // The events of the lost session went with it.
        self.pushes = KeepEvents::default();
        self.session.close();
        self.session = JsonLinesSession::reopen(
            &self.link,
            SessionOptions::new(Role::Robot, Some(self.robot)),
            &mut self.pushes,
        )?;
        Ok(())
    }

    fn keep_alive(&mut self) -> Result<(), ClientError> {
        self.request(Request::Ping).map(drop)
    }
}

impl Drop for TcpBody {
    fn drop(&mut self) {
        let _ = self.request(Request::Bye);
    }
}

/// The global monitor over a `role: observer` connection.
#[derive(Debug)]
pub struct TcpMonitor {
    link: LinkConfig,
    session: JsonLinesSession,
    /// The latest step of the world this monitor has told of: a session opened again on a world behind it is
    /// another world (the monitor restarted).
    seen_step: u64,
}

impl TcpMonitor {
    /// Connects as an observer.
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the monitor cannot be reached, [`ClientError::Refused`] when it
    /// refuses the session.
    pub fn connect(link: LinkConfig) -> Result<TcpMonitor, ClientError> {
        let session = JsonLinesSession::open(
            &link,
            SessionOptions::new(Role::Observer, None),
            &mut IgnorePushes,
        )?;
        let seen_step = session.facts().step;
        Ok(TcpMonitor {
            link,
            session,
            seen_step,
        })
    }

    /// Sends `request` and waits for its reply. A session the monitor closed for idleness is opened again and
    /// asked again: an observer asks only at a run's ends and waits meanwhile, for as long as a robot of a lockstep
    /// world keeps the others at the barrier, and the monitor lets such a quiet connection go. It is the same
    /// monitor with the same world (checked: a world behind the steps seen is a restarted one), and an observer's
    /// session holds nothing, so the link is not lost and the run goes on; a link lost any other way is the
    /// learner's to handle.
    fn request(&mut self, request: Request) -> Result<Response, ClientError> {
        let answered = match self.session.request(request.clone(), &mut IgnorePushes) {
            Err(error) if self.session.closed_for_idleness() => {
                tracing::debug!(%error, "the monitor closed the idle observer session; opening another");
                self.reopen()?;
                let step = self.session.facts().step;
                if step < self.seen_step {
                    return Err(ClientError::ConnectionLost {
                        address: self.link.address.to_string(),
                        reason: format!(
                            "the monitor's world is at step {step}, behind step {} seen before: it restarted",
                            self.seen_step
                        ),
                    });
                }
                self.session.request(request, &mut IgnorePushes)
            }
            answered => answered,
        }?;
        let step = match &answered {
            Response::Positions { observation, .. } => observation.step,
            Response::Placed { step } => *step,
            _ => self.seen_step,
        };
        self.seen_step = self.seen_step.max(step);
        Ok(answered)
    }

    /// Closes the session and opens another, with the link's backoff.
    fn reopen(&mut self) -> Result<(), ClientError> {
        self.session.close();
        self.session = JsonLinesSession::reopen(
            &self.link,
            SessionOptions::new(Role::Observer, None),
            &mut IgnorePushes,
        )?;
        Ok(())
    }

    fn placed(&mut self, request: Request) -> Result<(), ClientError> {
        if !self.session.facts().placement_allowed {
            return Err(ClientError::PlacementNotAllowed {
                address: format!("the monitor at {}", self.link.address),
            });
        }
        match self.request(request)? {
            Response::Placed { .. } => Ok(()),
            other => Err(ClientError::Protocol(format!(
                "expected `placed`, got {other:?}"
            ))),
        }
    }
}

impl Monitor for TcpMonitor {
    fn positions(&mut self) -> Result<OverheadObservation, ClientError> {
        match self.request(Request::Positions)? {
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
        self.session.facts()
    }

    fn reconnect(&mut self) -> Result<(), ClientError> {
        self.reopen()?;
        // After a lost link the learner starts again in whatever world the monitor has now.
        self.seen_step = self.session.facts().step;
        Ok(())
    }

    fn keep_alive(&mut self) -> Result<(), ClientError> {
        self.session
            .request(Request::Ping, &mut IgnorePushes)
            .map(drop)
    }
}

impl Drop for TcpMonitor {
    fn drop(&mut self) {
        let _ = self.session.request(Request::Bye, &mut IgnorePushes);
    }
}
