//! One client's connection: reads whole frames, answers them, and writes what the hub pushes.
//!
//! The session goes through two states: before `hello` only `hello` is accepted; after it the client is a robot
//! (owning one body) or an observer. Any bad frame is answered with an error naming the problem and the connection
//! stays open, except for the few errors that close it (version mismatch, wrong token, oversized frame, idle).

use std::collections::VecDeque;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Duration;

use bytes::{Buf, BufMut, BytesMut};
use futures_util::StreamExt;
use nalgebra::Point2;
use sim::{Pose, RobotId, WalkingCommand};
use tokio::io::AsyncWriteExt;
use tokio::net::TcpStream;
use tokio::net::tcp::OwnedWriteHalf;
use tokio::sync::broadcast;
use tokio::time::{Instant, sleep_until};
use tokio_util::codec::FramedRead;

use protocol::{
    ClockMode, ErrorCode, MAX_BATCH, PROTOCOL_VERSION, Request, Response, ResponseFrame, Role,
    SessionFacts, decode_request, encode, positions_frame,
};

use crate::config::Config;
use crate::hub::{ClientId, Hub, Subscription};
use crate::line_codec::{Line, LineCodec, LineError};
use crate::outbox::{Inbox, Outbox, Queued, outbox};

/// What the server shares with every connection.
pub(crate) struct Shared {
    pub(crate) hub: Mutex<Hub>,
    pub(crate) config: Config,
    /// How many connections have not said `hello` yet (see [`Config::max_unopened`]).
    pub(crate) unopened: AtomicUsize,
}

impl Shared {
    /// Locks the hub; a panic elsewhere while it was held cannot leave it half-updated in a way we rely on.
    pub(crate) fn hub(&self) -> MutexGuard<'_, Hub> {
        self.hub
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }
}

/// The session's state.
enum Session {
    AwaitingHello,
    Open { role: Role, body: Option<RobotId> },
}

impl Session {
    /// Whose session this is, for the server's log: `robot 3`, `an observer`, or `a connection before hello`.
    fn describe(&self) -> String {
        match self {
            Session::AwaitingHello => "a connection before hello".into(),
            Session::Open {
                body: Some(body), ..
            } => format!("robot {}", body.0),
            Session::Open { .. } => "an observer".into(),
        }
    }
}

/// A reply to send now.
enum Reply {
    /// A response to encode.
    Typed(Response),
    /// A frame already encoded (the camera frame is encoded once per step, not once per request).
    Encoded(String),
    /// An encoded frame to send when it is due (the monitor's latency).
    Later(Instant, String),
}

/// What to do after handling a frame.
enum Next {
    Continue,
    Close,
}

/// How long a connection shut down with the server may take to write its last frames.
const SHUTDOWN_GRACE: Duration = Duration::from_secs(1);

/// How often a connection reports the pushes it dropped (one line per period, not one per drop).
const DROP_REPORT_PERIOD: Duration = Duration::from_secs(10);

/// The most bytes written to the socket at once.
const WRITE_CHUNK: usize = 64 * 1024;

/// Why a connection ends, for the server's log.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Ending {
    /// The client left or sent something that closes the session.
    Client,
    /// The client asked faster than it read: a reply did not fit its outbox.
    SlowConsumer,
    /// The client took nothing written to it for the write timeout.
    Stalled,
    /// The socket failed.
    Failed,
    /// Nothing arrived for the idle timeout, or no `hello` for the hello timeout.
    Idle,
    /// The server is shutting down.
    Shutdown,
}

/// What waits to be written to the socket: frames taken out of the outbox, as bytes.
struct Unwritten {
    bytes: BytesMut,
    /// When the socket last took something while bytes waited; a stall is measured from here.
    progress: Instant,
}

impl Unwritten {
    /// Moves every frame waiting in the inbox to the bytes to write, in order.
    fn take(&mut self, inbox: &mut Inbox) -> Result<(), Ending> {
        while let Some(item) = inbox.try_recv() {
            self.put(item)?;
        }
        Ok(())
    }

