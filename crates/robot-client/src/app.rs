//! The client's two jobs put together as the binary runs them: a whole learning ([`learn`]) and a test of a saved
//! controller ([`test_controller`]), each over an embedded monitor, a remote one, or the in-process link.

use std::path::PathBuf;

use fuzzy::Controller;
use monitor_server::BackgroundServer;
use monitor_server::protocol::ClockMode;
use nalgebra::Point2;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim::{Pose, WalkingCommand, World, WorldConfig};

use crate::core_sharing::{CorePlan, pin_current_thread};
use crate::episode::random_start;
use crate::learner::{ball_chasing_inputs, obstacle_found, position_reaching_inputs, robot_pose};
use crate::{
    BallSearching, Behaviours, Body, Checkpoint, ClientError, Fitness, LearnedBehaviour, Learner,
    LearningConfig, LearningObserver, LearningSummary, LinkConfig, LocalLink, Monitor,
    ReconnectPolicy, RunDirectory, RunEnd, TcpBody, TcpMonitor, WalkingLayer,
};
use crate::{
    GroundTruth, HandedTruth, LocalGroundTruth, McapLogger, NoGroundTruth, TcpGroundTruth,
    ThreadedObserver,
};

/// The name of a learning's MCAP log in its run directory (a resumed learning's later parts are `log-1.mcap`,
/// `log-2.mcap`, ...: an MCAP file cannot be appended to once its summary is written).
pub const LOG_FILE: &str = "log.mcap";

/// Where the monitor is, and so how the robot reaches the world.
#[derive(Debug, Clone)]
pub enum Connection {
    /// A monitor server started in-process on a free loopback port, reached over TCP like a remote one (the
    /// default for a new user); it allows placement when the job needs it.
    Embedded {
        /// The simulated world it hosts.
        world: WorldConfig,
        /// The world's seed.
        seed: u64,
        /// How a lost connection is retried.
        reconnect: ReconnectPolicy,
        /// Runs the robot's thread and the embedded server's thread on one core, and the MCAP logger on another
        /// (lockstep turns are then context switches, not wake-ups of an idle core: several times faster on an
        /// otherwise idle machine). Pins the calling thread for good.
        share_core: bool,
    },
    /// A running monitor server.
    Remote(LinkConfig),
    /// No network: the in-process [`LocalLink`] over a world of its own.
    InProcess {
        /// The simulated world.
        world: WorldConfig,
        /// The world's seed.
        seed: u64,
    },
}

/// What [`learn`] needs.
#[derive(Debug, Clone)]
pub struct LearnOptions {
    /// The learning's settings (ignored when resuming: the checkpoint's are used).
    pub config: LearningConfig,
    /// Where the monitor is.
    pub connection: Connection,
    /// The output directory; `None` makes a fresh `runs/seed-<seed>`.
    pub out: Option<PathBuf>,
    /// A run directory whose checkpoint to continue from (it is also the output directory).
    pub resume: Option<PathBuf>,
    /// Stop after this many scored runs of this process, right after their checkpoint.
    pub stop_after_runs: Option<u64>,
    /// Write the MCAP log ([`LOG_FILE`] in the run directory), with the ground truth where the monitor has one.
    pub log: bool,
}

/// What [`learn`] ended with.
#[derive(Debug, Clone)]
pub struct LearnOutcome {
    /// The summary.
    pub summary: LearningSummary,
    /// Where the controllers, the checkpoint and the summary are.
    pub directory: PathBuf,
    /// The MCAP log written, if [`LearnOptions::log`] asked for one.
    pub log: Option<PathBuf>,
}

/// Runs a learning (or continues one) and writes its results into the run directory, with its MCAP log when
/// [`LearnOptions::log`] asks for one (the ground truth read over an observer connection of its own, or from the
/// in-process world).
///
/// # Errors
///
/// A bad setting, an unreadable checkpoint, an embedded server that cannot start, a monitor that cannot be
/// reached (or reached again), one that refuses a needed request (placement for the episodic schedule), or an
/// output file that cannot be written.
pub fn learn(
    options: LearnOptions,
    observer: impl LearningObserver,
) -> Result<LearnOutcome, ClientError> {
    let (config, state, directory) = match &options.resume {
        Some(dir) => {
            let directory = RunDirectory::create(dir)?;
            let checkpoint = Checkpoint::load(&directory.checkpoint_path())?;
            (checkpoint.config, Some(checkpoint.state), directory)
        }
        None => {
            let directory = match &options.out {
                Some(out) => RunDirectory::create(out)?,
                None => RunDirectory::fresh(&PathBuf::from("runs"), options.config.seed)?,
            };
            (options.config.clone(), None, directory)
        }
    };
    config.validate()?;
    let root = directory.root().to_owned();
    let placement = config.schedule.needs_placement();
    let robot = state.as_ref().and_then(|state| state.robot);
    let log = options.log.then(|| free_log_path(&root));
    let summary = with_links_and_truth(
        &options.connection,
        placement,
        robot,
        |body, monitor, truth| {
            let stop = options.stop_after_runs;
            let Some(path) = &log else {
                return run_learner(config, state, body, monitor, observer, directory, stop)?.0;
            };
            match truth {
                TruthSource::Tcp(link, core) => {
                    // Over TCP the logger runs on its own thread, while the robot waits for the monitor.
                    let logger = create_log(path, tcp_truth(link))?;
                    let logger = ThreadedObserver::spawn(move || {
                        pin_current_thread(core);
                        logger
                    });
                    run_logged(
                        config, state, body, monitor, observer, logger, directory, stop,
                    )?
                }
                TruthSource::Local(link) => {
                    let logger = threaded_local_log(path, link)?;
                    run_logged(
                        config, state, body, monitor, observer, logger, directory, stop,
                    )?
                }
            }
        },
    )?;
    Ok(LearnOutcome {
        summary,
        directory: root,
        log,
    })
}

