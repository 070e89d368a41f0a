//! The seed paper's comparison: Fig. 4 (1/3-octave spectra of the 11 segments against the
//! fatigue-decreased-proficiency boundaries) and its exposure-hour statements, side by
//! side with the sweep's allowed hours and their spread across roads.

use std::fmt::Write as _;
use std::path::Path;

use super::paper_statements::{paper_hours, range_text};
use super::plots;
use crate::config::ControllerKind;
use crate::error::Result;
use crate::iso2631::assess::fdp_boundary;
use crate::iso2631::{AssessmentLimits, FdpCriterion};
use crate::sim::metric_names;
use crate::sim::metrics::BAND_LABELS;
use crate::stats;
use crate::sweep::number::fmt;
use crate::sweep::output::Derived;
use crate::sweep::summary::{of_scenario, segments};

macro_rules! w {
    ($s:expr, $($t:tt)*) => { writeln!($s, $($t)*).expect("write to String") };
}

/// The FDP boundary, m/s² rms, of band `band` (0 = 1 Hz) for `hours` of exposure, from
/// the ISO module's table (`iso2631::assess::fdp_boundary`, the one the backends' allowed
/// hours come from, so that figure and metrics cannot drift apart): at a tabulated
/// duration its row, between two rows log–log interpolated, outside the table clamped.
pub fn fdp_boundary_at(band: usize, hours: f64, limits: &AssessmentLimits) -> f64 {
    let d = &limits.fdp_durations_h;
    let at = |row| fdp_boundary(band, row, FdpCriterion::FatigueDecreasedProficiency, limits);
    if hours <= d[0] {
        return at(0);
    }
    let last = d.len() - 1;
    if hours >= d[last] {
        return at(last);
    }
    let row = (0..last).find(|&r| hours <= d[r + 1]).unwrap_or(last - 1);
    let t = (hours / d[row]).ln() / (d[row + 1] / d[row]).ln();
    (at(row).ln() + t * (at(row + 1) / at(row)).ln()).exp()
}

/// From this on an allowance is shown as "≥ 24 h": the boundary is tabulated only to 24 h.
const HOURS_CAP: f64 = 24.0;

/// 5 %, 50 %, 95 % of values that may include +∞ (capped just above 24 h first, so the
/// interpolation between two infinities cannot give NaN).
fn quantiles_capped(mut v: Vec<f64>) -> [f64; 3] {
    if v.is_empty() {
        return [f64::NAN; 3];
    }
    for x in v.iter_mut() {
        *x = x.min(HOURS_CAP * 10.0);
    }
    v.sort_by(f64::total_cmp);
    [0.05, 0.5, 0.95].map(|p| stats::quantile_sorted(&v, p).unwrap_or(f64::NAN))
}

fn hours(x: f64) -> String {
    // The ISO module clamps allowances to the table's longest duration (24 h).
    if x >= HOURS_CAP {
        "≥ 24".into()
    } else {
        fmt(x)
    }
}

/// Writes the paper section and its two figures.
pub fn paper_section(s: &mut String, d: &Derived, plots_dir: &Path) -> Result<()> {
    w!(s, "\n## Comparison with the paper\n");
    fig4_section(s, d, plots_dir)?;
    hours_section(s, d, plots_dir)?;
    if let Some(dir) = super::companion::companion_dir(d) {
        super::paper_hours::hours_table(s, d, &dir);
    }
    Ok(())
}

/// Metric `k` of a scenario's non-diverged instances, NaN left out.
fn values_of(d: &Derived, scenario: &str, k: usize) -> Vec<f64> {
    of_scenario(&d.records, scenario)
        .iter()
        .filter_map(|r| r.metrics.as_ref().map(|m| m[k]))
        .filter(|x| !x.is_nan())
        .collect()
}

