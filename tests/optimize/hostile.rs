//! Issue 31, the design-run items: inputs a hostile user gave `optimize` that were taken
//! silently, mixed one front point's numbers into another's, or panicked; each refused
//! here with a message that names the input (file, key, line, flag), before any work.

use crate::fake;

use fake::{args, write_config, FakeOpt};
use ridesweep::cli::optimize_cmd::run_with_backend;
use ridesweep::optimize::FrontSpec;

/// The error of loading the standard test config with `edit` applied to its text.
fn load_error(cons: &str, edit: impl Fn(String) -> String) -> String {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_config(dir.path(), "bad.toml", "", cons);
    let text = edit(std::fs::read_to_string(&cfg).unwrap());
    std::fs::write(&cfg, text).unwrap();
    match ridesweep::optimize::load(&cfg) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

/// A config of few generations (`gens` main, `front_gens` per front point) and the
/// constraint `travel` (chance) and `holding` (relative to the passive car).
fn small_config(dir: &std::path::Path, gens: usize, front_gens: usize) -> std::path::PathBuf {
    let cons = format!(
        "[[optimize.constraint]]\nname = \"travel\"\nmetric = \"max_travel.peak\"\nabove = 0.06\np = 0.01\n\n\
         [[optimize.constraint]]\nname = \"holding\"\nmetric = \"max_tyre_force.rms\"\nmeasure = \"quantile\"\nlimit_vs_passive = 1.5\n\n\
         [optimize.front]\ngenerations = {front_gens}\nout_of_sample_roads = 30\n"
    );
    let cfg = write_config(dir, "a.toml", "", &cons);
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", &format!("generations = {gens}"));
    std::fs::write(&cfg, text).unwrap();
    cfg
}

fn fronts(specs: &[&str]) -> Vec<FrontSpec> {
    specs.iter().map(|s| s.parse().unwrap()).collect()
}

/// Item 3: points that would share a label (two identical options, LO = HI, a span whose
/// width overflows) were given one point's out-of-sample numbers, or NaN limits.
#[test]
fn front_points_that_would_share_a_label_or_a_nan_limit_are_refused() {
    let e = "travel=0.08..0.08:3".parse::<FrontSpec>().unwrap_err();
    assert!(
        e.contains("`travel=0.08..0.08:3`") && e.contains("same limit 0.08"),
        "{e}"
    );
    let e = "travel=-1.7e308..1.7e308:3"
        .parse::<FrontSpec>()
        .unwrap_err();
    assert!(e.contains("HI − LO overflows"), "{e}");
    // One point of LO = HI is one point, not a collision.
    assert_eq!(
        "travel=0.08..0.08:1".parse::<FrontSpec>().unwrap().limits(),
        [0.08]
    );

    let dir = tempfile::tempdir().unwrap();
    let cfg = small_config(dir.path(), 1, 1);
    let out = dir.path().join("out");
    let twice = fronts(&["travel=0.06..0.12:2", "travel=0.06..0.12:2"]);
    let e = run_with_backend(&args(&cfg, &out, false, twice), &FakeOpt::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--front") && e.contains("`travel` is stepped twice"),
        "{e}"
    );
    assert!(!out.join("history.csv").exists(), "refused before any work");
}

/// Item 4: a resume with another `--front` list replayed the rows of one point (recorded
/// under its seed and warm start) as another's: 0.12 of `:2` is point 1, of `:3` point 2.
#[test]
fn a_resume_with_another_front_list_is_refused_and_keeps_the_recorded_rows() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = small_config(dir.path(), 1, 1);
    let out = dir.path().join("out");
    let first = fronts(&["travel=0.06..0.12:2"]);
    run_with_backend(&args(&cfg, &out, false, first.clone()), &FakeOpt::default()).unwrap();
    let recorded = std::fs::read_to_string(out.join("front_history.csv")).unwrap();
    assert!(recorded.contains("front:travel=0.12,"), "{recorded}");

    let other = fronts(&["travel=0.06..0.12:3"]);
    let e = run_with_backend(&args(&cfg, &out, true, other), &FakeOpt::default())
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("front_history.csv")
            && e.contains("`front:travel=0.12`")
            && e.contains("another --front list"),
        "{e}"
    );
    // Nothing recorded was dropped: the 0.12 point's rows of the first run are still there.
    let after = std::fs::read_to_string(out.join("front_history.csv")).unwrap();
    let rows_of = |t: &str, l: &str| t.lines().filter(|r| r.starts_with(l)).count();
    assert_eq!(
        rows_of(&after, "front:travel=0.12,"),
        rows_of(&recorded, "front:travel=0.12,")
    );
    // The same list again replays.
    run_with_backend(&args(&cfg, &out, true, first), &FakeOpt::default()).unwrap();
}

