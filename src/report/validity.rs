//! "Model validity": which regime each answer comes from (issue 28, `sim::regime`). Per
//! scenario, the share of instances that stayed linear (no lift-off, no stop contact), that
//! lifted a wheel, touched a stop, or both, the largest airborne share and dynamic load
//! coefficient; with the paper's linear tyre, a warning where a noticeable share of
//! instances would have lifted a wheel.

use std::fmt::Write as _;

use super::grid_report::GridCells;
use crate::config::Config;
use crate::model::TyreContact;
use crate::sim::metric_names;
use crate::sim::regime::{RegimeTally, REGIME_LABELS, VALIDITY_COLUMNS};
use crate::sweep::number::fmt;
use crate::sweep::output::Derived;
use crate::sweep::summary::of_scenario;
use crate::sweep::table::Record;

macro_rules! w {
    ($s:expr, $($t:tt)*) => { writeln!($s, $($t)*).expect("write to String") };
}

/// Share of a scenario's instances that would have lifted a wheel above which the report of
/// a linear-tyre run warns, -: beyond 1 % the statistics' tails are about a car whose tyres
/// pull it onto the road.
pub const LINEAR_LIFT_WARNING_SHARE: f64 = 0.01;

/// The regimes of a set of records (`k`: the [`VALIDITY_COLUMNS`]' positions).
fn tally<'r>(records: impl IntoIterator<Item = &'r Record>, k: [usize; 3]) -> RegimeTally {
    let mut t = RegimeTally::default();
    for m in records.into_iter().filter_map(|r| r.metrics.as_ref()) {
        t.add(k.map(|i| m[i]));
    }
    t
}

/// A table row's regime cells: n, the share in each regime, the largest airborne share
/// and DLC.
pub(super) fn regime_cells(c: &RegimeTally) -> String {
    let share = |i: usize| format!("{} %", fmt(100.0 * c.share(i)));
    format!(
        "{} | {} | {} | {} | {} | {} | {}",
        c.n,
        share(0),
        share(1),
        share(2),
        share(3),
        fmt(c.airborne_max),
        fmt(c.dlc_max)
    )
}

/// The header of [`regime_cells`]' columns and its rule (after `lead` leading columns).
fn regime_header(lead: &str, leading: usize) -> String {
    format!(
        "| {lead} | n | {} | largest airborne share (-) | largest DLC (-) |\n|{}",
        REGIME_LABELS.join(" | "),
        "---|".repeat(leading + 7)
    )
}

/// The contact model in words.
fn contact_words(cfg: &Config) -> String {
    let tyres = match cfg.model.tyre_contact {
        TyreContact::Linear => "linear (the paper's: the tyre pulls as readily as it pushes)",
        TyreContact::Unilateral => "unilateral (the tyre never pulls; a wheel leaves the road)",
    };
    let stops = match &cfg.model.bump_stops {
        None => "none (unlimited travel)".to_string(),
        Some(b) => format!(
            "jounce {} m, rebound {} m from the static position (corner 1)",
            fmt(b.jounce_clearance_m[0]),
            fmt(b.rebound_clearance_m[0])
        ),
    };
    format!("Tyre contact: {tyres}. Bump stops: {stops}.")
}

/// Writes the section (a line saying why not, where the table keeps no regime columns).
pub fn validity_section(s: &mut String, d: &Derived) {
    w!(s, "\n## Model validity\n");
    w!(s, "{}", contact_words(d.cfg));
    let names = metric_names();
    let pos = |n: &str| names.iter().position(|m| m == n);
    let (Some(a), Some(b), Some(c)) = (
        pos(VALIDITY_COLUMNS[0]),
        pos(VALIDITY_COLUMNS[1]),
        pos(VALIDITY_COLUMNS[2]),
    ) else {
        return;
    };
    let k = [a, b, c];
    let rows: Vec<(String, RegimeTally)> = d
        .plan
        .scenarios
        .iter()
        .map(|sc| (sc.name.clone(), tally(of_scenario(&d.records, &sc.name), k)))
        .collect();
    if rows.iter().all(|(_, c)| c.n == 0) {
        w!(s, "\nNot judged: the table keeps no `regime.*` columns (`[sweep.output] columns`), or no instance finished.");
        return;
    }
    w!(s, "\nPer instance, the regime it ran in over the metrics window: `linear` (no wheel left the road, no stop was touched), `airborne` (a wheel's total load F_s + f reached 0: with the linear tyre, the tyre would have pulled), `stops`, or both. Airborne share: the largest share of the window one wheel spent off the road; DLC: the largest dynamic load coefficient rms(f)/F_s (1/3 puts lift-off at 3σ).\n");
    w!(s, "{}", regime_header("scenario", 1));
    for (name, c) in &rows {
        w!(s, "| {name} | {} |", regime_cells(c));
    }
    if d.cfg.model.tyre_contact == TyreContact::Linear {
        linear_warnings(s, &rows);
    }
    grid_cells_table(s, d, k);
}

/// The regimes per grid cell and scenario, where the sweep is a grid.
fn grid_cells_table(s: &mut String, d: &Derived, k: [usize; 3]) {
    let Some(g) = GridCells::of(d) else {
        return;
    };
    w!(s, "\nPer grid cell ({} road(s) each):\n", g.reps);
    w!(
        s,
        "{}",
        regime_header(
            &format!("scenario | {}", g.header_cells()),
            if g.yname.is_empty() { 2 } else { 3 }
        )
    );
    for sc in &d.plan.scenarios {
        for (cell, rs) in g.split(&d.records, &sc.name).iter().enumerate() {
            let c = tally(rs.iter().copied(), k);
            w!(
                s,
                "| {} | {} | {} |",
                sc.name,
                g.label_cells(cell),
                regime_cells(&c)
            );
        }
    }
}

/// The warning of a linear-tyre run whose instances would have lifted a wheel.
fn linear_warnings(s: &mut String, rows: &[(String, RegimeTally)]) {
    for (name, c) in rows {
        let lifted = c.lifted();
        let share = lifted as f64 / c.n.max(1) as f64;
        if c.n > 0 && share >= LINEAR_LIFT_WARNING_SHARE {
            w!(s, "\n**Warning ({name}):** with the linear tyre, {} % of the instances ({lifted} of {}) would have lifted a wheel off the road (threshold {} % of instances; a wheel off the road for up to {} % of the window). Their numbers are about a vehicle whose tyres pull it onto the road; run them with `[model] tyre_contact = \"unilateral\"` (and `[model.bump_stops]`).", fmt(100.0 * share), c.n, fmt(100.0 * LINEAR_LIFT_WARNING_SHARE), fmt(100.0 * c.airborne_max));
        }
    }
}