    /// Adds a frame taken from the inbox to the bytes to write.
    fn put(&mut self, item: Queued) -> Result<(), Ending> {
        let Queued::Frame(line) = item else {
            return Err(Ending::SlowConsumer);
        };
        if self.bytes.is_empty() {
            self.progress = Instant::now();
        }
        self.bytes.reserve(line.len() + 1);
        self.bytes.put_slice(line.as_bytes());
        self.bytes.put_u8(b'\n');
        Ok(())
    }

    /// Writes what the socket takes now, without waiting.
    fn write_ready(&mut self, writer: &OwnedWriteHalf, inbox: &Inbox) -> Result<(), Ending> {
        while !self.bytes.is_empty() {
            let chunk = self.bytes.len().min(WRITE_CHUNK);
            match writer.try_write(&self.bytes[..chunk]) {
                Ok(0) => return Err(Ending::Failed),
                Ok(written) => {
                    self.bytes.advance(written);
                    inbox.written(written);
                    self.progress = Instant::now();
                }
                Err(error) if error.kind() == std::io::ErrorKind::WouldBlock => return Ok(()),
                Err(_) => return Err(Ending::Failed),
            }
        }
        // A burst may have grown the buffer; do not keep its memory for the rest of the session.
        if self.bytes.capacity() > 4 * WRITE_CHUNK {
            self.bytes = BytesMut::new();
        }
        Ok(())
    }

    /// Writes everything left, for at most `grace`.
    async fn finish(&mut self, writer: &mut OwnedWriteHalf, grace: Duration) {
        let _ = tokio::time::timeout(grace, async {
            writer.write_all(&self.bytes).await?;
            writer.shutdown().await
        })
        .await;
    }
}

/// The replies `positions` owes under a real-time clock with a monitor latency, each with when it is due.
#[derive(Default)]
struct Delayed {
    replies: VecDeque<(Instant, String)>,
    bytes: usize,
}

