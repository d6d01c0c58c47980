//! One blocking JSON-lines session with the monitor server (`monitor_server::protocol`): whole frames out, whole
//! frames in, replies matched to requests by id, pushes handed to the caller. The body, the monitor and the log's
//! ground-truth reader all speak through it.

use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

use monitor_server::protocol::{
    ErrorCode, PROTOCOL_VERSION, Request, RequestFrame, Response, ResponseFrame, Role,
    SessionFacts, encode,
};
use sim::RobotId;

use super::LinkConfig;
use crate::error::ClientError;

/// How a session's socket is set up.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SessionOptions {
    /// The role the session opens with.
    pub role: Role,
    /// The body asked for (robots only; any free one when `None`).
    pub robot: Option<RobotId>,
    /// A read that waits longer than this fails as a lost connection (`None`: wait for ever).
    pub read_timeout: Option<Duration>,
    /// The read buffer's size, in bytes.
    pub read_buffer_bytes: usize,
}

impl SessionOptions {
    /// A session in `role`, asking for body `robot`, with no read timeout and the standard buffer.
    #[must_use]
    pub fn new(role: Role, robot: Option<RobotId>) -> SessionOptions {
        SessionOptions {
            role,
            robot,
            read_timeout: None,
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
#[derive(Debug)]
pub struct JsonLinesSession {
    address: SocketAddr,
    reader: BufReader<TcpStream>,
    writer: TcpStream,
    next_id: u64,
    line: String,
    facts: SessionFacts,
    broken: bool,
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
        let lost = |error: std::io::Error| ClientError::ConnectionLost {
            address: address.to_string(),
            reason: error.to_string(),
        };
        let stream = TcpStream::connect(address).map_err(lost)?;
        stream.set_nodelay(true).map_err(lost)?;
        stream
            .set_read_timeout(options.read_timeout)
            .map_err(lost)?;
        let writer = stream.try_clone().map_err(lost)?;
        let mut session = JsonLinesSession {
            address,
            reader: BufReader::with_capacity(options.read_buffer_bytes, stream),
            writer,
            next_id: 1,
            line: String::new(),
            facts: placeholder_facts(),
            broken: false,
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

    /// The facts of the session, as the `welcome` gave them.
    #[must_use]
    pub fn facts(&self) -> &SessionFacts {
        &self.facts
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
        self.line.clear();
        match self.reader.read_line(&mut self.line) {
            Ok(0) => return Err(self.lost("the monitor closed the connection")),
            Ok(_) => {}
            Err(error) => return Err(self.lost(error.to_string())),
        }
        let text = self.line.trim_end();
        if pushes.take_line(text) {
            return Ok(None);
        }
        serde_json::from_str(text)
            .map(Some)
            .map_err(|error| ClientError::Protocol(format!("undecodable frame {text:?}: {error}")))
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
        clock: monitor_server::protocol::ClockMode::Lockstep,
        step: 0,
        placement_allowed: false,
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
