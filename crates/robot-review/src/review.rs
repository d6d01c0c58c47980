//! Reading a learning's MCAP log back: it streams the file record by record (`records.rs`, which trusts no length a
//! damaged file states and holds one chunk at a time), up to its end or its first damage, and gathers the
//! configuration, the generations, the runs, the refits, the attachments and the paths of the runs it can draw
//! (`paths.rs`); [`Review::extract`] writes one attachment out.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::io::{Read, Seek};
use std::path::{Path, PathBuf};

use nalgebra::Point2;
use protocol::SessionFacts;
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{LearningConfig, Schedule};
use robot_log::schema::{
    FoxglovePose, FrameTransforms, GenerationMessage, PoseInFrame, RefitMessage, RunMessage, topics,
};
use robot_log::write::LEARNING_METADATA;
use sim::{Pitch, Pose};

use crate::choice::RunChoice;
use crate::error::ReviewError;
use crate::item::{Ending, Item};
use crate::paths::{Keep, PathKeeper, RunPath};
use crate::records;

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
pub(crate) fn open_log(path: &Path) -> Result<std::fs::File, ReviewError> {
    let file = std::fs::File::open(path).map_err(|error| ReviewError::io(path, error))?;
    let metadata = file
        .metadata()
        .map_err(|error| ReviewError::io(path, error))?;
    if !metadata.is_file() {
        return Err(ReviewError::io(
            path,
            std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a regular file"),
        ));
    }
    Ok(file)
}

