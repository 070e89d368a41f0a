//! A group of instances integrated together, one per lane: RK4 over structure-of-arrays
//! states (one vector per state entry), each step's sample fed to the lanes' evaluators.
//! Every lane does the scalar `sim::vehicle_ode::integrate_instance` + `Rk4::step` +
//! `InstanceEvaluator` arithmetic in the same order, so each outcome equals
//! `sim::run_instance_on` bit for bit (`tests/lanes_backend.rs`). One saving that changes
//! no bit: the scalar loop evaluates f(t_n, x_n) for the sample and again as RK4's k1; here
//! the sample's derivative is k1 (4 evaluations per step instead of 5).

use pulp::{Simd, WithSimd};
use std::time::Instant;

use super::contact::LaneBounds;
use super::evaluate::LaneEvaluator;
use super::rhs::{lane_rhs_into, LaneControl};
use super::rk4_stages::{FirstStage, LastStage, MiddleStage};
use super::road_block::RoadsAhead;
use super::road_inputs::LaneRoads;
use super::simd::{any_lane, lanes, mask_from_fn, CacheAligned, V};
use super::stages::StageTimes;
use crate::model::plausibility::violation;
use crate::model::{ControlParams, N_DOF, N_STATE};
use crate::road::grid::RoadScale;
use crate::road::RoadGrid;
use crate::sim::backend::{Divergence, InstanceOutcome};
use crate::sim::evaluate::evaluator_design;
use crate::sim::vehicle_ode::road_scale;
use crate::sim::{InstanceParams, Scenario};

pub use super::simd::MAX_LANES;

/// One instance of a group: its parameters, the unit road grid it reads (its seed's shared
/// grid, or its own stretch of a measured profile) and its index in the batch.
#[derive(Clone, Copy, Debug)]
pub struct Member<'a> {
    /// What the instance varies.
    pub params: InstanceParams,
    /// Its road grid.
    pub grid: &'a RoadGrid,
    /// Index in the batch (named in divergence errors).
    pub index: u64,
}

/// Instances per group on this machine (8 with AVX-512, 4 with AVX2 + FMA, 1 without).
pub fn lane_width() -> usize {
    struct Width;
    impl WithSimd for Width {
        type Output = usize;
        #[inline(always)]
        fn with_simd<S: Simd>(self, _simd: S) -> usize {
            lanes::<S>()
        }
    }
    pulp::Arch::new().dispatch(Width)
}

/// Integrates and evaluates `members` together, [`lane_width`] at a time; one outcome per
/// member, in order. With `times`, the integration and ISO stages are clocked into it.
pub fn run_group(
    scn: &Scenario,
    members: &[Member],
    times: Option<&StageTimes>,
) -> Vec<InstanceOutcome> {
    struct Group<'a, 'b> {
        scn: &'a Scenario,
        members: &'a [Member<'b>],
        times: Option<&'a StageTimes>,
    }
    impl WithSimd for Group<'_, '_> {
        type Output = Vec<InstanceOutcome>;
        #[inline(always)]
        fn with_simd<S: Simd>(self, simd: S) -> Self::Output {
            run_group_with(simd, self.scn, self.members, self.times)
        }
    }
    let width = lane_width();
    members
        .chunks(width)
        .flat_map(|chunk| {
            pulp::Arch::new().dispatch(Group {
                scn,
                members: chunk,
                times,
            })
        })
        .collect()
}

