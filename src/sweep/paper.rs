//! The seed paper's comparison: Fig. 4 (1/3-octave spectra of the 11 segments against the
//! fatigue-decreased-proficiency boundaries) and its exposure-hour statements, side by
//! side with the sweep's allowed hours and their spread across roads.

use std::fmt::Write as _;
use std::path::Path;

use super::output::Derived;
use super::plots;
use super::report::fmt;
use super::summary::{of_scenario, segments};
use crate::config::ControllerKind;
use crate::error::Result;
use crate::sim::metric_names;
use crate::sim::metrics::BAND_LABELS;
use crate::stats;

macro_rules! w {
    ($s:expr, $($t:tt)*) => { writeln!($s, $($t)*).expect("write to String") };
}

/// Flat (4–8 Hz) FDP boundary values, (exposure h, rms m/s²), of the older ISO 2631
/// (`shared/spec/iso2631.md`).
const FDP_FLAT: [(f64, f64); 9] = [
    (1.0 / 60.0, 2.80),
    (16.0 / 60.0, 2.12),
    (25.0 / 60.0, 1.80),
    (1.0, 1.18),
    (2.5, 0.71),
    (4.0, 0.53),
    (8.0, 0.315),
    (16.0, 0.212),
    (24.0, 0.14),
];

/// The FDP boundary, m/s² rms, of the 1/3-octave band at `f_hz` for `hours` of exposure:
/// the flat value (log–log interpolated between the tabulated times) times the shape
/// (4/f)^½ below 4 Hz, 1 from 4 to 8 Hz, f/8 above.
///
/// The sweep's own allowances (`{segment}.fdp_hours`) come from the backends' ISO module;
/// this function only draws the boundary curves of the figure. It follows the same spec
/// (`shared/spec/iso2631.md`) and should be replaced by the `iso2631` module's boundary
/// once that is merged, so that the figure and the metrics cannot drift apart.
pub fn fdp_boundary(f_hz: f64, hours: f64) -> f64 {
    let h = hours.clamp(FDP_FLAT[0].0, FDP_FLAT[FDP_FLAT.len() - 1].0);
    let k = FDP_FLAT
        .windows(2)
        .position(|w| h <= w[1].0)
        .unwrap_or(FDP_FLAT.len() - 2);
    let ((h0, a0), (h1, a1)) = (FDP_FLAT[k], FDP_FLAT[k + 1]);
    let t = (h / h0).ln() / (h1 / h0).ln();
    let flat = (a0.ln() + t * (a1 / a0).ln()).exp();
    let shape = if f_hz < 4.0 {
        (4.0 / f_hz).sqrt()
    } else if f_hz <= 8.0 {
        1.0
    } else {
        f_hz / 8.0
    };
    flat * shape
}

/// The paper's statements (section 5): allowed exposure without symptoms, hours, per
/// segment: (passive, controlled), each (lower, upper).
pub fn paper_hours(segment: &str) -> ((f64, f64), (f64, f64)) {
    const OVER_12: (f64, f64) = (12.0, f64::INFINITY);
    match segment {
        "pelvis" => ((0.0, 4.0), (6.0, 12.0)),
        "lumbar_spine" => ((4.0, 6.0), (6.0, 12.0)),
        "head" | "neck" | "thoracic_spine" | "abdomen" => ((4.0, 6.0), OVER_12),
        _ => ((6.0, 12.0), OVER_12),
    }
}

fn range_text((a, b): (f64, f64)) -> String {
    if b.is_infinite() {
        format!("> {a} h")
    } else if a == 0.0 {
        format!("≤ {b} h")
    } else {
        format!("{a}–{b} h")
    }
}

/// Above this an allowance is shown as "> 24 h": the boundary is tabulated only to 24 h.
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
    if x > HOURS_CAP {
        "> 24".into()
    } else {
        fmt(x)
    }
}

