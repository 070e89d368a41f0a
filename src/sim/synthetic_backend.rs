//! The rehearsal backend (`--backend synthetic`): every metric column of a real instance
//! from a cheap closed-form function of the instance's parameters and road seed — **no
//! physics**, nothing is integrated. It exists so that the whole pipeline (plan, batches,
//! parts, shards, merge, statistics, report) can run at 10⁵…10⁸ instances on one machine,
//! and so that the statistics it produces can be checked against a known answer.
//!
//! # The closed form
//!
//! Per instance, with `C` the unevenness index (m³), `v` the speed (m/s) and `z` a standard
//! normal drawn from `hash32(road_seed, Stream::Synthetic, ·)` (Box–Muller on two 48-bit
//! uniforms, [`standard_normal`]):
//!
//! - scale `s = √(C/C_REF · v/V_REF) · exp(SIGMA · z)`: a lognormal whose median grows with
//!   √C and √v (a road of ISO 8608 shape is a white velocity input of intensity ∝ C·v, so a
//!   linear response's rms grows with √(C·v));
//! - seat `a_w = A_W_SEAT · ctl · s`, `ctl` = [`CONTROL_FACTOR`] with the controller on, else 1;
//!   so the seat a_w of every instance with the same (C, v, controller) is
//!   lognormal(ln(A_W_SEAT·ctl·√(C/C_REF·v/V_REF)), SIGMA) — [`seat_a_w_median`];
//! - channel k's `a_w` = [`CHANNEL_GAIN`]`[k]` · seat a_w; `rms` = 1.1 a_w; `vdv` =
//!   a_w (3T)^¼ (a Gaussian signal's fourth moment over the window T s); `mtvv` = 1.5 a_w;
//!   `msdv` = 0.5 a_w √T; `peak` = 3.5 a_w; crest factor 3.5; 1/3-octave bands a fixed
//!   spectrum peaking at 4–5 Hz whose power sums to rms²;
//! - corners: travel rms 4 mm · s (m), tyre force rms 600 N · s, actuator force rms 900 N · s
//!   with the controller on (0 passive); peaks 3 × rms;
//! - road IRI: 1.3 m/km · √(C/C_REF) · exp(0.1 z) per track (its own normals).
//!
//! The assessment columns (FDP hours and ratio, health zone, comfort index, motion sickness,
//! SEAT values, EU A(8), hours to EAV/ELV) are computed from these numbers by the same code
//! as the real backends ([`super::evaluate::finish_metrics_with_iri`]), so every column is
//! consistent with the others. No instance diverges.

use super::backend::{Backend, BackendInfo, InstanceOutcome};
use super::evaluate::finish_metrics_fdp_of;
use super::metrics::{CornerAccumulators, CHANNELS};
use super::regime::RegimeAccumulators;
use super::scenario::{InstanceParams, Scenario};
use crate::error::Result;
use crate::iso2631::{ChannelMetrics, BAND_NOMINAL_HZ, NUM_BANDS};
use crate::road::rng::{uniform_f64_hi, Stream};

/// The `kind` this backend writes into manifests.
pub const SYNTHETIC_KIND: &str = "synthetic";
/// Its `device` line: what a reader of the manifest or report must not miss.
pub const SYNTHETIC_DEVICE: &str =
    "synthetic: not physics (closed-form rows from each instance's parameters and road seed; \
     nothing integrated)";

