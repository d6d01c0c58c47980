//! The predefined antecedents of the two learned behaviours and the walking-command singletons, as a data file.
//!
//! `crates/robot-client/behaviours.json` is the default (embedded in the binary); `--behaviours FILE` loads
//! another with the same shape, so a user can change the fuzzy sets without recompiling.

use fuzzy::{Controller, ControllerDefinition, InputVariable, Membership, Singleton, TNorm};
use serde::{Deserialize, Serialize};
use sim::WalkingCommand;

use super::{LearnedBehaviour, PerBehaviour};
use crate::error::ClientError;
use crate::layers::WalkingLayer;

/// The default behaviours file, with PAPER-NOTES' fuzzy sets.
pub const DEFAULT_BEHAVIOURS_JSON: &str = include_str!("../../../behaviours.json");

/// The `format` tag of a behaviours file.
const FORMAT: &str = "robot-behaviours";

/// The input variables of one learned behaviour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BehaviourInputs {
    /// The input variables (fuzzy's serde type), in the order the robot fills them.
    pub inputs: Vec<InputVariable>,
}

/// The behaviours file as written: singletons, output dimensions, t-norm and each learned behaviour's inputs.
///
/// Distances are in millimetres, angles in degrees relative to the heading, positive to the left.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BehavioursFile {
    /// Always `robot-behaviours`.
    pub format: String,
    /// Always 1.
    pub version: u32,
    /// How rule antecedents combine.
    pub t_norm: TNorm,
    /// The output space's dimensions (forward speed, turn rate).
    pub output_dimensions: Vec<String>,
    /// One singleton per walking command, named by the command (`move_forward`, …).
    pub singletons: Vec<Singleton>,
    /// Ball-chasing's inputs: ball distance (mm), ball angle (deg), goal angle (deg).
    pub ball_chasing: BehaviourInputs,
    /// Position-reaching's inputs: target distance (mm), target angle (deg).
    pub position_reaching: BehaviourInputs,
}

/// The checked behaviours file: the walking layer and a controller template per learned behaviour.
#[derive(Debug, Clone)]
pub struct Behaviours {
    file: BehavioursFile,
    walking: WalkingLayer,
    templates: PerBehaviour<Controller>,
}

impl Behaviours {
    /// Parses and checks a behaviours file.
    ///
    /// # Errors
    ///
    /// [`ClientError::Behaviours`] for malformed JSON, a wrong format tag or version, a singleton that is not named
    /// after a walking command, inputs that are not named as the robot fills them, or a definition the fuzzy crate
    /// refuses.
    pub fn from_json(json: &str) -> Result<Behaviours, ClientError> {
        let file: BehavioursFile = serde_json::from_str(json)
            .map_err(|error| ClientError::Behaviours(error.to_string()))?;
        Behaviours::from_file(file)
    }

    /// Checks an already parsed behaviours file.
    ///
    /// # Errors
    ///
    /// As [`Behaviours::from_json`], except for JSON syntax.
    pub fn from_file(file: BehavioursFile) -> Result<Behaviours, ClientError> {
        let bad = |message: String| Err(ClientError::Behaviours(message));
        if file.format != FORMAT {
            return bad(format!(
                "`format` is `{}`, expected `{FORMAT}`",
                file.format
            ));
        }
        if file.version != 1 {
            return bad(format!(
                "`version` is {}, this build reads version 1",
                file.version
            ));
        }
        let walking = WalkingLayer::from_singletons(&file.singletons)?;
        let build = |which: &str,
                     inputs: &BehaviourInputs,
                     names: &[&str]|
         -> Result<Controller, ClientError> {
            let given: Vec<&str> = inputs
                .inputs
                .iter()
                .map(|input| input.name.as_str())
                .collect();
            if given != names {
                return Err(ClientError::Behaviours(format!(
                    "{which} must have the inputs {names:?} in this order, found {given:?}"
                )));
            }
            for input in &inputs.inputs {
                check_coverage(which, input)?;
            }
            let rules: usize = inputs.inputs.iter().map(|input| input.sets.len()).product();
            let stop = walking
                .commands()
                .iter()
                .position(|&c| c == WalkingCommand::Stop)
                .unwrap_or(0);
            Controller::new(ControllerDefinition {
                inputs: inputs.inputs.clone(),
                output_dimensions: file.output_dimensions.clone(),
                singletons: file.singletons.clone(),
                t_norm: file.t_norm,
                consequents: vec![stop; rules],
            })
            .map_err(|error| ClientError::Behaviours(format!("{which}: {error}")))
        };
        let templates = PerBehaviour::try_from_fn(|behaviour| {
            let spec = behaviour.spec();
            build(behaviour.name(), (spec.file_section)(&file), spec.inputs)
        })?;
        Ok(Behaviours {
            walking,
            templates,
            file,
        })
    }

