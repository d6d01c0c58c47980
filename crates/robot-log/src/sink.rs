//! The MCAP log as the learning's [`LearningLog`]: created beside the learner's own observer, written on a thread
//! of its own, its ground truth read over an observer connection of its own or handed over from the in-process
//! world.

use std::fs::File;
use std::io::BufWriter;
use std::path::Path;
use std::sync::Arc;

use robot_client::ClientError;
use robot_client::app::LearningLog;
use robot_client::learning::{LearningControls, LearningObserver};
use robot_client::link::{LinkConfig, LocalLink, TruthSource, pin_current_thread};

use crate::error::LogError;
use crate::truth::{GroundTruth, HandedTruth, LocalGroundTruth, NoGroundTruth, TcpGroundTruth};
use crate::write::{LiveSink, LogDetail, McapLogger, Provenance, ThreadedObserver};

/// The logger of one learning, on its thread, with its source of ground truth.
pub type ThreadedLog<G> = ThreadedObserver<McapLogger<BufWriter<File>, G>>;

/// The learning's MCAP log at full detail ([`LogDetail::Full`]): pass it to [`robot_client::learn_logged`].
#[derive(Debug, Clone, Copy, Default)]
pub struct McapLog;

/// The learning's MCAP log with its options: the level of detail it holds, the provenance its metadata says,
/// and the live view it feeds too; pass it to [`robot_client::learn_logged`].
#[derive(Debug, Clone, Default)]
pub struct McapLogAt {
    /// How much of every control period the log holds.
    pub detail: LogDetail,
    /// The binary's commit and command line, for the metadata.
    pub provenance: Provenance,
    /// The live view every message also goes to, if the learning is watched (the `robot-live` crate's
    /// `LiveServer::feed`).
    pub live: Option<Arc<dyn LiveSink>>,
    /// With a live view: write no file, only feed the view.
    pub live_only: bool,
    /// Hand every control period to the logger's thread as it happens, not in batches: for a learning paced for
    /// a person watching it live (a batch is 256 periods, 25.6 s of the robot's time).
    pub every_period: bool,
    /// The learning's controls, when a viewer may set its pace while it runs: every control period is handed
    /// over as it happens while they ask for a pace, in batches otherwise.
    pub controls: Option<LearningControls>,
}

impl McapLogAt {
    /// The log at `detail`, without provenance or live view.
    #[must_use]
    pub fn new(detail: LogDetail) -> McapLogAt {
        McapLogAt {
            detail,
            ..McapLogAt::default()
        }
    }

    /// The logger these options describe, its truth read from `truth`.
    fn logger(
        &self,
        path: &Path,
        truth: Box<dyn GroundTruth + Send>,
    ) -> Result<McapLogger<BufWriter<File>, Box<dyn GroundTruth + Send>>, ClientError> {
        Ok(match &self.live {
            Some(live) if self.live_only => McapLogger::live_only(truth, live.clone()),
            live => {
                let logger = create_log(path, truth)?
                    .with_detail(self.detail)
                    .with_provenance(self.provenance.clone());
                match live {
                    Some(live) => logger.with_live(live.clone()),
                    None => logger,
                }
            }
        })
    }

    /// `observer` handing every period over at once, if the options say so.
    fn batched<O: LearningObserver + Send + 'static>(
        &self,
        observer: ThreadedObserver<O>,
    ) -> ThreadedObserver<O> {
        let observer = match &self.controls {
            Some(controls) => observer.every_period_while_paced(controls.clone()),
            None => observer,
        };
        if self.every_period {
            observer.every_period()
        } else {
            observer
        }
    }
}

impl LearningLog for McapLog {
    type Writer = ThreadedLog<Box<dyn GroundTruth + Send>>;

    fn open(&self, path: &Path, truth: TruthSource<'_>) -> Result<Self::Writer, ClientError> {
        McapLogAt::new(LogDetail::Full).open(path, truth)
    }

    fn close(&self, writer: Self::Writer) {
        McapLogAt::new(LogDetail::Full).close(writer);
    }
}

impl LearningLog for McapLogAt {
    type Writer = ThreadedLog<Box<dyn GroundTruth + Send>>;

    fn open(&self, path: &Path, truth: TruthSource<'_>) -> Result<Self::Writer, ClientError> {
        match truth {
            TruthSource::Tcp(link, core) => {
                // Over TCP the logger runs on its own thread, while the robot waits for the monitor.
                let logger = self.logger(path, tcp_truth(link))?;
                Ok(self.batched(ThreadedObserver::spawn(move || {
                    pin_current_thread(core);
                    logger
                })))
            }
            TruthSource::Local(link) => local_log(path, link, self),
        }
    }

    fn close(&self, writer: Self::Writer) {
        if let Some(error) = writer.join().error() {
            tracing::warn!(%error, "the MCAP log is incomplete");
        }
    }
}

/// The MCAP log of a learning over the in-process `link`, as [`McapLog`] writes it (its benchmark uses this too):
/// on a thread of its own (the machine's other core is otherwise idle in one learning), the truth read on the
/// calling thread (the world cannot leave it) and handed over with each control period.
///
/// Neither thread is pinned: pinned, the robot's thread shares its core with whatever the system runs there (the
/// log's own write-back among it) while the other core idles, and the learning measured a quarter slower.
///
/// # Errors
///
/// [`ClientError::Log`] when the file cannot be created or its header written.
pub fn threaded_local_log(
    path: &Path,
    link: &LocalLink,
) -> Result<ThreadedLog<Box<dyn GroundTruth + Send>>, ClientError> {
    local_log(path, link, &McapLogAt::new(LogDetail::Full))
}

/// [`threaded_local_log`] with `options`.
fn local_log(
    path: &Path,
    link: &LocalLink,
    options: &McapLogAt,
) -> Result<ThreadedLog<Box<dyn GroundTruth + Send>>, ClientError> {
    let handed = HandedTruth::new();
    let logger = options.logger(path, Box::new(handed.clone()))?;
    Ok(options.batched(ThreadedObserver::spawn_with_truth(
        LocalGroundTruth::new(link.clone()),
        handed,
        move || logger,
    )))
}

/// The ground truth over an observer connection of the log's own; a monitor that refuses it (a real one) leaves
/// the log without it, with a warning.
fn tcp_truth(link: &LinkConfig) -> Box<dyn GroundTruth + Send> {
    match TcpGroundTruth::connect(link) {
        Ok(truth) => Box::new(truth),
        Err(error) => {
            tracing::warn!(%error, "the MCAP log goes without the ground truth");
            Box::new(NoGroundTruth)
        }
    }
}

fn create_log<G: GroundTruth>(
    path: &Path,
    truth: G,
) -> Result<McapLogger<BufWriter<File>, G>, ClientError> {
    McapLogger::create(path, truth).map_err(|error: LogError| ClientError::Log {
        path: path.to_owned(),
        source: Box::new(error),
    })
}
