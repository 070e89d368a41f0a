//! SVG figures of the report (plotters' SVG backend: text stays text, no fonts needed).

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::error::Result;

use crate::plot_style::{colour, draw_legend, plot_error as err};

fn finite_range(vs: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = vs
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if lo > hi {
        None
    } else if lo == hi {
        Some((
            lo - 0.5 * lo.abs().max(1e-12),
            hi + 0.5 * hi.abs().max(1e-12),
        ))
    } else {
        Some((lo, hi))
    }
}

/// Overlaid histograms (outlines, 30 common bins) of several samples.
pub fn histograms(
    path: &Path,
    title: &str,
    x_label: &str,
    series: &[(String, Vec<f64>)],
) -> Result<()> {
    let e = err(path);
    // No finite value at all (every instance diverged, or an empty shard): an empty chart
    // that says so, so the report's link is never dangling and the folder's writer, which
    // renames what this writes, always finds a file.
    let (title, (lo, hi)) = match finite_range(series.iter().flat_map(|(_, v)| v.iter().copied())) {
        Some(r) => (title.to_string(), r),
        None => (format!("{title}: no finite values"), (0.0, 1.0)),
    };
    let title = title.as_str();
    let bins = 30usize;
    let w = (hi - lo) / bins as f64;
    let counts: Vec<Vec<usize>> = series
        .iter()
        .map(|(_, v)| {
            let mut c = vec![0; bins];
            for &x in v.iter().filter(|x| x.is_finite()) {
                c[(((x - lo) / w) as usize).min(bins - 1)] += 1;
            }
            c
        })
        .collect();
    let top = counts.iter().flatten().copied().max().unwrap_or(1).max(1) as f64 * 1.1;
    let root = SVGBackend::new(path, (760, 440)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(lo..hi, 0.0..top)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc(x_label)
        .y_desc("instances")
        .draw()
        .map_err(&e)?;
    for (s, ((name, _), c)) in series.iter().zip(&counts).enumerate() {
        let mut pts = vec![(lo, 0.0)];
        for (b, &n) in c.iter().enumerate() {
            let x0 = lo + b as f64 * w;
            pts.push((x0, n as f64));
            pts.push((x0 + w, n as f64));
        }
        pts.push((hi, 0.0));
        let col = colour(s);
        chart
            .draw_series(LineSeries::new(pts, col.stroke_width(2)))
            .map_err(&e)?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
    }
    draw_legend(&mut chart, SeriesLabelPosition::MiddleRight).map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}

/// A grouped bar chart: one group per category, one bar per series, optional
/// [lower, upper] whiskers.
pub type BarSeries = (String, Vec<f64>, Option<Vec<[f64; 2]>>);

/// Grouped bars with whiskers, e.g. Sobol' indices with their bootstrap intervals.
pub fn bars(
    path: &Path,
    title: &str,
    y_label: &str,
    categories: &[String],
    series: &[BarSeries],
) -> Result<()> {
    let e = err(path);
    let vals = series.iter().flat_map(|(_, v, ci)| {
        v.iter()
            .copied()
            .chain(ci.iter().flatten().flat_map(|c| c.iter().copied()))
    });
    let (lo, hi) = finite_range(vals.chain([0.0])).unwrap_or((0.0, 1.0));
    let pad = 0.08 * (hi - lo);
    let n = categories.len().max(1);
    let root = SVGBackend::new(path, (160 + 90 * n as u32, 440)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let cats = categories.to_vec();
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(50)
        .build_cartesian_2d(0.0..n as f64, (lo - pad)..(hi + pad))
        .map_err(&e)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .disable_x_mesh()
        .x_labels(0)
        .y_desc(y_label)
        .draw()
        .map_err(&e)?;
    let k = series.len().max(1) as f64;
    let bw = 0.8 / k;
    for (s, (name, v, ci)) in series.iter().enumerate() {
        let col = colour(s);
        let x0 = |i: usize| i as f64 + 0.1 + s as f64 * bw;
        chart
            .draw_series(
                v.iter()
                    .enumerate()
                    .filter(|(_, y)| y.is_finite())
                    .map(|(i, &y)| {
                        Rectangle::new([(x0(i), 0.0), (x0(i) + bw * 0.9, y)], col.filled())
                    }),
            )
            .map_err(&e)?
            .label(name.as_str())
            .legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 12, y + 5)], col.filled()));
        if let Some(ci) = ci {
            chart
                .draw_series(ci.iter().enumerate().filter(|(_, c)| c[0].is_finite()).map(
                    |(i, c)| {
                        let xm = x0(i) + bw * 0.45;
                        PathElement::new(vec![(xm, c[0]), (xm, c[1])], BLACK.stroke_width(1))
                    },
                ))
                .map_err(&e)?;
        }
    }
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(0.0, 0.0), (n as f64, 0.0)],
            BLACK,
        )))
        .map_err(&e)?;
    // Category names under their groups (a float axis has no ticks at the centres).
    chart
        .draw_series(cats.iter().enumerate().map(|(i, c)| {
            Text::new(
                c.clone(),
                (i as f64 + 0.1, lo - 0.6 * pad),
                ("sans-serif", 13),
            )
        }))
        .map_err(&e)?;
    draw_legend(&mut chart, SeriesLabelPosition::MiddleRight).map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}

