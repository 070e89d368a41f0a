//! Sobol' low-discrepancy sequence (Sobol' 1967) with the direction numbers of Joe & Kuo
//! (2008), built in Gray-code order (Antonov & Saleev 1979) with 32-bit digits, and an
//! optional Owen (1995) nested uniform scramble keyed by a seed.
//!
//! Unscrambled, point 0 is the origin and the points are exactly those of the published
//! sequence (Joe & Kuo's example: dimension 1 gives 0, ½, ¾, ¼, ⅜…, dimension 2 gives
//! 0, ½, ¼, ¾, ⅜…). Scrambled, each point is uniform in [0, 1)^d while the net structure
//! is kept: for every m, the 2^m points starting at an index multiple of 2^m put one
//! point in each interval [k/2^m, (k+1)/2^m) of every coordinate.

use crate::road::rng::hash32;

use super::error::{StatsError, StatsResult};
use super::joe_kuo::JOE_KUO;
use super::sampling::{check_nd, sub_seed, Design, SAMPLING, TAG_OWEN_SCRAMBLE};

/// Dimensions for which direction numbers are embedded.
pub const MAX_SOBOL_DIM: usize = JOE_KUO.len() + 1;

const BITS: usize = 32;
const SCALE: f64 = 1.0 / 4_294_967_296.0;

/// Points `skip .. skip + n` of the unscrambled `d`-dimensional Sobol' sequence.
///
/// Keep `skip = 0` and n a power of two for the best balance (Owen 2020, "On dropping
/// the first Sobol' point"); the origin it contains maps to −∞ under an unclamped normal
/// inverse CDF, which is why [`super::transform::normal`] clamps. d ≤ [`MAX_SOBOL_DIM`],
/// skip + n ≤ 2^32.
pub fn sobol(n: usize, d: usize, skip: u64) -> StatsResult<Design> {
    Ok(to_unit(sobol_ints(n, d, skip)?))
}

/// Like [`sobol`], with each dimension j Owen-scrambled by a key derived from (seed, j).
/// Randomises the sequence (independent replicates from different seeds allow error
/// estimates) while keeping its stratification; different seeds give different points.
pub fn sobol_scrambled(n: usize, d: usize, skip: u64, seed: u32) -> StatsResult<Design> {
    let mut ints = sobol_ints(n, d, skip)?;
    let keys: Vec<u32> = (0..d)
        .map(|j| sub_seed(seed, TAG_OWEN_SCRAMBLE + j as u32))
        .collect();
    for p in &mut ints {
        for (x, &key) in p.iter_mut().zip(&keys) {
            *x = owen_scramble(*x, key);
        }
    }
    Ok(to_unit(ints))
}

/// The d-dimensional Sobol' sequence (optionally Owen-scrambled) as a function of the
/// index: point k is computed on its own from gray(k) (the XOR of the direction integers
/// of its set bits), so any point of a long sequence costs O(32·d) and nothing is held
/// but the d × 32 direction integers. Bit-identical to [`sobol`] / [`sobol_scrambled`]
/// (which build the points in Gray-code order, one XOR per coordinate per point).
#[derive(Clone, Debug, PartialEq)]
pub struct SobolSequence {
    v: Vec<[u32; BITS]>,
    /// Owen-scramble key per dimension; none: the unscrambled sequence.
    keys: Option<Vec<u32>>,
}

impl SobolSequence {
    /// The unscrambled sequence in `d` dimensions (1 ≤ d ≤ [`MAX_SOBOL_DIM`]).
    pub fn new(d: usize) -> StatsResult<Self> {
        check_nd(1, d, MAX_SOBOL_DIM, "sobol")?;
        Ok(SobolSequence {
            v: (0..d).map(direction_integers).collect(),
            keys: None,
        })
    }

    /// The sequence scrambled like [`sobol_scrambled`] with `seed`.
    pub fn scrambled(d: usize, seed: u32) -> StatsResult<Self> {
        let mut s = Self::new(d)?;
        s.keys = Some(
            (0..d)
                .map(|j| sub_seed(seed, TAG_OWEN_SCRAMBLE + j as u32))
                .collect(),
        );
        Ok(s)
    }

    /// Number of dimensions.
    pub fn dims(&self) -> usize {
        self.v.len()
    }

    /// Point `k` (the sequence has 2^32 points, indexed by a u32).
    pub fn point(&self, k: u32) -> Vec<f64> {
        let gray = k ^ (k >> 1);
        self.v
            .iter()
            .enumerate()
            .map(|(j, vj)| {
                let x = (0..BITS)
                    .filter(|&b| gray >> b & 1 == 1)
                    .fold(0, |a, b| a ^ vj[b]);
                let x = match &self.keys {
                    Some(keys) => owen_scramble(x, keys[j]),
                    None => x,
                };
                x as f64 * SCALE
            })
            .collect()
    }
}

