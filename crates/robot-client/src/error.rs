//! The error type of the robot-client library (the log and the experiment have their own).

use std::path::PathBuf;

use protocol::ErrorCode;

/// Everything the robot client can fail at: the link, the files it reads and writes, its settings.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ClientError {
    /// The connection to the monitor dropped or could not be opened; it may come back (see
    /// [`ClientError::is_connection_lost`]).
    #[error("connection to the monitor at {address} lost: {reason}")]
    ConnectionLost {
        /// The monitor's address.
        address: String,
        /// What happened (an IO error, a clean close, the server shutting down).
        reason: String,
    },
    /// No connection to the monitor could be opened (nothing listens there, or it does not accept in time); a
    /// kind of lost connection for [`ClientError::is_connection_lost`], said as what it is.
    #[error("cannot reach the monitor at {address}: {reason}")]
    Unreachable {
        /// The monitor's address.
        address: String,
        /// Why the connection could not be opened.
        reason: String,
    },
    /// The monitor could not be reached again within the reconnection policy's attempts.
    #[error("gave up reconnecting to the monitor at {address} after {attempts} attempts: {reason}")]
    ReconnectFailed {
        /// The monitor's address.
        address: String,
        /// How many attempts were made.
        attempts: u32,
        /// The last failure.
        reason: String,
    },
    /// The monitor answered a request with an error.
    #[error("the monitor refused `{request}` ({code:?}): {message}")]
    Refused {
        /// The request's type on the wire.
        request: &'static str,
        /// The monitor's stable error code.
        code: ErrorCode,
        /// The monitor's explanation.
        message: String,
    },
    /// The monitor sent something this client does not expect (a wrong reply type, bad JSON).
    #[error("protocol error: {0}")]
    Protocol(String),
    /// Placement was needed (episodic schedule, `test`) but the monitor does not allow it.
    #[error(
        "this needs placement (putting the robot and the ball at given spots), which {address} does not allow: \
         start the monitor server with --allow-placement, or use the embedded monitor (no --monitor)"
    )]
    PlacementNotAllowed {
        /// The monitor, in words (`the monitor at ADDR`, `the in-process world`).
        address: String,
    },
    /// The behaviours file (the FLCs' antecedents and walking-command singletons) is not valid.
    #[error("invalid behaviours file: {0}")]
    Behaviours(String),
    /// A controller could not be built or read.
    #[error("fuzzy controller: {0}")]
    Fuzzy(fuzzy::FuzzyError),
    /// The GA refused a setting or a report.
    #[error("genetic algorithm: {0}")]
    Ga(ga::GaError),
    /// The simulated world refused something (in-process link only).
    #[error("simulation: {0}")]
    Sim(sim::SimError),
    /// The embedded monitor server could not start (the application's [`EmbeddedServer`](crate::link::EmbeddedServer)
    /// says why).
    #[error("embedded monitor server: {0}")]
    Server(Box<dyn std::error::Error + Send + Sync>),
    /// A learning setting is out of range.
    #[error("invalid setting `{field}`: {reason}")]
    InvalidConfig {
        /// The setting's name, as the flag or field is spelled.
        field: &'static str,
        /// Why it was refused.
        reason: String,
    },
    /// The checkpoint could not be read back.
    #[error("checkpoint {path}: {reason}")]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A seed population could not be read or does not fit the learning.
    #[error("seed population {path}: {reason}")]
    SeedPopulation {
        /// The run directory or controller file it was read from.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A run directory cannot be used as asked: it holds an earlier learning or files a learning did not write,
    /// another learner holds it, or there is nothing in it to resume.
    #[error("run directory {path}: {reason}")]
    RunDirectory {
        /// The run directory.
        path: PathBuf,
        /// Why it cannot be used, and what to do instead.
        reason: String,
    },
    /// The learning's log could not be created.
    #[error("the log {path}")]
    Log {
        /// The log's file.
        path: PathBuf,
        /// What the log's writer said.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// A file holds more than the most [`read_bounded`](crate::read_bounded) reads.
    #[error("{path} is larger than {limit_mib} MiB, the most {what} takes")]
    TooLarge {
        /// The file.
        path: PathBuf,
        /// What the file was read as (`a world file`).
        what: &'static str,
        /// The bound, in MiB.
        limit_mib: u64,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {error}")]
    Io {
        /// The file or directory concerned.
        path: PathBuf,
        /// The underlying error.
        error: std::io::Error,
    },
}

impl ClientError {
    /// Whether this error is a lost connection, after which reconnecting may help.
    #[must_use]
    pub fn is_connection_lost(&self) -> bool {
        matches!(
            self,
            ClientError::ConnectionLost { .. } | ClientError::Unreachable { .. }
        )
    }

    /// Wraps an IO error with the path it concerns.
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> ClientError {
        ClientError::Io {
            path: path.into(),
            error: source,
        }
    }
}

// By hand rather than `#[from]`: the message already says the inner error, which as a `source` would be said a
// second time by every printer of the chain (`anyhow`'s `{:#}`).
impl From<fuzzy::FuzzyError> for ClientError {
    fn from(error: fuzzy::FuzzyError) -> Self {
        ClientError::Fuzzy(error)
    }
}

impl From<ga::GaError> for ClientError {
    fn from(error: ga::GaError) -> Self {
        ClientError::Ga(error)
    }
}

impl From<sim::SimError> for ClientError {
    fn from(error: sim::SimError) -> Self {
        ClientError::Sim(error)
    }
}
