//! Designs in the unit hypercube [0, 1)^d: plain random, Latin hypercube, full factorial
//! grid (this file), Sobol' ([`super::sobol_seq`]) and Saltelli ([`super::saltelli()`]).
//!
//! A design is a `Vec` of points, each a `Vec<f64>` of `d` unit coordinates: `x[i][j]`
//! is coordinate `j` of point `i`. Map coordinates to parameter values with
//! [`super::transform`]. Every design is a pure function of its arguments: random draws
//! come only from the project generator [`crate::road::rng`], stream
//! [`Stream::Sampling`], so a sweep re-run with the same seed samples the same points.

use crate::road::rng::{hash32, uniform_f64_hi, Stream};

use super::error::{StatsError, StatsResult};

/// Points of a design: `design[i][j]` is coordinate `j` of point `i`, in [0, 1).
pub type Design = Vec<Vec<f64>>;

/// Most dimensions of [`random`] and [`latin_hypercube`]: the counter layout of
/// [`Stream::Sampling`] is `point·64 + dimension` (see `road::rng`), shared with the
/// sweep so that point `i` of a random design is the draw the sweep documents.
pub const MAX_RANDOM_DIM: usize = 64;

pub(crate) const SAMPLING: u32 = Stream::Sampling as u32;

/// Tags of sub-seeds (see [`sub_seed`]), one block of 2^16 per purpose, indexed by
/// dimension, so that permutations and scrambles never reuse the coordinate draws.
pub(crate) const TAG_LHS_PERMUTATION: u32 = 0xA5A5_0000;
pub(crate) const TAG_OWEN_SCRAMBLE: u32 = 0x5A5A_0000;

/// A key for draws that are not one per coordinate (a column's permutation, a
/// dimension's scramble): the generator's own hash of (seed, tag).
pub(crate) fn sub_seed(seed: u32, tag: u32) -> u32 {
    hash32(seed, SAMPLING, tag)
}

/// Largest f64 below 1, the cap of coordinates that rounding could push onto 1.
const BELOW_ONE: f64 = 1.0 - f64::EPSILON / 2.0;

/// `n` independent uniform points in [0, 1)^d: coordinate (i, j) is
/// `uniform_f64_hi(seed, Stream::Sampling, i·64 + j)` (48 random bits). d ≤ 64.
pub fn random(n: usize, d: usize, seed: u32) -> StatsResult<Design> {
    check_nd(n, d, MAX_RANDOM_DIM, "random design")?;
    Ok((0..n)
        .map(|i| (0..d).map(|j| coordinate_draw(seed, i, j)).collect())
        .collect())
}

/// Latin hypercube of `n` points in [0, 1)^d (McKay, Beckman & Conover 1979): along every
/// dimension each of the n strata [k/n, (k+1)/n) holds exactly one point. Column j is an
/// independent random permutation of the strata (Fisher–Yates, keyed by a sub-seed of
/// `seed` and j); inside its stratum a point sits at the [`random`] draw of the same
/// (seed, i, j), so the design is that random design stratified. d ≤ 64.
pub fn latin_hypercube(n: usize, d: usize, seed: u32) -> StatsResult<Design> {
    check_nd(n, d, MAX_RANDOM_DIM, "latin hypercube")?;
    let mut x = vec![vec![0.0; d]; n];
    let nf = n as f64;
    for j in 0..d {
        let key = sub_seed(seed, TAG_LHS_PERMUTATION + j as u32);
        let mut strata: Vec<usize> = (0..n).collect();
        for k in (1..n).rev() {
            // 48-bit uniform times k+1 ≤ n: the bias of the floor is below n·2^-48.
            let r = (uniform_f64_hi(key, SAMPLING, k as u64) * (k + 1) as f64) as usize;
            strata.swap(k, r.min(k));
        }
        for (i, (row, &s)) in x.iter_mut().zip(&strata).enumerate() {
            let v = (s as f64 + coordinate_draw(seed, i, j)) / nf;
            // A jitter within 2^-48 of 1 can round onto the next stratum's edge.
            let top = (s + 1) as f64 / nf;
            row[j] = if v >= top { top.next_down() } else { v }.min(BELOW_ONE);
        }
    }
    Ok(x)
}

