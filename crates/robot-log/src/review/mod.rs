//! The offline review of a learning's MCAP log: it streams the file back record by record (`records.rs`, which
//! trusts no length a damaged file states and holds one chunk at a time), up to its end or its first damage, and
//! prints the configuration and, per behaviour, the table of generations, the provenance and the attachments;
//! `--plots` adds the figures (from the runs' paths that `paths.rs` keeps), [`Review::extract`] writes one
//! attachment out, and [`recover`] (`recover.rs`) writes what could be read into a new, whole and indexed file.

use std::collections::{BTreeMap, HashMap};
use std::fmt;
use std::io::{Read, Seek};
use std::path::{Path, PathBuf};
use std::str::FromStr;

use nalgebra::Point2;
use protocol::SessionFacts;
use sim::{Pitch, Pose};

use crate::error::LogError;
use crate::write::schema::{FoxglovePose, FrameTransforms, PoseInFrame};
use crate::write::{GenerationMessage, LEARNING_METADATA, RefitMessage, RunMessage, topics};
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{EpisodeStarts, LearningConfig, Schedule};

use self::paths::{Keep, PathKeeper};
use self::records::{Ending, Item};

pub use self::paths::RunPath;
pub use self::recover::{Recovery, recover};

mod paths;
mod records;
mod recover;
#[cfg(test)]
mod tests;

/// What to review: a learning's MCAP log, and what to draw from it.
#[derive(Debug, Clone, PartialEq)]
pub struct ReviewOptions {
    /// The MCAP log of a learning.
    pub file: PathBuf,
    /// Write figures into this directory: per behaviour, the mean fitness per generation (± one standard
    /// deviation) and a run's trajectory on the pitch.
    pub plots: Option<PathBuf>,
    /// The figures' file format (PNG by default).
    pub format: crate::plots::FigureFormat,
    /// The runs whose trajectories to draw; empty: each behaviour's best individual of its last generation, its
    /// last run.
    pub runs: Vec<RunChoice>,
}

/// One run of one individual, named by behaviour, generation and individual.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunChoice {
    /// The behaviour.
    pub behaviour: LearnedBehaviour,
    /// The generation, from 0.
    pub generation: usize,
    /// The individual's index in its population.
    pub individual: usize,
}

impl FromStr for RunChoice {
    type Err = String;

    /// Parses `BEHAVIOUR:GENERATION:INDIVIDUAL`, e.g. `ball-chasing:29:3`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let parts: Vec<&str> = s.split(':').collect();
        let [behaviour, generation, individual] = parts[..] else {
            return Err(format!("`{s}` is not BEHAVIOUR:GENERATION:INDIVIDUAL"));
        };
        let number = |text: &str, what: &str| {
            text.parse::<usize>()
                .map_err(|_| format!("`{text}` is not a {what}"))
        };
        Ok(RunChoice {
            behaviour: behaviour.parse()?,
            generation: number(generation, "generation number")?,
            individual: number(individual, "individual index")?,
        })
    }
}

/// How much of the file could be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Readable {
    /// The whole file: its data section to its data end record, checksums matching, and a sound summary section.
    Whole,
    /// The file is cut (a client killed mid-run) or damaged: it was read up to its last complete chunk before the
    /// first damage, or read whole but with a missing or damaged summary or a checksum that does not match.
    Sequential {
        /// Why reading stopped, and where.
        stopped: String,
    },
}

/// One attachment of the log: a controller, a population or the final FLL.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LogAttachment {
    /// Its name (`ball_chasing/gen-003.json`).
    pub name: String,
    /// Its media type (`application/json`, `text/plain`).
    pub media_type: String,
    /// Its log time (ns, the simulation clock).
    pub log_time: u64,
    /// Its creation time (ns, the simulation clock too).
    pub create_time: u64,
    /// Its bytes.
    pub data: Vec<u8>,
}

/// A run's path: the robot's true poses (or the monitor's, without truth) and the ball's positions during it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// The robot's poses, one per control period (mm, rad).
    pub robot: Vec<Pose>,
    /// The ball's positions, one per control period (mm).
    pub ball: Vec<Point2<f64>>,
    /// Whether the poses are the ground truth (or the monitor's reports).
    pub truth: bool,
}

