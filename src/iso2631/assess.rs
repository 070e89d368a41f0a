//! Judging the metrics: the older ISO 2631 fatigue-decreased proficiency (FDP) boundary, the
//! ISO 2631-1 health guidance caution zone, the comfort scale, motion sickness, and the
//! validity of the basic (rms) method.
//!
//! Every number marked "from memory" or "figure reading" in `shared/spec/iso2631.md` is a
//! field of [`AssessmentLimits`], with its unit and source in the field's doc; a config file
//! can override any of them (`[iso2631.limits]`-style TOML table, unknown keys rejected).

use super::bands::{BAND_NOMINAL_HZ, NUM_BANDS};
use crate::{Error, Result};
use serde::{Deserialize, Serialize};

/// Overridable assessment thresholds. Defaults are the values of `shared/spec/iso2631.md`.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields, default)]
pub struct AssessmentLimits {
    /// Exposure durations of the FDP table, hours, ascending. Default 1 min, 16 min, 25 min,
    /// 1 h, 2.5 h, 4 h, 8 h, 16 h, 24 h: the durations of the 1978/1985 standard (from memory).
    pub fdp_durations_h: Vec<f64>,
    /// FDP boundary in the flat 4–8 Hz range at each duration, m/s² rms (z axis). Default
    /// 2.80, 2.12, 1.80, 1.18, 0.71, 0.53, 0.315, 0.212, 0.14 (spec, from memory).
    pub fdp_flat_ms2: Vec<f64>,
    /// Round the shaped (outside 4–8 Hz) FDP values to the R40 preferred numbers, as the
    /// standard's table does. Default true: this reproduces the remembered 8 h column
    /// (1 Hz 0.63, 2 Hz 0.45, 16 Hz 0.63, 80 Hz 3.15) and 24 h column.
    pub fdp_round_preferred: bool,
    /// Exposure limit = this × the FDP boundary. Default 2 (spec).
    pub fdp_exposure_limit_factor: f64,
    /// Reduced-comfort boundary = FDP boundary ÷ this. Default 3.15 (spec).
    pub fdp_reduced_comfort_divisor: f64,
    /// Lower bound of the ISO 2631-1 Annex B caution zone at 8 h, m/s² (a_w·k). Default 0.43
    /// (figure reading of Fig. B.1).
    pub health_lower_8h_ms2: f64,
    /// Upper bound of the caution zone at 8 h, m/s². Default 0.86 (figure reading of Fig. B.1).
    pub health_upper_8h_ms2: f64,
    /// Exponent of T in the zone bounds: a·T^e = const. Default 0.5 (eq. B.1); 0.25 gives
    /// eq. B.2.
    pub health_time_exponent: f64,
    /// VDV caution zone lower bound, m/s^1.75. Default 8.5 (ISO 2631-1 Annex B).
    pub health_vdv_lower: f64,
    /// VDV caution zone upper bound, m/s^1.75. Default 17 (ISO 2631-1 Annex B).
    pub health_vdv_upper: f64,
    /// Health multiplying factor k for x and y (Wd), dimensionless. Default 1.4 (ISO 2631-1).
    pub health_k_xy: f64,
    /// Health multiplying factor k for z, dimensionless. Default 1 (ISO 2631-1).
    pub health_k_z: f64,
    /// Comfort scale (Annex C), `[lower, upper]` of each category in m/s², from "not
    /// uncomfortable" to "extremely uncomfortable"; they overlap on purpose. Default
    /// `[0, 0.315], [0.315, 0.63], [0.5, 1], [0.8, 1.6], [1.25, 2.5], [2, ∞]` (from memory).
    pub comfort_ranges_ms2: [[f64; 2]; 6],
    /// Motion sickness constant K_m, % per m/s^1.5: percentage who may vomit = K_m·MSDV_z.
    /// Default 1/3 for a mixed adult population (Annex D, from memory).
    pub motion_sickness_km: f64,
    /// Crest factor above which the basic method is not enough. Default 9 (ISO 2631-1 6.2.1).
    pub crest_factor_max: f64,
    /// MTVV/a_w above which additional methods are advised. Default 1.5 (from memory).
    pub mtvv_ratio_max: f64,
    /// VDV/(a_w T^¼) above which additional methods are advised. Default 1.75 (from memory).
    pub vdv_ratio_max: f64,
}

