//! The honest answer: designs re-evaluated on fresh roads that no search drove (the
//! optimiser's curse: the best of many noisy estimates looks better than it is), all in one
//! backend batch with the passive car on the same roads.

use crate::config::optimize::{ConstraintSpec, Measure, RiskSpec};
use crate::error::Result;
use crate::model::{ControlParams, PassiveScales};
use crate::sim::Backend;

use super::columns::Column;
use super::evaluate::{Job, Judgement, Problem, Road, Row};
use super::risk::{self, Estimate};
use super::search::{run_jobs, Work};
use super::space::Design;

/// One design on the fresh roads.
#[derive(Clone, Debug)]
pub struct Checked {
    /// `start`, `best`, `passive` or a front point's label.
    pub name: String,
    /// Design values (None: the passive car).
    pub values: Option<Vec<f64>>,
    /// Its controller.
    pub control: ControlParams,
    /// Its passive factors.
    pub passive: PassiveScales,
    /// Its rows, one per road.
    pub rows: Vec<Row>,
    /// Its judgement against its constraints.
    pub judgement: Judgement,
    /// The objective with its interval (None if an instance diverged).
    pub objective: Option<Estimate>,
}

/// The metrics of the start-vs-best table: (metric, measure label, measure, q).
pub const TABLE: [(&str, &str); 11] = [
    ("seat.a_w", "comfort: seat a_w"),
    ("seat.vdv", "seat VDV"),
    ("max_travel.peak", "largest corner's peak travel"),
    (
        "max_actuator_force.peak",
        "largest corner's peak actuator force",
    ),
    (
        "max_tyre_force.rms",
        "largest corner's rms dynamic tyre force",
    ),
    ("seat.seat_pct", "SEAT (a_w form)"),
    ("seat.a8", "A(8) at the daily exposure time"),
    ("seat.hours_to_eav", "hours to the EU action value"),
    // Which regime the answer comes from (issue 28, `sim::regime`): a design whose wheels
    // leave the road or whose suspension sits on its stops is judged on another vehicle.
    (
        "regime.airborne_share_max",
        "largest share of the window a wheel is off the road",
    ),
    ("regime.dlc_max", "largest dynamic load coefficient"),
    (
        "regime.stop_share_max",
        "largest share of the window a suspension is on a stop",
    ),
];

/// The risk measure a table row shows: the 95 % quantile, and for hours (where fewer is
/// worse) the 5 % quantile.
pub fn table_measure(metric: &str) -> RiskSpec {
    RiskSpec {
        metric: metric.into(),
        measure: Measure::Quantile,
        q: Some(if metric.contains("hours") { 0.05 } else { 0.95 }),
    }
}

/// A table metric's estimate for a design's rows (None if any diverged).
pub fn table_value(problem: &Problem, rows: &[Row], metric: &str) -> Result<Option<Estimate>> {
    let col = Column::resolve("table", metric)?;
    let xs: Option<Vec<f64>> = rows
        .iter()
        .map(|r| r.as_ref().map(|m| col.value(m)))
        .collect();
    match xs {
        Some(xs) => Ok(Some(risk::estimate(
            &table_measure(metric),
            &xs,
            problem.sw.exceedance.level,
            problem.sw.seed,
        )?)),
        None => Ok(None),
    }
}

/// Evaluates `designs` (name, values, constraints) and the passive car on `roads`, in one
/// batch; returns the designs' results, then the passive car's (last, judged against the
/// first design's constraints: where the designs' constraints differ, as a front's points'
/// do, the caller judges the passive rows against each design's own, see
/// `driver::FrontPoint::passive`).
pub fn check(
    problem: &Problem,
    backend: &dyn Backend,
    designs: &[(String, Vec<f64>, Vec<ConstraintSpec>)],
    roads: &[Road],
    work: &mut Work,
    show: bool,
    what: &str,
) -> Result<Vec<Checked>> {
    let controls: Vec<Design> = designs.iter().map(|d| problem.design(&d.1)).collect();
    let mut jobs: Vec<Job> = controls
        .iter()
        .map(|c| Job {
            control: c.control,
            passive: c.passive,
            roads,
        })
        .collect();
    let car = problem.passive_car();
    jobs.push(Job {
        control: car.control,
        passive: car.passive,
        roads,
    });
    let msg = format!(
        "{what}: {} designs + passive on {} fresh roads",
        designs.len(),
        roads.len()
    );
    if show {
        // The bar is hidden off a terminal; this line says what is being simulated.
        eprintln!("{msg}");
    }
    let mut results = run_jobs(problem, backend, &mut jobs, work, show, msg)?;
    let passive_rows = results.pop().unwrap_or_default();
    let objective = |rows: &[Row]| -> Result<Option<Estimate>> {
        let xs: Option<Vec<f64>> = rows
            .iter()
            .map(|r| r.as_ref().map(|m| problem.objective.value(m)))
            .collect();
        match xs {
            Some(xs) => Ok(Some(risk::estimate(
                &problem.opt.objective,
                &xs,
                problem.sw.exceedance.level,
                problem.sw.seed,
            )?)),
            None => Ok(None),
        }
    };
    let mut out = Vec::new();
    for ((d, rows), control) in designs.iter().zip(results).zip(controls) {
        out.push(Checked {
            name: d.0.clone(),
            values: Some(d.1.clone()),
            control: control.control,
            passive: control.passive,
            judgement: problem.judge(&rows, Some(&passive_rows), &d.2)?,
            objective: objective(&rows)?,
            rows,
        });
    }
    let cons = designs.first().map(|d| d.2.clone()).unwrap_or_default();
    out.push(Checked {
        name: "passive".into(),
        values: None,
        control: car.control,
        passive: car.passive,
        judgement: problem.judge(&passive_rows, Some(&passive_rows), &cons)?,
        objective: objective(&passive_rows)?,
        rows: passive_rows,
    });
    Ok(out)
}
