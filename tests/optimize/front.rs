//! ε-constraint fronts with the fake backend: a front whose every point is infeasible still
//! reports numbers (the least-infeasible candidate checked out of sample) and names what
//! binds; front points run several generations each.

use crate::fake;

use fake::{args, write_config, FakeOpt};
use ridesweep::cli::optimize_cmd::run_with_backend;

fn records(path: &std::path::Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let head = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (head, rows)
}

#[test]
fn a_front_of_infeasible_points_still_has_numbers_and_names_what_binds() {
    // The fake's seat a_w is ≥ 0.5 m/s² on every road: P(a_w > 0.1) = 1 > 1 % always, so
    // `comfort` binds at every point whatever the travel limit.
    let dir = tempfile::tempdir().unwrap();
    let cons = "[[optimize.constraint]]\nname = \"comfort\"\nmetric = \"seat.a_w\"\nabove = 0.1\np = 0.01\n\n\
                [[optimize.constraint]]\nname = \"travel\"\nmetric = \"max_travel.peak\"\nabove = 0.04\np = 0.01\n";
    let cfg = write_config(
        dir.path(),
        "a.toml",
        "",
        &format!("{cons}\n[optimize.front]\ngenerations = 2\nout_of_sample_roads = 30\n"),
    );
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", "generations = 2");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("out");
    let front: ridesweep::optimize::FrontSpec = "travel=0.03..0.06:3".parse().unwrap();
    let fake = FakeOpt::default();
    run_with_backend(&args(&cfg, &out, false, vec![front]), &fake).unwrap();
    assert!(!out.join("best.toml").exists());

    let (head, rows) = records(&out.join("front.csv"));
    let col = |n: &str| {
        head.iter()
            .position(|h| h == n)
            .unwrap_or_else(|| panic!("no column {n}: {head:?}"))
    };
    // Each point, then the passive car on the same roads (`chosen = passive`).
    assert_eq!(rows.len(), 6);
    let (points, passive): (Vec<&Vec<String>>, Vec<&Vec<String>>) =
        rows.iter().partition(|r| r[col("chosen")] != "passive");
    assert_eq!(passive.len(), 3);
    for r in &passive {
        // The fake's passive a_w is 1.5 ± 0.025 m/s², its travel 0.03 m; no variables.
        assert!(r[col("gamma")].is_empty(), "{r:?}");
        let oos: f64 = r[col("oos_objective")].parse().unwrap();
        assert!((1.45..1.55).contains(&oos), "{r:?}");
        assert!(r[col("status")].contains("comfort"), "{r:?}");
    }
    for (k, r) in points.into_iter().enumerate() {
        assert!(
            r[col("status")].starts_with("infeasible (binds: ")
                && r[col("status")].contains("comfort"),
            "{r:?}"
        );
        assert_eq!(r[col("chosen")], "least_infeasible", "{r:?}");
        let n = |c: &str| -> f64 {
            r[col(c)]
                .parse()
                .unwrap_or_else(|_| panic!("{c} = `{}` is not a number: {r:?}", r[col(c)]))
        };
        let g = n("gamma");
        assert!((50.0..=1000.0).contains(&g), "{r:?}");
        assert!((0.1..=1.0).contains(&n("tau")), "{r:?}");
        // The fake's a_w: 0.5 + (ln Γ/200)² + (ln τ/0.3)² ± 0.07 m/s².
        let oos = n("oos_objective");
        assert!(
            oos > 0.4 && n("oos_lower") <= oos && oos <= n("oos_upper"),
            "{r:?}"
        );
        assert!(n("in_sample_objective") > 0.4, "{r:?}");
        // comfort: every road exceeds, so the estimate is 1 and it is violated.
        assert_eq!(n("comfort.value"), 1.0, "{r:?}");
        assert_eq!(n("comfort.limit"), 0.01, "{r:?}");
        assert_eq!(r[col("comfort.holds")], "0", "{r:?}");
        // travel: the fake's peak is 0.05 m · Γ/200 on every road, so P is 0 or 1 exactly.
        let limit = 0.03 + 0.015 * k as f64;
        let exceeds = 0.05 * g / 200.0 > limit;
        assert_eq!(n("travel.value"), if exceeds { 1.0 } else { 0.0 }, "{r:?}");
        assert!(
            (n("oos_travel_p95_m") - 0.05 * g / 200.0).abs() < 1e-9,
            "{r:?}"
        );
        assert_eq!(n("oos_tyre_p95_n"), 0.0, "{r:?}");
    }

    // The report shows the numbers, the binding constraint and what each step buys.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("### What each step of allowance buys (`travel`)"),
        "{report}"
    );
    assert!(
        report.contains("`comfort` at 10000 % of its limit"),
        "{report}"
    );
    assert!(
        report.contains("change of P95") || report.contains("change of mean"),
        "{report}"
    );
    // The chart marks infeasible points hollow, and its legend says so.
    let svg = std::fs::read_to_string(out.join("front_travel.svg")).unwrap();
    assert!(svg.contains("infeasible (hollow)"), "{svg}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(
        m["fronts"][0]["points"][0]["chosen"]["how"],
        "least_infeasible"
    );
}