impl Default for AssessmentLimits {
    fn default() -> Self {
        AssessmentLimits {
            fdp_durations_h: vec![
                1.0 / 60.0,
                16.0 / 60.0,
                25.0 / 60.0,
                1.0,
                2.5,
                4.0,
                8.0,
                16.0,
                24.0,
            ],
            fdp_flat_ms2: vec![2.80, 2.12, 1.80, 1.18, 0.71, 0.53, 0.315, 0.212, 0.14],
            fdp_round_preferred: true,
            fdp_exposure_limit_factor: 2.0,
            fdp_reduced_comfort_divisor: 3.15,
            health_lower_8h_ms2: 0.43,
            health_upper_8h_ms2: 0.86,
            health_time_exponent: 0.5,
            health_vdv_lower: 8.5,
            health_vdv_upper: 17.0,
            health_k_xy: 1.4,
            health_k_z: 1.0,
            comfort_ranges_ms2: [
                [0.0, 0.315],
                [0.315, 0.63],
                [0.5, 1.0],
                [0.8, 1.6],
                [1.25, 2.5],
                [2.0, f64::INFINITY],
            ],
            motion_sickness_km: 1.0 / 3.0,
            crest_factor_max: 9.0,
            mtvv_ratio_max: 1.5,
            vdv_ratio_max: 1.75,
        }
    }
}

impl AssessmentLimits {
    /// Reads limits from a TOML string (all keys optional; unknown keys are an error).
    pub fn from_toml(text: &str) -> Result<Self> {
        let limits: AssessmentLimits = toml::from_str(text).map_err(|e| Error::Config {
            file: "<assessment limits>".into(),
            key: String::new(),
            line: None,
            message: e.to_string(),
        })?;
        limits.validate()?;
        Ok(limits)
    }

    /// Checks the FDP table (same lengths, ≥ 2 rows, durations ascending, boundaries
    /// positive and falling) and that the other thresholds are positive.
    pub fn validate(&self) -> Result<()> {
        self.validate_fdp_table()?;
        self.validate_thresholds()?;
        self.validate_comfort_ranges()
    }

    /// The FDP table: as many durations as boundaries (≥ 2), finite, durations positive and
    /// ascending, boundaries positive and falling.
    fn validate_fdp_table(&self) -> Result<()> {
        let (d, a) = (&self.fdp_durations_h, &self.fdp_flat_ms2);
        if d.len() != a.len() || d.len() < 2 {
            return limit_error(
                "fdp_durations_h",
                "needs ≥ 2 entries, as many as fdp_flat_ms2",
            );
        }
        if d.iter().any(|v| !v.is_finite()) || a.iter().any(|v| !v.is_finite()) {
            return limit_error(
                "fdp_durations_h",
                "the FDP table's durations (h) and boundaries (m/s²) must be finite numbers",
            );
        }
        if d.windows(2).any(|w| !(w[0] > 0.0 && w[1] > w[0])) {
            return limit_error(
                "fdp_durations_h",
                "durations must be positive and ascending",
            );
        }
        if a.windows(2).any(|w| !(w[1] > 0.0 && w[1] < w[0])) {
            return limit_error(
                "fdp_flat_ms2",
                "boundaries must be positive and fall with duration",
            );
        }
        Ok(())
    }

    /// The other thresholds positive, each upper health bound at or above its lower one.
    fn validate_thresholds(&self) -> Result<()> {
        let positive = [
            ("fdp_exposure_limit_factor", self.fdp_exposure_limit_factor),
            (
                "fdp_reduced_comfort_divisor",
                self.fdp_reduced_comfort_divisor,
            ),
            ("health_lower_8h_ms2", self.health_lower_8h_ms2),
            ("health_upper_8h_ms2", self.health_upper_8h_ms2),
            ("health_time_exponent", self.health_time_exponent),
            ("health_vdv_lower", self.health_vdv_lower),
            ("health_vdv_upper", self.health_vdv_upper),
            ("health_k_xy", self.health_k_xy),
            ("health_k_z", self.health_k_z),
            ("motion_sickness_km", self.motion_sickness_km),
            ("crest_factor_max", self.crest_factor_max),
            ("mtvv_ratio_max", self.mtvv_ratio_max),
            ("vdv_ratio_max", self.vdv_ratio_max),
        ];
        for (key, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return limit_error(key, "must be a positive number");
            }
        }
        if self.health_upper_8h_ms2 < self.health_lower_8h_ms2
            || self.health_vdv_upper < self.health_vdv_lower
        {
            return limit_error("health_upper_8h_ms2", "upper bound below lower bound");
        }
        Ok(())
    }

    /// The comfort ranges: each well formed, and ascending.
    fn validate_comfort_ranges(&self) -> Result<()> {
        // Each comfort range [lo, hi] m/s²: lo finite and ≥ 0, hi above it (the last may be
        // open, inf), and the ranges ascending, or a_w would fall in none or in two.
        let r = &self.comfort_ranges_ms2;
        let range_ok = |[lo, hi]: [f64; 2]| lo.is_finite() && lo >= 0.0 && hi > lo;
        if let Some(i) = r.iter().position(|&x| !range_ok(x)) {
            return Err(Error::param(
                "iso2631.limits.comfort_ranges_ms2",
                format!(
                    "range {} is [{}, {}] m/s²: each needs a finite lower end ≥ 0 and an upper \
                     end above it",
                    i + 1,
                    r[i][0],
                    r[i][1]
                ),
            ));
        }
        if let Some(i) = r
            .windows(2)
            .position(|w| !(w[1][0] > w[0][0] && w[1][1] > w[0][1]))
        {
            return Err(Error::param(
                "iso2631.limits.comfort_ranges_ms2",
                format!(
                    "ranges {} and {} descend ([{}, {}] then [{}, {}] m/s²): give them in \
                     ascending order",
                    i + 1,
                    i + 2,
                    r[i][0],
                    r[i][1],
                    r[i + 1][0],
                    r[i + 1][1]
                ),
            ));
        }
        Ok(())
    }
}