    /// The embedded default file ([`DEFAULT_BEHAVIOURS_JSON`]).
    ///
    /// # Panics
    ///
    /// Never: the embedded file is checked by the crate's tests.
    #[must_use]
    pub fn paper_default() -> Behaviours {
        Behaviours::from_json(DEFAULT_BEHAVIOURS_JSON)
            .expect("the embedded behaviours file is valid")
    }

    /// The file these behaviours were read from.
    #[must_use]
    pub fn file(&self) -> &BehavioursFile {
        &self.file
    }

    /// The walking layer (which command each singleton is).
    #[must_use]
    pub fn walking_layer(&self) -> &WalkingLayer {
        &self.walking
    }

    /// The number of walking-command singletons, K (the alleles of a gene).
    #[must_use]
    pub fn singleton_count(&self) -> usize {
        self.walking.commands().len()
    }

    /// The controller template of a learned behaviour (every consequent `stop`).
    #[must_use]
    pub fn template(&self, behaviour: LearnedBehaviour) -> &Controller {
        &self.templates[behaviour]
    }

    /// The number of rules of a learned behaviour, M (the genes of a chromosome).
    #[must_use]
    pub fn rule_count(&self, behaviour: LearnedBehaviour) -> usize {
        self.template(behaviour).rule_count()
    }

    /// A controller of `behaviour` with the given consequents (a chromosome's genes).
    ///
    /// # Errors
    ///
    /// [`ClientError::Fuzzy`] if there is not one consequent per rule or one is not a singleton index.
    pub fn controller(
        &self,
        behaviour: LearnedBehaviour,
        consequents: &[usize],
    ) -> Result<Controller, ClientError> {
        let mut controller = self.template(behaviour).clone();
        controller.set_consequents(consequents)?;
        Ok(controller)
    }

    /// Which learned behaviour a saved controller belongs to, judged by its input names, if either.
    #[must_use]
    pub fn behaviour_of(controller: &Controller) -> Option<LearnedBehaviour> {
        let names: Vec<&str> = controller
            .inputs()
            .iter()
            .map(|input| input.name.as_str())
            .collect();
        LearnedBehaviour::ALL
            .into_iter()
            .find(|behaviour| names == behaviour.spec().inputs)
    }
}

