//! The lane kernels one by one against their scalar references, bit for bit: the
//! right-hand side (`lanes::rhs` vs `model::rhs`) at random states, controller settings and
//! road inputs, and the ISO channel evaluator (`lanes::iso` vs `Evaluator<f64>`) on random
//! signals with a different metrics start in every lane.

use crate::common;

use pulp::{Simd, WithSimd};
use rand::{Rng, SeedableRng};
use ridesweep::iso2631::{Evaluator, EvaluatorConfig, EvaluatorDesign, Weighting};
use ridesweep::model::description::{ModelDescription, Point, DOF_PELVIS, DOF_SEAT};
use ridesweep::model::{rhs, N_STATE};
use ridesweep::sim::lanes::iso::{LaneChannel, LaneCoefficients};
use ridesweep::sim::lanes::rhs::{lane_rhs, LaneControl};
use ridesweep::sim::lanes::simd::{lanes, mask_from_fn, V};

struct RhsCase {
    seed: u64,
    /// Pitch and roll angles beside the small random ones: the polynomials' edges (tiny,
    /// −0, just below `SMALL_ANGLE`) and angles beyond it (the library sine lane by lane).
    edge_angles: bool,
    /// Changes to the description (none: the model's, walked by `lanes::straight`; any:
    /// the generic walk, whose topology check this must fail).
    modify: Option<fn(&mut ModelDescription)>,
}

/// Angles (rad) at and around the ends of `model::small_angle`'s polynomial range.
const EDGE_ANGLES: [f64; 8] = [0.5, -1e-10, -0.0, 0.299_999, -0.3, 1.2, 7.45e-9, -0.02];

impl WithSimd for RhsCase {
    type Output = usize;
    fn with_simd<S: Simd>(self, simd: S) -> usize {
        let scn = common::scenario_with(|_| {});
        let mut modified = scn.model.clone();
        if let Some(m) = self.modify {
            m(&mut modified);
        }
        let desc = &modified;
        let w = lanes::<S>();
        let mut rng = rand::rngs::StdRng::seed_from_u64(self.seed);
        let mut checked = 0;
        for _ in 0..50 {
            let ctrl = common::lane_cases::random_controls(&mut rng, scn.base_control(), w);
            let xs: Vec<[f64; N_STATE]> = (0..w)
                .map(|l| {
                    let mut x: [f64; N_STATE] =
                        std::array::from_fn(|_| rng.random_range(-0.05..0.05));
                    if self.edge_angles {
                        let k = rng.random_range(0..EDGE_ANGLES.len());
                        x[1] = EDGE_ANGLES[(k + l) % EDGE_ANGLES.len()];
                        x[2] = EDGE_ANGLES[(k + 3 * l + 1) % EDGE_ANGLES.len()];
                    }
                    x
                })
                .collect();
            let zs: Vec<[f64; 4]> = (0..w)
                .map(|_| std::array::from_fn(|_| rng.random_range(-0.02..0.02)))
                .collect();
            let zds: Vec<[f64; 4]> = (0..w)
                .map(|_| std::array::from_fn(|_| rng.random_range(-0.5..0.5)))
                .collect();
            let ctl = LaneControl::new(simd, desc, &ctrl);
            assert_eq!(ctl.straight.is_some(), self.modify.is_none());
            let x: [V<S>; N_STATE] = std::array::from_fn(|i| V::from_fn(simd, |l| xs[l][i]));
            let z: [V<S>; 4] = std::array::from_fn(|c| V::from_fn(simd, |l| zs[l][c]));
            let zd: [V<S>; 4] = std::array::from_fn(|c| V::from_fn(simd, |l| zds[l][c]));
            let mut dx = [V::splat(simd, 0.0); N_STATE];
            let ex = lane_rhs(desc, &ctl, &x, &z, &zd, &mut dx);
            for l in 0..w {
                let mut d = [0.0; N_STATE];
                let e = rhs(desc, &ctrl[l], &xs[l], &zs[l], &zds[l], &mut d);
                for i in 0..N_STATE {
                    assert_eq!(dx[i].lane(l).to_bits(), d[i].to_bits(), "lane {l} dx[{i}]");
                }
                for c in 0..4 {
                    assert_eq!(ex.actuator[c].lane(l).to_bits(), e.actuator[c].to_bits());
                    assert_eq!(ex.travel[c].lane(l).to_bits(), e.travel[c].to_bits());
                    assert_eq!(
                        ex.tyre_force[c].lane(l).to_bits(),
                        e.tyre_force[c].to_bits()
                    );
                }
                checked += 1;
            }
        }
        checked
    }
}

