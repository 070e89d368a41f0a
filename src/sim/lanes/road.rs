//! Unit road synthesis in lanes: the random part Σ A_k cos θ_k(j) of several tracks at once,
//! one track per lane (two roads × two tracks under AVX2), by the scalar path's phasor
//! recurrence (`road::grid`: one rotation per sample and harmonic, re-anchored on the exact
//! integer phase every `REANCHOR` samples, harmonics added in order). The anchors' and the
//! rotations' sines are the scalar `f64::sin_cos` per lane, so every track equals
//! `RoadGrid::synthesize_unit` bit for bit (`tests/lanes_road.rs`); the harmonic undulation
//! and sample 0 are then added by the same `road::grid::unit_track`.

use pulp::{Simd, WithSimd};

use super::simd::{as_slice_mut, lanes, V};
use crate::road::grid::{grid_len, unit_track, REANCHOR};
use crate::road::profile::{phase_angle, PhaseTable, RoadModel};
use crate::road::RoadGrid;

/// One track of a road to synthesise.
#[derive(Clone, Copy)]
struct Track<'a> {
    table: &'a PhaseTable,
    phi0: &'a [u32],
    n: usize,
}

/// The unit grids of `roads` (phase table and length each), in order: the lane twin of
/// `RoadGrid::synthesize_unit` over a list.
pub fn unit_roads(model: &RoadModel, roads: &[(&PhaseTable, f64)]) -> Vec<RoadGrid> {
    struct Op<'a> {
        model: &'a RoadModel,
        tracks: &'a [Track<'a>],
    }
    impl WithSimd for Op<'_> {
        type Output = Vec<Vec<f64>>;
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Vec<Vec<f64>> {
            let mut out = Vec::with_capacity(self.tracks.len());
            for chunk in self.tracks.chunks(lanes::<S>()) {
                out.extend(random_parts(simd, self.model, chunk));
            }
            out
        }
    }
    let tracks: Vec<Track> = roads
        .iter()
        .flat_map(|&(table, length)| {
            let n = grid_len(length, model.dx);
            [
                Track {
                    table,
                    phi0: &table.phi0_left,
                    n,
                },
                Track {
                    table,
                    phi0: &table.phi0_right,
                    n,
                },
            ]
        })
        .collect();
    let h0 = pulp::Arch::new().dispatch(Op {
        model,
        tracks: &tracks,
    });
    let mut h0 = h0.into_iter();
    roads
        .iter()
        .map(|&(table, _)| {
            let (l, r) = (h0.next().expect("left"), h0.next().expect("right"));
            let left = unit_track(model, table, l);
            // As `synthesize_unit`: equal phases give the same track (computed twice here,
            // the same arithmetic, so the same values).
            let right = if table.phi0_left == table.phi0_right {
                left.clone()
            } else {
                unit_track(model, table, r)
            };
            RoadGrid {
                dx: model.dx,
                tracks: [left, right],
            }
        })
        .collect()
}

/// The random parts of up to [`lanes`] tracks (spare lanes repeat the last track).
#[inline(always)]
fn random_parts<S: Simd>(simd: S, model: &RoadModel, tracks: &[Track]) -> Vec<Vec<f64>> {
    let w = lanes::<S>();
    let lane = |l: usize| &tracks[l.min(tracks.len() - 1)];
    let n_max = tracks.iter().map(|t| t.n).max().unwrap_or(0);
    let zero = V::splat(simd, 0.0);
    let mut h = vec![zero; n_max];
    for (k, harm) in model.harmonics.iter().enumerate() {
        let amp = V::splat(simd, harm.unit_amplitude);
        let (mut ds, mut dc) = (zero, zero);
        for l in 0..w {
            let (s, c) = phase_angle(lane(l).table.inc[k]).sin_cos();
            as_slice_mut::<S>(&mut ds.v)[l] = s;
            as_slice_mut::<S>(&mut dc.v)[l] = c;
        }
        let mut start = 0;
        while start < n_max {
            let (mut si, mut co) = (zero, zero);
            for l in 0..w {
                let t = lane(l);
                let phase = t.phi0[k].wrapping_add((start as u32).wrapping_mul(t.table.inc[k]));
                let (s, c) = phase_angle(phase).sin_cos();
                as_slice_mut::<S>(&mut si.v)[l] = s;
                as_slice_mut::<S>(&mut co.v)[l] = c;
            }
            let end = (start + REANCHOR).min(n_max);
            for hj in &mut h[start..end] {
                *hj = *hj + amp * co;
                (co, si) = (co * dc - si * ds, co * ds + si * dc);
            }
            start = end;
        }
    }
    (0..tracks.len())
        .map(|l| h[..tracks[l].n].iter().map(|v| v.lane(l)).collect())
        .collect()
}
