//! Membership functions of the input fuzzy sets: triangles and trapezoids (shoulders are trapezoids).

use serde::{Deserialize, Serialize};

/// A piecewise-linear membership function.
///
/// The formulas are those of fuzzylite, so an exported controller computes the same degrees:
/// a triangle is 0 outside `[a, c]`, 1 at `b`, linear in between; a trapezoid is 0 outside `[a, d]`,
/// 1 on `[b, c]`, linear in between. A shoulder is a trapezoid with two equal breakpoints at the
/// edge of the variable's range, e.g. `Trapezoid { a: 0.0, b: 0.0, c: 300.0, d: 1000.0 }`.
///
/// # Examples
///
/// ```
/// use fuzzy::Membership;
///
/// let centre = Membership::Triangle { a: -45.0, b: 0.0, c: 45.0 };
/// assert_eq!(centre.degree(0.0), 1.0);
/// assert_eq!(centre.degree(22.5), 0.5);
/// assert_eq!(centre.degree(90.0), 0.0);
///
/// let near = Membership::Trapezoid { a: 0.0, b: 0.0, c: 300.0, d: 1000.0 };
/// assert_eq!(near.degree(0.0), 1.0);
/// assert_eq!(near.degree(650.0), 0.5);
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Membership {
    /// A triangle with feet at `a` and `c` and its peak at `b` (`a <= b <= c`).
    Triangle {
        /// The left foot.
        a: f64,
        /// The peak.
        b: f64,
        /// The right foot.
        c: f64,
    },
    /// A trapezoid with feet at `a` and `d` and its plateau on `[b, c]` (`a <= b <= c <= d`).
    Trapezoid {
        /// The left foot.
        a: f64,
        /// The start of the plateau.
        b: f64,
        /// The end of the plateau.
        c: f64,
        /// The right foot.
        d: f64,
    },
}

impl Membership {
    /// Returns the degree of membership of `x`, in `[0, 1]` (0 for a NaN `x`).
    #[must_use]
    pub fn degree(&self, x: f64) -> f64 {
        trapezoid_degree(self.trapezoid(), x)
    }

    /// Returns the breakpoints as given: three for a triangle, four for a trapezoid.
    pub(crate) fn breakpoints(&self) -> Vec<f64> {
        match *self {
            Self::Triangle { a, b, c } => vec![a, b, c],
            Self::Trapezoid { a, b, c, d } => vec![a, b, c, d],
        }
    }

    /// Returns the breakpoints as a trapezoid (a triangle is a trapezoid whose plateau is its peak).
    pub(crate) fn trapezoid(&self) -> [f64; 4] {
        match *self {
            Self::Triangle { a, b, c } => [a, b, b, c],
            Self::Trapezoid { a, b, c, d } => [a, b, c, d],
        }
    }

    /// Returns whether the breakpoints are finite and non-decreasing.
    pub(crate) fn is_valid(&self) -> bool {
        let points = self.breakpoints();
        points.iter().all(|p| p.is_finite()) && points.windows(2).all(|w| w[0] <= w[1])
    }

    /// Returns the FLL term text after the name, e.g. `Triangle -45 0 45`.
    pub(crate) fn fll(&self) -> String {
        let kind = match self {
            Self::Triangle { .. } => "Triangle",
            Self::Trapezoid { .. } => "Trapezoid",
        };
        let mut text = kind.to_owned();
        for p in self.breakpoints() {
            text.push(' ');
            text.push_str(&p.to_string());
        }
        text
    }
}

/// Evaluates a trapezoid `[a, b, c, d]` at `x`, with fuzzylite's case order (so degenerate edges agree).
#[inline]
fn trapezoid_degree([a, b, c, d]: [f64; 4], x: f64) -> f64 {
    if x < a || x > d {
        0.0
    } else if b <= x && x <= c {
        1.0
    } else if x < b {
        (x - a) / (b - a)
    } else if x > c {
        (d - x) / (d - c)
    } else {
        // Only a NaN `x` gets here.
        0.0
    }
}
