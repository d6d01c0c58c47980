//! Output singletons: named points in the output space that rule consequents choose among.

use serde::{Deserialize, Serialize};

/// A named point in the output space, e.g. the walking command `left_forward` at `(0.8, 0.5)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Singleton {
    /// The singleton's name, unique among the controller's singletons.
    pub name: String,
    /// The point, one coordinate per output dimension.
    pub point: Vec<f64>,
}

impl Singleton {
    /// Creates a singleton.
    ///
    /// # Examples
    ///
    /// ```
    /// use fuzzy::Singleton;
    ///
    /// let left_turn = Singleton::new("left_turn", [0.0, 1.0]);
    /// assert_eq!(left_turn.point, vec![0.0, 1.0]);
    /// ```
    #[must_use]
    pub fn new(name: impl Into<String>, point: impl Into<Vec<f64>>) -> Self {
        Self {
            name: name.into(),
            point: point.into(),
        }
    }
}