/// Serves one connection until the client leaves, misbehaves fatally, idles out, stalls, or the server shuts down.
///
/// The connection never waits on its socket's writes: frames go through the client's [`Outbox`] and are written
/// as the socket takes them, so a client that stops reading is noticed (by its full outbox, or by the write
/// timeout) while its requests, its idle timer and the shutdown signal are still watched.
pub(crate) async fn serve(
    stream: TcpStream,
    client: ClientId,
    shared: Arc<Shared>,
    mut shutdown: broadcast::Receiver<()>,
) {
    let _ = stream.set_nodelay(true);
    let config = &shared.config;
    let (reader, mut writer) = stream.into_split();
    let mut frames = FramedRead::new(reader, LineCodec::new(config.max_frame_bytes));
    let (outbox, mut inbox) = outbox(config.max_queued_bytes);
    let mut unopened = Some(Unopened(Arc::clone(&shared)));
    let mut session = Session::AwaitingHello;
    let mut unwritten = Unwritten {
        bytes: BytesMut::new(),
        progress: Instant::now(),
    };
    let mut delayed = Delayed::default();
    let hello_deadline = Instant::now() + config.hello_timeout;
    let mut idle_deadline = Instant::now() + config.idle_timeout;
    let mut next_report = Instant::now() + DROP_REPORT_PERIOD;
    // One timer for every deadline. The idle deadline moves on with every frame without touching the timer: when
    // it fires early, the deadlines are looked at again and it is set anew.
    let timer = sleep_until(hello_deadline.min(idle_deadline));
    tokio::pin!(timer);
    let ending = loop {
        let stall =
            (!unwritten.bytes.is_empty()).then(|| unwritten.progress + config.write_timeout);
        let due = delayed.replies.front().map(|(due, _)| *due);
        if let Some(sooner) = stall.into_iter().chain(due).min()
            && sooner < timer.deadline()
        {
            timer.as_mut().reset(sooner);
        }
        tokio::select! {
            frame = frames.next() => {
                idle_deadline = Instant::now() + config.idle_timeout;
                // Whatever was pushed before this request goes out before its reply.
                shared.hub().release_held(client);
                if let Err(ending) = unwritten.take(&mut inbox) {
                    break ending;
                }
                let next = match frame {
                    None => Next::Close,
                    Some(Ok(Line::Text(line))) => {
                        let next = handle_line(&line, client, &shared, &mut session, &outbox, &mut delayed);
                        if matches!(session, Session::Open { .. }) {
                            unopened = None;
                        }
                        next
                    }
                    Some(Ok(Line::NotUtf8)) => {
                        send(&outbox, None, error(ErrorCode::Malformed, "a frame must be UTF-8 text".into()))
                    }
                    Some(Ok(Line::Truncated)) => {
                        let message = "the connection closed in the middle of a frame".to_owned();
                        send(&outbox, None, error(ErrorCode::Malformed, message));
                        Next::Close
                    }
                    Some(Err(LineError::TooLong)) => {
                        let message = format!("a frame may be at most {} bytes", config.max_frame_bytes);
                        send(&outbox, None, error(ErrorCode::FrameTooLarge, message));
                        Next::Close
                    }
                    Some(Err(LineError::Io(failure))) => {
                        tracing::debug!(client, %failure, "reading failed");
                        Next::Close
                    }
                };
                if let Next::Close = next {
                    break Ending::Client;
                }
                if delayed.bytes > config.max_queued_bytes {
                    break Ending::SlowConsumer;
                }
                if let Err(ending) = unwritten.take(&mut inbox).and_then(|()| unwritten.write_ready(&writer, &inbox)) {
                    break ending;
                }
            }
            Some(item) = inbox.recv() => {
                let taken = unwritten.put(item).and_then(|()| unwritten.take(&mut inbox));
                if let Err(ending) = taken.and_then(|()| unwritten.write_ready(&writer, &inbox)) {
                    break ending;
                }
            }
            ready = writer.writable(), if !unwritten.bytes.is_empty() => {
                let written = match ready {
                    Ok(()) => unwritten.write_ready(&writer, &inbox),
                    Err(_) => Err(Ending::Failed),
                };
                if let Err(ending) = written {
                    break ending;
                }
            }
            () = &mut timer => {
                let now = Instant::now();
                if stall.is_some_and(|stall| stall <= now) {
                    break Ending::Stalled;
                }
                while delayed.replies.front().is_some_and(|(due, _)| *due <= now) {
                    if let Some((_, line)) = delayed.replies.pop_front() {
                        delayed.bytes -= line.len();
                        outbox.reply(line);
                    }
                }
                if now >= next_report {
                    report_drops(client, &inbox, "in the last 10 s");
                    next_report = now + DROP_REPORT_PERIOD;
                }
                if let Some(message) = silence(client, &shared, &session, hello_deadline, &mut idle_deadline) {
                    // Named, so that whoever reads the log can tell a stalled robot from a quiet observer.
                    tracing::info!(client, "closed {}: {message}", session.describe());
                    send(&outbox, None, error(ErrorCode::IdleTimeout, message));
                    break Ending::Idle;
                }
                let silence_deadline = match session {
                    Session::AwaitingHello => idle_deadline.min(hello_deadline),
                    Session::Open { .. } => idle_deadline,
                };
                timer.as_mut().reset(silence_deadline.min(next_report));
            }
            _ = shutdown.recv() => {
                send(&outbox, None, error(ErrorCode::ShuttingDown, "the monitor is shutting down".into()));
                break Ending::Shutdown;
            }
        }
    };
    if let Session::Open { .. } = session {
        shared.hub().leave(client);
    }
    drop(unopened);
    report_drops(client, &inbox, "before the connection closed");
    match ending {
        Ending::Client | Ending::Idle | Ending::Shutdown => {
            // The last frames (a closing error among them) are written if the client takes them soon.
            let _ = unwritten.take(&mut inbox);
            let grace = if ending == Ending::Shutdown {
                SHUTDOWN_GRACE
            } else {
                config.write_timeout.min(SHUTDOWN_GRACE)
            };
            unwritten.finish(&mut writer, grace).await;
        }
        Ending::SlowConsumer => {
            tracing::info!(
                client,
                "closed: it asked faster than it read (its queue is full)"
            );
        }
        Ending::Stalled => {
            tracing::info!(
                client,
                timeout_s = config.write_timeout.as_secs_f64(),
                "closed: it took nothing written to it"
            );
        }
        Ending::Failed => {}
    }
    tracing::debug!(client, ?ending, "connection closed");
}

