//! Where everything really is, for the log only (never for the learning): the simulation's ground truth and the
//! monitor's frame of the same control period, read over an observer connection of its own or straight from an
//! in-process world.

use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use monitor_server::protocol::{
    ErrorCode, PROTOCOL_VERSION, Request, RequestFrame, Response, ResponseFrame, Role, encode,
};
use nalgebra::Point2;
use serde::Deserialize;
use sim::{OverheadObservation, Pose, RobotId};

use crate::{ClientError, LinkConfig, LocalLink};

/// The truth of one control period: every robot's true pose, the ball's true position, and the monitor's
/// (noisy, possibly missed) frame of the same step.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthFrame {
    /// The world's step.
    pub step: u64,
    /// The world's time, in nanoseconds.
    pub time_ns: u64,
    /// Every robot's true pose, by robot id (mm, rad).
    pub robots: Vec<Pose>,
    /// The ball's true position (mm).
    pub ball: Point2<f64>,
    /// What the monitor's overhead camera reported at that step.
    pub observation: OverheadObservation,
}

/// A source of ground truth for the logger, asked once per control period.
pub trait GroundTruth {
    /// The truth as of control period `step` (or the first one after it), `None` where there is no truth to be
    /// had (a real robot).
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the source's link dropped, [`ClientError::Protocol`] for a frame that
    /// makes no sense.
    fn truth_at(&mut self, step: u64) -> Result<Option<TruthFrame>, ClientError>;
}

impl<T: GroundTruth + ?Sized> GroundTruth for &mut T {
    fn truth_at(&mut self, step: u64) -> Result<Option<TruthFrame>, ClientError> {
        (**self).truth_at(step)
    }
}

impl<T: GroundTruth + ?Sized> GroundTruth for Box<T> {
    fn truth_at(&mut self, step: u64) -> Result<Option<TruthFrame>, ClientError> {
        (**self).truth_at(step)
    }
}

/// No ground truth (a real robot): the log holds only what the robot and the monitor reported.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoGroundTruth;

impl GroundTruth for NoGroundTruth {
    fn truth_at(&mut self, _step: u64) -> Result<Option<TruthFrame>, ClientError> {
        Ok(None)
    }
}

/// The ground truth of an in-process world, read through a clone of its [`LocalLink`].
#[derive(Debug, Clone)]
pub struct LocalGroundTruth {
    link: LocalLink,
}

impl LocalGroundTruth {
    /// Reads the world `link` shares.
    #[must_use]
    pub fn new(link: LocalLink) -> LocalGroundTruth {
        LocalGroundTruth { link }
    }
}

impl GroundTruth for LocalGroundTruth {
    fn truth_at(&mut self, _step: u64) -> Result<Option<TruthFrame>, ClientError> {
        self.link.with_world(|world| {
            let robots = (0..world.robot_count())
                .map(|i| world.robot_pose(RobotId(i as u32)))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Some(TruthFrame {
                step: world.step_count(),
                time_ns: world.time_ns(),
                robots,
                ball: world.ball_position(),
                observation: world.overhead_observation().clone(),
            }))
        })
    }
}

/// What a [`GroundTruth`] answered: the truth of a period, none, or why it failed.
pub(crate) type TruthRead = Result<Option<TruthFrame>, ClientError>;

/// The ground truth read on another thread and handed over with each control period: the truth source of an
/// observer that runs on a [`ThreadedObserver`](crate::ThreadedObserver) thread while the truth can only be read
/// where the learning runs (an in-process world is not shared across threads).
///
/// Clones share the same hand-over slot; [`ThreadedObserver::spawn_with_truth`](crate::ThreadedObserver::spawn_with_truth)
/// fills it before each control period reaches the observer.
#[derive(Debug, Clone, Default)]
pub struct HandedTruth {
    slot: Arc<Mutex<Option<TruthRead>>>,
}

impl HandedTruth {
    /// An empty hand-over slot.
    #[must_use]
    pub fn new() -> HandedTruth {
        HandedTruth::default()
    }

