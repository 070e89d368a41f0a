//! The files of an optimisation folder besides the history: `best.toml` (a config overlay
//! of the chosen values), `front.csv` and `manifest.json`.

use std::path::{Component, Path, PathBuf};

use serde_json::json;

use crate::error::{Error, Result};
use crate::sweep::fsio::write_atomic;
use crate::sweep::table::num;

use super::check::Checked;
use super::columns::unit_of;
use super::driver::Results;
use super::evaluate::Problem;
use super::history::Evaluated;
use super::validate::Loaded;
use crate::model::PassiveScales;

/// `to` relative to folder `from` (both made absolute first).
pub fn relative(from: &Path, to: &Path) -> Result<PathBuf> {
    let abs =
        |p: &Path| -> Result<PathBuf> { std::fs::canonicalize(p).map_err(|e| Error::io(p, e)) };
    let (from, to) = (abs(from)?, abs(to)?);
    let a: Vec<Component> = from.components().collect();
    let b: Vec<Component> = to.components().collect();
    let common = a.iter().zip(&b).take_while(|(x, y)| x == y).count();
    let mut out = PathBuf::new();
    for _ in common..a.len() {
        out.push("..");
    }
    for c in &b[common..] {
        out.push(c.as_os_str());
    }
    Ok(out)
}

fn fmt(x: f64) -> String {
    crate::sweep::number::fmt(x)
}

/// The verdict on one constraint, for people: "travel: P(max_travel.peak > 0.1 m) = 0 %
/// (upper 0.94 %) ≤ 1 %: holds".
pub fn constraint_text(problem: &Problem, c: &Checked, k: usize) -> String {
    let spec = &problem.opt.constraints.get(k);
    let v = &c.judgement.constraints[k];
    let holds = if v.holds { "holds" } else { "VIOLATED" };
    match spec {
        Some(s) if s.is_chance() => format!(
            "{}: P({} > {} {}) = {:.2} % (upper bound {:.2} %) vs {:.2} %: {holds}",
            s.name,
            s.metric,
            fmt(s.above.unwrap_or(f64::NAN)),
            unit_of(&s.metric),
            100.0 * v.value,
            100.0 * v.upper,
            100.0 * v.limit
        ),
        Some(s) => format!(
            "{}: {} = {:.4} {u} vs limit {:.4} {u}: {holds}",
            s.name,
            s.risk().label(),
            v.value,
            v.limit,
            u = unit_of(&s.metric)
        ),
        None => String::new(),
    }
}

/// `best.toml`: `base` = the config's own base (resolved from the output folder), the
/// config file's own sections except `[sweep]` and `[optimize]`, and the chosen values in
/// `[controller]`, each with a comment (value, objective, constraints).
pub fn best_toml(
    loaded: &Loaded,
    out: &Path,
    problem: &Problem,
    r: &Results,
) -> Result<Option<String>> {
    let Some(best) = &r.best else {
        return Ok(None);
    };
    let path = &loaded.path;
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let mut top: toml::Table =
        toml::from_str(&text).map_err(|e| crate::config::load::toml_error(&text, path, e))?;
    let base = top.remove("base");
    top.remove("sweep");
    top.remove("optimize");
    let mut ctl = match top.remove("controller") {
        Some(toml::Value::Table(t)) => t,
        _ => toml::Table::new(),
    };
    let mut model = match top.remove("model") {
        Some(toml::Value::Table(t)) => t,
        _ => toml::Table::new(),
    };
    let fam = |n: &str| n.split('[').next().unwrap_or(n).to_string();
    let is_passive = |n: &str| PassiveScales::NAMES.contains(&n);
    let families: Vec<String> = {
        let mut f: Vec<String> = problem
            .space
            .names
            .iter()
            .filter(|n| !is_passive(n))
            .map(|n| fam(n))
            .collect();
        f.dedup();
        f
    };
    // The passive factors become the `[model]` values they stand for (the file's value ×
    // the factor, as the simulation applies it).
    let passive_names: Vec<&String> = problem
        .space
        .names
        .iter()
        .filter(|n| is_passive(n))
        .collect();
    for n in &passive_names {
        model.remove(n.trim_end_matches("_scale"));
    }
    for f in &families {
        ctl.remove(f);
    }
    let mut s = header_comments(loaded, problem, r, best);
    base_line(&mut s, loaded, out, base, &text)?;
    if !top.is_empty() {
        s.push('\n');
        s.push_str(&toml::to_string(&top).map_err(|e| Error::Other(format!("best.toml: {e}")))?);
    }
    s.push_str("\n[controller]\n");
    if !ctl.is_empty() {
        s.push_str(&toml::to_string(&ctl).map_err(|e| Error::Other(format!("best.toml: {e}")))?);
    }
    controller_lines(&mut s, loaded, problem, best, &families);
    model_lines(&mut s, loaded, problem, best, &passive_names, &model)?;
    Ok(Some(s))
}

