//! SVG charts of the biodynamic responses: log frequency axis, linear response axis, the
//! model's curves in colour and the reference curves in black (plotters, SVG backend).

use std::path::Path;

use plotters::prelude::*;

use crate::error::Result;
use crate::plot_style::{colour, draw_legend, plot_error};

/// One curve; `reference` draws it thin and black (a published mean, not the model).
pub struct Curve<'a> {
    /// Legend entry.
    pub name: &'a str,
    /// Points (f in Hz, value).
    pub points: Vec<(f64, f64)>,
    /// Whether this is a reference curve.
    pub reference: bool,
}

/// Labels a log-axis tick only at 1, 2 and 5 × 10ⁿ (plotters ticks every integer multiple,
/// and those labels collide towards the top of each decade).
fn one_two_five(x: &f64) -> String {
    let m = x / 10f64.powf(x.log10().floor());
    if [1.0, 2.0, 5.0, 10.0].iter().any(|t| (m - t).abs() < 0.02) {
        let s = format!("{x:.1}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        String::new()
    }
}

/// Draws `curves` over 0.5–20 Hz on a log frequency axis with a linear y axis.
pub fn semilog_chart(path: &Path, title: &str, y_label: &str, curves: &[Curve]) -> Result<()> {
    let finite = |p: &&(f64, f64)| p.0 > 0.0 && p.0.is_finite() && p.1.is_finite();
    let ys: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.points.iter().filter(finite).map(|p| p.1))
        .collect();
    let (mut y0, mut y1) = ys.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &y| {
        (a.0.min(y), a.1.max(y))
    });
    if !(y0.is_finite() && y1.is_finite()) {
        y0 = 0.0;
        y1 = 1.0;
    }
    if y0 > 0.0 && y0 < 0.5 * y1 {
        y0 = 0.0;
    }
    let pad = 0.05 * (y1 - y0).max(1e-9);
    let root = SVGBackend::new(path, (900, 560)).into_drawing_area();
    root.fill(&WHITE).map_err(plot_error(path))?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(70)
        .build_cartesian_2d((0.5f64..20.0).log_scale(), (y0 - pad)..(y1 + pad))
        .map_err(plot_error(path))?;
    chart
        .configure_mesh()
        .x_desc("frequency (Hz)")
        .y_desc(y_label)
        .x_label_formatter(&one_two_five)
        .draw()
        .map_err(plot_error(path))?;
    let mut k = 0;
    for c in curves {
        let style = if c.reference {
            BLACK.stroke_width(1)
        } else {
            k += 1;
            colour(k - 1).stroke_width(2)
        };
        chart
            .draw_series(LineSeries::new(
                c.points.iter().filter(finite).copied(),
                style,
            ))
            .map_err(plot_error(path))?
            .label(c.name)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], style));
    }
    draw_legend(&mut chart, SeriesLabelPosition::UpperRight).map_err(plot_error(path))?;
    root.present().map_err(plot_error(path))?;
    Ok(())
}