/// Everything the review reads from a log.
#[derive(Debug, Clone, PartialEq)]
pub struct Review {
    /// The file.
    pub path: PathBuf,
    /// The `learning` metadata record: program, version, seed, GA settings, the whole configuration as JSON.
    pub metadata: BTreeMap<String, String>,
    /// The configuration, when the metadata's `config` parses as this build's [`LearningConfig`].
    pub config: Option<LearningConfig>,
    /// The pitch of the session.
    pub pitch: Pitch,
    /// Every closed generation, in the order they closed.
    pub generations: Vec<GenerationMessage>,
    /// Every scored run, in the order they ended.
    pub runs: Vec<RunMessage>,
    /// The calibrated learning's refits (its fitted motion models), in order; none for the paper's GA.
    pub refits: Vec<RefitMessage>,
    /// Whether the log holds the robot's ground truth (`/tf` frames of the session's robot beside a `ball` frame).
    pub truth: bool,
    /// The poses during the runs the review can draw, in log order: each behaviour's
    /// [`default_run`](Review::default_run) and the runs [`Review::read_for`] was asked for (every run's, for
    /// [`Review::from_bytes`]). A streamed review keeps no other run's poses, so that its memory does not grow
    /// with the file.
    pub paths: Vec<RunPath>,
    /// Messages read, all topics.
    pub messages: u64,
    /// Every attachment read, in file order.
    pub attachments: Vec<LogAttachment>,
    /// How much of the file was read.
    pub readable: Readable,
}

/// What [`review`] produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ReviewOutcome {
    /// What was read.
    pub review: Review,
    /// The figures written, if [`ReviewOptions::plots`] asked for them.
    pub figures: Vec<PathBuf>,
}

/// Reads the log and, when asked, writes the figures.
///
/// # Errors
///
/// As [`Review::read`] and [`write_plots_as`](crate::plots::write_plots_as).
pub fn review(options: &ReviewOptions) -> Result<ReviewOutcome, LogError> {
    let review = Review::read_for(&options.file, &options.runs)?;
    let figures = match &options.plots {
        Some(dir) => crate::plots::write_plots_as(&review, dir, &options.runs, options.format)?,
        None => Vec::new(),
    };
    Ok(ReviewOutcome { review, figures })
}

/// What the readers gather before the review is put together.
struct Gathered {
    metadata: Option<BTreeMap<String, String>>,
    /// The session's facts, from the metadata.
    session: Option<SessionFacts>,
    generations: Vec<GenerationMessage>,
    runs: Vec<RunMessage>,
    refits: Vec<RefitMessage>,
    /// Whether a true pose of the session's robot was read.
    truth: bool,
    paths: PathKeeper,
    messages: u64,
    attachments: Vec<LogAttachment>,
}

/// Decodes a message of `topic`; a message that does not match its schema is damage.
fn decode<T: serde::de::DeserializeOwned>(topic: &str, data: &[u8]) -> Result<T, String> {
    serde_json::from_slice(data)
        .map_err(|error| format!("a message on `{topic}` does not match its schema ({error})"))
}

impl Gathered {
    fn new(keep: Keep<'_>) -> Self {
        Gathered {
            metadata: None,
            session: None,
            generations: Vec::new(),
            runs: Vec::new(),
            refits: Vec::new(),
            truth: false,
            paths: PathKeeper::new(keep),
            messages: 0,
            attachments: Vec::new(),
        }
    }

    /// The `/tf` frame of the session's robot.
    fn robot_frame(&self) -> String {
        let robot = self
            .session
            .as_ref()
            .and_then(|facts| facts.robot)
            .map_or(0, |robot| robot.0);
        format!("robot_{robot}")
    }

    /// Takes the true poses of one `/tf` message: frames that hold a `ball` frame are the ground truth (without
    /// it, the robot's frame is only the monitor's report, which `/monitor/robot` already holds).
    fn frames(&mut self, log_time: u64, frames: FrameTransforms) {
        if !frames.transforms.iter().any(|t| t.child_frame_id == "ball") {
            return;
        }
        let robot_frame = self.robot_frame();
        for transform in frames.transforms {
            let pose = FoxglovePose {
                position: transform.translation,
                orientation: transform.rotation,
            }
            .to_pose();
            if transform.child_frame_id == "ball" {
                self.paths.truth_ball(log_time, pose.position);
            } else if transform.child_frame_id == robot_frame {
                self.truth = true;
                self.paths.truth_robot(log_time, pose);
            }
        }
    }

