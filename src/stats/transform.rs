//! Maps from a unit coordinate u ∈ [0, 1] (a design coordinate) to a parameter value.
//!
//! Each function validates its distribution parameters on every call (cheap next to a
//! model run) and errors with the offending value. u = 1 is accepted although designs
//! stay in [0, 1), because [`super::sampling::full_grid_ends`] and hand-written points
//! use it.

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, Normal};

use super::error::{StatsError, StatsResult};

/// Smallest u the normal transform uses: half the 2^-32 cell of a Sobol' coordinate,
/// so that u = 0 (the first unscrambled Sobol' point) maps to mean − 6.3·std instead of
/// −∞, and u = 1 to mean + 6.3·std.
pub const NORMAL_U_MIN: f64 = 1.0 / 8_589_934_592.0;

/// A parameter's distribution as a map from u. `Choice` returns the index of the choice
/// (as f64); use [`pick`] to get the item itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Transform {
    /// Uniform on [lo, hi), in the parameter's unit.
    Uniform { lo: f64, hi: f64 },
    /// ln x uniform on [ln lo, ln hi): equal weight per decade (stiffnesses, dampings).
    LogUniform { lo: f64, hi: f64 },
    /// Normal with `mean` and standard deviation `std` (> 0), in the parameter's unit.
    Normal { mean: f64, std: f64 },
    /// One of `count` equally likely choices, index ⌊u·count⌋.
    Choice { count: usize },
}

impl Transform {
    /// The value at unit coordinate `u`; errors on invalid parameters or u ∉ [0, 1].
    pub fn apply(&self, u: f64) -> StatsResult<f64> {
        match *self {
            Transform::Uniform { lo, hi } => uniform(u, lo, hi),
            Transform::LogUniform { lo, hi } => log_uniform(u, lo, hi),
            Transform::Normal { mean, std } => normal(u, mean, std),
            Transform::Choice { count } => pick_index(u, count).map(|i| i as f64),
        }
    }

    /// Checks the parameters (e.g. right after reading a configuration), so that errors
    /// surface before a sweep starts rather than at its first point.
    pub fn validate(&self) -> StatsResult<()> {
        self.apply(0.5).map(|_| ())
    }
}

/// lo + u·(hi − lo). Needs finite lo < hi.
pub fn uniform(u: f64, lo: f64, hi: f64) -> StatsResult<f64> {
    check_unit(u)?;
    check_range(lo, hi)?;
    Ok(lo + u * (hi - lo))
}

/// exp(ln lo + u·(ln hi − ln lo)). Needs finite 0 < lo < hi.
pub fn log_uniform(u: f64, lo: f64, hi: f64) -> StatsResult<f64> {
    check_unit(u)?;
    check_finite_bound(lo)?;
    check_finite_bound(hi)?;
    if lo <= 0.0 {
        return Err(StatsError::LogNonPositive { lo });
    }
    check_range(lo, hi)?;
    let (a, b) = (lo.ln(), hi.ln());
    // The clamp keeps rounding of exp(ln x) from stepping outside the stated range.
    Ok((a + u * (b - a)).exp().clamp(lo, hi))
}

/// mean + std·Φ⁻¹(u) with u clamped to [`NORMAL_U_MIN`], 1 − [`NORMAL_U_MIN`]
/// (statrs inverse CDF). Needs a finite mean and finite std > 0.
pub fn normal(u: f64, mean: f64, std: f64) -> StatsResult<f64> {
    check_unit(u)?;
    let dist = if mean.is_finite() && std.is_finite() && std > 0.0 {
        Normal::new(mean, std).map_err(|_| StatsError::NormalParams { mean, std })?
    } else {
        return Err(StatsError::NormalParams { mean, std });
    };
    Ok(dist.inverse_cdf(u.clamp(NORMAL_U_MIN, 1.0 - NORMAL_U_MIN)))
}

/// ⌊u·len⌋, with u = 1 giving the last index. Needs len > 0.
pub fn pick_index(u: f64, len: usize) -> StatsResult<usize> {
    check_unit(u)?;
    if len == 0 {
        return Err(StatsError::EmptyList);
    }
    Ok(((u * len as f64) as usize).min(len - 1))
}

/// The item at [`pick_index`] of `items`.
pub fn pick<T>(u: f64, items: &[T]) -> StatsResult<&T> {
    pick_index(u, items.len()).map(|i| &items[i])
}

fn check_unit(u: f64) -> StatsResult<()> {
    if (0.0..=1.0).contains(&u) {
        Ok(())
    } else {
        Err(StatsError::Unit { u })
    }
}

fn check_finite_bound(value: f64) -> StatsResult<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(StatsError::BoundNotFinite { value })
    }
}

fn check_range(lo: f64, hi: f64) -> StatsResult<()> {
    check_finite_bound(lo)?;
    check_finite_bound(hi)?;
    if lo == hi {
        Err(StatsError::EmptyRange { lo })
    } else if lo > hi {
        Err(StatsError::ReversedRange { lo, hi })
    } else {
        Ok(())
    }
}
