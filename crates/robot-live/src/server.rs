//! The live view's WebSocket server: a thread of its own with a one-thread tokio runtime, one task per viewer.
//!
//! A viewer's task negotiates `foxglove.websocket.v1`, says `serverInfo` (the learning's one session, the `time`
//! capability, and the parameters' when the server takes the learning's controls) and `advertise`, then answers
//! its requests and writes what its queue in the [`LiveFeed`] holds, with the learning's time after it, whenever
//! it is woken, and the changes of the parameters it subscribed to at every tick. Writing to a viewer that does
//! not read blocks only its own task (its queue meanwhile drops the oldest messages); the shutdown is watched
//! while writing too, so stopping never waits for a viewer.

use std::net::SocketAddr;
use std::thread::JoinHandle;
use std::time::Duration;

use futures_util::{SinkExt, StreamExt};
use robot_client::learning::LearningControls;
use tokio::net::{TcpListener, TcpSocket, TcpStream};
use tokio::sync::watch;
use tokio::task::JoinSet;
use tokio_tungstenite::WebSocketStream;
use tokio_tungstenite::tungstenite::handshake::server::{ErrorResponse, Request, Response};
use tokio_tungstenite::tungstenite::http::{HeaderValue, StatusCode};
use tokio_tungstenite::tungstenite::protocol::CloseFrame;
use tokio_tungstenite::tungstenite::protocol::frame::coding::CloseCode;
use tokio_tungstenite::tungstenite::{Error as WsError, Message};

use crate::config::LiveConfig;
use crate::error::LiveError;
use crate::feed::{LiveFeed, Seat};
use crate::parameters::{self, Subscriptions};
use crate::protocol::{
    ClientOp, SUBPROTOCOL, StatusLevel, advertise, parameter_values, parse_client_op, server_info,
    status,
};

/// How long a connection may take to complete its WebSocket handshake.
const HANDSHAKE_TIMEOUT: Duration = Duration::from_secs(10);

/// How often a viewer's connection takes what waits in its queue (sooner when the queue fills past
/// [`WAKE_BYTES`](crate::feed::WAKE_BYTES)): a paced learning's periods reach the viewer within this. It also
/// bounds the time frames: one per take at most, so at most 50 a second while the learning writes little, as
/// often as a display refreshes and no more.
const DRAIN_EVERY: Duration = Duration::from_millis(20);

/// How long the server waits, when it stops, for the viewers' tasks to send their close frames.
const CLOSE_GRACE: Duration = Duration::from_millis(500);

/// The reason a viewer's close frame gives when the learning ends (a stop gives its own: [`LiveServer::stop_with_reason`]).
const LEARNING_OVER: &str = "the learning is over";

/// The longest reason a close frame carries: a control frame's 125 bytes less the close code's 2.
const MAX_REASON_BYTES: usize = 123;

/// The live view of a learning: a Foxglove WebSocket server on a thread of its own, fed by the logger through
/// its [`LiveFeed`]. It stops when dropped (or with [`LiveServer::stop`]), closing every viewer.
#[derive(Debug)]
pub struct LiveServer {
    address: SocketAddr,
    feed: LiveFeed,
    /// `None` while serving; the reason the viewers are told once stopping.
    shutdown: watch::Sender<Option<String>>,
    thread: Option<JoinHandle<()>>,
}

impl LiveServer {
    /// Listens on `config.address` and serves viewers from a thread of its own.
    ///
    /// # Errors
    ///
    /// [`LiveError::BeyondLoopback`] for an address beyond loopback without `config.beyond_loopback`,
    /// [`LiveError::Listen`] when the address cannot be listened on (in use, not this machine's).
    pub fn start(config: &LiveConfig) -> Result<LiveServer, LiveError> {
        LiveServer::serve(config, None)
    }

    /// As [`LiveServer::start`], and the viewers also get and set the learning's `controls` as the protocol's
    /// parameters (`paused`, `pace`, `checkpoint`, and what the learning says back): hand the same controls to
    /// the learning (`robot_client::LearnOptions::controls`).
    ///
    /// # Errors
    ///
    /// As [`LiveServer::start`].
    pub fn start_with_controls(
        config: &LiveConfig,
        controls: LearningControls,
    ) -> Result<LiveServer, LiveError> {
        LiveServer::serve(config, Some(controls))
    }