/// Reference unevenness index, m³ (ISO 8608 class A is ≈ 1e-6 m³ in this project's units).
pub const C_REF: f64 = 1e-6;
/// Reference speed, m/s (the paper's 72 km/h).
pub const V_REF: f64 = 20.0;
/// Median seat a_w at C_REF and V_REF, passive, m/s² (near ISO 2631-1's 0.315 m/s²
/// "not uncomfortable" limit, so that its exceedance probability is neither 0 nor 1).
pub const A_W_SEAT: f64 = 0.3;
/// Standard deviation of ln(a_w) across roads (dimensionless).
pub const SIGMA: f64 = 0.3;
/// Factor on every acceleration with the controller on (dimensionless).
pub const CONTROL_FACTOR: f64 = 0.6;
/// Median road IRI at C_REF, m/km.
pub const IRI_REF: f64 = 1.3;
/// Each channel's a_w relative to the seat's, in [`CHANNELS`] order (body bounce, floor,
/// seat, then the 11 segments from the pelvis up), dimensionless.
pub const CHANNEL_GAIN: [f64; 14] = [
    0.9, 0.85, 1.0, 1.05, 1.01, 0.97, 0.93, 0.89, 0.85, 0.81, 0.77, 0.73, 0.69, 0.65,
];

/// A standard normal from (seed, `Stream::Synthetic`, pair `k`): Box–Muller on the 48-bit
/// uniforms of counters 2k and 2k + 1.
pub fn standard_normal(seed: u32, k: u64) -> f64 {
    let s = Stream::Synthetic as u32;
    let u1 = 1.0 - uniform_f64_hi(seed, s, 2 * k); // (0, 1]: the logarithm is finite
    let u2 = uniform_f64_hi(seed, s, 2 * k + 1);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// The median seat a_w, m/s², of instances with parameters `p` (the closed form's
/// lognormal median: `A_W_SEAT · ctl · √(C/C_REF · v/V_REF)`).
pub fn seat_a_w_median(p: &InstanceParams) -> f64 {
    let ctl = if p.control.active {
        CONTROL_FACTOR
    } else {
        1.0
    };
    A_W_SEAT * ctl * (p.c / C_REF * p.speed / V_REF).sqrt()
}

/// The fixed band spectrum: relative band rms, normalised so that Σ w² = 1 (a resonance
/// near 4.5 Hz, as of a seated body). Computed once (it is the same for every instance).
fn band_shape() -> [f64; NUM_BANDS] {
    static SHAPE: std::sync::OnceLock<[f64; NUM_BANDS]> = std::sync::OnceLock::new();
    *SHAPE.get_or_init(band_shape_of)
}

fn band_shape_of() -> [f64; NUM_BANDS] {
    let raw: [f64; NUM_BANDS] =
        std::array::from_fn(|i| 1.0 / (1.0 + ((BAND_NOMINAL_HZ[i] / 4.5).ln() / 0.5).powi(2)));
    let norm = raw.iter().map(|w| w * w).sum::<f64>().sqrt();
    raw.map(|w| w / norm)
}

/// The metric columns of instance `p` ([`super::metric_names`] order).
pub fn synthetic_metrics(scn: &Scenario, p: &InstanceParams) -> Vec<f64> {
    synthetic_metrics_fdp_of(scn, p, &|_| true)
}

/// The FDP columns (`{channel}.fdp_hours`, `.fdp_ratio`) per channel, in metric order:
/// whether channel c's are kept by `kept` (a mask over `metric_names()`).
fn fdp_kept(kept: &[bool]) -> [bool; CHANNELS.len()] {
    let names = super::metrics::metric_names_cached();
    std::array::from_fn(|c| {
        let ch = CHANNELS[c].name;
        names.iter().zip(kept).any(|(n, &k)| {
            k && (*n == format!("{ch}.fdp_hours") || *n == format!("{ch}.fdp_ratio"))
        })
    })
}

/// [`synthetic_metrics`] with the FDP assessment only of the channels `fdp(c)` (the others'
/// FDP columns NaN: a table that does not keep them never sees them).
pub fn synthetic_metrics_fdp_of(
    scn: &Scenario,
    p: &InstanceParams,
    fdp: &dyn Fn(usize) -> bool,
) -> Vec<f64> {
    let z = standard_normal(p.road_seed, 0);
    let scale = (p.c / C_REF * p.speed / V_REF).sqrt() * (SIGMA * z).exp();
    let ctl = if p.control.active {
        CONTROL_FACTOR
    } else {
        1.0
    };
    let seat = A_W_SEAT * ctl * scale;
    let t = scn.window_s(p.speed).max(scn.dt);
    let shape = band_shape();
    let channels: Vec<ChannelMetrics> = CHANNEL_GAIN
        .iter()
        .map(|g| {
            let a_w = g * seat;
            let rms = 1.1 * a_w;
            ChannelMetrics {
                duration_s: t,
                rms,
                a_w,
                vdv: a_w * (3.0 * t).powf(0.25),
                mtvv: 1.5 * a_w,
                msdv: 0.5 * a_w * t.sqrt(),
                peak: 3.5 * a_w,
                crest_factor: 3.5,
                band_rms: shape.map(|w| rms * w),
            }
        })
        .collect();
    debug_assert_eq!(channels.len(), CHANNELS.len());
    let rms_of = [
        0.004 * scale,
        600.0 * scale,
        if p.control.active { 900.0 * scale } else { 0.0 },
    ];
    // Rehearsal rows: the car's static loads, no lift-off, no stop contact.
    let mut corners = CornerAccumulators::new(RegimeAccumulators::new(
        scn.static_tyre,
        scn.model.contact.stops,
    ));
    corners.count = 1;
    corners.regime.push(&[0.0; 4], &[0.0; 4]);
    for (q, r) in rms_of.iter().enumerate() {
        for c in 0..4 {
            corners.sum_sq[q][c] = r * r;
            corners.peak[q][c] = 3.0 * r;
        }
    }
    let iri = [1, 2]
        .map(|k| IRI_REF * (p.c / C_REF).sqrt() * (0.1 * standard_normal(p.road_seed, k)).exp());
    finish_metrics_fdp_of(scn, &channels, &corners, iri, fdp)
}

/// The rehearsal backend. See the module text for what it computes.
#[derive(Clone, Copy, Debug, Default)]
pub struct SyntheticBackend;

impl Backend for SyntheticBackend {
    fn info(&self) -> BackendInfo {
        BackendInfo {
            kind: SYNTHETIC_KIND.into(),
            device: SYNTHETIC_DEVICE.into(),
        }
    }

    fn max_batch(&self, _scn: &Scenario) -> usize {
        1 << 20
    }

    fn run_batch(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<InstanceOutcome>> {
        self.run_batch_kept(
            scn,
            batch,
            progress,
            &vec![true; super::metrics::metric_count()],
        )
    }

    fn run_batch_kept(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
        kept: &[bool],
    ) -> Result<Vec<InstanceOutcome>> {
        use rayon::prelude::*;
        for p in batch {
            scn.check_window(p.speed)?;
        }
        let fdp = fdp_kept(kept);
        // In parallel: the closed form is per instance (the runner's part writing is not).
        let out = batch
            .par_iter()
            .map(|p| InstanceOutcome {
                params: *p,
                steps_taken: scn.steps,
                metrics: Ok(synthetic_metrics_fdp_of(scn, p, &|c| fdp[c])),
            })
            .collect();
        progress(batch.len() as u64 * scn.steps);
        Ok(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_have_unit_variance_and_zero_mean() {
        let n = 20_000;
        let z: Vec<f64> = (0..n).map(|i| standard_normal(i, 0)).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // 5 standard errors: 5/√n for the mean, 5·√(2/n) for the variance.
        assert!(mean.abs() < 5.0 / (n as f64).sqrt(), "mean {mean}");
        assert!(
            (var - 1.0).abs() < 5.0 * (2.0 / n as f64).sqrt(),
            "var {var}"
        );
    }

    #[test]
    fn band_power_sums_to_one() {
        let s: f64 = band_shape().iter().map(|w| w * w).sum();
        assert!((s - 1.0).abs() < 1e-12);
    }
}
