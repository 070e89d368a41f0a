//! First-order and total Sobol' indices from the outputs of a Saltelli design, with
//! percentile bootstrap confidence intervals.
//!
//! With y_A = f(A), y_B = f(B), y_i = f(AB_i) over the n rows and V the variance of
//! the 2n values of y_A and y_B (divisor 2n):
//! - first order, Saltelli et al. (2010, Table 2): S_i = mean(y_B·(y_i − y_A)) / V;
//! - total, Jansen (1999), also in Saltelli et al. (2010, Table 2): ST_i = mean((y_A − y_i)²) / 2 / V.
//!
//! The outputs are centred on the mean of y_A and y_B first. This leaves both
//! estimators consistent (mean(y_i − y_A) → 0) but removes the term mean·mean(y_i − y_A)
//! from S_i, whose noise grows with the square of the output's mean, not its variance.

use rayon::prelude::*;
use serde::Serialize;

use crate::road::rng::{uniform_f64_hi, Stream};

use super::error::{StatsError, StatsResult};
use super::intervals::{check_level, DEFAULT_LEVEL};
use super::saltelli::SaltelliOutputs;
use super::summary::{check_finite, quantile_sorted};

/// Bootstrap resamples used unless the caller asks otherwise: enough that the 2.5 %
/// and 97.5 % percentiles move by less than their own sampling noise.
pub const DEFAULT_RESAMPLES: usize = 1000;

/// Fewest resamples accepted: below 100 the tail percentiles rest on a handful of values.
pub const MIN_RESAMPLES: usize = 100;

/// How to estimate the indices' confidence intervals.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SobolOptions {
    /// Number of bootstrap resamples of the n rows (≥ [`MIN_RESAMPLES`]).
    pub resamples: usize,
    /// Confidence level of the percentile intervals, in (0, 1).
    pub level: f64,
    /// Seed of the bootstrap draws (stream [`Stream::Bootstrap`]).
    pub seed: u32,
}

impl Default for SobolOptions {
    /// 1000 resamples, 95 % intervals, seed 0.
    fn default() -> Self {
        SobolOptions {
            resamples: DEFAULT_RESAMPLES,
            level: DEFAULT_LEVEL,
            seed: 0,
        }
    }
}

/// Sobol' indices with their confidence intervals, one entry per input.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SobolIndices {
    /// Input names, if given with [`SobolIndices::with_names`].
    pub names: Option<Vec<String>>,
    /// First-order indices S_i (share of the variance due to input i alone).
    pub first: Vec<f64>,
    /// Total indices ST_i (share due to input i including all its interactions).
    pub total: Vec<f64>,
    /// Percentile bootstrap interval [lower, upper] of each S_i.
    pub first_ci: Vec<[f64; 2]>,
    /// Percentile bootstrap interval [lower, upper] of each ST_i.
    pub total_ci: Vec<[f64; 2]>,
    /// Base sample size (rows of A).
    pub n: usize,
    /// Output variance V, in the output's unit squared.
    pub variance: f64,
    /// Confidence level of the intervals.
    pub level: f64,
    /// Number of bootstrap resamples behind the intervals.
    pub resamples: usize,
}

impl SobolIndices {
    /// Attaches input names; errors unless there is one per input.
    pub fn with_names(mut self, names: Vec<String>) -> StatsResult<Self> {
        if names.len() != self.first.len() {
            return Err(StatsError::LengthMismatch {
                what: "sobol index names",
                expected: self.first.len(),
                found: names.len(),
            });
        }
        self.names = Some(names);
        Ok(self)
    }
}

