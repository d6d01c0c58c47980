//! The t-norms that combine a rule's antecedent memberships into its firing strength.

use serde::{Deserialize, Serialize};

/// How a rule's antecedent memberships combine into its firing strength.
///
/// # Examples
///
/// ```
/// use fuzzy::TNorm;
///
/// assert_eq!(TNorm::Minimum.apply(0.5, 0.25), 0.25);
/// assert_eq!(TNorm::Product.apply(0.5, 0.25), 0.125);
/// assert_eq!(TNorm::default(), TNorm::Minimum);
/// ```
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TNorm {
    /// The minimum of the memberships (fuzzylite's `Minimum`).
    #[default]
    Minimum,
    /// The product of the memberships (fuzzylite's `AlgebraicProduct`).
    Product,
}

impl TNorm {
    /// Combines two memberships.
    #[must_use]
    #[inline]
    pub fn apply(self, x: f64, y: f64) -> f64 {
        match self {
            Self::Minimum => x.min(y),
            Self::Product => x * y,
        }
    }

    /// Returns the fuzzylite name of this t-norm, as used in a rule block's `conjunction`.
    pub(crate) fn fll_name(self) -> &'static str {
        match self {
            Self::Minimum => "Minimum",
            Self::Product => "AlgebraicProduct",
        }
    }
}
