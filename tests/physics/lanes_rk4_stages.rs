//! The lane path's RK4 step with its stage updates fused into the right-hand side's output
//! (`lanes::rk4_stages` as sinks of `lanes::rhs::lane_rhs_into`) against the scalar
//! reference `integrate::Rk4::step` over `model::rhs`, bit for bit, lane by lane; and the
//! divergence check folded into the first stage against the plain "any entry of x or k1 not
//! finite" per lane.

use crate::common;

use pulp::{Simd, WithSimd};
use rand::{Rng, SeedableRng};
use ridesweep::integrate::{OdeModel, Rk4};
use ridesweep::model::description::{ModelDescription, N_DOF};
use ridesweep::model::{rhs, ControlParams, N_STATE};
use ridesweep::sim::lanes::rhs::{lane_rhs, lane_rhs_into, LaneControl};
use ridesweep::sim::lanes::rk4_stages::{FirstStage, LastStage, MiddleStage};
use ridesweep::sim::lanes::simd::{lanes, V};

/// Road inputs (heights m, their rates m/s) at the three times an RK4 step from t = 0
/// evaluates: 0, h/2, h.
#[derive(Clone, Copy)]
struct StepRoads {
    z: [[f64; 4]; 3],
    zd: [[f64; 4]; 3],
}

/// One instance as `Rk4` sees it: `model::rhs` with the road inputs of the step's times.
struct OneInstance<'a> {
    desc: &'a ModelDescription,
    ctrl: ControlParams,
    roads: StepRoads,
    h: f64,
}

impl OdeModel for OneInstance<'_> {
    fn dim(&self) -> usize {
        N_STATE
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) {
        // `Rk4::step` forms its times as t + 0.5 * h and t + h.
        let at = [0.0, 0.5 * self.h, self.h]
            .iter()
            .position(|s| s.to_bits() == t.to_bits())
            .expect("one of the step's three times");
        let (x, dx): (&[f64; N_STATE], &mut [f64; N_STATE]) =
            (x.try_into().unwrap(), dx.try_into().unwrap());
        rhs(
            self.desc,
            &self.ctrl,
            x,
            &self.roads.z[at],
            &self.roads.zd[at],
            dx,
        );
    }
}

/// The fused step of one group of lanes from `x` (in place); k1 into `k1`; the first stage's
/// divergence flags returned.
#[allow(clippy::too_many_arguments)]
fn fused_step<S: Simd>(
    simd: S,
    desc: &ModelDescription,
    ctl: &LaneControl<S>,
    h: f64,
    z: &[[V<S>; 4]; 3],
    zd: &[[V<S>; 4]; 3],
    x: &mut [V<S>; N_STATE],
    k1: &mut [V<S>; N_STATE],
) -> V<S> {
    let zero = V::splat(simd, 0.0);
    let (hh, vh, h6) = (
        V::splat(simd, 0.5 * h),
        V::splat(simd, h),
        V::splat(simd, h / 6.0),
    );
    let (mut sum, mut a, mut b) = ([zero; N_STATE], [zero; N_STATE], [zero; N_STATE]);
    let mut first = FirstStage::new(&*x, &mut sum, &mut a, hh);
    lane_rhs_into(desc, ctl, &*x, &z[0], &zd[0], &mut first);
    let bad = first.non_finite();
    *k1 = sum;
    let mut k2 = MiddleStage::new(&*x, &mut sum, &mut b, hh);
    lane_rhs_into(desc, ctl, &a, &z[1], &zd[1], &mut k2);
    let mut k3 = MiddleStage::new(&*x, &mut sum, &mut a, vh);
    lane_rhs_into(desc, ctl, &b, &z[1], &zd[1], &mut k3);
    lane_rhs_into(
        desc,
        ctl,
        &a,
        &z[2],
        &zd[2],
        &mut LastStage::new(x, &sum, h6),
    );
    bad
}

struct StepCase {
    seed: u64,
}

