//! The Saltelli design for first-order and total Sobol' indices (Saltelli et al. 2010,
//! "Variance based sensitivity analysis of model output", Comput. Phys. Commun. 181).
//!
//! Two base matrices A and B (n × d) are the two halves of one 2d-dimensional
//! scrambled Sobol' sequence, as that paper recommends (A and B must be independent; a
//! single 2d sequence makes them so while keeping both low-discrepancy). For each input
//! i, AB_i is A with its column i taken from B. The model is run on all n·(d + 2) rows.

use serde::Serialize;

use super::error::{StatsError, StatsResult};
use super::sampling::Design;
use super::sobol_seq::{sobol_scrambled, SobolSequence, MAX_SOBOL_DIM};

/// Most inputs of a Saltelli design: its base sequence has 2d dimensions.
pub const MAX_SALTELLI_DIM: usize = MAX_SOBOL_DIM / 2;

/// The matrices of a Saltelli design, all in unit coordinates.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SaltelliDesign {
    /// Base sample size (rows of each matrix).
    pub n: usize,
    /// Number of inputs.
    pub d: usize,
    /// A: columns 0..d of the base sequence.
    pub a: Design,
    /// B: columns d..2d of the base sequence.
    pub b: Design,
    /// `ab[i]` = A with column i from B, i = 0..d.
    pub ab: Vec<Design>,
}

/// Model outputs on a Saltelli design, split by matrix (what [`super::sobol_indices()`]
/// takes).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SaltelliOutputs {
    /// f(A), n values.
    pub fa: Vec<f64>,
    /// f(B), n values.
    pub fb: Vec<f64>,
    /// f(AB_i) for i = 0..d, n values each.
    pub fab: Vec<Vec<f64>>,
}

/// The shape of a Saltelli design (base size and inputs) without its matrices: what a
/// sweep keeps to order and split the outputs, and what [`SaltelliSampler`] computes a
/// row from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct SaltelliLayout {
    /// Base sample size (rows of each matrix).
    pub n: usize,
    /// Number of inputs.
    pub d: usize,
}

/// The checks every Saltelli design makes first: at most [`MAX_SALTELLI_DIM`] inputs and a
/// base size of at least 2.
fn check_base(n: usize, d: usize) -> StatsResult<()> {
    if d > MAX_SALTELLI_DIM {
        return Err(StatsError::Dimensions {
            what: "saltelli",
            d,
            max: MAX_SALTELLI_DIM,
        });
    }
    if n < 2 {
        return Err(StatsError::TooFew {
            what: "saltelli",
            needed: 2,
            found: n,
        });
    }
    Ok(())
}

impl SaltelliLayout {
    /// The layout of base size `n` for `d` inputs: 1 ≤ d ≤ [`MAX_SALTELLI_DIM`], 2 ≤ n ≤ 2^32
    /// (the base sequence's length), the checks of [`saltelli()`] in its order.
    pub fn new(n: usize, d: usize) -> StatsResult<Self> {
        check_base(n, d)?;
        if d == 0 {
            return Err(StatsError::EmptyDesign { n, d: 0 });
        }
        if n as u64 > 1 << 32 {
            return Err(StatsError::SobolLength { n, skip: 0 });
        }
        Ok(SaltelliLayout { n, d })
    }

    /// Number of model runs, n·(d + 2).
    pub fn runs(&self) -> usize {
        self.n * (self.d + 2)
    }

    /// (block, row) of run r: block 0 is A, 1 is B, 2 + i is AB_i.
    pub fn block_row(&self, r: usize) -> (usize, usize) {
        (r / self.n, r % self.n)
    }

    /// Splits outputs given in the order of [`SaltelliDesign::points`]; errors on a wrong
    /// length.
    pub fn split_outputs(&self, y: &[f64]) -> StatsResult<SaltelliOutputs> {
        if y.len() != self.runs() {
            return Err(StatsError::LengthMismatch {
                what: "saltelli outputs",
                expected: self.runs(),
                found: y.len(),
            });
        }
        let mut blocks = y.chunks(self.n).map(<[f64]>::to_vec);
        let fa = blocks.next().expect("runs() ≥ 2n");
        let fb = blocks.next().expect("runs() ≥ 2n");
        Ok(SaltelliOutputs {
            fa,
            fb,
            fab: blocks.collect(),
        })
    }
}