/// The comment lines that open best.toml: source, generations, seed, objective, constraints.
fn header_comments(loaded: &Loaded, problem: &Problem, r: &Results, best: &Evaluated) -> String {
    let path = &loaded.path;
    let mut s = String::new();
    s.push_str(&format!(
        "# ridesweep optimize: the best design of {} ({} generations, seed {}).\n",
        path.file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        r.rows.iter().map(|e| e.generation + 1).max().unwrap_or(0),
        loaded.opt.seed
    ));
    s.push_str("# A config overlay with no sweep section: use it as the `base` of a sweep on other roads.\n");
    let best_check = r.checks.iter().find(|c| c.name == "best");
    let obj_label = loaded.opt.objective.label();
    let u = unit_of(&loaded.opt.objective.metric);
    s.push_str(&format!(
        "# Objective {obj_label}: in-sample {:.4} {u} on {} roads",
        best.objective(),
        best.roads
    ));
    if let Some(o) = best_check.and_then(|c| c.objective) {
        s.push_str(&format!(
            "; out of sample {:.4} {u} [{:.4}, {:.4}] on {} fresh roads",
            o.value, o.lower, o.upper, r.oos_roads
        ));
    }
    s.push('\n');
    if let Some(c) = best_check {
        for k in 0..loaded.opt.constraints.len() {
            s.push_str(&format!("# {}\n", constraint_text(problem, c, k)));
        }
    }
    s
}

/// The `base = ...` line: the config's own base, relative to the output folder.
fn base_line(
    s: &mut String,
    loaded: &Loaded,
    out: &Path,
    base: Option<toml::Value>,
    text: &str,
) -> Result<()> {
    let path = &loaded.path;
    if let Some(b) = base {
        let b = b.as_str().ok_or_else(|| Error::Config {
            file: path.clone(),
            key: "base".into(),
            line: crate::config::key_line(text, "base"),
            message: "expected a file name".into(),
        })?;
        let target = path.parent().unwrap_or(Path::new(".")).join(b);
        let rel = relative(out, &target)?;
        s.push_str(&format!(
            "base = {}\n",
            toml::Value::String(rel.to_string_lossy().replace('\\', "/"))
        ));
    }
    Ok(())
}

/// The `[controller]` lines of the searched families, each with its searched ranges.
fn controller_lines(
    s: &mut String,
    loaded: &Loaded,
    problem: &Problem,
    best: &Evaluated,
    families: &[String],
) {
    let obj_label = loaded.opt.objective.label();
    let u = unit_of(&loaded.opt.objective.metric);
    let fam = |n: &str| n.split('[').next().unwrap_or(n).to_string();
    let ctrl = problem.control(&best.values);
    for f in families {
        let (line, unit) = match f.as_str() {
            "gamma" => (
                format!(
                    "gamma = [{}, {}, {}]",
                    num_toml(ctrl.gamma[0]),
                    num_toml(ctrl.gamma[1]),
                    num_toml(ctrl.gamma[2])
                ),
                "1/s",
            ),
            "alpha" => (
                format!(
                    "alpha = [{}, {}, {}]",
                    num_toml(ctrl.alpha[0]),
                    num_toml(ctrl.alpha[1]),
                    num_toml(ctrl.alpha[2])
                ),
                "1/s",
            ),
            "tau" => (format!("tau = {}", num_toml(ctrl.tau)), "s"),
            _ => (
                format!("force_limit = {}", num_toml(ctrl.force_limit)),
                "N per corner",
            ),
        };
        let ranges: Vec<String> = problem
            .space
            .names
            .iter()
            .zip(&problem.space.vars)
            .zip(&best.values)
            .filter(|((n, _), _)| fam(n) == *f)
            .map(|((n, v), x)| {
                format!(
                    "{n} = {} {unit} (searched {}–{} {unit}, {} scale)",
                    fmt(*x),
                    fmt(v.lo),
                    fmt(v.hi),
                    match v.scale {
                        crate::config::optimize::Scale::Linear => "linear",
                        crate::config::optimize::Scale::Log => "log",
                    }
                )
            })
            .collect();
        s.push_str(&format!(
            "{line}  # {}; {obj_label} {:.4} {u} in sample\n",
            ranges.join(", "),
            best.objective()
        ));
    }
}

