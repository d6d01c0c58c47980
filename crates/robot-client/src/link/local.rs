//! An in-process link over a `sim::World`, implementing both the body and the monitor: for unit tests and the
//! in-process benchmark (`--in-process`). The TCP links are the normal path; this one skips the network only.

use std::cell::RefCell;
use std::rc::Rc;

use nalgebra::Point2;
use protocol::{ClockMode, SessionFacts};
use sim::{OverheadObservation, Pose, RobotId, WalkingCommand, World};

use super::{Body, Monitor, Sensed, TimedEvent};
use crate::error::ClientError;

#[derive(Debug)]
struct Shared {
    world: World,
    events: Vec<TimedEvent>,
}

/// A handle on an in-process world that is both robot 0's body and the monitor; clones share the world.
///
/// Like a lockstep server with one robot, the world advances one control period per walk.
#[derive(Debug, Clone)]
pub struct LocalLink {
    shared: Rc<RefCell<Shared>>,
    facts: SessionFacts,
}

impl LocalLink {
    /// Wraps a world; `allow_placement` says whether the monitor side may place the robot and the ball.
    #[must_use]
    pub fn new(world: World, allow_placement: bool) -> LocalLink {
        let facts = SessionFacts {
            robot: Some(RobotId(0)),
            robot_count: world.robot_count(),
            pitch: world.pitch().clone(),
            control_period_ns: world.control_period_ns(),
            clock: ClockMode::Lockstep,
            step: world.step_count(),
            placement_allowed: allow_placement,
        };
        LocalLink {
            shared: Rc::new(RefCell::new(Shared {
                world,
                events: Vec::new(),
            })),
            facts,
        }
    }

    /// Reads the world directly (ground truth, for tests).
    pub fn with_world<R>(&self, read: impl FnOnce(&World) -> R) -> R {
        read(&self.shared.borrow().world)
    }

    fn sensed(world: &World) -> Result<Sensed, ClientError> {
        Ok(Sensed {
            step: world.step_count(),
            time_ns: world.time_ns(),
            readings: *world.onboard_readings(RobotId(0))?,
        })
    }
}

impl Body for LocalLink {
    fn walk(&mut self, command: WalkingCommand) -> Result<Sensed, ClientError> {
        let mut shared = self.shared.borrow_mut();
        shared.world.set_command(RobotId(0), command)?;
        let report = shared.world.step();
        let (step, time_ns) = (shared.world.step_count(), shared.world.time_ns());
        shared
            .events
            .extend(report.events.into_iter().map(|event| TimedEvent {
                step,
                time_ns,
                event,
            }));
        LocalLink::sensed(&shared.world)
    }

    fn sense(&mut self) -> Result<Sensed, ClientError> {
        LocalLink::sensed(&self.shared.borrow().world)
    }

    fn drain_events(&mut self) -> Vec<TimedEvent> {
        std::mem::take(&mut self.shared.borrow_mut().events)
    }

    fn robot(&self) -> RobotId {
        RobotId(0)
    }

    fn control_period_ns(&self) -> u64 {
        self.facts.control_period_ns
    }

    fn reconnect(&mut self) -> Result<(), ClientError> {
        Ok(())
    }
}

impl Monitor for LocalLink {
    fn positions(&mut self) -> Result<OverheadObservation, ClientError> {
        Ok(self.shared.borrow().world.overhead_observation().clone())
    }

    fn place_robot(&mut self, robot: RobotId, pose: Pose) -> Result<(), ClientError> {
        if !self.facts.placement_allowed {
            return Err(ClientError::PlacementNotAllowed {
                address: "the in-process world".into(),
            });
        }
        Ok(self.shared.borrow_mut().world.set_robot_pose(robot, pose)?)
    }

    fn place_ball(&mut self, position: Point2<f64>) -> Result<(), ClientError> {
        if !self.facts.placement_allowed {
            return Err(ClientError::PlacementNotAllowed {
                address: "the in-process world".into(),
            });
        }
        Ok(self.shared.borrow_mut().world.set_ball_position(position)?)
    }

    fn session(&self) -> &SessionFacts {
        &self.facts
    }

    fn reconnect(&mut self) -> Result<(), ClientError> {
        Ok(())
    }
}