/// The paper's Fig. 4 redrawn over the roads: band spectra against the FDP boundaries.
fn fig4_section(s: &mut String, d: &Derived, plots_dir: &Path) -> Result<()> {
    let names = metric_names();
    let col = |m: &str| names.iter().position(|n| n == m).expect("known metric");
    let bands: Vec<f64> = BAND_LABELS
        .iter()
        .map(|l| l.parse().expect("numeric label"))
        .collect();
    let per = |scenario: &str, k: usize| values_of(d, scenario, k);
    w!(
        s,
        "### Fig. 4: 1/3-octave spectra against the fatigue-decreased-proficiency boundary\n"
    );
    let segs = segments();
    let panels: Vec<plots::SpectrumPanel> = segs
        .iter()
        .map(|seg| {
            let series = d
                .plan
                .scenarios
                .iter()
                .map(|sc| {
                    let q: Vec<[f64; 3]> = BAND_LABELS
                        .iter()
                        .map(|b| quantiles_capped(per(&sc.name, col(&format!("{seg}.band_{b}")))))
                        .collect();
                    let pick = |j: usize| q.iter().map(|x| x[j]).collect::<Vec<f64>>();
                    (sc.name.clone(), [pick(0), pick(1), pick(2)])
                })
                .collect();
            (seg.replace('_', " "), series)
        })
        .collect();
    let curves: Vec<(String, Vec<f64>)> =
        d.sw.report
            .fdp_curves_h
            .iter()
            .map(|&h| {
                let limits = &d.cfg.assessment.limits;
                let curve = (0..bands.len()).map(|b| fdp_boundary_at(b, h, limits));
                (format!("{h} h"), curve.collect())
            })
            .collect();
    crate::sweep::fsio::write_atomic_with(&plots_dir.join("fig4_spectra.svg"), |tmp| {
        plots::spectra(tmp, &bands, &panels, &curves)
    })?;
    w!(s, "![Fig. 4](plots/fig4_spectra.svg)\n");
    w!(s, "Lines: median band rms over the roads; dots: 5 % and 95 %. Grey: FDP boundaries for the exposure times given (an instance's allowed hours for a segment are set by the band closest to its boundary).\n");

    Ok(())
}

/// The allowed hours per segment against the paper's statements, and their chart.
fn hours_section(s: &mut String, d: &Derived, plots_dir: &Path) -> Result<()> {
    let names = metric_names();
    let col = |m: &str| names.iter().position(|n| n == m).expect("known metric");
    let per = |scenario: &str, k: usize| values_of(d, scenario, k);
    let segs = segments();
    w!(s, "### Allowed exposure per segment\n");
    // Every scenario, each against the paper's statement for its kind of suspension.
    let scen: Vec<_> = d.plan.scenarios.iter().collect();
    let paper_of = |kind: ControllerKind, seg: &str| {
        let (passive, controlled) = paper_hours(seg);
        if kind == ControllerKind::Passive {
            passive
        } else {
            controlled
        }
    };
    w!(s, "Allowed hours by the FDP boundary (`{{segment}}.fdp_hours`): median [5 %, 95 %] across roads, and the share of roads on which the allowance falls inside the paper's statement (its passive statement for passive scenarios, its controlled one for sliding-mode scenarios).\n");
    let mut head = String::from("| segment |");
    for sc in &scen {
        let _ = write!(
            head,
            " paper ({0}) | sweep, {0} (h) | share in paper's range (-) |",
            sc.name
        );
    }
    w!(s, "{head}\n|---|{}", "---|---|---|".repeat(scen.len()));
    let mut cats = Vec::new();
    let mut series: Vec<(String, Vec<[f64; 3]>)> = scen
        .iter()
        .map(|sc| (sc.name.clone(), Vec::new()))
        .collect();
    let mut reference = vec![Vec::new(); scen.len()];
    for seg in &segs {
        let k = col(&format!("{seg}.fdp_hours"));
        let mut cells = Vec::new();
        for (si, sc) in scen.iter().enumerate() {
            let paper = paper_of(sc.kind, seg);
            let v = per(&sc.name, k);
            let q = quantiles_capped(v.clone());
            let inside = v.iter().filter(|&&x| x > paper.0 && x <= paper.1).count();
            cells.push(range_text(paper));
            cells.push(format!(
                "{} [{}, {}]",
                hours(q[1]),
                hours(q[0]),
                hours(q[2])
            ));
            cells.push(if v.is_empty() {
                "–".into()
            } else {
                let share = fmt(inside as f64 / v.len() as f64);
                format!("{share} ({inside}/{})", v.len())
            });
            series[si].1.push(q);
            reference[si].push(Some((paper.0.max(0.05), paper.1)));
        }
        w!(s, "| {seg} | {} |", cells.join(" | "));
        cats.push(seg.replace('_', " "));
    }
    crate::sweep::fsio::write_atomic_with(&plots_dir.join("fdp_hours.svg"), |tmp| {
        plots::ranges(
            tmp,
            "Allowed exposure (FDP): 5–50–95 % across roads; light bands: the paper's statements",
            "hours",
            &cats,
            &series,
            &reference,
        )
    })?;
    w!(s, "\n![allowed hours](plots/fdp_hours.svg)\n");
    w!(s, "The paper states one number per segment from one road realisation; the sweep's spread shows how much of that statement is the particular road.");
    Ok(())
}