/// The `[model]` section: the file's own values, then the passive factors as the values they scale.
fn model_lines(
    s: &mut String,
    loaded: &Loaded,
    problem: &Problem,
    best: &Evaluated,
    passive_names: &[&String],
    model: &toml::Table,
) -> Result<()> {
    let obj_label = loaded.opt.objective.label();
    let u = unit_of(&loaded.opt.objective.metric);
    if !passive_names.is_empty() || !model.is_empty() {
        s.push_str("\n[model]\n");
        if !model.is_empty() {
            s.push_str(
                &toml::to_string(model).map_err(|e| Error::Other(format!("best.toml: {e}")))?,
            );
        }
        let d = problem.design(&best.values);
        let m = &loaded.cfg.model;
        for (n, x) in problem.space.names.iter().zip(&best.values) {
            let (key, file, unit): (&str, Vec<f64>, &str) = match n.as_str() {
                "k_susp_scale" => ("k_susp", m.k_susp.to_vec(), "N/m"),
                "b_susp_scale" => ("b_susp", m.b_susp.to_vec(), "N·s/m"),
                "k_seat_scale" => ("k_seat", vec![m.k_seat], "N/m"),
                "b_seat_scale" => ("b_seat", vec![m.b_seat], "N·s/m"),
                _ => continue,
            };
            let f = d.passive.get(n).unwrap_or(1.0);
            let v: Vec<String> = file.iter().map(|k| num_toml(k * f)).collect();
            let line = if v.len() == 1 {
                format!("{key} = {}", v[0])
            } else {
                format!("{key} = [{}]", v.join(", "))
            };
            let var = problem
                .space
                .names
                .iter()
                .position(|k| k == n)
                .map(|j| &problem.space.vars[j]);
            s.push_str(&format!(
                "{line}  # {unit}: {n} = {} × the file's {} (searched {}–{}); {obj_label} {:.4} {u} in sample\n",
                fmt(*x),
                file.iter().map(|k| fmt(*k)).collect::<Vec<_>>().join(", "),
                var.map_or("—".into(), |v| fmt(v.lo)),
                var.map_or("—".into(), |v| fmt(v.hi)),
                best.objective()
            ));
        }
    }
    Ok(())
}

fn num_toml(x: f64) -> String {
    // TOML floats need a decimal point or exponent; `{:?}` keeps the round trip.
    let s = format!("{x:?}");
    if s.contains(['.', 'e', 'E']) || s.contains("inf") || s.contains("nan") {
        s
    } else {
        format!("{s}.0")
    }
}

