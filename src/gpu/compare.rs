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
//! - the regime columns (`sim::regime`), measured against what they are about: the
//!   smallest tyre load against the corner's static load (near lift-off it is the
//!   difference of two numbers of the static load's size); shares of time against the whole
//!   window (floor 1: an absolute difference of shares); lift-off counts against
//!   [`COUNT_FLOOR`] (one lift-off more or less at a contact kink reads 1e-3); the longest
//!   airborne interval against 1 s; stop forces against [`FORCE_FLOOR`];
//! - everything else (seat assessments, corner quantities): [`ABS_FLOOR`] in the metric's
//!   unit (actuator forces of passive instances are exactly 0 on both paths).

/// Floor of channel metrics, relative to the channel's unweighted rms.
pub const CHANNEL_FLOOR: f64 = 1e-3;
/// Absolute floor of the other metrics (their SI unit).
pub const ABS_FLOOR: f64 = 1e-9;

/// Floor of lift-off counts: one lift-off more or less reads 1e-3.
pub const COUNT_FLOOR: f64 = 1000.0;
/// Floor of bump-stop forces, N.
pub const FORCE_FLOOR: f64 = 100.0;

/// The floor of regime column `name` (`sim::regime`), if it is one.
fn regime_floor(name: &str, names: &[String], reference: &[f64]) -> Option<f64> {
    let value_of = |n: &str| {
        names
            .iter()
            .position(|m| m == n)
            .map(|i| reference[i].abs())
    };
    let (head, last) = name.rsplit_once('.')?;
    let floor = match last {
        "min" if head.starts_with("tyre_load_") => value_of(&format!("{head}.static"))?,
        "min_tyre_load" => (1..=4)
            .filter_map(|c| value_of(&format!("tyre_load_{c}.static")))
            .fold(0.0, f64::max),
        "share" | "airborne_share_max" | "stop_share_max" => 1.0,
        "liftoffs" | "liftoffs_max" => COUNT_FLOOR,
        "longest_s" | "longest_airborne_s" => 1.0,
        "peak_force" | "stop_peak_force" => FORCE_FLOOR,
        _ => return None,
    };
    Some(floor.max(ABS_FLOOR))
}

/// Per-metric floors for one instance, from the reference (CPU) metric values.
pub fn floors(names: &[String], reference: &[f64]) -> Vec<f64> {
    names
        .iter()
        .map(|n| {
            if let Some(f) = regime_floor(n, names, reference) {
                return f;
            }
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
