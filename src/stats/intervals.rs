//! Confidence intervals for a binomial proportion (e.g. the share of instances whose
//! ISO 2631 comfort value exceeds a limit): Wilson score, Clopper–Pearson exact, and the
//! rule of three for a count of zero (or of all).
//!
//! Which to use: Wilson is the default (coverage close to nominal, never outside
//! [0, 1], good at small n); Clopper–Pearson when a guaranteed (conservative) coverage is
//! wanted; the rule of three is the quick one-sided bound people quote for "none of n".

use serde::Serialize;
use statrs::distribution::{Beta, ContinuousCDF, Normal};

use super::error::{StatsError, StatsResult};

/// Confidence level used when the caller has no reason to choose another.
pub const DEFAULT_LEVEL: f64 = 0.95;

/// How an interval was computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IntervalMethod {
    /// Wilson (1927) score interval.
    Wilson,
    /// Clopper & Pearson (1934) exact interval from Beta quantiles.
    ClopperPearson,
    /// Hanley & Lippman-Hand (1983) rule of three, only at 0 or n successes.
    RuleOfThree,
}

/// A proportion with its confidence interval.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Proportion {
    /// Number of successes (e.g. instances over the limit).
    pub successes: u64,
    /// Number of trials (instances).
    pub trials: u64,
    /// Point estimate successes / trials.
    pub estimate: f64,
    /// Lower bound, in [0, 1].
    pub lower: f64,
    /// Upper bound, in [0, 1].
    pub upper: f64,
    /// Method that gave the bounds.
    pub method: IntervalMethod,
    /// Confidence level, e.g. 0.95.
    pub level: f64,
}

/// Interval by `method` at confidence `level` (in (0, 1); [`DEFAULT_LEVEL`] usually).
pub fn proportion(
    successes: u64,
    trials: u64,
    method: IntervalMethod,
    level: f64,
) -> StatsResult<Proportion> {
    match method {
        IntervalMethod::Wilson => wilson(successes, trials, level),
        IntervalMethod::ClopperPearson => clopper_pearson(successes, trials, level),
        IntervalMethod::RuleOfThree => rule_of_three(successes, trials, level),
    }
}

/// Wilson score interval: the set of p whose score test at `level` does not reject.
pub fn wilson(successes: u64, trials: u64, level: f64) -> StatsResult<Proportion> {
    check(successes, trials, level)?;
    let n = trials as f64;
    let p = successes as f64 / n;
    let z = z_two_sided(level);
    let z2n = z * z / n;
    let centre = (p + z2n / 2.0) / (1.0 + z2n);
    let half = z / (1.0 + z2n) * (p * (1.0 - p) / n + z2n / (4.0 * n)).sqrt();
    // At 0 or n successes the formula gives exactly 0 or 1 in exact arithmetic; the
    // clamp only removes rounding of order 1e-17.
    Ok(make(
        successes,
        trials,
        (centre - half).max(0.0),
        (centre + half).min(1.0),
        IntervalMethod::Wilson,
        level,
    ))
}

/// Clopper–Pearson exact interval: lower = Beta(k, n−k+1) quantile at α/2 (0 when k = 0),
/// upper = Beta(k+1, n−k) quantile at 1−α/2 (1 when k = n), with α = 1 − level.
/// Its coverage is at least `level` for every p, hence wider than Wilson.
pub fn clopper_pearson(successes: u64, trials: u64, level: f64) -> StatsResult<Proportion> {
    check(successes, trials, level)?;
    let (k, n) = (successes as f64, trials as f64);
    let alpha = 1.0 - level;
    let lower = if successes == 0 {
        0.0
    } else {
        beta_quantile(k, n - k + 1.0, alpha / 2.0)
    };
    let upper = if successes == trials {
        1.0
    } else {
        beta_quantile(k + 1.0, n - k, 1.0 - alpha / 2.0)
    };
    Ok(make(
        successes,
        trials,
        lower,
        upper,
        IntervalMethod::ClopperPearson,
        level,
    ))
}

/// Rule of three: with no success in n trials, p < 3/n at 95 %; with n successes,
/// p > 1 − 3/n. The bound is the one-sided −ln(1 − level)/n (from (1 − p)^n = 1 − level
/// and ln(1 − p) ≈ −p), which is 2.996/n at 0.95, the "3" being its rounding: this
/// returns exactly 3/n at [`DEFAULT_LEVEL`] so that it is the rule people quote.
/// Errors for 0 < successes < trials, where the rule does not apply.
pub fn rule_of_three(successes: u64, trials: u64, level: f64) -> StatsResult<Proportion> {
    check(successes, trials, level)?;
    let n = trials as f64;
    let bound = if level == DEFAULT_LEVEL {
        3.0 / n
    } else {
        -(1.0 - level).ln() / n
    }
    .min(1.0);
    let (lower, upper) = if successes == 0 {
        (0.0, bound)
    } else if successes == trials {
        (1.0 - bound, 1.0)
    } else {
        return Err(StatsError::RuleOfThree { successes, trials });
    };
    Ok(make(
        successes,
        trials,
        lower,
        upper,
        IntervalMethod::RuleOfThree,
        level,
    ))
}

fn check(successes: u64, trials: u64, level: f64) -> StatsResult<()> {
    if trials == 0 || successes > trials {
        return Err(StatsError::Counts { successes, trials });
    }
    check_level(level)
}

/// Errors unless 0 < level < 1.
pub(crate) fn check_level(level: f64) -> StatsResult<()> {
    if level > 0.0 && level < 1.0 {
        Ok(())
    } else {
        Err(StatsError::Level { level })
    }
}

/// z with P(|Z| < z) = level for a standard normal Z.
fn z_two_sided(level: f64) -> f64 {
    let std_normal = Normal::new(0.0, 1.0).expect("unit normal is valid");
    std_normal.inverse_cdf(0.5 + level / 2.0)
}

fn beta_quantile(a: f64, b: f64, p: f64) -> f64 {
    // a, b ≥ 1 here because 0 < k < n is guaranteed by the callers' special cases.
    Beta::new(a, b)
        .expect("shape parameters are positive")
        .inverse_cdf(p)
}

fn make(
    successes: u64,
    trials: u64,
    lower: f64,
    upper: f64,
    method: IntervalMethod,
    level: f64,
) -> Proportion {
    Proportion {
        successes,
        trials,
        estimate: successes as f64 / trials as f64,
        lower,
        upper,
        method,
        level,
    }
}
