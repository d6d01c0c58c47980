//! The crisp output of one inference: a small `Copy` point plus the total firing strength.

use crate::MAX_OUTPUT_DIMENSIONS;

/// The crisp output of an inference: the centre of area of the fired singletons.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrispOutput {
    values: [f64; MAX_OUTPUT_DIMENSIONS],
    dimensions: usize,
    firing_strength: f64,
}

impl CrispOutput {
    /// Creates an output from the first `dimensions` values (the rest are ignored).
    pub(crate) fn new(
        values: [f64; MAX_OUTPUT_DIMENSIONS],
        dimensions: usize,
        firing_strength: f64,
    ) -> Self {
        Self {
            values,
            dimensions,
            firing_strength,
        }
    }

    /// Returns the output point, one coordinate per output dimension.
    #[must_use]
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.dimensions]
    }

    /// Returns the sum of the firing strengths of the rules that fired (always positive).
    #[must_use]
    pub fn firing_strength(&self) -> f64 {
        self.firing_strength
    }
}
