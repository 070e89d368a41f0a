//! `model::quotient::reciprocal_quotient` (the lane path's division-free g / m) equals the
//! IEEE division `g / m` bit for bit, for every inertia of the paper's and the calibrated
//! occupant's model, on random and edge generalised forces; the plain product g·RN(1/m),
//! which it corrects, does not.

use crate::common;

use rand::{Rng, SeedableRng};
use ridesweep::model::quotient::reciprocal_quotient;
use ridesweep::sim::Scenario;
use ridesweep::sweep::load;

/// The model inertias (kg, kg·m²) of study `name`'s scenario.
fn inertias(name: &str) -> Vec<f64> {
    let (cfg, _) = load(&common::repo().join("configs").join(name), None).unwrap();
    Scenario::new(cfg).unwrap().model.inertia.to_vec()
}

/// Forces (N, N·m) at the edges: zeros, powers of two, all-ones mantissas, multiples and
/// neighbours of m, and the ends of the theorem's range (2⁻⁹⁰⁰, 2⁹⁰⁰).
fn edge_forces(m: f64) -> Vec<f64> {
    let mut g = vec![0.0, -0.0, 1.0, -1.0, m, -m, 2.0 * m, 3.0 * m, 1e-300, 1e300];
    g.push(2f64.powi(-900));
    g.push(2f64.powi(900));
    for e in [-60, -20, -1, 0, 1, 10, 30] {
        g.push(2f64.powi(e));
        // The largest mantissa of that binade (1.11…1 × 2^e).
        g.push(f64::from_bits(
            2f64.powi(e).to_bits() | 0x000F_FFFF_FFFF_FFFF,
        ));
    }
    for k in 1..200 {
        let x = m * k as f64;
        g.extend([x, x.next_up(), x.next_down(), -x.next_up()]);
    }
    g
}

#[test]
fn reciprocal_quotient_equals_the_division_for_every_inertia() {
    let mut ms = inertias("study_paper.toml");
    ms.extend(inertias("study_paper_calibrated.toml"));
    assert_eq!(ms.len(), 38);
    assert!(ms.iter().all(|m| (1e-2..1e5).contains(m)), "{ms:?}");
    let mut rng = rand::rngs::StdRng::seed_from_u64(20);
    let (mut checked, mut product_differs) = (0u64, 0u64);
    for &m in &ms {
        let r = 1.0 / m;
        let mut forces = edge_forces(m);
        for _ in 0..100_000 {
            // Log-uniform magnitudes over the model's forces (mN to MN) and far beyond,
            // random sign: every mantissa pattern.
            let mag = 10f64.powf(rng.random_range(-30.0..12.0));
            forces.push(if rng.random_bool(0.5) { mag } else { -mag });
        }
        for g in forces {
            let q = reciprocal_quotient(g, m, r);
            assert_eq!(
                q.to_bits(),
                (g / m).to_bits(),
                "g = {g:e} ({:#x}), m = {m} ({:#x}): {q:e} vs {:e}",
                g.to_bits(),
                m.to_bits(),
                g / m
            );
            product_differs += ((g * r).to_bits() != (g / m).to_bits()) as u64;
            checked += 1;
        }
    }
    println!("{checked} quotients equal g / m; the plain product differs on {product_differs}");
    // The correction matters: without it a sizeable share of the quotients differ.
    assert!(
        product_differs > checked / 20,
        "{product_differs} of {checked}"
    );
}

/// Any m, not only the model's: random inertias over 10⁻¹–10⁵ with random forces.
#[test]
fn reciprocal_quotient_equals_the_division_for_random_inertias() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(21);
    for _ in 0..1_000_000 {
        let m = 10f64.powf(rng.random_range(-1.0..5.0));
        let g = rng.random_range(-1e4..1e4) * 10f64.powf(rng.random_range(-6.0..3.0));
        let q = reciprocal_quotient(g, m, 1.0 / m);
        assert_eq!(q.to_bits(), (g / m).to_bits(), "g = {g:e}, m = {m:e}");
    }
}
