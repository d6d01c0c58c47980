//! A search for the ball on its own ([`search_for_the_ball`]): the ball-searching heuristic driven period by period
//! as the learning drives it, asking the monitor for the robot's pose when the search walks somewhere. A test of a
//! ball-chasing controller starts with one, and the search's own behaviour tests use it.

use serde::{Deserialize, Serialize};

use crate::error::ClientError;
use crate::layers::{BallSearching, obstacle_found};
use crate::learning::{LearningConfig, robot_pose};
use crate::link::{Body, Monitor, Sensed};

/// What a search for the ball came to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SearchOutcome {
    /// The readings at the end: the ball in them if it was found.
    pub sensed: Sensed,
    /// Control periods walked.
    pub periods: u64,
    /// Whether the onboard camera saw the ball within the periods allowed.
    pub found: bool,
}

/// Searches with the ball-searching heuristic of `config` (from a fresh search: no memory of the ball) until the
/// onboard camera sees the ball or `max_periods` are used up.
///
/// # Errors
///
/// Any link error.
pub fn search_for_the_ball(
    config: &LearningConfig,
    body: &mut dyn Body,
    monitor: &mut dyn Monitor,
    mut sensed: Sensed,
    max_periods: u64,
) -> Result<SearchOutcome, ClientError> {
    let mut search = BallSearching::new(config.search, config.avoid);
    let robot = body.robot();
    let mut pose = robot_pose(&monitor.positions()?, robot);
    let mut periods = 0;
    while sensed.readings.ball.is_none() && periods < max_periods {
        let obstacle = obstacle_found(&sensed.readings, config.obstacle_range_mm);
        let command = search.command(&sensed.readings, obstacle, pose, &monitor.session().pitch);
        sensed = body.walk(command)?;
        periods += 1;
        let mut fresh = None;
        if sensed.readings.ball.is_none() && search.needs_pose() {
            fresh = robot_pose(&monitor.positions()?, robot);
            pose = fresh.or(pose);
        }
        search.observe(&sensed.readings, fresh);
    }
    Ok(SearchOutcome {
        sensed,
        periods,
        found: sensed.readings.ball.is_some(),
    })
}