    fn serve(
        config: &LiveConfig,
        controls: Option<LearningControls>,
    ) -> Result<LiveServer, LiveError> {
        let address = config.address;
        if !address.ip().is_loopback() && !config.beyond_loopback {
            return Err(LiveError::BeyondLoopback { address });
        }
        let listen_error = |error| LiveError::Listen { address, error };
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(listen_error)?;
        let listener = {
            let _entered = runtime.enter();
            listen(address, config.send_buffer_bytes).map_err(listen_error)?
        };
        let address = listener.local_addr().map_err(listen_error)?;
        let feed = LiveFeed::new(config.max_queued_bytes, config.max_viewers);
        let (shutdown, stop) = watch::channel(None);
        let served = feed.clone();
        let thread = std::thread::Builder::new()
            .name("live-view".into())
            .spawn(move || runtime.block_on(serve(listener, served, controls, stop)))
            .map_err(listen_error)?;
        tracing::info!(%address, "live view listening (Foxglove: Open connection → Foxglove WebSocket)");
        Ok(LiveServer {
            address,
            feed,
            shutdown,
            thread: Some(thread),
        })
    }

    /// The address the server listens on (with the port chosen, when port 0 was asked for).
    #[must_use]
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// The feed the logger publishes into.
    #[must_use]
    pub fn feed(&self) -> LiveFeed {
        self.feed.clone()
    }

    /// The session every viewer's `serverInfo` names: one for the learning's whole life, whoever connects and
    /// reconnects.
    #[must_use]
    pub fn session_id(&self) -> &str {
        self.feed.session_id()
    }

    /// The URL a viewer connects to.
    #[must_use]
    pub fn url(&self) -> String {
        format!("ws://{}", self.address)
    }

    /// Closes every viewer, telling it the learning is over, and stops the server; returns when its thread is
    /// done.
    pub fn stop(mut self) {
        self.stop_and_join(LEARNING_OVER);
    }

    /// As [`LiveServer::stop`], the viewers told `reason` instead (e.g. that the learning stopped on a signal and
    /// resumes later), cut to the 123 bytes a close frame holds.
    pub fn stop_with_reason(mut self, reason: &str) {
        self.stop_and_join(reason);
    }

