//! The sampled road: heights of both tracks on the uniform grid l_j = j·dx, read back with
//! cubic Catmull–Rom interpolation. Both integrators drive the tyres from such a grid (the
//! GPU synthesises its own, in f32, from the same phase table).
//!
//! Each road is synthesised once per batch, at unit roughness (C = 1 m³) and without the
//! ramp-in ([`RoadGrid::synthesize_unit`]): its height scales with √C and the ramp-in is a
//! window over distance, so every instance on the same road seed (other C, speed, controller,
//! scenario) reads the same grid through its own [`RoadScale`] (√C and the ramp length,
//! which depends on the speed). Since Catmull–Rom is linear in the samples, √C·CR(h) equals
//! CR(√C·h) up to rounding; the ramp is applied to the interpolated value, w(l)·CR(h)(l),
//! with its exact slope w'(l)·CR(h) + w·CR'(h).
//!
//! Catmull–Rom reproduces cubics exactly and is C¹; at 8 samples per shortest wavelength
//! its amplitude error is under 1 % at L_m and falls as (dx/λ)² for longer waves
//! (`tests/physics/road.rs` measures it).

use super::profile::{phase_angle, ramp_window, PhaseTable, RoadModel};
use std::f64::consts::PI;

/// Samples between re-anchorings of the phasor recurrence in [`RoadGrid::synthesize`]
/// (and in its lane twin, `lanes::road`).
pub const REANCHOR: usize = 256;

/// Road heights of the left (0) and right (1) tracks on l_j = j·dx, j = 0..len.
#[derive(Clone, Debug, PartialEq)]
pub struct RoadGrid {
    /// Grid spacing, m.
    pub dx: f64,
    /// Heights, m, per track.
    pub tracks: [Vec<f64>; 2],
}

/// Catmull–Rom interpolation of four samples at fraction t ∈ [0, 1) between p1 and p2.
#[inline]
pub fn catmull_rom(p0: f64, p1: f64, p2: f64, p3: f64, t: f64) -> f64 {
    let a = -p0 + 3.0 * p1 - 3.0 * p2 + p3;
    let b = 2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3;
    let c = -p0 + p2;
    0.5 * (((a * t + b) * t + c) * t + 2.0 * p1)
}

/// Derivative d/dt of [`catmull_rom`].
#[inline]
pub fn catmull_rom_slope(p0: f64, p1: f64, p2: f64, p3: f64, t: f64) -> f64 {
    let a = -p0 + 3.0 * p1 - 3.0 * p2 + p3;
    let b = 2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3;
    let c = -p0 + p2;
    0.5 * ((3.0 * a * t + 2.0 * b) * t + c)
}

/// Number of grid samples needed to cover distances [0, length] with the interpolation stencil.
pub fn grid_len(length: f64, dx: f64) -> usize {
    (length / dx).ceil() as usize + 3
}

/// How one instance reads a shared unit road: its √C and its ramp-in length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoadScale {
    /// √C, m^1.5 (C the unevenness, m³): the road's heights scale with it.
    pub sqrt_c: f64,
    /// Ramp-in length, m (speed × ramp time): a raised-cosine window over [0, this].
    pub ramp_length: f64,
}

impl RoadScale {
    /// Reads a grid as it is (√C = 1, no ramp): for grids that already hold an instance's road.
    pub const NONE: RoadScale = RoadScale {
        sqrt_c: 1.0,
        ramp_length: 0.0,
    };

    /// The window factor and its derivative d/dl (1/m) at distance l (m), √C included.
    #[inline]
    pub fn window(&self, l: f64) -> (f64, f64) {
        if l <= 0.0 {
            (0.0, 0.0)
        } else if l >= self.ramp_length {
            (self.sqrt_c, 0.0)
        } else {
            let a = PI * l / self.ramp_length;
            (
                self.sqrt_c * ramp_window(l, self.ramp_length),
                self.sqrt_c * 0.5 * PI / self.ramp_length * a.sin(),
            )
        }
    }
}

