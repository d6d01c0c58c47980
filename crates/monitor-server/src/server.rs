//! The accept loop: binds nothing itself, serves every connection on a listener until told to stop.

use std::future::Future;
use std::net::SocketAddr;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use protocol::{ClockMode, ErrorCode, Response, ResponseFrame, encode};
use sim::World;
use tokio::io::AsyncWriteExt;
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{broadcast, mpsc};

use crate::config::Config;
use crate::connection::{self, Shared};
use crate::error::ServerError;
use crate::hub::Hub;

/// Serves the monitor on `listener` until `shutdown` completes, then closes every connection and returns.
///
/// Each connection is told the server is shutting down and is waited for, so no reply is cut in half.
///
/// # Errors
///
/// [`ServerError::TokenRequired`] when the listener is beyond loopback and no token is configured,
/// [`ServerError::InvalidConfig`] or [`ServerError::World`] for impossible settings, [`ServerError::Io`] when the
/// listener's address cannot be read.
pub async fn run(
    listener: TcpListener,
    config: Config,
    shutdown: impl Future,
) -> Result<(), ServerError> {
    let shared = prepare(listener.local_addr()?, config)?;
    serve(listener, shared, shutdown).await;
    Ok(())
}

/// Checks that `config` may serve on `address`: a token beyond loopback, possible settings, a valid world.
///
/// [`run`] checks the same; a program can call this first to refuse before it announces anything.
///
/// # Errors
///
/// As [`run`].
pub fn check(address: SocketAddr, config: &Config) -> Result<(), ServerError> {
    if !address.ip().is_loopback() && config.token.is_none() {
        return Err(ServerError::TokenRequired(address));
    }
    validate(config)?;
    config.world.validate()?;
    Ok(())
}

/// Checks the configuration against the address and builds the world: everything that can refuse to start.
pub(crate) fn prepare(address: SocketAddr, config: Config) -> Result<Arc<Shared>, ServerError> {
    check(address, &config)?;
    let world = World::new(config.world.clone(), config.seed)?;
    let clock = config.clock;
    Ok(Arc::new(Shared {
        hub: Mutex::new(Hub::new(world, clock)),
        config,
        unopened: AtomicUsize::new(0),
    }))
}

/// Serves a prepared world until `shutdown` completes.
pub(crate) async fn serve(listener: TcpListener, shared: Arc<Shared>, shutdown: impl Future) {
    let address = listener.local_addr().ok();
    let control_period = Duration::from_nanos(shared.hub().world().control_period_ns());
    let clock = shared.config.clock;
    let (notify_shutdown, _) = broadcast::channel::<()>(1);
    // Every task holds a clone of this sender; when all are dropped, every task has finished.
    let (finished, mut all_finished) = mpsc::channel::<()>(1);

    if let ClockMode::RealTime { speed } = clock {
        let shared = Arc::clone(&shared);
        let mut stop = notify_shutdown.subscribe();
        let finished = finished.clone();
        let tick = control_period.div_f64(speed);
        tokio::spawn(async move {
            let _finished = finished;
            let mut interval = tokio::time::interval(tick);
            interval.set_missed_tick_behavior(tokio::time::MissedTickBehavior::Delay);
            interval.tick().await;
            loop {
                tokio::select! {
                    _ = interval.tick() => shared.hub().step(),
                    _ = stop.recv() => break,
                }
            }
        });
    }

    tracing::info!(?address, ?clock, "monitor listening");
    tokio::pin!(shutdown);
    let mut next_client = 0u64;
    // Counted, and logged at the 1st, 2nd, 4th, 8th… time, so that a storm cannot flood the log.
    let (mut refused_unopened, mut failed_accepts) = (0u64, 0u64);
    loop {
        tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, peer)) => {
                    next_client += 1;
                    let finished = finished.clone();
                    if shared.unopened.load(Ordering::Relaxed) >= shared.config.max_unopened {
                        refused_unopened += 1;
                        if refused_unopened.is_power_of_two() {
                            tracing::warn!(%peer, refused = refused_unopened, "too many connections waiting to say hello; refusing");
                        }
                        let limit = shared.config.max_unopened;
                        tokio::spawn(async move {
                            let _finished = finished;
                            refuse(stream, limit).await;
                        });
                        continue;
                    }
                    shared.unopened.fetch_add(1, Ordering::Relaxed);
                    tracing::debug!(client = next_client, %peer, "connection accepted");
                    let shared = Arc::clone(&shared);
                    let stop = notify_shutdown.subscribe();
                    let client = next_client;
                    tokio::spawn(async move {
                        let _finished = finished;
                        connection::serve(stream, client, shared, stop).await;
                    });
                }
                Err(error) => {
                    // Usually out of file descriptors: wait a little instead of spinning, and keep serving.
                    failed_accepts += 1;
                    if failed_accepts.is_power_of_two() {
                        tracing::warn!(%error, failed = failed_accepts, "accept failed");
                    }
                    tokio::time::sleep(Duration::from_millis(50)).await;
                }
            },
            _ = &mut shutdown => break,
        }
    }
    tracing::info!("monitor shutting down");
    drop(notify_shutdown);
    drop(finished);
    let _ = all_finished.recv().await;
}

/// Tells a connection beyond the cap of those without `hello` that it is refused, and closes it.
async fn refuse(mut stream: TcpStream, limit: usize) {
    let refusal = encode(&ResponseFrame {
        id: None,
        response: Response::Error {
            code: ErrorCode::Forbidden,
            message: format!(
                "too many connections ({limit}) are waiting to say hello; try again later"
            ),
        },
    });
    let _ = tokio::time::timeout(Duration::from_secs(1), async {
        stream.write_all(format!("{refusal}\n").as_bytes()).await?;
        stream.shutdown().await
    })
    .await;
}

fn validate(config: &Config) -> Result<(), ServerError> {
    let invalid = |message: &str| Err(ServerError::InvalidConfig(message.to_owned()));
    if let ClockMode::RealTime { speed } = config.clock
        && !(speed.is_finite() && speed > 0.0 && speed <= 1000.0)
    {
        return invalid("the real-time speed must be a number in (0, 1000]");
    }
    if config.max_frame_bytes < 1024 {
        return invalid("the maximum frame size must be at least 1024 bytes");
    }
    if config.idle_timeout.is_zero() {
        return invalid("the idle timeout must be longer than zero");
    }
    if config.hello_timeout.is_zero() {
        return invalid("the hello timeout must be longer than zero");
    }
    if config.write_timeout.is_zero() {
        return invalid("the write timeout must be longer than zero");
    }
    if config.max_unopened == 0 {
        return invalid("at least one connection must be allowed to wait for its hello");
    }
    if config.max_queued_bytes < 4 * config.max_frame_bytes {
        return invalid("the queue per client must hold at least 4 frames of the largest size");
    }
    if config.token.as_deref() == Some("") {
        return invalid("the token must not be empty");
    }
    Ok(())
}
