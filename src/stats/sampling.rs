//! Designs in the unit hypercube [0, 1)^d: plain random, Latin hypercube, full factorial
//! grid (this file), Sobol' ([`super::sobol_seq`]) and Saltelli ([`super::saltelli()`]).
//!
//! A design is a `Vec` of points, each a `Vec<f64>` of `d` unit coordinates: `x[i][j]`
//! is coordinate `j` of point `i`. Every design also has a per-point twin that computes
//! point i alone in O(d) memory and gives the same bits ([`random_point`],
//! [`LatinHypercube::point`], [`grid_point_ends`], [`super::SobolSequence::point`],
//! [`super::SaltelliSampler::point`]): what a sweep of 10⁷ points uses, never holding
//! the design. Map coordinates to parameter values with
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
    Ok((0..n).map(|i| random_point(i, d, seed)).collect())
}

/// Latin hypercube of `n` points in [0, 1)^d (McKay, Beckman & Conover 1979): along every
/// dimension each of the n strata [k/n, (k+1)/n) holds exactly one point. The points are
/// those of [`LatinHypercube::point`] for i = 0..n (see there). d ≤ 64.
pub fn latin_hypercube(n: usize, d: usize, seed: u32) -> StatsResult<Design> {
    let lhs = LatinHypercube::new(n, d, seed)?;
    Ok((0..n).map(|i| lhs.point(i)).collect())
}

/// A Latin hypercube of n points in d dimensions whose point i is computed on its own, in
/// O(d) time and memory, so that a sweep of 10⁷ points never holds the design.
///
/// Column j is a keyed bijective permutation π_j of the strata 0..n (a balanced Feistel
/// network, [`KeyedPermutation`], keyed by a sub-seed of `seed` and j): point i lies in
/// stratum π_j(i), at the [`random`] draw of the same (seed, i, j) inside it, so the
/// design is that random design stratified.
///
/// Before the plan became lazy (2026-12) the permutation was a Fisher–Yates shuffle of a
/// held list of strata; the keyed permutation gives other (equally stratified) points
/// for the same seed. Only `configs/measured_profile.toml` samples a Latin hypercube and
/// no committed result was made from one.
#[derive(Clone, Debug, PartialEq)]
pub struct LatinHypercube {
    n: usize,
    perms: Vec<KeyedPermutation>,
    seed: u32,
}

impl LatinHypercube {
    /// The design of `n` points in `d` dimensions from `seed` (1 ≤ d ≤ 64, 1 ≤ n ≤ 2^32).
    pub fn new(n: usize, d: usize, seed: u32) -> StatsResult<Self> {
        check_nd(n, d, MAX_RANDOM_DIM, "latin hypercube")?;
        let perms = (0..d)
            .map(|j| {
                KeyedPermutation::new(n as u64, sub_seed(seed, TAG_LHS_PERMUTATION + j as u32))
            })
            .collect::<StatsResult<_>>()?;
        Ok(LatinHypercube { n, perms, seed })
    }

    /// Point `i` (< n): coordinate j is (π_j(i) + u_ij)/n, u_ij the random draw of (i, j).
    pub fn point(&self, i: usize) -> Vec<f64> {
        let nf = self.n as f64;
        self.perms
            .iter()
            .enumerate()
            .map(|(j, perm)| {
                let s = perm.apply(i as u64) as f64;
                let v = (s + coordinate_draw(self.seed, i, j)) / nf;
                // A jitter within 2^-48 of 1 can round onto the next stratum's edge.
                let top = (s + 1.0) / nf;
                if v >= top { top.next_down() } else { v }.min(BELOW_ONE)
            })
            .collect()
    }
}

/// A keyed bijection of 0..n computed per index in O(1) memory: a balanced Feistel
/// network of [`FEISTEL_ROUNDS`] rounds on the 2h-bit numbers (2^(2h) the smallest even
/// power of two ≥ n, so at most 4n), with cycle walking (apply again while the image is
/// ≥ n; it ends, since the cycle through an index below n comes back below n, after
/// fewer than 4 steps on average). The round function is the project hash of (key,
/// round, half).
#[derive(Clone, Debug, PartialEq)]
pub struct KeyedPermutation {
    n: u64,
    half_bits: u32,
    key: u32,
}

/// Rounds of [`KeyedPermutation`]: any number gives a bijection; Luby & Rackoff (1988)
/// need 4 for a pseudo-random one, 6 leave a margin at the cost of 2 more hashes.
pub const FEISTEL_ROUNDS: u32 = 6;

impl KeyedPermutation {
    /// The permutation of 0..n keyed by `key` (1 ≤ n ≤ 2^32: each half fits the hash's
    /// 16-bit counter field).
    pub fn new(n: u64, key: u32) -> StatsResult<Self> {
        if n == 0 {
            return Err(StatsError::EmptyDesign { n: 0, d: 1 });
        }
        if n > 1 << 32 {
            return Err(StatsError::TooMany {
                what: "latin hypercube",
                max: 1 << 32,
                found: n,
            });
        }
        let bits = 64 - (n - 1).leading_zeros();
        Ok(KeyedPermutation {
            n,
            half_bits: bits.div_ceil(2),
            key,
        })
    }