/// Indices and bootstrap intervals from the outputs of a Saltelli design. Outputs must
/// be finite (a diverged run is an error to report, not a value to drop) and not all
/// equal. Bootstrap resample r draws its row k as ⌊n·uniform_f64_hi(seed, Bootstrap,
/// r·n + k)⌋, the same rows for every index, so the intervals are reproducible.
pub fn sobol_indices(out: &SaltelliOutputs, opts: &SobolOptions) -> StatsResult<SobolIndices> {
    let n = out.fa.len();
    check_outputs(out)?;
    check_level(opts.level)?;
    if opts.resamples < MIN_RESAMPLES {
        return Err(StatsError::Resamples {
            needed: MIN_RESAMPLES,
            found: opts.resamples,
        });
    }
    let all: Vec<usize> = (0..n).collect();
    let full = estimate(out, &all).ok_or_else(|| StatsError::ZeroVariance {
        what: "sobol indices: outputs f(A), f(B)".into(),
    })?;

    // Every resample is estimated and the failures are named afterwards, lowest index
    // first: a short-circuiting parallel collect would name whichever failure a thread
    // met first, so the same run could report a different resample each time.
    let estimates: Vec<Option<Estimate>> = (0..opts.resamples)
        .into_par_iter()
        .map(|r| {
            let rows: Vec<usize> = (0..n)
                .map(|k| {
                    let c = (r * n + k) as u64;
                    let u = uniform_f64_hi(opts.seed, Stream::Bootstrap as u32, c);
                    ((u * n as f64) as usize).min(n - 1)
                })
                .collect();
            estimate(out, &rows)
        })
        .collect();
    let failed: Vec<usize> = (0..estimates.len())
        .filter(|&r| estimates[r].is_none())
        .collect();
    if let Some(&first) = failed.first() {
        return Err(StatsError::ZeroVariance {
            what: format!(
                "sobol indices: bootstrap resample {first} (of {} resamples, {} without variance)",
                opts.resamples,
                failed.len()
            ),
        });
    }
    let boot: Vec<Estimate> = estimates.into_iter().flatten().collect();

    let d = out.fab.len();
    let ci = |pick: fn(&Estimate, usize) -> f64, i: usize| -> StatsResult<[f64; 2]> {
        let mut v: Vec<f64> = boot.iter().map(|e| pick(e, i)).collect();
        v.sort_by(f64::total_cmp);
        let tail = (1.0 - opts.level) / 2.0;
        Ok([quantile_sorted(&v, tail)?, quantile_sorted(&v, 1.0 - tail)?])
    };
    Ok(SobolIndices {
        names: None,
        first_ci: (0..d)
            .map(|i| ci(|e, i| e.first[i], i))
            .collect::<StatsResult<_>>()?,
        total_ci: (0..d)
            .map(|i| ci(|e, i| e.total[i], i))
            .collect::<StatsResult<_>>()?,
        first: full.first,
        total: full.total,
        n,
        variance: full.variance,
        level: opts.level,
        resamples: opts.resamples,
    })
}

struct Estimate {
    first: Vec<f64>,
    total: Vec<f64>,
    variance: f64,
}

/// The estimators over the given rows (repeats allowed); `None` if V = 0.
fn estimate(out: &SaltelliOutputs, rows: &[usize]) -> Option<Estimate> {
    let m = rows.len() as f64;
    let mean = rows.iter().map(|&k| out.fa[k] + out.fb[k]).sum::<f64>() / (2.0 * m);
    let variance = rows
        .iter()
        .map(|&k| (out.fa[k] - mean).powi(2) + (out.fb[k] - mean).powi(2))
        .sum::<f64>()
        / (2.0 * m);
    if variance <= 0.0 {
        return None;
    }
    let (first, total) = out
        .fab
        .iter()
        .map(|fi| {
            let (s, t) = rows.iter().fold((0.0, 0.0), |(s, t), &k| {
                let diff = fi[k] - out.fa[k];
                (s + (out.fb[k] - mean) * diff, t + diff * diff)
            });
            (s / m / variance, t / (2.0 * m) / variance)
        })
        .unzip();
    Some(Estimate {
        first,
        total,
        variance,
    })
}

fn check_outputs(out: &SaltelliOutputs) -> StatsResult<()> {
    let n = out.fa.len();
    if n < 2 {
        return Err(StatsError::TooFew {
            what: "sobol indices",
            needed: 2,
            found: n,
        });
    }
    if out.fab.is_empty() {
        return Err(StatsError::Empty {
            what: "sobol indices: f(AB_i)",
        });
    }
    check_finite("sobol indices: f(A)", &out.fa)?;
    check_len("sobol indices: f(B)", n, &out.fb)?;
    check_finite("sobol indices: f(B)", &out.fb)?;
    for fi in &out.fab {
        check_len("sobol indices: f(AB_i)", n, fi)?;
        check_finite("sobol indices: f(AB_i)", fi)?;
    }
    Ok(())
}

fn check_len(what: &'static str, expected: usize, xs: &[f64]) -> StatsResult<()> {
    if xs.len() == expected {
        Ok(())
    } else {
        Err(StatsError::LengthMismatch {
            what,
            expected,
            found: xs.len(),
        })
    }
}
