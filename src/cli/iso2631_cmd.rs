//! `ridesweep iso2631 FILE`: ISO 2631 evaluation of a CSV of accelerations (column `t` in s,
//! one or more acceleration columns in m/s²), streamed record by record. Prints a table, or
//! with `--json` one JSON object.

use crate::iso2631::assess::{comfort_label, fdp_allowed_exposure, FdpCriterion, FdpRange};
use crate::iso2631::csv_eval::{evaluate_csv_columns, CsvEvaluation};
use crate::iso2631::{
    health_zone, health_zone_vdv, motion_sickness_percent, AssessmentLimits, BasicMethodValidity,
    HealthZone, Weighting, BAND_LABELS, NUM_BANDS,
};
use anyhow::Context;
use serde::ser::SerializeMap;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of the `iso2631` subcommand.
#[derive(Debug, Clone, clap::Args)]
pub struct Iso2631Args {
    /// CSV file: a header row, a column `t` (s, uniform steps) and acceleration columns (m/s²).
    pub file: PathBuf,
    /// Frequency weighting for a_w, VDV, MTVV, peak: wk (z, seated), wd (x, y), wc, we, wj, wb,
    /// wf. MSDV always uses Wf.
    #[arg(long, default_value = "wk")]
    pub weighting: Weighting,
    /// Daily exposure the record stands for, as a number with unit h, min or s ("8h", "30min",
    /// "90s"). Scales VDV and MSDV to the day and sets the health zone bounds. Default 8h, the
    /// ISO 2631-1 reference day.
    #[arg(long, default_value = "8h", value_parser = parse_duration_s)]
    pub exposure: f64,
    /// Print one JSON object instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Start of the evaluated part on the `t` axis, s (default 0): earlier rows only settle the
    /// filters, discarding a start transient.
    #[arg(long, default_value_t = 0.0)]
    pub start: f64,
    /// TOML file overriding assessment thresholds (keys of `AssessmentLimits`, e.g.
    /// `health_lower_8h_ms2 = 0.43`; default: the built-in values, as in the `[assessment.limits]`
    /// section a config's manifest lists).
    #[arg(long)]
    pub limits: Option<PathBuf>,
    /// Evaluate only these columns (comma-separated header names, e.g. `seat,head`).
    /// Default: every column in m/s² — a header without a unit counts as one; a column whose
    /// header gives another unit (`tyre_force_1 [N]`, as `simulate` writes) is skipped.
    #[arg(long, value_delimiter = ',')]
    pub columns: Vec<String>,
}

/// Parses "8h", "30min", "90s", "1.5 h" into seconds (positive, at most a day: the
/// exposure is a daily one).
pub fn parse_duration_s(text: &str) -> Result<f64, String> {
    let t = text.trim();
    // The unit is the trailing letters, so that an exponent (`1e3h`) stays in the number.
    let num = t.trim_end_matches(|c: char| c.is_ascii_alphabetic());
    if num.len() == t.len() {
        return Err(format!("`{text}`: give a unit, h, min or s (e.g. 8h)"));
    }
    let (num, unit) = t.split_at(num.len());
    if num.trim().is_empty() {
        return Err(format!(
            "`{text}`: no number before the unit (give a finite number of h, min or s, e.g. 8h)"
        ));
    }
    let value: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("`{text}`: `{}` is not a number", num.trim()))?;
    // `1e400` parses to inf and `nan` to NaN: neither is a duration.
    if !value.is_finite() {
        return Err(format!(
            "`{text}`: `{}` is not a finite number (a daily exposure is at most 24 h)",
            num.trim()
        ));
    }
    let scale = match unit.trim() {
        "h" => 3600.0,
        "min" => 60.0,
        "s" => 1.0,
        u => return Err(format!("`{text}`: unknown unit `{u}` (use h, min or s)")),
    };
    let s = value * scale;
    // Below a second no exposure is a working day's (and 1e-300 h would print 300 digits).
    if !(s.is_finite() && s >= 1.0) {
        Err(format!(
            "`{text}`: a daily exposure must be at least 1 s and at most 24 h, got {} s",
            crate::config::bounds::show(s)
        ))
    } else if s > 24.0 * 3600.0 {
        Err(format!(
            "`{text}`: a daily exposure is at most 24 h (got {} h)",
            crate::config::bounds::show(s / 3600.0)
        ))
    } else {
        Ok(s)
    }
}