    fn metadata(&mut self, name: &str, fields: &BTreeMap<String, String>) {
        if name == LEARNING_METADATA && self.metadata.is_none() {
            self.session = fields
                .get("session")
                .and_then(|text| serde_json::from_str::<SessionFacts>(text).ok());
            self.metadata = Some(fields.clone());
        }
    }

    fn message(&mut self, topic: &str, log_time: u64, data: &[u8]) -> Result<(), String> {
        self.messages += 1;
        let pose =
            |data: &[u8]| decode::<PoseInFrame>(topic, data).map(|message| message.pose.to_pose());
        match topic {
            topics::GENERATION => {
                let generation = decode(topic, data)?;
                self.paths.generation(&generation);
                self.generations.push(generation);
            }
            topics::RUN => {
                let run = decode(topic, data)?;
                self.paths.run(&run);
                self.runs.push(run);
            }
            topics::REFIT => self.refits.push(decode(topic, data)?),
            topics::TF => self.frames(log_time, decode(topic, data)?),
            topics::MONITOR_ROBOT => self.paths.monitor_robot(log_time, pose(data)?),
            topics::MONITOR_BALL => self.paths.monitor_ball(log_time, pose(data)?.position),
            _ => {}
        }
        Ok(())
    }
}

/// Takes one item of the file; `channels` maps the channel ids read so far to their topics.
fn take_item(
    item: &Item,
    channels: &mut HashMap<u16, String>,
    gathered: &mut Gathered,
) -> Result<(), String> {
    match item {
        Item::Schema { .. } => {}
        Item::Channel { id, topic, .. } => {
            channels.insert(*id, topic.clone());
        }
        Item::Message {
            channel,
            log_time,
            data,
            ..
        } => {
            let topic = channels.get(channel).map_or("", String::as_str);
            gathered.message(topic, *log_time, data)?;
        }
        Item::Metadata { name, fields } => gathered.metadata(name, fields),
        Item::Attachment(attachment) => gathered.attachments.push(LogAttachment {
            name: attachment.name.clone(),
            media_type: attachment.media_type.clone(),
            log_time: attachment.log_time,
            create_time: attachment.create_time,
            data: attachment.data.clone(),
        }),
    }
    Ok(())
}

/// Opens the regular file at `path` for reading: a device or a pipe (`/dev/zero`) would be read forever.
fn open_log(path: &Path) -> Result<std::fs::File, LogError> {
    let file = std::fs::File::open(path).map_err(|error| LogError::io(path, error))?;
    let metadata = file.metadata().map_err(|error| LogError::io(path, error))?;
    if !metadata.is_file() {
        return Err(LogError::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"),
        ));
    }
    Ok(file)
}

/// Streams the log in `reader` (named `path` in messages) into a review, keeping the paths `keep` says, and
/// hands every item the review took to `also` as well (which may stop the reading there with why, as damage
/// does).
fn read_log<R: Read + Seek>(
    path: &Path,
    reader: R,
    keep: Keep<'_>,
    mut also: impl FnMut(&Item) -> Result<(), String>,
) -> Result<Review, LogError> {
    let mut gathered = Gathered::new(keep);
    let mut channels = HashMap::new();
    let ending = records::read(reader, |item| {
        take_item(&item, &mut channels, &mut gathered)?;
        also(&item)
    })
    .map_err(|error| LogError::io(path, error))?;
    let readable = match ending {
        Ending::NotMcap => {
            return Err(LogError::NotMcap {
                path: path.to_owned(),
            });
        }
        Ending::Whole => Readable::Whole,
        Ending::Stopped(stopped) => Readable::Sequential { stopped },
    };
    Review::assemble(path, gathered, readable)
}

impl Review {
    /// Reads the log at `path`.
    ///
    /// # Errors
    ///
    /// [`LogError::Io`] when the file cannot be read, [`LogError::NotMcap`] for a file that is not MCAP,
    /// [`LogError::NotALearningLog`] for an MCAP file without the learning's metadata before its first damage.
    pub fn read(path: &Path) -> Result<Review, LogError> {
        Review::read_for(path, &[])
    }

    /// Reads the log at `path`, keeping the paths of the runs `runs` choose (their last run each) beside the
    /// default runs', for [`Review::trajectory`].
    ///
    /// # Errors
    ///
    /// As [`Review::read`].
    pub fn read_for(path: &Path, runs: &[RunChoice]) -> Result<Review, LogError> {
        Review::from_reader(path, open_log(path)?, runs)
    }

