//! One blocking JSON-lines session with the monitor server (the `protocol` crate): whole frames out, whole
//! frames in, replies matched to requests by id, pushes handed to the caller. The body, the monitor and the log's
//! ground-truth reader all speak through it.

use std::io::{BufRead, BufReader, ErrorKind, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Instant;

use protocol::{
    ErrorCode, PROTOCOL_VERSION, Request, RequestFrame, Response, ResponseFrame, Role,
    SessionFacts, encode,
};
use sim::RobotId;

use super::{Heartbeat, LinkConfig};
use crate::error::ClientError;

/// How a session's socket is set up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SessionOptions {
    /// The role the session opens with.
    pub role: Role,
    /// The body asked for (robots only; any free one when `None`).
    pub robot: Option<RobotId>,
    /// The read buffer's size, in bytes.
    pub read_buffer_bytes: usize,
}

impl SessionOptions {
    /// A session in `role`, asking for body `robot`, with the standard buffer.
    #[must_use]
    pub fn new(role: Role, robot: Option<RobotId>) -> SessionOptions {
        SessionOptions {
            role,
            robot,
            read_buffer_bytes: 8 * 1024,
        }
    }
}

/// What a session does with the frames the monitor pushes (frames without an id) while it waits for a reply.
pub trait Pushes {
    /// Offers a raw line before it is decoded as a general frame; `true` when the line was a push this consumed
    /// (a fast path for a push that is read often).
    fn take_line(&mut self, _line: &str) -> bool {
        false
    }

    /// A decoded push that does not close the session.
    fn push(&mut self, response: Response);
}

/// Pushes that are not wanted: each is dropped (and traced).
#[derive(Debug, Clone, Copy, Default)]
pub struct IgnorePushes;

impl Pushes for IgnorePushes {
    fn push(&mut self, response: Response) {
        tracing::debug!(?response, "ignored a pushed frame");
    }
}

/// One open session with the monitor server over a blocking TCP socket.
///
/// A read never blocks for ever: while it waits, the session sends a `ping` after every heartbeat interval of
/// quiet (the monitor answers one at once, even while a lockstep `walk` waits at the barrier), and declares the
/// connection lost when nothing at all (reply, pong or push) has arrived for the heartbeat's timeout: a frozen
/// monitor or a half-open link then takes the reconnection path like a closed one. Pings touch no world, and
/// their pongs are told from the awaited reply by id.
#[derive(Debug)]
pub struct JsonLinesSession {
    address: SocketAddr,
    reader: BufReader<TcpStream>,
    writer: TcpStream,
    next_id: u64,
    /// The line being read; a read cut short by the heartbeat's timeout keeps its bytes here.
    line: Vec<u8>,
    facts: SessionFacts,
    broken: bool,
    /// The monitor closed the session because the client had sent nothing for its idle timeout.
    closed_idle: bool,
    heartbeat: Heartbeat,
    /// Since when the read under way has heard nothing (the start of the wait, or the last byte).
    quiet_since: Instant,
}

impl JsonLinesSession {
    /// Connects to `link` and opens the session with `hello`; the pushes that arrive before the `welcome` go to
    /// `pushes`.
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the monitor cannot be reached, [`ClientError::Refused`] when it
    /// refuses the session (version, token, no free body), [`ClientError::Protocol`] for an unexpected reply.
    pub fn open(
        link: &LinkConfig,
        options: SessionOptions,
        pushes: &mut impl Pushes,
    ) -> Result<JsonLinesSession, ClientError> {
        let address = link.address;
        let heartbeat = link.heartbeat;
        heartbeat.validate()?;
        let lost = |error: std::io::Error| ClientError::ConnectionLost {
            address: address.to_string(),
            reason: error.to_string(),
        };
        // A monitor that does not even complete the handshake is as lost as one that stops answering.
        let stream = TcpStream::connect_timeout(&address, heartbeat.timeout).map_err(|error| {
            ClientError::Unreachable {
                address: address.to_string(),
                reason: error.to_string(),
            }
        })?;
        stream.set_nodelay(true).map_err(lost)?;
        // Reads wake up every interval to ping; a write that cannot drain for the timeout is a dead link too.
        stream
            .set_read_timeout(Some(heartbeat.interval))
            .map_err(lost)?;
        stream
            .set_write_timeout(Some(heartbeat.timeout))
            .map_err(lost)?;
        let writer = stream.try_clone().map_err(lost)?;
        let mut session = JsonLinesSession {
            address,
            reader: BufReader::with_capacity(options.read_buffer_bytes, stream),
            writer,
            next_id: 1,
            line: Vec::new(),
            facts: placeholder_facts(),
            broken: false,
            closed_idle: false,
            heartbeat,
            quiet_since: Instant::now(),
        };
        let hello = Request::Hello {
            version: PROTOCOL_VERSION,
            role: options.role,
            token: link.token.clone(),
            robot: options.robot,
        };
        match session.request(hello, pushes)? {
            Response::Welcome { session: facts, .. } => {
                session.facts = facts;
                Ok(session)
            }
            other => Err(ClientError::Protocol(format!(
                "expected `welcome`, got {other:?}"
            ))),
        }
    }

