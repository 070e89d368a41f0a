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
use crate::iso2631::EvaluatorDesign;
use crate::model::plausibility::violation;
use crate::model::{ControlParams, ModelDescription, N_DOF, N_STATE};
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
    let lane_members = fill_lanes(members, width);
    let (designs, mut outcomes, mut alive) = lane_designs(scn, members, &lane_members);
    let Some(first) = designs.iter().find_map(|d| d.as_ref().ok()) else {
        return outcomes.into_iter().map(|o| o.expect("set")).collect();
    };
    let start: Vec<u64> = window_starts(&designs);
    let ctrls: Vec<ControlParams> = lane_members.iter().map(|m| m.params.control).collect();
    let desc = &scn.model;
    let ctl = LaneControl::new(simd, desc, &ctrls);
    let bounds = LaneBounds::new(simd, desc);
    let roads = lane_roads(simd, scn, &lane_members);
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
        let (z, zd) = step_start_inputs(&roads, end_roads, t);
        // k1, stage 2's input and the divergence check in one pass (`Rk4::step`'s first
        // stage; its input is formed here even on the last step, where it goes unused).
        let mut first = FirstStage::new(&x.0, &mut k.0, &mut stage_a.0, hh);
        let extras = lane_rhs_into(desc, &ctl, &x.0, &z, &zd, &mut first);
        let bad = first.non_finite();
        let crossed = bounds.crossed(&x.0[..N_DOF], &extras.travel);
        let mut retire = Retire::at(n, t, members, &mut alive, &mut outcomes, &samples);
        retire.diverged(desc, bad, crossed, &x.0[..N_DOF], extras.travel);
        if !alive[..members.len()].iter().any(|&a| a) {
            break;
        }
        let t1 = clock();
        let on = mask_from_fn(simd, |l| alive[l] && n >= start[l]);
        eval.push(n, on, &k.0, &extras);
        count_samples(n, &alive, &start, &mut samples, &mut in_window);
        iso_ns += since(t1);
        if n == scn.steps {
            break;
        }
        // `Rk4::step`'s other stages.
        let mid = ahead.mid(n);
        let (ze, zde) = ahead.end(n);
        end_roads = Some((t + h, ze, zde));
        let buffers = (&mut x.0, &mut k.0, &mut stage_a.0, &mut stage_b.0);
        later_stages(desc, &ctl, buffers, mid, (ze, zde), (hh, vh, h6));
    }
    if let Some(times) = times {
        times.add_integrate(since(loop_start).saturating_sub(iso_ns));
        times.add_iso(iso_ns);
    }
    let counts = (&samples[..], &in_window[..]);
    finish_outcomes(scn, members, &designs, outcomes, &eval, counts)
}

/// The members of `width` lanes: short groups repeat their last member in the spare lanes
/// (computed, never reported).
#[inline]
fn fill_lanes<'a>(members: &[Member<'a>], width: usize) -> Vec<Member<'a>> {
    (0..width)
        .map(|l| members[l.min(members.len() - 1)])
        .collect()
}

/// Each lane's evaluator design, the outcomes so far (the members whose design failed, as
/// divergences at step 0) and which lanes are alive (those with a design).
#[inline]
#[allow(clippy::type_complexity)]
fn lane_designs(
    scn: &Scenario,
    members: &[Member],
    lane_members: &[Member],
) -> (
    Vec<crate::error::Result<EvaluatorDesign>>,
    Vec<Option<InstanceOutcome>>,
    Vec<bool>,
) {
    let mut outcomes: Vec<Option<InstanceOutcome>> = vec![None; members.len()];
    let designs: Vec<_> = lane_members
        .iter()
        .map(|m| evaluator_design(scn, &m.params))
        .collect();
    let alive: Vec<bool> = designs.iter().map(|d| d.is_ok()).collect();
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
    (designs, outcomes, alive)
}

/// The lanes' road inputs: each lane's grid read at its speed and scale.
#[inline]
fn lane_roads<'a, S: Simd>(
    simd: S,
    scn: &Scenario,
    lane_members: &[Member<'a>],
) -> LaneRoads<'a, S> {
    let scales: Vec<RoadScale> = lane_members
        .iter()
        .map(|m| road_scale(scn, &m.params))
        .collect();
    let grids: Vec<&RoadGrid> = lane_members.iter().map(|m| m.grid).collect();
    let speeds: Vec<f64> = lane_members.iter().map(|m| m.params.speed).collect();
    LaneRoads::new(simd, &grids, &speeds, &scales, scn.model.wheelbase)
}

/// Each lane's first sample in its metrics window (never, for a lane without a design).
#[inline]
fn window_starts(designs: &[crate::error::Result<EvaluatorDesign>]) -> Vec<u64> {
    designs
        .iter()
        .map(|d| d.as_ref().map_or(u64::MAX, |d| d.start_index()))
        .collect()
}