/// One-third-octave band rms keyed by nominal centre ("1", "1.25", … "80"), serialised as a
/// JSON object in band order.
#[derive(Clone, Debug, PartialEq)]
pub struct BandMap(pub [f64; NUM_BANDS]);

impl Serialize for BandMap {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(NUM_BANDS))?;
        for (label, v) in BAND_LABELS.iter().zip(self.0) {
            map.serialize_entry(label, &v)?;
        }
        map.end()
    }
}

/// Per-channel report; field units as in `ChannelMetrics`.
#[derive(Clone, Debug, Serialize)]
pub struct ChannelReport {
    pub name: String,
    pub weighting: Weighting,
    /// Unweighted rms, m/s².
    pub rms: f64,
    /// Weighted rms, m/s².
    pub a_w: f64,
    /// VDV of the record, m/s^1.75.
    pub vdv: f64,
    /// MTVV, m/s².
    pub mtvv: f64,
    /// MSDV (Wf) of the record, m/s^1.5.
    pub msdv: f64,
    pub crest_factor: f64,
    /// Peak |a_w|, m/s².
    pub peak: f64,
    /// Annex C comfort category (or two, where the scale overlaps).
    pub comfort: String,
    /// Health caution zone of k·a_w for the daily exposure (eq. B.1 by default).
    pub health_zone: HealthZone,
    /// k·VDV scaled to the daily exposure, (T_exp/T)^¼, m/s^1.75.
    pub vdv_daily: f64,
    /// Zone of `vdv_daily` against 8.5 / 17 m/s^1.75.
    pub health_zone_vdv: HealthZone,
    /// K_m·MSDV scaled to the exposure, (T_exp/T)^½: % who may vomit (meaningful for z).
    pub motion_sickness_percent: f64,
    /// Allowed exposure by the older ISO 2631 fatigue-decreased proficiency boundary, h, from
    /// the unweighted band spectrum; the boundary is the z-axis one, so for x/y channels this
    /// is not the standard's figure.
    pub fdp_allowed_hours: f64,
    /// Nominal centre of the band that limits it, Hz.
    pub fdp_limiting_band_hz: Option<f64>,
    /// Whether `fdp_allowed_hours` was clamped to the table (1 min … 24 h).
    pub fdp_range: FdpRange,
    /// The ISO 2631-1 checks of whether a_w alone is enough.
    pub basic_method: BasicMethodValidity,
    /// One-third-octave band rms of the unweighted signal, m/s².
    pub bands: BandMap,
}

/// The whole report (what `--json` prints).
#[derive(Clone, Debug, Serialize)]
pub struct Iso2631Report {
    pub file: PathBuf,
    pub channels: Vec<ChannelReport>,
    /// Sampling rate used, Hz (least-squares fit of `t` over the whole file).
    pub sample_rate_hz: f64,
    /// Evaluated duration, s.
    pub duration_s: f64,
    /// Daily exposure used for the assessments, h.
    pub exposure_h: f64,
    /// Columns not evaluated, each as `name (why)`: a unit other than m/s², or not asked for.
    pub skipped_columns: Vec<String>,
}

impl Iso2631Report {
    /// The EU Directive 2002/44/EC figures of every channel (`--json`'s
    /// `eu_directive_2002_44`): k = 1.4 on the horizontal (Wd) channels, 1.0 on the others.
    pub fn eu_directive(&self) -> Vec<crate::iso2631::exposure::EuChannel> {
        use crate::iso2631::exposure::{eu_channels, K_XY, K_Z};
        let k = |w: Weighting| if w == Weighting::Wd { K_XY } else { K_Z };
        eu_channels(
            self.channels
                .iter()
                .map(|c| (c.name.clone(), c.a_w, c.vdv, k(c.weighting))),
            self.duration_s,
            self.exposure_h,
        )
    }
}