    fn stop_and_join(&mut self, reason: &str) {
        let mut end = reason.len().min(MAX_REASON_BYTES);
        while !reason.is_char_boundary(end) {
            end -= 1;
        }
        // A stop already sent (a `stop` before the drop) keeps its reason.
        self.shutdown.send_if_modified(|state| {
            let first = state.is_none();
            if first {
                *state = Some(reason[..end].to_owned());
            }
            first
        });
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for LiveServer {
    fn drop(&mut self) {
        self.stop_and_join(LEARNING_OVER);
    }
}

/// A listener on `address` whose connections' send buffers are `send_buffer_bytes`: what the system holds for a
/// slow viewer is stale by the time it is read, so it is kept small and the viewer's queue, which drops the
/// oldest messages, takes the rest.
fn listen(address: SocketAddr, send_buffer_bytes: u32) -> std::io::Result<TcpListener> {
    let socket = if address.is_ipv4() {
        TcpSocket::new_v4()?
    } else {
        TcpSocket::new_v6()?
    };
    socket.set_reuseaddr(true)?;
    socket.set_send_buffer_size(send_buffer_bytes)?;
    socket.bind(address)?;
    socket.listen(64)
}

/// Accepts viewers until the shutdown, then gives their tasks a moment to close.
async fn serve(
    listener: TcpListener,
    feed: LiveFeed,
    controls: Option<LearningControls>,
    mut stop: watch::Receiver<Option<String>>,
) {
    let mut viewers = JoinSet::new();
    loop {
        tokio::select! {
            _ = stop.changed() => break,
            accepted = listener.accept() => match accepted {
                Ok((stream, peer)) => {
                    let _ = stream.set_nodelay(true);
                    viewers.spawn(viewer(stream, peer, feed.clone(), controls.clone(), stop.clone()));
                }
                // Out of descriptors, a connection reset before it was accepted: the next one may do.
                Err(error) => tracing::warn!(%error, "the live view could not accept a viewer"),
            },
            Some(_) = viewers.join_next(), if !viewers.is_empty() => {}
        }
    }
    let closing = async { while viewers.join_next().await.is_some() {} };
    if tokio::time::timeout(CLOSE_GRACE, closing).await.is_err() {
        viewers.abort_all();
    }
}

/// Accepts the handshake only for the Foxglove subprotocol, and says it was chosen.
#[allow(clippy::result_large_err)] // The signature is tungstenite's.
fn negotiate(request: &Request, mut response: Response) -> Result<Response, ErrorResponse> {
    let offered = request
        .headers()
        .get_all("sec-websocket-protocol")
        .iter()
        .filter_map(|value| value.to_str().ok())
        .flat_map(|value| value.split(','))
        .any(|protocol| protocol.trim() == SUBPROTOCOL);
    if !offered {
        let mut refusal = ErrorResponse::new(Some(format!(
            "this is a Foxglove WebSocket server: ask for the subprotocol {SUBPROTOCOL}"
        )));
        *refusal.status_mut() = StatusCode::BAD_REQUEST;
        return Err(refusal);
    }
    response.headers_mut().insert(
        "sec-websocket-protocol",
        HeaderValue::from_static(SUBPROTOCOL),
    );
    Ok(response)
}

/// Serves one viewer from its handshake to its close (or the server's).
async fn viewer(
    stream: TcpStream,
    peer: SocketAddr,
    feed: LiveFeed,
    controls: Option<LearningControls>,
    mut stop: watch::Receiver<Option<String>>,
) {
    let handshake = tokio_tungstenite::accept_hdr_async(stream, negotiate);
    let mut socket = match tokio::time::timeout(HANDSHAKE_TIMEOUT, handshake).await {
        Ok(Ok(socket)) => socket,
        Ok(Err(error)) => {
            tracing::info!(%peer, %error, "a live viewer's handshake failed");
            return;
        }
        Err(_) => {
            tracing::info!(%peer, "a live viewer did not complete its handshake in time");
            return;
        }
    };
    let seat = match feed.join(peer) {
        Ok(seat) => seat,
        Err(reason) => {
            let _ = socket
                .send(Message::Close(Some(CloseFrame {
                    code: CloseCode::Again,
                    reason: reason.into(),
                })))
                .await;
            return;
        }
    };
    let mut viewer = Conversation {
        feed: &feed,
        seat: &seat,
        controls: controls.as_ref(),
        parameters: Subscriptions::default(),
    };
    let ending = tokio::select! {
        ending = viewer.converse(&mut socket) => ending,
        _ = stop.changed() => Ending::Shutdown,
    };
    if let Ending::Shutdown = ending {
        // What the learning published last may still wait for the next tick (its messages, the parameters' last
        // changes): it goes out before the close, in the grace a viewer that does not read cannot stretch.
        let mut frames = Vec::new();
        feed.take_frames(seat.id, &mut frames);
        let update = viewer.updates();
        let reason = stop.borrow().clone().unwrap_or_default();
        let close = Message::Close(Some(CloseFrame {
            code: CloseCode::Away,
            reason: reason.into(),
        }));
        let last = async {
            write_frames(&mut socket, &mut frames).await?;
            if let Some(update) = update {
                socket.send(Message::text(update)).await?;
            }
            socket.send(close).await
        };
        let _ = tokio::time::timeout(CLOSE_GRACE, last).await;
    }
    feed.leave(seat.id);
    tracing::debug!(%peer, ?ending, "a live viewer's connection ended");
}

/// Why a viewer's connection ended.
#[derive(Debug)]
enum Ending {
    /// The viewer closed it, or it was lost.
    Viewer,
    /// The server is stopping.
    Shutdown,
}

/// One viewer's conversation: its seat in the feed, the learning's controls if the server takes them, and its
/// subscriptions to their parameters.
struct Conversation<'a> {
    feed: &'a LiveFeed,
    seat: &'a Seat,
    controls: Option<&'a LearningControls>,
    parameters: Subscriptions,
}

impl Conversation<'_> {
    /// The viewer's session: the server's hello, then its requests, its queued messages and its parameters'
    /// changes, until it goes.
    async fn converse(&mut self, socket: &mut WebSocketStream<TcpStream>) -> Ending {
        let hello = [
            server_info(self.feed.session_id(), self.controls.is_some()),
            advertise(),
        ];
        for text in hello {
            if socket.send(Message::text(text)).await.is_err() {
                return Ending::Viewer;
            }
        }
        let mut frames = Vec::new();
        let mut tick = tokio::time::interval(DRAIN_EVERY);
        tick.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
        loop {
            tokio::select! {
                incoming = socket.next() => {
                    let replies = match incoming {
                        Some(Ok(Message::Text(text))) => self.request(&text),
                        Some(Ok(Message::Binary(_))) => vec![status(
                            StatusLevel::Error,
                            "this server takes no binary messages (it publishes, it does not subscribe)",
                        )],
                        Some(Ok(Message::Close(_)) | Err(_)) | None => return Ending::Viewer,
                        // tungstenite answers pings itself.
                        Some(Ok(_)) => Vec::new(),
                    };
                    for reply in replies {
                        if socket.send(Message::text(reply)).await.is_err() {
                            return Ending::Viewer;
                        }
                    }
                }
                () = self.seat.wake.notified() => {
                    self.feed.take_frames(self.seat.id, &mut frames);
                    if write_frames(socket, &mut frames).await.is_err() {
                        return Ending::Viewer;
                    }
                }
                _ = tick.tick() => {
                    self.feed.take_frames(self.seat.id, &mut frames);
                    if !frames.is_empty() && write_frames(socket, &mut frames).await.is_err() {
                        return Ending::Viewer;
                    }
                    if let Some(update) = self.updates()
                        && socket.send(Message::text(update)).await.is_err()
                    {
                        return Ending::Viewer;
                    }
                }
            }
        }
    }

