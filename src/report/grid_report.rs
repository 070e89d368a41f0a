//! Tables and heat maps over a grid of one or two swept parameters (e.g. ISO 8608 class ×
//! speed): per cell the median of the report's metrics and the exceedance probabilities
//! of comfort, health and exposure.

use std::fmt::Write as _;
use std::path::Path;

use super::plots;
use crate::error::Result;
use crate::sim::metric_names;
use crate::stats;
use crate::sweep::config::ParamSpec;
use crate::sweep::number::fmt;
use crate::sweep::output::Derived;
use crate::sweep::table::Record;

macro_rules! w {
    ($s:expr, $($t:tt)*) => { writeln!($s, $($t)*).expect("write to String") };
}

/// A per-cell quantity: title, unit (`-` for a share), file stem, and its value from the
/// cell's records.
type CellFn<'a> = Box<dyn Fn(&[&Record]) -> f64 + 'a>;
type Quantity<'a> = (String, &'static str, String, CellFn<'a>);

/// The cells of a grid of one or two swept parameters: their layout and labels (points
/// are cell-major: point p is cell p / replicates, road p % replicates).
pub(super) struct GridCells {
    /// Number of cells.
    pub cells: usize,
    /// Columns (the last dimension's levels).
    pub nx: usize,
    /// Rows (the first dimension's levels of a 2-D grid, else 1).
    pub ny: usize,
    /// Roads per cell.
    pub reps: usize,
    /// Column labels (level values, class letters for a class list).
    pub xl: Vec<String>,
    /// Row labels.
    pub yl: Vec<String>,
    /// The columns' axis label with its unit.
    pub xname: String,
    /// The rows' axis label (empty for a 1-D grid).
    pub yname: String,
}

impl GridCells {
    /// The grid of the sweep (None unless it is a grid of 1 or 2 parameters).
    pub fn of(d: &Derived) -> Option<GridCells> {
        let levels = d.plan.grid.as_ref()?;
        if levels.is_empty() || levels.len() > 2 {
            return None;
        }
        let cells: usize = levels.iter().product();
        let reps = (d.plan.n_points() / cells).max(1);
        let (ny, nx) = if levels.len() == 2 {
            (levels[0], levels[1])
        } else {
            (1, levels[0])
        };
        let mut g = GridCells {
            cells,
            nx,
            ny,
            reps,
            xl: vec![String::new(); nx],
            yl: vec![String::new(); ny],
            xname: dim_label(&d.plan.dims[levels.len() - 1]),
            yname: if levels.len() == 2 {
                dim_label(&d.plan.dims[0])
            } else {
                String::new()
            },
        };
        // Level labels from the records (class letters for a class list).
        let label = |dim: usize, r: &Record| -> String {
            let name = &d.plan.dims[dim];
            match &d.sw.params.0[name] {
                ParamSpec::Classes(_) => r.class.clone(),
                _ => fmt(r.param(name)),
            }
        };
        for r in &d.records {
            let c = g.cell_of(r);
            let (iy, ix) = (c / nx, c % nx);
            if levels.len() == 2 {
                g.yl[iy] = label(0, r);
                g.xl[ix] = label(1, r);
            } else {
                g.xl[ix] = label(0, r);
            }
        }
        Some(g)
    }

    /// The cell of an instance.
    pub fn cell_of(&self, r: &Record) -> usize {
        (r.point / self.reps).min(self.cells - 1)
    }

    /// The records of each cell, of scenario `scenario`.
    pub fn split<'r>(&self, records: &'r [Record], scenario: &str) -> Vec<Vec<&'r Record>> {
        let mut by_cell: Vec<Vec<&Record>> = vec![Vec::new(); self.cells];
        for r in records.iter().filter(|r| r.scenario == scenario) {
            by_cell[self.cell_of(r)].push(r);
        }
        by_cell
    }

    /// The cell's level labels as table cells: "row | column" (a 1-D grid: "column").
    pub fn label_cells(&self, cell: usize) -> String {
        let (iy, ix) = (cell / self.nx, cell % self.nx);
        if self.yname.is_empty() {
            self.xl[ix].clone()
        } else {
            format!("{} | {}", self.yl[iy], self.xl[ix])
        }
    }

    /// The axes as table header cells: "row axis | column axis" (a 1-D grid: "column axis").
    pub fn header_cells(&self) -> String {
        if self.yname.is_empty() {
            self.xname.clone()
        } else {
            format!("{} | {}", self.yname, self.xname)
        }
    }
}

