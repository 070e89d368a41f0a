//! Descriptive statistics of a sample: mean, sample standard deviation, type-7 quantiles.
//!
//! Nothing is skipped silently: a NaN or infinity in the input is an error naming its
//! index (a diverged instance must be reported by the caller, not averaged away), and so
//! is an empty input.

use serde::Serialize;

use super::error::{StatsError, StatsResult};

/// Five-number-and-moments summary of a finite sample, in the sample's own unit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (divisor n − 1); `None` for a single value, where it is
    /// undefined (reporting 0 would claim a certainty that one sample cannot give).
    pub std: Option<f64>,
    /// Smallest value.
    pub min: f64,
    /// 5 % quantile (type 7, see [`quantile_sorted`]).
    pub p05: f64,
    /// Median (type 7).
    pub p50: f64,
    /// 95 % quantile (type 7).
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

/// Errors on an empty slice or a non-finite value, naming `what` in the message.
pub fn check_finite(what: &'static str, xs: &[f64]) -> StatsResult<()> {
    if xs.is_empty() {
        return Err(StatsError::Empty { what });
    }
    match xs.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(StatsError::NonFinite {
            what,
            index,
            value: xs[index],
        }),
        None => Ok(()),
    }
}

/// Arithmetic mean of finite values.
pub fn mean(xs: &[f64]) -> StatsResult<f64> {
    check_finite("mean", xs)?;
    Ok(mean_unchecked(xs))
}

/// Sample variance (divisor n − 1) of finite values; needs at least two.
pub fn variance(xs: &[f64]) -> StatsResult<f64> {
    check_finite("variance", xs)?;
    if xs.len() < 2 {
        return Err(StatsError::TooFew {
            what: "variance",
            needed: 2,
            found: xs.len(),
        });
    }
    Ok(sum_sq_dev(xs, mean_unchecked(xs)) / (xs.len() - 1) as f64)
}

/// Sample standard deviation (divisor n − 1) of finite values; needs at least two.
pub fn std_dev(xs: &[f64]) -> StatsResult<f64> {
    variance(xs).map(f64::sqrt)
}

/// The `p` quantile (p in [0, 1]) of finite values, by linear interpolation between
/// order statistics: Hyndman & Fan (1996) type 7, the default of R and numpy.
/// Sorts a copy; use [`quantile_sorted`] to take several quantiles of one sample.
pub fn quantile(xs: &[f64], p: f64) -> StatsResult<f64> {
    check_finite("quantile", xs)?;
    let mut s = xs.to_vec();
    s.sort_by(f64::total_cmp);
    quantile_sorted(&s, p)
}

/// Type-7 quantile of an ascending, finite, non-empty slice: with h = (n − 1)·p,
/// Q = x[⌊h⌋] + (h − ⌊h⌋)·(x[⌊h⌋+1] − x[⌊h⌋]) (0-based), so Q(0) = min and Q(1) = max.
/// The order is the caller's promise (checked only in debug builds).
pub fn quantile_sorted(sorted: &[f64], p: f64) -> StatsResult<f64> {
    if sorted.is_empty() {
        return Err(StatsError::Empty { what: "quantile" });
    }
    if !(0.0..=1.0).contains(&p) {
        return Err(StatsError::Probability { p });
    }
    debug_assert!(sorted.windows(2).all(|w| w[0] <= w[1]), "not sorted");
    let h = (sorted.len() - 1) as f64 * p;
    let lo = h.floor() as usize;
    let hi = (lo + 1).min(sorted.len() - 1);
    Ok(sorted[lo] + (h - lo as f64) * (sorted[hi] - sorted[lo]))
}

/// The [`Summary`] of finite values (at least one).
pub fn summarize(xs: &[f64]) -> StatsResult<Summary> {
    check_finite("summary", xs)?;
    let mut s = xs.to_vec();
    s.sort_by(f64::total_cmp);
    let m = mean_unchecked(xs);
    let std = (xs.len() > 1).then(|| (sum_sq_dev(xs, m) / (xs.len() - 1) as f64).sqrt());
    Ok(Summary {
        n: xs.len(),
        mean: m,
        std,
        min: s[0],
        p05: quantile_sorted(&s, 0.05)?,
        p50: quantile_sorted(&s, 0.50)?,
        p95: quantile_sorted(&s, 0.95)?,
        max: s[s.len() - 1],
    })
}

pub(crate) fn mean_unchecked(xs: &[f64]) -> f64 {
    let m0 = xs.iter().sum::<f64>() / xs.len() as f64;
    // One correction pass removes most of the rounding of the naive sum when the
    // values sit far from zero (e.g. accelerations around a large offset).
    m0 + xs.iter().map(|x| x - m0).sum::<f64>() / xs.len() as f64
}

/// Σ (x − m)², with the compensation term of the two-pass algorithm (Chan, Golub &
/// LeVeque 1983) so that a slightly-off `m` does not inflate the result.
pub(crate) fn sum_sq_dev(xs: &[f64], m: f64) -> f64 {
    let (s, c) = xs.iter().fold((0.0, 0.0), |(s, c), x| {
        let d = x - m;
        (s + d * d, c + d)
    });
    s - c * c / xs.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type7_matches_numpy_on_a_small_sample() {
        // numpy.quantile([1, 2, 3, 4], 0.1) = 1 + 0.3·(2 − 1) = 1.3 (h = 3·0.1 = 0.3).
        assert!((quantile(&[4.0, 1.0, 3.0, 2.0], 0.1).unwrap() - 1.3).abs() < 1e-12);
        assert_eq!(quantile(&[4.0, 1.0, 3.0, 2.0], 0.5).unwrap(), 2.5);
        assert_eq!(quantile(&[5.0], 0.7).unwrap(), 5.0);
    }

    #[test]
    fn refuses_nan_and_empty() {
        assert!(matches!(mean(&[]), Err(StatsError::Empty { .. })));
        assert!(matches!(
            summarize(&[1.0, f64::NAN]),
            Err(StatsError::NonFinite { index: 1, .. })
        ));
        assert!(quantile(&[1.0], 1.5).is_err());
    }
}
