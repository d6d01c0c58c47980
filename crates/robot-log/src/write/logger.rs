//! The MCAP log of a learning: a [`LearningObserver`] that writes everything the learning reports, with the
//! ground truth of every control period, into one chunked, zstd-compressed, indexed MCAP file that Foxglove opens
//! as it is (see [`topics`](crate::write::topics) for what each topic holds).
//!
//! The log follows the simulation clock: every message's log and publish time is the world's time in nanoseconds,
//! and so are the messages' own `timestamp` fields. Chunks are closed after every scored run and every
//! generation, so a client killed mid-run leaves a file readable up to its last run.

use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::Path;
use std::sync::Arc;

use ga::GenerationStats;
use protocol::SessionFacts;
use serde::Serialize;
use sim::{Pitch, Pose, RobotId};

use super::attachments::{Attached, Attachments, Provenance};
use super::detail::LogDetail;
use super::frames::{period_frames, pose_message};
use super::json::Json;
use super::live_sink::{LiveNews, LiveSink};
use super::mcap_file::McapFile;
use super::metadata::{LEARNING_METADATA, LIVE_METADATA, learning_fields, live_fields};
use super::scene::{body_entities, pitch_entities};
use super::truth_keeper::{TRUTH_GAP_METADATA, TruthKeeper, TruthNote};
use super::words;
use crate::channel::Channel;
use crate::error::LogError;
use crate::schema::{
    FrameTransform, FrameTransformsRef, GenerationMessage, Log, LogLevel, RefitMessage, RunMessage,
    RunNumbering, SceneUpdate, Time,
};
use crate::truth::GroundTruth;
use robot_client::layers::behaviour::{Behaviours, LearnedBehaviour};
use robot_client::learning::{
    ControlPeriodRecord, DiscardedRun, LearningConfig, LearningObserver, LearningSummary,
    RefitRecord, RunRecord, TransitionRecord,
};
use robot_client::link::TimedEvent;

/// Where one message goes.
#[derive(Debug, Clone, Copy)]
struct Sinks {
    /// Into the file.
    file: bool,
    /// To the live view.
    live: bool,
}

impl Sinks {
    fn any(self) -> bool {
        self.file || self.live
    }
}

/// Writes a learning's MCAP log; plug it in as (part of) the learning's observer.
///
/// The observer's methods cannot fail, so the first write error is kept (and traced): the log stops there and
/// the learning goes on; [`McapLogger::finish`] returns it. A ground-truth source that fails is dropped with a
/// warning in the log, and the log goes on with what the robot and the monitor reported.
///
/// # Examples
///
/// ```
/// use robot_client::{LearnedBehaviour, Learner, LearningConfig, LocalLink, Schedule};
/// use robot_log::truth::LocalGroundTruth;
/// use robot_log::write::McapLogger;
///
/// let config = LearningConfig {
///     generations: 1,
///     ga: ga::GaConfig { population_size: 2, ..ga::GaConfig::default() },
///     schedule: Schedule::Alone { behaviour: LearnedBehaviour::BallChasing },
///     max_run_time_s: 5.0,
///     ..LearningConfig::default()
/// };
/// let link = LocalLink::new(sim::World::new(sim::WorldConfig::noiseless(), 1).unwrap(), false);
/// let logger = McapLogger::new(std::io::Cursor::new(Vec::new()), LocalGroundTruth::new(link.clone())).unwrap();
/// let mut learner = Learner::new(config, None, link.clone(), link, logger, None).unwrap();
/// learner.run().unwrap();
/// ```
pub struct McapLogger<W: Write + Seek, G> {
    /// The file, the first sink of every message (none for a learning only watched live).
    file: McapFile<W>,
    /// The live view, the second sink of every message, if the learning is watched.
    live: Option<Arc<dyn LiveSink>>,
    /// The ground truth, and the gaps in it.
    truth: TruthKeeper<G>,
    robot: RobotId,
    time_ns: u64,
    /// The latest log time of any message so far: a run scored after the monitor was asked again is logged then,
    /// not at its end, which the messages of the retry's period (a referee event) already passed.
    latest_ns: u64,
    /// Added to the world's times to make the log's: after the monitor restarted (its clock back at 0), the
    /// log's time goes on from where it was rather than starting again within one file.
    offset_ns: u64,
    sessions: u32,
    /// How the learning numbers its runs, from its configuration (told with every session, before any run).
    numbering: Option<RunNumbering>,
    /// How much of every control period the log holds.
    detail: LogDetail,
    /// The log time of the last `/tf` message written (the trail of [`LogDetail::Runs`] is thinned by it).
    last_frames_ns: Option<u64>,
    /// The message being encoded, reused so that encoding allocates nothing in the steady state.
    buffer: Vec<u8>,
    /// The period's frames, reused likewise.
    transforms: Vec<FrameTransform<'static>>,
    /// Where the binary came from, for the metadata.
    provenance: Provenance,
    /// What the log attaches: each generation's best, the last population, the final FLL.
    attachments: Attachments,
    /// What the truth keeper has to say, reused every period.
    notes: Vec<TruthNote>,
}

