//! The Mann–Whitney U test (Wilcoxon rank-sum) with the normal approximation: how the experiment tells whether
//! one method's per-seed results are better than another's without assuming they are normally distributed.

use serde::{Deserialize, Serialize};

/// The outcome of a two-sided Mann–Whitney U test of sample `x` against sample `y`.
///
/// Ties get their mid-rank; the variance carries the tie correction; the p-value is the two-sided tail of the
/// standard normal at the continuity-corrected z (normal approximation, adequate from about 8 per sample; with
/// fewer it is only indicative).
///
/// # Examples
///
/// ```
/// use experiment::MannWhitney;
///
/// let test = MannWhitney::test(&[1.0, 2.0, 3.0], &[4.0, 5.0, 6.0]).unwrap();
/// assert_eq!((test.u_x, test.u_y), (0.0, 9.0));
/// assert!((test.p_two_sided - 0.0809).abs() < 1e-3);
/// assert_eq!(test.a12, 0.0); // x never beats y
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MannWhitney {
    /// U of `x`: the number of pairs (x_i, y_j) with x_i > y_j, ties counting one half.
    pub u_x: f64,
    /// U of `y`, `n_x n_y − u_x`.
    pub u_y: f64,
    /// The continuity-corrected standard score of `u_x` (positive when `x` tends to be larger; 0 when every value
    /// is tied).
    pub z: f64,
    /// The two-sided p-value from the normal approximation.
    pub p_two_sided: f64,
    /// Vargha and Delaney's A12 = u_x / (n_x n_y): the probability that a value of `x` beats one of `y` (0.5: no
    /// difference).
    pub a12: f64,
}

impl MannWhitney {
    /// Tests `x` against `y`; `None` when either sample is empty or holds a NaN.
    #[must_use]
    pub fn test(x: &[f64], y: &[f64]) -> Option<MannWhitney> {
        if x.is_empty() || y.is_empty() || x.iter().chain(y).any(|v| v.is_nan()) {
            return None;
        }
        let (nx, ny) = (x.len() as f64, y.len() as f64);
        let n = nx + ny;
        let mut pooled: Vec<(f64, bool)> = x
            .iter()
            .map(|&v| (v, true))
            .chain(y.iter().map(|&v| (v, false)))
            .collect();
        pooled.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut rank_sum_x = 0.0;
        let mut tie_term = 0.0;
        let mut start = 0;
        while start < pooled.len() {
            let mut end = start + 1;
            while end < pooled.len() && pooled[end].0 == pooled[start].0 {
                end += 1;
            }
            // Ranks start+1 ..= end share their mean.
            let mid_rank = (start + 1 + end) as f64 / 2.0;
            let in_x = pooled[start..end]
                .iter()
                .filter(|(_, from_x)| *from_x)
                .count();
            rank_sum_x += mid_rank * in_x as f64;
            let t = (end - start) as f64;
            tie_term += t * t * t - t;
            start = end;
        }
        let u_x = rank_sum_x - nx * (nx + 1.0) / 2.0;
        let u_y = nx * ny - u_x;
        let mean = nx * ny / 2.0;
        let variance = nx * ny / 12.0 * ((n + 1.0) - tie_term / (n * (n - 1.0)));
        let z = if variance > 0.0 {
            let diff = u_x - mean;
            let corrected = diff.signum() * (diff.abs() - 0.5).max(0.0);
            // Adding 0 turns a −0 (a difference within the continuity correction) into 0.
            corrected / variance.sqrt() + 0.0
        } else {
            0.0
        };
        Some(MannWhitney {
            u_x,
            u_y,
            z,
            p_two_sided: (2.0 * standard_normal_cdf(-z.abs())).min(1.0),
            a12: u_x / (nx * ny),
        })
    }
}

/// Φ(z), the standard normal distribution function, from the complementary error function.
pub(crate) fn standard_normal_cdf(z: f64) -> f64 {
    0.5 * erfc(-z / std::f64::consts::SQRT_2)
}

/// The complementary error function, with a fractional error below 1.2e-7 everywhere (the Chebyshev fit of
/// Numerical Recipes, 2nd ed., §6.2, `erfcc`).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let value = t * poly.exp();
    if x >= 0.0 { value } else { 2.0 - value }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: f64, b: f64, tolerance: f64) -> bool {
        (a - b).abs() <= tolerance
    }

    #[test]
    fn the_normal_distribution_function_matches_tables() {
        for (z, phi) in [
            (0.0, 0.5),
            (1.0, 0.841_344_7),
            (-1.959_964, 0.025),
            (2.575_829, 0.995),
            (-3.0, 0.001_349_9),
        ] {
            assert!(close(standard_normal_cdf(z), phi, 1e-6), "Φ({z})");
        }
    }

    /// Worked by hand: x = {1, 2, 3}, y = {4, 5, 6}. R_x = 6, U_x = 6 − 6 = 0, mean 4.5, σ² = 9·7/12 = 5.25,
    /// z = (0 − 4.5 + 0.5)/√5.25 = −1.74574, p = 2Φ(−1.74574) = 0.080856.
    #[test]
    fn separated_samples_by_hand() {
        let test = MannWhitney::test(&[3.0, 1.0, 2.0], &[6.0, 4.0, 5.0]).unwrap();
        assert_eq!((test.u_x, test.u_y, test.a12), (0.0, 9.0, 0.0));
        assert!(close(test.z, -1.745_743, 1e-5), "{}", test.z);
        assert!(
            close(test.p_two_sided, 0.080_856, 1e-6),
            "{}",
            test.p_two_sided
        );
        let reverse = MannWhitney::test(&[6.0, 4.0, 5.0], &[3.0, 1.0, 2.0]).unwrap();
        assert_eq!((reverse.u_x, reverse.a12), (9.0, 1.0));
        assert!(close(reverse.z, 1.745_743, 1e-5));
        assert!(close(reverse.p_two_sided, test.p_two_sided, 1e-12));
    }

    /// Worked by hand with ties: x = {1, 2, 2}, y = {2, 3, 4}. The three 2s share rank 3, so R_x = 1 + 3 + 3 = 7,
    /// U_x = 7 − 6 = 1; the tie term is 3³ − 3 = 24, σ² = 9/12 · (7 − 24/30) = 4.65,
    /// z = (1 − 4.5 + 0.5)/√4.65 = −1.391217, p = 2Φ(−1.391217) = 0.164160.
    #[test]
    fn tied_samples_by_hand() {
        let test = MannWhitney::test(&[1.0, 2.0, 2.0], &[2.0, 3.0, 4.0]).unwrap();
        assert_eq!((test.u_x, test.u_y), (1.0, 8.0));
        assert!(close(test.z, -1.391_217, 1e-5), "{}", test.z);
        assert!(
            close(test.p_two_sided, 0.164_160, 1e-5),
            "{}",
            test.p_two_sided
        );
    }

    #[test]
    fn identical_samples_show_no_difference_and_bad_samples_none() {
        let test = MannWhitney::test(&[0.5; 4], &[0.5; 6]).unwrap();
        assert_eq!((test.z, test.p_two_sided, test.a12), (0.0, 1.0, 0.5));
        let within = MannWhitney::test(&[2.0, 3.0], &[1.0, 3.0, 5.0]).unwrap();
        assert_eq!(within.u_x, 2.5);
        assert!(
            within.z.is_sign_positive() && within.z == 0.0,
            "{}",
            within.z
        );
        assert!(MannWhitney::test(&[], &[1.0]).is_none());
        assert!(MannWhitney::test(&[f64::NAN], &[1.0]).is_none());
    }
}