/// The MCAP log of a learning over the in-process `link`, as [`learn`] writes it (its benchmark uses this too): on
/// a thread of its own (the machine's other core is otherwise idle in one learning), the truth read on the calling
/// thread (the world cannot leave it) and handed over with each control period.
///
/// Neither thread is pinned: pinned, the robot's thread shares its core with whatever the system runs there (the
/// log's own write-back among it) while the other core idles, and the learning measured a quarter slower.
///
/// # Errors
///
/// [`ClientError::Io`] when the file cannot be created or its header written.
pub fn threaded_local_log(
    path: &std::path::Path,
    link: &LocalLink,
) -> Result<ThreadedObserver<McapLogger<std::io::BufWriter<std::fs::File>, HandedTruth>>, ClientError>
{
    let handed = HandedTruth::new();
    let logger = create_log(path, handed.clone())?;
    Ok(ThreadedObserver::spawn_with_truth(
        LocalGroundTruth::new(link.clone()),
        handed,
        move || logger,
    ))
}

/// Runs a learning to its end and gives back its observer with the outcome.
fn run_learner<O: LearningObserver>(
    config: LearningConfig,
    state: Option<crate::LearningState>,
    body: &mut dyn Body,
    monitor: &mut dyn Monitor,
    observer: O,
    directory: RunDirectory,
    stop_after_runs: Option<u64>,
) -> Result<(Result<LearningSummary, ClientError>, O), ClientError> {
    let mut learner = Learner::new(config, state, body, monitor, observer, Some(directory))?
        .stop_after_runs(stop_after_runs);
    let summary = learner.run();
    Ok((summary, learner.into_observer()))
}

/// The first of `log.mcap`, `log-1.mcap`, `log-2.mcap`, ... that does not exist in `root` (so a resumed
/// learning keeps the logs of its earlier parts).
fn free_log_path(root: &std::path::Path) -> PathBuf {
    let first = root.join(LOG_FILE);
    if !first.exists() {
        return first;
    }
    (1..)
        .map(|k| root.join(format!("log-{k}.mcap")))
        .find(|path| !path.exists())
        .unwrap_or(first)
}

/// Where the log's ground truth can be read, given to a job by [`with_links_and_truth`].
enum TruthSource<'a> {
    /// A monitor server: an observer connection of the log's own (a real monitor without truth refuses it), and
    /// the core the logger should run on.
    Tcp(&'a LinkConfig, Option<core_affinity::CoreId>),
    /// The in-process world.
    Local(&'a LocalLink),
}

/// The ground truth over an observer connection of the log's own; a monitor that refuses it (a real one) leaves
/// the log without it, with a warning.
/// [`run_learner`] with `logger` beside `observer`; then waits for the log to be written out and warns if it is
/// incomplete.
#[allow(clippy::too_many_arguments)]
fn run_logged<O: LearningObserver, G: GroundTruth + Send + 'static>(
    config: LearningConfig,
    state: Option<crate::LearningState>,
    body: &mut dyn Body,
    monitor: &mut dyn Monitor,
    observer: O,
    logger: ThreadedObserver<McapLogger<std::io::BufWriter<std::fs::File>, G>>,
    directory: RunDirectory,
    stop_after_runs: Option<u64>,
) -> Result<Result<LearningSummary, ClientError>, ClientError> {
    let (summary, (_, logger)) = run_learner(
        config,
        state,
        body,
        monitor,
        (observer, logger),
        directory,
        stop_after_runs,
    )?;
    warn_if_incomplete(logger.join().error());
    Ok(summary)
}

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
    path: &std::path::Path,
    truth: G,
) -> Result<McapLogger<std::io::BufWriter<std::fs::File>, G>, ClientError> {
    McapLogger::create(path, truth)
        .map_err(|error| ClientError::io(path, std::io::Error::other(error)))
}

