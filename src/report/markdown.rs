//! `report.md`: the sweep's tables in Markdown, with its SVG figures in `plots/`.

use std::fmt::Write as _;
use std::path::Path;

use super::plots;
use crate::error::Result;
use crate::sim::metric_names;
use crate::sweep::number::fmt;
use crate::sweep::output::{Derived, FinishInfo};
use crate::sweep::summary::of_scenario;

macro_rules! w {
    ($s:expr, $($t:tt)*) => { writeln!($s, $($t)*).expect("write to String") };
}

/// The report's title, the synthetic-backend banner where a rehearsal wrote the rows, and
/// the first rows of its identity table (program, generator, master seed, sampling): the
/// same for the full report and the one written from aggregates alone.
pub(super) fn head_rows(s: &mut String, d: &Derived, info: &FinishInfo, commit: &str) {
    let sw = d.sw;
    w!(s, "# Sweep report\n");
    if info
        .backends
        .iter()
        .any(|b| b.kind == crate::sim::synthetic_backend::SYNTHETIC_KIND)
    {
        w!(s, "> **Synthetic: not physics.** A rehearsal backend wrote these rows from a closed-form function of each instance's parameters (`--backend synthetic`); no number below describes a vehicle.\n");
    }
    w!(s, "| | |\n|---|---|");
    w!(
        s,
        "| program | ridesweep {} (commit `{}`) |",
        env!("CARGO_PKG_VERSION"),
        commit
    );
    w!(s, "| generator | {} |", crate::road::rng::GENERATOR_NAME);
    w!(s, "| master seed | {} |", sw.seed);
    w!(s, "| sampling | {} |", sw.sampling.name());
}

/// The report text; writes its figures into `plots` (linked as `plots/…`). `commit` is
/// the build that computed the run (its manifest's), so that regenerating the report
/// with another build gives the same text.
pub fn report(d: &Derived, info: &FinishInfo, commit: &str, plots_dir: &Path) -> Result<String> {
    let mut s = String::new();
    let sw = d.sw;
    head_rows(&mut s, d, info, commit);
    run_rows(&mut s, d, info);
    parameters_section(&mut s, d);
    summary_section(&mut s, d);
    exceedance_section(&mut s, d);
    super::stability::stability_section(&mut s, d)?;
    super::validity::validity_section(&mut s, d);
    if let Some(dir) = super::companion::companion_dir(d) {
        super::companion::companion_section(&mut s, d, &dir);
    }
    sensitivity_section(&mut s, d, plots_dir)?;
    super::grid_report::grid_section(&mut s, d, plots_dir)?;
    super::iri_report::iri_section(&mut s, d, plots_dir)?;
    if sw.report.paper {
        super::paper::paper_section(&mut s, d, plots_dir)?;
    }

    distributions_section(&mut s, d, plots_dir)?;
    diverged_section(&mut s, d);
    Ok(s)
}

