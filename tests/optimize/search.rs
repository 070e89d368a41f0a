//! The optimiser's search through the same ask/tell path as `ridesweep optimize`, with a
//! fake backend whose objective has a known optimum and noise: it lands there; the same seed
//! gives the same best; a constraint that cannot hold says "infeasible"; an unstable
//! candidate is never simulated; the output folder is refused to another run.

use crate::fake;

use fake::{args, best_value, write_config, FakeOpt, GAMMA_OPT, TAU_OPT};
use ridesweep::cli::optimize_cmd::run_with_backend;
use ridesweep::config::ControllerKind;
use ridesweep::sim::Scenario;

#[test]
fn analytic_optimum_with_noise_is_found_within_tolerance() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_config(dir.path(), "a.toml", "", "");
    let out = dir.path().join("out");
    let fake = FakeOpt::default();
    run_with_backend(&args(&cfg, &out, false, vec![]), &fake).unwrap();
    let best = std::fs::read_to_string(out.join("best.toml")).unwrap();
    let (g, t) = (best_value(&best, "gamma"), best_value(&best, "tau"));
    // Noise of ±0.02 per road × candidate moves the optimum of a parabola of curvature 1 in
    // ln units by well under 0.2.
    assert!((g / GAMMA_OPT).ln().abs() < 0.2, "Γ = {g}\n{best}");
    assert!((t / TAU_OPT).ln().abs() < 0.2, "τ = {t}\n{best}");
    // One backend batch per generation (plus the out-of-sample check).
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let last = hist
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(1)?.parse::<usize>().ok())
        .max()
        .unwrap();
    assert_eq!(
        fake.calls.load(std::sync::atomic::Ordering::SeqCst),
        last + 1 + 1
    );
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("out of sample"), "{report}");
    assert!(out.join("manifest.json").exists() && out.join("convergence.svg").exists());
    // best.toml is an overlay without [sweep] that loads on its own (its base resolves from
    // its own folder).
    assert!(!best.contains("[sweep"), "{best}");
    let loaded = ridesweep::config::load_config(&out.join("best.toml")).unwrap();
    assert_eq!(loaded.controller.kind, ControllerKind::SlidingMode);
    assert!((loaded.controller.gamma[0] - g).abs() < 1e-9 * g);
    assert!(loaded.sweep.is_none());
}

#[test]
fn the_same_seed_gives_the_same_best() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_config(dir.path(), "a.toml", "", "");
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", "generations = 4");
    std::fs::write(&cfg, text).unwrap();
    let mut bests = Vec::new();
    for k in 0..2 {
        let out = dir.path().join(format!("out{k}"));
        run_with_backend(&args(&cfg, &out, false, vec![]), &FakeOpt::default()).unwrap();
        bests.push((
            std::fs::read_to_string(out.join("best.toml")).unwrap(),
            std::fs::read_to_string(out.join("history.csv")).unwrap(),
        ));
    }
    assert_eq!(bests[0], bests[1]);
}

#[test]
fn a_constraint_that_cannot_hold_gives_infeasible_not_a_best() {
    let dir = tempfile::tempdir().unwrap();
    let cons = "[[optimize.constraint]]\nname = \"comfort\"\nmetric = \"seat.a_w\"\nabove = 0.1\np = 0.01\n";
    let cfg = write_config(dir.path(), "a.toml", "", cons);
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", "generations = 3");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("out");
    run_with_backend(&args(&cfg, &out, false, vec![]), &FakeOpt::default()).unwrap();
    assert!(!out.join("best.toml").exists());
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("**Infeasible: constraint `comfort` binds.**"),
        "{report}"
    );
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["infeasible_binding"], "comfort");
    assert!(m["best"].is_null());
}

#[test]
fn a_chance_constraint_moves_the_best_to_its_boundary() {
    // Travel peak 0.05 m · Γ/200 ≤ 0.04 m on every road: Γ ≤ 160, below the free optimum 200.
    let dir = tempfile::tempdir().unwrap();
    let cons = "[[optimize.constraint]]\nname = \"travel\"\nmetric = \"max_travel.peak\"\nabove = 0.04\np = 0.01\n";
    let cfg = write_config(dir.path(), "a.toml", "", cons);
    let out = dir.path().join("out");
    run_with_backend(&args(&cfg, &out, false, vec![]), &FakeOpt::default()).unwrap();
    let best = std::fs::read_to_string(out.join("best.toml")).unwrap();
    let g = best_value(&best, "gamma");
    assert!(g <= 160.0 && g > 100.0, "Γ = {g}\n{best}");
    // 40 fresh roads with no exceedance: the rule-of-three bound 3/40 > 1 %, so the
    // out-of-sample check cannot show the constraint, and the report says so.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("does not hold `travel`"), "{report}");
}