/// The road inputs at the start of the step at `t`: the last step's end-of-step inputs
/// where its t + h is this t to the bit (the road inputs depend on t alone), saving one
/// lookup in three on most steps; else looked up.
#[inline(always)]
#[allow(clippy::type_complexity)]
fn step_start_inputs<S: Simd>(
    roads: &LaneRoads<'_, S>,
    end_roads: Option<(f64, [V<S>; 4], [V<S>; 4])>,
    t: f64,
) -> ([V<S>; 4], [V<S>; 4]) {
    match end_roads {
        Some((te, z, zd)) if te.to_bits() == t.to_bits() => (z, zd),
        _ => roads.corner_inputs(t),
    }
}

/// Counts sample `n` in each alive lane, and in its window from the lane's `start` on.
#[inline(always)]
fn count_samples(
    n: u64,
    alive: &[bool],
    start: &[u64],
    samples: &mut [u64],
    in_window: &mut [u64],
) {
    let width = samples.len();
    for l in 0..width {
        if alive[l] {
            samples[l] += 1;
            if n >= start[l] {
                in_window[l] += 1;
            }
        }
    }
}

/// The members' outcomes: those still unset (alive to the end) evaluated from their lane's
/// `(samples, in_window)` counts.
#[inline]
fn finish_outcomes<S: Simd>(
    scn: &Scenario,
    members: &[Member],
    designs: &[crate::error::Result<EvaluatorDesign>],
    mut outcomes: Vec<Option<InstanceOutcome>>,
    eval: &LaneEvaluator<S>,
    (samples, in_window): (&[u64], &[u64]),
) -> Vec<InstanceOutcome> {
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

/// RK4's stages 2 to 4 of a step (`Rk4::step`, operation for operation, each stage update
/// done as the right-hand side hands over its entries, `lanes::rk4_stages`): k2 and k3 at
/// the midpoint's road inputs `mid`, k4 at the step end's `end`; x advanced by h/6 · Σk.
/// `(x, k, stage_a, stage_b)`: the state, k1 then the running sum, and the stage inputs
/// (stage 2's in `stage_a`).
#[inline(always)]
#[allow(clippy::type_complexity)]
fn later_stages<S: Simd>(
    desc: &ModelDescription,
    ctl: &LaneControl<S>,
    (x, k, stage_a, stage_b): (
        &mut [V<S>; N_STATE],
        &mut [V<S>; N_STATE],
        &mut [V<S>; N_STATE],
        &mut [V<S>; N_STATE],
    ),
    (zm, zdm): ([V<S>; 4], [V<S>; 4]),
    (ze, zde): ([V<S>; 4], [V<S>; 4]),
    (hh, vh, h6): (V<S>, V<S>, V<S>),
) {
    let mut k2 = MiddleStage::new(&*x, &mut *k, &mut *stage_b, hh);
    lane_rhs_into(desc, ctl, &*stage_a, &zm, &zdm, &mut k2);
    let mut k3 = MiddleStage::new(&*x, &mut *k, &mut *stage_a, vh);
    lane_rhs_into(desc, ctl, &*stage_b, &zm, &zdm, &mut k3);
    lane_rhs_into(
        desc,
        ctl,
        &*stage_a,
        &ze,
        &zde,
        &mut LastStage::new(x, &*k, h6),
    );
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

impl<'a, 'b> Retire<'a, 'b> {
    /// The retirement of lanes at sample `n` (time `t`).
    #[inline(always)]
    fn at(
        n: u64,
        t: f64,
        members: &'a [Member<'b>],
        alive: &'a mut Vec<bool>,
        outcomes: &'a mut Vec<Option<InstanceOutcome>>,
        samples: &'a [u64],
    ) -> Self {
        Retire {
            n,
            t,
            members,
            alive,
            outcomes,
            samples,
        }
    }

    /// Retires the lanes whose first stage gave a non-finite value (`bad`), then, where
    /// any lane `crossed` the model's bounds, those whose q and suspension `travel` are
    /// implausible (`violation`).
    #[inline(always)]
    fn diverged<S: Simd>(
        &mut self,
        desc: &ModelDescription,
        bad: V<S>,
        crossed: S::m64s,
        q: &[V<S>],
        travel: [V<S>; 4],
    ) {
        self.lanes(|l| bad.lane(l).is_nan().then(|| NON_FINITE.to_string()));
        if any_lane::<S>(crossed) {
            self.lanes(|l| {
                let q: Vec<f64> = q.iter().map(|v| v.lane(l)).collect();
                violation(desc, &q, &travel.map(|v| v.lane(l)))
            });
        }
    }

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