/// Counts a connection among those that have not said `hello` while it holds this.
struct Unopened(Arc<Shared>);

impl Drop for Unopened {
    fn drop(&mut self) {
        self.0.unopened.fetch_sub(1, Ordering::Relaxed);
    }
}

/// Logs, as one line, the pushes dropped for `client` since the last report, if any.
fn report_drops(client: ClientId, inbox: &Inbox, when: &str) {
    let dropped = inbox.take_dropped();
    if dropped > 0 {
        tracing::warn!(
            client,
            dropped,
            "pushed frames dropped {when}: the client reads too slowly"
        );
    }
}

/// At the silence deadline: the message closing the connection, or `None` with the idle deadline moved on when
/// the client is not silent of its own accord (its walk waits at the lockstep barrier, or it reads the pushes it
/// subscribed to) or the world answered it less than the idle timeout ago (a walk that waited long at the barrier
/// leaves its robot the whole timeout to send the next).
fn silence(
    client: ClientId,
    shared: &Shared,
    session: &Session,
    hello_deadline: Instant,
    idle_deadline: &mut Instant,
) -> Option<String> {
    let now = Instant::now();
    if matches!(session, Session::AwaitingHello) && now >= hello_deadline {
        return Some(format!(
            "no hello within {} s",
            shared.config.hello_timeout.as_secs_f64()
        ));
    }
    if now < *idle_deadline {
        return None;
    }
    let hub = shared.hub();
    if hub.awaits_world(client) {
        *idle_deadline = now + shared.config.idle_timeout;
        return None;
    }
    if let Some(answered) = hub.answered_at(client)
        && now < answered + shared.config.idle_timeout
    {
        *idle_deadline = answered + shared.config.idle_timeout;
        return None;
    }
    Some(format!(
        "nothing arrived for {} s",
        shared.config.idle_timeout.as_secs_f64()
    ))
}

fn error(code: ErrorCode, message: String) -> Response {
    Response::Error { code, message }
}

/// Queues a reply; sending never waits (the outbox closes the connection if the client does not read).
fn send(outbox: &Outbox, id: Option<u64>, response: Response) -> Next {
    outbox.reply(encode(&ResponseFrame { id, response }));
    Next::Continue
}

/// Answers one text frame: decodes it and dispatches it on the session's state.
fn handle_line(
    line: &str,
    client: ClientId,
    shared: &Arc<Shared>,
    session: &mut Session,
    outbox: &Outbox,
    delayed: &mut Delayed,
) -> Next {
    let line = line.trim();
    if line.is_empty() {
        return Next::Continue;
    }
    let frame = match decode_request(line) {
        Ok(frame) => frame,
        Err(failure) => {
            return send(outbox, failure.id, error(failure.code, failure.message));
        }
    };
    let id = Some(frame.id);
    match (&*session, frame.request) {
        (
            Session::AwaitingHello,
            Request::Hello {
                version,
                role,
                token,
                robot,
            },
        ) => {
            if let Some(refusal) = refuse_hello(version, token.as_deref(), &shared.config) {
                send(outbox, id, refusal);
                return Next::Close;
            }
            let response = join_session(role, robot, client, shared, session, outbox);
            send(outbox, id, response)
        }
        (Session::AwaitingHello, request) => {
            let message = format!(
                "`{}` before `hello`: open the session with `hello` first",
                request.kind()
            );
            send(outbox, id, error(ErrorCode::OutOfOrder, message))
        }
        (Session::Open { .. }, Request::Hello { .. }) => send(
            outbox,
            id,
            error(ErrorCode::OutOfOrder, "the session is already open".into()),
        ),
        (Session::Open { role, body }, request) => {
            let session = (*role, *body);
            answer_open(request, frame.id, client, session, shared, outbox, delayed)
        }
    }
}