#[test]
fn an_unstable_candidate_is_never_simulated() {
    // τ down to 0.005 s: the paper's controller with τ = 0.01 s is linearly unstable.
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_config(dir.path(), "a.toml", "", "");
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("tau = { lo = 0.1,", "tau = { lo = 0.005,")
        .replace("generations = 12", "generations = 4");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("out");
    let fake = FakeOpt::default();
    run_with_backend(&args(&cfg, &out, false, vec![]), &fake).unwrap();
    let loaded = ridesweep::optimize::load(&cfg).unwrap();
    let scn = Scenario::new(loaded.cfg.clone()).unwrap();
    let seen = fake.seen.lock().unwrap();
    for p in seen.iter().filter(|p| p.control.active) {
        let max_re = scn
            .eigenvalues(&p.control)
            .expect("a simulated candidate's eigen-solve converges")
            .iter()
            .map(|l| l.re)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            max_re <= 0.0,
            "an unstable candidate was simulated: {:?}",
            p.control
        );
    }
    // The history records the rejected ones, and the instance count matches the simulated
    // candidates × their roads (+ the out-of-sample check: start, best, passive).
    let hist = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let head: Vec<&str> = hist.lines().next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
    let (stable, simulated, roads) = (col("stable"), col("simulated"), col("roads"));
    let rows: Vec<Vec<&str>> = hist
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let unstable = rows.iter().filter(|r| r[stable] == "0").count();
    assert!(
        unstable > 0,
        "the range should hold unstable candidates:\n{hist}"
    );
    assert!(rows
        .iter()
        .all(|r| (r[stable] == "1") == (r[simulated] == "1")));
    let searched: usize = rows
        .iter()
        .filter(|r| r[simulated] == "1")
        .map(|r| r[roads].parse::<usize>().unwrap())
        .sum();
    assert_eq!(seen.len(), searched + 3 * 40);
}

#[test]
fn a_folder_holding_an_optimisation_is_refused_without_resume() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_config(dir.path(), "a.toml", "", "");
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", "generations = 1");
    std::fs::write(&cfg, text.clone()).unwrap();
    let out = dir.path().join("out");
    run_with_backend(&args(&cfg, &out, false, vec![]), &FakeOpt::default()).unwrap();
    let before = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let e = run_with_backend(&args(&cfg, &out, false, vec![]), &FakeOpt::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("--resume"), "{e}");
    // Another config is refused even with --resume, naming what changed.
    std::fs::write(&cfg, text.replace("seed = 3", "seed = 4")).unwrap();
    let e = run_with_backend(&args(&cfg, &out, true, vec![]), &FakeOpt::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("optimize.seed"), "{e}");
    assert_eq!(
        std::fs::read_to_string(out.join("history.csv")).unwrap(),
        before
    );
    // A folder of something else is refused too.
    let other = dir.path().join("other");
    std::fs::create_dir(&other).unwrap();
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    assert!(run_with_backend(&args(&cfg, &other, false, vec![]), &FakeOpt::default()).is_err());
}

#[test]
fn a_front_steps_the_limit_and_checks_each_point_out_of_sample() {
    let dir = tempfile::tempdir().unwrap();
    let cons = "[[optimize.constraint]]\nname = \"travel\"\nmetric = \"max_travel.peak\"\nabove = 0.04\np = 0.01\n";
    let cfg = write_config(dir.path(), "a.toml", "", cons);
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", "generations = 6");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("out");
    let front: ridesweep::optimize::FrontSpec = "travel=0.03..0.06:3".parse().unwrap();
    run_with_backend(&args(&cfg, &out, false, vec![front]), &FakeOpt::default()).unwrap();
    let csv = std::fs::read_to_string(out.join("front.csv")).unwrap();
    // The header, then each point and the passive car on its roads (`chosen = passive`).
    let all: Vec<&str> = csv.lines().collect();
    assert_eq!(all.len(), 1 + 2 * 3, "{csv}");
    let lines: Vec<&str> = all
        .into_iter()
        .filter(|l| !l.contains(",passive,"))
        .collect();
    assert_eq!(lines.len(), 4, "{csv}");
    assert!(out.join("front_travel.svg").exists());
    // A looser travel limit never buys a worse comfort by much (each point is its own search).
    let head: Vec<&str> = lines[0].split(',').collect();
    let g = head.iter().position(|h| *h == "gamma").unwrap();
    let gammas: Vec<f64> = lines[1..]
        .iter()
        .map(|l| l.split(',').nth(g).unwrap().parse().unwrap())
        .collect();
    assert!(gammas[0] <= 0.03 / 0.05 * GAMMA_OPT * 1.001, "{csv}");
    assert!(gammas[2] > gammas[0], "{csv}");
}