/// `front.csv`: one row per front point, numbers whether it is feasible or not: its chosen
/// candidate (`best`, else `least_infeasible`), that candidate's variables and in-sample
/// objective, and its out-of-sample objective with interval, constraints and tyre / travel
/// P95. `status` is `feasible` or `infeasible (binds: …)` (quoted: it may hold commas).
/// After each point, a row `chosen = passive`: the passive car on the same fresh roads,
/// judged against that point's limits (no variables, no in-sample objective).
pub fn front_csv(problem: &Problem, r: &Results) -> Result<String> {
    let mut head: Vec<String> = ["front", "limit", "status", "chosen"]
        .map(String::from)
        .to_vec();
    head.extend(problem.space.names.iter().cloned());
    head.extend(
        [
            "in_sample_objective",
            "oos_objective",
            "oos_lower",
            "oos_upper",
        ]
        .map(String::from),
    );
    for c in &problem.opt.constraints {
        for f in ["value", "upper", "limit", "holds"] {
            head.push(format!("{}.{f}", c.name));
        }
    }
    head.extend(["oos_tyre_p95_n", "oos_travel_p95_m"].map(String::from));
    let mut w = csv::Writer::from_writer(Vec::new());
    let csv_err = |e: csv::Error| Error::Other(format!("front.csv: {e}"));
    w.write_record(&head).map_err(csv_err)?;
    let dim = problem.space.dim();
    let n_cons = problem.opt.constraints.len();
    for f in &r.fronts {
        for p in &f.points {
            let mut row = vec![f.spec.name.clone(), num(p.limit), p.status()];
            match &p.chosen {
                Some((e, how)) => {
                    row.push(how.name().into());
                    row.extend(e.values.iter().map(|v| num(*v)));
                    row.push(num(e.objective()));
                }
                None => {
                    row.push(String::new());
                    row.extend(std::iter::repeat_n(String::new(), dim + 1));
                }
            }
            oos_fields(problem, p.check.as_ref(), n_cons, &mut row)?;
            w.write_record(&row).map_err(csv_err)?;
            // The passive car on the same fresh roads, judged against this point's limits.
            if let Some(c) = &p.passive {
                let mut row = vec![
                    f.spec.name.clone(),
                    num(p.limit),
                    p.passive_status().unwrap_or_default(),
                    "passive".into(),
                ];
                row.extend(std::iter::repeat_n(String::new(), dim + 1));
                oos_fields(problem, Some(c), n_cons, &mut row)?;
                w.write_record(&row).map_err(csv_err)?;
            }
        }
    }
    let bytes = w
        .into_inner()
        .map_err(|e| Error::Other(format!("front.csv: {e}")))?;
    String::from_utf8(bytes).map_err(|e| Error::Other(format!("front.csv: {e}")))
}

/// The out-of-sample fields of a front.csv row: objective with interval, each constraint
/// (value, upper, limit, holds), tyre and travel P95; empty fields without a check.
fn oos_fields(
    problem: &Problem,
    check: Option<&Checked>,
    n_cons: usize,
    row: &mut Vec<String>,
) -> Result<()> {
    match check {
        Some(c) => {
            let o = c.objective;
            row.push(o.map_or(String::new(), |o| num(o.value)));
            row.push(o.map_or(String::new(), |o| num(o.lower)));
            row.push(o.map_or(String::new(), |o| num(o.upper)));
            for v in &c.judgement.constraints {
                row.extend([
                    num(v.value),
                    num(v.upper),
                    num(v.limit),
                    (v.holds as u8).to_string(),
                ]);
            }
            for m in ["max_tyre_force.rms", "max_travel.peak"] {
                let t = super::check::table_value(problem, &c.rows, m)?;
                row.push(t.map_or(String::new(), |t| num(t.value)));
            }
        }
        None => row.extend(std::iter::repeat_n(String::new(), 3 + 4 * n_cons + 2)),
    }
    Ok(())
}

