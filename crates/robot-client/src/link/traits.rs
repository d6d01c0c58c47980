//! The robot's two links to the world, as traits of one capability each (after openrr's `arci`): its body (walk,
//! sense) and the global monitor (where is everything, and, in experiments, put things somewhere).
//!
//! Both are synchronous: the robot's control loop is sequential. Cross-cutting concerns (logging, recording)
//! wrap a link and implement the same trait; the implementation for `&mut T` lets a job borrow a link.

use nalgebra::Point2;
use protocol::SessionFacts;
use serde::{Deserialize, Serialize};
use sim::{OnboardReadings, OverheadObservation, Pose, RobotId, WalkingCommand, WorldEvent};

use crate::error::ClientError;

/// What the body reports after a control period (or when asked): the world's clock and the onboard readings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sensed {
    /// The world's step count.
    pub step: u64,
    /// The world's time, in nanoseconds (step count × control period).
    pub time_ns: u64,
    /// The onboard readings as of that step.
    pub readings: OnboardReadings,
}

/// Something that happened in the world, with the time it happened.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TimedEvent {
    /// The step after which it happened.
    pub step: u64,
    /// The world's time after that step, in nanoseconds.
    pub time_ns: u64,
    /// What happened.
    pub event: WorldEvent,
}

/// The robot's body: it executes walking commands and senses.
pub trait Body {
    /// Executes `command` for one control period and returns what the body senses after it.
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the link dropped (see [`Body::reconnect`]), or another error when the
    /// body refused the command.
    fn walk(&mut self, command: WalkingCommand) -> Result<Sensed, ClientError>;

    /// What the body senses now, without walking.
    ///
    /// # Errors
    ///
    /// As [`Body::walk`].
    fn sense(&mut self) -> Result<Sensed, ClientError>;

    /// Takes the world events received since the last call, oldest first.
    fn drain_events(&mut self) -> Vec<TimedEvent>;

    /// Which body this is.
    fn robot(&self) -> RobotId;

    /// The control period, in nanoseconds.
    fn control_period_ns(&self) -> u64;

    /// Re-establishes a lost link, reclaiming the same body.
    ///
    /// # Errors
    ///
    /// [`ClientError::ReconnectFailed`] when the policy's attempts are used up, or the error that made further
    /// attempts pointless.
    fn reconnect(&mut self) -> Result<(), ClientError>;
    /// Tells the world the link is still wanted while the robot stands waiting (a paused learning): a link over a
    /// connection pings it, so that the monitor's idle timeout does not close it. Does nothing by default.
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the link dropped (the next walk reconnects as usual).
    fn keep_alive(&mut self) -> Result<(), ClientError> {
        Ok(())
    }
}

/// The global monitor: the overhead camera's positions and, when allowed, placement.
pub trait Monitor {
    /// The overhead camera's latest frame (a missed detection is a `None` in it, not an error).
    ///
    /// # Errors
    ///
    /// [`ClientError::ConnectionLost`] when the link dropped.
    fn positions(&mut self) -> Result<OverheadObservation, ClientError>;

    /// Puts a robot at a pose.
    ///
    /// # Errors
    ///
    /// [`ClientError::PlacementNotAllowed`] when the monitor does not allow placement, [`ClientError::Refused`]
    /// for a pose outside the pitch, [`ClientError::ConnectionLost`] when the link dropped.
    fn place_robot(&mut self, robot: RobotId, pose: Pose) -> Result<(), ClientError>;

    /// Puts the ball at a position, at rest.
    ///
    /// # Errors
    ///
    /// As [`Monitor::place_robot`].
    fn place_ball(&mut self, position: Point2<f64>) -> Result<(), ClientError>;

    /// The facts of the monitor's session: pitch, control period, clock, whether placement is allowed.
    fn session(&self) -> &SessionFacts;

    /// Re-establishes a lost link.
    ///
    /// # Errors
    ///
    /// As [`Body::reconnect`].
    fn reconnect(&mut self) -> Result<(), ClientError>;
    /// As [`Body::keep_alive`], for the monitor's link.
    ///
    /// # Errors
    ///
    /// As [`Body::keep_alive`].
    fn keep_alive(&mut self) -> Result<(), ClientError> {
        Ok(())
    }
}

impl<T: Body + ?Sized> Body for &mut T {
    fn walk(&mut self, command: WalkingCommand) -> Result<Sensed, ClientError> {
        (**self).walk(command)
    }
    fn sense(&mut self) -> Result<Sensed, ClientError> {
        (**self).sense()
    }
    fn drain_events(&mut self) -> Vec<TimedEvent> {
        (**self).drain_events()
    }
    fn robot(&self) -> RobotId {
        (**self).robot()
    }
    fn control_period_ns(&self) -> u64 {
        (**self).control_period_ns()
    }
    fn reconnect(&mut self) -> Result<(), ClientError> {
        (**self).reconnect()
    }
    fn keep_alive(&mut self) -> Result<(), ClientError> {
        (**self).keep_alive()
    }
}

impl<T: Monitor + ?Sized> Monitor for &mut T {
    fn positions(&mut self) -> Result<OverheadObservation, ClientError> {
        (**self).positions()
    }
    fn place_robot(&mut self, robot: RobotId, pose: Pose) -> Result<(), ClientError> {
        (**self).place_robot(robot, pose)
    }
    fn place_ball(&mut self, position: Point2<f64>) -> Result<(), ClientError> {
        (**self).place_ball(position)
    }
    fn session(&self) -> &SessionFacts {
        (**self).session()
    }
    fn reconnect(&mut self) -> Result<(), ClientError> {
        (**self).reconnect()
    }
    fn keep_alive(&mut self) -> Result<(), ClientError> {
        (**self).keep_alive()
    }
}
