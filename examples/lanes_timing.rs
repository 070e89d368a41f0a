//! Issue 20's development loop for the f64 lane path: what one change to `src/sim/lanes/`
//! does to the integration's time, and whether it changed any result bit, in seconds rather
//! than a full `ridesweep bench` (which also runs the shaders).
//!
//!   cargo run --release --example lanes_timing -- [INSTANCES = 512] [ROUNDS = 3]
//!
//! Prints, for `configs/paper.toml` and the bench's batch (`sample_instances_on_roads`, 10
//! instances per road, seed 7):
//! - per round, the CPU backend's clocked stage times (integration, ISO stage, roads: the
//!   bench's `StageTimes`), the integration's fraction of the measured f64 FMA peak, and
//!   a hash of every metric of every instance (FNV-1a over their shortest round-trip
//!   decimal forms): a change that keeps the lanes equal to the scalar path bit for bit
//!   keeps the hash;
//! - the cost of one lane right-hand side plus its RK4 stage update, each depending on the
//!   last (the integration's chain), and of one evaluation whose input does not depend on
//!   the last (what the core does when it may overlap evaluations), and of one road lookup
//!   (`LaneRoads::corner_inputs`), in ns per call for all lanes, and of the same lookups
//!   block by block vectorised over time (`road_block::RoadsAhead`: a step's midpoint and
//!   end, ns per lookup, refills included).
//!
//! `RAYON_NUM_THREADS=1` runs one thread (steadier on a shared machine). Compare binaries
//! alternately, several rounds each: on the 2-core development machine back-to-back runs
//! of one binary spread by 5–10 % (`results/bench/cpu-lanes-experiments-be35bd4.md`).

use pulp::{Simd, WithSimd};
use ridesweep::config::load_config;
use ridesweep::gpu::validation::sample_instances_on_roads;
use ridesweep::model::{ControlParams, N_STATE};
use ridesweep::road::RoadGrid;
use ridesweep::sim::cpu_backend::unit_roads;
use ridesweep::sim::lanes::rhs::{lane_rhs, LaneControl};
use ridesweep::sim::lanes::road_block::{Ahead, RoadsAhead};
use ridesweep::sim::lanes::road_inputs::LaneRoads;
use ridesweep::sim::lanes::simd::{lanes, V};
use ridesweep::sim::lanes::{flops, measure_cpu_peak, StageTimes};
use ridesweep::sim::vehicle_ode::road_scale;
use ridesweep::sim::{Backend, CpuBackend, InstanceParams, Scenario};
use std::time::Instant;

/// Calls per kernel timing.
const KERNEL_CALLS: usize = 2_000_000;

/// FNV-1a over the metrics' decimal forms (`{:?}` of an f64 is its shortest round trip).
fn metrics_hash(out: &[ridesweep::sim::InstanceOutcome]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for o in out {
        let text = match &o.metrics {
            Ok(m) => format!("{m:?}"),
            Err(e) => format!("{e:?}"),
        };
        for b in text.bytes() {
            h = (h ^ b as u64).wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// One lane right-hand side and RK4 stage update, chained (`independent`: the input does
/// not depend on the last output), s per call.
struct RhsTiming<'a> {
    scn: &'a Scenario,
    active: bool,
    independent: bool,
}

impl WithSimd for RhsTiming<'_> {
    type Output = f64;
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> f64 {
        let w = lanes::<S>();
        let ctrl: Vec<ControlParams> = (0..w)
            .map(|_| {
                let mut c = self.scn.base_control();
                c.active = self.active;
                c
            })
            .collect();
        let desc = &self.scn.model;
        let ctl = LaneControl::new(simd, desc, &ctrl);
        let mut x = [V::splat(simd, 1e-3); N_STATE];
        let z = [V::splat(simd, 1e-3); 4];
        let zd = [V::splat(simd, 1e-2); 4];
        let mut dx = [V::splat(simd, 0.0); N_STATE];
        let hh = V::splat(simd, 1e-9);
        let t0 = Instant::now();
        // Explicit loops, no closures (see `lanes::simd`).
        if self.independent {
            for i in 0..KERNEL_CALLS {
                x[3] = V::splat(simd, (i & 7) as f64 * 1e-4);
                lane_rhs(desc, &ctl, &x, &z, &zd, &mut dx);
                std::hint::black_box(&dx);
            }
        } else {
            for _ in 0..KERNEL_CALLS {
                lane_rhs(desc, &ctl, &x, &z, &zd, &mut dx);
                for i in 0..N_STATE {
                    x[i] = x[i] + hh * dx[i];
                }
            }
        }
        let s = t0.elapsed().as_secs_f64();
        std::hint::black_box(&x);
        s / KERNEL_CALLS as f64
    }
}

/// One road lookup for the lanes of the batch's first group, s per call: in line
/// (`corner_inputs`) or through `RoadsAhead` (`block`: a step's midpoint and end per two
/// calls).
struct RoadTiming<'a> {
    scn: &'a Scenario,
    grids: Vec<&'a RoadGrid>,
    batch: &'a [InstanceParams],
    block: bool,
}

