//! Sampling-based sensitivity measures of several inputs against one output: Spearman
//! rank correlation (monotone, not necessarily linear, dependence) and standardised
//! regression coefficients (SRC, linear dependence, with R² saying how linear).
//!
//! Inputs come as rows like a design: `inputs[i][j]` is input j of sample i, and
//! `y[i]` the output of sample i. All values must be finite.

use nalgebra::{DMatrix, DVector};
use serde::Serialize;

use super::error::{StatsError, StatsResult};
use super::summary::{check_finite, mean_unchecked, sum_sq_dev};

/// Standardised regression coefficients of a least-squares fit of the standardised
/// output on the standardised inputs (each centred and divided by its sample std).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Src {
    /// SRC_j: change of y, in std(y), per std(x_j) of input j, the others held fixed.
    /// For independent inputs and a linear model SRC_j² is the share of variance of j.
    pub coefficients: Vec<f64>,
    /// Coefficient of determination of the fit; the SRCs describe the model only in
    /// so far as this is near 1 (commonly ≥ 0.7).
    pub r_squared: f64,
    /// Number of samples.
    pub n: usize,
}

/// Ranks 1..n of the values, ties getting the average of the ranks they span.
pub fn ranks(xs: &[f64]) -> StatsResult<Vec<f64>> {
    check_finite("ranks", xs)?;
    let mut order: Vec<usize> = (0..xs.len()).collect();
    order.sort_by(|&a, &b| xs[a].total_cmp(&xs[b]));
    let mut r = vec![0.0; xs.len()];
    let mut start = 0;
    while start < order.len() {
        let mut end = start + 1;
        while end < order.len() && xs[order[end]] == xs[order[start]] {
            end += 1;
        }
        // Positions start..end (0-based) hold ranks start+1..=end: their mean.
        let avg = (start + end + 1) as f64 / 2.0;
        for &k in &order[start..end] {
            r[k] = avg;
        }
        start = end;
    }
    Ok(r)
}

/// Pearson correlation of two finite samples of equal length ≥ 2, neither constant.
pub fn pearson(x: &[f64], y: &[f64]) -> StatsResult<f64> {
    check_pair(x, y)?;
    if is_constant(x) {
        return Err(StatsError::ZeroVariance { what: "x".into() });
    }
    if is_constant(y) {
        return Err(StatsError::ZeroVariance { what: "y".into() });
    }
    let (mx, my) = (mean_unchecked(x), mean_unchecked(y));
    let (sx, sy) = (sum_sq_dev(x, mx), sum_sq_dev(y, my));
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    Ok((sxy / (sx * sy).sqrt()).clamp(-1.0, 1.0))
}

/// Spearman's ρ: the Pearson correlation of the average ranks (correct with ties).
pub fn spearman(x: &[f64], y: &[f64]) -> StatsResult<f64> {
    check_pair(x, y)?;
    pearson(&ranks(x)?, &ranks(y)?)
}

/// Spearman's ρ of each input against the output.
pub fn spearman_inputs(inputs: &[Vec<f64>], y: &[f64]) -> StatsResult<Vec<f64>> {
    let cols = columns(inputs, y.len())?;
    let ry = ranks(y)?;
    cols.iter()
        .enumerate()
        .map(|(j, c)| {
            pearson(&ranks(c)?, &ry).map_err(|e| match e {
                StatsError::ZeroVariance { what } if what == "x" => StatsError::ZeroVariance {
                    what: format!("input {j}"),
                },
                e => e,
            })
        })
        .collect()
}

/// SRCs and R² of the output on all inputs (n > p + 1 samples for p inputs, no input
/// constant, inputs not collinear). Solved by SVD, which stays accurate when inputs
/// are strongly correlated, where the normal equations would square the conditioning.
pub fn src(inputs: &[Vec<f64>], y: &[f64]) -> StatsResult<Src> {
    let cols = columns(inputs, y.len())?;
    check_finite("src: output", y)?;
    let (n, p) = (y.len(), cols.len());
    if n < p + 2 {
        return Err(StatsError::TooFew {
            what: "src",
            needed: p + 2,
            found: n,
        });
    }
    let mut x = DMatrix::<f64>::zeros(n, p);
    for (j, c) in cols.iter().enumerate() {
        let z = standardise(c).ok_or_else(|| StatsError::ZeroVariance {
            what: format!("input {j}"),
        })?;
        x.set_column(j, &DVector::from_vec(z));
    }
    let yz = DVector::from_vec(standardise(y).ok_or_else(|| StatsError::ZeroVariance {
        what: "output".into(),
    })?);
    let svd = x.clone().svd(true, true);
    let tol = svd.singular_values.max() * 1e-10;
    let rank = svd.rank(tol);
    if rank < p {
        return Err(StatsError::Collinear { rank, p });
    }
    let beta = svd
        .solve(&yz, tol)
        .map_err(|_| StatsError::Collinear { rank, p })?;
    let resid = &yz - &x * &beta;
    // Σ yz² = n − 1 exactly, since yz has unit sample variance.
    let r_squared = 1.0 - resid.norm_squared() / yz.norm_squared();
    Ok(Src {
        coefficients: beta.iter().copied().collect(),
        r_squared,
        n,
    })
}

/// (x − mean)/std (divisor n − 1), or `None` for a constant sample.
fn standardise(x: &[f64]) -> Option<Vec<f64>> {
    if is_constant(x) {
        return None;
    }
    let m = mean_unchecked(x);
    let ss = sum_sq_dev(x, m);
    let s = (ss / (x.len() - 1) as f64).sqrt();
    Some(x.iter().map(|v| (v - m) / s).collect())
}

/// Exactly equal values. Tested exactly rather than by a variance threshold: rounding
/// can leave a constant's computed variance a hair above 0, and any real spread, however
/// small next to the values' magnitude, is data to keep.
fn is_constant(x: &[f64]) -> bool {
    x.iter().all(|&v| v == x[0])
}

/// Columns of the row-major inputs, checking shape and finiteness.
fn columns(inputs: &[Vec<f64>], n: usize) -> StatsResult<Vec<Vec<f64>>> {
    if inputs.len() != n {
        return Err(StatsError::LengthMismatch {
            what: "inputs (rows) vs output",
            expected: n,
            found: inputs.len(),
        });
    }
    if n < 2 {
        return Err(StatsError::TooFew {
            what: "correlation",
            needed: 2,
            found: n,
        });
    }
    let p = inputs[0].len();
    if p == 0 {
        return Err(StatsError::Empty {
            what: "correlation: inputs",
        });
    }
    if let Some(bad) = inputs.iter().find(|r| r.len() != p) {
        return Err(StatsError::LengthMismatch {
            what: "input row",
            expected: p,
            found: bad.len(),
        });
    }
    let cols: Vec<Vec<f64>> = (0..p)
        .map(|j| inputs.iter().map(|r| r[j]).collect())
        .collect();
    for c in &cols {
        check_finite("correlation: input", c)?;
    }
    Ok(cols)
}

fn check_pair(x: &[f64], y: &[f64]) -> StatsResult<()> {
    if x.len() != y.len() {
        return Err(StatsError::LengthMismatch {
            what: "correlation: y",
            expected: x.len(),
            found: y.len(),
        });
    }
    if x.len() < 2 {
        return Err(StatsError::TooFew {
            what: "correlation",
            needed: 2,
            found: x.len(),
        });
    }
    check_finite("correlation: x", x)?;
    check_finite("correlation: y", y)
}
