//! The optimiser's SVG charts: convergence (every feasible candidate's in-sample objective
//! and the best so far, by generation) and an ε-constraint front (out-of-sample objective
//! with its interval against the stepped limit, each point labelled with its tyre load).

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

/// One front point: limit, out-of-sample objective [lower, upper], its label (tyre load).
pub type FrontPoint = (f64, f64, f64, f64, String);

/// A front: objective against the stepped limit, with the passive car's objective as a line.
pub fn front(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    pts: &[FrontPoint],
    passive: Option<f64>,
) -> Result<()> {
    let e = plot_error(path);
    let (xlo, xhi) = span(pts.iter().map(|p| p.0));
    let (ylo, yhi) = span(
        pts.iter()
            .flat_map(|p| [p.1, p.2, p.3])
            .chain(passive.into_iter()),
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
    let c = colour(0);
    chart
        .draw_series(pts.iter().filter(|p| p.1.is_finite()).map(|p| {
            PathElement::new(
                vec![(p.0, p.2.max(ylo)), (p.0, p.3.min(yhi))],
                c.stroke_width(2),
            )
        }))
        .map_err(&e)?;
    chart
        .draw_series(
            pts.iter()
                .filter(|p| p.1.is_finite())
                .map(|p| Circle::new((p.0, p.1), 4, c.filled())),
        )
        .map_err(&e)?
        .label("best design, out of sample (interval)")
        .legend(move |(x, y)| Circle::new((x + 9, y), 3, c.filled()));
    chart
        .draw_series(
            pts.iter()
                .filter(|p| p.1.is_finite())
                .map(|p| Text::new(p.4.clone(), (p.0, p.1), ("sans-serif", 12))),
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
