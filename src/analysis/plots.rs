//! SVG charts of the frequency-domain results (plotters, SVG backend only): one titled
//! chart per file, log-log axes labelled with units.

use std::path::Path;

use plotters::prelude::*;

use crate::error::{Error, Result};

/// One curve: legend name and (x, y) points; non-positive or non-finite y are skipped
/// (a log axis cannot show them).
pub struct Series<'a> {
    /// Legend entry.
    pub name: &'a str,
    /// Points (x, y).
    pub points: Vec<(f64, f64)>,
}

use crate::plot_style::{colour, draw_legend, plot_error};

/// Draws a log-log line chart of `series` into the SVG file `path`.
pub fn loglog_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<()> {
    let ok = |&(x, y): &(f64, f64)| x > 0.0 && y > 0.0 && x.is_finite() && y.is_finite();
    let pts = || {
        series
            .iter()
            .flat_map(|s| s.points.iter().filter(|p| ok(p)))
    };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, 0.0f64, f64::INFINITY, 0.0f64);
    for &(x, y) in pts() {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if x0.partial_cmp(&x1) != Some(std::cmp::Ordering::Less) {
        return Err(Error::Other(format!(
            "{}: nothing positive to plot",
            path.display()
        )));
    }
    // Whole decades on x: plotters' log-axis labels crowd on a range ending mid-decade.
    let (x0, x1) = (
        10f64.powf(x0.log10().floor()),
        10f64.powf(x1.log10().ceil()),
    );
    // Keep at most 8 decades below the top, so a deep notch does not squash the curves.
    y0 = y0.max(y1 * 1e-8);
    if y0.partial_cmp(&y1) != Some(std::cmp::Ordering::Less) {
        y0 = y1 / 10.0;
    }
    let root = SVGBackend::new(path, (900, 600)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d((x0..x1).log_scale(), (y0 * 0.8..y1 * 1.25).log_scale())
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .y_label_formatter(&|v| format!("{v:.0e}"))
        .draw()
        .map_err(plot_error(path))?;
    for (k, s) in series.iter().enumerate() {
        let colour = colour(k);
        chart
            .draw_series(LineSeries::new(
                s.points.iter().copied().filter(|p| ok(p) && p.1 >= y0),
                colour.stroke_width(2),
            ))
            .map_err(plot_error(path))?
            .label(s.name)
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(plot_error(path))?;
    root.present().map_err(plot_error(path))?;
    Ok(())
}

/// Draws a line chart with linear axes (e.g. time histories) into the SVG file `path`.
pub fn line_chart(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
) -> Result<()> {
    let finite = |p: &&(f64, f64)| p.0.is_finite() && p.1.is_finite();
    let pts: Vec<(f64, f64)> = series
        .iter()
        .flat_map(|s| s.points.iter().filter(finite).copied())
        .collect();
    let fold = |f: fn(f64, f64) -> f64, init: f64, sel: fn(&(f64, f64)) -> f64| {
        pts.iter().map(sel).fold(init, f)
    };
    let (x0, x1) = (
        fold(f64::min, f64::INFINITY, |p| p.0),
        fold(f64::max, f64::NEG_INFINITY, |p| p.0),
    );
    let (y0, y1) = (
        fold(f64::min, f64::INFINITY, |p| p.1),
        fold(f64::max, f64::NEG_INFINITY, |p| p.1),
    );
    if x0.partial_cmp(&x1) != Some(std::cmp::Ordering::Less) {
        return Err(Error::Other(format!("{}: nothing to plot", path.display())));
    }
    let pad = if y1 > y0 {
        0.05 * (y1 - y0)
    } else {
        y0.abs().max(1e-12)
    };
    let root = SVGBackend::new(path, (900, 420)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, (y0 - pad)..(y1 + pad))
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(plot_error(path))?;
    for (k, s) in series.iter().enumerate() {
        let c = colour(k);
        chart
            .draw_series(LineSeries::new(
                s.points.iter().filter(finite).copied(),
                c.stroke_width(1),
            ))
            .map_err(plot_error(path))?
            .label(s.name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(2)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::MiddleRight).map_err(plot_error(path))?;
    root.present().map_err(plot_error(path))?;
    Ok(())
}