#[test]
fn lane_rhs_equals_model_rhs_bit_for_bit() {
    let case = |seed, edge_angles| RhsCase {
        seed,
        edge_angles,
        modify: None,
    };
    let n = pulp::Arch::new().dispatch(case(5, false));
    // The scalar fallback runs the same generic code with one lane.
    let m = case(6, false).with_simd(pulp::Scalar::new());
    assert!(n >= 50 && m == 50, "{n} {m}");
    // Angles at the polynomials' edges and beyond them, mixed within one vector.
    let e = pulp::Arch::new().dispatch(case(7, true));
    assert!(e >= 50, "{e}");
    // AVX2 + FMA (4 lanes) where the machine has it, whatever the dispatch picks: the fused
    // remainder of the quotient (`model::quotient`) on that instruction set too.
    #[cfg(target_arch = "x86_64")]
    if let Some(v3) = pulp::x86::V3::try_new() {
        assert_eq!(case(8, true).with_simd(v3), 200);
    }
}

/// Descriptions the straight-line walk must refuse (another topology): the generic walk
/// over their links, still `model::rhs` bit for bit.
#[test]
fn lane_rhs_of_a_modified_description_walks_its_links_bit_for_bit() {
    let mods: [fn(&mut ModelDescription); 4] = [
        // k159 joined to the neck instead of the thoracic spine.
        |d| d.links[20].lower = Point::Dof(DOF_PELVIS + 3),
        // A 22nd link: head to seat.
        |d| {
            let mut l = d.links[9].clone();
            l.name = "head_seat".into();
            l.lower = Point::Dof(DOF_SEAT);
            l.upper = Point::Dof(DOF_PELVIS + 4);
            l.k = 3.1e4;
            l.c = 410.0;
            d.links.push(l);
        },
        // The seat on the road under corner 2 (a body point no more).
        |d| d.links[8].lower = Point::Road { corner: 2 },
        // Actuator 1 at other lever arms than its suspension.
        |d| d.actuators[0].body = Point::Body { p: 0.9, r: -0.31 },
    ];
    for (i, m) in mods.into_iter().enumerate() {
        let case = |seed| RhsCase {
            seed,
            edge_angles: true,
            modify: Some(m),
        };
        let n = pulp::Arch::new().dispatch(case(20 + i as u64));
        let s = case(30 + i as u64).with_simd(pulp::Scalar::new());
        assert!(n >= 50 && s == 50, "modification {i}: {n} {s}");
    }
}

