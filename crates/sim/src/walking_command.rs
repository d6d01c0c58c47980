//! The six walking commands of the paper's walking layer (section 2.3).

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::SimError;

/// One of the six walking commands the walking layer executes for a control period.
///
/// Serialised (serde, `Display`, `FromStr`) as its snake_case name, e.g. `"move_forward"`;
/// parsing any other string gives [`SimError::UnknownCommand`].
///
/// # Examples
/// ```
/// use sim::WalkingCommand;
/// let c: WalkingCommand = "left_turn".parse().unwrap();
/// assert_eq!(c, WalkingCommand::LeftTurn);
/// assert_eq!(c.to_string(), "left_turn");
/// assert_eq!(WalkingCommand::ALL[c.index()], c);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WalkingCommand {
    /// Walk straight ahead.
    MoveForward,
    /// Walk forward while turning left.
    LeftForward,
    /// Walk forward while turning right.
    RightForward,
    /// Turn left on the spot.
    LeftTurn,
    /// Turn right on the spot.
    RightTurn,
    /// Stand still.
    Stop,
}

impl WalkingCommand {
    /// All six commands, in the paper's order; `ALL[c.index()] == c`.
    pub const ALL: [WalkingCommand; 6] = [
        WalkingCommand::MoveForward,
        WalkingCommand::LeftForward,
        WalkingCommand::RightForward,
        WalkingCommand::LeftTurn,
        WalkingCommand::RightTurn,
        WalkingCommand::Stop,
    ];

    /// The position of this command in [`WalkingCommand::ALL`].
    #[must_use]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The snake_case name of this command, as used in JSON and CSV.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            WalkingCommand::MoveForward => "move_forward",
            WalkingCommand::LeftForward => "left_forward",
            WalkingCommand::RightForward => "right_forward",
            WalkingCommand::LeftTurn => "left_turn",
            WalkingCommand::RightTurn => "right_turn",
            WalkingCommand::Stop => "stop",
        }
    }
}

impl fmt::Display for WalkingCommand {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for WalkingCommand {
    type Err = SimError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        WalkingCommand::ALL
            .into_iter()
            .find(|c| c.name() == s)
            .ok_or_else(|| SimError::UnknownCommand { name: s.to_owned() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_through_display_from_str_and_serde() {
        for (i, c) in WalkingCommand::ALL.into_iter().enumerate() {
            assert_eq!(c.index(), i);
            assert_eq!(c.name().parse::<WalkingCommand>().unwrap(), c);
            let json = serde_json::to_string(&c).unwrap();
            assert_eq!(json, format!("\"{}\"", c.name()));
            assert_eq!(serde_json::from_str::<WalkingCommand>(&json).unwrap(), c);
        }
    }

    #[test]
    fn unknown_names_are_refused() {
        assert!("forward".parse::<WalkingCommand>().is_err());
        assert!("MoveForward".parse::<WalkingCommand>().is_err());
        assert!(serde_json::from_str::<WalkingCommand>("\"jump\"").is_err());
    }
}