/// The error of a bad `iso2631.limits.{key}`.
fn limit_error(key: &str, msg: &str) -> Result<()> {
    Err(Error::param(format!("iso2631.limits.{key}"), msg))
}

// ---------------------------------------------------------------------------------------------
// (a) Fatigue-decreased proficiency boundary (ISO 2631:1978/1985, z axis).

/// Which boundary of the older standard.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FdpCriterion {
    /// The fatigue-decreased proficiency boundary itself.
    FatigueDecreasedProficiency,
    /// Exposure limit (health): FDP × [`AssessmentLimits::fdp_exposure_limit_factor`].
    ExposureLimit,
    /// Reduced comfort: FDP ÷ [`AssessmentLimits::fdp_reduced_comfort_divisor`].
    ReducedComfort,
}

/// Where the allowed exposure fell relative to the table's durations.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FdpRange {
    /// Within the tabulated durations (log–log interpolated).
    Within,
    /// Even the shortest duration's boundary is exceeded: the time is clamped to it.
    BelowShortest,
    /// Below the longest duration's boundary in every band: clamped to it (allowed ≥ 24 h).
    AboveLongest,
}

/// Allowed exposure for a band spectrum.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FdpResult {
    /// Allowed exposure, hours, clamped to the table's range (see `range`).
    pub allowed_hours: f64,
    /// Index of the band that limits it (0 = 1 Hz); `None` for an all-zero spectrum.
    pub limiting_band: Option<usize>,
    /// Nominal centre of the limiting band, Hz.
    pub limiting_band_hz: Option<f64>,
    /// Whether the time was interpolated or clamped.
    pub range: FdpRange,
}

/// R40 preferred-number mantissas (ISO 3), used to round the FDP table.
const R40: [f64; 40] = [
    1.00, 1.06, 1.12, 1.18, 1.25, 1.32, 1.40, 1.50, 1.60, 1.70, 1.80, 1.90, 2.00, 2.12, 2.24, 2.36,
    2.50, 2.65, 2.80, 3.00, 3.15, 3.35, 3.55, 3.75, 4.00, 4.25, 4.50, 4.75, 5.00, 5.30, 5.60, 6.00,
    6.30, 6.70, 7.10, 7.50, 8.00, 8.50, 9.00, 9.50,
];

/// `v` (> 0) rounded to the nearest R40 preferred number, nearest on a log scale.
fn round_r40(v: f64) -> f64 {
    let k = (40.0 * v.log10()).round();
    let decade = (k / 40.0).floor();
    let idx = (k - 40.0 * decade) as usize;
    R40[idx.min(39)] * 10f64.powf(decade)
}

/// Shape factor of the boundary at nominal band centre `f_hz` relative to its 4–8 Hz value:
/// (4/f)^½ below 4 Hz, 1 from 4 to 8 Hz, f/8 above 8 Hz.
pub fn fdp_shape(f_hz: f64) -> f64 {
    if f_hz < 4.0 {
        (4.0 / f_hz).sqrt()
    } else if f_hz <= 8.0 {
        1.0
    } else {
        f_hz / 8.0
    }
}