    /// The image of `i` (< n), in 0..n.
    pub fn apply(&self, i: u64) -> u64 {
        let mut x = i;
        loop {
            x = self.feistel(x);
            if x < self.n {
                return x;
            }
        }
    }

    fn feistel(&self, x: u64) -> u64 {
        let h = self.half_bits;
        if h == 0 {
            return x;
        }
        let mask = (1u64 << h) - 1;
        let (mut l, mut r) = (x >> h, x & mask);
        for round in 0..FEISTEL_ROUNDS {
            let f = hash32(self.key, SAMPLING, round << 16 | r as u32) as u64 & mask;
            (l, r) = (r, l ^ f);
        }
        l << h | r
    }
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
    grid(levels, ends_level)
}

/// Number of cells of a full grid with `levels[j]` levels along dimension j; an empty
/// list, a dimension with 0 levels or an overflowing product is an error.
pub fn grid_cells(levels: &[usize]) -> StatsResult<usize> {
    if levels.is_empty() {
        return Err(StatsError::EmptyDesign { n: 0, d: 0 });
    }
    if let Some(dim) = levels.iter().position(|&l| l == 0) {
        return Err(StatsError::GridLevels { dim });
    }
    levels
        .iter()
        .try_fold(1usize, |acc, &l| acc.checked_mul(l))
        .ok_or(StatsError::GridTooLarge)
}

/// Point `cell` (< [`grid_cells`]) of [`full_grid_ends`], decoded from the cell index
/// alone (last dimension fastest), so a grid of many cells is never held.
pub fn grid_point_ends(levels: &[usize], cell: usize) -> Vec<f64> {
    grid_point(levels, cell, ends_level)
}

fn ends_level(k: usize, l: usize) -> f64 {
    if l == 1 {
        0.5
    } else {
        k as f64 / (l - 1) as f64
    }
}

fn grid_point(levels: &[usize], mut i: usize, at: impl Fn(usize, usize) -> f64) -> Vec<f64> {
    let mut p = vec![0.0; levels.len()];
    for (j, &l) in levels.iter().enumerate().rev() {
        p[j] = at(i % l, l);
        i /= l;
    }
    p
}

fn grid(levels: &[usize], at: impl Fn(usize, usize) -> f64 + Copy) -> StatsResult<Design> {
    let total = grid_cells(levels)?;
    Ok((0..total).map(|i| grid_point(levels, i, at)).collect())
}

/// Point `i` of [`random`] (any i: the design is never held). d ≤ 64.
pub fn random_point(i: usize, d: usize, seed: u32) -> Vec<f64> {
    (0..d).map(|j| coordinate_draw(seed, i, j)).collect()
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

    #[test]
    fn per_point_twins_give_the_whole_designs_points() {
        let r = random(50, 7, 3).unwrap();
        for (i, row) in r.iter().enumerate() {
            assert_eq!(&random_point(i, 7, 3), row);
        }
        let levels = [3, 1, 4, 2];
        let g = full_grid_ends(&levels).unwrap();
        assert_eq!(grid_cells(&levels).unwrap(), g.len());
        for (i, row) in g.iter().enumerate() {
            assert_eq!(&grid_point_ends(&levels, i), row, "cell {i}");
        }
        let lhs = LatinHypercube::new(37, 5, 8).unwrap();
        let whole = latin_hypercube(37, 5, 8).unwrap();
        for (i, row) in whole.iter().enumerate() {
            assert_eq!(&lhs.point(i), row);
        }
    }

    #[test]
    fn keyed_permutations_are_bijections() {
        for n in [1u64, 2, 3, 5, 16, 17, 100, 1000, 1024, 1025, 4099] {
            for key in [0, 1, 0xdead_beef] {
                let p = KeyedPermutation::new(n, key).unwrap();
                let mut hit = vec![false; n as usize];
                for i in 0..n {
                    let y = p.apply(i);
                    assert!(y < n && !hit[y as usize], "n {n} key {key} i {i} -> {y}");
                    hit[y as usize] = true;
                }
            }
        }
        // Not the identity (nor the same for two keys).
        let (a, b) = (
            KeyedPermutation::new(1000, 1).unwrap(),
            KeyedPermutation::new(1000, 2).unwrap(),
        );
        assert!((0..1000).filter(|&i| a.apply(i) == i).count() < 20);
        assert!((0..1000).filter(|&i| a.apply(i) == b.apply(i)).count() < 20);
        assert!(KeyedPermutation::new(0, 1).is_err());
        assert!(KeyedPermutation::new((1 << 32) + 1, 1).is_err());
        // The largest domain still works (each half 16 bits).
        let big = KeyedPermutation::new(1 << 32, 5).unwrap();
        assert!(big.apply((1 << 32) - 1) < 1 << 32);
    }

    #[test]
    fn latin_hypercube_by_index_has_one_point_per_stratum() {
        for n in [1usize, 2, 3, 7, 64, 100, 1000, 1025] {
            let lhs = LatinHypercube::new(n, 4, 11).unwrap();
            let mut count = vec![[0u32; 4]; n];
            for i in 0..n {
                for (j, u) in lhs.point(i).into_iter().enumerate() {
                    assert!((0.0..1.0).contains(&u));
                    count[(u * n as f64) as usize][j] += 1;
                }
            }
            assert!(count.iter().all(|c| c == &[1; 4]), "n {n}");
        }
    }
}