/// Items 7 and 16: design variables pass the range checks of `[sweep.params]`: a force
/// limit of −1000..−10 N panicked in `f64::clamp`; τ = 0 was simulated (NaN in the report);
/// Γ = 1e300 and negative passive factors were counted as "unstable".
#[test]
fn design_variables_outside_the_parameter_ranges_are_refused_with_key_and_line() {
    let cases = [
        (
            "force_limit = { lo = -1000.0, hi = -10.0 }",
            "optimize.variables.force_limit.lo",
        ),
        (
            "gamma = { lo = 50.0, hi = 1e300, scale = \"log\", start = 800.0 }",
            "optimize.variables.gamma.hi",
        ),
        (
            "tau = { lo = 0.0, hi = 1.0, start = 0.0 }",
            "optimize.variables.tau.lo",
        ),
        (
            "tau = { lo = 1e-300, hi = 1.0, scale = \"log\", start = 0.12 }",
            "optimize.variables.tau.lo",
        ),
        (
            "b_susp_scale = { lo = -1.0, hi = 2.0 }",
            "optimize.variables.b_susp_scale.lo",
        ),
        (
            "k_seat_scale = { lo = 0.5, hi = 1e300, scale = \"log\" }",
            "optimize.variables.k_seat_scale.hi",
        ),
    ];
    for (line, key) in cases {
        // The line alone in [optimize.variables] (the file's gamma and tau removed).
        let e = load_error("", |t| {
            let t = t
                .replace(
                    "gamma = { lo = 50.0, hi = 1000.0, scale = \"log\", start = 800.0 }\n",
                    "",
                )
                .replace(
                    "tau = { lo = 0.1, hi = 1.0, scale = \"log\", start = 0.12 }\n",
                    "",
                );
            t.replace(
                "[optimize.variables]\n",
                &format!("[optimize.variables]\n{line}\n"),
            )
        });
        assert!(
            e.contains("bad.toml") && e.contains(key) && e.contains("line "),
            "{line}: {e}"
        );
    }
}

/// Item 9: huge counts aborted (SIGABRT, capacity overflow) or were refused only after the
/// whole search; every count is checked when the config and the flags are read.
#[test]
fn huge_counts_are_refused_when_the_config_and_flags_are_read() {
    for (from, to, key) in [
        (
            "population = 8",
            "population = 1000000000000",
            "optimize.population",
        ),
        (
            "generations = 12",
            "generations = 100000000000000",
            "optimize.generations",
        ),
        (
            "out_of_sample_roads = 40",
            "out_of_sample_roads = 1000000000000000",
            "optimize.out_of_sample_roads",
        ),
        // roads = roads_max = 10¹⁵ was named as `sweep.instances`.
        (
            "roads = 6\nroads_max = 12",
            "roads = 1000000000000000\nroads_max = 1000000000000000",
            "optimize.roads",
        ),
    ] {
        let e = load_error("", |t| t.replace(from, to));
        assert!(
            e.contains("bad.toml") && e.contains(key) && !e.contains("sweep.instances"),
            "{to}: {e}"
        );
        assert!(e.contains("line "), "{to}: {e}");
    }
    let e = load_error(
        "[optimize.front]\nout_of_sample_roads = 1000000000000000\n",
        |t| t,
    );
    assert!(e.contains("optimize.front.out_of_sample_roads"), "{e}");
    for n in ["1000000000000", "18446744073709551615"] {
        let e = format!("travel=0.05..0.1:{n}")
            .parse::<FrontSpec>()
            .unwrap_err();
        assert!(e.contains(&format!("{n} points: at most 1000")), "{e}");
    }
    // 1000 points of 1000 fresh roads each: one batch of 10⁶ instances and more.
    let dir = tempfile::tempdir().unwrap();
    let cfg = small_config(dir.path(), 1, 1);
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("out_of_sample_roads = 30", "out_of_sample_roads = 2000");
    std::fs::write(&cfg, text).unwrap();
    let out = dir.path().join("out");
    let many = fronts(&["travel=0.05..0.1:1000"]);
    let e = run_with_backend(&args(&cfg, &out, false, many), &FakeOpt::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("--front") && e.contains("1001 × 2000"), "{e}");
    assert!(!out.join("history.csv").exists());
}