fn warn_if_incomplete(error: Option<&crate::LogError>) {
    if let Some(error) = error {
        tracing::warn!(%error, "the MCAP log is incomplete");
    }
}

/// Runs `job` over the body and monitor of `connection` (the embedded server, if any, lives while it runs).
fn with_links<R>(
    connection: &Connection,
    placement: bool,
    robot: Option<sim::RobotId>,
    job: impl FnOnce(&mut dyn Body, &mut dyn Monitor) -> Result<R, ClientError>,
) -> Result<R, ClientError> {
    with_links_and_truth(connection, placement, robot, |body, monitor, _| {
        job(body, monitor)
    })
}

/// As [`with_links`], and tells the job where the ground truth of the log can be read.
fn with_links_and_truth<R>(
    connection: &Connection,
    placement: bool,
    robot: Option<sim::RobotId>,
    job: impl FnOnce(&mut dyn Body, &mut dyn Monitor, TruthSource<'_>) -> Result<R, ClientError>,
) -> Result<R, ClientError> {
    match connection {
        Connection::Embedded {
            world,
            seed,
            reconnect,
            share_core,
        } => {
            let cores = if *share_core {
                CorePlan::for_this_machine()
            } else {
                CorePlan::none()
            };
            // Before the server starts, so that its thread inherits the core.
            pin_current_thread(cores.pair);
            let server = BackgroundServer::start(monitor_server::Config {
                world: world.clone(),
                seed: *seed,
                clock: ClockMode::Lockstep,
                allow_placement: placement,
                ..monitor_server::Config::default()
            })?;
            tracing::info!(address = %server.address(), "embedded monitor server started");
            let link = LinkConfig {
                address: server.address(),
                token: None,
                reconnect: *reconnect,
            };
            let mut body = TcpBody::connect(link.clone(), robot)?;
            let mut monitor = TcpMonitor::connect(link.clone())?;
            let result = job(
                &mut body,
                &mut monitor,
                TruthSource::Tcp(&link, cores.others),
            );
            drop((body, monitor));
            server.stop();
            result
        }
        Connection::Remote(link) => {
            let mut body = TcpBody::connect(link.clone(), robot)?;
            let mut monitor = TcpMonitor::connect(link.clone())?;
            job(&mut body, &mut monitor, TruthSource::Tcp(link, None))
        }
        Connection::InProcess { world, seed } => {
            let link = LocalLink::new(World::new(world.clone(), *seed)?, placement);
            let (mut body, mut monitor) = (link.clone(), link.clone());
            job(&mut body, &mut monitor, TruthSource::Local(&link))
        }
    }
}

/// What [`test_controller`] needs.
#[derive(Debug, Clone)]
pub struct TestOptions {
    /// The controller to test (a saved ball-chasing or position-reaching controller).
    pub controller: Controller,
    /// Where the monitor is (it must allow placement).
    pub connection: Connection,
    /// The robot's start; random (from `seed`) when `None`.
    pub start: Option<Pose>,
    /// The ball's position; random (from `seed`) when `None`.
    pub ball: Option<Point2<f64>>,
    /// Position-reaching's target; the first of `config.targets` when `None`.
    pub target: Option<Point2<f64>>,
    /// The seed of the random start.
    pub seed: u64,
    /// The thresholds, maximum run time, search heuristic and placement margin to use.
    pub config: LearningConfig,
}

/// Where a tested controller ended, why, and its fitness.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TestReport {
    /// The behaviour tested.
    pub behaviour: LearnedBehaviour,
    /// Where the robot was placed.
    pub start_pose: Pose,
    /// Where the ball was placed.
    pub ball_start: Point2<f64>,
    /// The ball (at the end) or the target.
    pub goal: Option<Point2<f64>>,
    /// The robot's pose at the end, as the monitor reported it.
    pub end_pose: Option<Pose>,
    /// Why the run ended.
    pub end: RunEnd,
    /// The fitness of the run, when the monitor detected everything at the end.
    pub fitness: Option<Fitness>,
    /// The robot's path as the monitor reported it, one pose per control period (missed detections left out).
    pub path: Vec<Pose>,
}

/// Runs a saved controller once from a given or random start and reports how it went (the paper's Figs. 7, 9,
/// 11 and 13 are such tests).
///
/// A ball-chasing test first searches for the ball with the ball-searching heuristic (not counted in the run's
/// time), as the cognition layer would.
///
/// # Errors
///
/// [`ClientError::Behaviours`] for a controller that is neither behaviour's, [`ClientError::PlacementNotAllowed`]
/// for a monitor without placement, or any link error.
pub fn test_controller(options: &TestOptions) -> Result<TestReport, ClientError> {
    options.config.validate()?;
    with_links(&options.connection, true, None, |body, monitor| {
        run_test(options, body, monitor)
    })
}