    /// Reads a log held in memory; `path` names it in messages. As the log is in memory already, the paths of
    /// all its runs are kept.
    ///
    /// # Errors
    ///
    /// As [`Review::read`].
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Review, LogError> {
        read_log(path, std::io::Cursor::new(bytes), Keep::All, |_| Ok(()))
    }

    /// Streams a log out of `reader` (`path` names it in messages), keeping the paths of the default runs and of
    /// `runs`.
    ///
    /// The records are read in file order up to the data end record, or up to the first that is cut or damaged
    /// (a chunk is taken whole or not at all; a message that does not match its schema ends the reading too);
    /// [`Review::readable`] says which, and where reading stopped. The file goes through a bounded buffer, and
    /// only one record (a chunk: its records decompressed, under a 64 MiB ceiling) is held at a time, so memory
    /// does not grow with the file; no damage makes it panic or reserve more.
    ///
    /// # Errors
    ///
    /// As [`Review::read`]; [`LogError::Io`] also when `reader` fails.
    pub fn from_reader<R: Read + Seek>(
        path: &Path,
        reader: R,
        runs: &[RunChoice],
    ) -> Result<Review, LogError> {
        read_log(path, reader, Keep::Drawn(runs), |_| Ok(()))
    }

    /// Puts the review together from what was gathered.
    fn assemble(path: &Path, gathered: Gathered, readable: Readable) -> Result<Review, LogError> {
        let Some(metadata) = gathered.metadata else {
            let detail = match &readable {
                Readable::Whole => String::new(),
                Readable::Sequential { stopped } => format!("; reading stopped: {stopped}"),
            };
            return Err(LogError::NotALearningLog {
                path: path.to_owned(),
                detail,
            });
        };
        let config = metadata
            .get("config")
            .and_then(|text| serde_json::from_str::<LearningConfig>(text).ok());
        Ok(Review {
            path: path.to_owned(),
            config,
            pitch: gathered
                .session
                .map(|facts| facts.pitch)
                .unwrap_or_default(),
            metadata,
            generations: gathered.generations,
            runs: gathered.runs,
            refits: gathered.refits,
            truth: gathered.truth,
            paths: gathered.paths.into_paths(),
            messages: gathered.messages,
            attachments: gathered.attachments,
            readable,
        })
    }

    /// The attachment named `name` (the last of that name, should a file hold two).
    ///
    /// # Errors
    ///
    /// [`LogError::NoSuchAttachment`] naming the file and every attachment it holds.
    pub fn attachment(&self, name: &str) -> Result<&LogAttachment, LogError> {
        self.attachments
            .iter()
            .rev()
            .find(|attachment| attachment.name == name)
            .ok_or_else(|| LogError::NoSuchAttachment {
                path: self.path.clone(),
                name: name.to_owned(),
                available: if self.attachments.is_empty() {
                    "it holds none".to_owned()
                } else {
                    let names: Vec<&str> =
                        self.attachments.iter().map(|a| a.name.as_str()).collect();
                    format!("it holds {}", names.join(", "))
                },
            })
    }

    /// Writes the bytes of the attachment named `name` to a new file `out`, which must not exist yet.
    ///
    /// # Errors
    ///
    /// [`LogError::NoSuchAttachment`] as [`Review::attachment`]; [`LogError::Io`] naming `out` when it exists
    /// already or cannot be written.
    pub fn extract(&self, name: &str, out: &Path) -> Result<(), LogError> {
        use std::io::Write;
        let attachment = self.attachment(name)?;
        // `create_new`: an existing file is refused rather than replaced, atomically.
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(out)
            .map_err(|error| LogError::io(out, error))?;
        file.write_all(&attachment.data)
            .and_then(|()| file.sync_all())
            .map_err(|error| LogError::io(out, error))
    }

    /// The closed generations of `behaviour`, in order.
    #[must_use]
    pub fn generations_of(&self, behaviour: LearnedBehaviour) -> Vec<&GenerationMessage> {
        self.generations
            .iter()
            .filter(|g| g.behaviour == behaviour.name())
            .collect()
    }