#[test]
fn front_points_run_their_generations_and_default_to_320_fresh_roads() {
    let dir = tempfile::tempdir().unwrap();
    let cons = "[[optimize.constraint]]\nname = \"travel\"\nmetric = \"max_travel.peak\"\nabove = 0.04\np = 0.01\n\n\
                [optimize.front]\ngenerations = 3\n";
    let cfg = write_config(dir.path(), "a.toml", "", cons);
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", "generations = 2");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("out");
    let front: ridesweep::optimize::FrontSpec = "travel=0.03..0.05:2".parse().unwrap();
    let fake = FakeOpt::default();
    run_with_backend(&args(&cfg, &out, false, vec![front]), &fake).unwrap();
    let (head, rows) = records(&out.join("front_history.csv"));
    let (s, g) = (
        head.iter().position(|h| h == "search").unwrap(),
        head.iter().position(|h| h == "generation").unwrap(),
    );
    for label in ["front:travel=0.03", "front:travel=0.05"] {
        let mut gens: Vec<usize> = rows
            .iter()
            .filter(|r| r[s] == label)
            .map(|r| r[g].parse().unwrap())
            .collect();
        gens.dedup();
        assert_eq!(gens, [0, 1, 2], "{label}");
    }
    // Instances: the searches' (population 8 × 12 roads per front generation), the main
    // out-of-sample check (start, best if any, passive on 40) and the fronts' (2 points +
    // passive on the default 320 fresh roads).
    let (hh, hist) = records(&out.join("history.csv"));
    let (sim, roads) = (
        hh.iter().position(|h| h == "simulated").unwrap(),
        hh.iter().position(|h| h == "roads").unwrap(),
    );
    let searched = |rows: &[Vec<String>]| -> usize {
        rows.iter()
            .filter(|r| r[sim] == "1")
            .map(|r| r[roads].parse::<usize>().unwrap())
            .sum()
    };
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let main_checked = m["out_of_sample"].as_array().unwrap().len();
    let seen = fake.seen.lock().unwrap().len();
    // No constraint is relative to the passive car: the searches run no passive reference.
    assert_eq!(
        seen,
        searched(&hist) + searched(&rows) + main_checked * 40 + 3 * 320
    );
}

/// A search of `generations` under one chance constraint, P(travel peak > 0.04 m) ≤ `p`,
/// with the front `front` (1 generation a point, 30 fresh roads), on the fake; its folder.
fn travel_front_run(
    dir: &std::path::Path,
    p: f64,
    generations: usize,
    front: &str,
) -> std::path::PathBuf {
    let cons = format!(
        "[[optimize.constraint]]\nname = \"travel\"\nmetric = \"max_travel.peak\"\nabove = 0.04\np = {p}\n\n\
         [optimize.front]\ngenerations = 1\nout_of_sample_roads = 30\n"
    );
    let cfg = write_config(dir, "a.toml", "", &cons);
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", &format!("generations = {generations}"));
    std::fs::write(&cfg, text).unwrap();
    let out = dir.join("out");
    let front: ridesweep::optimize::FrontSpec = front.parse().unwrap();
    run_with_backend(&args(&cfg, &out, false, vec![front]), &FakeOpt::default()).unwrap();
    out
}