impl<W: Write + Seek, G> std::fmt::Debug for McapLogger<W, G> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapLogger")
            .field("open", &self.file.is_open())
            .field("truth", &self.truth.has_source())
            .field("time_ns", &self.time_ns)
            .field("error", &self.file.error())
            .finish()
    }
}

impl<G: GroundTruth> McapLogger<BufWriter<File>, G> {
    /// Creates the log file at `path` (replacing any file there), reading the truth from `truth`.
    ///
    /// # Errors
    ///
    /// [`LogError::Io`] when the file cannot be created, [`LogError::Write`] when the header cannot be written.
    pub fn create(path: &Path, truth: G) -> Result<Self, LogError> {
        let file = File::create(path).map_err(|error| LogError::io(path, error))?;
        // A second handle on the file, to flush it to disk when a checkpoint asked for is confirmed.
        let disk = file
            .try_clone()
            .map_err(|error| LogError::io(path, error))?;
        let mut logger = McapLogger::new(BufWriter::new(file), truth)?;
        logger.file.set_disk(disk);
        Ok(logger)
    }
}

impl<W: Write + Seek, G: GroundTruth> McapLogger<W, G> {
    /// Starts a log on `writer`: the MCAP header, every schema and every channel (so the summary lists every
    /// topic even when a short learning leaves some empty).
    ///
    /// # Errors
    ///
    /// [`LogError::Write`] when the writer fails.
    pub fn new(writer: W, truth: G) -> Result<Self, LogError> {
        Ok(McapLogger::assemble(McapFile::start(writer)?, truth))
    }

    /// A logger that writes no file and only feeds `live`: a learning watched live with `--no-log`.
    #[must_use]
    pub fn live_only(truth: G, live: Arc<dyn LiveSink>) -> Self {
        McapLogger::assemble(McapFile::none(), truth).with_live(live)
    }

    fn assemble(file: McapFile<W>, truth: G) -> Self {
        McapLogger {
            file,
            live: None,
            truth: TruthKeeper::new(truth),
            robot: RobotId(0),
            time_ns: 0,
            latest_ns: 0,
            offset_ns: 0,
            sessions: 0,
            numbering: None,
            detail: LogDetail::Full,
            last_frames_ns: None,
            buffer: Vec::with_capacity(4096),
            transforms: Vec::new(),
            provenance: Provenance::default(),
            attachments: Attachments::default(),
            notes: Vec::new(),
        }
    }

    /// The log with a second sink: every message also goes to `live` (at every period, whatever the file's
    /// level of detail, when a viewer wants it), and the log says what the live view did (viewers that came
    /// and left, messages dropped for a slow one).
    #[must_use]
    pub fn with_live(mut self, live: Arc<dyn LiveSink>) -> Self {
        self.live = Some(live);
        self
    }

    /// The log at `detail` rather than [`LogDetail::Full`], its default; the metadata says which (`log_detail`).
    #[must_use]
    pub fn with_detail(mut self, detail: LogDetail) -> Self {
        self.detail = detail;
        self
    }

    /// The log with `provenance` (the binary's commit and command line) in its metadata rather than none.
    #[must_use]
    pub fn with_provenance(mut self, provenance: Provenance) -> Self {
        self.provenance = provenance;
        self
    }

    /// The first error the log met, if any (the log stopped there).
    #[must_use]
    pub fn error(&self) -> Option<&LogError> {
        self.file.error()
    }