#[inline(always)]
fn run_group_with<S: Simd>(
    simd: S,
    scn: &Scenario,
    members: &[Member],
    times: Option<&StageTimes>,
) -> Vec<InstanceOutcome> {
    let width = lanes::<S>();
    assert!(!members.is_empty() && members.len() <= width && width <= MAX_LANES);
    // Short groups repeat their last member in the spare lanes (computed, never reported).
    let lane_members: Vec<Member> = (0..width)
        .map(|l| members[l.min(members.len() - 1)])
        .collect();
    let mut outcomes: Vec<Option<InstanceOutcome>> = vec![None; members.len()];
    let designs: Vec<_> = lane_members
        .iter()
        .map(|m| evaluator_design(scn, &m.params))
        .collect();
    let mut alive: Vec<bool> = designs.iter().map(|d| d.is_ok()).collect();
    for (l, d) in designs.iter().enumerate().take(members.len()) {
        if let Err(e) = d {
            outcomes[l] = Some(InstanceOutcome {
                params: members[l].params,
                steps_taken: 0,
                metrics: Err(Divergence {
                    step: 0,
                    time_s: 0.0,
                    message: format!("evaluator: {e}"),
                }),
            });
        }
    }
    let Some(first) = designs.iter().find_map(|d| d.as_ref().ok()) else {
        return outcomes.into_iter().map(|o| o.expect("set")).collect();
    };
    let start: Vec<u64> = designs
        .iter()
        .map(|d| d.as_ref().map_or(u64::MAX, |d| d.start_index()))
        .collect();
    let scales: Vec<RoadScale> = lane_members
        .iter()
        .map(|m| road_scale(scn, &m.params))
        .collect();
    let ctrls: Vec<ControlParams> = lane_members.iter().map(|m| m.params.control).collect();
    let desc = &scn.model;
    let ctl = LaneControl::new(simd, desc, &ctrls);
    let bounds = LaneBounds::new(simd, desc);
    let grids: Vec<&RoadGrid> = lane_members.iter().map(|m| m.grid).collect();
    let speeds: Vec<f64> = lane_members.iter().map(|m| m.params.speed).collect();
    let roads = LaneRoads::new(simd, &grids, &speeds, &scales, desc.wheelbase);
    let mut eval = LaneEvaluator::new(simd, scn, first);
    let mut samples = vec![0u64; width];
    let mut in_window = vec![0u64; width];

    let zero = V::splat(simd, 0.0);
    // Each array on cache-line boundaries (`CacheAligned`): one line per vector access.
    let mut x = CacheAligned([zero; N_STATE]);
    // k1 after the first right-hand side (the ISO sample), then the running RK4 sum.
    let mut k = CacheAligned([zero; N_STATE]);
    // The stage inputs, alternating (`lanes::rk4_stages`).
    let mut stage_a = CacheAligned([zero; N_STATE]);
    let mut stage_b = CacheAligned([zero; N_STATE]);
    let h = scn.dt;
    // The midpoints' and step ends' inputs, a block of steps ahead (`road_block`).
    let mut ahead = RoadsAhead::new(&roads, h);
    let (hh, h6) = (V::splat(simd, 0.5 * h), V::splat(simd, h / 6.0));
    let vh = V::splat(simd, h);
    let clock = || times.map(|_| Instant::now());
    let since = |t0: Option<Instant>| t0.map_or(0, |t| t.elapsed().as_nanos() as u64);
    // Two clock reads per step (around the ISO stage); the integration is the loop's
    // time less the ISO stage's (each read costs about as much as 1 % of a step).
    let mut iso_ns = 0u64;
    let mut end_roads: Option<(f64, [V<S>; 4], [V<S>; 4])> = None;
    let loop_start = clock();
    for n in 0..=scn.steps {
        let t = n as f64 * h;
        // The last step's end-of-step inputs where its t + h is this t to the bit (the road
        // inputs depend on t alone): one lookup in three saved on most steps.
        let (z, zd) = match end_roads {
            Some((te, z, zd)) if te.to_bits() == t.to_bits() => (z, zd),
            _ => roads.corner_inputs(t),
        };
        // k1, stage 2's input and the divergence check in one pass (`Rk4::step`'s first
        // stage; its input is formed here even on the last step, where it goes unused).
        let mut first = FirstStage::new(&x.0, &mut k.0, &mut stage_a.0, hh);
        let extras = lane_rhs_into(desc, &ctl, &x.0, &z, &zd, &mut first);
        let bad = first.non_finite();
        let crossed = bounds.crossed(&x.0[..N_DOF], &extras.travel);
        let mut retire = Retire {
            n,
            t,
            members,
            alive: &mut alive,
            outcomes: &mut outcomes,
            samples: &samples,
        };
        retire.lanes(|l| bad.lane(l).is_nan().then(|| NON_FINITE.to_string()));
        if any_lane::<S>(crossed) {
            retire.lanes(|l| {
                let q: Vec<f64> = x.0[..N_DOF].iter().map(|v| v.lane(l)).collect();
                violation(desc, &q, &extras.travel.map(|v| v.lane(l)))
            });
        }
        if !alive[..members.len()].iter().any(|&a| a) {
            break;
        }
        let t1 = clock();
        let on = mask_from_fn(simd, |l| alive[l] && n >= start[l]);
        eval.push(n, on, &k.0, &extras);
        for l in 0..width {
            if alive[l] {
                samples[l] += 1;
                if n >= start[l] {
                    in_window[l] += 1;
                }
            }
        }
        iso_ns += since(t1);
        if n == scn.steps {
            break;
        }
        // `Rk4::step`, operation for operation, each stage update done as the right-hand
        // side hands over its entries (`lanes::rk4_stages`).
        let (zm, zdm) = ahead.mid(n);
        let mut k2 = MiddleStage::new(&x.0, &mut k.0, &mut stage_b.0, hh);
        lane_rhs_into(desc, &ctl, &stage_a.0, &zm, &zdm, &mut k2);
        let mut k3 = MiddleStage::new(&x.0, &mut k.0, &mut stage_a.0, vh);
        lane_rhs_into(desc, &ctl, &stage_b.0, &zm, &zdm, &mut k3);
        let (ze, zde) = ahead.end(n);
        end_roads = Some((t + h, ze, zde));
        lane_rhs_into(
            desc,
            &ctl,
            &stage_a.0,
            &ze,
            &zde,
            &mut LastStage::new(&mut x.0, &k.0, h6),
        );
    }
    if let Some(times) = times {
        times.add_integrate(since(loop_start).saturating_sub(iso_ns));
        times.add_iso(iso_ns);
    }
    for (l, m) in members.iter().enumerate() {
        if outcomes[l].is_none() {
            let design = designs[l].as_ref().expect("alive lanes have a design");
            outcomes[l] = Some(InstanceOutcome {
                params: m.params,
                steps_taken: samples[l].saturating_sub(1),
                metrics: Ok(eval.finish(scn, &m.params, l, samples[l], in_window[l], design)),
            });
        }
    }
    outcomes.into_iter().map(|o| o.expect("set")).collect()
}

/// The divergence message of a non-finite lane (the scalar path's words).
const NON_FINITE: &str = "non-finite state or derivative";

/// Takes lanes out of a group at sample `n`: each alive lane for which `why` gives a
/// message gets its divergence outcome (spare lanes beyond the members are only stopped).
struct Retire<'a, 'b> {
    n: u64,
    t: f64,
    members: &'a [Member<'b>],
    alive: &'a mut Vec<bool>,
    outcomes: &'a mut Vec<Option<InstanceOutcome>>,
    samples: &'a [u64],
}

impl Retire<'_, '_> {
    fn lanes(&mut self, why: impl Fn(usize) -> Option<String>) {
        for l in 0..self.alive.len() {
            if !self.alive[l] {
                continue;
            }
            let Some(message) = why(l) else { continue };
            self.alive[l] = false;
            if l < self.members.len() {
                self.outcomes[l] = Some(InstanceOutcome {
                    params: self.members[l].params,
                    steps_taken: self.samples[l].saturating_sub(1),
                    metrics: Err(Divergence {
                        step: self.n,
                        time_s: self.t,
                        message,
                    }),
                });
            }
        }
    }
}
