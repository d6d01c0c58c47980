//! A hand-written stand-in for a learned behaviour that is not being learned (or has finished learning): head for
//! a bearing, turning on the spot when it is far off and walking when it is ahead.

use sim::WalkingCommand;

/// The walking command that heads for something at `bearing_deg` (relative to the heading, positive to the left).
///
/// Within ±15° walk straight, within ±45° walk while turning, beyond that turn on the spot.
///
/// # Examples
///
/// ```
/// use robot_client::layers::homing_command;
/// use sim::WalkingCommand;
///
/// assert_eq!(homing_command(5.0), WalkingCommand::MoveForward);
/// assert_eq!(homing_command(-30.0), WalkingCommand::RightForward);
/// assert_eq!(homing_command(120.0), WalkingCommand::LeftTurn);
/// ```
#[must_use]
pub fn homing_command(bearing_deg: f64) -> WalkingCommand {
    match bearing_deg {
        b if b.abs() <= 15.0 => WalkingCommand::MoveForward,
        b if (15.0..=45.0).contains(&b) => WalkingCommand::LeftForward,
        b if (-45.0..=-15.0).contains(&b) => WalkingCommand::RightForward,
        b if b > 0.0 => WalkingCommand::LeftTurn,
        _ => WalkingCommand::RightTurn,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heads_for_the_bearing() {
        let cases = [
            (0.0, WalkingCommand::MoveForward),
            (15.0, WalkingCommand::MoveForward),
            (-20.0, WalkingCommand::RightForward),
            (40.0, WalkingCommand::LeftForward),
            (46.0, WalkingCommand::LeftTurn),
            (-179.0, WalkingCommand::RightTurn),
            (f64::NAN, WalkingCommand::RightTurn),
        ];
        for (bearing, expected) in cases {
            assert_eq!(homing_command(bearing), expected, "{bearing}");
        }
    }
}
