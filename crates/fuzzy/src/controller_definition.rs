//! The plain description of a controller (inputs, output space, singletons, t-norm, consequents) and its checks.

use std::collections::HashSet;

use crate::{
    FuzzyError, InputVariable, MAX_INPUTS, MAX_OUTPUT_DIMENSIONS, MAX_SETS_PER_INPUT, Singleton,
    TNorm,
};

/// Words that FLL's rule parser reads as keywords (connectives and hedges), so no name may be one.
const FLL_KEYWORDS: [&str; 13] = [
    "if",
    "is",
    "then",
    "and",
    "or",
    "with",
    "not",
    "any",
    "very",
    "somewhat",
    "seldom",
    "extremely",
    "none",
];

/// Everything that defines a fuzzy logic controller; [`Controller::new`](crate::Controller::new) checks it.
///
/// The rule base is the complete grid over the inputs' fuzzy sets: rule `m` combines one set of
/// each input, numbered row-major with the last input varying fastest, i.e. for three inputs
/// `m = ((i1 * L2) + i2) * L3 + i3`. `consequents[m]` is the index of rule `m`'s singleton.
///
/// # Examples
///
/// ```
/// use fuzzy::{ControllerDefinition, FuzzySet, InputVariable, Membership, Singleton, TNorm};
///
/// let sets = vec![
///     FuzzySet::new("low", Membership::Trapezoid { a: 0.0, b: 0.0, c: 0.0, d: 1.0 }),
///     FuzzySet::new("high", Membership::Trapezoid { a: 0.0, b: 1.0, c: 1.0, d: 1.0 }),
/// ];
/// let definition = ControllerDefinition {
///     inputs: vec![
///         InputVariable::new("x", 0.0, 1.0, sets.clone()),
///         InputVariable::new("y", 0.0, 1.0, sets),
///     ],
///     output_dimensions: vec!["speed".to_owned()],
///     singletons: vec![Singleton::new("slow", [0.0]), Singleton::new("fast", [1.0])],
///     t_norm: TNorm::Minimum,
///     consequents: vec![0, 0, 1, 1],
/// };
/// assert_eq!(definition.rule_count(), 4);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ControllerDefinition {
    /// The input variables, in the order `infer` takes their values.
    pub inputs: Vec<InputVariable>,
    /// The names of the output dimensions, e.g. `forward_speed` and `turn_rate`.
    pub output_dimensions: Vec<String>,
    /// The output singletons the consequents choose among.
    pub singletons: Vec<Singleton>,
    /// How antecedent memberships combine into a firing strength.
    pub t_norm: TNorm,
    /// One singleton index per rule, in the grid order.
    pub consequents: Vec<usize>,
}

impl ControllerDefinition {
    /// Returns the number of rules of the grid, the product of the inputs' set counts (1 for no inputs).
    #[must_use]
    pub fn rule_count(&self) -> usize {
        self.inputs.iter().map(|input| input.sets.len()).product()
    }

    /// Checks everything except the consequents.
    pub(crate) fn validate_antecedents_and_singletons(&self) -> Result<(), FuzzyError> {
        self.validate_inputs()?;
        self.validate_outputs()?;
        self.validate_singletons()
    }