#[test]
fn the_passive_car_is_judged_against_each_point_s_own_limits() {
    // The fake's passive travel peak is 0.03 m on every road: beyond the 0.02 m of the
    // first point (P = 1), within the 0.04 m of the second (P = 0; p = 0.2 so that 30 roads
    // can show it: the Wilson upper bound of 0 in 30 is 11 %).
    let dir = tempfile::tempdir().unwrap();
    let out = travel_front_run(dir.path(), 0.2, 1, "travel=0.02..0.04:2");
    let (head, rows) = records(&out.join("front.csv"));
    let col = |n: &str| head.iter().position(|h| h == n).unwrap();
    let passive: Vec<&Vec<String>> = rows
        .iter()
        .filter(|r| r[col("chosen")] == "passive")
        .collect();
    assert_eq!(passive.len(), 2, "{rows:?}");
    assert_eq!(passive[0][col("limit")], "2e-2");
    assert_eq!(passive[0][col("travel.value")], "1e0", "{:?}", passive[0]);
    assert_eq!(passive[0][col("travel.holds")], "0");
    assert_eq!(passive[0][col("status")], "infeasible (binds: travel)");
    assert_eq!(passive[1][col("limit")], "4e-2");
    assert_eq!(passive[1][col("travel.value")], "0e0", "{:?}", passive[1]);
    assert_eq!(passive[1][col("travel.holds")], "1");
    assert_eq!(passive[1][col("status")], "feasible");
    // The report: a passive row per point, the change against the passive car per step,
    // and the fronts in the Result section.
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(
        report.contains("| 0.0200 | passive: infeasible (binds: travel) | passive |"),
        "{report}"
    );
    assert!(
        report.contains("| 0.0400 | passive: feasible | passive |"),
        "{report}"
    );
    assert!(report.contains("| intervals vs passive |"), "{report}");
    let result = report
        .split("## Result")
        .nth(1)
        .unwrap()
        .split("## Convergence")
        .next()
        .unwrap();
    assert!(result.contains("**Front over `travel`**"), "{result}");
    assert!(
        result.contains("the passive car there: mean seat.a_w = 1.5"),
        "{result}"
    );
}

#[test]
fn the_design_report_says_which_regime_each_checked_design_ran_in() {
    // The fake lifts a controlled car's wheel on odd roads for 0.1 · Γ/200 of the window;
    // the passive car never.
    let dir = tempfile::tempdir().unwrap();
    let out = travel_front_run(dir.path(), 0.01, 2, "travel=0.03..0.06:2");
    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    let rows: Vec<Vec<String>> = report
        .split("## Model validity")
        .nth(1)
        .unwrap_or_else(|| panic!("no validity section:\n{report}"))
        .lines()
        .skip_while(|l| !l.starts_with("| design |"))
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| l.split('|').map(|c| c.trim().to_string()).collect())
        .collect();
    let names: Vec<&str> = rows.iter().map(|r| r[1].as_str()).collect();
    assert_eq!(
        names,
        [
            "start",
            "passive",
            "front `travel` at 0.03",
            "front `travel` at 0.06",
            "front `travel`: passive"
        ],
        "{rows:?}"
    );
    let pct = |r: &Vec<String>, i: usize| -> f64 { r[i].trim_end_matches(" %").parse().unwrap() };
    // The start (Γ = 800 1/s) on 40 fresh roads: linear on even roads, airborne on odd ones,
    // 0.1 · 800/200 = 0.4 of the window at most.
    let start = &rows[0];
    assert_eq!(start[2], "40", "{start:?}");
    assert!(
        (pct(start, 3) + pct(start, 4) - 100.0).abs() < 0.11,
        "{start:?}"
    );
    assert!(pct(start, 4) > 20.0 && pct(start, 4) < 80.0, "{start:?}");
    assert_eq!(start[7], "0.4000", "{start:?}");
    for passive in [&rows[1], &rows[4]] {
        assert_eq!(
            &passive[3..8],
            ["100.0 %", "0.0 %", "0.0 %", "0.0 %", "0.0000"],
            "{passive:?}"
        );
    }
    assert_eq!(rows[4][2], "30", "the fronts' fresh roads");
}
