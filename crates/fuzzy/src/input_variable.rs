//! Input variables of a controller: a named range partitioned by named fuzzy sets.

use serde::{Deserialize, Serialize};

use crate::Membership;

/// A named fuzzy set of an input variable, e.g. `near` of `ball_distance`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FuzzySet {
    /// The set's name, unique within its variable.
    pub name: String,
    /// The set's membership function.
    pub membership: Membership,
}

impl FuzzySet {
    /// Creates a fuzzy set.
    ///
    /// # Examples
    ///
    /// ```
    /// use fuzzy::{FuzzySet, Membership};
    ///
    /// let far = FuzzySet::new("far", Membership::Trapezoid { a: 1000.0, b: 2000.0, c: 3000.0, d: 3000.0 });
    /// assert_eq!(far.name, "far");
    /// ```
    #[must_use]
    pub fn new(name: impl Into<String>, membership: Membership) -> Self {
        Self {
            name: name.into(),
            membership,
        }
    }
}

/// An input variable: a name, a range `[min, max]` and the fuzzy sets over it.
///
/// An input outside the range is clamped to the range before its memberships are evaluated, so
/// it saturates to the edge sets.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InputVariable {
    /// The variable's name, e.g. `ball_distance`.
    pub name: String,
    /// The lower end of the range.
    pub min: f64,
    /// The upper end of the range.
    pub max: f64,
    /// The fuzzy sets, in the order that numbers them in the rule grid.
    pub sets: Vec<FuzzySet>,
}

impl InputVariable {
    /// Creates an input variable.
    ///
    /// # Examples
    ///
    /// ```
    /// use fuzzy::{FuzzySet, InputVariable, Membership};
    ///
    /// let angle = InputVariable::new(
    ///     "ball_angle",
    ///     -180.0,
    ///     180.0,
    ///     vec![FuzzySet::new("centre", Membership::Triangle { a: -45.0, b: 0.0, c: 45.0 })],
    /// );
    /// assert_eq!(angle.sets.len(), 1);
    /// ```
    #[must_use]
    pub fn new(name: impl Into<String>, min: f64, max: f64, sets: Vec<FuzzySet>) -> Self {
        Self {
            name: name.into(),
            min,
            max,
            sets,
        }
    }
}
