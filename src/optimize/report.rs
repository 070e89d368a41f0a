//! `report.md` of an optimisation folder, with its charts: the result in plain words, the
//! convergence, in-sample against out-of-sample (the optimiser's curse), start vs best vs
//! passive on fresh roads, the fronts, where lightly damped modes come from, and the cost.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::{Error, Result};
use crate::sweep::fsio::write_atomic;

use super::check::{table_measure, table_value, Checked, TABLE};
use super::columns::unit_of;
use super::driver::{Front, FrontPoint, Results};
use super::evaluate::ConstraintValue;
use super::evaluate::Problem;
use super::outputs::constraint_text;
use super::plots;
use super::resonance;
use super::validate::Loaded;

fn f4(x: f64) -> String {
    if x.is_finite() {
        let a = x.abs();
        if a != 0.0 && (a >= 1e5 || a < 1e-3) {
            format!("{x:.3e}")
        } else if a >= 100.0 {
            format!("{x:.1}")
        } else {
            format!("{x:.4}")
        }
    } else if x.is_nan() {
        "—".into()
    } else if x > 0.0 {
        "∞".into()
    } else {
        "−∞".into()
    }
}

fn values_text(problem: &Problem, values: &[f64]) -> String {
    problem
        .space
        .names
        .iter()
        .zip(values)
        .map(|(n, v)| format!("{n} = {} {}", f4(*v), crate::sweep::config::param_unit(n)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn est(e: Option<super::risk::Estimate>) -> String {
    match e {
        Some(e) => format!("{} [{}, {}]", f4(e.value), f4(e.lower), f4(e.upper)),
        None => "diverged".into(),
    }
}

/// Appends one line (`t` and a newline) to the report text.
fn w(s: &mut String, t: String) {
    s.push_str(&t);
    s.push('\n');
}

/// Writes report.md and its charts into `out`, one section after another.
pub fn write(loaded: &Loaded, out: &Path, problem: &Problem, r: &Results) -> Result<()> {
    let mut s = String::new();
    header_section(&mut s, loaded, problem, r);
    constraints_section(&mut s, loaded);
    result_section(&mut s, loaded, problem, r);
    convergence_section(&mut s, loaded, out, r)?;
    curse_section(&mut s, loaded, problem, r);
    start_best_passive_section(&mut s, loaded, problem, r)?;
    super::validity::validity_section(&mut s, r);
    fronts_section(&mut s, loaded, out, problem, r)?;
    resonances_section(&mut s, loaded, problem, r);
    cost_section(&mut s, r);
    write_atomic(&out.join("report.md"), s.as_bytes()).map_err(|e| match e {
        Error::Io { path, source } => Error::Io { path, source },
        e => e,
    })
}

/// The title and the problem in words: objective, optimiser, roads, design variables, backend.
fn header_section(s: &mut String, loaded: &Loaded, problem: &Problem, r: &Results) {
    let opt = &loaded.opt;
    let obj = opt.objective.label();
    let u = unit_of(&opt.objective.metric);
    w(
        s,
        format!(
            "# Robust design: {}\n",
            loaded
                .path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
        ),
    );
    w(
        s,
        format!(
            "Minimise **{obj}** ({u}) over the road distribution of `[sweep.params]`, by CMA-ES \
         (population {}, {} generations, seed {}); every candidate of a generation drives the \
         same roads (common random numbers), {} → {} roads per candidate. Design variables: {}. \
         Candidates whose linearised closed loop has Re λ > −{} 1/s (or whose RK4 step limit is \
         below dt) are rejected without simulation. Backend: {} ({}).\n",
            opt.population(),
            opt.generations,
            opt.seed,
            opt.roads_at(0),
            opt.roads_at(opt.generations.saturating_sub(1)),
            problem
                .space
                .names
                .iter()
                .zip(&problem.space.vars)
                .map(|(n, v)| format!(
                    "{n} ∈ [{}, {}] {} ({})",
                    f4(v.lo),
                    f4(v.hi),
                    crate::sweep::config::param_unit(n),
                    match v.scale {
                        crate::config::optimize::Scale::Linear => "linear",
                        crate::config::optimize::Scale::Log => "log",
                    }
                ))
                .collect::<Vec<_>>()
                .join("; "),
            opt.stability_margin,
            r.backend.kind,
            r.backend.device
        ),
    );
}

/// The constraints, one bullet each (nothing without constraints).
fn constraints_section(s: &mut String, loaded: &Loaded) {
    let opt = &loaded.opt;
    let level = loaded.sw.exceedance.level;
    if !opt.constraints.is_empty() {
        w(s, "Constraints:\n".into());
        for c in &opt.constraints {
            if c.is_chance() {
                w(s, format!(
                    "- `{}`: P({} > {} {}) ≤ {} %, judged with the upper bound of the {} % {} interval \
                     (the sweep's); in the search, on the estimate (a 1 % bound needs ≥ 300 roads \
                     to be shown at all)",
                    c.name, c.metric, f4(c.above.unwrap_or(f64::NAN)), unit_of(&c.metric),
                    100.0 * c.p.unwrap_or(f64::NAN), 100.0 * level,
                    crate::sweep::units::config_name(&loaded.sw.exceedance.method)
                ));
            } else {
                let lim = match (c.limit, c.limit_vs_passive) {
                    (Some(l), _) => format!("{} {}", f4(l), unit_of(&c.metric)),
                    (_, Some(f)) => format!("{} × the passive car's on the same roads", f4(f)),
                    _ => "—".into(),
                };
                w(
                    s,
                    format!(
                        "- `{}`: {} ≤ {lim} (estimate on common roads)",
                        c.name,
                        c.risk().label()
                    ),
                );
            }
        }
        w(s, String::new());
    }
}

/// The Result section: the best design (or why none is feasible), an early stop, the fronts in a sentence each.
fn result_section(s: &mut String, loaded: &Loaded, problem: &Problem, r: &Results) {
    // The result, plainly.
    w(s, "## Result\n".into());
    let get = |n: &str| r.checks.iter().find(|c| c.name == n);
    match (&r.best, get("best")) {
        (Some(b), Some(c)) => best_result(s, loaded, problem, r, b, c),
        _ => infeasible_result(s, loaded, r),
    }
    if let Some(t) = &r.terminated {
        w(
            s,
            format!("The optimiser stopped before the last generation: {t}.\n"),
        );
    }
    if !r.fronts.is_empty() {
        w(
            s,
            "The fronts (each step's candidate and the passive car on the same fresh roads; a \
             step is feasible when every constraint holds out of sample):\n"
                .into(),
        );
        for f in &r.fronts {
            w(s, front_result(problem, f, r));
        }
        w(s, String::new());
    }
}

/// The best design out of sample against the start and the passive car.
fn best_result(
    s: &mut String,
    loaded: &Loaded,
    problem: &Problem,
    r: &Results,
    b: &super::history::Evaluated,
    c: &Checked,
) {
    let opt = &loaded.opt;
    let obj = opt.objective.label();
    let u = unit_of(&opt.objective.metric);
    let level = loaded.sw.exceedance.level;
    let get = |n: &str| r.checks.iter().find(|c| c.name == n);
    let holds = c.judgement.feasible();
    w(
        s,
        format!(
            "Best design: {}. Out of sample ({} fresh roads) {obj} = {} {u} ({} % interval), \
                 against {} {u} for the start and {} {u} for the passive car. {}\n",
            values_text(problem, &b.values),
            r.oos_roads,
            est(c.objective),
            100.0 * level,
            est(get("start").and_then(|c| c.objective)),
            est(get("passive").and_then(|c| c.objective)),
            if holds {
                "Every constraint holds out of sample.".to_string()
            } else {
                let bad: Vec<String> = opt
                    .constraints
                    .iter()
                    .zip(&c.judgement.constraints)
                    .filter(|(_, v)| !v.holds)
                    .map(|(k, _)| format!("`{}`", k.name))
                    .collect();
                format!(
                    "**Out of sample the best design does not hold {}**: the search's \
                             estimates on fewer roads were too optimistic.",
                    bad.join(", ")
                )
            }
        ),
    );
    if let (Some(pb), Some(po)) = (c.objective, get("passive").and_then(|c| c.objective)) {
        let sep = pb.upper < po.lower;
        w(
            s,
            format!(
                "Against the passive car: {} on {obj}; the intervals {}.\n",
                percent_or_dash(100.0 * (pb.value / po.value - 1.0), " %"),
                if sep {
                    "do not overlap"
                } else {
                    "overlap (the improvement is not shown)"
                }
            ),
        );
    }
}

/// No feasible design: the binding constraint and how many candidates violated each.
fn infeasible_result(s: &mut String, loaded: &Loaded, r: &Results) {
    let opt = &loaded.opt;
    let (name, k, n) = r.binding.clone().unwrap_or(("—".into(), 0, 0));
    w(
        s,
        format!(
            "**Infeasible: constraint `{name}` binds.** No candidate of the search held every \
                 constraint on its estimates ({name} was violated by {k} of the {n} simulated \
                 candidates); no best design is written (no best.toml).\n"
        ),
    );
    let sim: Vec<&super::evaluate::Judgement> =
        r.rows.iter().filter_map(|e| e.judgement.as_ref()).collect();
    for (k, c) in opt.constraints.iter().enumerate() {
        let v = sim
            .iter()
            .filter(|j| j.diverged == 0 && !j.constraints[k].holds_estimate)
            .count();
        w(
            s,
            format!(
                "- `{}` violated (on its estimate) by {v} of {} simulated candidates",
                c.name,
                sim.len()
            ),
        );
    }
    w(s, String::new());
}

/// The Convergence section: the chart (convergence.svg) and the per-generation table.
fn convergence_section(s: &mut String, loaded: &Loaded, out: &Path, r: &Results) -> Result<()> {
    let opt = &loaded.opt;
    let obj = opt.objective.label();
    let u = unit_of(&opt.objective.metric);
    let gens = r.rows.iter().map(|e| e.generation + 1).max().unwrap_or(0);
    let mut best_so_far = Vec::new();
    let mut cur = f64::NAN;
    let mut table = String::from("| generation | roads | simulated | unstable (rejected) | feasible (estimates) | best so far |\n|---|---|---|---|---|---|\n");
    for g in 0..gens {
        let rows: Vec<_> = r.rows.iter().filter(|e| e.generation == g).collect();
        for e in &rows {
            if e.feasible_estimate() && !(e.objective() >= cur) {
                cur = e.objective();
            }
        }
        best_so_far.push(cur);
        let _ = writeln!(
            table,
            "| {g} | {} | {} | {} | {} | {} {u} |",
            rows.first().map_or(0, |e| e.roads),
            rows.iter().filter(|e| e.judgement.is_some()).count(),
            rows.iter().filter(|e| !e.stability.stable).count(),
            rows.iter().filter(|e| e.feasible_estimate()).count(),
            f4(cur)
        );
    }
    let pts: Vec<(usize, f64)> = r
        .rows
        .iter()
        .filter(|e| e.feasible_estimate())
        .map(|e| (e.generation, e.objective()))
        .collect();
    plots::convergence(
        &out.join("convergence.svg"),
        &format!("{obj} ({u})"),
        &pts,
        &best_so_far,
    )?;
    w(s, "## Convergence\n".into());
    w(s, "![convergence](convergence.svg)\n".into());
    w(s, table);
    Ok(())
}

/// The optimiser's curse: in-sample against out-of-sample objective, and each design's constraints.
fn curse_section(s: &mut String, loaded: &Loaded, problem: &Problem, r: &Results) {
    let opt = &loaded.opt;
    let obj = opt.objective.label();
    let u = unit_of(&opt.objective.metric);
    let level = loaded.sw.exceedance.level;
    w(
        s,
        "## In sample against out of sample (the optimiser's curse)\n".into(),
    );
    w(
        s,
        format!(
            "The best of many noisy estimates looks better than it is; the answer is its value on \
         {} fresh roads (seed stream `OutOfSample`) that no candidate drove.\n",
            r.oos_roads
        ),
    );
    w(s, format!("| design | values | in sample {obj} ({u}) | out of sample {obj} ({u}, {} % interval) | every constraint holds out of sample |\n|---|---|---|---|---|", 100.0 * level));
    let start_in = r.rows.iter().filter(|e| e.generation == 0).min_by(|a, b| {
        let d = |e: &&super::history::Evaluated| {
            e.values
                .iter()
                .zip(&r.start)
                .map(|(x, y)| ((x - y) / y.abs().max(1e-12)).powi(2))
                .sum::<f64>()
        };
        d(a).total_cmp(&d(b))
    });
    let _ = start_in;
    for c in &r.checks {
        let ins = match c.name.as_str() {
            "best" => r.best.as_ref().map_or("—".into(), |b| {
                format!("{} ({} roads)", f4(b.objective()), b.roads)
            }),
            _ => "not searched".into(),
        };
        w(
            s,
            format!(
                "| {} | {} | {ins} | {} | {} |",
                c.name,
                c.values
                    .as_ref()
                    .map_or("passive suspension".into(), |v| values_text(problem, v)),
                est(c.objective),
                if c.judgement.feasible() { "yes" } else { "no" }
            ),
        );
    }
    w(s, String::new());
    for c in &r.checks {
        w(
            s,
            format!(
                "- **{}**: {}",
                c.name,
                (0..opt.constraints.len())
                    .map(|k| constraint_text(problem, c, k))
                    .collect::<Vec<_>>()
                    .join("; ")
            ),
        );
    }
    w(s, String::new());
}

/// The start, best and passive designs on the fresh roads: one row per table criterion.
fn start_best_passive_section(
    s: &mut String,
    loaded: &Loaded,
    problem: &Problem,
    r: &Results,
) -> Result<()> {
    let level = loaded.sw.exceedance.level;
    w(
        s,
        format!(
            "## Start, best and passive on {} fresh roads\n",
            r.oos_roads
        ),
    );
    w(s, format!("95 % quantile across roads (5 % for hours, where fewer is worse), with its {} % distribution-free interval.\n", 100.0 * level));
    let mut head = String::from("| criterion | unit |");
    let mut rule = String::from("|---|---|");
    for c in &r.checks {
        head.push_str(&format!(" {} |", c.name));
        rule.push_str("---|");
    }
    w(s, head);
    w(s, rule);
    for (m, label) in TABLE {
        let q = table_measure(m).q();
        let mut line = format!("| {label} (P{}) | {} |", (q * 100.0).round(), unit_of(m));
        for c in &r.checks {
            line.push_str(&format!(" {} |", est(table_value(problem, &c.rows, m)?)));
        }
        w(s, line);
    }
    w(s, String::new());
    Ok(())
}

/// One section per front, each with its chart (front_<name>.svg).
fn fronts_section(
    s: &mut String,
    loaded: &Loaded,
    out: &Path,
    problem: &Problem,
    r: &Results,
) -> Result<()> {
    let opt = &loaded.opt;
    let obj = opt.objective.label();
    let u = unit_of(&opt.objective.metric);
    for f in &r.fronts {
        front_section(s, problem, f, r)?;
        let img = format!("front_{}.svg", f.spec.name);
        let pts = front_marks(problem, f)?;
        let passive = f
            .passive
            .as_ref()
            .and_then(|c| c.objective)
            .map(|o| o.value);
        plots::front(
            &out.join(&img),
            &format!("{obj} against the limit of `{}`", f.spec.name),
            &f.spec.what(&opt.constraints),
            &format!("{obj} ({u})"),
            &pts,
            passive,
        )?;
        w(s, format!("![front {}]({img})\n", f.spec.name));
    }
    Ok(())
}

/// Where lightly damped closed-loop modes come from, and each design's least damped modes.
fn resonances_section(s: &mut String, loaded: &Loaded, problem: &Problem, r: &Results) {
    w(
        s,
        "## Where lightly damped closed-loop modes come from\n".into(),
    );
    let l1 = loaded.cfg.road.l1;
    w(s, format!(
        "The road's harmonic undulation H1 = A_d cos(2π l / l1 + φ) with l1 = {l1} m (`road.l1`, \
         `src/road/profile.rs`) reaches a car at speed v as a pure tone of f = v / l1 Hz; a mode of \
         damped frequency f is driven at resonance at v = f · l1. The sliding-mode law feeds the body's \
         motion back through the suspension; with a large Γ and little low-pass (τ) it cancels the \
         damping of the wheel-hop modes (the wheels then bounce on their tyres almost undamped: ζ ≈ \
         0.005 with the paper's gains on the calibrated car). When a speed of the sweep puts f = v/l1 \
         near such a mode, the harmonic drives it at resonance and the seat sees it: that is the \
         controlled car's seat a_w peak at 25 m/s in results/study_road_classes_calibrated (25 m/s / \
         {l1} m = {:.1} Hz, next to the paper's gains' 10.7 Hz wheel-hop mode, resonant at {:.1} m/s), \
         which the passive car (ζ ≈ 0.26) does not show.\n",
        25.0 / l1,
        10.7 * l1
    ));
    let car = problem.passive_car();
    let mut designs: Vec<(
        String,
        crate::model::ControlParams,
        crate::model::PassiveScales,
    )> = vec![("passive".into(), car.control, car.passive)];
    for c in &r.checks {
        if c.name != "passive" {
            designs.push((c.name.clone(), c.control, c.passive));
        }
    }
    w(s, "Least damped oscillatory modes (0.5–20 Hz) of the linearised closed loop, and the speed at which the harmonic excites each:\n".into());
    w(s, "| design | frequency (Hz) | ζ (-) | dominant | resonant speed v = f·l1 (m/s) | (km/h) |\n|---|---|---|---|---|---|".into());
    for (name, ctrl, passive) in &designs {
        // Each design's own car: its passive factors scale the suspension and seat.
        let modes = match resonance::modes(&problem.scn.model_for(passive), ctrl, l1, 4) {
            Ok(modes) => modes,
            Err(e) => {
                w(
                    s,
                    format!("| {name} | – | – | eigen-solve failed: {e} | – | – |"),
                );
                continue;
            }
        };
        for m in modes {
            w(
                s,
                format!(
                    "| {name} | {:.2} | {:.4} | {} | {:.1} | {:.0} |",
                    m.freq_hz,
                    m.zeta,
                    m.dominant,
                    m.speed_mps,
                    m.speed_mps * 3.6
                ),
            );
        }
    }
    w(s, String::new());
}

/// The Cost section: earlier sessions, this command's work and timings, the files written.
fn cost_section(s: &mut String, r: &Results) {
    let wk = &r.work;
    w(s, "## Cost\n".into());
    for (k, e) in r.earlier.iter().enumerate() {
        let n = |p: &str| e.pointer(p).and_then(|v| v.as_f64()).unwrap_or(f64::NAN);
        w(
            s,
            format!(
                "Session {} that wrote this folder (commit {}): {} candidates ({} rejected as \
                 unstable) and {} instances ({:.3e} instance-steps) in {} backend batches: {:.1} \
                 s in the backend, {:.1} s wall; {:.3} candidates/s and {:.3e} instance-steps/s.\n",
                k + 1,
                e["git_commit"].as_str().unwrap_or("unknown"),
                n("/counts/candidates_evaluated"),
                n("/counts/rejected_unstable"),
                n("/counts/instances"),
                n("/counts/instance_steps"),
                n("/counts/batches"),
                n("/timings/compute_s"),
                n("/timings/wall_s"),
                n("/timings/candidates_per_s"),
                n("/timings/instance_steps_per_s"),
            ),
        );
    }
    w(
        s,
        format!(
        "This command evaluated {} candidates ({} rejected as unstable, never simulated) and {} \
         instances ({:.3e} instance-steps) in {} backend batches: {:.1} s in the backend, {:.1} s \
         wall; {:.3} candidates/s and {:.3e} instance-steps/s of the optimiser's batches (compare \
         `ridesweep bench` on the same machine: results/bench/). Replayed generations of a resumed \
         search cost nothing.\n",
        wk.candidates,
        wk.rejected_unstable,
        wk.instances,
        wk.instance_steps as f64,
        wk.batches,
        wk.compute_s,
        r.wall_s,
        if wk.compute_s > 0.0 { wk.candidates as f64 / wk.compute_s } else { 0.0 },
        if wk.compute_s > 0.0 { wk.instance_steps as f64 / wk.compute_s } else { 0.0 },
    ),
    );
    w(
        s,
        format!(
        "Files: history.csv (every candidate), {}{}manifest.json (config, seeds, version {} at {}, \
         adapter).",
        if r.fronts.is_empty() { "" } else { "front.csv, front_history.csv, " },
        if r.best.is_some() { "best.toml (the chosen values as a config overlay), " } else { "" },
        env!("CARGO_PKG_VERSION"),
        crate::sweep::identity::git_commit()
    ),
    );
}

/// How much of its limit a constraint's out-of-sample verdict uses: a chance constraint's
/// upper bound over p, a risk constraint's estimate over its limit (> 1: violated).
fn used(spec: &crate::config::optimize::ConstraintSpec, v: &ConstraintValue) -> f64 {
    if spec.is_chance() {
        v.upper / v.limit
    } else {
        v.value / v.limit
    }
}

/// "road_holding at 183 % of its limit, travel at 420 %" (violated), or "none violated;
/// closest: travel at 94 % of its limit" (feasible).
fn binding_text(p: &FrontPoint) -> String {
    let Some(c) = &p.check else {
        return format!("{} (no candidate simulated)", p.binds().join(", "));
    };
    if c.judgement.diverged > 0 {
        return "divergence (an instance diverged)".into();
    }
    let pairs: Vec<(&str, f64)> = p
        .constraints
        .iter()
        .zip(&c.judgement.constraints)
        .map(|(k, v)| (k.name.as_str(), used(k, v)))
        .collect();
    let pct = |x: f64| {
        if x.is_finite() {
            format!("{:.0} %", 100.0 * x)
        } else {
            "∞".into()
        }
    };
    let bad: Vec<String> = pairs
        .iter()
        .filter(|(n, _)| p.binds().iter().any(|b| b == n))
        .map(|(n, x)| format!("`{n}` at {} of its limit", pct(*x)))
        .collect();
    if !bad.is_empty() {
        return bad.join(", ");
    }
    match pairs
        .iter()
        .filter(|(_, x)| x.is_finite())
        .max_by(|a, b| a.1.total_cmp(&b.1))
    {
        Some((n, x)) => format!("none violated; closest `{n}` at {} of its limit", pct(*x)),
        None => "none".into(),
    }
}

/// The chart's marks: every checked point, feasible or not.
fn front_marks(problem: &Problem, f: &Front) -> Result<Vec<plots::FrontMark>> {
    let mut pts = Vec::new();
    for p in &f.points {
        let Some(c) = &p.check else { continue };
        let Some(o) = c.objective else { continue };
        let t = table_value(problem, &c.rows, "max_tyre_force.rms")?;
        pts.push(plots::FrontMark {
            limit: p.limit,
            value: o.value,
            lower: o.lower,
            upper: o.upper,
            label: format!("  tyre {:.0} N", t.map_or(f64::NAN, |t| t.value)),
            feasible: p.feasible(),
        });
    }
    Ok(pts)
}

/// A front's section: what each point is, its table, and what each step of allowance buys.
fn front_section(s: &mut String, problem: &Problem, f: &Front, r: &Results) -> Result<()> {
    let opt = problem.opt;
    let obj = opt.objective.label();
    let u = unit_of(&opt.objective.metric);
    let lu = f.spec.limit_unit(&opt.constraints);
    let _ = writeln!(
        s,
        "## Front over `{}`: {}\n",
        f.spec.name,
        f.spec.what(&opt.constraints)
    );
    let _ = writeln!(
        s,
        "Each point: the search repeated with that limit ({} generations of {}, {} roads), \
         warm-started from the previous point's best or least-infeasible candidate (the first \
         point from the main search's). The point's best (feasible on the estimates), or where \
         nothing was, its least-infeasible candidate (smallest total relative violation, ties \
         by the objective) is checked on {} fresh roads (the same for every point): an \
         infeasible point still shows its numbers, marked infeasible (hollow in the chart).\n",
        opt.front.generations,
        opt.population(),
        opt.roads_max(),
        r.front_oos_roads
    );
    let _ = writeln!(
        s,
        "| limit ({lu}) | status | chosen | values | in sample {obj} ({u}) | out of sample {obj} \
         ({u}, interval) | P95 tyre load (N) | P95 travel (m) | constraints out of sample |\n\
         |---|---|---|---|---|---|---|---|---|"
    );
    for p in &f.points {
        let (how, vals, ins) = match &p.chosen {
            Some((e, how)) => (
                how.name().replace('_', " "),
                values_text(problem, &e.values),
                format!("{} ({} roads)", f4(e.objective()), e.roads),
            ),
            None => ("—".into(), "—".into(), "—".into()),
        };
        let (o, tyre, travel, cons) = oos_cells(problem, &p.constraints, p.check.as_ref())?;
        let _ = writeln!(
            s,
            "| {} | {} | {how} | {vals} | {ins} | {o} | {tyre} | {travel} | {cons} |",
            f4(p.limit),
            p.status()
        );
        if let Some(c) = &p.passive {
            let (o, tyre, travel, cons) = oos_cells(problem, &p.constraints, Some(c))?;
            let _ = writeln!(
                s,
                "| {} | passive: {} | passive | passive suspension | not searched | {o} | {tyre} \
                 | {travel} | {cons} |",
                f4(p.limit),
                p.passive_status().unwrap_or_default()
            );
        }
    }
    let _ = writeln!(s);
    // What each step buys: the objective against the previous step's.
    let _ = writeln!(
        s,
        "### What each step of allowance buys (`{}`)\n\n\
         Out of sample, on the fronts' {} fresh roads; a negative change is a better {obj}. \
         The last three columns compare each step with the passive car on the same roads \
         ({}), and say whether the two {} % intervals overlap (overlapping: the difference is \
         not shown).\n\n\
         | step | limit ({lu}) | {obj} ({u}) | binding constraints | change of the limit ({lu}) \
         | change of {obj} ({u}) | change (%) | against passive ({u}) | against passive (%) \
         | intervals vs passive |\n|---|---|---|---|---|---|---|---|---|---|",
        f.spec.name,
        r.front_oos_roads,
        f.passive.as_ref().map_or("not checked".into(), |c| format!(
            "{obj} = {} {u}",
            est(c.objective)
        )),
        100.0 * problem.sw.exceedance.level
    );
    let mut prev: Option<(f64, f64)> = None;
    for (k, p) in f.points.iter().enumerate() {
        let value = p
            .check
            .as_ref()
            .and_then(|c| c.objective)
            .map_or(f64::NAN, |o| o.value);
        let (dl, dv, dp) = match prev {
            Some((l0, v0)) => (
                format!("{:+.4}", p.limit - l0),
                if (value - v0).is_finite() {
                    format!("{:+.4}", value - v0)
                } else {
                    "—".into()
                },
                if ((value - v0) / v0).is_finite() {
                    format!("{:+.1}", 100.0 * (value / v0 - 1.0))
                } else {
                    "—".into()
                },
            ),
            None => ("— (first step)".into(), "—".into(), "—".into()),
        };
        let (pv, pp, ov) = match against_passive(p) {
            Some(a) => (
                format!("{:+.4}", a.change),
                percent_or_dash(a.percent, ""),
                if a.overlap {
                    "overlap".to_string()
                } else {
                    "do not overlap".to_string()
                },
            ),
            None => ("—".into(), "—".into(), "—".into()),
        };
        let _ = writeln!(
            s,
            "| {} | {} | {}{} | {} | {dl} | {dv} | {dp} | {pv} | {pp} | {ov} |",
            k + 1,
            f4(p.limit),
            f4(value),
            if p.feasible() { "" } else { " (infeasible)" },
            binding_text(p)
        );
        prev = Some((p.limit, value));
    }
    let _ = writeln!(s);
    Ok(())
}

/// A check's cells of the front table: objective with interval, tyre load and travel P95,
/// and each constraint's verdict against `constraints`.
fn oos_cells(
    problem: &Problem,
    constraints: &[crate::config::optimize::ConstraintSpec],
    check: Option<&Checked>,
) -> Result<(String, String, String, String)> {
    let Some(c) = check else {
        return Ok(("—".into(), "—".into(), "—".into(), "—".into()));
    };
    let t = table_value(problem, &c.rows, "max_tyre_force.rms")?;
    let tr = table_value(problem, &c.rows, "max_travel.peak")?;
    Ok((
        est(c.objective),
        f4(t.map_or(f64::NAN, |t| t.value)),
        f4(tr.map_or(f64::NAN, |t| t.value)),
        c.judgement
            .constraints
            .iter()
            .zip(constraints)
            .map(|(v, k)| {
                format!(
                    "{} {} ({} of limit)",
                    k.name,
                    if v.holds { "holds" } else { "violated" },
                    if used(k, v).is_finite() {
                        format!("{:.0} %", 100.0 * used(k, v))
                    } else {
                        "—".into()
                    }
                )
            })
            .collect::<Vec<_>>()
            .join(", "),
    ))
}

/// A signed percentage (`+3.2 %`), or a dash where the reference is 0 and no relative
/// change exists (a smooth road, `c = 0`: every a_w is 0 and 0/0 would print "NaN %").
fn percent_or_dash(p: f64, unit: &str) -> String {
    if p.is_finite() {
        format!("{p:+.1}{unit}")
    } else {
        "— (the reference is 0: no relative change)".into()
    }
}

/// A front point's objective against the passive car's on the same fresh roads.
pub struct AgainstPassive {
    /// The point's out-of-sample objective with its interval.
    pub point: super::risk::Estimate,
    /// The passive car's.
    pub passive: super::risk::Estimate,
    /// point − passive (objective unit; negative: better than passive).
    pub change: f64,
    /// The same in % of the passive car's.
    pub percent: f64,
    /// The two intervals overlap (the difference is not shown).
    pub overlap: bool,
}

/// The comparison of a point's check with the passive car's (None if either is missing or
/// diverged).
pub fn against_passive(p: &FrontPoint) -> Option<AgainstPassive> {
    let a = p.check.as_ref()?.objective?;
    let b = p.passive.as_ref()?.objective?;
    Some(AgainstPassive {
        point: a,
        passive: b,
        change: a.value - b.value,
        percent: 100.0 * (a.value / b.value - 1.0),
        overlap: a.lower <= b.upper && b.lower <= a.upper,
    })
}

/// The plain sentence of one front for the Result section: its first feasible step (or
/// none), its best feasible step against the passive car on the same roads with the
/// intervals, and what binds at the steps beyond.
fn front_result(problem: &Problem, f: &Front, r: &Results) -> String {
    let opt = problem.opt;
    let obj = opt.objective.label();
    let u = unit_of(&opt.objective.metric);
    let lu = f.spec.limit_unit(&opt.constraints);
    let lim = |p: &FrontPoint| format!("{} {lu}", f4(p.limit));
    let mut t = format!(
        "- **Front over `{}`** ({}; {} steps {}–{} {lu}, out of sample on the fronts' {} fresh \
         roads",
        f.spec.name,
        f.spec.what(&opt.constraints),
        f.points.len(),
        f4(f.spec.lo),
        f4(f.spec.hi),
        r.front_oos_roads
    );
    if let Some(c) = &f.passive {
        let tyre = table_value(problem, &c.rows, "max_tyre_force.rms")
            .ok()
            .flatten()
            .map_or(f64::NAN, |t| t.value);
        t.push_str(&format!(
            "; the passive car there: {obj} = {} {u}, P95 tyre load {} N",
            est(c.objective),
            f4(tyre)
        ));
    }
    t.push_str("): ");
    let feasible: Vec<&FrontPoint> = f.points.iter().filter(|p| p.feasible()).collect();
    let Some(first) = feasible.first() else {
        let binds: Vec<String> = f
            .points
            .iter()
            .map(|p| format!("at {} {}", lim(p), binding_text(p)))
            .collect();
        t.push_str(&format!(
            "**no step is feasible out of sample**; what binds: {}.",
            binds.join("; ")
        ));
        return t;
    };
    let best = feasible
        .iter()
        .filter(|p| p.check.as_ref().and_then(|c| c.objective).is_some())
        .min_by(|a, b| {
            let v = |p: &FrontPoint| {
                p.check
                    .as_ref()
                    .and_then(|c| c.objective)
                    .map_or(f64::INFINITY, |o| o.value)
            };
            v(a).total_cmp(&v(b))
        })
        .copied()
        .unwrap_or(first);
    t.push_str(&format!("first feasible step {}; ", lim(first)));
    match against_passive(best) {
        Some(a) => t.push_str(&format!(
            "best feasible step {}: {obj} = {} {u} against the passive car's {} {u} on the same \
             roads ({:+.4} {u}, {}); the 95 % intervals {}.",
            lim(best),
            est(Some(a.point)),
            est(Some(a.passive)),
            a.change,
            percent_or_dash(a.percent, " %"),
            if a.overlap {
                "overlap: the improvement over the passive car is not shown"
            } else if a.change < 0.0 {
                "do not overlap: better than the passive car"
            } else {
                "do not overlap: worse than the passive car"
            }
        )),
        None => t.push_str(&format!("best feasible step {}.", lim(best))),
    }
    // Steps come in the order LO..HI: "beyond" the best step is after it.
    let at = f
        .points
        .iter()
        .position(|p| std::ptr::eq(p, best))
        .unwrap_or(0);
    let infeasible = |range: &[FrontPoint]| -> Vec<String> {
        range
            .iter()
            .filter(|p| !p.feasible())
            .map(|p| format!("at {} {}", lim(p), binding_text(p)))
            .collect()
    };
    let (before, beyond) = (infeasible(&f.points[..at]), infeasible(&f.points[at + 1..]));
    if !before.is_empty() {
        t.push_str(&format!(" Before it, infeasible: {}.", before.join("; ")));
    }
    if beyond.is_empty() {
        t.push_str(" No step beyond it is infeasible.");
    } else {
        t.push_str(&format!(" Beyond it: {}.", beyond.join("; ")));
    }
    t
}

/// The names of the designs a check holds (for tests).
pub fn check_names(c: &[Checked]) -> Vec<String> {
    c.iter().map(|c| c.name.clone()).collect()
}