/// The run table's rows after the identity rows: sizes, shards, divergence, backends,
/// simulated and backend time, and the warnings of a short window or a single shard.
fn run_rows(s: &mut String, d: &Derived, info: &FinishInfo) {
    let n_div = d.diverged;
    w!(
        s,
        "| sample points | {} (× {} = {}) |",
        d.plan.n_points(),
        crate::sweep::units::plural(d.plan.scenarios.len(), "scenario", "scenarios"),
        crate::sweep::units::plural(d.plan.len() as usize, "instance", "instances")
    );
    w!(
        s,
        "| in this folder | {} instances, shards {} |",
        d.rows,
        info.shards
            .iter()
            .map(|x| x.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    w!(
        s,
        "| diverged | {n_div} (excluded from every statistic; see below and `diverged.csv`) |"
    );
    for b in &info.backends {
        w!(s, "| backend | {} on {} |", b.kind, b.device);
    }
    w!(
        s,
        "| simulated time | {} s at dt = {} s |",
        d.cfg.simulation.duration_s,
        d.cfg.simulation.dt_s
    );
    // The timings are those of the command(s) that computed: a resumed run's earlier,
    // interrupted command is not counted (its batches are said as taken over).
    w!(
        s,
        "| backend time | {} s for the {} instances computed by this run's command ({} instances/s; {} batches computed, {} taken over from an interrupted run) |",
        fmt(info.compute_s),
        info.instances_computed,
        fmt(if info.compute_s > 0.0 {
            info.instances_computed as f64 / info.compute_s
        } else {
            0.0
        }),
        info.batches_computed,
        info.batches_resumed
    );
    // A window too short for MTVV's 1 s and the 1 Hz band is said where the numbers are.
    let slowest = d
        .records
        .iter()
        .map(|r| r.speed)
        .fold(f64::INFINITY, f64::min);
    if slowest.is_finite() {
        if let Ok(scn) = crate::sim::Scenario::new(d.cfg.clone()) {
            if let Some(w) = scn.short_window_warning(slowest) {
                w!(s, "\n**{w}**");
            }
        }
    }
    if !d.complete {
        w!(s, "\n**This folder holds one shard.** Statistics below are of this shard only; `ridesweep merge` the shards for the sweep's.");
    }
}

/// The swept parameters and the scenarios' controllers.
fn parameters_section(s: &mut String, d: &Derived) {
    let sw = d.sw;
    w!(s, "\n## Parameters\n");
    w!(s, "Every scenario runs on the same sample points: the same road seeds (road index i has seed hash32(master seed, RoadSeed, i)) and the same sampled parameters, so differences between scenarios are not road noise.\n");
    w!(s, "| parameter | value | unit |\n|---|---|---|");
    for (name, spec) in &sw.params.0 {
        w!(
            s,
            "| {name} | {spec} | {} |",
            crate::sweep::config::param_unit(name)
        );
    }
    w!(s, "\n| scenario | controller | Γ (1/s) | α (1/s) | τ (s) | force limit (N) |\n|---|---|---|---|---|---|");
    for sc in &d.plan.scenarios {
        w!(
            s,
            "| {} | {} | {:?} | {:?} | {} | {} |",
            sc.name,
            crate::sweep::units::config_name(&sc.kind),
            sc.gamma,
            sc.alpha,
            sc.tau,
            fmt(sc.force_limit)
        );
    }
    w!(
        s,
        "\n(Values set in `[sweep.params]` replace the scenario's.)"
    );
}

/// The summaries of the report's metrics, their categories and the paired differences.
fn summary_section(s: &mut String, d: &Derived) {
    let sw = d.sw;
    w!(s, "\n## Summary across instances\n");
    for m in &d.methods {
        w!(s, "**Method.** {m}\n");
    }
    w!(s, "Over the finite values of the non-diverged instances; `excl.` counts the instances left out (diverged, or a non-finite value). An FDP allowance at the end of the boundary table is shown as `> {} h` (allowed at least that long; a mean over such values is a lower bound, `≥`). Categories are counted below, not averaged. Full table of every metric, with units: `summary.csv`.\n", crate::sweep::units::FDP_TABLE_TOP_H);
    w!(s, "| metric | unit | scenario | n | excl. | mean | std | 5 % | 50 % | 95 % |\n|---|---|---|---|---|---|---|---|---|---|");
    for m in &sw.report.metrics {
        if crate::sweep::units::categories(m).is_some() {
            continue;
        }
        for x in d.summaries.iter().filter(|x| !x.paired && &x.name == m) {
            row_summary(s, m, &x.scenario, x);
        }
    }
    let categorical: Vec<&String> = sw
        .report
        .metrics
        .iter()
        .filter(|m| crate::sweep::units::categories(m).is_some())
        .collect();
    if !categorical.is_empty() {
        w!(s, "\n### Categories\n");
        w!(s, "Instances per category (non-diverged).\n");
        w!(s, "| metric | scenario | n | counts |\n|---|---|---|---|");
        let names_all = metric_names();
        for m in categorical {
            let labels = crate::sweep::units::categories(m).expect("categorical");
            let k = names_all.iter().position(|n| n == m).expect("validated");
            for sc in &d.plan.scenarios {
                let v: Vec<f64> = of_scenario(&d.records, &sc.name)
                    .iter()
                    .filter_map(|r| r.metrics.as_ref().map(|x| x[k]))
                    .filter(|x| x.is_finite())
                    .collect();
                w!(
                    s,
                    "| {m} | {} | {} | {} |",
                    sc.name,
                    v.len(),
                    crate::sweep::units::category_counts(labels, v.iter().copied())
                );
            }
        }
    }
    if d.plan.scenarios.len() > 1 {
        w!(s, "\n### Paired differences on common roads\n");
        w!(s, "Per sample point, the later scenario minus the first, on the same road and parameters.\n");
        w!(s, "| difference | unit | scenario | n | excl. | mean | std | 5 % | 50 % | 95 % |\n|---|---|---|---|---|---|---|---|---|---|");
        for x in d.summaries.iter().filter(|x| x.paired) {
            row_summary(s, &x.name, &x.scenario, x);
        }
    }
}

/// The exceedance probabilities per scenario with their intervals.
fn exceedance_section(s: &mut String, d: &Derived) {
    let sw = d.sw;
    w!(s, "\n## Exceedance probabilities\n");
    w!(s, "Share of non-diverged instances, with {} % intervals ({}; the rule of three where the count is 0 or all).\n", sw.exceedance.level * 100.0, crate::sweep::units::config_name(&sw.exceedance.method));
    let scen: Vec<&str> = d.plan.scenarios.iter().map(|x| x.name.as_str()).collect();
    // Each cell is a share of instances (dimensionless), marked as such in its header.
    let heads: Vec<String> = scen
        .iter()
        .map(|sc| crate::sweep::units::with_unit(&format!("{sc}, share"), "-"))
        .collect();
    w!(
        s,
        "| event | {} |\n|---|{}",
        heads.join(" | "),
        "---|".repeat(scen.len())
    );
    let mut names: Vec<&str> = Vec::new();
    for e in &d.exceedances {
        if !names.contains(&e.name.as_str()) {
            names.push(&e.name);
        }
    }
    for n in &names {
        let cells: Vec<String> = scen
            .iter()
            .map(|sc| {
                d.exceedances
                    .iter()
                    .find(|e| e.name == *n && e.scenario == *sc)
                    .and_then(|e| e.proportion.as_ref())
                    .map(|p| {
                        format!(
                            "{} [{}, {}] ({}/{})",
                            fmt(p.estimate),
                            fmt(p.lower),
                            fmt(p.upper),
                            p.successes,
                            p.trials
                        )
                    })
                    .unwrap_or_else(|| "–".into())
            })
            .collect();
        w!(
            s,
            "| P({}) | {} |",
            crate::sweep::units::event_label(n),
            cells.join(" | ")
        );
    }
}

/// The histograms of the report's metrics per scenario.
fn distributions_section(s: &mut String, d: &Derived, plots_dir: &Path) -> Result<()> {
    let sw = d.sw;
    w!(s, "\n## Distributions\n");
    let names_all = metric_names();
    for m in &sw.report.metrics {
        let k = names_all.iter().position(|n| n == m).expect("validated");
        let series: Vec<(String, Vec<f64>)> = d
            .plan
            .scenarios
            .iter()
            .map(|sc| {
                let v = of_scenario(&d.records, &sc.name)
                    .iter()
                    .filter_map(|r| r.metrics.as_ref().map(|x| x[k]))
                    .filter(|x| x.is_finite())
                    .collect();
                (sc.name.clone(), v)
            })
            .collect();
        let file = format!("hist_{}.svg", m.replace(['.', '[', ']'], "_"));
        crate::sweep::fsio::write_atomic_with(&plots_dir.join(&file), |tmp| {
            plots::histograms(
                tmp,
                &format!("{m} across instances"),
                &format!("{m} ({})", crate::sweep::units::metric_unit(m)),
                &series,
            )
        })?;
        w!(s, "![{m}](plots/{file})\n");
    }

    Ok(())
}

/// The diverged instances (the first 100).
fn diverged_section(s: &mut String, d: &Derived) {
    let n_div = d.diverged;
    w!(s, "\n## Diverged instances\n");
    if n_div == 0 {
        w!(s, "None.");
    } else {
        w!(s, "Excluded from every statistic above. Listed with their parameters (all of them in `diverged.csv`).\n");
        w!(s, "| index | scenario | road seed | C (m³) | speed (m/s) | Γ (1/s) | α (1/s) | τ (s) | at t (s) | message |\n|---|---|---|---|---|---|---|---|---|---|");
        for r in d.records.iter().filter(|r| r.metrics.is_none()).take(100) {
            let (_, t, msg) = r.divergence.clone().unwrap_or_default();
            let seed = r.line.split(',').nth(5).unwrap_or("");
            w!(
                s,
                "| {} | {} | {seed} | {} | {} | {:?} | {:?} | {} | {} | {msg} |",
                r.index,
                r.scenario,
                fmt(r.c),
                fmt(r.speed),
                &r.control[0..3],
                &r.control[3..6],
                r.control[6],
                fmt(t)
            );
        }
        if n_div > 100 {
            w!(s, "\n… and {} more in `diverged.csv`.", n_div - 100);
        }
    }
}

pub(crate) fn row_summary(
    s: &mut String,
    name: &str,
    scenario: &str,
    x: &crate::sweep::summary::MetricSummary,
) {
    let unit = crate::sweep::units::metric_unit(name);
    // An FDP allowance at the table's end means "at least that long".
    let top = crate::sweep::units::FDP_TABLE_TOP_H;
    let capped = !x.paired && crate::sweep::units::is_fdp_hours(name);
    let q = |v: f64| {
        if capped && v >= top {
            format!("> {top} h")
        } else {
            fmt(v)
        }
    };
    match &x.summary {
        Some(m) => w!(
            s,
            "| {name} | {unit} | {scenario} | {} | {} | {}{} | {} | {} | {} | {} |",
            m.n,
            x.excluded,
            if capped && m.p95 >= top { "≥ " } else { "" },
            fmt(m.mean),
            m.std.map(fmt).unwrap_or_else(|| "–".into()),
            q(m.p05),
            q(m.p50),
            q(m.p95)
        ),
        None => w!(
            s,
            "| {name} | {unit} | {scenario} | 0 | {} | – | – | – | – | – |",
            x.excluded
        ),
    }
}

/// Picks a Sobol' index (value, interval) out of a sensitivity row.
type IndexOf = dyn Fn(&crate::sweep::sensitivity::SensRow) -> Option<(f64, [f64; 2])>;

fn sensitivity_section(s: &mut String, d: &Derived, plots_dir: &Path) -> Result<()> {
    if d.plan.dims.is_empty() {
        return Ok(());
    }
    sensitivity_table(s, d);
    sensitivity_plots(s, d, plots_dir)
}

/// The sensitivity table and its notes (also in the report written from aggregates).
pub(crate) fn sensitivity_table(s: &mut String, d: &Derived) {
    w!(s, "\n## Sensitivity\n");
    w!(s, "Spearman ρ (monotone association) and standardised regression coefficients (SRC, with the fit's R²: they describe the model only as far as R² is near 1) of each output on the swept parameters{}. Table: `sensitivity.csv`.\n",
        if d.plan.saltelli.is_some() { "; first-order S and total ST Sobol' indices (Saltelli 2010 / Jansen estimators, 95 % bootstrap intervals). The road is an input that the design does not swap: 1 − Σ ST is roughly its share of the variance" } else { "" });
    w!(s, "| scenario | output | parameter | ρ (-) | SRC (-) | R² (-) | S (-) [95 %] | ST (-) [95 %] |\n|---|---|---|---|---|---|---|---|");
    // Sobol' estimates from a small base sample scatter far outside [0, 1] (n = 8 gives
    // S = 5.5): such a value is flagged, not presented as a result.
    let few = d.plan.saltelli.is_some()
        && d.sw
            .instances
            .is_some_and(|n| n < crate::sweep::units::MIN_SOBOL_BASE);
    let mut flagged = false;
    for r in &d.sensitivity.rows {
        let mut idx = |x: &Option<(f64, [f64; 2])>| {
            x.map(|(v, [a, b])| {
                let bad = few || !(-0.1..=1.1).contains(&v) || b - a > 0.5;
                flagged |= bad;
                format!(
                    "{} [{}, {}]{}",
                    fmt(v),
                    fmt(a),
                    fmt(b),
                    if bad { " ⚠ unreliable" } else { "" }
                )
            })
            .unwrap_or_else(|| "–".into())
        };
        let (first, total) = (idx(&r.first), idx(&r.total));
        w!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            r.scenario,
            r.output,
            r.param,
            r.spearman.map(fmt).unwrap_or("–".into()),
            r.src.map(fmt).unwrap_or("–".into()),
            r.src_r2.map(fmt).unwrap_or("–".into()),
            first,
            total
        );
    }
    if flagged {
        w!(s, "\n⚠ unreliable: a Sobol' index from fewer than {} base samples (this design has n = {}), outside [−0.1, 1.1], or with a 95 % interval wider than 0.5 is not an estimate to act on; raise `sweep.instances`.", crate::sweep::units::MIN_SOBOL_BASE, d.sw.instances.unwrap_or_default());
    }
    for n in &d.sensitivity.notes {
        w!(s, "\n- {n}");
    }
}

/// The sensitivity plots of `sensitivity_section`.
fn sensitivity_plots(s: &mut String, d: &Derived, plots_dir: &Path) -> Result<()> {
    for sc in &d.plan.scenarios {
        for out in &d.sw.sensitivity.outputs {
            let rows: Vec<_> = d
                .sensitivity
                .rows
                .iter()
                .filter(|r| r.scenario == sc.name && &r.output == out)
                .collect();
            if rows.is_empty() {
                continue;
            }
            let cats: Vec<String> = rows.iter().map(|r| r.param.clone()).collect();
            let get = |f: &dyn Fn(&crate::sweep::sensitivity::SensRow) -> Option<f64>| {
                rows.iter()
                    .map(|r| f(r).unwrap_or(f64::NAN))
                    .collect::<Vec<_>>()
            };
            let mut series: Vec<plots::BarSeries> = vec![
                ("Spearman ρ".into(), get(&|r| r.spearman), None),
                ("SRC".into(), get(&|r| r.src), None),
            ];
            if rows.iter().any(|r| r.first.is_some()) {
                let ci = |f: &IndexOf| {
                    rows.iter()
                        .map(|r| f(r).map(|x| x.1).unwrap_or([f64::NAN; 2]))
                        .collect::<Vec<_>>()
                };
                series.push((
                    "Sobol' S".into(),
                    get(&|r| r.first.map(|x| x.0)),
                    Some(ci(&|r| r.first)),
                ));
                series.push((
                    "Sobol' ST".into(),
                    get(&|r| r.total.map(|x| x.0)),
                    Some(ci(&|r| r.total)),
                ));
            }
            let file = format!(
                "sensitivity_{}_{}.svg",
                sc.name,
                out.replace(['.', '[', ']'], "_")
            );
            crate::sweep::fsio::write_atomic_with(&plots_dir.join(&file), |tmp| {
                plots::bars(
                    tmp,
                    &format!("{out}, {}", sc.name),
                    "index / coefficient",
                    &cats,
                    &series,
                )
            })?;
            w!(s, "\n![sensitivity of {out}, {}](plots/{file})", sc.name);
        }
    }
    Ok(())
}