impl WithSimd for RoadTiming<'_> {
    type Output = f64;
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> f64 {
        let w = lanes::<S>().min(self.batch.len());
        let speeds: Vec<f64> = self.batch[..w].iter().map(|p| p.speed).collect();
        let scales: Vec<_> = self.batch[..w]
            .iter()
            .map(|p| road_scale(self.scn, p))
            .collect();
        let wheelbase = self.scn.model.wheelbase;
        let roads = LaneRoads::new(simd, &self.grids[..w], &speeds, &scales, wheelbase);
        let mut acc = V::splat(simd, 0.0);
        let h = self.scn.dt;
        if self.block {
            let mut ahead = RoadsAhead::with_mode(&roads, h, Ahead::Block);
            // Steps 4000–7999 (1–2 s into the drive: past every ramp-in), over and over.
            let first = (1.0 / h) as u64;
            let t0 = Instant::now();
            for i in 0..(KERNEL_CALLS / 2) as u64 {
                let n = first + i % 4000;
                let (z, zd) = ahead.mid(n);
                acc = acc + z[0] + zd[3];
                let (z, zd) = ahead.end(n);
                acc = acc + z[1] + zd[2];
            }
            let s = t0.elapsed().as_secs_f64();
            std::hint::black_box(acc.lane(0));
            return s / KERNEL_CALLS as f64;
        }
        let t0 = Instant::now();
        for i in 0..KERNEL_CALLS {
            // 1–2 s into the drive, half steps: past every ramp-in.
            let (z, zd) = roads.corner_inputs(1.0 + (i % 8000) as f64 * 0.5 * h);
            acc = acc + z[0] + zd[3];
        }
        let s = t0.elapsed().as_secs_f64();
        std::hint::black_box(acc.lane(0));
        s / KERNEL_CALLS as f64
    }
}

fn main() -> anyhow::Result<()> {
    let args: Vec<String> = std::env::args().collect();
    let count = |i: usize, default: usize| -> anyhow::Result<usize> {
        args.get(i).map_or(Ok(default), |a| {
            a.parse()
                .map_err(|_| anyhow::anyhow!("argument {i}: `{a}` is not a count"))
        })
    };
    let (n, rounds) = (count(1, 512)?.max(1), count(2, 3)?);
    let cfg = load_config(std::path::Path::new("configs/paper.toml"))?;
    let scn = Scenario::new(cfg)?;
    let batch = sample_instances_on_roads(&scn, n, 10, 7)?;
    let threads = rayon::current_num_threads() as f64;
    let per_step = flops::batch_integrate_flops(&scn, &batch);
    let work = (batch.len() as u64 * scn.steps) as f64;
    let peak = measure_cpu_peak();
    println!(
        "{} instances × {} steps, {} threads, {} f64 lanes; f64 FMA peak {:.3e} flop/s; \
         {per_step:.0} integration flops per instance-step",
        batch.len(),
        scn.steps,
        threads,
        ridesweep::sim::lanes::lane_width(),
        peak.flops
    );
    for _ in 0..rounds {
        let stages = std::sync::Arc::new(StageTimes::default());
        let backend = CpuBackend {
            stages: Some(stages.clone()),
            ..CpuBackend::default()
        };
        let t0 = Instant::now();
        let out = backend.run_batch(&scn, &batch, &|_| {})?;
        let wall = t0.elapsed().as_secs_f64();
        let st = stages.seconds();
        let integrate = st.integrate_s / threads;
        println!(
            "wall {wall:.3} s, integrate {integrate:.3} s, ISO {:.3} s, roads {:.3} s; \
             integration at {:.1} % of the peak; metrics hash {:016x}",
            st.iso_s / threads,
            st.road_s,
            100.0 * work * per_step / integrate / peak.flops,
            metrics_hash(&out)
        );
    }
    for (active, independent) in [(false, false), (true, false), (false, true)] {
        let s = pulp::Arch::new().dispatch(RhsTiming {
            scn: &scn,
            active,
            independent,
        });
        println!(
            "lane right-hand side ({}, {}): {:.1} ns per call",
            if active { "controlled" } else { "passive" },
            if independent {
                "independent inputs"
            } else {
                "chained, with its stage update"
            },
            s * 1e9
        );
    }
    let roads = unit_roads(&scn, &batch);
    let grids: Vec<&RoadGrid> = batch.iter().map(|p| &roads[&p.road_seed]).collect();
    for block in [false, true] {
        let s = pulp::Arch::new().dispatch(RoadTiming {
            scn: &scn,
            grids: grids.clone(),
            batch: &batch,
            block,
        });
        println!(
            "road lookup (four corners, {}): {:.1} ns per call",
            if block {
                "block by block over time, per lookup"
            } else {
                "in line"
            },
            s * 1e9
        );
    }
    Ok(())
}