/// Runs the command: evaluates, then prints the tables or the JSON to stdout.
pub fn run(args: &Iso2631Args) -> anyhow::Result<()> {
    let report = evaluate(args)?;
    // As `run` warns of a short evaluation window: MTVV's 1 s running window and the 1 Hz
    // band need at least 1 s of record.
    if report.duration_s < 1.0 {
        eprintln!(
            "WARNING: {}: only {:.3} s evaluated: MTVV's 1 s running window and the 1 Hz band \
             are not resolved (give a record of at least 1 s)",
            args.file.display(),
            report.duration_s
        );
    }
    let eu = report.eu_directive();
    let text = if args.json {
        let mut v = serde_json::to_value(&report)?;
        v["eu_directive_2002_44"] = serde_json::to_value(&eu)?;
        serde_json::to_string_pretty(&v)? + "\n"
    } else {
        render_text(&report) + &crate::iso2631::exposure::eu_table(&eu, report.exposure_h)
    };
    // A failed write is an error, not a panic; the boundary ends a closed pipe quietly.
    let mut out = std::io::stdout().lock();
    std::io::Write::write_all(&mut out, text.as_bytes())
        .and_then(|()| std::io::Write::flush(&mut out))
        .context("writing to standard output")?;
    Ok(())
}

/// Evaluates the file and assesses every channel (no printing).
pub fn evaluate(args: &Iso2631Args) -> anyhow::Result<Iso2631Report> {
    let limits = match &args.limits {
        Some(path) => {
            // Errors name the limits file, the key and its line, as a config's do.
            let text = std::fs::read_to_string(path).map_err(|e| crate::Error::io(path, e))?;
            let limits: AssessmentLimits = toml::from_str(&text)
                .map_err(|e| crate::config::load::toml_error(&text, path, e))?;
            limits.validate().map_err(|e| match e {
                crate::Error::InvalidParameter { key, message } => {
                    let key = key.strip_prefix("iso2631.limits.").unwrap_or(&key);
                    crate::Error::Config {
                        file: path.clone(),
                        line: crate::config::key_line(&text, key),
                        key: key.to_string(),
                        message,
                    }
                }
                other => other,
            })?;
            limits
        }
        None => AssessmentLimits::default(),
    };
    let eval = evaluate_csv_columns(&args.file, args.weighting, args.start, &args.columns)?;
    Ok(assess(&args.file, &eval, args.exposure, &limits))
}

/// Assesses evaluated channels for a daily exposure of `exposure_s` seconds.
pub fn assess(
    file: &std::path::Path,
    eval: &CsvEvaluation,
    exposure_s: f64,
    limits: &AssessmentLimits,
) -> Iso2631Report {
    let exposure_h = exposure_s / 3600.0;
    let duration_s = eval.duration_s();
    // x and y (Wd) carry k = 1.4 for health; everything else is treated as z.
    let k = if eval.weighting == Weighting::Wd {
        limits.health_k_xy
    } else {
        limits.health_k_z
    };
    let channels = eval
        .channels
        .iter()
        .map(|c| {
            let m = &c.metrics;
            let ratio = exposure_s / duration_s;
            let vdv_daily = k * m.vdv * ratio.powf(0.25);
            let fdp = fdp_allowed_exposure(
                &m.band_rms,
                FdpCriterion::FatigueDecreasedProficiency,
                limits,
            );
            ChannelReport {
                name: c.name.clone(),
                weighting: eval.weighting,
                rms: m.rms,
                a_w: m.a_w,
                vdv: m.vdv,
                mtvv: m.mtvv,
                msdv: m.msdv,
                crest_factor: m.crest_factor,
                peak: m.peak,
                comfort: comfort_label(m.a_w, limits),
                health_zone: health_zone(k * m.a_w, exposure_h, limits),
                vdv_daily,
                health_zone_vdv: health_zone_vdv(vdv_daily, limits),
                motion_sickness_percent: motion_sickness_percent(m.msdv * ratio.sqrt(), limits),
                fdp_allowed_hours: fdp.allowed_hours,
                fdp_limiting_band_hz: fdp.limiting_band_hz,
                fdp_range: fdp.range,
                basic_method: BasicMethodValidity::new(
                    m.a_w, m.peak, m.mtvv, m.vdv, duration_s, limits,
                ),
                bands: BandMap(m.band_rms),
            }
        })
        .collect();
    Iso2631Report {
        file: file.to_path_buf(),
        channels,
        sample_rate_hz: eval.sample_rate_hz,
        duration_s,
        exposure_h,
        skipped_columns: eval
            .skipped
            .iter()
            .map(|c| format!("{} ({})", c.name, c.reason))
            .collect(),
    }
}

