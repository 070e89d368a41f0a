//! The International Roughness Index (Sayers; ASTM E1926) of a sampled road track, in f64 on
//! the host: a property of the road alone, the same for every backend and every vehicle.
//!
//! The "golden car" is a quarter car with, per unit sprung mass, suspension damping
//! c = 6.0 1/s, tyre stiffness k1 = 653 1/s², suspension stiffness k2 = 63.3 1/s² and
//! unsprung/sprung mass ratio μ = 0.15 (shared/spec/exposure.md), driven at 80 km/h over
//! the profile smoothed by a 250 mm moving average. IRI is the accumulated suspension
//! stroke |ż_s − ż_u| over the distance travelled (m/m), reported here in m/km (= mm/m).
//!
//! As in ASTM E1926 the car is simulated in "slope" variables: the time derivatives of its
//! four states, driven by the profile's slope, which is constant between samples when the
//! profile is read as piecewise linear. The exact zero-order-hold discretisation of that
//! linear system (a 4×4 matrix exponential) makes the recursion exact for the sampled
//! profile at any spacing. The car starts from the profile's mean slope over its first 11 m
//! (both masses moving with the road, no stroke): no transient from rest.

use nalgebra::{Matrix4, Vector4};

/// Golden-car suspension damping per unit sprung mass, 1/s.
pub const GOLDEN_C: f64 = 6.0;
/// Golden-car tyre stiffness per unit sprung mass, 1/s².
pub const GOLDEN_K1: f64 = 653.0;
/// Golden-car suspension stiffness per unit sprung mass, 1/s².
pub const GOLDEN_K2: f64 = 63.3;
/// Golden-car unsprung-to-sprung mass ratio μ.
pub const GOLDEN_MU: f64 = 0.15;
/// The reference speed of the IRI, m/s (80 km/h).
pub const IRI_SPEED_MPS: f64 = 80.0 / 3.6;
/// Base length of the moving average applied to the profile first, m.
pub const IRI_SMOOTHING_M: f64 = 0.25;
/// Length over which the initial slope is taken, m.
pub const IRI_LEAD_IN_M: f64 = 11.0;

/// The golden car's state matrix for the state [z_s, ż_s, z_u, ż_u] and its input vector
/// (road height y): ẋ = A x + B y.
pub fn golden_car() -> (Matrix4<f64>, Vector4<f64>) {
    let (c, k1, k2, mu) = (GOLDEN_C, GOLDEN_K1, GOLDEN_K2, GOLDEN_MU);
    #[rustfmt::skip]
    let a = Matrix4::new(
        0.0, 1.0, 0.0, 0.0,
        -k2, -c, k2, c,
        0.0, 0.0, 0.0, 1.0,
        k2 / mu, c / mu, -(k1 + k2) / mu, -c / mu,
    );
    let b = Vector4::new(0.0, 0.0, 0.0, k1 / mu);
    (a, b)
}

/// exp(A·t) by scaling and squaring of a Taylor series (A is 4×4 with ‖A·t‖ small after
/// scaling; 20 terms reach double precision).
fn expm(a: &Matrix4<f64>, t: f64) -> Matrix4<f64> {
    let m = a * t;
    let norm = m.abs().row_sum().max();
    let squarings = if norm > 0.5 {
        (norm / 0.5).log2().ceil() as i32
    } else {
        0
    };
    let m = m / 2f64.powi(squarings);
    let mut term = Matrix4::identity();
    let mut sum = Matrix4::identity();
    for k in 1..=20 {
        term = term * m / k as f64;
        sum += term;
    }
    for _ in 0..squarings {
        sum = sum * sum;
    }
    sum
}

