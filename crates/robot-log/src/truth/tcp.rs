//! The ground truth over an observer connection of the log's own to the monitor server, through the same
//! [`JsonLinesSession`] as the body and the monitor.

use protocol::{self, ErrorCode, Request, Response, ResponseFrame, Role};
use serde::Deserialize;
use sim::OverheadObservation;

use super::{BATCH_STEPS, GroundTruth, TruthFrame};
use robot_client::ClientError;
use robot_client::link::{JsonLinesSession, LinkConfig, Pushes, SessionOptions, closes_connection};

/// How many truth reads pass between two pings, so that a monitor that counts a subscriber's silence as idleness
/// never sees the observer idle (this workspace's monitor does not, as a subscriber waits for its pushes; the
/// default idle timeout is 120 s, and 256 control periods of 100 ms are 25.6 s even in real time).
const PING_EVERY: u32 = 256;

/// How many pushes the server writes at a time: the frames of the steps up to each multiple of this, in one write
/// and one wake-up of the logger's thread. It is the size of the batches the learning hands to the logger's thread
/// ([`ThreadedObserver`](crate::write::ThreadedObserver) sends one after every such step too), so the logger finds the
/// frames of a batch already written and only asks for the ones held back (with a `ping`) after a batch that a run's
/// end cut short.
const TRUTH_BATCH: u32 = BATCH_STEPS as u32;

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
    truth: protocol::GroundTruth,
}

/// The only `type` a [`TruthPush`] has.
#[derive(Debug, Deserialize)]
#[serde(rename_all = "snake_case")]
enum PositionsType {
    Positions,
}

/// The pushes of the truth subscription: the latest truth frame is kept.
#[derive(Debug, Default)]
struct LatestTruth {
    latest: Option<TruthFrame>,
}

impl LatestTruth {
    /// Keeps a `positions` push that carries the truth; gives any other frame back.
    fn keep(&mut self, frame: ResponseFrame) -> Option<ResponseFrame> {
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
                self.set(observation, truth);
                None
            }
            frame => Some(frame),
        }
    }

    /// Keeps the truth of one step with the monitor's frame of it.
    fn set(&mut self, observation: OverheadObservation, truth: protocol::GroundTruth) {
        self.latest = Some(TruthFrame {
            step: observation.step,
            time_ns: observation.time_ns,
            robots: truth.robots,
            ball: truth.ball,
            observation,
        });
    }
}

impl Pushes for LatestTruth {
    fn take_line(&mut self, line: &str) -> bool {
        match serde_json::from_str::<TruthPush>(line) {
            Ok(push) if push.id.is_none() => {
                self.set(push.observation, push.truth);
                true
            }
            _ => false,
        }
    }

    fn push(&mut self, response: Response) {
        if let Some(other) = self.keep(ResponseFrame { id: None, response }) {
            tracing::debug!(?other, "ignored a pushed frame");
        }
    }
}

/// The ground truth over an observer connection of its own to the monitor server, subscribed to every step with
/// `truth: true` (simulation only), the pushes written 256 at a time.
///
/// In lockstep the push for step k is queued with the robot's `walked` reply for step k, so reading pushes until
/// one of step k or later arrives gives the same frame every time. When the frame wanted has not arrived and
/// nothing more is to be read, it may be held back in the server's batch: a `ping` makes the server write it.
///
/// A lost connection fails [`GroundTruth::truth_at`]; [`GroundTruth::reconnect`] opens and subscribes a fresh
/// one with the link's backoff, as the body and the monitor reconnect.
#[derive(Debug)]
pub struct TcpGroundTruth {
    link: LinkConfig,
    session: JsonLinesSession,
    pushes: LatestTruth,
    reads: u32,
    /// A `ping` was sent and its `pong` not read yet: every push before it is on its way.
    ping_pending: bool,
}