/// The 32-bit integers of the points (coordinate = integer / 2^32).
fn sobol_ints(n: usize, d: usize, skip: u64) -> StatsResult<Vec<Vec<u32>>> {
    check_nd(n, d, MAX_SOBOL_DIM, "sobol")?;
    if skip
        .checked_add(n as u64)
        .is_none_or(|end| end > 1u64 << BITS)
    {
        return Err(StatsError::SobolLength { n, skip });
    }
    let v: Vec<[u32; BITS]> = (0..d).map(direction_integers).collect();
    // Point i is the XOR of the direction integers of the set bits of gray(i); the
    // next one differs in the single bit that changes, the lowest zero bit of i.
    let gray = skip ^ (skip >> 1);
    let mut x: Vec<u32> = v
        .iter()
        .map(|vj| {
            (0..BITS)
                .filter(|&b| gray >> b & 1 == 1)
                .fold(0, |a, b| a ^ vj[b])
        })
        .collect();
    let mut out = Vec::with_capacity(n);
    for k in 0..n as u64 {
        if k > 0 {
            let c = (skip + k - 1).trailing_ones() as usize;
            for (xj, vj) in x.iter_mut().zip(&v) {
                *xj ^= vj[c];
            }
        }
        out.push(x.clone());
    }
    Ok(out)
}

/// Direction integers v_k = m_k·2^(32−k) of dimension `dim` (0-based), k = 1..32, from
/// the recurrence of the primitive polynomial (Bratley & Fox 1988, Joe & Kuo 2003).
fn direction_integers(dim: usize) -> [u32; BITS] {
    let mut v = [0u32; BITS];
    if dim == 0 {
        // Dimension 1: all m_k = 1, the van der Corput sequence in base 2.
        for (k, vk) in v.iter_mut().enumerate() {
            *vk = 1 << (BITS - 1 - k);
        }
        return v;
    }
    let (s, a, m) = JOE_KUO[dim - 1];
    let s = s as usize;
    for k in 0..BITS {
        v[k] = if k < s {
            m[k] << (BITS - 1 - k)
        } else {
            let mut w = v[k - s] ^ (v[k - s] >> s);
            for l in 1..s {
                if (a >> (s - 1 - l)) & 1 == 1 {
                    w ^= v[k - l];
                }
            }
            w
        };
    }
    v
}

/// Owen's nested uniform scramble of a 32-digit binary fraction: digit t (from the most
/// significant) is flipped or not by a random bit that depends on the key and on the
/// t digits above it, the node of a binary tree numbered 2^t + prefix. Drawing that bit
/// from the project hash (instead of storing the tree) follows Burley (2020),
/// "Practical hash-based Owen scrambling".
fn owen_scramble(x: u32, key: u32) -> u32 {
    let mut out = x;
    for t in 0..BITS {
        let prefix = x.checked_shr((BITS - t) as u32).unwrap_or(0);
        let node = (1u32 << t) | prefix;
        if hash32(key, SAMPLING, node) >> 31 == 1 {
            out ^= 1 << (BITS - 1 - t);
        }
    }
    out
}

fn to_unit(ints: Vec<Vec<u32>>) -> Design {
    ints.into_iter()
        .map(|p| p.into_iter().map(|x| x as f64 * SCALE).collect())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_rows_are_well_formed() {
        for (i, &(s, a, m)) in JOE_KUO.iter().enumerate() {
            assert_eq!(m.len(), s as usize, "dimension {}", i + 2);
            assert!(a < 1 << (s - 1), "dimension {}", i + 2);
            for (k, &mk) in m.iter().enumerate() {
                assert!(mk % 2 == 1 && mk < 1 << (k + 1), "dimension {}", i + 2);
            }
        }
    }

    #[test]
    fn table_polynomials_are_primitive() {
        // x^s + (bits of a) + 1 must be primitive over GF(2): x has order 2^s − 1 modulo
        // it. Catches a mistyped `a` that would still give a valid-looking sequence.
        for (i, &(s, a, _)) in JOE_KUO.iter().enumerate() {
            let mut poly = (1u32 << s) | 1;
            for k in 1..s {
                if (a >> (s - 1 - k)) & 1 == 1 {
                    poly |= 1 << (s - k);
                }
            }
            let (mut x, full) = (1u32, (1u32 << s) - 1);
            let order = (1..=full)
                .find(|_| {
                    x <<= 1;
                    if x >> s & 1 == 1 {
                        x ^= poly;
                    }
                    x == 1
                })
                .unwrap();
            assert_eq!(order, full, "dimension {}", i + 2);
        }
    }

    #[test]
    fn skip_continues_the_sequence() {
        let all = sobol(40, 7, 0).unwrap();
        assert_eq!(sobol(13, 7, 27).unwrap(), all[27..].to_vec());
    }

    #[test]
    fn a_point_by_its_index_is_the_point_of_the_sequence() {
        let seq = SobolSequence::new(9).unwrap();
        let scr = SobolSequence::scrambled(9, 4).unwrap();
        let all = sobol(300, 9, 0).unwrap();
        let all_scr = sobol_scrambled(300, 9, 0, 4).unwrap();
        for k in 0..300 {
            assert_eq!(seq.point(k as u32), all[k], "point {k}");
            assert_eq!(scr.point(k as u32), all_scr[k], "scrambled point {k}");
        }
        // Far into the sequence, too.
        let far = sobol_scrambled(3, 9, 1_000_000_007, 4).unwrap();
        assert_eq!(scr.point(1_000_000_009), far[2]);
        assert_eq!(
            sobol(1, 2, u32::MAX as u64).unwrap()[0],
            SobolSequence::new(2).unwrap().point(u32::MAX)
        );
        assert!(SobolSequence::new(0).is_err());
        assert!(SobolSequence::new(MAX_SOBOL_DIM + 1).is_err());
    }

    #[test]
    fn length_limit() {
        assert!(sobol(2, 1, (1 << 32) - 1).is_err());
        assert_eq!(sobol(1, 1, (1 << 32) - 1).unwrap().len(), 1);
    }
}
