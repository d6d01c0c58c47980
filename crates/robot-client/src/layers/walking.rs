//! The walking layer (paper 2.3): turns a behaviour's crisp FLC output into one of the six walking commands.

use fuzzy::{Controller, Singleton};
use sim::WalkingCommand;

use crate::error::ClientError;

/// The walking layer: the walking command each output singleton stands for.
///
/// Each walking command is a point in (forward speed, turn rate) (PAPER-NOTES: move_forward (1, 0),
/// left_forward (0.8, 0.5), right_forward (0.8, −0.5), left_turn (0, 1), right_turn (0, −1), stop (0, 0)); the
/// crisp output of a behaviour's FLC is the centre of area of its fired rules' points, and the walking layer
/// executes the command nearest to it (*assumed*). When no rule fires, the robot stops.
///
/// # Examples
///
/// ```
/// use robot_client::{Behaviours, LearnedBehaviour};
/// use sim::WalkingCommand;
///
/// let behaviours = Behaviours::paper_default();
/// let controller = behaviours.controller(LearnedBehaviour::BallChasing, &[0; 27]).unwrap(); // every rule: move_forward
/// let command = behaviours.walking_layer().command(&controller, &[1500.0, 10.0, 0.0]);
/// assert_eq!(command, WalkingCommand::MoveForward);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct WalkingLayer {
    commands: Vec<WalkingCommand>,
}

impl WalkingLayer {
    /// The layer of controllers with these output singletons, each named after its walking command
    /// (`move_forward`, …), in the controllers' singleton order.
    ///
    /// # Errors
    ///
    /// [`ClientError::Behaviours`] for a singleton that is not named after a walking command.
    pub(crate) fn from_singletons(singletons: &[Singleton]) -> Result<WalkingLayer, ClientError> {
        let commands = singletons
            .iter()
            .map(|singleton| {
                singleton
                    .name
                    .parse::<WalkingCommand>()
                    .map_err(|error| ClientError::Behaviours(format!("singleton {error}")))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(WalkingLayer { commands })
    }

    /// The walking commands, one per singleton.
    #[must_use]
    pub fn commands(&self) -> &[WalkingCommand] {
        &self.commands
    }

    /// Infers `controller` at `inputs` and returns the walking command nearest to its crisp output, or
    /// [`WalkingCommand::Stop`] when no rule fired.
    ///
    /// # Panics
    ///
    /// Panics if `inputs` does not hold one value per input of `controller`, or if `controller` was not built from
    /// the same behaviours file (its singletons must be this layer's).
    #[must_use]
    pub fn command(&self, controller: &Controller, inputs: &[f64]) -> WalkingCommand {
        match controller.infer(inputs) {
            Some(output) => self.commands[controller.nearest_singleton(&output)],
            None => WalkingCommand::Stop,
        }
    }
}

#[cfg(test)]
mod tests {
    use fuzzy::Controller;
    use sim::WalkingCommand;

    use crate::layers::behaviour::{Behaviours, LearnedBehaviour};

    /// A position-reaching controller with every rule `consequent` except rule `rule`, which is `special`.
    fn controller(
        rule: usize,
        special: WalkingCommand,
        consequent: WalkingCommand,
    ) -> (Behaviours, Controller) {
        let behaviours = Behaviours::paper_default();
        let mut genes = [consequent.index(); 9];
        genes[rule] = special.index();
        let controller = behaviours
            .controller(LearnedBehaviour::PositionReaching, &genes)
            .unwrap();
        (behaviours, controller)
    }

    fn check(inputs: [f64; 2], rule: usize, special: WalkingCommand, expected: WalkingCommand) {
        let (behaviours, controller) = controller(rule, special, WalkingCommand::Stop);
        let got = behaviours.walking_layer().command(&controller, &inputs);
        assert_eq!(got, expected, "inputs {inputs:?}, rule {rule} = {special}");
    }

    #[test]
    fn a_single_fired_rule_gives_its_command() {
        // Rule order: distance (near, medium, far) × angle (left, centre, right), angle fastest.
        check(
            [2500.0, 0.0],
            7,
            WalkingCommand::MoveForward,
            WalkingCommand::MoveForward,
        );
        check(
            [2500.0, 90.0],
            6,
            WalkingCommand::LeftTurn,
            WalkingCommand::LeftTurn,
        );
        check(
            [100.0, -90.0],
            2,
            WalkingCommand::RightForward,
            WalkingCommand::RightForward,
        );
        // Another rule fires: every other rule says stop.
        check(
            [2500.0, 90.0],
            7,
            WalkingCommand::MoveForward,
            WalkingCommand::Stop,
        );
    }

    #[test]
    fn a_blend_goes_to_the_nearest_command() {
        // At 22.5° left the centre and left sets fire 0.5 each: forward (1, 0) and left turn (0, 1) blend to
        // (0.5, 0.5), whose nearest command is left_forward (0.8, 0.5).
        let behaviours = Behaviours::paper_default();
        let mut genes = [WalkingCommand::Stop.index(); 9];
        genes[6] = WalkingCommand::LeftTurn.index();
        genes[7] = WalkingCommand::MoveForward.index();
        let controller = behaviours
            .controller(LearnedBehaviour::PositionReaching, &genes)
            .unwrap();
        let got = behaviours
            .walking_layer()
            .command(&controller, &[2500.0, 22.5]);
        assert_eq!(got, WalkingCommand::LeftForward);
    }

    #[test]
    fn nothing_fired_means_stop() {
        let behaviours = Behaviours::paper_default();
        let controller = behaviours
            .controller(LearnedBehaviour::PositionReaching, &[0; 9])
            .unwrap();
        assert_eq!(
            behaviours
                .walking_layer()
                .command(&controller, &[f64::NAN, 0.0]),
            WalkingCommand::Stop
        );
    }

    #[test]
    fn singletons_map_to_their_commands_in_order() {
        let behaviours = Behaviours::paper_default();
        assert_eq!(behaviours.walking_layer().commands(), &WalkingCommand::ALL);
        assert_eq!(
            behaviours.walking_layer().commands()[3],
            WalkingCommand::LeftTurn
        );
    }
}
