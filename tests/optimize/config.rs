//! Bad `[optimize]` tables: a clear error naming the file, the key and its line, before any
//! backend starts.

use crate::common;
use crate::fake;

use fake::write_config;

fn error_of(extra: &str, cons: &str, edit: impl Fn(String) -> String) -> String {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_config(dir.path(), "bad.toml", extra, cons);
    let text = edit(std::fs::read_to_string(&cfg).unwrap());
    std::fs::write(&cfg, text).unwrap();
    match ridesweep::optimize::load(&cfg) {
        Ok(_) => panic!("accepted"),
        Err(e) => e.to_string(),
    }
}

fn line_of(text_edit: impl Fn(String) -> String, needle: &str, extra: &str, cons: &str) -> usize {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_config(dir.path(), "x.toml", extra, cons);
    let text = text_edit(std::fs::read_to_string(&cfg).unwrap());
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

#[test]
fn an_unknown_metric_names_key_and_line() {
    let edit = |t: String| t.replace("metric = \"seat.a_w\"", "metric = \"seat.aw\"");
    let e = error_of("", "", edit);
    let line = line_of(edit, "seat.aw", "", "");
    assert!(
        e.contains("bad.toml") && e.contains("optimize.objective.metric"),
        "{e}"
    );
    assert!(e.contains(&format!("line {line}")), "{e}");
    assert!(e.contains("seat.aw"), "{e}");
}

#[test]
fn bounds_and_probabilities_are_checked() {
    let e = error_of("", "", |t| {
        t.replace("lo = 50.0, hi = 1000.0", "lo = 0.0, hi = 1000.0")
    });
    assert!(
        e.contains("optimize.variables.gamma.lo") && e.contains("log scale"),
        "{e}"
    );
    let cons = "[[optimize.constraint]]\nname = \"travel\"\nmetric = \"max_travel.peak\"\nabove = 0.1\np = 1.5\n";
    let e = error_of("", cons, |t| t);
    let line = line_of(|t| t, "p = 1.5", "", cons);
    assert!(e.contains("optimize.constraint.travel.p"), "{e}");
    assert!(e.contains(&format!("line {line}")), "{e}");
    let e = error_of("", "", |t| t.replace("gamma = {", "speed_x = {"));
    assert!(e.contains("speed_x"), "{e}");
}

#[test]
fn a_design_variable_may_not_also_be_swept() {
    let e = error_of("", "", |t| {
        t.replace("[sweep.params]\n", "[sweep.params]\ntau = 0.2\n")
    });
    assert!(
        e.contains("sweep.params.tau") && e.contains("design variable"),
        "{e}"
    );
    let e = error_of("", "", |t| {
        t.replace("kind = \"sliding_mode\"", "kind = \"passive\"")
    });
    assert!(e.contains("controller.kind"), "{e}");
}

#[test]
fn a_front_naming_no_constraint_is_refused_with_the_names() {
    let f: Result<ridesweep::optimize::FrontSpec, _> = "travel=0.1-0.2:3".parse();
    assert!(f.unwrap_err().contains("NAME=LO..HI:N"));
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_config(dir.path(), "a.toml", "", "");
    let out = dir.path().join("out");
    let a = fake::args(
        &cfg,
        &out,
        false,
        vec!["rattle=0.05..0.1:2".parse().unwrap()],
    );
    let e = ridesweep::cli::optimize_cmd::run_with_backend(&a, &fake::FakeOpt::default())
        .unwrap_err()
        .to_string();
    assert!(e.contains("no constraint named `rattle`"), "{e}");
    // Nothing was written.
    assert!(!out.join("history.csv").exists());
}

#[test]
fn the_study_config_loads_with_the_papers_gains_as_its_start() {
    let loaded =
        ridesweep::optimize::load(&common::repo().join("configs/study_gain_design.toml")).unwrap();
    let o = &loaded.opt;
    assert_eq!(o.variables.len(), 4);
    assert_eq!(o.constraints.len(), 3);
    assert!(
        o.out_of_sample_roads >= 300,
        "a 1 % chance constraint needs ≥ 300 fresh roads"
    );
    assert!(loaded.cfg.simulation.duration_s >= 60.0);
    let scn = ridesweep::sim::Scenario::new(loaded.cfg.clone()).unwrap();
    let p = ridesweep::optimize::evaluate::Problem::new(&loaded.cfg, &loaded.sw, o, &scn).unwrap();
    let start = p.space.start_values(&p.base);
    let c = p.control(&start);
    assert_eq!((c.gamma[0], c.alpha[0], c.tau), (500.0, 0.8, 0.1));
    assert!(
        p.stability(&p.design(&start)).stable,
        "the paper's gains with τ = 0.1 s are stable"
    );
}

#[test]
fn the_passive_and_controller_example_loads_with_stable_unit_factors() {
    let loaded = ridesweep::optimize::load(
        &common::repo().join("configs/design_passive_and_controller.toml"),
    )
    .unwrap();
    let o = &loaded.opt;
    for n in [
        "k_susp_scale",
        "b_susp_scale",
        "k_seat_scale",
        "b_seat_scale",
    ] {
        assert_eq!(o.variables[n].start, Some(1.0), "{n}");
    }
    let scn = ridesweep::sim::Scenario::new(loaded.cfg.clone()).unwrap();
    let p = ridesweep::optimize::evaluate::Problem::new(&loaded.cfg, &loaded.sw, o, &scn).unwrap();
    let start = p.design(&p.space.start_values(&p.base));
    assert!(start.passive.is_unit());
    assert!(p.stability(&start).stable, "the start design is stable");
}