    /// The behaviours the log has generations or runs of, ball-chasing first.
    #[must_use]
    pub fn behaviours(&self) -> Vec<LearnedBehaviour> {
        LearnedBehaviour::ALL
            .into_iter()
            .filter(|b| {
                self.generations.iter().any(|g| g.behaviour == b.name())
                    || self.runs.iter().any(|r| r.behaviour == b.name())
            })
            .collect()
    }

    /// The last run of the chosen individual.
    #[must_use]
    pub fn run(&self, choice: RunChoice) -> Option<&RunMessage> {
        self.runs.iter().rev().find(|run| {
            run.behaviour == choice.behaviour.name()
                && run.generation == choice.generation
                && run.individual == choice.individual
        })
    }

    /// The default run to draw for `behaviour`: the best individual of its last closed generation, its last run
    /// (or, before any generation closed, the best run so far).
    #[must_use]
    pub fn default_run(&self, behaviour: LearnedBehaviour) -> Option<&RunMessage> {
        match self.generations_of(behaviour).last() {
            Some(last) => self.run(RunChoice {
                behaviour,
                generation: last.generation,
                individual: last.best_index,
            }),
            None => self
                .runs
                .iter()
                .filter(|run| run.behaviour == behaviour.name())
                .max_by(|a, b| a.fitness.value.total_cmp(&b.fitness.value)),
        }
    }

    /// The poses kept of `run`, if the review kept its path (see [`Review::paths`]).
    #[must_use]
    pub fn path(&self, run: &RunMessage) -> Option<&RunPath> {
        self.paths.iter().find(|path| path.is_of(run))
    }

    /// The path of `run`: the true poses during it when the log has the truth, else the monitor's; empty for a
    /// run whose path the review did not keep (see [`Review::paths`]).
    #[must_use]
    pub fn trajectory(&self, run: &RunMessage) -> Trajectory {
        let Some(path) = self.path(run) else {
            return Trajectory {
                truth: self.truth,
                ..Trajectory::default()
            };
        };
        let (robots, balls) = if self.truth {
            (&path.truth_robot, &path.truth_ball)
        } else {
            (&path.monitor_robot, &path.monitor_ball)
        };
        Trajectory {
            robot: robots.iter().map(|(_, pose)| *pose).collect(),
            ball: balls.iter().map(|(_, point)| *point).collect(),
            truth: self.truth,
        }
    }
}

/// A behaviour as the command line names it (`ball-chasing`).
fn behaviour_words(behaviour: LearnedBehaviour) -> String {
    behaviour.name().replace('_', "-")
}

/// A schedule in the words of `learn --schedule`, for a reader rather than as the log's JSON.
pub(crate) fn schedule_words(schedule: Schedule) -> String {
    let other = |behaviour| {
        LearnedBehaviour::ALL
            .into_iter()
            .find(|other| *other != behaviour)
            .map_or_else(String::new, behaviour_words)
    };
    match schedule {
        Schedule::Alternating => {
            "alternating: ball-chasing and position-reaching runs alternate, both learned"
                .to_owned()
        }
        Schedule::Alone { behaviour } => format!(
            "alone: {} learned, {} runs driven by a hand-written heuristic",
            behaviour_words(behaviour),
            other(behaviour)
        ),
        Schedule::Episodic { behaviour } => format!(
            "episodic: robot and ball placed at random before each run, {} learned",
            behaviour.map_or_else(|| "both behaviours".to_owned(), behaviour_words)
        ),
    }
}

