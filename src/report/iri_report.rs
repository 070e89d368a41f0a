//! The road-roughness section of a sweep report that varies the road (C or ISO 8608
//! classes): the International Roughness Index of the roads driven, per C level, and a
//! chart of IRI against C (IRI ∝ √C for one spectrum shape, so a line on log-log axes).

use std::fmt::Write as _;
use std::path::Path;

use plotters::prelude::*;

use crate::error::Result;
use crate::plot_style::{colour, draw_legend, plot_error};
use crate::sim::metric_names;
use crate::stats;
use crate::sweep::number::fmt;
use crate::sweep::output::Derived;
use crate::sweep::table::Record;

macro_rules! w {
    ($s:expr, $($t:tt)*) => { writeln!($s, $($t)*).expect("write to String") };
}

/// Writes the section (nothing unless C is swept). IRI is a road property, so the first
/// scenario's instances stand for all (every scenario drives the same roads).
pub fn iri_section(s: &mut String, d: &Derived, plots_dir: &Path) -> Result<()> {
    if !d.plan.dims.iter().any(|x| x == "c") || d.plan.scenarios.is_empty() {
        return Ok(());
    }
    let names = metric_names();
    let col = |m: &str| names.iter().position(|n| n == m).expect("road column");
    let (kl, kr) = (col("road.iri_left"), col("road.iri_right"));
    let first = &d.plan.scenarios[0].name;
    let rs: Vec<&Record> = d
        .records
        .iter()
        .filter(|r| &r.scenario == first && r.metrics.is_some())
        .collect();
    // Levels of C in order of first appearance, sorted by C.
    let mut levels: Vec<(f64, String)> = Vec::new();
    for r in &rs {
        if !levels.iter().any(|(c, _)| *c == r.c) {
            levels.push((r.c, r.class.clone()));
        }
    }
    levels.sort_by(|a, b| a.0.total_cmp(&b.0));
    w!(s, "\n## Road roughness (IRI)\n");
    w!(s, "International Roughness Index of the roads driven (golden car at 80 km/h, 250 mm moving average, 11 m lead-in; over the distance each instance drives, without the ramp-in), in m/km, from the `{first}` scenario's instances (the other scenarios drive the same roads).\n");
    let pts = |k: usize| -> Vec<(f64, f64)> {
        rs.iter()
            .filter_map(|r| Some((r.c, r.metrics.as_ref()?[k])))
            .collect()
    };
    if levels.len() <= 24 {
        w!(s, "| road | C (m³) | n | IRI left, median (m/km) | IRI right, median (m/km) | IRI both tracks, 5 % (m/km) | IRI both tracks, 95 % (m/km) |\n|---|---|---|---|---|---|---|");
        for (c, class) in &levels {
            let of = |k: usize| -> Vec<f64> {
                let mut v: Vec<f64> = rs
                    .iter()
                    .filter(|r| r.c == *c)
                    .filter_map(|r| r.metrics.as_ref().map(|m| m[k]))
                    .collect();
                v.sort_by(f64::total_cmp);
                v
            };
            let (l, r) = (of(kl), of(kr));
            let mut both: Vec<f64> = l.iter().chain(&r).copied().collect();
            both.sort_by(f64::total_cmp);
            let q = |v: &[f64], p: f64| stats::quantile_sorted(v, p).unwrap_or(f64::NAN);
            w!(
                s,
                "| {} | {} | {} | {} | {} | {} | {} |",
                if class.is_empty() { "–" } else { class },
                fmt(*c),
                l.len(),
                fmt(q(&l, 0.5)),
                fmt(q(&r, 0.5)),
                fmt(q(&both, 0.05)),
                fmt(q(&both, 0.95))
            );
        }
    }
    let file = "iri_vs_c.svg";
    scatter_loglog(
        &plots_dir.join(file),
        "IRI of the roads driven against the unevenness C",
        "C (m³)",
        "IRI (m/km)",
        &[("left track", pts(kl)), ("right track", pts(kr))],
    )?;
    w!(s, "\n![IRI against C](plots/{file})");
    Ok(())
}

/// A log-log scatter chart (non-positive values are left out).
fn scatter_loglog(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[(&str, Vec<(f64, f64)>)],
) -> Result<()> {
    let ok = |p: &&(f64, f64)| p.0 > 0.0 && p.1 > 0.0 && p.0.is_finite() && p.1.is_finite();
    let all: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|(_, v)| v.iter().filter(ok).copied())
        .collect();
    if all.is_empty() {
        return Ok(());
    }
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in &all {
        (x0, x1, y0, y1) = (x0.min(x), x1.max(x), y0.min(y), y1.max(y));
    }
    let root = SVGBackend::new(path, (800, 480)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d(
            ((x0 / 1.5)..(x1 * 1.5)).log_scale(),
            ((y0 / 1.3)..(y1 * 1.3)).log_scale(),
        )
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .x_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(plot_error(path))?;
    for (k, (name, v)) in series.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series(
                v.iter()
                    .filter(ok)
                    .map(|&(x, y)| Circle::new((x, y), 3, c.filled())),
            )
            .map_err(plot_error(path))?
            .label(*name)
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperLeft).map_err(plot_error(path))?;
    root.present().map_err(plot_error(path))?;
    Ok(())
}