/// `manifest.json`.
pub fn manifest(loaded: &Loaded, problem: &Problem, r: &Results) -> Result<String> {
    let w = &r.work;
    let steps_per_s = if w.compute_s > 0.0 {
        w.instance_steps as f64 / w.compute_s
    } else {
        0.0
    };
    let cand_s = if w.compute_s > 0.0 {
        w.candidates as f64 / w.compute_s
    } else {
        0.0
    };
    let checked = |c: &Checked| {
        json!({
            "name": c.name,
            "values": c.values,
            "objective": c.objective.map(|o| json!({"value": o.value, "lower": o.lower, "upper": o.upper})),
            "feasible": c.judgement.feasible(),
            "constraints": c.judgement.constraints.iter().map(|v| json!({
                "value": v.value, "upper": v.upper, "limit": v.limit, "holds": v.holds
            })).collect::<Vec<_>>(),
        })
    };
    let v = json!({
        "program": "ridesweep optimize",
        "version": env!("CARGO_PKG_VERSION"),
        "git_commit": crate::sweep::identity::git_commit(),
        "generator": crate::road::rng::GENERATOR_NAME,
        "optimiser": "CMA-ES (crate cmaes 0.2, ask/tell by deterministic replay)",
        "sweep_seed": loaded.sw.seed,
        "optimize_seed": loaded.opt.seed,
        "out_of_sample_seed": super::evaluate::out_of_sample_seed(loaded.sw.seed, 0),
        "variables": problem.space.names,
        "backend": r.backend,
        "counts": {
            "candidates_evaluated": w.candidates,
            "rejected_unstable": w.rejected_unstable,
            "instances": w.instances,
            "instance_steps": w.instance_steps,
            "batches": w.batches,
            "recorded_candidates": r.rows.len(),
        },
        "timings": {
            "wall_s": r.wall_s,
            "compute_s": w.compute_s,
            "candidates_per_s": cand_s,
            "instance_steps_per_s": steps_per_s,
        },
        "earlier_sessions": r.earlier,
        "terminated_early": r.terminated,
        "best": r.best.as_ref().map(|b| json!({"values": b.values, "in_sample_objective": b.objective(), "roads": b.roads})),
        "infeasible_binding": r.binding.as_ref().map(|b| b.0.clone()),
        "out_of_sample_roads": r.oos_roads,
        "out_of_sample": r.checks.iter().map(checked).collect::<Vec<_>>(),
        "fronts": r.fronts.iter().map(|f| json!({
            "constraint": f.spec.name,
            "points": f.points.iter().map(|p| json!({
                "limit": p.limit,
                "status": p.status(),
                "chosen": p.chosen.as_ref().map(|(e, how)| json!({
                    "how": how.name(),
                    "values": e.values,
                    "in_sample_objective": e.objective(),
                    "roads": e.roads,
                })),
                "check": p.check.as_ref().map(checked),
                "passive": p.passive.as_ref().map(checked),
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "config": loaded.cfg,
    });
    serde_json::to_string_pretty(&v).map_err(|e| Error::Other(format!("manifest: {e}")))
}

/// Removes the front files of an earlier session that this one does not write again (a
/// finished design resumed without `--front`, or with other fronts): front.csv and
/// `front_NAME.svg` would otherwise stand beside a manifest and report that do not name
/// them. They are derived files, written by `optimize` into its own folder; the rows they
/// came from stay in front_history.csv, which a resume with the same `--front` replays.
fn remove_stale_fronts(out: &Path, r: &Results) -> Result<()> {
    let keep: Vec<String> = r
        .fronts
        .iter()
        .map(|f| format!("front_{}.svg", f.spec.name))
        .collect();
    let entries = std::fs::read_dir(out).map_err(|e| Error::io(out, e))?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let stale_csv = name == "front.csv" && r.fronts.is_empty();
        let stale_svg =
            name.starts_with("front_") && name.ends_with(".svg") && !keep.contains(&name);
        if stale_csv || stale_svg {
            std::fs::remove_file(e.path()).map_err(|err| Error::io(&e.path(), err))?;
        }
    }
    Ok(())
}

/// Writes best.toml (if any design is feasible), front.csv (if fronts) and manifest.json.
pub fn write_all(loaded: &Loaded, out: &Path, problem: &Problem, r: &Results) -> Result<()> {
    let best_path = out.join("best.toml");
    match best_toml(loaded, out, problem, r)? {
        Some(t) => write_atomic(&best_path, t.as_bytes())?,
        None => {
            // A best.toml of an earlier, resumed session would now be stale.
            if best_path.exists() {
                std::fs::remove_file(&best_path).map_err(|e| Error::io(&best_path, e))?;
            }
        }
    }
    if !r.fronts.is_empty() {
        write_atomic(&out.join("front.csv"), front_csv(problem, r)?.as_bytes())?;
    }
    remove_stale_fronts(out, r)?;
    write_atomic(
        &out.join("manifest.json"),
        manifest(loaded, problem, r)?.as_bytes(),
    )
}
