//! Risk measures of one metric across roads (mean, quantile, CVaR) and their confidence
//! intervals, for the objective and the risk constraints.
//!
//! Intervals: the mean's is Student's t; the quantile's is distribution-free, from the
//! order statistics whose ranks the binomial distribution B(n, q) brackets; CVaR's is a
//! percentile bootstrap (draws from `rng::Stream::OptimizeBootstrap`).

use statrs::distribution::{Binomial, ContinuousCDF, DiscreteCDF, StudentsT};

use crate::config::optimize::{Measure, RiskSpec};
use crate::error::{Error, Result};
use crate::road::rng::{uniform_f64_hi, Stream};
use crate::stats;

/// Bootstrap resamples of a CVaR interval. 400: the 2.5 % and 97.5 % percentiles settle to
/// a few per cent of the interval's width, at microseconds per resample for 320 roads.
pub const CVAR_RESAMPLES: usize = 400;

fn sorted(xs: &[f64]) -> Result<Vec<f64>> {
    if xs.is_empty() {
        return Err(Error::Other("a risk measure of no road".into()));
    }
    if let Some(x) = xs.iter().find(|x| !x.is_finite()) {
        return Err(Error::Other(format!(
            "a risk measure of a non-finite value {x}"
        )));
    }
    let mut s = xs.to_vec();
    s.sort_by(f64::total_cmp);
    Ok(s)
}

fn cvar_sorted(s: &[f64], q: f64) -> f64 {
    // The worst ⌈(1 − q) n⌉ values (at least one).
    // (1 − q)·n rounded up, forgiving the binary representation of q (1 − 0.95 ≠ 0.05).
    let k = (((1.0 - q) * s.len() as f64 - 1e-9).ceil() as usize).clamp(1, s.len());
    s[s.len() - k..].iter().sum::<f64>() / k as f64
}

/// The risk measure `spec` (its metric already taken) of values `xs`.
pub fn measure(spec: &RiskSpec, xs: &[f64]) -> Result<f64> {
    let s = sorted(xs)?;
    Ok(match spec.measure {
        Measure::Mean => s.iter().sum::<f64>() / s.len() as f64,
        Measure::Quantile => {
            stats::quantile_sorted(&s, spec.q()).map_err(|e| Error::Other(e.to_string()))?
        }
        Measure::Cvar => cvar_sorted(&s, spec.q()),
    })
}

/// A value with its two-sided interval at `level` (bounds may be ±∞ where the sample is too
/// small to bound it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Estimate {
    /// Point estimate.
    pub value: f64,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
}

/// The measure with its interval at `level`; `seed` keys the CVaR bootstrap.
pub fn estimate(spec: &RiskSpec, xs: &[f64], level: f64, seed: u32) -> Result<Estimate> {
    let s = sorted(xs)?;
    let n = s.len();
    let value = measure(spec, &s)?;
    let alpha = 1.0 - level;
    let (lower, upper) = match spec.measure {
        Measure::Mean => {
            if n < 2 {
                (f64::NEG_INFINITY, f64::INFINITY)
            } else {
                let sd = stats::std_dev(&s).map_err(|e| Error::Other(e.to_string()))?;
                let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
                    .map_err(|e| Error::Other(e.to_string()))?
                    .inverse_cdf(1.0 - alpha / 2.0);
                let h = t * sd / (n as f64).sqrt();
                (value - h, value + h)
            }
        }
        Measure::Quantile => {
            let b = Binomial::new(spec.q(), n as u64).map_err(|e| Error::Other(e.to_string()))?;
            // P(x_(j) ≤ ξ_q) = P(B ≥ j): the lower rank is the largest j with
            // P(B ≤ j − 1) ≤ α/2, the upper the smallest j with P(B ≤ j − 1) ≥ 1 − α/2.
            let lo_rank = (1..=n)
                .take_while(|&j| b.cdf(j as u64 - 1) <= alpha / 2.0)
                .last();
            let hi_rank = (1..=n).find(|&j| b.cdf(j as u64 - 1) >= 1.0 - alpha / 2.0);
            (
                lo_rank.map_or(f64::NEG_INFINITY, |j| s[j - 1]),
                hi_rank.map_or(f64::INFINITY, |j| s[j - 1]),
            )
        }
        Measure::Cvar => {
            let mut boot = Vec::with_capacity(CVAR_RESAMPLES);
            let mut r = vec![0.0; n];
            for b in 0..CVAR_RESAMPLES {
                for (i, ri) in r.iter_mut().enumerate() {
                    let u =
                        uniform_f64_hi(seed, Stream::OptimizeBootstrap as u32, (b * n + i) as u64);
                    *ri = s[((u * n as f64) as usize).min(n - 1)];
                }
                r.sort_by(f64::total_cmp);
                boot.push(cvar_sorted(&r, spec.q()));
            }
            boot.sort_by(f64::total_cmp);
            let at = |p: f64| stats::quantile_sorted(&boot, p).unwrap_or(f64::NAN);
            (at(alpha / 2.0), at(1.0 - alpha / 2.0))
        }
    };
    Ok(Estimate {
        value,
        lower,
        upper,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(measure: Measure, q: f64) -> RiskSpec {
        RiskSpec {
            metric: "m".into(),
            measure,
            q: Some(q),
        }
    }

    #[test]
    fn measures_of_one_to_hundred() {
        let xs: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(measure(&spec(Measure::Mean, 0.5), &xs).unwrap(), 50.5);
        assert!((measure(&spec(Measure::Quantile, 0.95), &xs).unwrap() - 95.05).abs() < 1e-9);
        // The worst 5: 96..100.
        assert_eq!(measure(&spec(Measure::Cvar, 0.95), &xs).unwrap(), 98.0);
    }

    #[test]
    fn intervals_bracket_the_estimate() {
        let xs: Vec<f64> = (0..320).map(|i| ((i * 37) % 320) as f64).collect();
        for m in [Measure::Mean, Measure::Quantile, Measure::Cvar] {
            let e = estimate(&spec(m, 0.9), &xs, 0.95, 3).unwrap();
            assert!(e.lower <= e.value && e.value <= e.upper, "{m:?} {e:?}");
            assert!(e.upper.is_finite() && e.lower.is_finite(), "{m:?} {e:?}");
        }
        assert!(measure(&spec(Measure::Mean, 0.5), &[1.0, f64::NAN]).is_err());
    }
}
