//! The road heights and vertical velocities under the four corners of every lane at time t:
//! `road::grid::scaled_corner_inputs` per lane, each operation as the scalar one, so every
//! lane equals it bit for bit. In the vectors: the distances, the cell (`l / dx`) and its
//! floor, the ramp-in window outside the ramp, the Catmull–Rom value and slope, √C and ·V.
//! Per lane (scalar): only the four samples each corner reads from the lane's own grid,
//! gathered into plain arrays that are loaded whole (writing single lanes of a vector in
//! memory and then loading it stalls store forwarding: measured, that and the per-lane
//! divisions were a third of the integration). Lanes inside their ramp-in take the scalar
//! window (a sine) for that call. The divisions by dx are `model::quotient`'s reciprocal
//! quotient, equal to them (see `cell_and_floor`). The distance-to-cell, sample and
//! Catmull–Rom steps are functions shared with the block path (`road_block`), which
//! computes the same inputs ahead, vectorised over time.

use pulp::Simd;

use super::simd::{as_slice, MAX_LANES, V};
use crate::model::quotient::reciprocal_quotient;
use crate::road::grid::{RoadScale, CORNER_TRACK};
use crate::road::RoadGrid;

/// 2⁵², above which every f64 is an integer: `(x + 2⁵²) − 2⁵²` rounds x ∈ [0, 2⁵²) to an
/// integer without a floor instruction (the portable SIMD trait has none).
const TWO_52: f64 = 4_503_599_627_370_496.0;