impl TcpGroundTruth {
    /// Connects to the monitor as an observer and subscribes to the ground truth of every step.
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the connection cannot be opened, [`ClientError::Refused`] when the
    /// server refuses the session or the subscription (e.g. a real monitor with no ground truth).
    pub fn connect(link: &LinkConfig) -> Result<TcpGroundTruth, ClientError> {
        let mut pushes = LatestTruth::default();
        let session = JsonLinesSession::open(link, session_options(), &mut pushes)?;
        TcpGroundTruth::subscribed(link, session, pushes)
    }

    /// Subscribes `session` to the truth of every step.
    fn subscribed(
        link: &LinkConfig,
        mut session: JsonLinesSession,
        mut pushes: LatestTruth,
    ) -> Result<TcpGroundTruth, ClientError> {
        let batched = session.request(
            Request::Subscribe {
                every_steps: 1,
                truth: true,
                batch: TRUTH_BATCH,
            },
            &mut pushes,
        );
        let subscribed = match batched {
            // A monitor that predates `batch` refuses the field: the pushes then come one by one.
            Err(ClientError::Refused {
                code: ErrorCode::BadRequest,
                ..
            }) => session.request(
                Request::Subscribe {
                    every_steps: 1,
                    truth: true,
                    batch: 1,
                },
                &mut pushes,
            )?,
            other => other?,
        };
        match subscribed {
            Response::Subscribed { .. } => Ok(TcpGroundTruth {
                link: link.clone(),
                session,
                pushes,
                reads: 0,
                ping_pending: false,
            }),
            other => Err(ClientError::Protocol(format!(
                "expected `subscribed`, got {other:?}"
            ))),
        }
    }

    /// Asks for a `pong`; the server writes every push it held back before it.
    fn ping(&mut self) -> Result<(), ClientError> {
        self.session.send(Request::Ping)?;
        self.ping_pending = true;
        Ok(())
    }
}

impl GroundTruth for TcpGroundTruth {
    fn truth_at(&mut self, step: u64) -> Result<Option<TruthFrame>, ClientError> {
        self.reads += 1;
        if self.reads.is_multiple_of(PING_EVERY) && !self.ping_pending {
            // The pong is read (and skipped) with the pushes below.
            self.ping()?;
        }
        while self
            .pushes
            .latest
            .as_ref()
            .is_none_or(|frame| frame.step < step)
        {
            if !self.ping_pending && self.session.nothing_buffered() {
                // Everything written so far was read: the frame may be held back in the server's batch.
                self.ping()?;
            }
            let frame = self.session.read_frame(&mut self.pushes)?;
            match frame
                .and_then(|frame| self.pushes.keep(frame))
                .map(|frame| frame.response)
            {
                // The server closes after these (stopping, idle): the connection is lost, not refused.
                Some(Response::Error { code, message }) if closes_connection(code) => {
                    return Err(ClientError::ConnectionLost {
                        address: self.link.address.to_string(),
                        reason: format!("{code:?}: {message}"),
                    });
                }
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
        Ok(self.pushes.latest.clone())
    }

    /// Opens a fresh observer connection and subscription (the old one is dropped, whatever its state), with the
    /// link's backoff; the truth read so far is forgotten, so no frame of the old connection's world is given for
    /// a step of the new one.
    fn reconnect(&mut self) -> Result<(), ClientError> {
        let mut pushes = LatestTruth::default();
        let session = JsonLinesSession::reopen(&self.link, session_options(), &mut pushes)?;
        *self = TcpGroundTruth::subscribed(&self.link, session, pushes)?;
        Ok(())
    }

    /// A `ping`, whose `pong` the next read skips with the pushes (the learning waits, so no push comes).
    fn keep_alive(&mut self) -> Result<(), ClientError> {
        self.ping()
    }
}

/// The truth session's options: an observer with a buffer large enough for a batch.
fn session_options() -> SessionOptions {
    SessionOptions {
        read_buffer_bytes: READ_BUFFER_BYTES,
        ..SessionOptions::new(Role::Observer, None)
    }
}
