//! Random inputs of the lane-kernel tests (`tests/physics/lanes_*.rs`), drawn the same way
//! wherever a lane kernel is held to the scalar reference.

use rand::Rng;
use ridesweep::model::ControlParams;

/// One controller setting per lane, from `base`: 60 % active; Γ in 10–1000 1/s, α in
/// 0.1–5 1/s, τ in 0.01–0.3 s, references within ±0.01; the force limit infinite in even
/// lanes and 10–500 N in odd ones (so both the limited and the ideal actuator are held).
pub fn random_controls(
    rng: &mut impl Rng,
    base: ControlParams,
    lanes: usize,
) -> Vec<ControlParams> {
    (0..lanes)
        .map(|l| {
            let mut c = base;
            c.active = rng.random_bool(0.6);
            c.gamma = std::array::from_fn(|_| rng.random_range(10.0..1000.0));
            c.alpha = std::array::from_fn(|_| rng.random_range(0.1..5.0));
            c.tau = rng.random_range(0.01..0.3);
            c.x_ref = std::array::from_fn(|_| rng.random_range(-0.01..0.01));
            c.v_ref = std::array::from_fn(|_| rng.random_range(-0.01..0.01));
            c.force_limit = if l % 2 == 0 {
                f64::INFINITY
            } else {
                rng.random_range(10.0..500.0)
            };
            c
        })
        .collect()
}