/// What a group's road lookups need that does not change from step to step.
pub struct LaneRoads<'a, S: Simd> {
    /// Forward speed per lane, m/s.
    pub(super) speed: V<S>,
    /// Grid spacing per lane, m.
    pub(super) dx: V<S>,
    /// RN(1/dx) per lane, 1/m: the divisions by dx as `model::quotient`'s reciprocal
    /// quotient (equal to them bit for bit; see `cell_and_floor`).
    pub(super) inv_dx: V<S>,
    /// √C per lane (1 where unscaled), m^1.5.
    pub(super) sqrt_c: V<S>,
    /// Lanes that read their grid as it is (`RoadScale::NONE`).
    pub(super) unscaled: S::m64s,
    /// Whether any lane is scaled (and so may be inside its ramp-in).
    any_scaled: bool,
    /// Each lane's scale (the scalar window inside the ramp-in).
    pub(super) scales: [RoadScale; MAX_LANES],
    /// Each lane's ramp-in length, m (0 where unscaled).
    pub(super) ramp: [f64; MAX_LANES],
    /// Each lane's two tracks.
    pub(super) tracks: [[&'a [f64]; 2]; MAX_LANES],
    /// Wheelbase, m (the rear corners' distance behind the front ones).
    pub(super) wheelbase: f64,
    /// Lanes in use (the vector width).
    pub(super) width: usize,
}

impl<'a, S: Simd> LaneRoads<'a, S> {
    /// For the group's lanes: lane l drives `grids[l]` at `speeds[l]` m/s, read through
    /// `scales[l]`.
    #[inline(always)]
    pub fn new(
        simd: S,
        grids: &[&'a RoadGrid],
        speeds: &[f64],
        scales: &[RoadScale],
        wheelbase: f64,
    ) -> Self {
        let width = grids.len();
        let unscaled = |l: usize| scales[l] == RoadScale::NONE;
        let empty: &[f64] = &[];
        let mut tracks = [[empty; 2]; MAX_LANES];
        let mut sc = [RoadScale::NONE; MAX_LANES];
        let mut ramp = [0.0; MAX_LANES];
        for l in 0..width {
            tracks[l] = [&grids[l].tracks[0][..], &grids[l].tracks[1][..]];
            sc[l] = scales[l];
            ramp[l] = if unscaled(l) {
                0.0
            } else {
                scales[l].ramp_length
            };
        }
        LaneRoads {
            speed: V::from_fn(simd, |l| speeds[l]),
            dx: V::from_fn(simd, |l| grids[l].dx),
            inv_dx: V::from_fn(simd, |l| 1.0 / grids[l].dx),
            sqrt_c: V::from_fn(simd, |l| if unscaled(l) { 1.0 } else { scales[l].sqrt_c }),
            unscaled: super::simd::mask_from_fn(simd, unscaled),
            any_scaled: (0..width).any(|l| !unscaled(l)),
            scales: sc,
            ramp,
            tracks,
            wheelbase,
            width,
        }
    }

    /// Heights (m) and vertical velocities (m/s) under the four corners at time t, s.
    #[inline(always)]
    pub fn corner_inputs(&self, t: f64) -> ([V<S>; 4], [V<S>; 4]) {
        let simd = self.speed.simd;
        let zero = V::splat(simd, 0.0);
        let one = V::splat(simd, 1.0);
        let width = self.width;
        let st = self.speed * V::splat(simd, t);
        let (mut z, mut zd) = ([zero; 4], [zero; 4]);
        let mut dist = [zero; 4];
        let mut cell = [zero; 4];
        let mut j = [zero; 4];
        // The four samples of every corner and lane: [corner][sample][lane].
        let mut pts = [[[0.0f64; MAX_LANES]; 4]; 4];
        for corner in 0..4 {
            let back = if corner >= 2 { self.wheelbase } else { 0.0 };
            dist[corner] = st - V::splat(simd, back);
            (cell[corner], j[corner]) = cell_and_floor(dist[corner], self.dx, self.inv_dx);
            let track = CORNER_TRACK[corner];
            let js = as_slice::<S>(&j[corner].v);
            let ds = as_slice::<S>(&dist[corner].v);
            for l in 0..width {
                if ds[l] <= 0.0 {
                    continue;
                }
                let [a, b, c, d] = four_samples(self.tracks[l][track], js[l] as i64);
                let out = &mut pts[corner];
                out[0][l] = a;
                out[1][l] = b;
                out[2][l] = c;
                out[3][l] = d;
            }
        }
        for corner in 0..4 {
            let d = dist[corner];
            // `RoadScale::window`: outside every lane's ramp-in, √C beyond it and 0 before
            // the start (dw = 0); inside, the scalar window lane by lane.
            let ds = as_slice::<S>(&d.v);
            let in_ramp =
                self.any_scaled && (0..width).any(|l| ds[l] > 0.0 && ds[l] < self.ramp[l]);
            let after = simd.less_than_f64s(zero.v, d.v);
            let (w, dw) = if in_ramp {
                let (mut w, mut dw) = ([0.0; MAX_LANES], [0.0; MAX_LANES]);
                for l in 0..width {
                    (w[l], dw[l]) = if self.scales[l] == RoadScale::NONE {
                        (1.0, 0.0)
                    } else {
                        self.scales[l].window(ds[l])
                    };
                }
                (V::load(simd, &w[..width]), V::load(simd, &dw[..width]))
            } else {
                // Unscaled lanes: 1; scaled: √C after the start, 0 before.
                let w = zero.select_where(after, self.sqrt_c);
                (w.select_where(self.unscaled, one), zero)
            };
            let p = load_four(simd, &pts[corner], width);
            let at = Cell {
                d,
                cell: cell[corner],
                j: j[corner],
            };
            (z[corner], zd[corner]) = corner_value(
                p,
                at,
                (self.dx, self.inv_dx),
                (w, dw),
                self.unscaled,
                self.speed,
            );
        }
        (z, zd)
    }
}

/// Where a corner reads its track: distance, cell and the cell's floor, per lane.
#[derive(Clone, Copy)]
pub(super) struct Cell<S: Simd> {
    /// Distance along the track, m (≤ 0: before the start, off).
    pub d: V<S>,
    /// `d / dx`, cells.
    pub cell: V<S>,
    /// floor(max(cell, 0)), cells (an integer in f64).
    pub j: V<S>,
}

/// `d / dx` and its floor (of `max(cell, 0)`), as `RoadGrid::height_and_slope`, from
/// `inv_dx` = RN(1/dx): shared by [`LaneRoads::corner_inputs`] and the block path
/// (`road_block`), so both compute the same bits.
///
/// The quotient is `model::quotient::reciprocal_quotient`, equal to `d / dx` where its
/// conditions hold: dx (a grid spacing, mm to m) within 2^±90; d = V·t − back either 0 or
/// at least an ulp of the wheelbase (≈ 2⁻⁵¹ m), far above 2⁻⁹⁰⁰, and below 2⁹⁰⁰. A
/// vector division costs about 16 multiplies' throughput; the block path, with the
/// per-lane scalar work gone, was bound by its two per corner (measured, `lanes_timing`,
/// one lookup alone: block path 96 → 84 ns, in line 149 → 130 ns).
#[inline(always)]
pub(super) fn cell_and_floor<S: Simd>(d: V<S>, dx: V<S>, inv_dx: V<S>) -> (V<S>, V<S>) {
    let simd = d.simd;
    let zero = V::splat(simd, 0.0);
    let big = V::splat(simd, TWO_52);
    let cell = reciprocal_quotient(d, dx, inv_dx);
    // floor(cell) for cell ∈ [0, 2⁵²): round to an integer, step down where it rounded
    // up. Lanes with cell ≤ 0 are off (their samples are not read).
    let c = cell.max(zero);
    let r = (c + big) - big;
    let up = simd.less_than_f64s(c.v, r.v);
    (cell, r.select_where(up, r - V::splat(simd, 1.0)))
}

/// Samples j − 1 … j + 2 of track `v` as `RoadGrid::sample` reads them (0 before the
/// start, the last sample past the end), one bounds check where all four lie inside.
#[inline(always)]
pub(super) fn four_samples(v: &[f64], ji: i64) -> [f64; 4] {
    let last = v.len() - 1;
    let window = if ji >= 1 && (ji as usize) + 2 <= last {
        v.get(ji as usize - 1..ji as usize + 3)
    } else {
        None
    };
    if let Some(&[a, b, c, d]) = window {
        [a, b, c, d]
    } else {
        let sample = |k: i64| {
            if k < 0 {
                0.0
            } else {
                v[(k as usize).min(last)]
            }
        };
        [sample(ji - 1), sample(ji), sample(ji + 1), sample(ji + 2)]
    }
}

/// The four sample vectors of a corner from their per-lane arrays `pts[sample][lane]`
/// (filled lane by lane, loaded whole: see the module's note on store forwarding).
#[inline(always)]
pub(super) fn load_four<S: Simd>(simd: S, pts: &[[f64; MAX_LANES]; 4], width: usize) -> [V<S>; 4] {
    [
        V::load(simd, &pts[0][..width]),
        V::load(simd, &pts[1][..width]),
        V::load(simd, &pts[2][..width]),
        V::load(simd, &pts[3][..width]),
    ]
}

/// One corner's height (m) and vertical velocity (m/s) from its four samples `p`, its cell
/// `at`, the grid spacing dx (m) and RN(1/dx) (1/m), the window (w, dw) =
/// `RoadScale::window` (√C included; dw in 1/m), the lanes read unscaled and the speed
/// (m/s): `catmull_rom`, `catmull_rom_slope` and `RoadGrid::scaled_height_and_slope`
/// operation for operation, 0 where off (l ≤ 0, or w = dw = 0). Shared by
/// [`LaneRoads::corner_inputs`] and the block path (`road_block`).
#[inline(always)]
pub(super) fn corner_value<S: Simd>(
    p: [V<S>; 4],
    at: Cell<S>,
    dx: (V<S>, V<S>),
    (w, dw): (V<S>, V<S>),
    unscaled: S::m64s,
    speed: V<S>,
) -> (V<S>, V<S>) {
    let simd = speed.simd;
    let zero = V::splat(simd, 0.0);
    // On: l > 0 and not (w = 0 and dw = 0).
    let after = simd.less_than_f64s(zero.v, at.d.v);
    let on_w = simd.less_than_f64s(zero.v, w.abs().v);
    let on_dw = simd.less_than_f64s(zero.v, dw.abs().v);
    let on = simd.and_m64s(after, simd.or_m64s(on_w, on_dw));
    let (h, slope) = height_and_slope(p, at, dx);
    let (zh, zs) = (w * h, w * slope + dw * h);
    let hv = zh.select_where(unscaled, h);
    let sv = zs.select_where(unscaled, slope);
    (zero.select_where(on, hv), zero.select_where(on, sv) * speed)
}

/// The unit road's height (m) and slope (m/m) from the four samples `p` at the cell `at`:
/// `catmull_rom` and `catmull_rom_slope` / dx (with dx, RN(1/dx) in m, 1/m), operation for
/// operation.
#[inline(always)]
pub(super) fn height_and_slope<S: Simd>(
    p: [V<S>; 4],
    at: Cell<S>,
    (dx, inv_dx): (V<S>, V<S>),
) -> (V<S>, V<S>) {
    let simd = dx.simd;
    let (c2, c3, c4, c5) = (
        V::splat(simd, 2.0),
        V::splat(simd, 3.0),
        V::splat(simd, 4.0),
        V::splat(simd, 5.0),
    );
    let half = V::splat(simd, 0.5);
    let [p0, p1, p2, p3] = p;
    let frac = at.cell - at.j;
    let a = -p0 + c3 * p1 - c3 * p2 + p3;
    let b = c2 * p0 - c5 * p1 + c4 * p2 - p3;
    let c = -p0 + p2;
    let h = half * (((a * frac + b) * frac + c) * frac + c2 * p1);
    // The slope's numerator is 0 or above 2⁻¹²⁰ (its terms are multiples of the samples'
    // and frac's ulps), inside the quotient's conditions (see `cell_and_floor`).
    let slope = reciprocal_quotient(half * ((c3 * a * frac + c2 * b) * frac + c), dx, inv_dx);
    (h, slope)
}