    /// Writes the summary section and the footer (if [`LearningObserver::on_finish`] did not already) and
    /// returns the first error the log met.
    ///
    /// # Errors
    ///
    /// The first [`LogError`] of the log, or of closing it.
    pub fn finish(mut self) -> Result<(), LogError> {
        self.file.close();
        self.file.take_error().map_or(Ok(()), Err)
    }

    /// Where a message on `channel` goes: into the file (when `to_file` and the file is open) and to the live
    /// view (when a viewer wants it, whatever the file's level of detail).
    fn sinks(&self, channel: Channel, to_file: bool) -> Sinks {
        Sinks {
            file: to_file && self.file.is_open(),
            live: self.live.as_ref().is_some_and(|live| live.wants(channel)),
        }
    }

    fn write<T: Serialize>(&mut self, channel: Channel, time_ns: u64, message: &T) {
        let sinks = self.sinks(channel, true);
        if !sinks.any() {
            return;
        }
        self.buffer.clear();
        if let Err(error) = serde_json::to_writer(&mut self.buffer, message) {
            return self.file.keep(Err(LogError::BadMessage {
                topic: channel.topic().to_owned(),
                reason: error.to_string(),
            }));
        }
        self.write_buffer(channel, time_ns, sinks);
    }

    /// Writes a message of every control period, encoded by `encode` (the same bytes serde_json would write,
    /// faster), into the file if `to_file` (its level of detail keeps it) and to the live view if a viewer wants
    /// it.
    fn write_json(
        &mut self,
        channel: Channel,
        time_ns: u64,
        to_file: bool,
        encode: impl FnOnce(&mut Json<'_>),
    ) -> Sinks {
        let sinks = self.sinks(channel, to_file);
        if sinks.any() {
            self.buffer.clear();
            encode(&mut Json(&mut self.buffer));
            self.write_buffer(channel, time_ns, sinks);
        }
        sinks
    }

    /// Hands the message in the buffer to its sinks.
    fn write_buffer(&mut self, channel: Channel, time_ns: u64, sinks: Sinks) {
        self.latest_ns = self.latest_ns.max(time_ns);
        if sinks.live
            && let Some(live) = &self.live
        {
            live.publish(channel, time_ns, &self.buffer);
        }
        if sinks.file {
            self.file.message(channel, time_ns, &self.buffer);
        }
    }

    /// Writes down in `/log` what the live view did since the last time: viewers that came and left, and the
    /// messages dropped for a slow one (a warning).
    fn report_live(&mut self, time_ns: u64) {
        let Some(news) = self.live.as_ref().map(|live| live.take_news()) else {
            return;
        };
        for news in news {
            let level = match news {
                LiveNews::Dropped { .. } | LiveNews::Refused { .. } => LogLevel::Warning,
                LiveNews::Joined { .. } | LiveNews::Left { .. } => LogLevel::Info,
            };
            self.log(time_ns, level, "live", news.to_string());
        }
    }

    /// Writes the live view's totals into the [`LIVE_METADATA`] record.
    fn write_live_totals(&mut self) {
        if let Some(totals) = self.live.as_ref().map(|live| live.totals()) {
            self.file.metadata(LIVE_METADATA, live_fields(totals));
        }
    }

    /// Writes down what the truth keeper noted, in its order.
    fn write_truth_notes(&mut self) {
        let mut notes = std::mem::take(&mut self.notes);
        for note in notes.drain(..) {
            match note {
                TruthNote::Warning { time_ns, text } => {
                    self.log(time_ns, LogLevel::Warning, "ground_truth", text);
                }
                TruthNote::Gap(fields) => self.file.metadata(TRUTH_GAP_METADATA, fields),
            }
        }
        self.notes = notes;
    }

    fn log(&mut self, time_ns: u64, level: LogLevel, name: &str, message: String) {
        self.write(
            Channel::Log,
            time_ns,
            &Log::new(time_ns, level, name, message),
        );
    }

    /// Writes an attachment at log time `time_ns`, or the warning that stands for it.
    fn attach(&mut self, time_ns: u64, attached: Result<Attached, String>) {
        match attached {
            Ok(attached) => {
                self.file
                    .attach(time_ns, attached.name, attached.media_type, &attached.data);
            }
            Err(warning) => self.log(time_ns, LogLevel::Warning, "attachments", warning),
        }
    }

    fn write_pitch(&mut self, time_ns: u64, pitch: &Pitch, config: &LearningConfig) {
        let update = SceneUpdate {
            deletions: Vec::new(),
            entities: pitch_entities(time_ns, pitch, &config.targets),
        };
        self.write(Channel::Pitch, time_ns, &update);
    }

    fn write_bodies(&mut self, time_ns: u64, robot_count: usize) {
        let update = SceneUpdate {
            deletions: Vec::new(),
            entities: body_entities(time_ns, robot_count, self.robot),
        };
        self.write(Channel::Bodies, time_ns, &update);
    }
}

impl<W: Write + Seek, G: GroundTruth> LearningObserver for McapLogger<W, G> {
    fn on_session(&mut self, facts: &SessionFacts, config: &LearningConfig) {
        self.sessions += 1;
        self.numbering = Some(RunNumbering {
            population_size: config.ga.population_size,
            runs_per_individual: config.runs_per_individual,
        });
        self.robot = facts.robot.unwrap_or(RobotId(0));
        let world_ns = facts.step * facts.control_period_ns;
        if self.sessions == 1 {
            let time_ns = world_ns;
            let behaviours = match Behaviours::from_file(config.behaviours.clone()) {
                Ok(behaviours) => Some(behaviours),
                Err(error) => {
                    tracing::warn!(%error, "the MCAP log attaches no controller");
                    None
                }
            };
            self.attachments.set_behaviours(behaviours);
            self.time_ns = self.time_ns.max(time_ns);
            let fields = learning_fields(facts, config, self.detail, &self.provenance);
            self.file.metadata(LEARNING_METADATA, fields);
            self.write_pitch(time_ns, &facts.pitch, config);
            self.write_bodies(time_ns, facts.robot_count);
            self.log(
                time_ns,
                LogLevel::Info,
                "session",
                format!(
                    "learning started: seed {}, {} generations",
                    config.seed, config.generations
                ),
            );
        } else {
            let behind = world_ns + self.offset_ns < self.time_ns;
            if behind {
                // A restarted monitor: its clock starts again, the log's goes on.
                self.offset_ns = self.time_ns - world_ns;
            }
            let time_ns = world_ns + self.offset_ns;
            self.time_ns = time_ns;
            let clock = if behind {
                format!(
                    " (the monitor's clock went back to {:.1} s: the log's time goes on from {:.1} s)",
                    world_ns as f64 * 1e-9,
                    time_ns as f64 * 1e-9
                )
            } else {
                String::new()
            };
            self.log(
                time_ns,
                LogLevel::Warning,
                "session",
                format!("session reopened at step {}{clock}", facts.step),
            );
            self.truth.reopen(time_ns, &mut self.notes);
            self.write_truth_notes();
        }
    }