/// Writes the paper section and its two figures.
pub fn paper_section(s: &mut String, d: &Derived, plots_dir: &Path) -> Result<()> {
    let names = metric_names();
    let col = |m: &str| names.iter().position(|n| n == m).expect("known metric");
    let bands: Vec<f64> = BAND_LABELS
        .iter()
        .map(|l| l.parse().expect("numeric label"))
        .collect();
    let per = |scenario: &str, k: usize| -> Vec<f64> {
        of_scenario(d.records, scenario)
            .iter()
            .filter_map(|r| r.metrics.as_ref().map(|m| m[k]))
            .filter(|x| !x.is_nan())
            .collect()
    };
    w!(s, "\n## Comparison with the paper\n");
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
                (
                    format!("{h} h"),
                    bands.iter().map(|&f| fdp_boundary(f, h)).collect(),
                )
            })
            .collect();
    plots::spectra(
        &plots_dir.join("fig4_spectra.svg"),
        &bands,
        &panels,
        &curves,
    )?;
    w!(s, "![Fig. 4](plots/fig4_spectra.svg)\n");
    w!(s, "Lines: median band rms over the roads; dots: 5 % and 95 %. Grey: FDP boundaries for the exposure times given (an instance's allowed hours for a segment are set by the band closest to its boundary).\n");

    w!(s, "### Allowed exposure per segment\n");
    let passive = d
        .plan
        .scenarios
        .iter()
        .find(|x| x.kind == ControllerKind::Passive);
    let smc = d
        .plan
        .scenarios
        .iter()
        .find(|x| x.kind == ControllerKind::SlidingMode);
    w!(s, "Allowed hours by the FDP boundary (`{{segment}}.fdp_hours`): median [5 %, 95 %] across roads, and the share of roads on which the allowance falls inside the paper's statement.\n");
    w!(s, "| segment | paper, passive | sweep, passive | share in paper's range | paper, controlled | sweep, controlled | share in paper's range |\n|---|---|---|---|---|---|---|");
    let mut cats = Vec::new();
    let mut series: Vec<(String, Vec<[f64; 3]>)> = Vec::new();
    for sc in [passive, smc].into_iter().flatten() {
        series.push((sc.name.clone(), Vec::new()));
    }
    let mut reference = vec![Vec::new(); series.len()];
    for seg in &segs {
        let (pp, pc) = paper_hours(seg);
        let k = col(&format!("{seg}.fdp_hours"));
        let mut cells = Vec::new();
        let mut si = 0;
        for (sc, paper) in [(passive, pp), (smc, pc)] {
            cells.push(range_text(paper));
            match sc {
                Some(sc) => {
                    let v = per(&sc.name, k);
                    let q = quantiles_capped(v.clone());
                    let inside = v.iter().filter(|&&x| x > paper.0 && x <= paper.1).count();
                    cells.push(format!(
                        "{} [{}, {}]",
                        hours(q[1]),
                        hours(q[0]),
                        hours(q[2])
                    ));
                    cells.push(if v.is_empty() {
                        "–".into()
                    } else {
                        format!(
                            "{} ({}/{})",
                            fmt(inside as f64 / v.len() as f64),
                            inside,
                            v.len()
                        )
                    });
                    series[si].1.push(q);
                    si += 1;
                }
                None => cells.extend(["no such scenario".to_string(), "–".to_string()]),
            }
        }
        w!(s, "| {seg} | {} |", cells.join(" | "));
        cats.push(seg.replace('_', " "));
        let mut r = 0;
        for (sc, paper) in [(passive, pp), (smc, pc)] {
            if sc.is_some() {
                reference[r].push(Some((paper.0.max(0.05), paper.1)));
                r += 1;
            }
        }
    }
    plots::ranges(
        &plots_dir.join("fdp_hours.svg"),
        "Allowed exposure (FDP): 5–50–95 % across roads; light bands: the paper's statements",
        "hours",
        &cats,
        &series,
        &reference,
    )?;
    w!(s, "\n![allowed hours](plots/fdp_hours.svg)\n");
    w!(s, "The paper states one number per segment from one road realisation; the sweep's spread shows how much of that statement is the particular road.");
    Ok(())
}