/// The medians of the report's metrics per cell (a category's lower median, a category
/// itself: an interpolated 1.5 between "uncomfortable" and "very uncomfortable" names none).
fn median_quantities(d: &Derived) -> Vec<Quantity<'static>> {
    let names = metric_names();
    let col = |m: &str| names.iter().position(|n| n == m).expect("known metric");
    let mut qs: Vec<Quantity> = Vec::new();
    for m in &d.sw.report.metrics {
        let k = col(m);
        let categorical = crate::sweep::units::categories(m).is_some();
        qs.push((
            format!("median {m}"),
            crate::sweep::units::metric_unit(m),
            format!("median_{}", m.replace('.', "_")),
            Box::new(move |rs: &[&Record]| {
                let mut v = cell_values(rs, k);
                // Sorting with ∞ is fine; the type-7 median of values with ∞ may be ∞.
                v.sort_by(f64::total_cmp);
                if v.is_empty() {
                    f64::NAN
                } else if categorical {
                    v[(v.len() - 1) / 2]
                } else {
                    stats::quantile_sorted(&v, 0.5).unwrap_or(f64::NAN)
                }
            }),
        ));
    }
    qs
}

/// The share of a cell's instances whose metric `k` passes `test`.
fn share_of(k: usize, test: Box<dyn Fn(f64) -> bool>) -> CellFn<'static> {
    Box::new(move |rs: &[&Record]| {
        let v = cell_values(rs, k);
        if v.is_empty() {
            f64::NAN
        } else {
            v.iter().filter(|x| test(**x)).count() as f64 / v.len() as f64
        }
    })
}

/// The exceedance probabilities of comfort, health and exposure per cell.
fn probability_quantities(d: &Derived) -> Vec<Quantity<'static>> {
    let names = metric_names();
    let col = |m: &str| names.iter().position(|n| n == m).expect("known metric");
    let mut qs: Vec<Quantity> = Vec::new();
    if let Some(t) = d.sw.exceedance.comfort_a_w {
        qs.push((
            format!(
                "P({})",
                crate::sweep::units::event_label(&format!("seat.a_w > {t}"))
            ),
            "-",
            "p_comfort".into(),
            share_of(col("seat.a_w"), Box::new(move |x| x > t)),
        ));
    }
    if d.sw.exceedance.health_zone {
        qs.push((
            "P(health caution zone reached)".into(),
            "-",
            "p_health".into(),
            share_of(col("seat.health_zone"), Box::new(|x| x >= 1.0)),
        ));
    }
    for &t in &d.sw.exceedance.fdp_hours {
        for seg in ["pelvis", "head"] {
            qs.push((
                format!(
                    "P({})",
                    crate::sweep::units::event_label(&format!("{seg}.fdp_hours < {t}"))
                ),
                "-",
                format!("p_fdp_{seg}_{t}"),
                share_of(col(&format!("{seg}.fdp_hours")), Box::new(move |x| x < t)),
            ));
        }
    }
    qs
}

