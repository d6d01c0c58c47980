//! The hand-written baseline FLC: the consequents a person would write for the learned behaviours' rule bases,
//! without any learning.

use super::{Behaviours, LearnedBehaviour};
use crate::error::ClientError;

/// The consequents of the hand-written FLC of `behaviour`, one singleton index per rule of its rule base.
///
/// The rules a person would write: turn towards the ball (or the target), walk forward when it is ahead. Every
/// rule whose angle set (ball-chasing's `ball_angle`, position-reaching's `target_angle`) is `left` turns left on
/// the spot, `centre` walks forward, `right` turns right; the distance and the goal angle do not matter. Between
/// the sets the centre of area blends the turn and the forward walk into `left_forward` / `right_forward`.
///
/// The angle input is the behaviour's bearing input ([`LearnedSpec::bearing_input`](super::LearnedSpec)) and its sets are found by their names (`left`, `centre`, `right`), the singletons by
/// theirs (`left_turn`, `move_forward`, `right_turn`), so the rules follow any behaviours file that keeps them.
///
/// # Errors
///
/// [`ClientError::Behaviours`] if the behaviours file lacks one of those names.
///
/// # Examples
///
/// ```
/// use robot_client::layers::behaviour::{Behaviours, LearnedBehaviour, hand_written_consequents};
/// use sim::WalkingCommand;
///
/// let behaviours = Behaviours::paper_default();
/// let genes = hand_written_consequents(&behaviours, LearnedBehaviour::BallChasing).unwrap();
/// let controller = behaviours.controller(LearnedBehaviour::BallChasing, &genes).unwrap();
/// let walking = behaviours.walking_layer();
/// assert_eq!(walking.command(&controller, &[1500.0, 0.0, 90.0]), WalkingCommand::MoveForward);
/// assert_eq!(walking.command(&controller, &[800.0, 120.0, 0.0]), WalkingCommand::LeftTurn);
/// assert_eq!(walking.command(&controller, &[800.0, -25.0, 0.0]), WalkingCommand::RightForward);
/// ```
pub fn hand_written_consequents(
    behaviours: &Behaviours,
    behaviour: LearnedBehaviour,
) -> Result<Vec<usize>, ClientError> {
    let template = behaviours.template(behaviour);
    let spec = behaviour.spec();
    let angle_name = spec.inputs[spec.bearing_input];
    let missing = |what: String| {
        ClientError::Behaviours(format!(
            "the hand-written {behaviour} FLC needs {what} in the behaviours file"
        ))
    };
    let inputs = template.inputs();
    let angle = inputs
        .iter()
        .position(|input| input.name == angle_name)
        .ok_or_else(|| missing(format!("an input named `{angle_name}`")))?;
    let singleton = |name: &str| {
        template
            .singletons()
            .iter()
            .position(|singleton| singleton.name == name)
            .ok_or_else(|| missing(format!("a singleton named `{name}`")))
    };
    let consequent_of_set = inputs[angle]
        .sets
        .iter()
        .map(|set| match set.name.as_str() {
            "left" => singleton("left_turn"),
            "centre" => singleton("move_forward"),
            "right" => singleton("right_turn"),
            other => Err(missing(format!(
                "`{angle_name}` sets named left, centre and right (not `{other}`)"
            ))),
        })
        .collect::<Result<Vec<_>, _>>()?;
    // Rules are the product of the inputs' sets in row-major order, the last input turning fastest.
    let stride: usize = inputs[angle + 1..]
        .iter()
        .map(|input| input.sets.len())
        .product();
    let sets = inputs[angle].sets.len();
    Ok((0..template.rule_count())
        .map(|rule| consequent_of_set[(rule / stride) % sets])
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;
    use sim::WalkingCommand;

    #[test]
    fn the_rules_turn_towards_the_goal_and_walk_when_it_is_ahead() {
        let behaviours = Behaviours::paper_default();
        let walking = behaviours.walking_layer();
        let reaching = behaviours
            .controller(
                LearnedBehaviour::PositionReaching,
                &hand_written_consequents(&behaviours, LearnedBehaviour::PositionReaching).unwrap(),
            )
            .unwrap();
        let cases = [
            ([2500.0, 0.0], WalkingCommand::MoveForward),
            ([200.0, 5.0], WalkingCommand::MoveForward),
            ([1200.0, 90.0], WalkingCommand::LeftTurn),
            ([1200.0, -170.0], WalkingCommand::RightTurn),
            ([600.0, 25.0], WalkingCommand::LeftForward),
        ];
        for (inputs, expected) in cases {
            assert_eq!(walking.command(&reaching, &inputs), expected, "{inputs:?}");
        }
        let chasing = hand_written_consequents(&behaviours, LearnedBehaviour::BallChasing).unwrap();
        assert_eq!(chasing.len(), 27);
        let controller = behaviours
            .controller(LearnedBehaviour::BallChasing, &chasing)
            .unwrap();
        for goal_angle in [-150.0, 0.0, 150.0] {
            assert_eq!(
                walking.command(&controller, &[900.0, -100.0, goal_angle]),
                WalkingCommand::RightTurn
            );
        }
    }

    #[test]
    fn a_file_without_the_names_is_refused() {
        let mut file = Behaviours::paper_default().file().clone();
        let json = serde_json::to_string(&file)
            .unwrap()
            .replace("\"centre\"", "\"middle\"");
        file = serde_json::from_str(&json).unwrap();
        let behaviours = Behaviours::from_file(file).unwrap();
        let error = hand_written_consequents(&behaviours, LearnedBehaviour::BallChasing)
            .unwrap_err()
            .to_string();
        assert!(error.contains("middle"), "{error}");
    }
}