impl WithSimd for StepCase {
    /// Lane-steps compared.
    type Output = usize;
    fn with_simd<S: Simd>(self, simd: S) -> usize {
        let scn = common::scenario_with(|_| {});
        let desc = &scn.model;
        let h = scn.dt;
        let w = lanes::<S>();
        let mut rng = rand::rngs::StdRng::seed_from_u64(self.seed);
        let mut checked = 0;
        for _ in 0..40 {
            let ctrl = common::lane_cases::random_controls(&mut rng, scn.base_control(), w);
            let xs: Vec<[f64; N_STATE]> = (0..w)
                .map(|_| std::array::from_fn(|_| rng.random_range(-0.05..0.05)))
                .collect();
            let roads: Vec<StepRoads> = (0..w)
                .map(|_| StepRoads {
                    z: std::array::from_fn(|_| {
                        std::array::from_fn(|_| rng.random_range(-0.02..0.02))
                    }),
                    zd: std::array::from_fn(|_| {
                        std::array::from_fn(|_| rng.random_range(-0.5..0.5))
                    }),
                })
                .collect();
            let ctl = LaneControl::new(simd, desc, &ctrl);
            let z = std::array::from_fn(|s| {
                std::array::from_fn(|c| V::from_fn(simd, |l| roads[l].z[s][c]))
            });
            let zd = std::array::from_fn(|s| {
                std::array::from_fn(|c| V::from_fn(simd, |l| roads[l].zd[s][c]))
            });
            let mut x: [V<S>; N_STATE] = std::array::from_fn(|i| V::from_fn(simd, |l| xs[l][i]));
            let mut k1 = [V::splat(simd, 0.0); N_STATE];
            // k1 by the array form too: the first sink stores what `lane_rhs` stores.
            let mut k1_array = [V::splat(simd, 0.0); N_STATE];
            lane_rhs(desc, &ctl, &x, &z[0], &zd[0], &mut k1_array);
            let bad = fused_step(simd, desc, &ctl, h, &z, &zd, &mut x, &mut k1);
            for l in 0..w {
                let model = OneInstance {
                    desc,
                    ctrl: ctrl[l],
                    roads: roads[l],
                    h,
                };
                let mut xl = xs[l];
                let mut rk4 = Rk4::new(N_STATE);
                rk4.step(&model, 0.0, h, &mut xl);
                for i in 0..N_STATE {
                    assert_eq!(x[i].lane(l).to_bits(), xl[i].to_bits(), "lane {l} x[{i}]");
                    assert_eq!(k1[i].lane(l).to_bits(), rk4.k1()[i].to_bits(), "k1[{i}]");
                    assert_eq!(k1[i].lane(l).to_bits(), k1_array[i].lane(l).to_bits());
                }
                // A finite state and derivative: ±0, not NaN.
                assert_eq!(bad.lane(l), 0.0, "lane {l}");
                checked += 1;
            }
        }
        checked
    }
}

#[test]
fn fused_lane_rk4_step_equals_scalar_rk4_step_bit_for_bit() {
    let n = pulp::Arch::new().dispatch(StepCase { seed: 41 });
    // The scalar fallback: the same generic code with one lane.
    let s = StepCase { seed: 42 }.with_simd(pulp::Scalar::new());
    assert!(n >= 40 && s == 40, "{n} {s}");
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        assert_eq!(StepCase { seed: 43 }.with_simd(v3), 160);
    }
}

/// The states of the divergence-check cases: finite; an infinite position; a NaN
/// velocity (which k1 copies); an infinite controller state; a finite state whose
/// derivative is infinite (a wheel 10³⁰⁸ m up: the spring force overflows).
const FLAG_CASES: usize = 5;

fn flag_case_state(case: usize, rng: &mut rand::rngs::StdRng) -> ([f64; N_STATE], bool) {
    let mut x: [f64; N_STATE] = std::array::from_fn(|_| rng.random_range(-0.05..0.05));
    let bad = match case {
        0 => false,
        1 => {
            x[0] = f64::INFINITY;
            true
        }
        2 => {
            x[N_DOF + 5] = f64::NAN;
            true
        }
        3 => {
            x[N_STATE - 1] = f64::NEG_INFINITY;
            true
        }
        _ => {
            x[3] = 1e308;
            true
        }
    };
    (x, bad)
}

struct FlagCase {
    /// Lane l gets case (l + shift) % FLAG_CASES.
    shift: usize,
}

impl WithSimd for FlagCase {
    /// Lanes checked.
    type Output = usize;
    fn with_simd<S: Simd>(self, simd: S) -> usize {
        let scn = common::scenario_with(|_| {});
        let desc = &scn.model;
        let w = lanes::<S>();
        let mut rng = rand::rngs::StdRng::seed_from_u64(50 + self.shift as u64);
        let cases: Vec<([f64; N_STATE], bool)> = (0..w)
            .map(|l| flag_case_state((l + self.shift) % FLAG_CASES, &mut rng))
            .collect();
        let ctrl: Vec<ControlParams> = (0..w).map(|_| scn.base_control()).collect();
        let ctl = LaneControl::new(simd, desc, &ctrl);
        let zero = V::splat(simd, 0.0);
        let z = [[V::splat(simd, 0.01); 4]; 3];
        let zd = [[V::splat(simd, 0.1); 4]; 3];
        let mut x: [V<S>; N_STATE] = std::array::from_fn(|i| V::from_fn(simd, |l| cases[l].0[i]));
        let x0 = x;
        let mut k1 = [zero; N_STATE];
        let bad = fused_step(simd, desc, &ctl, scn.dt, &z, &zd, &mut x, &mut k1);
        for (l, &(_, want)) in cases.iter().enumerate() {
            let any =
                (0..N_STATE).any(|i| !x0[i].lane(l).is_finite() || !k1[i].lane(l).is_finite());
            assert_eq!(any, want, "lane {l}: the case's state or derivative");
            assert_eq!(bad.lane(l).is_nan(), want, "lane {l}: flagged");
        }
        w
    }
}

#[test]
fn first_stage_flags_exactly_the_lanes_with_a_non_finite_state_or_derivative() {
    for shift in 0..FLAG_CASES {
        assert!(pulp::Arch::new().dispatch(FlagCase { shift }) >= 1);
        assert_eq!(FlagCase { shift }.with_simd(pulp::Scalar::new()), 1);
        #[cfg(target_arch = "x86_64")]
        if let Some(v3) = pulp::x86::V3::try_new() {
            assert_eq!(FlagCase { shift }.with_simd(v3), 4);
        }
    }
}
