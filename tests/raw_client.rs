//! A raw line-level client for the end-to-end tests of the server: sends anything, well-formed or not.

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::time::Duration;

use monitor_server::Config;
use protocol::{ErrorCode, Response, ResponseFrame};
use serde_json::{Value, json};
use sim::WorldConfig;

/// A raw line-level client, so tests can send anything, well-formed or not.
pub(crate) struct RawClient {
    reader: BufReader<TcpStream>,
    writer: TcpStream,
}

impl RawClient {
    pub(crate) fn connect(address: SocketAddr) -> RawClient {
        RawClient::over(TcpStream::connect(address).unwrap())
    }

    /// A client over a connected blocking stream, whose reads fail after 20 s rather than hang a test.
    fn over(stream: TcpStream) -> RawClient {
        stream
            .set_read_timeout(Some(Duration::from_secs(20)))
            .unwrap();
        RawClient {
            reader: BufReader::new(stream.try_clone().unwrap()),
            writer: stream,
        }
    }

    /// Connects with a receive buffer of a few kilobytes, so that a client that does not read backs the server
    /// up after kilobytes rather than after the tens of megabytes loopback otherwise buffers.
    pub(crate) fn connect_with_small_receive_buffer(address: SocketAddr) -> RawClient {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_io()
            .build()
            .unwrap();
        let stream = runtime.block_on(async {
            let socket = tokio::net::TcpSocket::new_v4().unwrap();
            socket.set_recv_buffer_size(4096).unwrap();
            socket.connect(address).await.unwrap()
        });
        let stream = stream.into_std().unwrap();
        stream.set_nonblocking(false).unwrap();
        RawClient::over(stream)
    }

    /// Opens a session in `role` over a connection with a small receive buffer.
    pub(crate) fn hello_with_small_receive_buffer(address: SocketAddr, role: &str) -> RawClient {
        RawClient::connect_with_small_receive_buffer(address).open(role)
    }

    /// Another handle on the socket, for a thread that writes while the test reads.
    pub(crate) fn stream(&self) -> TcpStream {
        self.writer.try_clone().unwrap()
    }

    pub(crate) fn send_raw(&mut self, bytes: &[u8]) {
        self.writer.write_all(bytes).unwrap();
    }

    pub(crate) fn send(&mut self, frame: Value) {
        self.send_raw(format!("{frame}\n").as_bytes());
    }

    /// The next frame, or `None` when the server closed the connection.
    pub(crate) fn receive(&mut self) -> Option<ResponseFrame> {
        let mut line = String::new();
        match self.reader.read_line(&mut line) {
            Ok(0) => None,
            Ok(_) => Some(
                serde_json::from_str(&line).unwrap_or_else(|e| panic!("bad frame {line}: {e}")),
            ),
            Err(error) if error.kind() == std::io::ErrorKind::ConnectionReset => None,
            Err(error) => panic!("read failed: {error}"),
        }
    }

    pub(crate) fn request(&mut self, frame: Value) -> ResponseFrame {
        self.send(frame);
        self.receive()
            .expect("the server closed instead of answering")
    }

    /// The next frame that answers a request, skipping pushes.
    pub(crate) fn reply(&mut self) -> ResponseFrame {
        loop {
            let frame = self
                .receive()
                .expect("the server closed instead of answering");
            if frame.id.is_some() {
                return frame;
            }
        }
    }

    pub(crate) fn hello(address: SocketAddr, role: &str) -> RawClient {
        RawClient::connect(address).open(role)
    }

    /// Says `hello` in `role` and checks the welcome.
    fn open(mut self, role: &str) -> RawClient {
        let welcome = self.request(json!({"id": 0, "type": "hello", "version": 1, "role": role}));
        assert!(
            matches!(welcome.response, Response::Welcome { .. }),
            "{welcome:?}"
        );
        self
    }

    pub(crate) fn walk(&mut self, id: u64, command: &str) -> ResponseFrame {
        self.send(json!({"id": id, "type": "walk", "command": command}));
        self.reply()
    }

    /// Reads until the server closes; true if it did (a reset counts: the server closed with our bytes unread).
    pub(crate) fn closed(&mut self) -> bool {
        let mut rest = Vec::new();
        match self.reader.read_to_end(&mut rest) {
            Ok(_) => true,
            Err(error) => error.kind() == std::io::ErrorKind::ConnectionReset,
        }
    }
}

pub(crate) fn expect_error(frame: &ResponseFrame, id: Option<u64>, code: ErrorCode) -> String {
    assert_eq!(frame.id, id, "{frame:?}");
    match &frame.response {
        Response::Error { code: got, message } => {
            assert_eq!(*got, code, "{message}");
            message.clone()
        }
        other => panic!("expected a {code:?} error, got {other:?}"),
    }
}

/// A lockstep server config with a noiseless world of `robots` bodies in a row.
pub(crate) fn noiseless(robots: usize) -> Config {
    let mut world = WorldConfig::noiseless();
    world.robots = sim::RobotsConfig::in_a_row(robots);
    Config {
        world,
        ..Config::default()
    }
}