    /// The `parameterValues` of the parameters the viewer subscribed to that changed since it was told, if any.
    fn updates(&mut self) -> Option<String> {
        self.parameters.updates(self.controls?)
    }

    /// Answers one text request: the frames to send back (`status`, `parameterValues`), in order.
    fn request(&mut self, text: &str) -> Vec<String> {
        let refused = |reason: &str| status(StatusLevel::Error, reason);
        let op = match parse_client_op(text, self.controls.is_some()) {
            Ok(op) => op,
            Err(reason) => return vec![refused(&reason)],
        };
        let viewer = self.seat.id;
        let (feed, parameters) = (self.feed, &mut self.parameters);
        let Some(controls) = self.controls.filter(|_| op.is_about_parameters()) else {
            return match op {
                ClientOp::Subscribe { subscriptions } => feed
                    .subscribe(viewer, &subscriptions)
                    .err()
                    .map(|reason| refused(&reason))
                    .into_iter()
                    .collect(),
                ClientOp::Unsubscribe { subscription_ids } => {
                    feed.unsubscribe(viewer, &subscription_ids);
                    Vec::new()
                }
                // Refused by the parse without controls.
                _ => Vec::new(),
            };
        };
        let mut replies = Vec::new();
        match op {
            ClientOp::GetParameters {
                parameter_names,
                id,
            } => {
                let unknown = parameters::unknown(&parameter_names);
                if !unknown.is_empty() {
                    let reason =
                        format!("{}: the others are answered", parameters::no_such(&unknown));
                    replies.push(status(StatusLevel::Warning, &reason));
                }
                let values = parameters::values(controls, &parameter_names);
                parameters.told(&values);
                replies.push(parameter_values(&values, id.as_deref()));
            }
            ClientOp::SetParameters {
                parameters: settings,
                id,
            } => {
                if let Err(reason) = parameters::set(controls, &settings) {
                    replies.push(refused(&format!(
                        "setParameters refused, nothing changed: {reason}"
                    )));
                }
                if id.is_some() {
                    let names = parameters::named(&settings);
                    let values = if names.is_empty() {
                        Vec::new()
                    } else {
                        parameters::values(controls, &names)
                    };
                    parameters.told(&values);
                    replies.push(parameter_values(&values, id.as_deref()));
                }
            }
            ClientOp::SubscribeParameterUpdates { parameter_names } => {
                if let Err(reason) = parameters.subscribe(&parameter_names) {
                    replies.push(refused(&reason));
                }
            }
            ClientOp::UnsubscribeParameterUpdates { parameter_names } => {
                parameters.unsubscribe(&parameter_names);
            }
            ClientOp::Subscribe { .. } | ClientOp::Unsubscribe { .. } => {}
        }
        replies
    }
}

/// Writes `frames` (and empties it), flushing once at the end.
async fn write_frames(
    socket: &mut WebSocketStream<TcpStream>,
    frames: &mut Vec<Vec<u8>>,
) -> Result<(), WsError> {
    for frame in frames.drain(..) {
        socket.feed(Message::binary(frame)).await?;
    }
    socket.flush().await
}