/// Item 11: the name check refused only `,`, `=` and space while saying "letters, digits
/// or _ only"; a newline or tab broke history.csv's header and the resume.
#[test]
fn constraint_names_with_a_newline_or_tab_are_refused() {
    for name in ["a\\nb", "a\\tb", "a;b", "a.b"] {
        let cons = format!(
            "[[optimize.constraint]]\nname = \"{name}\"\nmetric = \"max_travel.peak\"\nabove = 0.1\np = 0.01\n"
        );
        let e = load_error(&cons, |t| t);
        assert!(
            e.contains("optimize.constraint[0].name") && e.contains("letters, digits or _ only"),
            "{name}: {e}"
        );
        assert!(e.contains("line "), "{name}: {e}");
    }
}

/// Item 12: `optimize --backend synthetic` wrote a best.toml from rows that simulate no car.
#[test]
fn optimize_refuses_the_synthetic_backend() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = small_config(dir.path(), 1, 1);
    let out = dir.path().join("out");
    let mut a = args(&cfg, &out, false, Vec::new());
    a.backend = ridesweep::gpu::BackendChoice::Synthetic;
    let e = ridesweep::cli::optimize_cmd::run(&a)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("--backend synthetic") && e.contains("not physics"),
        "{e}"
    );
    assert!(!out.exists(), "refused before the folder is claimed");
}

/// Item 13: the folder's lock was released when the search returned, before best.toml,
/// front.csv, the manifest and the report were written from its results.
#[test]
fn the_folder_stays_locked_while_the_outputs_are_written() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = small_config(dir.path(), 1, 1);
    let out = dir.path().join("out");
    let loaded = ridesweep::optimize::load(&cfg).unwrap();
    let opts = ridesweep::optimize::Options {
        out: out.clone(),
        resume: false,
        progress: false,
        fronts: Vec::new(),
    };
    let r = ridesweep::optimize::optimize(&loaded, &FakeOpt::default(), &opts).unwrap();
    let e = ridesweep::sweep::lock::FolderLock::acquire(&out)
        .expect_err("a second command took the folder while its outputs were not written");
    assert!(e.to_string().contains("run.lock"), "{e}");
    drop(r);
    ridesweep::sweep::lock::FolderLock::acquire(&out).expect("released with the results");
}

/// Found by the fuzz suite: a subnormal step size passed "> 0" and was refused by CMA-ES
/// ("CMA-ES options refused: InitialStepSize", naming no key) when the search started.
#[test]
fn a_subnormal_step_size_is_refused_with_its_key() {
    for v in ["5e-324", "1e-300", "0.0"] {
        let e = load_error("", |t| t.replace("sigma0 = 0.3", &format!("sigma0 = {v}")));
        assert!(
            e.contains("bad.toml") && e.contains("optimize.sigma0") && e.contains("line "),
            "{v}: {e}"
        );
    }
    // Also found by it: a margin of 1e300 1/s made every fitness 1e312 = inf in history.csv.
    let e = load_error("", |t| {
        t.replace("sigma0 = 0.3", "sigma0 = 0.3\nstability_margin = 1e300")
    });
    assert!(
        e.contains("optimize.stability_margin") && e.contains("1e300"),
        "{e}"
    );
}

/// The optimiser's count bounds are the other commands' (config/optimize.rs may not import
/// them: they live in layers above it), kept equal here.
#[test]
fn the_count_bounds_are_the_sweeps_and_the_commands() {
    use ridesweep::config::optimize::{MAX_BATCH_INSTANCES, MAX_ROADS};
    assert_eq!(MAX_ROADS, ridesweep::sweep::validate::MAX_POINTS);
    assert_eq!(
        MAX_BATCH_INSTANCES,
        ridesweep::cli::common::MAX_HELD_INSTANCES as u64
    );
}