fn zone_name(z: HealthZone) -> &'static str {
    match z {
        HealthZone::Below => "below",
        HealthZone::Inside => "inside",
        HealthZone::Above => "above",
    }
}

/// The human-readable tables.
pub fn render_text(r: &Iso2631Report) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: {:.6} Hz (fitted over the whole file), {:.3} s evaluated, daily exposure {} h",
        r.file.display(),
        r.sample_rate_hz,
        r.duration_s,
        r.exposure_h
    );
    if !r.skipped_columns.is_empty() {
        let _ = writeln!(s, "not evaluated: {}", r.skipped_columns.join(", "));
    }
    metrics_table(&mut s, r);
    basic_method_notes(&mut s, r);
    band_table(&mut s, r);
    s
}

/// The metrics per channel, one row each, and a line on the units.
fn metrics_table(s: &mut String, r: &Iso2631Report) {
    let _ = writeln!(
        s,
        "{:<16} {:>3} {:>9} {:>9} {:>9} {:>9} {:>9} {:>6} {:>9} {:>7} {:>7} {:>8}  comfort",
        "channel",
        "W",
        "rms",
        "a_w",
        "VDV",
        "MTVV",
        "MSDV",
        "crest",
        "peak",
        "health",
        "VDVzone",
        "FDP h"
    );
    for c in &r.channels {
        let fdp = match c.fdp_range {
            FdpRange::Within => format!("{:.3}", c.fdp_allowed_hours),
            FdpRange::BelowShortest => format!("<{:.3}", c.fdp_allowed_hours),
            FdpRange::AboveLongest => format!(">{:.0}", c.fdp_allowed_hours),
        };
        let _ = writeln!(
            s,
            "{:<16} {:>3} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>9.4} {:>6.2} {:>9.4} {:>7} {:>7} {:>8}  {}",
            c.name,
            c.weighting.name(),
            c.rms,
            c.a_w,
            c.vdv,
            c.mtvv,
            c.msdv,
            c.crest_factor,
            c.peak,
            zone_name(c.health_zone),
            zone_name(c.health_zone_vdv),
            fdp,
            c.comfort
        );
    }
    let _ = writeln!(
        s,
        "units: m/s² (rms, a_w, MTVV, peak), m/s^1.75 (VDV), m/s^1.5 (MSDV, Wf), - (crest, a \
         ratio); FDP h = allowed exposure, h, by the older ISO 2631 fatigue-decreased \
         proficiency boundary"
    );
}

/// Where the basic rms method is not enough for a channel (and why), and which band limits its FDP.
fn basic_method_notes(s: &mut String, r: &Iso2631Report) {
    for c in &r.channels {
        let b = &c.basic_method;
        let mut why = Vec::new();
        if b.crest_factor_exceeded {
            why.push(format!("crest factor {:.2}", b.crest_factor));
        }
        if b.mtvv_ratio_exceeded {
            why.push(format!("MTVV/a_w {:.2}", b.mtvv_ratio));
        }
        if b.vdv_ratio_exceeded {
            why.push(format!("VDV/(a_w T^¼) {:.2}", b.vdv_ratio));
        }
        if !why.is_empty() {
            let _ = writeln!(
                s,
                "note: {}: {} — the basic rms method is not enough; use VDV and MTVV",
                c.name,
                why.join(", ")
            );
        }
        if let Some(f) = c.fdp_limiting_band_hz {
            let _ = writeln!(s, "{}: FDP limited by the {f} Hz band", c.name);
        }
    }
}

/// The unweighted one-third-octave band rms of every channel, one row per band.
fn band_table(s: &mut String, r: &Iso2631Report) {
    let _ = writeln!(s, "\none-third-octave band rms, unweighted, m/s²:");
    let _ = write!(s, "{:>8}", "band Hz");
    for c in &r.channels {
        let _ = write!(s, " {:>12}", c.name);
    }
    s.push('\n');
    for (i, label) in BAND_LABELS.iter().enumerate() {
        let _ = write!(s, "{label:>8}");
        for c in &r.channels {
            let _ = write!(s, " {:>12.5}", c.bands.0[i]);
        }
        s.push('\n');
    }
}