/// The 250 mm moving average of samples on spacing dx (m): each output is the mean of the
/// `max(1, round(0.25/dx))` samples ending at it, so the output starts that many samples
/// minus one later. Spacings of 250 mm or more are left as they are (ASTM E1926).
pub fn smooth(heights: &[f64], dx: f64) -> Vec<f64> {
    let k = ((IRI_SMOOTHING_M / dx).round() as usize).max(1);
    if k == 1 || heights.len() < k {
        return heights.to_vec();
    }
    let mut out = Vec::with_capacity(heights.len() + 1 - k);
    let mut sum: f64 = heights[..k].iter().sum();
    out.push(sum / k as f64);
    for j in k..heights.len() {
        sum += heights[j] - heights[j - k];
        out.push(sum / k as f64);
    }
    out
}

/// IRI (m/km) of one track sampled at spacing dx (m), heights in m. Returns 0 for a
/// profile of fewer than two samples after smoothing (no distance travelled).
pub fn iri_m_per_km(heights: &[f64], dx: f64) -> f64 {
    let y = smooth(heights, dx);
    if y.len() < 2 || dx <= 0.0 {
        return 0.0;
    }
    let v = IRI_SPEED_MPS;
    let (a, b) = golden_car();
    // Slope variables w = ẋ obey ẇ = A w + B ẏ, with ẏ = V·slope constant between samples.
    let dt = dx / v;
    let phi = expm(&a, dt);
    // Γ = A⁻¹ (Φ − I) B; A is invertible (both springs > 0).
    let gamma =
        a.try_inverse().expect("golden car matrix is invertible") * (phi - Matrix4::identity()) * b;
    let lead = ((IRI_LEAD_IN_M / dx).round() as usize).clamp(1, y.len() - 1);
    let s0 = (y[lead] - y[0]) / (lead as f64 * dx);
    let mut w = Vector4::new(v * s0, 0.0, v * s0, 0.0);
    let mut stroke = 0.0;
    for j in 1..y.len() {
        let yd = v * (y[j] - y[j - 1]) / dx;
        w = phi * w + gamma * yd;
        stroke += (w[0] - w[2]).abs() * dt;
    }
    // Accumulated stroke (m) over distance travelled (m), m/m → m/km.
    1000.0 * stroke / ((y.len() - 1) as f64 * dx)
}

/// The golden car's closed-form steady-state IRI (m/km) of a sinusoidal profile of
/// amplitude `amp` (m) and wavelength `lambda` (m), including the 250 mm moving average's
/// gain sin(πb/λ)/(πb/λ): the stroke rate is a sinusoid of amplitude ω·|H(iω)|·amp·gain,
/// whose mean absolute value is 2/π of that.
pub fn iri_of_sine(amp: f64, lambda: f64) -> f64 {
    use num_complex::Complex64;
    let v = IRI_SPEED_MPS;
    let omega = std::f64::consts::TAU * v / lambda;
    let x = std::f64::consts::PI * IRI_SMOOTHING_M / lambda;
    let gain = x.sin() / x;
    let s = Complex64::new(0.0, omega);
    let (c, k1, k2, mu) = (GOLDEN_C, GOLDEN_K1, GOLDEN_K2, GOLDEN_MU);
    // Sprung: s² Zs = −(k2 + c s)(Zs − Zu); unsprung: μ s² Zu = (k2 + c s)(Zs − Zu) − k1 (Zu − Y).
    // With D = Zs − Zu: Zs = −(k2 + cs) D / s², Zu = Zs − D, and the unsprung equation gives D/Y.
    let f = k2 + c * s;
    let zs_per_d = -f / (s * s);
    // μ s² (Zs − D) = f D − k1 (Zs − D) + k1 Y  ⇒  D [μ s² (zs_per_d − 1) − f + k1 (zs_per_d − 1)] = k1 Y
    let denom = (mu * s * s + k1) * (zs_per_d - 1.0) - f;
    let d_per_y = k1 / denom;
    let stroke_rate_amp = omega * d_per_y.norm() * amp * gain;
    1000.0 * (2.0 / std::f64::consts::PI) * stroke_rate_amp / v
}
