//! A monitor server running on its own thread, for embedding in the robot client, tests and benchmarks.

use std::net::SocketAddr;
use std::thread::JoinHandle;

use tokio::sync::oneshot;

use crate::config::Config;
use crate::error::ServerError;
use crate::server::{prepare, serve};

/// A monitor server on a background thread with its own single-threaded tokio runtime; stopped when dropped.
///
/// Clients still talk to it over real TCP on loopback: embedding changes where the server runs, not how it is
/// reached.
#[derive(Debug)]
pub struct BackgroundServer {
    address: SocketAddr,
    stop: Option<oneshot::Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl BackgroundServer {
    /// Starts a server on a free port of 127.0.0.1.
    ///
    /// # Errors
    ///
    /// As [`BackgroundServer::start_on`].
    pub fn start(config: Config) -> Result<BackgroundServer, ServerError> {
        BackgroundServer::start_on(SocketAddr::from(([127, 0, 0, 1], 0)), config)
    }

    /// Starts a server listening on `address` (port 0 picks a free one) and returns once it accepts connections.
    ///
    /// # Errors
    ///
    /// Binding fails, or the configuration is refused (as [`crate::run`] would refuse it).
    pub fn start_on(address: SocketAddr, config: Config) -> Result<BackgroundServer, ServerError> {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()?;
        let listener = runtime.block_on(tokio::net::TcpListener::bind(address))?;
        let address = listener.local_addr()?;
        let shared = prepare(address, config)?;
        let (stop, stopped) = oneshot::channel::<()>();
        let thread = std::thread::Builder::new()
            .name("monitor-server".into())
            .spawn(move || {
                runtime.block_on(serve(listener, shared, async move {
                    let _ = stopped.await;
                }));
            })?;
        Ok(BackgroundServer {
            address,
            stop: Some(stop),
            thread: Some(thread),
        })
    }

    /// The address clients connect to.
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// Stops the server gracefully: every connection is told and closed, then the thread ends.
    pub fn stop(mut self) {
        self.shut_down();
    }

    fn shut_down(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for BackgroundServer {
    fn drop(&mut self) {
        self.shut_down();
    }
}