/// Full factorial grid with `levels[j]` levels along dimension j, at the level centres
/// (k + ½)/L, k = 0..L: the points are the midpoints of L equal cells, so they stay
/// inside [0, 1) (a normal transform never sees 0 or 1) and a discrete pick of L
/// choices selects choice k exactly. Use [`full_grid_ends`] to include 0 and 1.
///
/// Row order: the last dimension varies fastest (as nested loops with dimension 0
/// outermost). The grid has Π levels points; an overflowing product is an error.
pub fn full_grid(levels: &[usize]) -> StatsResult<Design> {
    grid(levels, |k, l| (k as f64 + 0.5) / l as f64)
}

/// Full factorial grid like [`full_grid`], with the levels at the ends and evenly
/// between: k/(L − 1), so that a uniform(lo, hi) transform hits lo and hi exactly
/// (what one wants to tabulate, e.g., speeds 10, 20, 30 m/s). A single level sits at ½.
/// Coordinates equal to 1 are accepted by every transform in [`super::transform`].
pub fn full_grid_ends(levels: &[usize]) -> StatsResult<Design> {
    grid(levels, |k, l| {
        if l == 1 {
            0.5
        } else {
            k as f64 / (l - 1) as f64
        }
    })
}

fn grid(levels: &[usize], at: impl Fn(usize, usize) -> f64) -> StatsResult<Design> {
    if levels.is_empty() {
        return Err(StatsError::EmptyDesign { n: 0, d: 0 });
    }
    if let Some(dim) = levels.iter().position(|&l| l == 0) {
        return Err(StatsError::GridLevels { dim });
    }
    let total = levels
        .iter()
        .try_fold(1usize, |acc, &l| acc.checked_mul(l))
        .ok_or(StatsError::GridTooLarge)?;
    Ok((0..total)
        .map(|mut i| {
            let mut p = vec![0.0; levels.len()];
            for (j, &l) in levels.iter().enumerate().rev() {
                p[j] = at(i % l, l);
                i /= l;
            }
            p
        })
        .collect())
}

#[inline]
fn coordinate_draw(seed: u32, i: usize, j: usize) -> f64 {
    uniform_f64_hi(seed, SAMPLING, i as u64 * MAX_RANDOM_DIM as u64 + j as u64)
}

pub(crate) fn check_nd(n: usize, d: usize, max: usize, what: &'static str) -> StatsResult<()> {
    if n == 0 || d == 0 {
        return Err(StatsError::EmptyDesign { n, d });
    }
    if d > max {
        return Err(StatsError::Dimensions { what, d, max });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn grid_order_is_last_dimension_fastest() {
        let g = full_grid(&[2, 3]).unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g[0], vec![0.25, 1.0 / 6.0]);
        assert_eq!(g[1], vec![0.25, 0.5]);
        assert_eq!(g[3], vec![0.75, 1.0 / 6.0]);
        let e = full_grid_ends(&[3, 1]).unwrap();
        assert_eq!(e, vec![vec![0.0, 0.5], vec![0.5, 0.5], vec![1.0, 0.5]]);
        assert!(matches!(
            full_grid(&[2, 0]),
            Err(StatsError::GridLevels { dim: 1 })
        ));
    }

    #[test]
    fn random_follows_the_documented_counters() {
        let x = random(3, 2, 9).unwrap();
        assert_eq!(x[2][1], uniform_f64_hi(9, SAMPLING, 2 * 64 + 1));
        assert!(matches!(
            random(1, 65, 0),
            Err(StatsError::Dimensions { d: 65, .. })
        ));
    }
}