/// Writes the grid section (nothing unless the sweep is a grid of 1 or 2 parameters).
pub fn grid_section(s: &mut String, d: &Derived, plots_dir: &Path) -> Result<()> {
    let Some(g) = GridCells::of(d) else {
        return Ok(());
    };
    let mut qs = median_quantities(d);
    qs.extend(probability_quantities(d));
    w!(
        s,
        "\n## Grid: {}\n",
        if g.yname.is_empty() {
            g.xname.clone()
        } else {
            format!("{} × {}", g.yname, g.xname)
        }
    );
    w!(s, "{} road(s) per cell; replicate r of every cell runs on road r (common roads across cells and scenarios). Probabilities are shares of the cell's non-diverged instances.\n", g.reps);
    for sc in &d.plan.scenarios {
        let by_cell = g.split(&d.records, &sc.name);
        for q in &qs {
            quantity_table(s, &g, &sc.name, q, &by_cell, plots_dir)?;
        }
    }
    Ok(())
}

/// How a grid cell's value reads: a category by its index and name, a median allowance at
/// the FDP table's end as "at least that long", else the number.
fn cell_text(title: &str, v: f64) -> String {
    let top = crate::sweep::units::FDP_TABLE_TOP_H;
    let capped = title.starts_with("median ") && crate::sweep::units::is_fdp_hours(title);
    let labels = title
        .strip_prefix("median ")
        .and_then(crate::sweep::units::categories);
    match labels {
        Some(l) if v.is_finite() && v >= 0.0 && (v.round() as usize) < l.len() => {
            let i = v.round() as usize;
            format!("{i} ({})", l[i])
        }
        _ if capped && v >= top => format!("> {top}"),
        _ => fmt(v),
    }
}

/// One quantity of one scenario over the grid: its table and its heat map.
fn quantity_table(
    s: &mut String,
    g: &GridCells,
    scenario: &str,
    (title, unit, stem, f): &Quantity,
    by_cell: &[Vec<&Record>],
    plots_dir: &Path,
) -> Result<()> {
    let (nx, ny) = (g.nx, g.ny);
    let (xl, yl, xname, yname) = (&g.xl, &g.yl, &g.xname, &g.yname);
    let values: Vec<Vec<f64>> = (0..ny)
        .map(|iy| (0..nx).map(|ix| f(&by_cell[iy * nx + ix])).collect())
        .collect();
    // The corner names what the cells hold, with its unit, then the axes.
    let quantity = crate::sweep::units::with_unit(title, unit);
    w!(s, "\n**{scenario} — {quantity}**\n");
    let corner = if yname.is_empty() {
        format!("{quantity}: \\ {xname}")
    } else {
        format!("{quantity}: {yname} \\ {xname}")
    };
    w!(
        s,
        "| {corner} | {} |\n|---|{}",
        xl.join(" | "),
        "---|".repeat(nx)
    );
    for (iy, row) in values.iter().enumerate() {
        let cells: Vec<String> = row.iter().map(|v| cell_text(title, *v)).collect();
        w!(s, "| {} | {} |", yl[iy], cells.join(" | "));
    }
    let file = format!("grid_{scenario}_{stem}.svg");
    crate::sweep::fsio::write_atomic_with(&plots_dir.join(&file), |tmp| {
        plots::heatmap(
            tmp,
            &format!("{scenario}: {quantity}"),
            xname,
            yname,
            xl,
            yl,
            &values,
        )
    })?;
    w!(s, "\n![{title}](plots/{file})");
    Ok(())
}

/// A swept dimension's axis label with its unit ("speed" → "speed (m/s)").
fn dim_label(dim: &str) -> String {
    match dim {
        "speed" => "speed (m/s)".into(),
        "c" => "road (C in m³, or ISO 8608 class)".into(),
        "tau" => "τ (s)".into(),
        "force_limit" => "force limit (N)".into(),
        d if d.starts_with("gamma") => format!("{d} (1/s)"),
        d if d.starts_with("alpha") => format!("{d} (1/s)"),
        d if d.ends_with("_scale") => format!("{d} (× the file's, -)"),
        d => d.to_string(),
    }
}

/// Metric `k` of a cell's non-diverged instances, NaN left out.
fn cell_values(rs: &[&Record], k: usize) -> Vec<f64> {
    rs.iter()
        .filter_map(|r| r.metrics.as_ref().map(|x| x[k]))
        .filter(|x| !x.is_nan())
        .collect()
}
