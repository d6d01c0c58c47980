//! One client's connection: reads whole frames, answers them, and writes what the hub pushes.
//!
//! The session goes through two states: before `hello` only `hello` is accepted; after it the client is a robot
//! (owning one body) or an observer. Any bad frame is answered with an error naming the problem and the connection
//! stays open, except for the few errors that close it (version mismatch, wrong token, oversized frame, idle).

use std::sync::{Arc, Mutex, MutexGuard};

use futures_util::{SinkExt, StreamExt};
use nalgebra::Point2;
use sim::{Pose, RobotId, WalkingCommand};
use tokio::net::TcpStream;
use tokio::sync::{broadcast, mpsc};
use tokio::time::{Instant, sleep_until};
use tokio_util::codec::Framed;

use crate::config::Config;
use crate::hub::{ClientId, Hub, OUTBOX_CAPACITY, Subscription, positions_frame};
use crate::line_codec::{Line, LineCodec, LineError};
use crate::protocol::{
    ClockMode, ErrorCode, MAX_BATCH, PROTOCOL_VERSION, Request, Response, ResponseFrame, Role,
    SessionFacts, decode_request, encode,
};

/// What the server shares with every connection.
pub(crate) struct Shared {
    pub(crate) hub: Mutex<Hub>,
    pub(crate) config: Config,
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

/// A reply to send now.
enum Reply {
    /// A response to encode.
    Typed(Response),
    /// A frame already encoded (the camera frame is encoded once per step, not once per request).
    Encoded(String),
}

/// What to do after handling a frame.
enum Next {
    Continue,
    Close,
}

/// Serves one connection until the client leaves, misbehaves fatally, idles out, or the server shuts down.
pub(crate) async fn serve(
    stream: TcpStream,
    client: ClientId,
    shared: Arc<Shared>,
    mut shutdown: broadcast::Receiver<()>,
) {
    let _ = stream.set_nodelay(true);
    let mut framed = Framed::new(stream, LineCodec::new(shared.config.max_frame_bytes));
    let (outbox, mut inbox) = mpsc::channel::<String>(OUTBOX_CAPACITY);
    let mut session = Session::AwaitingHello;
    let idle_timeout = shared.config.idle_timeout;
    let mut idle_deadline = Instant::now() + idle_timeout;
    loop {
        tokio::select! {
            frame = framed.next() => {
                idle_deadline = Instant::now() + idle_timeout;
                // Whatever was pushed before this request goes out before its reply.
                shared.hub().release_held(client);
                if write_waiting_pushes(&mut framed, &mut inbox).await.is_err() {
                    break;
                }
                let next = match frame {
                    None => Next::Close,
                    Some(Ok(Line::Text(line))) => {
                        handle_line(&line, client, &shared, &mut session, &outbox, &mut framed).await
                    }
                    Some(Ok(Line::NotUtf8)) => {
                        send(&mut framed, None, error(ErrorCode::Malformed, "a frame must be UTF-8 text".into())).await
                    }
                    Some(Ok(Line::Truncated)) => {
                        let message = "the connection closed in the middle of a frame".to_owned();
                        let _ = send(&mut framed, None, error(ErrorCode::Malformed, message)).await;
                        Next::Close
                    }
                    Some(Err(LineError::TooLong)) => {
                        let message = format!("a frame may be at most {} bytes", shared.config.max_frame_bytes);
                        let _ = send(&mut framed, None, error(ErrorCode::FrameTooLarge, message)).await;
                        Next::Close
                    }
                    Some(Err(LineError::Io(failure))) => {
                        tracing::debug!(client, %failure, "reading failed");
                        Next::Close
                    }
                };
                if let Next::Close = next {
                    break;
                }
            }
            Some(line) = inbox.recv() => {
                if framed.send(line).await.is_err() {
                    break;
                }
            }
            _ = sleep_until(idle_deadline) => {
                let message = format!("nothing arrived for {} s", idle_timeout.as_secs_f64());
                let _ = send(&mut framed, None, error(ErrorCode::IdleTimeout, message)).await;
                break;
            }
            _ = shutdown.recv() => {
                let _ = send(&mut framed, None, error(ErrorCode::ShuttingDown, "the monitor is shutting down".into())).await;
                break;
            }
        }
    }
    if let Session::Open { .. } = session {
        shared.hub().leave(client);
    }
    tracing::debug!(client, "connection closed");
}

/// Writes the pushes waiting in the inbox, if any.
async fn write_waiting_pushes(
    framed: &mut Framed<TcpStream, LineCodec>,
    inbox: &mut mpsc::Receiver<String>,
) -> Result<(), LineError> {
    let mut waiting = false;
    while let Ok(line) = inbox.try_recv() {
        framed.feed(line).await?;
        waiting = true;
    }
    if waiting {
        framed.flush().await?;
    }
    Ok(())
}

fn error(code: ErrorCode, message: String) -> Response {
    Response::Error { code, message }
}

async fn send(
    framed: &mut Framed<TcpStream, LineCodec>,
    id: Option<u64>,
    response: Response,
) -> Next {
    match framed.send(encode(&ResponseFrame { id, response })).await {
        Ok(()) => Next::Continue,
        Err(_) => Next::Close,
    }
}

/// Answers one text frame: decodes it and dispatches it on the session's state.
async fn handle_line(
    line: &str,
    client: ClientId,
    shared: &Arc<Shared>,
    session: &mut Session,
    outbox: &mpsc::Sender<String>,
    framed: &mut Framed<TcpStream, LineCodec>,
) -> Next {
    let line = line.trim();
    if line.is_empty() {
        return Next::Continue;
    }
    let frame = match decode_request(line) {
        Ok(frame) => frame,
        Err(failure) => {
            return send(framed, failure.id, error(failure.code, failure.message)).await;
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
                let _ = send(framed, id, refusal).await;
                return Next::Close;
            }
            let response = join_session(role, robot, client, shared, session, outbox);
            send(framed, id, response).await
        }
        (Session::AwaitingHello, request) => {
            let message = format!(
                "`{}` before `hello`: open the session with `hello` first",
                request.kind()
            );
            send(framed, id, error(ErrorCode::OutOfOrder, message)).await
        }
        (Session::Open { .. }, Request::Hello { .. }) => {
            send(
                framed,
                id,
                error(ErrorCode::OutOfOrder, "the session is already open".into()),
            )
            .await
        }
        (Session::Open { role, body }, request) => {
            let session = (*role, *body);
            answer_open(request, frame.id, client, session, shared, outbox, framed).await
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
    outbox: &mpsc::Sender<String>,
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

/// Answers a request of an open session and sends the reply if it is due now; closes the
/// connection after `bye`, or if sending fails.
async fn answer_open(
    request: Request,
    id: u64,
    client: ClientId,
    session: (Role, Option<RobotId>),
    shared: &Arc<Shared>,
    outbox: &mpsc::Sender<String>,
    framed: &mut Framed<TcpStream, LineCodec>,
) -> Next {
    let bye = matches!(request, Request::Bye);
    let sent = match handle_open(request, id, client, session, shared, outbox) {
        Some(Reply::Typed(response)) => send(framed, Some(id), response).await,
        Some(Reply::Encoded(line)) => match framed.send(line).await {
            Ok(()) => Next::Continue,
            Err(_) => Next::Close,
        },
        None => Next::Continue,
    };
    match sent {
        Next::Continue if !bye => Next::Continue,
        _ => Next::Close,
    }
}

/// Answers a request of an open session; `None` when the reply comes later through the outbox.
fn handle_open(
    request: Request,
    id: u64,
    client: ClientId,
    (role, body): (Role, Option<RobotId>),
    shared: &Arc<Shared>,
    outbox: &mpsc::Sender<String>,
) -> Option<Reply> {
    let reply = |response| Some(Reply::Typed(response));
    match request {
        Request::Hello { .. } => unreachable!("handled by the caller"),
        Request::Ping => reply(pong(shared)),
        Request::Positions => positions(id, shared, outbox),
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
/// with a monitor latency, later through the outbox (`None`).
fn positions(id: u64, shared: &Shared, outbox: &mpsc::Sender<String>) -> Option<Reply> {
    let observation = shared.hub().encoded_observation();
    let line = positions_frame(Some(id), &observation, None);
    let latency = shared.config.monitor_latency;
    if matches!(shared.config.clock, ClockMode::RealTime { .. }) && !latency.is_zero() {
        // Delay the reply without blocking the connection, as a slow network would.
        let outbox = outbox.clone();
        tokio::spawn(async move {
            tokio::time::sleep(latency).await;
            let _ = outbox.send(line).await;
        });
        None
    } else {
        Some(Reply::Encoded(line))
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