/// Σ_k A_k cos(θ_k(j)) of one track over j = 0..n, unit amplitudes (C = 1 m³), by rotating
/// each harmonic's phasor from sample to sample, re-anchored on the exact integer phase
/// every REANCHOR samples: one complex multiply per sample and harmonic instead of a cosine,
/// with the rounding drift bounded by REANCHOR rotations (≈ 1e-14 of the amplitude). The
/// samples equal `RoadModel::height_at_index` to that precision (tests/physics/road.rs), and do not
/// depend on n (a longer grid of the same road extends a shorter one exactly).
fn random_part(model: &RoadModel, table: &PhaseTable, phi0: &[u32], n: usize) -> Vec<f64> {
    let mut h0 = vec![0.0; n];
    for ((harm, &inc), &p0) in model.harmonics.iter().zip(&table.inc).zip(phi0) {
        let (ds, dc) = phase_angle(inc).sin_cos();
        for start in (0..n).step_by(REANCHOR) {
            let phase = p0.wrapping_add((start as u32).wrapping_mul(inc));
            let (mut si, mut co) = phase_angle(phase).sin_cos();
            for h in &mut h0[start..(start + REANCHOR).min(n)] {
                *h += harm.unit_amplitude * co;
                (co, si) = (co * dc - si * ds, co * ds + si * dc);
            }
        }
    }
    h0
}

/// A unit track from its random part `h0` (Σ A_k cos θ_k, unit amplitudes): the random part
/// scaled by 1 − q plus the harmonic undulation, sample 0 flat. Shared by
/// [`RoadGrid::synthesize_unit`] and the lane synthesis (`lanes::road`), which computes `h0`
/// for several tracks at once.
pub fn unit_track(model: &RoadModel, table: &PhaseTable, h0: Vec<f64>) -> Vec<f64> {
    let amp_h1 = model.q * model.harmonic_amplitude(1.0);
    let scale = 1.0 - model.q;
    h0.iter()
        .enumerate()
        .map(|(j, &h)| {
            if j == 0 {
                return 0.0;
            }
            let ph1 = table
                .phi0_h1
                .wrapping_add((j as u32).wrapping_mul(table.inc_h1));
            scale * h + amp_h1 * phase_angle(ph1).cos()
        })
        .collect()
}

impl RoadGrid {
    /// The unit road of `table` over [0, length] m: heights at C = 1 m³, no ramp-in, sample
    /// 0 (l = 0) flat. Instances read it through a [`RoadScale`]; `synthesize` is this grid
    /// times √C and the ramp window sample by sample.
    pub fn synthesize_unit(model: &RoadModel, table: &PhaseTable, length: f64) -> Self {
        let n = grid_len(length, model.dx);
        let left = unit_track(model, table, random_part(model, table, &table.phi0_left, n));
        let right = if table.phi0_left == table.phi0_right {
            left.clone()
        } else {
            unit_track(
                model,
                table,
                random_part(model, table, &table.phi0_right, n),
            )
        };
        RoadGrid {
            dx: model.dx,
            tracks: [left, right],
        }
    }

    /// Samples both tracks of the road `table` at unevenness `c` over [0, length] m, with a
    /// ramp-in over the first `ramp_length` m.
    pub fn synthesize(
        model: &RoadModel,
        table: &PhaseTable,
        c: f64,
        ramp_length: f64,
        length: f64,
    ) -> Self {
        let n = grid_len(length, model.dx);
        let amp_h1 = model.q * model.harmonic_amplitude(c);
        let scale = (1.0 - model.q) * c.sqrt();
        let track = |t: usize| -> Vec<f64> {
            let phi0 = if t == 0 {
                &table.phi0_left
            } else {
                &table.phi0_right
            };
            let h0 = random_part(model, table, phi0, n);
            h0.iter()
                .enumerate()
                .map(|(j, &h)| {
                    let w = ramp_window(j as f64 * model.dx, ramp_length);
                    if w == 0.0 {
                        return 0.0;
                    }
                    let ph1 = table
                        .phi0_h1
                        .wrapping_add((j as u32).wrapping_mul(table.inc_h1));
                    w * (scale * h + amp_h1 * phase_angle(ph1).cos())
                })
                .collect()
        };
        let left = track(0);
        let right = if table.phi0_left == table.phi0_right {
            left.clone()
        } else {
            track(1)
        };
        RoadGrid {
            dx: model.dx,
            tracks: [left, right],
        }
    }

