//! The design report's "Model validity" section (issue 28): which regime each checked
//! design's answer comes from on its fresh roads — the start, the best and the passive car,
//! and every front point's chosen candidate and passive car — as the sweep report's section
//! says it per scenario (`report::validity`).

use std::fmt::Write as _;

use crate::sim::regime::{RegimeTally, REGIME_LABELS, VALIDITY_COLUMNS};

use super::check::Checked;
use super::columns::Column;
use super::driver::Results;
use super::evaluate::Row;

/// The regimes of one design's rows on its fresh roads.
fn tally(rows: &[Row], cols: &[Column; 3]) -> RegimeTally {
    let mut t = RegimeTally::default();
    for m in rows.iter().flatten() {
        t.add([cols[0].value(m), cols[1].value(m), cols[2].value(m)]);
    }
    t
}

/// Every checked design with the label it has in the report.
fn designs(r: &Results) -> Vec<(String, &Checked)> {
    let mut out: Vec<(String, &Checked)> = r.checks.iter().map(|c| (c.name.clone(), c)).collect();
    for f in &r.fronts {
        for p in &f.points {
            if let Some(c) = &p.check {
                // A stepped limit carries the step's rounding (0.12999999999999998).
                let limit = (p.limit * 1e9).round() / 1e9;
                out.push((format!("front `{}` at {limit}", f.spec.name), c));
            }
        }
        if let Some(c) = &f.passive {
            out.push((format!("front `{}`: passive", f.spec.name), c));
        }
    }
    out
}

/// Appends the section.
pub fn validity_section(s: &mut String, r: &Results) {
    let cols = VALIDITY_COLUMNS.map(|m| Column::resolve("validity", m));
    let [Ok(a), Ok(b), Ok(c)] = cols else {
        return;
    };
    let cols = [a, b, c];
    let _ = writeln!(s, "## Model validity\n");
    let _ = writeln!(s, "Per design, the regime of each of its instances on the fresh roads (the sweep report's section, per design): `linear` (no wheel left the road, no stop was touched), `airborne` (a wheel's total load F_s + f reached 0), `stops`, or both; the largest share of the window one wheel spent off the road, and the largest dynamic load coefficient rms(f)/F_s. A design judged on instances that leave the linear regime is judged on that vehicle: with linear tyres (`[model] tyre_contact`), on one whose tyres pull it onto the road.\n");
    let _ = writeln!(
        s,
        "| design | roads | {} | largest airborne share (-) | largest DLC (-) |\n|---|---|---|---|---|---|---|---|",
        REGIME_LABELS.join(" | ")
    );
    for (name, c) in designs(r) {
        let t = tally(&c.rows, &cols);
        let share = |i: usize| format!("{:.1} %", 100.0 * t.share(i));
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {} | {} | {} | {:.4} | {:.3} |",
            t.n,
            share(0),
            share(1),
            share(2),
            share(3),
            t.airborne_max,
            t.dlc_max
        );
    }
    let _ = writeln!(s);
}