/// Streams the log in `reader` (named `path` in messages) into a review, keeping the paths `keep` says, and
/// hands every item the review took to `also` as well (which may stop the reading there with why, as damage
/// does).
pub(crate) fn read_log<R: Read + Seek>(
    path: &Path,
    reader: R,
    keep: Keep<'_>,
    mut also: impl FnMut(&Item) -> Result<(), String>,
) -> Result<Review, ReviewError> {
    let mut gathered = Gathered::new(keep);
    let mut channels = HashMap::new();
    let ending = records::read(reader, |item| {
        take_item(&item, &mut channels, &mut gathered)?;
        also(&item)
    })
    .map_err(|error| ReviewError::io(path, error))?;
    let readable = match ending {
        Ending::NotMcap => {
            return Err(ReviewError::NotMcap {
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
    /// [`ReviewError::Io`] when the file cannot be read, [`ReviewError::NotMcap`] for a file that is not MCAP,
    /// [`ReviewError::NotALearningLog`] for an MCAP file without the learning's metadata before its first damage.
    pub fn read(path: &Path) -> Result<Review, ReviewError> {
        Review::read_for(path, &[])
    }

    /// Reads the log at `path`, keeping the paths of the runs `runs` choose (their last run each) beside the
    /// default runs', for [`Review::trajectory`].
    ///
    /// # Errors
    ///
    /// As [`Review::read`].
    pub fn read_for(path: &Path, runs: &[RunChoice]) -> Result<Review, ReviewError> {
        Review::from_reader(path, open_log(path)?, runs)
    }

    /// Reads a log held in memory; `path` names it in messages. As the log is in memory already, the paths of
    /// all its runs are kept.
    ///
    /// # Errors
    ///
    /// As [`Review::read`].
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Review, ReviewError> {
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
    /// As [`Review::read`]; [`ReviewError::Io`] also when `reader` fails.
    pub fn from_reader<R: Read + Seek>(
        path: &Path,
        reader: R,
        runs: &[RunChoice],
    ) -> Result<Review, ReviewError> {
        read_log(path, reader, Keep::Drawn(runs), |_| Ok(()))
    }

    /// Puts the review together from what was gathered.
    fn assemble(
        path: &Path,
        gathered: Gathered,
        readable: Readable,
    ) -> Result<Review, ReviewError> {
        let Some(metadata) = gathered.metadata else {
            let detail = match &readable {
                Readable::Whole => String::new(),
                Readable::Sequential { stopped } => format!("; reading stopped: {stopped}"),
            };
            return Err(ReviewError::NotALearningLog {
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
    /// [`ReviewError::NoSuchAttachment`] naming the file and every attachment it holds.
    pub fn attachment(&self, name: &str) -> Result<&LogAttachment, ReviewError> {
        self.attachments
            .iter()
            .rev()
            .find(|attachment| attachment.name == name)
            .ok_or_else(|| ReviewError::NoSuchAttachment {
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
    /// [`ReviewError::NoSuchAttachment`] as [`Review::attachment`]; [`ReviewError::Io`] naming `out` when it exists
    /// already or cannot be written.
    pub fn extract(&self, name: &str, out: &Path) -> Result<(), ReviewError> {
        use std::io::Write;
        let attachment = self.attachment(name)?;
        // `create_new`: an existing file is refused rather than replaced, atomically.
        let mut file = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(out)
            .map_err(|error| ReviewError::io(out, error))?;
        file.write_all(&attachment.data)
            .and_then(|()| file.sync_all())
            .map_err(|error| ReviewError::io(out, error))
    }

    /// The learning's schedule: the configuration's, or, when the configuration does not parse as this build's,
    /// the metadata's own `schedule` field.
    #[must_use]
    pub fn schedule(&self) -> Option<Schedule> {
        self.config
            .as_ref()
            .map(|config| config.schedule)
            .or_else(|| {
                self.metadata
                    .get("schedule")
                    .and_then(|text| serde_json::from_str(text).ok())
            })
    }

    /// The command line the learning was started with, one word an element, from the metadata's provenance.
    #[must_use]
    pub fn command_line(&self) -> Option<Vec<String>> {
        self.metadata
            .get("command_line")
            .and_then(|text| serde_json::from_str(text).ok())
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

    /// The last run of the chosen individual, as [`Review::run`], or an error naming it and the runs the log holds.
    ///
    /// # Errors
    ///
    /// [`ReviewError::NoSuchRun`] when the log holds no run of that individual.
    pub fn chosen_run(&self, choice: RunChoice) -> Result<&RunMessage, ReviewError> {
        self.run(choice).ok_or_else(|| ReviewError::NoSuchRun {
            path: self.path.clone(),
            run: choice.to_string(),
            holds: self.runs_held(),
        })
    }

    /// The runs the log holds, in `--run`'s words with ranges: per behaviour, each stretch of generations that
    /// scored the same individuals (`ball_chasing:0..=28:0..=9, ball_chasing:29:0..=4 and position_reaching:…`),
    /// or `no runs`.
    fn runs_held(&self) -> String {
        let mut stretches = Vec::new();
        for behaviour in LearnedBehaviour::ALL {
            let mut individuals: BTreeMap<usize, BTreeSet<usize>> = BTreeMap::new();
            for run in self.runs.iter().filter(|r| r.behaviour == behaviour.name()) {
                individuals
                    .entry(run.generation)
                    .or_default()
                    .insert(run.individual);
            }
            // Consecutive generations with the same individuals read as one stretch.
            let mut open: Option<(usize, usize, &BTreeSet<usize>)> = None;
            for (&generation, held) in &individuals {
                match &mut open {
                    Some((_, last, same)) if *last + 1 == generation && *same == held => {
                        *last = generation
                    }
                    _ => {
                        if let Some(stretch) = open.replace((generation, generation, held)) {
                            stretches.push(stretch_text(behaviour, stretch));
                        }
                    }
                }
            }
            if let Some(stretch) = open {
                stretches.push(stretch_text(behaviour, stretch));
            }
        }
        match stretches.split_last() {
            None => "no runs".to_owned(),
            Some((last, [])) => format!("runs {last}"),
            Some((last, rest)) => format!("runs {} and {last}", rest.join(", ")),
        }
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

/// One stretch of [`Review::runs_held`]: `behaviour:FIRST..=LAST:INDIVIDUALS`, a range of one written as its number.
fn stretch_text(
    behaviour: LearnedBehaviour,
    (first, last, individuals): (usize, usize, &BTreeSet<usize>),
) -> String {
    let range = |first: usize, last: usize| {
        if first == last {
            first.to_string()
        } else {
            format!("{first}..={last}")
        }
    };
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for &individual in individuals {
        match runs.last_mut() {
            Some((_, end)) if *end + 1 == individual => *end = individual,
            _ => runs.push((individual, individual)),
        }
    }
    let individuals: Vec<String> = runs.into_iter().map(|(a, b)| range(a, b)).collect();
    format!(
        "{behaviour}:{}:{}",
        range(first, last),
        individuals.join(",")
    )
}
