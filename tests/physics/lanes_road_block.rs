//! The road inputs computed ahead block by block, vectorised over time
//! (`lanes::road_block::RoadsAhead`), against the lane lookup `LaneRoads::corner_inputs`
//! and the scalar `road::grid::scaled_corner_inputs`, bit for bit, at every step's
//! midpoint and end over a drive through the ramp-in (scaled lanes), the rear corners
//! before their start (off), past the end of the shorter tracks, and at mixed speeds: 1 m/s,
//! the batches' 10–30 m/s, 45 m/s and 200 m/s (a time vector's span beyond the window the
//! permutes cover), with one lane read unscaled and one at √C = 0. Under AVX-512 (8 lanes)
//! `RoadsAhead::new` takes the block path with its permutes; the block path is also run on
//! AVX2 and the scalar fallback (element-by-element samples and transposes).

use crate::common;

use pulp::{Simd, WithSimd};
use ridesweep::road::grid::{scaled_corner_inputs, RoadScale};
use ridesweep::road::RoadGrid;
use ridesweep::sim::lanes::road_block::{Ahead, RoadsAhead, BLOCK_STEPS};
use ridesweep::sim::lanes::road_inputs::LaneRoads;
use ridesweep::sim::lanes::simd::{lanes, V};
use ridesweep::sim::Scenario;

/// Lane speeds, m/s (lane l drives `SPEEDS[l % 8]`).
const SPEEDS: [f64; 8] = [20.0, 1.0, 45.0, 12.5, 200.0, 30.0, 10.0, 27.3];

/// Road lengths, m, per lane: the 200 m/s lane and two others leave their tracks.
const LENGTHS: [f64; 8] = [100.0, 30.0, 40.0, 100.0, 100.0, 20.0, 100.0, 100.0];

struct BlockCase<'a> {
    scn: &'a Scenario,
    grids: &'a [RoadGrid],
    mode: Option<Ahead>,
}

impl WithSimd for BlockCase<'_> {
    /// (lookups compared, the mode taken).
    type Output = (u64, Ahead);
    fn with_simd<S: Simd>(self, simd: S) -> (u64, Ahead) {
        let scn = self.scn;
        let w = lanes::<S>();
        let h = scn.dt;
        let wheelbase = scn.model.wheelbase;
        let grids: Vec<&RoadGrid> = (0..w).map(|l| &self.grids[l % 8]).collect();
        let speeds: Vec<f64> = (0..w).map(|l| SPEEDS[l % 8]).collect();
        let scales: Vec<RoadScale> = (0..w)
            .map(|l| match l % 8 {
                3 => RoadScale::NONE,
                6 => RoadScale {
                    sqrt_c: 0.0,
                    ramp_length: speeds[l] * scn.ramp_s,
                },
                _ => RoadScale {
                    sqrt_c: (1e-6 * (l + 1) as f64).sqrt(),
                    ramp_length: speeds[l] * scn.ramp_s,
                },
            })
            .collect();
        let roads = LaneRoads::new(simd, &grids, &speeds, &scales, wheelbase);
        let mut ahead = match self.mode {
            Some(m) => RoadsAhead::with_mode(&roads, h, m),
            None => RoadsAhead::new(&roads, h),
        };
        let mode = ahead.mode();
        let mut compared = 0;
        let mut check = |n: u64, end: bool, got: ([V<S>; 4], [V<S>; 4])| {
            let t = n as f64 * h;
            let t = if end { t + h } else { t + 0.5 * h };
            let want = roads.corner_inputs(t);
            for l in 0..w {
                // The scalar reference asserts (debug builds) that it stays on its grid.
                let on_grid = speeds[l] * t / grids[l].dx + 3.0 < grids[l].tracks[0].len() as f64;
                let scalar = on_grid
                    .then(|| scaled_corner_inputs(grids[l], &scales[l], speeds[l], wheelbase, t));
                for c in 0..4 {
                    let (z, zd) = (got.0[c].lane(l), got.1[c].lane(l));
                    let what = format!(
                        "step {n} ({}) lane {l} corner {c}",
                        ["mid", "end"][end as usize]
                    );
                    assert_eq!(
                        z.to_bits(),
                        want.0[c].lane(l).to_bits(),
                        "z, {what}: {z:e} vs {:e}",
                        want.0[c].lane(l)
                    );
                    assert_eq!(
                        zd.to_bits(),
                        want.1[c].lane(l).to_bits(),
                        "zd, {what}: {zd:e} vs {:e}",
                        want.1[c].lane(l)
                    );
                    if let Some((sz, szd)) = scalar {
                        assert_eq!(z.to_bits(), sz[c].to_bits(), "scalar z, {what}");
                        assert_eq!(zd.to_bits(), szd[c].to_bits(), "scalar zd, {what}");
                    }
                }
            }
            compared += 1;
        };
        // 1.2 s step by step from the start (ramp-ins: 0.5 s; the rear corners start at
        // 0.2 s at 20 m/s, 4 s at 1 m/s; the 200 m/s lane leaves its 100 m at 0.5 s).
        let steps = (1.2 / h) as u64;
        for n in 0..steps {
            let mid = ahead.mid(n);
            check(n, false, mid);
            let end = ahead.end(n);
            check(n, true, end);
        }
        // Jumps: a refill from a step that is not a multiple of the block, one step back
        // (outside the block held), and a step read twice.
        for n in [
            12_345u64,
            12_346,
            12_344,
            12_344 + BLOCK_STEPS as u64,
            3,
            3,
            40_001,
        ] {
            let end = ahead.end(n);
            check(n, true, end);
            let mid = ahead.mid(n);
            check(n, false, mid);
        }
        (compared, mode)
    }
}

#[test]
fn road_block_equals_the_lane_and_scalar_lookups_bit_for_bit() {
    let scn = common::scenario_with(|_| {});
    let grids: Vec<RoadGrid> = (0..8)
        .map(|l| {
            RoadGrid::synthesize_unit(&scn.road, &scn.road.phase_table(40 + l as u32), LENGTHS[l])
        })
        .collect();
    let steps = (1.2 / scn.dt) as u64;
    let per_run = 2 * steps + 14;
    let case = |mode| BlockCase {
        scn: &scn,
        grids: &grids,
        mode,
    };
    // What the integration uses on this machine.
    let (n, mode) = pulp::Arch::new().dispatch(case(None));
    assert_eq!(n, per_run);
    #[cfg(target_arch = "x86_64")]
    if let Some(v4) = pulp::x86::V4::try_new() {
        assert_eq!(mode, Ahead::Block, "AVX-512 takes the block path");
        assert_eq!(case(None).with_simd(v4), (per_run, Ahead::Block));
    }
    let _ = mode;
    // The block path without permutes: AVX2 (4 lanes) and one lane; in line there.
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        assert_eq!(case(None).with_simd(v3).1, Ahead::InLine);
        assert_eq!(
            case(Some(Ahead::Block)).with_simd(v3),
            (per_run, Ahead::Block)
        );
    }
    let scalar = pulp::Scalar::new();
    assert_eq!(case(None).with_simd(scalar).1, Ahead::InLine);
    assert_eq!(
        case(Some(Ahead::Block)).with_simd(scalar),
        (per_run, Ahead::Block)
    );
}
