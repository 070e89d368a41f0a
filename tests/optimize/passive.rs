//! A passive suspension factor as a design variable (`b_susp_scale`, with Γ and τ): the
//! search reaches the fake's optimum, best.toml writes the `[model]` dampers it stands for,
//! and no candidate whose scaled car is unstable (or breaks the RK4 step limit) is ever
//! simulated.

use crate::fake;

use fake::{args, best_value, write_config, FakeOpt, B_SUSP_OPT};
use ridesweep::cli::optimize_cmd::run_with_backend;
use ridesweep::sim::Scenario;

#[test]
fn b_susp_scale_is_a_design_variable_and_no_unstable_car_is_simulated() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_config(dir.path(), "a.toml", "", "");
    // Up to 300 × the paper's dampers: from ≈ 100 × the controlled car is unstable, from
    // ≈ 600 × the RK4 step limit falls below dt (`ridesweep modes`).
    let text = std::fs::read_to_string(&cfg).unwrap().replace(
        "tau = { lo = 0.1,",
        "b_susp_scale = { lo = 0.3, hi = 300.0, scale = \"log\", start = 1.0 }\ntau = { lo = 0.1,",
    );
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("out");
    let fake = FakeOpt::default();
    run_with_backend(&args(&cfg, &out, false, vec![]), &fake).unwrap();

    let best = std::fs::read_to_string(out.join("best.toml")).unwrap();
    let b = best_value(&best, "b_susp");
    // The file's front damper is 2015 N·s/m: best.toml holds 2015 × the factor.
    let factor = b / 2015.0;
    assert!(
        (factor / B_SUSP_OPT).ln().abs() < 0.3,
        "b_susp_scale = {factor}\n{best}"
    );
    let loaded = ridesweep::config::load_config(&out.join("best.toml")).unwrap();
    assert_eq!(loaded.model.b_susp[2], 935.0 * factor, "{best}");
    assert!(best.contains("b_susp_scale = "), "{best}");

    // Never simulated unstable: every simulated instance's car (its factors) and
    // controller is linearly stable with dt inside the RK4 step limit.
    let loaded = ridesweep::optimize::load(&cfg).unwrap();
    let scn = Scenario::new(loaded.cfg.clone()).unwrap();
    let seen = fake.seen.lock().unwrap();
    let mut factors: Vec<f64> = seen.iter().map(|p| p.passive.b_susp).collect();
    factors.sort_by(f64::total_cmp);
    factors.dedup();
    assert!(factors.len() > 10, "{factors:?}");
    for p in seen.iter() {
        let s = scn.scaled_for(&p.passive);
        let eig = s.eigenvalues(&p.control).unwrap();
        let max_re = eig.iter().map(|l| l.re).fold(f64::NEG_INFINITY, f64::max);
        assert!(max_re <= 0.0, "unstable car simulated: {:?}", p.passive);
        assert!(
            s.step_limit(&p.control).unwrap() >= scn.dt,
            "{:?}",
            p.passive
        );
    }
    // … and the search did meet such cars, recorded as rejected.
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let head: Vec<&str> = hist.lines().next().unwrap().split(',').collect();
    let stable = head.iter().position(|h| *h == "stable").unwrap();
    let rejected = hist
        .lines()
        .skip(1)
        .filter(|l| l.split(',').nth(stable) == Some("0"))
        .count();
    assert!(rejected > 0, "no unstable candidate met:\n{hist}");
}