/// The error refusing a `hello` of another protocol version or without the right token, if any;
/// the caller closes the connection once it is sent.
fn refuse_hello(version: u32, token: Option<&str>, config: &Config) -> Option<Response> {
    if version != PROTOCOL_VERSION {
        let message = format!(
            "this monitor speaks protocol version {PROTOCOL_VERSION}, the client {version}"
        );
        return Some(error(ErrorCode::VersionMismatch, message));
    }
    if let Some(expected) = &config.token
        && !token.is_some_and(|given| constant_time_eq(given.as_bytes(), expected.as_bytes()))
    {
        let message = if token.is_none() {
            "a token is required"
        } else {
            "wrong token"
        };
        return Some(error(ErrorCode::Unauthorized, message.into()));
    }
    None
}

/// Joins the hub as `role` and, if the hub takes the client, opens the session; answers with the
/// welcome or the hub's refusal.
fn join_session(
    role: Role,
    robot: Option<RobotId>,
    client: ClientId,
    shared: &Arc<Shared>,
    session: &mut Session,
    outbox: &Outbox,
) -> Response {
    let joined = shared.hub().join(
        client,
        role,
        robot,
        outbox.clone(),
        shared.config.max_observers,
    );
    match joined {
        Err(refusal) => error(refusal.code, refusal.message),
        Ok(body) => {
            *session = Session::Open { role, body };
            let facts = session_facts(body, shared);
            let server = format!("monitor-server {}", env!("CARGO_PKG_VERSION"));
            Response::Welcome {
                version: PROTOCOL_VERSION,
                server,
                session: facts,
            }
        }
    }
}

/// What the welcome tells a new session about its body, the world and the server.
fn session_facts(body: Option<RobotId>, shared: &Shared) -> SessionFacts {
    let hub = shared.hub();
    let world = hub.world();
    SessionFacts {
        robot: body,
        robot_count: world.robot_count(),
        pitch: world.pitch().clone(),
        control_period_ns: world.control_period_ns(),
        clock: shared.config.clock,
        step: world.step_count(),
        placement_allowed: shared.config.allow_placement,
    }
}

/// Answers a request of an open session and queues the reply if it is due now; closes the
/// connection after `bye`.
fn answer_open(
    request: Request,
    id: u64,
    client: ClientId,
    session: (Role, Option<RobotId>),
    shared: &Arc<Shared>,
    outbox: &Outbox,
    delayed: &mut Delayed,
) -> Next {
    let bye = matches!(request, Request::Bye);
    match handle_open(request, id, client, session, shared) {
        Some(Reply::Typed(response)) => {
            send(outbox, Some(id), response);
        }
        Some(Reply::Encoded(line)) => outbox.reply(line),
        Some(Reply::Later(due, line)) => {
            delayed.bytes += line.len();
            delayed.replies.push_back((due, line));
        }
        None => {}
    }
    if bye { Next::Close } else { Next::Continue }
}

/// Answers a request of an open session; `None` when the reply comes later through the outbox.
fn handle_open(
    request: Request,
    id: u64,
    client: ClientId,
    (role, body): (Role, Option<RobotId>),
    shared: &Arc<Shared>,
) -> Option<Reply> {
    let reply = |response| Some(Reply::Typed(response));
    match request {
        Request::Hello { .. } => unreachable!("handled by the caller"),
        Request::Ping => reply(pong(shared)),
        Request::Positions => Some(positions(id, shared)),
        Request::Subscribe {
            every_steps,
            truth,
            batch,
        } => {
            let wanted = Subscription {
                every_steps,
                truth,
                batch,
            };
            reply(subscribe(wanted, client, role, shared))
        }
        Request::Unsubscribe => {
            shared.hub().subscribe(client, None);
            reply(Response::Unsubscribed)
        }
        Request::Walk { command } => walk(command, id, body, shared).map(Reply::Typed),
        Request::Readings => reply(readings(body, shared)),
        Request::PlaceRobot { robot, pose } => {
            reply(place_robot(robot, pose, client, role, shared))
        }
        Request::PlaceBall { position } => reply(place_ball(position, shared)),
        Request::Bye => reply(Response::Goodbye),
    }
}

/// Answers `ping` with the world's step and time.
fn pong(shared: &Shared) -> Response {
    let (step, time_ns) = {
        let hub = shared.hub();
        (hub.world().step_count(), hub.world().time_ns())
    };
    Response::Pong { step, time_ns }
}

