//! Comparing the metrics of two paths (GPU f32 against CPU f64), shared by `validate` and
//! the tests.
//!
//! The relative difference of metric k is |g − c| / max(|c|, floor_k). The floor keeps
//! metrics near zero from dividing by (almost) zero:
//! - channel metrics (`{channel}.*`, bands included): [`CHANNEL_FLOOR`] × the channel's
//!   unweighted rms (CPU). The 50–80 Hz one-third-octave bands of the occupant segments hold
//!   1e-4–1e-6 of the channel's rms; there f32 rounding of the state (even with the
//!   occupant chain in relative coordinates, see `codegen`) is of the size of the content
//!   (pure relative differences up to 8e-3 seen), while every rms agrees to 1e-5. Such
//!   bands are far below any ISO 2631 boundary; measured against 1e-3 of the channel's rms
//!   their differences are ≤ 1.1e-4.
//! - everything else (seat assessments, corner quantities): [`ABS_FLOOR`] in the metric's
//!   unit (actuator forces of passive instances are exactly 0 on both paths).

/// Floor of channel metrics, relative to the channel's unweighted rms.
pub const CHANNEL_FLOOR: f64 = 1e-3;
/// Absolute floor of the other metrics (their SI unit).
pub const ABS_FLOOR: f64 = 1e-9;

/// Per-metric floors for one instance, from the reference (CPU) metric values.
pub fn floors(names: &[String], reference: &[f64]) -> Vec<f64> {
    names
        .iter()
        .map(|n| {
            if let Some((ch, _)) = n.split_once('.') {
                let rms_name = format!("{ch}.rms");
                if let Some(i) = names.iter().position(|m| *m == rms_name) {
                    return (CHANNEL_FLOOR * reference[i].abs()).max(ABS_FLOOR);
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
