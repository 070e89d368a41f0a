//! Sensitivity of chosen outputs to the swept parameters, per scenario: Spearman's ρ and
//! standardised regression coefficients for any design, first-order and total Sobol'
//! indices with bootstrap intervals for a Saltelli design (all from `crate::stats`).

use super::summary::of_scenario;
use crate::sim::metric_names;
use crate::stats::{self, SobolIndices, SobolOptions};
use crate::sweep::config::SweepConfig;
use crate::sweep::planning::plan::Plan;
use crate::sweep::tables::table::Record;

/// The sensitivity of one output of one scenario to one parameter.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct SensRow {
    /// Scenario.
    pub scenario: String,
    /// Output metric.
    pub output: String,
    /// Parameter.
    pub param: String,
    /// Spearman's ρ.
    pub spearman: Option<f64>,
    /// Standardised regression coefficient.
    pub src: Option<f64>,
    /// R² of the regression behind the SRCs.
    pub src_r2: Option<f64>,
    /// First-order Sobol' index and its interval.
    pub first: Option<(f64, [f64; 2])>,
    /// Total Sobol' index and its interval.
    pub total: Option<(f64, [f64; 2])>,
}

/// Rows and the reasons for anything not computed.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sensitivity {
    /// One row per (scenario, output, parameter).
    pub rows: Vec<SensRow>,
    /// Why some measure is missing, for the report.
    pub notes: Vec<String>,
}

/// Computes the configured sensitivities. `complete` is false for a shard (the Saltelli
/// estimators need every row of the design).
pub fn sensitivity(
    plan: &Plan,
    sw: &SweepConfig,
    records: &[Record],
    complete: bool,
) -> Sensitivity {
    let mut res = Sensitivity::default();
    if plan.dims.is_empty() {
        res.notes
            .push("no swept parameter: nothing to attribute variance to".into());
        return res;
    }
    let names = metric_names();
    for sc in &plan.scenarios {
        let rs = of_scenario(records, &sc.name);
        for out in &sw.sensitivity.outputs {
            let k = names
                .iter()
                .position(|n| n == out)
                .expect("validated metric");
            let ok: Vec<(&Record, f64)> = rs
                .iter()
                .filter_map(|r| Some((*r, r.metrics.as_ref()?[k])))
                .filter(|(_, y)| y.is_finite())
                .collect();
            let y: Vec<f64> = ok.iter().map(|(_, y)| *y).collect();
            let inputs: Vec<Vec<f64>> = ok
                .iter()
                .map(|(r, _)| plan.dims.iter().map(|d| r.param(d)).collect())
                .collect();
            let tag = format!("{} / {out}", sc.name);
            if ok.len() < rs.len() {
                res.notes.push(format!(
                    "{tag}: {} of {} instances diverged or gave a non-finite value and are \
                     left out of ρ and SRC",
                    rs.len() - ok.len(),
                    rs.len()
                ));
            }
            let rho = stats::spearman_inputs(&inputs, &y)
                .map_err(|e| {
                    res.notes
                        .push(format!("{tag}: Spearman ρ not defined: {e}"))
                })
                .ok();
            let src = stats::src(&inputs, &y)
                .map_err(|e| res.notes.push(format!("{tag}: SRC not defined: {e}")))
                .ok();
            let sobol = sobol_of(plan, sw, (&rs, k), complete, &tag, &mut res.notes);
            for (j, d) in plan.dims.iter().enumerate() {
                res.rows.push(SensRow {
                    scenario: sc.name.clone(),
                    output: out.clone(),
                    param: d.clone(),
                    spearman: rho.as_ref().map(|r| r[j]),
                    src: src.as_ref().map(|s| s.coefficients[j]),
                    src_r2: src.as_ref().map(|s| s.r_squared),
                    first: sobol.as_ref().map(|s| (s.first[j], s.first_ci[j])),
                    total: sobol.as_ref().map(|s| (s.total[j], s.total_ci[j])),
                });
            }
        }
    }
    res
}

/// The Sobol' indices of metric `k` over scenario records `rs`, where the plan is a Saltelli
/// design, the run `complete` and every design row finite; otherwise None, with the reason
/// in `notes` (none where the design is not Saltelli's). `tag` names scenario and output.
fn sobol_of(
    plan: &Plan,
    sw: &SweepConfig,
    (rs, k): (&[&Record], usize),
    complete: bool,
    tag: &str,
    notes: &mut Vec<String>,
) -> Option<SobolIndices> {
    let design = plan.saltelli.as_ref()?;
    if !complete {
        notes.push(format!(
            "{tag}: Sobol' indices need the whole Saltelli design; merge the shards"
        ));
        return None;
    }
    // Output of point p in design order; every row must be finite.
    let mut yp = vec![f64::NAN; plan.n_points()];
    for r in rs {
        if let Some(m) = &r.metrics {
            yp[r.point] = m[k];
        }
    }
    let bad = yp.iter().filter(|v| !v.is_finite()).count();
    if bad > 0 {
        notes.push(format!(
            "{tag}: Sobol' indices not computed: {bad} design rows diverged or are \
             non-finite, and the estimators need every row (dropping rows would \
             break the A/B/AB pairing)"
        ));
        return None;
    }
    let opts = SobolOptions {
        resamples: sw.sensitivity.resamples,
        level: stats::DEFAULT_LEVEL,
        seed: sw.seed,
    };
    design
        .split_outputs(&yp)
        .and_then(|o| stats::sobol_indices(&o, &opts))
        .map_err(|e| notes.push(format!("{tag}: Sobol' indices not defined: {e}")))
        .ok()
}