    fn on_control_period(&mut self, record: &ControlPeriodRecord) {
        let time_ns = record.time_ns + self.offset_ns;
        self.time_ns = time_ns;
        let written = self.detail.topics(record, time_ns, self.last_frames_ns);
        self.write_json(Channel::ControlPeriod, time_ns, written.period, |json| {
            json.control_period(record, time_ns);
        });
        // The truth is read at every level: its source follows the robot period by period, and a gap in it is
        // recorded whatever the log keeps.
        let truth = self.truth.truth_at(record.step, time_ns, &mut self.notes);
        self.write_truth_notes();
        let mut transforms = std::mem::take(&mut self.transforms);
        let (monitor_robot, monitor_ball) = period_frames(
            time_ns,
            self.robot,
            truth,
            record.monitor_pose,
            &mut transforms,
        );
        if !transforms.is_empty() {
            let sinks = self.write_json(Channel::Tf, time_ns, written.frames, |json| {
                json.frame_transforms(&FrameTransformsRef {
                    transforms: &transforms,
                });
            });
            if sinks.file {
                self.last_frames_ns = Some(time_ns);
            }
        }
        self.transforms = transforms;
        if let Some(pose) = monitor_robot {
            let message = pose_message(time_ns, pose);
            self.write_json(Channel::MonitorRobot, time_ns, written.monitor, |json| {
                json.pose_in_frame(&message);
            });
        }
        if let Some(ball) = monitor_ball {
            let ball = Pose {
                position: ball,
                heading: 0.0,
            };
            let message = pose_message(time_ns, ball);
            self.write_json(Channel::MonitorBall, time_ns, written.monitor, |json| {
                json.pose_in_frame(&message);
            });
        }
        // After the period's messages, so a viewer's clock never runs ahead of what it was sent.
        if let Some(live) = &self.live {
            live.clock(time_ns);
        }
    }