/// A heat map: `values[row][col]` over `cols` (x) and `rows` (y) labels, each cell
/// annotated with its value.
pub fn heatmap(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    cols: &[String],
    rows: &[String],
    values: &[Vec<f64>],
) -> Result<()> {
    let e = err(path);
    let (lo, hi) = finite_range(values.iter().flatten().copied()).unwrap_or((0.0, 1.0));
    let (nc, nr) = (cols.len().max(1), rows.len().max(1));
    let root =
        SVGBackend::new(path, (140 + 90 * nc as u32, 120 + 50 * nr as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let (cl, rl) = (cols.to_vec(), rows.to_vec());
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(0.0..nc as f64, 0.0..nr as f64)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .disable_mesh()
        .x_labels(nc * 2 + 1)
        .y_labels(nr * 2 + 1)
        .x_label_formatter(&|x| label_at(&cl, *x))
        .y_label_formatter(&|y| label_at(&rl, *y))
        .x_desc(x_label)
        .y_desc(y_label)
        .draw()
        .map_err(&e)?;
    for (r, row) in values.iter().enumerate() {
        for (c, &v) in row.iter().enumerate() {
            let t = if v.is_finite() && hi > lo {
                (v - lo) / (hi - lo)
            } else {
                0.0
            };
            // White (low) to dark orange (high): monotone in lightness, prints in grey.
            let fill = RGBColor(255, (230.0 - 150.0 * t) as u8, (200.0 - 200.0 * t) as u8);
            let (x, y) = (c as f64, r as f64);
            chart
                .draw_series(std::iter::once(Rectangle::new(
                    [(x, y), (x + 1.0, y + 1.0)],
                    fill.filled(),
                )))
                .map_err(&e)?;
            let text = if v.is_finite() {
                format!("{v:.3}")
            } else {
                "–".into()
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    text,
                    (x + 0.3, y + 0.55),
                    ("sans-serif", 13),
                )))
                .map_err(&e)?;
        }
    }
    root.present().map_err(&e)?;
    Ok(())
}

fn label_at(labels: &[String], x: f64) -> String {
    let i = x.floor() as usize;
    if (x - i as f64 - 0.5).abs() < 0.01 {
        labels.get(i).cloned().unwrap_or_default()
    } else {
        String::new()
    }
}

/// One panel of [`spectra`]: a title and per scenario the 5 %, 50 %, 95 % band rms.
pub type SpectrumPanel = (String, Vec<(String, [Vec<f64>; 3])>);