/// The boundary of `criterion`, m/s² rms, for band `band` (0 = 1 Hz) at table row `row`
/// (index into [`AssessmentLimits::fdp_durations_h`]).
pub fn fdp_boundary(
    band: usize,
    row: usize,
    criterion: FdpCriterion,
    limits: &AssessmentLimits,
) -> f64 {
    let flat = limits.fdp_flat_ms2[row];
    let f = BAND_NOMINAL_HZ[band];
    let mut v = flat * fdp_shape(f);
    if limits.fdp_round_preferred && !(4.0..=8.0).contains(&f) {
        v = round_r40(v);
    }
    match criterion {
        FdpCriterion::FatigueDecreasedProficiency => v,
        FdpCriterion::ExposureLimit => v * limits.fdp_exposure_limit_factor,
        FdpCriterion::ReducedComfort => v / limits.fdp_reduced_comfort_divisor,
    }
}

/// Allowed exposure time (hours) for a one-third-octave spectrum of rms values `band_rms`
/// (m/s², bands 1–80 Hz, unweighted z acceleration): per band, the duration whose boundary
/// equals the band's rms, interpolated log–log between the table's durations; the shortest
/// over the bands, and the band that gives it. Outside the table the time is clamped to its
/// first/last duration and `range` says so. Bands with rms 0 never limit.
pub fn fdp_allowed_exposure(
    band_rms: &[f64; NUM_BANDS],
    criterion: FdpCriterion,
    limits: &AssessmentLimits,
) -> FdpResult {
    let durations = &limits.fdp_durations_h;
    let last = durations.len() - 1;
    let mut best: Option<(f64, usize, FdpRange)> = None;
    for (band, &a) in band_rms.iter().enumerate() {
        if a.is_nan() || a <= 0.0 {
            continue;
        }
        let boundary = |row| fdp_boundary(band, row, criterion, limits);
        let (t, range) = if a >= boundary(0) {
            (durations[0], FdpRange::BelowShortest)
        } else if a <= boundary(last) {
            (durations[last], FdpRange::AboveLongest)
        } else {
            // boundary(row) falls with row: find row with boundary(row) > a ≥ boundary(row+1).
            let row = (0..last)
                .find(|&r| a >= boundary(r + 1))
                .unwrap_or(last - 1);
            let (l0, l1) = (boundary(row).ln(), boundary(row + 1).ln());
            let (t0, t1) = (durations[row].ln(), durations[row + 1].ln());
            let frac = if l1 == l0 {
                1.0
            } else {
                (a.ln() - l0) / (l1 - l0)
            };
            ((t0 + frac * (t1 - t0)).exp(), FdpRange::Within)
        };
        if best.is_none_or(|(bt, _, _)| t < bt) {
            best = Some((t, band, range));
        }
    }
    match best {
        Some((t, band, range)) => FdpResult {
            allowed_hours: t,
            limiting_band: Some(band),
            limiting_band_hz: Some(BAND_NOMINAL_HZ[band]),
            range,
        },
        None => FdpResult {
            allowed_hours: durations[last],
            limiting_band: None,
            limiting_band_hz: None,
            range: FdpRange::AboveLongest,
        },
    }
}

/// How close a spectrum comes to the boundary of table row `row` (e.g. the last, 24 h):
/// max over bands of band rms / boundary. ≥ 1 means that duration is not allowed; unlike
/// the allowed time it keeps resolving spectra far below the longest duration's boundary,
/// where [`fdp_allowed_exposure`] is clamped.
pub fn fdp_boundary_ratio(
    band_rms: &[f64; NUM_BANDS],
    row: usize,
    criterion: FdpCriterion,
    limits: &AssessmentLimits,
) -> f64 {
    band_rms
        .iter()
        .enumerate()
        .filter(|(_, a)| a.is_finite())
        .map(|(band, a)| a / fdp_boundary(band, row, criterion, limits))
        .fold(0.0, f64::max)
}

// ---------------------------------------------------------------------------------------------
// (b) Health guidance caution zone (ISO 2631-1 Annex B).

/// Position relative to the health guidance caution zone.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HealthZone {
    /// Health effects not clearly documented or objectively observed.
    Below,
    /// Caution with respect to potential health risks.
    Inside,
    /// Health risks likely.
    Above,
}

/// Zone of a frequency-weighted rms `a_w_k` (m/s², already multiplied by the axis factor k)
/// for a daily exposure of `daily_exposure_h` hours: bounds
/// lower/upper(T) = bound(8 h)·(8/T)^e with e = [`AssessmentLimits::health_time_exponent`]
/// (0.5: eq. B.1, a_w T^½ = const). A value on a bound counts as inside.
pub fn health_zone(a_w_k: f64, daily_exposure_h: f64, limits: &AssessmentLimits) -> HealthZone {
    let scale = (8.0 / daily_exposure_h).powf(limits.health_time_exponent);
    classify(
        a_w_k,
        limits.health_lower_8h_ms2 * scale,
        limits.health_upper_8h_ms2 * scale,
    )
}