    fn on_transition(&mut self, record: &TransitionRecord) {
        let message = words::transition(record);
        self.log(
            record.time_ns + self.offset_ns,
            LogLevel::Info,
            "cognition",
            message,
        );
    }

    fn on_event(&mut self, event: &TimedEvent) {
        let message = words::event(&event.event);
        self.log(
            event.time_ns + self.offset_ns,
            LogLevel::Info,
            "referee",
            message,
        );
    }

    fn on_run(&mut self, record: &RunRecord) {
        let mut message = RunMessage::new(record, self.numbering);
        // The run's times on the log's clock, as its frames are (the review finds a trajectory by them).
        message.start_time_ns += self.offset_ns;
        message.end_time_ns += self.offset_ns;
        // Scored at its end, or after it when the monitor missed something then and the robot stood a period
        // longer to ask again.
        let time_ns = message.end_time_ns.max(self.latest_ns);
        message.timestamp = Time::from_ns(time_ns);
        self.time_ns = self.time_ns.max(time_ns);
        self.write(Channel::Run, time_ns, &message);
        self.attachments.run(record);
        let text = words::run(record, &message.end);
        self.log(time_ns, LogLevel::Info, "learning", text);
        self.report_live(time_ns);
        self.file.flush();
    }

    fn on_discarded_run(&mut self, record: &DiscardedRun) {
        self.log(
            record.time_ns + self.offset_ns,
            LogLevel::Warning,
            "learning",
            words::discarded(record),
        );
    }

    fn on_generation(&mut self, behaviour: LearnedBehaviour, stats: &GenerationStats) {
        let time_ns = self.time_ns;
        // The best controller is attached before the generation's message, and both are flushed as it closes:
        // a log that says a generation closed holds its controller, even if the learning is killed later.
        let population_size = self.numbering.map(|numbering| numbering.population_size);
        if let Some(best) = self
            .attachments
            .generation(behaviour, stats, population_size)
        {
            self.attach(time_ns, best);
        }
        self.write(
            Channel::Generation,
            time_ns,
            &GenerationMessage::new(behaviour, stats, time_ns),
        );
        let text = words::generation(behaviour, stats);
        self.log(time_ns, LogLevel::Info, "learning", text);
        self.report_live(time_ns);
        self.file.flush();
    }

    fn on_refit(&mut self, record: &RefitRecord) {
        // At the time of the run that closed the generation, as the generation's own message: the refit comes
        // between the two.
        let time_ns = self.time_ns;
        let mut message = RefitMessage::new(record, record.fitted.model.control_period_ns);
        message.timestamp = Time::from_ns(time_ns);
        self.write(Channel::Refit, time_ns, &message);
        let text = words::refit(record);
        self.log(time_ns, LogLevel::Info, "learning", text);
        self.file.flush();
    }

    fn on_finish(&mut self, summary: &LearningSummary) {
        // At the log's own clock: the summary's simulated time counts a resumed learning's earlier processes too,
        // which a fresh monitor's clock did not. A log that saw no period at all takes the learning's time.
        let time_ns = if self.time_ns > 0 {
            self.time_ns
        } else {
            (summary.simulated_time_s * 1e9).round() as u64
        };
        let text = words::finish(summary);
        self.log(time_ns, LogLevel::Info, "learning", text);
        self.truth.close_gap(None, self.time_ns, &mut self.notes);
        self.write_truth_notes();
        self.report_live(time_ns);
        if let Some(live) = &self.live {
            live.clock(time_ns);
        }
        self.write_live_totals();
        self.time_ns = time_ns;
        for attached in self.attachments.at_the_end() {
            self.attach(time_ns, attached);
        }
        self.file.close();
    }

    /// The learning waits: the truth's connection is kept alive (nothing is written).
    fn on_hold(&mut self) {
        self.truth.keep_alive();
    }

    /// The file is flushed to disk: every run so far is in a chunk closed at its end, so the log on disk holds
    /// every run the checkpoint holds. No chunk is closed for it, so the file's bytes stay those of a learning
    /// nobody asked.
    fn on_checkpoint_asked(&mut self, _runs_scored: u64) {
        self.file.make_durable();
    }
}

#[cfg(test)]
mod tests;
