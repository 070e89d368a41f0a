//! "Model validity": which regime each answer comes from (issue 28, `sim::regime`). Per
//! scenario, the share of instances that stayed linear (no lift-off, no stop contact), that
//! lifted a wheel, touched a stop, or both, the largest airborne share and dynamic load
//! coefficient; with the paper's linear tyre, a warning where a noticeable share of
//! instances would have lifted a wheel.

use std::fmt::Write as _;

use crate::config::Config;
use crate::model::TyreContact;
use crate::sim::metric_names;
use crate::sim::regime::{REGIME_LABELS, VALIDITY_COLUMNS};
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

/// One scenario's regimes.
struct Counts {
    n: usize,
    by_code: [usize; 4],
    airborne_max: f64,
    dlc_max: f64,
}

fn counts(records: &[&Record], k: [usize; 3]) -> Counts {
    let mut c = Counts {
        n: 0,
        by_code: [0; 4],
        airborne_max: 0.0,
        dlc_max: 0.0,
    };
    for m in records.iter().filter_map(|r| r.metrics.as_ref()) {
        let code = m[k[0]];
        if !code.is_finite() {
            continue;
        }
        c.n += 1;
        c.by_code[(code as usize).min(3)] += 1;
        c.airborne_max = c.airborne_max.max(m[k[1]]);
        c.dlc_max = c.dlc_max.max(m[k[2]]);
    }
    c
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
    let rows: Vec<(String, Counts)> = d
        .plan
        .scenarios
        .iter()
        .map(|sc| {
            (
                sc.name.clone(),
                counts(&of_scenario(&d.records, &sc.name), k),
            )
        })
        .collect();
    if rows.iter().all(|(_, c)| c.n == 0) {
        w!(s, "\nNot judged: the table keeps no `regime.*` columns (`[sweep.output] columns`), or no instance finished.");
        return;
    }
    w!(s, "\nPer instance, the regime it ran in over the metrics window: `linear` (no wheel left the road, no stop was touched), `airborne` (a wheel's total load F_s + f reached 0: with the linear tyre, the tyre would have pulled), `stops`, or both. Airborne share: the largest share of the window one wheel spent off the road; DLC: the largest dynamic load coefficient rms(f)/F_s (1/3 puts lift-off at 3σ).\n");
    w!(s, "| scenario | n | {} | largest airborne share (-) | largest DLC (-) |\n|---|---|---|---|---|---|---|---|", REGIME_LABELS.join(" | "));
    for (name, c) in &rows {
        let share =
            |i: usize| format!("{} %", fmt(100.0 * c.by_code[i] as f64 / c.n.max(1) as f64));
        w!(
            s,
            "| {name} | {} | {} | {} | {} | {} | {} | {} |",
            c.n,
            share(0),
            share(1),
            share(2),
            share(3),
            fmt(c.airborne_max),
            fmt(c.dlc_max)
        );
    }
    if d.cfg.model.tyre_contact == TyreContact::Linear {
        linear_warnings(s, &rows);
    }
}

/// The warning of a linear-tyre run whose instances would have lifted a wheel.
fn linear_warnings(s: &mut String, rows: &[(String, Counts)]) {
    for (name, c) in rows {
        let lifted = c.by_code[1] + c.by_code[3];
        let share = lifted as f64 / c.n.max(1) as f64;
        if c.n > 0 && share >= LINEAR_LIFT_WARNING_SHARE {
            w!(s, "\n**Warning ({name}):** with the linear tyre, {} % of the instances ({lifted} of {}) would have lifted a wheel off the road (threshold {} % of instances; a wheel off the road for up to {} % of the window). Their numbers are about a vehicle whose tyres pull it onto the road; run them with `[model] tyre_contact = \"unilateral\"` (and `[model.bump_stops]`).", fmt(100.0 * share), c.n, fmt(100.0 * LINEAR_LIFT_WARNING_SHARE), fmt(100.0 * c.airborne_max));
        }
    }
}
