//! The rehearsal backend (`--backend synthetic`, `src/sim/synthetic_backend.rs`): a sweep
//! runs end to end through the backend factory the CLI uses, says plainly that it is not
//! physics, and its statistics match the closed form within their intervals.

use crate::common::sweep_fake::*;
use ridesweep::cli::run_cmd::{self, BackendArg};
use ridesweep::sim::synthetic_backend::{A_W_SEAT, CONTROL_FACTOR, C_REF, SIGMA, V_REF};
use statrs::distribution::{ContinuousCDF, Normal};

/// 1000 roads at the paper's C (0.9527e-6 m³) and speed (20 m/s), passive and controlled.
const SYNTH: &str = r#"
[sweep]
instances = 1000
seed = 18
sampling = "random"
batch = 400

[[sweep.scenario]]
name = "passive"
controller = "passive"

[[sweep.scenario]]
name = "smc"
controller = "sliding_mode"

[sweep.exceedance]
comfort_a_w = 0.315
level = 0.95
method = "wilson"

[sweep.sensitivity]
outputs = []
"#;

fn summary_row(dir: &std::path::Path, scenario: &str, name: &str) -> Vec<(String, String)> {
    let text = read(&dir.join("summary.csv"));
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let row = lines
        .map(|l| {
            head.iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect::<Vec<_>>()
        })
        .find(|r| r[0].1 == scenario && r[2].1 == name)
        .unwrap_or_else(|| panic!("no summary row {scenario} / {name}"));
    row
}

fn get(row: &[(String, String)], col: &str) -> f64 {
    row.iter()
        .find(|(k, _)| k == col)
        .unwrap()
        .1
        .parse()
        .unwrap()
}

#[test]
fn synthetic_sweep_runs_end_to_end_and_matches_its_closed_form() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "synth.toml", SYNTH);
    let out = t.path().join("o");
    let mut args = run_args(&cfg, &out);
    args.backend = BackendArg::Synthetic;
    run_cmd::run_with_factory(&args, run_cmd::default_backend).unwrap();

    // Plainly marked, in the manifest and the report.
    assert!(read(&out.join("manifest.json")).contains("synthetic: not physics"));
    assert!(read(&out.join("report.md")).contains("**Synthetic: not physics.**"));
    let rows = read(&out.join("instances.csv")).lines().count() - 1;
    assert_eq!(rows, 2000, "1000 points × 2 scenarios");

    let (c, v) = (0.9527e-6, 20.0);
    let n = 1000.0;
    let std_normal = Normal::new(0.0, 1.0).unwrap();
    for (scenario, ctl) in [("passive", 1.0), ("smc", CONTROL_FACTOR)] {
        let median = A_W_SEAT * ctl * (c / C_REF * v / V_REF).sqrt();
        // The sample median against the lognormal's: the order statistic of rank n/2 lies
        // between the population quantiles 0.5 ∓ 3.29·√(0.25/n) (99.9 %, binomial ranks).
        let row = summary_row(&out, scenario, "seat.a_w");
        assert_eq!(get(&row, "n"), n);
        let p50 = get(&row, "p50");
        let dq = 3.29 * (0.25 / n).sqrt();
        let lo = median * (SIGMA * std_normal.inverse_cdf(0.5 - dq)).exp();
        let hi = median * (SIGMA * std_normal.inverse_cdf(0.5 + dq)).exp();
        assert!(
            lo < p50 && p50 < hi,
            "{scenario}: p50 {p50} outside [{lo}, {hi}] around {median}"
        );
        // The exceedance probability against 1 − Φ((ln 0.315 − ln median)/σ), within the
        // summary's own 95 % Wilson interval.
        let ex = summary_row(&out, scenario, "seat.a_w > 0.315");
        let p_true = 1.0 - std_normal.cdf(((0.315f64).ln() - median.ln()) / SIGMA);
        let (l, u) = (get(&ex, "lower"), get(&ex, "upper"));
        assert!(
            l <= p_true && p_true <= u,
            "{scenario}: P = {p_true} outside [{l}, {u}]"
        );
    }
}

#[test]
fn synthetic_rows_are_reproducible_and_scale_with_root_c_and_speed() {
    use ridesweep::sim::synthetic_backend::synthetic_metrics;
    use ridesweep::sim::{metric_names, Scenario};
    let cfg =
        ridesweep::config::load::parse_config(&config_text(""), std::path::Path::new("paper.toml"))
            .unwrap();
    let scn = Scenario::new(cfg).unwrap();
    let k = metric_names().iter().position(|n| n == "seat.a_w").unwrap();
    let p = scn.base_instance(12345).unwrap();
    let a = synthetic_metrics(&scn, &p);
    assert_eq!(
        a,
        synthetic_metrics(&scn, &p),
        "a pure function of the instance"
    );
    assert!(a.iter().all(|x| !x.is_nan()), "no column is NaN");
    let mut q = p;
    q.c *= 4.0;
    q.speed *= 0.5; // √(4 · 0.5) = √2
    let b = synthetic_metrics(&scn, &q);
    assert!(
        (b[k] / a[k] - 2f64.sqrt()).abs() < 1e-12,
        "{} / {}",
        b[k],
        a[k]
    );
}