/// Run r of a Saltelli design computed on its own (row r of [`SaltelliDesign::points`],
/// bit-identical): the base point of its row from the 2d-dimensional scrambled Sobol'
/// sequence by index, then A, B or AB_i cut from it. Holds only the layout and the
/// sequence's direction integers.
#[derive(Debug, Clone, PartialEq)]
pub struct SaltelliSampler {
    layout: SaltelliLayout,
    seq: SobolSequence,
}

impl SaltelliSampler {
    /// The sampler of [`saltelli`]`(n, d, seed)`.
    pub fn new(n: usize, d: usize, seed: u32) -> StatsResult<Self> {
        let layout = SaltelliLayout::new(n, d)?;
        Ok(SaltelliSampler {
            layout,
            seq: SobolSequence::scrambled(2 * d, seed)?,
        })
    }

    /// The layout.
    pub fn layout(&self) -> SaltelliLayout {
        self.layout
    }

    /// Run `r` (< runs()).
    pub fn point(&self, r: usize) -> Vec<f64> {
        let d = self.layout.d;
        let (block, k) = self.layout.block_row(r);
        let base = self.seq.point(k as u32);
        match block {
            0 => base[..d].to_vec(),
            1 => base[d..].to_vec(),
            b => {
                let mut row = base[..d].to_vec();
                row[b - 2] = base[d + b - 2];
                row
            }
        }
    }
}

/// Saltelli design of base size `n` for `d` inputs (d ≤ [`MAX_SALTELLI_DIM`]) from the
/// first n points of the 2d-dimensional Sobol' sequence Owen-scrambled with `seed`
/// (scrambled, the first point is kept: dropping it would unbalance the net).
/// Choose n a power of two: the estimates converge fastest there. n ≥ 2.
pub fn saltelli(n: usize, d: usize, seed: u32) -> StatsResult<SaltelliDesign> {
    check_base(n, d)?;
    let base = sobol_scrambled(n, 2 * d, 0, seed)?;
    let a: Design = base.iter().map(|p| p[..d].to_vec()).collect();
    let b: Design = base.iter().map(|p| p[d..].to_vec()).collect();
    let ab = (0..d)
        .map(|i| {
            a.iter()
                .zip(&b)
                .map(|(ra, rb)| {
                    let mut r = ra.clone();
                    r[i] = rb[i];
                    r
                })
                .collect()
        })
        .collect();
    Ok(SaltelliDesign { n, d, a, b, ab })
}

impl SaltelliDesign {
    /// The layout (n, d).
    pub fn layout(&self) -> SaltelliLayout {
        SaltelliLayout {
            n: self.n,
            d: self.d,
        }
    }

    /// Number of model runs, n·(d + 2).
    pub fn runs(&self) -> usize {
        self.layout().runs()
    }

    /// All rows to evaluate, in blocks of n: A, then B, then AB_0, AB_1, … AB_{d−1}.
    /// Row r is row r mod n of block r div n. [`Self::split_outputs`] undoes this order.
    pub fn points(&self) -> Design {
        let mut out = Vec::with_capacity(self.runs());
        out.extend(self.a.iter().cloned());
        out.extend(self.b.iter().cloned());
        for m in &self.ab {
            out.extend(m.iter().cloned());
        }
        out
    }

    /// Splits outputs given in the order of [`Self::points`]; errors on a wrong length.
    pub fn split_outputs(&self, y: &[f64]) -> StatsResult<SaltelliOutputs> {
        self.layout().split_outputs(y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_by_its_index_is_the_row_of_the_design() {
        for (n, d) in [(2, 1), (16, 3), (33, 5)] {
            let whole = saltelli(n, d, 9).unwrap().points();
            let s = SaltelliSampler::new(n, d, 9).unwrap();
            assert_eq!(s.layout().runs(), whole.len());
            for (r, row) in whole.iter().enumerate() {
                assert_eq!(&s.point(r), row, "n {n} d {d} run {r}");
            }
        }
        assert_eq!(
            SaltelliLayout::new(1, 3),
            Err(StatsError::TooFew {
                what: "saltelli",
                needed: 2,
                found: 1
            })
        );
        assert!(SaltelliLayout::new(4, 0).is_err());
        assert!(SaltelliLayout::new(4, MAX_SALTELLI_DIM + 1).is_err());
    }
}
