//! The one error type of the crate: what can be refused when building or driving a [`World`](crate::World).

use crate::{RobotId, WalkingCommand};

/// Everything the simulation can refuse.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A robot id at or beyond the world's robot count was given.
    #[error("unknown robot {robot}: the world has {count} robot(s)")]
    UnknownRobot {
        /// The id that was asked for.
        robot: RobotId,
        /// How many robots the world has (valid ids are `0..count`).
        count: usize,
    },
    /// A pose or position handed to a placement call is non-finite or outside the pitch.
    #[error("bad placement: {reason}")]
    BadPlacement {
        /// What is wrong with the placement, with the offending values.
        reason: String,
    },
    /// A configuration value is out of its allowed range.
    #[error("invalid config: `{field}` {reason}")]
    InvalidConfig {
        /// The dotted path of the offending field, e.g. `timing.substeps`.
        field: String,
        /// Why the value was refused.
        reason: String,
    },
    /// A string names none of the six walking commands.
    #[error(
        "`{name}` is not a walking command (expected one of move_forward, left_forward, right_forward, left_turn, right_turn, stop)"
    )]
    UnknownCommand {
        /// The string that was given.
        name: String,
    },
    /// A motion-sample file holds no sample rows.
    #[error("the motion-sample file holds no samples")]
    EmptySamples,
    /// A motion-sample file has no row for one of the walking commands.
    #[error("the motion samples have no row for the walking command `{command}`")]
    MissingSamples {
        /// The command without samples.
        command: WalkingCommand,
    },
    /// A row of a motion-sample file could not be read.
    #[error("bad motion sample on line {line}, field `{field}`: {reason}")]
    BadSample {
        /// The 1-based line number in the file.
        line: usize,
        /// The column name of the offending field (or `row` for a wrong field count).
        field: String,
        /// Why the field was refused.
        reason: String,
    },
}