/// The paper's Fig. 4: per segment, the 1/3-octave band rms accelerations (median line,
/// 5–95 % across roads dotted) on log–log axes against the FDP boundary curves.
pub fn spectra(
    path: &Path,
    bands_hz: &[f64],
    panels: &[SpectrumPanel],
    curves: &[(String, Vec<f64>)],
) -> Result<()> {
    let e = err(path);
    let root = SVGBackend::new(path, (1200, 1180)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let areas = root.split_evenly((4, 3));
    let all = panels
        .iter()
        .flat_map(|(_, s)| s.iter().flat_map(|(_, q)| q.iter().flatten().copied()))
        .chain(curves.iter().flat_map(|(_, c)| c.iter().copied()))
        .filter(|v| *v > 0.0);
    let (lo, hi) = finite_range(all).unwrap_or((1e-3, 10.0));
    let (lo, hi) = (lo * 0.7, hi * 1.4);
    let (f0, f1) = (bands_hz[0] * 0.9, bands_hz[bands_hz.len() - 1] * 1.1);
    for (area, (title, series)) in areas.iter().zip(panels) {
        panel(area, title, bands_hz, series, curves, (f0, f1), (lo, hi)).map_err(&e)?;
    }
    if let Some(area) = areas.get(panels.len()) {
        // The last cell explains the lines.
        let style = ("sans-serif", 15).into_font();
        let mut y = 20;
        let mut line = |t: String,
                        c: RGBColor|
         -> std::result::Result<(), DrawingAreaErrorKind<std::io::Error>> {
            area.draw(&PathElement::new(vec![(20, y), (50, y)], c.stroke_width(2)))?;
            area.draw(&Text::new(t, (58, y - 7), style.clone()))?;
            y += 24;
            Ok(())
        };
        for (s, (name, _)) in panels
            .first()
            .map(|p| p.1.as_slice())
            .unwrap_or(&[])
            .iter()
            .enumerate()
        {
            line(
                format!("{name}: median over roads (dotted: 5–95 %)"),
                colour(s),
            )
            .map_err(&e)?;
        }
        for (name, _) in curves {
            line(format!("FDP boundary, {name}"), RGBColor(150, 150, 150)).map_err(&e)?;
        }
    }
    root.present().map_err(&e)?;
    Ok(())
}

#[allow(clippy::too_many_arguments)]
fn panel(
    area: &DrawingArea<SVGBackend, Shift>,
    title: &str,
    bands: &[f64],
    series: &[(String, [Vec<f64>; 3])],
    curves: &[(String, Vec<f64>)],
    (f0, f1): (f64, f64),
    (lo, hi): (f64, f64),
) -> std::result::Result<(), DrawingAreaErrorKind<std::io::Error>> {
    let mut chart = ChartBuilder::on(area)
        .caption(title, ("sans-serif", 15))
        .margin(6)
        .x_label_area_size(30)
        .y_label_area_size(48)
        .build_cartesian_2d((f0..f1).log_scale(), (lo..hi).log_scale())?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .x_desc("Hz")
        .y_desc("rms m/s²")
        .x_label_formatter(&one_two_five)
        .y_label_formatter(&|y| format!("{y:.0e}"))
        .draw()?;
    for (k, (name, c)) in curves.iter().enumerate() {
        let grey = RGBColor(150, 150, 150);
        chart.draw_series(LineSeries::new(
            bands.iter().copied().zip(c.iter().copied()),
            grey.stroke_width(1),
        ))?;
        // Only the outermost curves are labelled: the others are too close to read, and
        // the legend lists them in order.
        let outer = k == 0 || k + 1 == curves.len();
        if let (true, Some(&f), Some(&v)) = (outer, bands.last(), c.last()) {
            chart.draw_series(std::iter::once(Text::new(
                name.clone(),
                (f * 0.6, v * 1.1),
                ("sans-serif", 10),
            )))?;
        }
    }
    for (s, (_, q)) in series.iter().enumerate() {
        let col = colour(s);
        let pts = |v: &Vec<f64>| {
            bands
                .iter()
                .copied()
                .zip(v.iter().copied())
                .filter(|(_, y)| *y > 0.0)
                .collect::<Vec<_>>()
        };
        chart.draw_series(LineSeries::new(pts(&q[1]), col.stroke_width(2)))?;
        for tail in [&q[0], &q[2]] {
            chart.draw_series(
                pts(tail)
                    .into_iter()
                    .map(|p| Circle::new(p, 1, col.filled())),
            )?;
        }
    }
    Ok(())
}

/// Labels a log-axis tick only at 1, 2 and 5 × 10ⁿ: plotters puts ticks at every integer
/// multiple, whose labels collide towards the top of each decade.
fn one_two_five(x: &f64) -> String {
    let m = x / 10f64.powf(x.log10().floor());
    if [1.0, 2.0, 5.0, 10.0].iter().any(|t| (m - t).abs() < 0.02) {
        format!("{x:.0}")
    } else {
        String::new()
    }
}

/// Horizontal ranges per category: per series the (5 %, 50 %, 95 %) values on a log axis,
/// with optional reference intervals per series (e.g. the paper's statements) drawn as
/// light bands behind the series' lines.
pub fn ranges(
    path: &Path,
    title: &str,
    x_label: &str,
    categories: &[String],
    series: &[(String, Vec<[f64; 3]>)],
    reference: &[Vec<Option<(f64, f64)>>],
) -> Result<()> {
    let e = err(path);
    let vals = series
        .iter()
        .flat_map(|(_, v)| v.iter().flat_map(|q| q.iter().copied()))
        .chain(
            reference
                .iter()
                .flatten()
                .flatten()
                .flat_map(|(a, b)| [*a, b.min(1e3)]),
        )
        .filter(|v| *v > 0.0);
    let (lo, hi) = finite_range(vals).unwrap_or((0.1, 100.0));
    let n = categories.len().max(1);
    let root = SVGBackend::new(path, (820, 100 + 34 * n as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(&e)?;
    let cats = categories.to_vec();
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(110)
        .build_cartesian_2d((lo * 0.7..hi * 1.4).log_scale(), 0.0..n as f64)
        .map_err(&e)?;
    chart
        .configure_mesh()
        .light_line_style(WHITE)
        .y_labels(2 * n + 1)
        .y_label_formatter(&|y| label_at(&cats, *y))
        .x_desc(x_label)
        .draw()
        .map_err(&e)?;
    let k = series.len().max(1) as f64;
    for (s, refs) in reference.iter().enumerate() {
        let c = colour(s);
        // The series' colour, much lighter: its reference band sits behind its line.
        let light = RGBColor(
            255 - (255 - c.0) / 4,
            255 - (255 - c.1) / 4,
            255 - (255 - c.2) / 4,
        );
        for (i, r) in refs.iter().enumerate() {
            if let Some((a, b)) = r {
                let y = i as f64 + (s as f64 + 1.0) / (k + 1.0);
                let h = 0.4 / (k + 1.0);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(a.max(lo * 0.7), y - h), (b.min(hi * 1.4), y + h)],
                        light.filled(),
                    )))
                    .map_err(&e)?;
            }
        }
    }
    for (s, (name, v)) in series.iter().enumerate() {
        let col = colour(s);
        let y = |i: usize| i as f64 + (s as f64 + 1.0) / (k + 1.0);
        chart
            .draw_series(
                v.iter()
                    .enumerate()
                    .filter(|(_, q)| q[0] > 0.0 && q[2].is_finite())
                    .map(|(i, q)| {
                        PathElement::new(vec![(q[0], y(i)), (q[2], y(i))], col.stroke_width(2))
                    }),
            )
            .map_err(&e)?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
        chart
            .draw_series(
                v.iter()
                    .enumerate()
                    .filter(|(_, q)| q[1] > 0.0 && q[1].is_finite())
                    .map(|(i, q)| Circle::new((q[1], y(i)), 4, col.filled())),
            )
            .map_err(&e)?;
    }
    draw_legend(&mut chart, SeriesLabelPosition::MiddleRight).map_err(&e)?;
    root.present().map_err(&e)?;
    Ok(())
}