    fn validate_inputs(&self) -> Result<(), FuzzyError> {
        if self.inputs.is_empty() {
            return Err(FuzzyError::NoInputs);
        }
        if self.inputs.len() > MAX_INPUTS {
            return Err(FuzzyError::TooManyInputs {
                count: self.inputs.len(),
                max: MAX_INPUTS,
            });
        }
        for input in &self.inputs {
            check_name("an input variable", &input.name)?;
            if !(input.min.is_finite() && input.max.is_finite() && input.min < input.max) {
                return Err(FuzzyError::InvalidRange {
                    variable: input.name.clone(),
                    min: input.min,
                    max: input.max,
                });
            }
            if input.sets.is_empty() {
                return Err(FuzzyError::NoSets {
                    variable: input.name.clone(),
                });
            }
            if input.sets.len() > MAX_SETS_PER_INPUT {
                return Err(FuzzyError::TooManySets {
                    variable: input.name.clone(),
                    count: input.sets.len(),
                    max: MAX_SETS_PER_INPUT,
                });
            }
            let what = format!("a fuzzy set of input variable `{}`", input.name);
            for set in &input.sets {
                check_name(&what, &set.name)?;
                if !set.membership.is_valid() {
                    return Err(FuzzyError::InvalidBreakpoints {
                        variable: input.name.clone(),
                        set: set.name.clone(),
                        breakpoints: set.membership.breakpoints(),
                    });
                }
            }
            check_distinct(
                &format!("the fuzzy sets of input variable `{}`", input.name),
                input.sets.iter().map(|set| set.name.as_str()),
            )?;
        }
        Ok(())
    }

    fn validate_outputs(&self) -> Result<(), FuzzyError> {
        if self.output_dimensions.is_empty() {
            return Err(FuzzyError::NoOutputDimensions);
        }
        if self.output_dimensions.len() > MAX_OUTPUT_DIMENSIONS {
            return Err(FuzzyError::TooManyDimensions {
                count: self.output_dimensions.len(),
                max: MAX_OUTPUT_DIMENSIONS,
            });
        }
        for name in &self.output_dimensions {
            check_name("an output dimension", name)?;
        }
        check_distinct(
            "the input variables and output dimensions",
            self.inputs
                .iter()
                .map(|input| input.name.as_str())
                .chain(self.output_dimensions.iter().map(String::as_str)),
        )
    }

    fn validate_singletons(&self) -> Result<(), FuzzyError> {
        if self.singletons.is_empty() {
            return Err(FuzzyError::NoSingletons);
        }
        for singleton in &self.singletons {
            check_name("a singleton", &singleton.name)?;
            if singleton.point.len() != self.output_dimensions.len() {
                return Err(FuzzyError::DimensionMismatch {
                    singleton: singleton.name.clone(),
                    expected: self.output_dimensions.len(),
                    found: singleton.point.len(),
                });
            }
            if !singleton.point.iter().all(|x| x.is_finite()) {
                return Err(FuzzyError::NonFinitePoint {
                    singleton: singleton.name.clone(),
                    point: singleton.point.clone(),
                });
            }
        }
        check_distinct(
            "the singletons",
            self.singletons
                .iter()
                .map(|singleton| singleton.name.as_str()),
        )
    }
}

/// Checks a consequent list against a rule count and a singleton count.
pub(crate) fn check_consequents(
    consequents: &[usize],
    rules: usize,
    singletons: usize,
) -> Result<(), FuzzyError> {
    if consequents.len() != rules {
        return Err(FuzzyError::ConsequentCount {
            expected: rules,
            found: consequents.len(),
        });
    }
    match consequents.iter().position(|&c| c >= singletons) {
        Some(rule) => Err(FuzzyError::ConsequentOutOfRange {
            rule,
            consequent: consequents[rule],
            singletons,
        }),
        None => Ok(()),
    }
}

/// Refuses a name that is not an identifier or is an FLL keyword.
fn check_name(what: &str, name: &str) -> Result<(), FuzzyError> {
    let mut chars = name.chars();
    let starts_well = chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_');
    let rest_well = chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if starts_well && rest_well && !FLL_KEYWORDS.contains(&name) {
        Ok(())
    } else {
        Err(FuzzyError::InvalidName {
            what: what.to_owned(),
            name: name.to_owned(),
        })
    }
}

/// Refuses the first name that repeats.
fn check_distinct<'a>(
    among: &str,
    names: impl IntoIterator<Item = &'a str>,
) -> Result<(), FuzzyError> {
    let mut seen = HashSet::new();
    for name in names {
        if !seen.insert(name) {
            return Err(FuzzyError::DuplicateName {
                among: among.to_owned(),
                name: name.to_owned(),
            });
        }
    }
    Ok(())
}