/// Zone of a daily vibration dose value (m/s^1.75, k applied) against the VDV bounds.
pub fn health_zone_vdv(vdv_daily: f64, limits: &AssessmentLimits) -> HealthZone {
    classify(vdv_daily, limits.health_vdv_lower, limits.health_vdv_upper)
}

fn classify(v: f64, lower: f64, upper: f64) -> HealthZone {
    if v < lower {
        HealthZone::Below
    } else if v <= upper {
        HealthZone::Inside
    } else {
        HealthZone::Above
    }
}

// ---------------------------------------------------------------------------------------------
// (c) Comfort (Annex C) and (d) motion sickness (Annex D).

/// The Annex C comfort labels, in the order of [`AssessmentLimits::comfort_ranges_ms2`].
pub const COMFORT_LABELS: [&str; 6] = [
    "not uncomfortable",
    "a little uncomfortable",
    "fairly uncomfortable",
    "uncomfortable",
    "very uncomfortable",
    "extremely uncomfortable",
];

/// The comfort categories whose range contains `a_w` (m/s², total value for comfort); one or
/// two, since the scale overlaps on purpose. Lower bound inclusive, upper exclusive.
pub fn comfort_categories(a_w: f64, limits: &AssessmentLimits) -> Vec<&'static str> {
    limits
        .comfort_ranges_ms2
        .iter()
        .zip(COMFORT_LABELS)
        .filter(|([lo, hi], _)| a_w >= *lo && a_w < *hi)
        .map(|(_, label)| label)
        .collect()
}

/// The comfort categories joined by " / " (e.g. "a little uncomfortable / fairly
/// uncomfortable" at 0.55 m/s²).
pub fn comfort_label(a_w: f64, limits: &AssessmentLimits) -> String {
    comfort_categories(a_w, limits).join(" / ")
}

/// Percentage of a mixed adult population who may vomit: K_m·MSDV_z (MSDV in m/s^1.5, over the
/// exposure).
pub fn motion_sickness_percent(msdv_z: f64, limits: &AssessmentLimits) -> f64 {
    limits.motion_sickness_km * msdv_z
}

// ---------------------------------------------------------------------------------------------
// (e) Validity of the basic evaluation method.

/// The ISO 2631-1 checks of whether a_w alone describes the vibration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct BasicMethodValidity {
    /// peak / a_w.
    pub crest_factor: f64,
    /// MTVV / a_w.
    pub mtvv_ratio: f64,
    /// VDV / (a_w T^¼), T the measurement duration in s.
    pub vdv_ratio: f64,
    /// Crest factor above [`AssessmentLimits::crest_factor_max`].
    pub crest_factor_exceeded: bool,
    /// MTVV ratio above [`AssessmentLimits::mtvv_ratio_max`].
    pub mtvv_ratio_exceeded: bool,
    /// VDV ratio above [`AssessmentLimits::vdv_ratio_max`].
    pub vdv_ratio_exceeded: bool,
}

impl BasicMethodValidity {
    /// The checks for a_w (m/s²), peak (m/s²), MTVV (m/s²), VDV (m/s^1.75) over `duration_s`.
    /// With a_w = 0 all ratios are 0 and nothing is exceeded.
    pub fn new(
        a_w: f64,
        peak: f64,
        mtvv: f64,
        vdv: f64,
        duration_s: f64,
        limits: &AssessmentLimits,
    ) -> Self {
        let ratio = |num: f64, den: f64| if den > 0.0 { num / den } else { 0.0 };
        let crest_factor = ratio(peak, a_w);
        let mtvv_ratio = ratio(mtvv, a_w);
        let vdv_ratio = ratio(vdv, a_w * duration_s.powf(0.25));
        BasicMethodValidity {
            crest_factor,
            mtvv_ratio,
            vdv_ratio,
            crest_factor_exceeded: crest_factor > limits.crest_factor_max,
            mtvv_ratio_exceeded: mtvv_ratio > limits.mtvv_ratio_max,
            vdv_ratio_exceeded: vdv_ratio > limits.vdv_ratio_max,
        }
    }

    /// True when no check is exceeded.
    pub fn basic_method_ok(&self) -> bool {
        !(self.crest_factor_exceeded || self.mtvv_ratio_exceeded || self.vdv_ratio_exceeded)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn r40_rounding() {
        assert!((round_r40(0.4455) - 0.45).abs() < 1e-12);
        assert!((round_r40(0.5635) - 0.56).abs() < 1e-12);
        assert!((round_r40(3.15) - 3.15).abs() < 1e-12);
        assert!((round_r40(0.2214) - 0.224).abs() < 1e-12);
    }
}