/// The small-angle kernel with its midpoint fallback against the library (glibc's sin and
/// cos, which the old CPU path called): equal on every angle. Without the fallback, with
/// this seed, 9 of 10⁶ body-angle values and 1 558 of 10⁶ over ±0.3 rad differed (glibc's
/// last bit, checked against mpmath at 300 bits); `examples/sin_cos_midpoints.rs` in
/// release found 0 differences of 10⁷ angles with the fallback (92 body and 15 401 wide
/// values without it). Also how often the fallback fires, per tier of
/// `MIDPOINT_TIERS` (the rates stated there and in the record: 0.4 %, 4 %, 20 % of angles,
/// measured on 10⁷).
#[test]
fn body_sin_cos_equals_the_library_on_every_angle() {
    use ridesweep::model::small_angle::{
        body_sin_cos, midpoint_probe_factor, sin_cos_kernel, MIDPOINT_TIERS, SMALL_ANGLE,
        TINY_ANGLE,
    };
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let (mut angles, mut fired) = ([0u64; 3], [0u64; 3]);
    for i in 0..1_000_000 {
        // Log-uniform over the body angles of a drive (10⁻⁶–0.05 rad), and uniform over the
        // whole polynomial range, both signs.
        let x = if i % 2 == 0 {
            let m = 10f64.powf(rng.random_range(-6.0..-1.3));
            if i % 4 == 0 {
                m
            } else {
                -m
            }
        } else {
            rng.random_range(-SMALL_ANGLE..SMALL_ANGLE)
        };
        assert_eq!(body_sin_cos(x), x.sin_cos(), "x = {x:e}");
        if x.abs() >= TINY_ANGLE {
            let tier = MIDPOINT_TIERS
                .iter()
                .position(|(up_to, _)| x.abs() < *up_to)
                .unwrap();
            angles[tier] += 1;
            fired[tier] += sin_cos_kernel(x).near_midpoint(midpoint_probe_factor(x.abs())) as u64;
        }
    }
    let rate: Vec<f64> = (0..3).map(|t| fired[t] as f64 / angles[t] as f64).collect();
    println!("fallback per angle by tier: {rate:?} of {angles:?}");
    for (t, (lo, hi)) in [(0.003, 0.005), (0.03, 0.05), (0.17, 0.23)]
        .iter()
        .enumerate()
    {
        assert!(
            (*lo..*hi).contains(&rate[t]),
            "tier {t}: {} of {}",
            fired[t],
            angles[t]
        );
    }
    // Outside the range, the library's values exactly; −0 keeps its sign; tiny angles.
    for x in [0.3, -0.3, 1.0, 3.0, -100.0] {
        assert_eq!(body_sin_cos(x), x.sin_cos());
    }
    assert!(body_sin_cos(-0.0).0.is_sign_negative());
    assert_eq!(body_sin_cos(1e-9), (1e-9, 1.0));
    assert_eq!(body_sin_cos(1e-9), 1e-9f64.sin_cos());
}

struct IsoCase;

impl WithSimd for IsoCase {
    type Output = ();
    fn with_simd<S: Simd>(self, simd: S) {
        let w = lanes::<S>();
        let fs = 4000.0;
        let designs: Vec<EvaluatorDesign> = (0..w)
            .map(|l| {
                EvaluatorDesign::new(EvaluatorConfig {
                    fs_hz: fs,
                    weighting: Weighting::Wk,
                    start_s: 0.3 + 0.17 * l as f64,
                })
                .unwrap()
            })
            .collect();
        let coeffs = LaneCoefficients::new(simd, &designs[0]);
        let mut lane = LaneChannel::new(simd);
        let mut scalar: Vec<Evaluator<f64>> = designs.iter().map(Evaluator::new).collect();
        let mut rng = rand::rngs::StdRng::seed_from_u64(9);
        let n_total = 12_000u64;
        for n in 0..n_total {
            let xs: Vec<f64> = (0..w)
                .map(|l| (0.01 * n as f64 * (l + 1) as f64).sin() + rng.random_range(-0.5..0.5))
                .collect();
            let on = mask_from_fn(simd, |l| n >= designs[l].start_index());
            lane.push(&coeffs, n, on, V::from_fn(simd, |l| xs[l]));
            for l in 0..w {
                scalar[l].push(xs[l]);
            }
        }
        for l in 0..w {
            let a = lane.lane_state(l);
            let b = scalar[l].state();
            for i in 0..a.len() {
                assert_eq!(a[i].to_bits(), b[i].to_bits(), "lane {l} state[{i}]");
            }
            assert_eq!(lane.finish(l, n_total, &designs[l]), scalar[l].finish());
        }
    }
}

#[test]
fn lane_iso_channel_equals_the_scalar_evaluator_bit_for_bit() {
    pulp::Arch::new().dispatch(IsoCase);
    IsoCase.with_simd(pulp::Scalar::new());
}