    #[inline]
    fn sample(&self, track: usize, j: i64) -> f64 {
        let v = &self.tracks[track];
        if j < 0 {
            0.0
        } else {
            // Past the end the road stays at its last value; callers size the grid so this
            // never happens inside a simulation (asserted in debug builds).
            debug_assert!((j as usize) < v.len(), "road grid too short");
            v[(j as usize).min(v.len() - 1)]
        }
    }

    /// Height (m) and slope dz/dl (m/m) of `track` at distance l (m); flat for l ≤ 0.
    #[inline]
    pub fn height_and_slope(&self, track: usize, l: f64) -> (f64, f64) {
        if l <= 0.0 {
            return (0.0, 0.0);
        }
        let s = l / self.dx;
        let j = s.floor();
        let t = s - j;
        let j = j as i64;
        let (p0, p1, p2, p3) = (
            self.sample(track, j - 1),
            self.sample(track, j),
            self.sample(track, j + 1),
            self.sample(track, j + 2),
        );
        (
            catmull_rom(p0, p1, p2, p3, t),
            catmull_rom_slope(p0, p1, p2, p3, t) / self.dx,
        )
    }

    /// Height (m) and slope (m/m) of `track` at distance l (m) as an instance with `scale`
    /// sees this (unit) grid: √C·w(l)·CR(l) and its derivative.
    #[inline]
    pub fn scaled_height_and_slope(&self, scale: &RoadScale, track: usize, l: f64) -> (f64, f64) {
        let (w, dw) = scale.window(l);
        if w == 0.0 && dw == 0.0 {
            return (0.0, 0.0);
        }
        let (h, s) = self.height_and_slope(track, l);
        (w * h, w * s + dw * h)
    }

    /// Covered length, m.
    pub fn length(&self) -> f64 {
        (self.tracks[0].len().saturating_sub(3)) as f64 * self.dx
    }
}

/// Track of each corner: corners 1 and 3 (driver side, lateral −c) run on the left track.
pub const CORNER_TRACK: [usize; 4] = [0, 1, 0, 1];

/// Road inputs of the four corners at time t for speed V (m/s): front wheels at V·t,
/// rear wheels `wheelbase` metres behind, i.e. delayed by (a+b)/V.
/// Returns heights (m) and vertical velocities (m/s).
pub fn corner_inputs(grid: &RoadGrid, speed: f64, wheelbase: f64, t: f64) -> ([f64; 4], [f64; 4]) {
    scaled_corner_inputs(grid, &RoadScale::NONE, speed, wheelbase, t)
}

/// [`corner_inputs`] of an instance reading the unit road `grid` through `scale`.
pub fn scaled_corner_inputs(
    grid: &RoadGrid,
    scale: &RoadScale,
    speed: f64,
    wheelbase: f64,
    t: f64,
) -> ([f64; 4], [f64; 4]) {
    let mut z = [0.0; 4];
    let mut zd = [0.0; 4];
    for corner in 0..4 {
        let l = speed * t - if corner >= 2 { wheelbase } else { 0.0 };
        let (h, s) = if *scale == RoadScale::NONE {
            grid.height_and_slope(CORNER_TRACK[corner], l)
        } else {
            grid.scaled_height_and_slope(scale, CORNER_TRACK[corner], l)
        };
        z[corner] = h;
        zd[corner] = s * speed;
    }
    (z, zd)
}
