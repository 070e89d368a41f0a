//! The optimiser's SVG charts: convergence (every feasible candidate's in-sample objective
//! and the best so far, by generation) and an ε-constraint front (out-of-sample objective
//! with its interval against the stepped limit, each point labelled with its tyre load;
//! infeasible points hollow).

use std::path::Path;

use plotters::prelude::*;

use crate::error::Result;
use crate::plot_style::{colour, draw_legend, plot_error};

fn span(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = v
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
            (a.min(x), b.max(x))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(hi.abs() * 0.02).max(1e-9);
    (lo - pad, hi + pad)
}

/// Convergence: `points` (generation, objective) of feasible candidates, `best` the best so
/// far per generation (NaN until one is feasible).
pub fn convergence(
    path: &Path,
    y_label: &str,
    points: &[(usize, f64)],
    best: &[f64],
) -> Result<()> {
    let e = plot_error(path);
    let g = best.len().max(1) as f64;
    let (lo, hi) = span(points.iter().map(|p| p.1).chain(best.iter().copied()));
    let root = SVGBackend::new(path, (760, 440)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption("Convergence (in-sample)", ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(-0.5..g - 0.5, lo..hi)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc("generation")
        .y_desc(y_label)
        .draw()
        .map_err(&e)?;
    let c0 = colour(5);
    chart
        .draw_series(
            points
                .iter()
                .map(|&(g, y)| Circle::new((g as f64, y), 3, c0.filled())),
        )
        .map_err(&e)?
        .label("feasible candidates (estimates)")
        .legend(move |(x, y)| Circle::new((x + 9, y), 3, c0.filled()));
    let c1 = colour(1);
    let line: Vec<(f64, f64)> = best
        .iter()
        .enumerate()
        .filter(|(_, v)| v.is_finite())
        .map(|(g, &v)| (g as f64, v))
        .collect();
    chart
        .draw_series(LineSeries::new(line, c1.stroke_width(2)))
        .map_err(&e)?
        .label("best so far")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c1.stroke_width(2)));
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}

/// One front point on the chart.
#[derive(Clone, Debug, PartialEq)]
pub struct FrontMark {
    /// The stepped limit (x).
    pub limit: f64,
    /// Out-of-sample objective.
    pub value: f64,
    /// Its interval.
    pub lower: f64,
    /// Its interval.
    pub upper: f64,
    /// Label next to the point (tyre load).
    pub label: String,
    /// Every constraint holds out of sample: a filled marker; otherwise a hollow one.
    pub feasible: bool,
}

/// A front: objective against the stepped limit, with the passive car's objective as a line;
/// feasible points filled, infeasible ones (the least-infeasible candidate, or a best that
/// fails out of sample) hollow.
pub fn front(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    pts: &[FrontMark],
    passive: Option<f64>,
) -> Result<()> {
    let e = plot_error(path);
    let (xlo, xhi) = span(pts.iter().map(|p| p.limit));
    let (ylo, yhi) = span(
        pts.iter()
            .flat_map(|p| [p.value, p.lower, p.upper])
            .chain(passive),
    );
    let root = SVGBackend::new(path, (760, 440)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(xlo..xhi, ylo..yhi)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(&e)?;
    let shown: Vec<&FrontMark> = pts.iter().filter(|p| p.value.is_finite()).collect();
    let c = colour(0);
    let ci = colour(3);
    chart
        .draw_series(shown.iter().map(|p| {
            PathElement::new(
                vec![(p.limit, p.lower.max(ylo)), (p.limit, p.upper.min(yhi))],
                if p.feasible { c } else { ci }.stroke_width(2),
            )
        }))
        .map_err(&e)?;
    if shown.iter().any(|p| p.feasible) {
        chart
            .draw_series(
                shown
                    .iter()
                    .filter(|p| p.feasible)
                    .map(|p| Circle::new((p.limit, p.value), 4, c.filled())),
            )
            .map_err(&e)?
            .label("feasible: best design, out of sample (interval)")
            .legend(move |(x, y)| Circle::new((x + 9, y), 4, c.filled()));
    }
    if shown.iter().any(|p| !p.feasible) {
        chart
            .draw_series(
                shown
                    .iter()
                    .filter(|p| !p.feasible)
                    .map(|p| Circle::new((p.limit, p.value), 5, ci.stroke_width(2))),
            )
            .map_err(&e)?
            .label("infeasible (hollow): least-infeasible design, out of sample")
            .legend(move |(x, y)| Circle::new((x + 9, y), 5, ci.stroke_width(2)));
    }
    chart
        .draw_series(
            shown
                .iter()
                .map(|p| Text::new(p.label.clone(), (p.limit, p.value), ("sans-serif", 12))),
        )
        .map_err(&e)?;
    if let Some(pv) = passive {
        let cp = colour(1);
        chart
            .draw_series(LineSeries::new(
                vec![(xlo, pv), (xhi, pv)],
                cp.stroke_width(2),
            ))
            .map_err(&e)?
            .label("passive car, out of sample")
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], cp.stroke_width(2)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}
