//! Where everything really is, for the log only (never for the learning): the simulation's ground truth and the
//! monitor's frame of the same control period, read over an observer connection of its own or straight from an
//! in-process world.

use std::sync::{Arc, Mutex, PoisonError};

use nalgebra::Point2;
use sim::{OverheadObservation, Pose, RobotId};

use robot_client::ClientError;
use robot_client::link::LocalLink;

mod tcp;

pub use self::tcp::TcpGroundTruth;

/// The steps of a batch: the learning hands its happenings to the logger's thread after every control period whose
/// step is a multiple of this ([`ThreadedObserver`](crate::write::ThreadedObserver)), and the monitor writes a
/// batching subscription's ground truth at the same steps, so the logger finds a batch's truth already written.
pub(crate) const BATCH_STEPS: u64 = 256;

/// The truth of one control period: every robot's true pose, the ball's true position, and the monitor's
/// (noisy, possibly missed) frame of the same step.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthFrame {
    /// The world's step.
    pub step: u64,
    /// The world's time, in nanoseconds.
    pub time_ns: u64,
    /// Every robot's true pose, by robot id (mm, rad).
    pub robots: Vec<Pose>,
    /// The ball's true position (mm).
    pub ball: Point2<f64>,
    /// What the monitor's overhead camera reported at that step.
    pub observation: OverheadObservation,
}

/// A source of ground truth for the logger, asked once per control period.
pub trait GroundTruth {
    /// The truth as of control period `step` (or the first one after it), `None` where there is no truth to be
    /// had (a real robot).
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the source's link dropped, [`ClientError::Protocol`] for a frame that
    /// makes no sense.
    fn truth_at(&mut self, step: u64) -> Result<Option<TruthFrame>, ClientError>;

    /// Opens the source afresh for a session that has just reopened (after a lost connection): its truth from
    /// then on is that of the world the robot walks in now. A source without a connection does nothing.
    ///
    /// # Errors
    ///
    /// [`ClientError::ReconnectFailed`] when the source's link could not be opened again, or the error that made
    /// further attempts pointless.
    fn reconnect(&mut self) -> Result<(), ClientError> {
        Ok(())
    }

    /// Keeps the source's connection alive while the learning waits (paused) and asks for no truth: a source
    /// over a connection pings it, so that the monitor's idle timeout does not close it. Does nothing by default.
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the source's link dropped (the next read says so too).
    fn keep_alive(&mut self) -> Result<(), ClientError> {
        Ok(())
    }
}

impl<T: GroundTruth + ?Sized> GroundTruth for Box<T> {
    fn truth_at(&mut self, step: u64) -> Result<Option<TruthFrame>, ClientError> {
        (**self).truth_at(step)
    }

    fn reconnect(&mut self) -> Result<(), ClientError> {
        (**self).reconnect()
    }

    fn keep_alive(&mut self) -> Result<(), ClientError> {
        (**self).keep_alive()
    }
}

/// No ground truth (a real robot): the log holds only what the robot and the monitor reported.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoGroundTruth;

impl GroundTruth for NoGroundTruth {
    fn truth_at(&mut self, _step: u64) -> Result<Option<TruthFrame>, ClientError> {
        Ok(None)
    }
}

/// The ground truth of an in-process world, read through a clone of its [`LocalLink`].
#[derive(Debug, Clone)]
pub struct LocalGroundTruth {
    link: LocalLink,
}

impl LocalGroundTruth {
    /// Reads the world `link` shares.
    #[must_use]
    pub fn new(link: LocalLink) -> LocalGroundTruth {
        LocalGroundTruth { link }
    }
}

impl GroundTruth for LocalGroundTruth {
    fn truth_at(&mut self, _step: u64) -> Result<Option<TruthFrame>, ClientError> {
        self.link.with_world(|world| {
            let robots = (0..world.robot_count())
                .map(|i| world.robot_pose(RobotId(i as u32)))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(Some(TruthFrame {
                step: world.step_count(),
                time_ns: world.time_ns(),
                robots,
                ball: world.ball_position(),
                observation: world.overhead_observation().clone(),
            }))
        })
    }
}

/// What a [`GroundTruth`] answered: the truth of a period, none, or why it failed.
pub(crate) type TruthRead = Result<Option<TruthFrame>, ClientError>;

/// The ground truth read on another thread and handed over with each control period: the truth source of an
/// observer that runs on a [`ThreadedObserver`](crate::write::ThreadedObserver) thread while the truth can only be read
/// where the learning runs (an in-process world is not shared across threads).
///
/// Clones share the same hand-over slot; [`ThreadedObserver::spawn_with_truth`](crate::write::ThreadedObserver::spawn_with_truth)
/// fills it before each control period reaches the observer.
#[derive(Debug, Clone, Default)]
pub struct HandedTruth {
    slot: Arc<Mutex<Option<TruthRead>>>,
}

impl HandedTruth {
    /// An empty hand-over slot.
    #[must_use]
    pub fn new() -> HandedTruth {
        HandedTruth::default()
    }

    /// Hands over the truth of the next control period.
    pub(crate) fn hand(&self, read: TruthRead) {
        *self.lock() = Some(read);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Option<TruthRead>> {
        // The slot holds a plain value, so a panic while it was locked cannot leave it half-written.
        self.slot.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl GroundTruth for HandedTruth {
    /// The truth handed over for this control period (`None` if nothing was).
    fn truth_at(&mut self, _step: u64) -> Result<Option<TruthFrame>, ClientError> {
        self.lock().take().unwrap_or(Ok(None))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use monitor_server::{BackgroundServer, Config};
    use robot_client::link::Body;
    use robot_client::link::LinkConfig;
    use sim::{WalkingCommand, World, WorldConfig};

    #[test]
    fn the_local_truth_is_the_worlds() {
        let world = World::new(WorldConfig::default(), 3).unwrap();
        let mut link = LocalLink::new(world, false);
        let mut truth = LocalGroundTruth::new(link.clone());
        link.walk(WalkingCommand::MoveForward).unwrap();
        let frame = truth.truth_at(1).unwrap().unwrap();
        assert_eq!(frame.step, 1);
        let pose = link.with_world(|world| world.robot_pose(RobotId(0)).unwrap());
        assert_eq!(frame.robots[0], pose);
        assert_eq!(frame.observation.step, 1);
    }

    #[test]
    fn the_tcp_truth_follows_the_robots_steps() {
        let server = BackgroundServer::start(Config {
            seed: 5,
            ..Config::default()
        })
        .unwrap();
        let link = LinkConfig::new(server.address());
        let mut body = robot_client::link::TcpBody::connect(link.clone(), None).unwrap();
        let mut truth = TcpGroundTruth::connect(&link).unwrap();
        for step in 1..=5 {
            let sensed = body.walk(WalkingCommand::LeftTurn).unwrap();
            assert_eq!(sensed.step, step);
            let frame = truth.truth_at(sensed.step).unwrap().unwrap();
            assert_eq!((frame.step, frame.time_ns), (sensed.step, sensed.time_ns));
            assert_eq!(frame.robots.len(), 1);
        }
    }
}