/// Checks that some fuzzy set of `input` has a membership above 0 at every value of its range: a value in a gap
/// fires no rule, so the behaviour would have no walking command there and its runs would score 0.
///
/// The sets are piecewise linear, so between two neighbouring breakpoints of all the sets every membership is
/// linear: checking the breakpoints and the midpoints between them checks the whole range.
fn check_coverage(which: &str, input: &InputVariable) -> Result<(), ClientError> {
    if !(input.min.is_finite() && input.max.is_finite() && input.min <= input.max) {
        // The fuzzy crate names this error with its own words.
        return Ok(());
    }
    let mut points = vec![input.min, input.max];
    for set in &input.sets {
        let breakpoints: &[f64] = match &set.membership {
            Membership::Triangle { a, b, c } => &[*a, *b, *c],
            Membership::Trapezoid { a, b, c, d } => &[*a, *b, *c, *d],
        };
        points.extend(
            breakpoints
                .iter()
                .filter(|&&p| p > input.min && p < input.max),
        );
    }
    points.sort_by(f64::total_cmp);
    points.dedup();
    let midpoints: Vec<f64> = points.windows(2).map(|w| (w[0] + w[1]) / 2.0).collect();
    let covered = |x: f64| input.sets.iter().any(|set| set.membership.degree(x) > 0.0);
    match points.iter().chain(&midpoints).find(|&&x| !covered(x)) {
        Some(x) => Err(ClientError::Behaviours(format!(
            "{which}: no fuzzy set of input `{}` covers {x} (its range is [{}, {}]); every value needs a set with a \
             membership above 0, or no rule fires there",
            input.name, input.min, input.max
        ))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_file_has_the_papers_rule_counts() {
        let behaviours = Behaviours::paper_default();
        assert_eq!(behaviours.rule_count(LearnedBehaviour::BallChasing), 27);
        assert_eq!(behaviours.rule_count(LearnedBehaviour::PositionReaching), 9);
        assert_eq!(behaviours.singleton_count(), 6);
        let names: Vec<&str> = behaviours.template(LearnedBehaviour::BallChasing).inputs()[1]
            .sets
            .iter()
            .map(|set| set.name.as_str())
            .collect();
        assert_eq!(names, ["left", "centre", "right"]);
    }

    #[test]
    fn the_default_sets_follow_the_paper_notes() {
        let behaviours = Behaviours::paper_default();
        let template = behaviours.template(LearnedBehaviour::PositionReaching);
        let distance = &template.inputs()[0];
        let degree = |set: usize, x: f64| distance.sets[set].membership.degree(x);
        assert_eq!((degree(0, 299.0), degree(0, 1000.0)), (1.0, 0.0));
        assert_eq!((degree(1, 1000.0), degree(2, 2000.0)), (1.0, 1.0));
        let angle = &template.inputs()[1];
        assert_eq!(
            angle.sets[0].membership.degree(90.0),
            1.0,
            "left is positive"
        );
        assert_eq!(angle.sets[2].membership.degree(-90.0), 1.0);
        assert_eq!(angle.sets[1].membership.degree(22.5), 0.5);
    }

    fn check_refused(edit: impl FnOnce(&mut serde_json::Value), needle: &str) {
        let mut value: serde_json::Value = serde_json::from_str(DEFAULT_BEHAVIOURS_JSON).unwrap();
        edit(&mut value);
        let error = Behaviours::from_json(&value.to_string())
            .expect_err(needle)
            .to_string();
        assert!(error.contains(needle), "{error} should mention {needle}");
    }

    #[test]
    fn bad_files_are_refused_with_a_reason() {
        check_refused(|v| v["format"] = "other".into(), "format");
        check_refused(|v| v["version"] = 2.into(), "version");
        check_refused(|v| v["singletons"][0]["name"] = "jump".into(), "jump");
        check_refused(
            |v| v["ball_chasing"]["inputs"][0]["name"] = "distance".into(),
            "ball_chasing",
        );
        check_refused(
            |v| v["position_reaching"]["inputs"][1]["max"] = (-200.0).into(),
            "position_reaching",
        );
        check_refused(|v| v["extra"] = 1.into(), "extra");
    }

    #[test]
    fn fuzzy_sets_with_a_gap_are_refused_naming_the_input() {
        // `medium` moved right: between 1000 and 1100 mm no set of the target distance has a membership.
        check_refused(
            |v| {
                v["position_reaching"]["inputs"][0]["sets"][1]["membership"]["triangle"] =
                    serde_json::json!({"a": 1100.0, "b": 1500.0, "c": 2000.0});
            },
            "no fuzzy set of input `target_distance` covers 1000",
        );
        // An angle range wider than its sets: nothing covers the edge.
        check_refused(
            |v| v["ball_chasing"]["inputs"][1]["min"] = (-270.0).into(),
            "ball_angle",
        );
    }

    #[test]
    fn a_saved_controller_is_recognised() {
        let behaviours = Behaviours::paper_default();
        let controller = behaviours
            .controller(LearnedBehaviour::BallChasing, &[1; 27])
            .unwrap();
        let loaded = Controller::from_json(&controller.to_json_pretty()).unwrap();
        assert_eq!(
            Behaviours::behaviour_of(&loaded),
            Some(LearnedBehaviour::BallChasing)
        );
        let reaching = behaviours
            .controller(LearnedBehaviour::PositionReaching, &[1; 9])
            .unwrap();
        assert_eq!(
            Behaviours::behaviour_of(&reaching),
            Some(LearnedBehaviour::PositionReaching)
        );
    }
}