    /// Opens a session as [`open`](Self::open) does, again and again with the link's backoff
    /// ([`ReconnectPolicy`](super::ReconnectPolicy)), until it succeeds or the policy is used up: the way back
    /// after a lost connection.
    ///
    /// # Errors
    ///
    /// [`ClientError::ReconnectFailed`] when every attempt failed, or the first error that makes further attempts
    /// pointless (a refused token or version).
    pub fn reopen(
        link: &LinkConfig,
        options: SessionOptions,
        pushes: &mut impl Pushes,
    ) -> Result<JsonLinesSession, ClientError> {
        let policy = link.reconnect;
        let mut delay = policy.initial_delay;
        let mut last = String::from("no attempt was made");
        for attempt in 1..=policy.attempts {
            if attempt > 1 {
                std::thread::sleep(delay);
                delay = (delay * 2).min(policy.max_delay);
            }
            match JsonLinesSession::open(link, options, pushes) {
                Ok(session) => {
                    tracing::info!(attempt, address = %link.address, role = ?options.role, "reconnected to the monitor");
                    return Ok(session);
                }
                // The server may not have noticed the old connection's end yet: its body is still owned.
                Err(ClientError::Refused {
                    code: ErrorCode::NoBody,
                    message,
                    ..
                }) => last = message,
                Err(
                    ClientError::ConnectionLost { reason, .. }
                    | ClientError::Unreachable { reason, .. },
                ) => last = reason,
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

    /// Closes the connection both ways, so that the monitor sees it end now. A client that counts its link as lost
    /// while the monitor still holds it (a monitor frozen past the link timeout, then continued) closes it before
    /// it opens a new one: the monitor gives a robot to one connection at a time.
    pub fn close(&mut self) {
        let _ = self.writer.shutdown(std::net::Shutdown::Both);
        self.broken = true;
    }

    /// The facts of the session, as the `welcome` gave them.
    #[must_use]
    pub fn facts(&self) -> &SessionFacts {
        &self.facts
    }

    /// Whether the monitor closed this session for idleness (`idle_timeout`): the monitor is there, it only let a
    /// connection go that had sent nothing for a while.
    #[must_use]
    pub fn closed_for_idleness(&self) -> bool {
        self.closed_idle
    }

    /// Whether everything the monitor wrote so far has been read (nothing is buffered).
    #[must_use]
    pub fn nothing_buffered(&self) -> bool {
        self.reader.buffer().is_empty()
    }

    /// The error of a lost connection, after which the session refuses every request.
    fn lost(&mut self, reason: impl Into<String>) -> ClientError {
        self.broken = true;
        ClientError::ConnectionLost {
            address: self.address.to_string(),
            reason: reason.into(),
        }
    }

    /// Sends one request without waiting for its reply; returns its id.
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the session broke or the write failed.
    pub fn send(&mut self, request: Request) -> Result<u64, ClientError> {
        if self.broken {
            return Err(self.lost("the connection broke earlier"));
        }
        let id = self.next_id;
        self.next_id += 1;
        let mut text = encode(&RequestFrame { id, request });
        text.push('\n');
        if let Err(error) = self.writer.write_all(text.as_bytes()) {
            return Err(self.lost(error.to_string()));
        }
        Ok(id)
    }

    /// Reads one frame: `None` when `pushes` took it as a raw line, else the decoded frame.
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] on a closed or failed socket, [`ClientError::Protocol`] for a line that is
    /// not a frame.
    pub fn read_frame(
        &mut self,
        pushes: &mut impl Pushes,
    ) -> Result<Option<ResponseFrame>, ClientError> {
        self.read_line()?;
        let text = match std::str::from_utf8(&self.line) {
            Ok(text) => text.trim_end(),
            Err(error) => {
                return Err(ClientError::Protocol(format!(
                    "a frame that is not UTF-8: {error}"
                )));
            }
        };
        if pushes.take_line(text) {
            return Ok(None);
        }
        serde_json::from_str(text)
            .map(Some)
            .map_err(|error| ClientError::Protocol(format!("undecodable frame {text:?}: {error}")))
    }

    /// Reads one whole line into `self.line`, pinging after every heartbeat interval of quiet and failing as a
    /// lost connection after the heartbeat's timeout of silence.
    fn read_line(&mut self) -> Result<(), ClientError> {
        if self.broken {
            return Err(self.lost("the connection broke earlier"));
        }
        self.line.clear();
        // Silence counts from the start of this wait: a session left unused for a while is not dead for it.
        self.quiet_since = Instant::now();
        loop {
            let before = self.line.len();
            // `read_until` keeps in `line` the bytes it consumed before a timeout, so a frame cut by one is
            // completed by the next read.
            let read = self.reader.read_until(b'\n', &mut self.line);
            if self.line.len() > before {
                self.quiet_since = Instant::now();
            }
            match read {
                Ok(_) if self.line.ends_with(b"\n") => return Ok(()),
                Ok(0) if self.line.is_empty() => {
                    return Err(self.lost("the monitor closed the connection"));
                }
                Ok(_) => return Err(self.lost("the monitor closed the connection mid-frame")),
                Err(error)
                    if matches!(error.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) =>
                {
                    let silent = self.quiet_since.elapsed();
                    if silent >= self.heartbeat.timeout {
                        return Err(self.lost(format!(
                            "nothing heard from the monitor for {:.1} s (frozen, or the link is broken)",
                            silent.as_secs_f64()
                        )));
                    }
                    // Its pong (or anything else) proves the monitor alive; `request` skips it by its id.
                    self.send(Request::Ping)?;
                }
                Err(error) if error.kind() == ErrorKind::Interrupted => {}
                Err(error) => return Err(self.lost(error.to_string())),
            }
        }
    }

    /// Sends one request and waits for its reply, handing the pushes that arrive in between to `pushes`.
    ///
    /// # Errors
    ///
    /// [`ClientError::Refused`] for an error reply, [`ClientError::ConnectionLost`] when the connection dropped
    /// or the monitor closes it (shutting down, idle, a frame too large), [`ClientError::Protocol`] for a line that
    /// is not a frame.
    pub fn request(
        &mut self,
        request: Request,
        pushes: &mut impl Pushes,
    ) -> Result<Response, ClientError> {
        let kind = request.kind();
        let id = self.send(request)?;
        loop {
            let Some(frame) = self.read_frame(pushes)? else {
                continue;
            };
            match (frame.id, frame.response) {
                (Some(reply), Response::Error { code, message }) if reply == id => {
                    if closes_connection(code) {
                        self.closed_idle = code == ErrorCode::IdleTimeout;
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
                (None, Response::Error { code, message }) if closes_connection(code) => {
                    self.closed_idle = code == ErrorCode::IdleTimeout;
                    return Err(self.lost(format!("{code:?}: {message}")));
                }
                (None, other) => pushes.push(other),
            }
        }
    }
}

/// The facts of a session before its `welcome`.
fn placeholder_facts() -> SessionFacts {
    SessionFacts {
        robot: None,
        robot_count: 0,
        pitch: sim::Pitch::default(),
        control_period_ns: 0,
        clock: protocol::ClockMode::Lockstep,
        step: 0,
        placement_allowed: false,
    }
}

/// Whether an error with this code means the connection is gone but may come back (the server closes after it).
///
/// A version mismatch or a wrong token also closes, but retrying cannot help, so those are refusals.
#[must_use]
pub fn closes_connection(code: ErrorCode) -> bool {
    matches!(
        code,
        ErrorCode::ShuttingDown | ErrorCode::IdleTimeout | ErrorCode::FrameTooLarge
    )
}