/// Answers `positions` with the overhead camera's latest frame, now or, under a real-time clock
/// with a monitor latency, once the latency has passed.
fn positions(id: u64, shared: &Shared) -> Reply {
    let observation = shared.hub().encoded_observation();
    let line = positions_frame(Some(id), &observation, None);
    let latency = shared.config.monitor_latency;
    if matches!(shared.config.clock, ClockMode::RealTime { .. }) && !latency.is_zero() {
        // Held by the connection, as a slow network would hold it, without blocking the connection.
        Reply::Later(Instant::now() + latency, line)
    } else {
        Reply::Encoded(line)
    }
}

/// Answers `subscribe`: checks the request, then replaces the client's subscription.
fn subscribe(wanted: Subscription, client: ClientId, role: Role, shared: &Shared) -> Response {
    if wanted.every_steps == 0 {
        return error(
            ErrorCode::OutOfRange,
            "`every_steps` must be at least 1".into(),
        );
    }
    if !(1..=MAX_BATCH).contains(&wanted.batch) {
        return error(
            ErrorCode::OutOfRange,
            format!("`batch` must be between 1 and {MAX_BATCH}"),
        );
    }
    if wanted.truth && role != Role::Observer {
        return error(
            ErrorCode::Forbidden,
            "only observers may see the ground truth".into(),
        );
    }
    shared.hub().subscribe(client, Some(wanted));
    Response::Subscribed {
        every_steps: wanted.every_steps,
    }
}

/// Hands `walk` to the hub; `None` when it is taken, as the reply comes through the outbox once
/// the world has executed the period.
fn walk(
    command: WalkingCommand,
    id: u64,
    body: Option<RobotId>,
    shared: &Shared,
) -> Option<Response> {
    let Some(body) = body else {
        return Some(error(
            ErrorCode::Forbidden,
            "an observer has no body to walk".into(),
        ));
    };
    let walked = shared.hub().walk(body, command, id);
    match walked {
        Ok(()) => None,
        Err(refusal) => Some(error(refusal.code, refusal.message)),
    }
}

/// Answers `readings` with the body's onboard readings of the current period.
fn readings(body: Option<RobotId>, shared: &Shared) -> Response {
    let Some(body) = body else {
        return error(
            ErrorCode::Forbidden,
            "an observer has no onboard sensors".into(),
        );
    };
    let hub = shared.hub();
    let world = hub.world();
    match world.onboard_readings(body) {
        Ok(readings) => Response::Readings {
            step: world.step_count(),
            readings: *readings,
        },
        Err(failure) => error(ErrorCode::OutOfRange, failure.to_string()),
    }
}

/// Answers `place_robot`: moves the robot if placement is on and, for a robot, it is its own body.
fn place_robot(
    robot: RobotId,
    pose: Pose,
    client: ClientId,
    role: Role,
    shared: &Shared,
) -> Response {
    if !shared.config.allow_placement {
        return error(ErrorCode::Forbidden, PLACEMENT_OFF.into());
    }
    let mut hub = shared.hub();
    if role == Role::Robot && !hub.owns(client, robot) {
        error(
            ErrorCode::Forbidden,
            format!("robot {} is not this connection's body", robot.0),
        )
    } else {
        match hub.place_robot(robot, pose) {
            Ok(()) => Response::Placed {
                step: hub.world().step_count(),
            },
            Err(failure) => error(ErrorCode::OutOfRange, failure.to_string()),
        }
    }
}

/// Answers `place_ball`: moves the ball if placement is on.
fn place_ball(position: Point2<f64>, shared: &Shared) -> Response {
    if !shared.config.allow_placement {
        return error(ErrorCode::Forbidden, PLACEMENT_OFF.into());
    }
    let mut hub = shared.hub();
    match hub.place_ball(position) {
        Ok(()) => Response::Placed {
            step: hub.world().step_count(),
        },
        Err(failure) => error(ErrorCode::OutOfRange, failure.to_string()),
    }
}

const PLACEMENT_OFF: &str = "placement is off; start the server with --allow-placement";

/// Compares two byte strings in time that depends only on their lengths.
fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}
