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

/// The longest timeout taken: a week. Longer ones would overflow the clock's arithmetic, and mean "never" anyway.
const LONGEST_TIMEOUT: Duration = Duration::from_secs(7 * 24 * 3600);

/// The longest monitor latency taken: a reply a minute late is no overhead camera.
const LONGEST_LATENCY: Duration = Duration::from_secs(60);

/// The real-time speeds taken: from a thousandth of real time (a control period every 100 s) to a thousand times.
const SPEEDS: std::ops::RangeInclusive<f64> = 1e-3..=1000.0;

fn validate(config: &Config) -> Result<(), ServerError> {
    let invalid = |message: &str| Err(ServerError::InvalidConfig(message.to_owned()));
    if let ClockMode::RealTime { speed } = config.clock
        && !SPEEDS.contains(&speed)
    {
        return invalid("the real-time speed must be a number in [0.001, 1000]");
    }
    if config.max_frame_bytes < 1024 {
        return invalid("the maximum frame size must be at least 1024 bytes");
    }
    for (name, timeout) in [
        ("idle", config.idle_timeout),
        ("hello", config.hello_timeout),
        ("write", config.write_timeout),
    ] {
        if timeout.is_zero() || timeout > LONGEST_TIMEOUT {
            return Err(ServerError::InvalidConfig(format!(
                "the {name} timeout must be longer than zero and at most {} s (a week)",
                LONGEST_TIMEOUT.as_secs()
            )));
        }
    }
    if config.monitor_latency > LONGEST_LATENCY {
        return Err(ServerError::InvalidConfig(format!(
            "the monitor latency must be at most {} ms",
            LONGEST_LATENCY.as_millis()
        )));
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

#[cfg(test)]
mod tests {
    use super::*;

    fn refused(change: impl FnOnce(&mut Config)) -> String {
        let mut config = Config::default();
        change(&mut config);
        match check("127.0.0.1:0".parse().unwrap(), &config) {
            Err(ServerError::InvalidConfig(reason)) => reason,
            other => panic!("accepted: {other:?}"),
        }
    }

    #[test]
    fn absurd_durations_and_speeds_are_refused_with_their_bounds() {
        let forever = Duration::from_secs(u64::MAX);
        assert!(refused(|c| c.idle_timeout = forever).contains("idle timeout"));
        assert!(refused(|c| c.hello_timeout = forever).contains("hello timeout"));
        assert!(refused(|c| c.write_timeout = forever).contains("write timeout"));
        assert!(refused(|c| c.monitor_latency = forever).contains("latency"));
        let slow = |c: &mut Config| c.clock = ClockMode::RealTime { speed: 1e-300 };
        assert!(refused(slow).contains("speed"));
        check("127.0.0.1:0".parse().unwrap(), &Config::default()).expect("the defaults");
    }
}