impl fmt::Display for Review {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let field = |key: &str| self.metadata.get(key).map_or("-", String::as_str);
        writeln!(f, "{}", self.path.display())?;
        writeln!(
            f,
            "  program       {} {}",
            field("program"),
            field("version")
        )?;
        writeln!(f, "  seed          {}", field("seed"))?;
        writeln!(f, "  generations   {}", field("generations"))?;
        writeln!(
            f,
            "  GA            population {}, p_c {}, p_m {}, elite {}",
            field("population_size"),
            field("crossover_probability"),
            field("mutation_probability"),
            field("elite_count")
        )?;
        let schedule = self
            .config
            .as_ref()
            .map(|config| config.schedule)
            .or_else(|| {
                self.metadata
                    .get("schedule")
                    .and_then(|text| serde_json::from_str(text).ok())
            });
        match schedule {
            Some(schedule) => writeln!(f, "  schedule      {}", schedule_words(schedule))?,
            None => writeln!(f, "  schedule      {}", field("schedule"))?,
        }
        if let Some(config) = &self.config {
            writeln!(f, "  max run time  {} s", config.max_run_time_s)?;
            writeln!(
                f,
                "  evaluation    {} run(s) per individual, {} episode starts",
                config.runs_per_individual,
                match config.episode_starts {
                    EpisodeStarts::Independent => "independent",
                    EpisodeStarts::Shared => "shared",
                }
            )?;
        }
        writeln!(
            f,
            "  runs          {} scored, {} messages",
            self.runs.len(),
            self.messages
        )?;
        writeln!(f, "  commit        {}", field("commit"))?;
        let command_line = self
            .metadata
            .get("command_line")
            .and_then(|text| serde_json::from_str::<Vec<String>>(text).ok())
            .map_or_else(|| "-".to_owned(), |words| words.join(" "));
        writeln!(f, "  command line  {command_line}")?;
        writeln!(
            f,
            "  behaviours    FNV-1a 64 {}",
            field("behaviours_fnv1a64")
        )?;
        if let Readable::Sequential { stopped } = &self.readable {
            writeln!(f, "  note          read sequentially, not whole: {stopped}")?;
        }
        for behaviour in self.behaviours() {
            writeln!(f)?;
            writeln!(f, "{behaviour}")?;
            writeln!(
                f,
                "{:>10} {:>7} {:>7} {:>7} {:>7}  best individual and chromosome",
                "generation", "mean", "std", "min", "max"
            )?;
            for g in self.generations_of(behaviour) {
                let genes: String = g
                    .best_chromosome
                    .iter()
                    .map(|gene| char::from_digit(*gene as u32 % 36, 36).unwrap_or('?'))
                    .collect();
                writeln!(
                    f,
                    "{:>10} {:>7.3} {:>7.3} {:>7.3} {:>7.3}  #{} {genes}",
                    g.generation, g.mean, g.std_dev, g.min, g.max, g.best_index
                )?;
            }
        }
        if let Some(last) = self.refits.last() {
            writeln!(f)?;
            writeln!(
                f,
                "motion model fitted by the robot ({} refits; the last, for {} after {} generations, from {} windows; \
                 the monitor's noise {:.1} mm, {:.1}°)",
                self.refits.len(),
                last.behaviour,
                last.generation,
                last.windows,
                last.camera_position_std_mm,
                last.camera_heading_std_deg
            )?;
            writeln!(
                f,
                "{:<14} {:>8} {:>16} {:>16} {:>16}",
                "command", "periods", "forward mm/s", "sideways mm/s", "turn °/s"
            )?;
            for c in &last.commands {
                writeln!(
                    f,
                    "{:<14} {:>8} {:>9.1} ± {:<4.1} {:>9.1} ± {:<4.1} {:>9.1} ± {:<4.1}",
                    c.command,
                    c.periods,
                    c.forward_mm_s,
                    c.forward_se_mm_s,
                    c.sideways_mm_s,
                    c.sideways_se_mm_s,
                    c.turn_deg_s,
                    c.turn_se_deg_s
                )?;
            }
            writeln!(
                f,
                "{:>10} {:<18} {:>8} {:>12} {:>11}  found",
                "generation", "behaviour", "windows", "model runs", "in model"
            )?;
            for r in &self.refits {
                writeln!(
                    f,
                    "{:>10} {:<18} {:>8} {:>12} {:>10.1}%  {}",
                    r.generation,
                    r.behaviour,
                    r.windows,
                    r.model_runs,
                    100.0 * r.model_success,
                    if r.challenger {
                        "a challenger"
                    } else {
                        "no change"
                    }
                )?;
            }
        }
        writeln!(f)?;
        writeln!(
            f,
            "attachments ({}; `review FILE --extract NAME` writes one out)",
            self.attachments.len()
        )?;
        if !self.attachments.is_empty() {
            writeln!(
                f,
                "{:<36} {:<17} {:>8} {:>12}",
                "name", "media type", "bytes", "log time (s)"
            )?;
        }
        for attachment in &self.attachments {
            writeln!(
                f,
                "{:<36} {:<17} {:>8} {:>12.3}",
                attachment.name,
                attachment.media_type,
                attachment.data.len(),
                attachment.log_time as f64 * 1e-9
            )?;
        }
        Ok(())
    }
}