fn run_test(
    options: &TestOptions,
    body: &mut dyn Body,
    monitor: &mut dyn Monitor,
) -> Result<TestReport, ClientError> {
    let config = &options.config;
    let controller = &options.controller;
    let behaviour = Behaviours::behaviour_of(controller).ok_or_else(|| {
        ClientError::Behaviours(
            "the controller's inputs are neither ball-chasing's nor position-reaching's".into(),
        )
    })?;
    let commands = controller
        .singletons()
        .iter()
        .map(|singleton| {
            singleton.name.parse::<WalkingCommand>().map_err(|_| {
                ClientError::Behaviours(format!(
                    "singleton `{}` is not a walking command",
                    singleton.name
                ))
            })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let walking = WalkingLayer::new(commands);
    let pitch = monitor.session().pitch.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    let (random_pose, random_ball) = random_start(&mut rng, &pitch, config.placement_margin_mm);
    let start_pose = options.start.unwrap_or(random_pose);
    let ball_start = options.ball.unwrap_or(random_ball);
    let target = options.target.unwrap_or(config.targets[0]);
    if !monitor.session().placement_allowed {
        return Err(ClientError::PlacementNotAllowed {
            address: "the monitor".into(),
        });
    }
    let robot = body.robot();
    monitor.place_robot(robot, start_pose)?;
    monitor.place_ball(ball_start)?;
    let mut sensed = body.sense()?;
    let period_s = body.control_period_ns() as f64 * 1e-9;
    let max_periods = (config.max_run_time_s / period_s).ceil() as u64;
    if behaviour == LearnedBehaviour::BallChasing {
        let mut search = BallSearching::new(config.search);
        let mut periods = 0;
        while sensed.readings.ball.is_none() && periods < 4 * max_periods {
            let obstacle = obstacle_found(&sensed.readings, config.obstacle_range_mm);
            sensed = body.walk(search.command(&sensed.readings, obstacle))?;
            periods += 1;
        }
    }
    let start_time_ns = sensed.time_ns;
    let mut last_ball = sensed.readings.ball;
    let mut estimate = robot_pose(&monitor.positions()?, robot).or(Some(start_pose));
    let mut path = Vec::new();
    let end = loop {
        let command = match behaviour {
            LearnedBehaviour::BallChasing => walking.command(
                controller,
                &ball_chasing_inputs(&sensed.readings, last_ball),
            ),
            LearnedBehaviour::PositionReaching => {
                walking.command(controller, &position_reaching_inputs(estimate, target))
            }
        };
        sensed = body.walk(command)?;
        let readings = sensed.readings;
        if readings.ball.is_some() {
            last_ball = readings.ball;
        }
        if let Some(pose) = robot_pose(&monitor.positions()?, robot) {
            estimate = Some(pose);
            path.push(pose);
        }
        let elapsed_s = (sensed.time_ns - start_time_ns) as f64 * 1e-9;
        let reached = match behaviour {
            LearnedBehaviour::BallChasing => readings
                .ball
                .is_some_and(|ball| ball.distance <= config.ball_near_mm),
            LearnedBehaviour::PositionReaching => {
                estimate.is_some_and(|pose| pose.distance_to(target) <= config.target_near_mm)
            }
        };
        if reached {
            break match behaviour {
                LearnedBehaviour::BallChasing => RunEnd::BallReached,
                LearnedBehaviour::PositionReaching => RunEnd::TargetReached,
            };
        }
        if obstacle_found(&readings, config.obstacle_range_mm) {
            break RunEnd::Obstacle;
        }
        if elapsed_s >= config.max_run_time_s {
            break RunEnd::TimedOut;
        }
    };
    let elapsed_s = (sensed.time_ns - start_time_ns) as f64 * 1e-9;
    let mut scored = None;
    for attempt in 0..=config.detection_retries {
        if attempt > 0 {
            body.walk(WalkingCommand::Stop)?;
        }
        let observation = monitor.positions()?;
        let goal = match behaviour {
            LearnedBehaviour::BallChasing => observation.ball,
            LearnedBehaviour::PositionReaching => Some(target),
        };
        if let (Some(pose), Some(goal)) = (robot_pose(&observation, robot), goal) {
            scored = Some((pose, goal));
            break;
        }
    }
    let fitness = scored.map(|(pose, goal)| {
        Fitness::evaluate(
            pose.distance_to(goal),
            pose.bearing_to(goal).to_degrees(),
            elapsed_s,
            config.max_run_time_s,
        )
    });
    Ok(TestReport {
        behaviour,
        start_pose,
        ball_start,
        goal: scored.map(|(_, goal)| goal),
        end_pose: scored.map(|(pose, _)| pose),
        end,
        fitness,
        path,
    })
}
