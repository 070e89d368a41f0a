//! Comparing the metrics of two paths (GPU f32 against CPU f64), shared by `validate` and
//! the tests.
//!
//! The relative difference of metric k is |g − c| / max(|c|, floor_k). The floor keeps
//! metrics near zero from dividing by (almost) zero:
//! - one-third-octave bands (`{channel}.band_*`): [`BAND_FLOOR`] × the channel's unweighted
//!   rms (CPU). The state holds absolute positions in f32, quantised to ε·|x| ≈ 6e-10 m at
//!   1 cm; a stiff, light segment turns that into white acceleration noise of ε·|x|·k/m
//!   (thorax: k/m = 52621/1.362 → 2.3e-5 m/s² per sample, 3e-3 of its rms), of which a
//!   band at 50 Hz (11.5 Hz wide, fs/2 = 2 kHz) keeps √(11.5/2000) → about 2e-4 of the
//!   channel's rms. Bands with less content than that are at the f32 noise floor (seen:
//!   thorax, diaphragm, arms, neck at 25–80 Hz) while every rms agrees to 1e-5; they are far
//!   below any ISO 2631 boundary. The floor 0.25·rms turns that 2e-4·rms into 1e-3.
//! - other channel metrics (rms, a_w, VDV, MTVV, MSDV, peak, crest factor, FDP hours):
//!   [`CHANNEL_FLOOR`] × the channel's unweighted rms.
//! - everything else (seat assessments, corner quantities): [`ABS_FLOOR`] in the metric's
//!   unit (actuator forces of passive instances are exactly 0 on both paths).

/// Floor of channel scalar metrics, relative to the channel's unweighted rms.
pub const CHANNEL_FLOOR: f64 = 1e-3;
/// Floor of one-third-octave band metrics, relative to the channel's unweighted rms.
pub const BAND_FLOOR: f64 = 0.25;
/// Absolute floor of the other metrics (their SI unit).
pub const ABS_FLOOR: f64 = 1e-9;

/// Per-metric floors for one instance, from the reference (CPU) metric values.
pub fn floors(names: &[String], reference: &[f64]) -> Vec<f64> {
    names
        .iter()
        .map(|n| {
            if let Some((ch, metric)) = n.split_once('.') {
                let rms_name = format!("{ch}.rms");
                if let Some(i) = names.iter().position(|m| *m == rms_name) {
                    let rel = if metric.starts_with("band_") {
                        BAND_FLOOR
                    } else {
                        CHANNEL_FLOOR
                    };
                    return (rel * reference[i].abs()).max(ABS_FLOOR);
                }
            }
            ABS_FLOOR
        })
        .collect()
}

/// Relative difference of every metric of `test` against `reference` (NaN where both are
/// NaN: not computed by either path; infinite where only one is NaN).
pub fn relative_differences(names: &[String], test: &[f64], reference: &[f64]) -> Vec<f64> {
    let fl = floors(names, reference);
    test.iter()
        .zip(reference)
        .zip(&fl)
        .map(|((&g, &c), &f)| match (g.is_nan(), c.is_nan()) {
            (true, true) => f64::NAN,
            (false, false) if g == c => 0.0,
            (false, false) => (g - c).abs() / c.abs().max(f),
            _ => f64::INFINITY,
        })
        .collect()
}

/// Element-wise maximum of `acc` and `new` (NaN entries of `new` are skipped).
pub fn fold_max(acc: &mut [f64], new: &[f64]) {
    for (a, &n) in acc.iter_mut().zip(new) {
        if !n.is_nan() && (a.is_nan() || n > *a) {
            *a = n;
        }
    }
}