    /// Hands over the truth of the next control period.
    pub(crate) fn hand(&self, read: TruthRead) {
        *self.lock() = Some(read);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<TruthRead>> {
        // The slot holds a plain value, so a panic while it was locked cannot leave it half-written.
        self.slot.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl GroundTruth for HandedTruth {
    /// The truth handed over for this control period (`None` if nothing was).
    fn truth_at(&mut self, _step: u64) -> Result<Option<TruthFrame>, ClientError> {
        self.lock().take().unwrap_or(Ok(None))
    }
}

/// How many truth reads pass between two pings, so the server never sees the observer idle (its default idle
/// timeout is 120 s; 256 control periods of 100 ms are 25.6 s even in real time).
const PING_EVERY: u32 = 256;

/// How many pushes the server writes at a time: the frames of the steps up to each multiple of this, in one write
/// and one wake-up of the logger's thread. It is the size of the batches the learning hands to the logger's thread
/// ([`ThreadedObserver`](crate::ThreadedObserver) sends one after every such step too), so the logger finds the
/// frames of a batch already written and only asks for the ones held back (with a `ping`) after a batch that a run's
/// end cut short.
const TRUTH_BATCH: u32 = crate::threaded_observer::BATCH_STEPS as u32;

/// The read buffer: large enough that one read takes whatever the server has written (a batch is ~120 KiB).
const READ_BUFFER_BYTES: usize = 256 * 1024;

/// A `positions` push with the ground truth, decoded on its own: the general [`ResponseFrame`] (a tagged enum
/// behind a flattened field) makes serde hold every value of a frame in memory before it knows the frame's type,
/// which is most of the cost of reading one push per control period. Any other frame fails to decode as this and
/// is read as a [`ResponseFrame`].
#[derive(Debug, Deserialize)]
struct TruthPush {
    id: Option<u64>,
    #[serde(rename = "type")]
    _kind: PositionsType,
    observation: OverheadObservation,
    truth: monitor_server::protocol::GroundTruth,
}

/// The only `type` a [`TruthPush`] has.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
enum PositionsType {
    Positions,
}

/// The ground truth over an observer connection of its own to the monitor server, subscribed to every step with
/// `truth: true` (simulation only), the pushes written [`TRUTH_BATCH`] at a time.
///
/// In lockstep the push for step k is queued with the robot's `walked` reply for step k, so reading pushes until
/// one of step k or later arrives gives the same frame every time. When the frame wanted has not arrived and
/// nothing more is to be read, it may be held back in the server's batch: a `ping` makes the server write it.
#[derive(Debug)]
pub struct TcpGroundTruth {
    address: SocketAddr,
    reader: BufReader<TcpStream>,
    writer: TcpStream,
    line: String,
    next_id: u64,
    reads: u32,
    /// A `ping` was sent and its `pong` not read yet: every push before it is on its way.
    ping_pending: bool,
    latest: Option<TruthFrame>,
}

impl TcpGroundTruth {
    /// Connects to the monitor as an observer and subscribes to the ground truth of every step.
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the connection cannot be opened, [`ClientError::Refused`] when the
    /// server refuses the session or the subscription (e.g. a real monitor with no ground truth).
    pub fn connect(link: &LinkConfig) -> Result<TcpGroundTruth, ClientError> {
        let address = link.address;
        let lost = |error: std::io::Error| ClientError::ConnectionLost {
            address: address.to_string(),
            reason: error.to_string(),
        };
        let stream = TcpStream::connect(address).map_err(lost)?;
        stream.set_nodelay(true).map_err(lost)?;
        // A generous bound so that a monitor that stopped pushing fails the log, not the learning.
        stream
            .set_read_timeout(Some(Duration::from_secs(30)))
            .map_err(lost)?;
        let writer = stream.try_clone().map_err(lost)?;
        let mut source = TcpGroundTruth {
            address,
            reader: BufReader::with_capacity(READ_BUFFER_BYTES, stream),
            writer,
            line: String::new(),
            next_id: 1,
            reads: 0,
            ping_pending: false,
            latest: None,
        };
        let hello = Request::Hello {
            version: PROTOCOL_VERSION,
            role: Role::Observer,
            token: link.token.clone(),
            robot: None,
        };
        match source.request(hello)? {
            Response::Welcome { .. } => {}
            other => {
                return Err(ClientError::Protocol(format!(
                    "expected `welcome`, got {other:?}"
                )));
            }
        }
        let batched = source.request(Request::Subscribe {
            every_steps: 1,
            truth: true,
            batch: TRUTH_BATCH,
        });
        let subscribed = match batched {
            // A monitor that predates `batch` refuses the field: the pushes then come one by one.
            Err(ClientError::Refused {
                code: ErrorCode::BadRequest,
                ..
            }) => source.request(Request::Subscribe {
                every_steps: 1,
                truth: true,
                batch: 1,
            })?,
            other => other?,
        };
        match subscribed {
            Response::Subscribed { .. } => Ok(source),
            other => Err(ClientError::Protocol(format!(
                "expected `subscribed`, got {other:?}"
            ))),
        }
    }

    /// Asks for a `pong`; the server writes every push it held back before it.
    fn ping(&mut self) -> Result<(), ClientError> {
        self.send(Request::Ping)?;
        self.ping_pending = true;
        Ok(())
    }

    fn lost(&self, reason: impl Into<String>) -> ClientError {
        ClientError::ConnectionLost {
            address: self.address.to_string(),
            reason: reason.into(),
        }
    }

    fn send(&mut self, request: Request) -> Result<u64, ClientError> {
        let id = self.next_id;
        self.next_id += 1;
        let mut text = encode(&RequestFrame { id, request });
        text.push('\n');
        self.writer
            .write_all(text.as_bytes())
            .map_err(|error| self.lost(error.to_string()))?;
        Ok(id)
    }

    /// Reads one frame: a `positions` push with the truth is kept as the latest (`None`), any other frame is
    /// returned.
    fn read_frame(&mut self) -> Result<Option<ResponseFrame>, ClientError> {
        self.line.clear();
        match self.reader.read_line(&mut self.line) {
            Ok(0) => Err(self.lost("the monitor closed the observer connection")),
            Ok(_) => {
                let text = self.line.trim_end();
                if let Ok(push) = serde_json::from_str::<TruthPush>(text)
                    && push.id.is_none()
                {
                    self.latest = Some(TruthFrame {
                        step: push.observation.step,
                        time_ns: push.observation.time_ns,
                        robots: push.truth.robots,
                        ball: push.truth.ball,
                        observation: push.observation,
                    });
                    return Ok(None);
                }
                let frame: ResponseFrame = serde_json::from_str(text).map_err(|error| {
                    ClientError::Protocol(format!("bad frame from the monitor: {error}"))
                })?;
                match frame {
                    // A push the fast path did not take (it would, as the monitor writes them today).
                    ResponseFrame {
                        id: None,
                        response:
                            Response::Positions {
                                observation,
                                truth: Some(truth),
                            },
                    } => {
                        self.latest = Some(TruthFrame {
                            step: observation.step,
                            time_ns: observation.time_ns,
                            robots: truth.robots,
                            ball: truth.ball,
                            observation,
                        });
                        Ok(None)
                    }
                    frame => Ok(Some(frame)),
                }
            }
            Err(error) => Err(self.lost(error.to_string())),
        }
    }

    /// Sends `request` and reads until its reply, keeping the pushes that arrive in between.
    fn request(&mut self, request: Request) -> Result<Response, ClientError> {
        let kind = request.kind();
        let id = self.send(request)?;
        loop {
            let Some(frame) = self.read_frame()? else {
                continue;
            };
            if frame.id == Some(id) {
                return match frame.response {
                    Response::Error { code, message } => Err(ClientError::Refused {
                        request: kind,
                        code,
                        message,
                    }),
                    response => Ok(response),
                };
            }
        }
    }
}

impl GroundTruth for TcpGroundTruth {
    fn truth_at(&mut self, step: u64) -> Result<Option<TruthFrame>, ClientError> {
        self.reads += 1;
        if self.reads.is_multiple_of(PING_EVERY) && !self.ping_pending {
            // The pong is read (and skipped) with the pushes below.
            self.ping()?;
        }
        while self.latest.as_ref().is_none_or(|frame| frame.step < step) {
            if !self.ping_pending && self.reader.buffer().is_empty() {
                // Everything written so far was read: the frame may be held back in the server's batch.
                self.ping()?;
            }
            match self.read_frame()?.map(|frame| frame.response) {
                Some(Response::Error { code, message }) => {
                    return Err(ClientError::Refused {
                        request: "subscribe",
                        code,
                        message,
                    });
                }
                Some(Response::Pong { .. }) => self.ping_pending = false,
                _ => {}
            }
        }
        Ok(self.latest.clone())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Body;
    use monitor_server::{BackgroundServer, Config};
    use sim::{WalkingCommand, World, WorldConfig};

    #[test]
    fn the_local_truth_is_the_worlds() {
        let world = World::new(WorldConfig::default(), 3).unwrap();
        let mut link = LocalLink::new(world, false);
        let mut truth = LocalGroundTruth::new(link.clone());
        link.walk(WalkingCommand::MoveForward).unwrap();
        let frame = truth.truth_at(1).unwrap().unwrap();
        assert_eq!(frame.step, 1);
        let pose = link.with_world(|world| world.robot_pose(RobotId(0)).unwrap());
        assert_eq!(frame.robots[0], pose);
        assert_eq!(frame.observation.step, 1);
    }

    #[test]
    fn the_tcp_truth_follows_the_robots_steps() {
        let server = BackgroundServer::start(Config {
            seed: 5,
            ..Config::default()
        })
        .unwrap();
        let link = LinkConfig::new(server.address());
        let mut body = crate::TcpBody::connect(link.clone(), None).unwrap();
        let mut truth = TcpGroundTruth::connect(&link).unwrap();
        for step in 1..=5 {
            let sensed = body.walk(WalkingCommand::LeftTurn).unwrap();
            assert_eq!(sensed.step, step);
            let frame = truth.truth_at(sensed.step).unwrap().unwrap();
            assert_eq!((frame.step, frame.time_ns), (sensed.step, sensed.time_ns));
            assert_eq!(frame.robots.len(), 1);
        }
    }
}
