//! Bad configs and folders give clear errors naming the problem, and overwrite nothing.

use crate::common::sweep_fake::*;
use ridesweep::cli::run_cmd;

fn err_of(sweep: &str) -> String {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "bad.toml", sweep);
    let out = t.path().join("out");
    let e = run_cmd::run_with_backend(&run_args(&cfg, &out), &Fake::new()).unwrap_err();
    assert!(
        !out.exists(),
        "a refused config must not create its output folder"
    );
    format!("{e:#}")
}

#[test]
fn unknown_distribution_is_named() {
    let e = err_of("[sweep]\ninstances = 4\n[sweep.params]\nspeed = { dist = \"gaussian\", mean = 20.0, std = 2.0 }\n");
    assert!(
        e.contains("sweep.params.speed.dist: unknown distribution `gaussian`"),
        "{e}"
    );
    assert!(
        e.contains("uniform, log_uniform, normal, list, classes"),
        "{e}"
    );
}

#[test]
fn empty_and_reversed_ranges_are_refused() {
    let e = err_of("[sweep]\ninstances = 4\n[sweep.params]\nspeed = { dist = \"uniform\", lo = 20.0, hi = 20.0 }\n");
    assert!(
        e.contains("sweep.params.speed") && e.contains("empty range"),
        "{e}"
    );
    let e = err_of("[sweep]\ninstances = 4\n[sweep.params]\nc = { dist = \"log_uniform\", lo = 0.0, hi = 1e-6 }\n");
    assert!(e.contains("sweep.params.c") && e.contains("lo > 0"), "{e}");
    let e = err_of("[sweep]\ninstances = 4\n[sweep.params]\nspeed = { dist = \"uniform\", lo = -5.0, hi = 20.0 }\n");
    assert!(
        e.contains("sweep.params.speed.lo") && e.contains("domain"),
        "{e}"
    );
}

#[test]
fn zero_or_missing_instances_are_refused() {
    let e = err_of("[sweep]\ninstances = 0\n");
    assert!(
        e.contains("sweep.instances") && e.contains("zero instances"),
        "{e}"
    );
    // The line of the key is named.
    let line = config_text("[sweep]\ninstances = 0\n")
        .lines()
        .position(|l| l.starts_with("instances = 0"))
        .unwrap()
        + 1;
    assert!(e.contains(&format!("line {line}")), "{e}");
    let e = err_of("[sweep]\nseed = 3\n");
    assert!(
        e.contains("sweep.instances") && e.contains("missing"),
        "{e}"
    );
}

#[test]
fn unknown_keys_parameters_and_classes_are_refused() {
    let e = err_of("[sweep]\ninstances = 4\ninstance = 5\n");
    assert!(e.contains("instance"), "{e}");
    let e = err_of("[sweep]\ninstances = 4\n[sweep.params]\nmass = 3.0\n");
    assert!(e.contains("unknown parameter `mass`"), "{e}");
    let e = err_of("[sweep]\ninstances = 4\n[sweep.params]\nc = { classes = [\"A\", \"Q\"] }\n");
    assert!(e.contains("`Q` is not an ISO 8608 class"), "{e}");
    let e = err_of("[sweep]\ninstances = 4\n[sweep.params]\ngamma = 100.0\n\"gamma[1]\" = 50.0\n");
    assert!(e.contains("cannot be combined"), "{e}");
    let e = err_of("[sweep]\ninstances = 4\n[sweep.report]\nmetrics = [\"seat.aw\"]\n");
    assert!(e.contains("unknown metric column `seat.aw`"), "{e}");
    let e = err_of("[sweep]\ninstances = 4\nsampling = \"grid\"\n[sweep.params]\nspeed = { dist = \"uniform\", lo = 10.0, hi = 30.0 }\n");
    assert!(e.contains("levels"), "{e}");
    let e = err_of(
        "[sweep]\ninstances = 5\nsampling = \"grid\"\n[sweep.params]\nspeed = [10.0, 20.0]\n",
    );
    assert!(e.contains("not a multiple of the 2 grid cells"), "{e}");
    let e = err_of("[sweep]\ninstances = 4\n[[sweep.scenario]]\nname = \"a\"\n[[sweep.scenario]]\nname = \"a\"\n");
    assert!(e.contains("named twice"), "{e}");
}

#[test]
fn shard_beyond_its_count_is_refused() {
    let e = "4/3".parse::<ridesweep::sweep::Shard>().unwrap_err();
    assert!(
        e.contains("K must lie in 1..=N") && e.contains("K = 4, N = 3"),
        "{e}"
    );
    assert!("0/3".parse::<ridesweep::sweep::Shard>().is_err());
    assert!("2-3"
        .parse::<ridesweep::sweep::Shard>()
        .unwrap_err()
        .contains("expected K/N"));
    // And through the command line.
    use clap::Parser;
    #[derive(clap::Parser)]
    struct Cli {
        #[command(flatten)]
        run: run_cmd::RunArgs,
    }
    let e = Cli::try_parse_from(["ridesweep", "c.toml", "--shard", "4/3"])
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("K must lie in 1..=N"), "{e}");
}

#[test]
fn a_folder_holding_another_run_is_not_touched() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(t.path(), "a.toml", TWO_SCENARIOS);
    let out = t.path().join("out");
    run_cmd::run_with_backend(&run_args(&cfg, &out), &Fake::new()).unwrap();
    let before: Vec<(String, Vec<u8>)> = [
        "instances.csv",
        "summary.csv",
        "manifest.json",
        "run.json",
        "report.md",
    ]
    .iter()
    .map(|f| (f.to_string(), std::fs::read(out.join(f)).unwrap()))
    .collect();
    let other = write_config(
        t.path(),
        "b.toml",
        &TWO_SCENARIOS.replace("instances = 40", "instances = 41"),
    );
    for resume in [false, true] {
        let mut a = run_args(&other, &out);
        a.resume = resume;
        let e = run_cmd::run_with_backend(&a, &Fake::new())
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("holds another run") && e.contains("different settings: sweep.instances"),
            "{e}"
        );
        assert!(e.contains("nothing was overwritten"), "{e}");
    }
    // Another shard of the same config is another run, too.
    let mut a = run_args(&cfg, &out);
    a.shard = "2/3".parse().unwrap();
    a.resume = true;
    assert!(run_cmd::run_with_backend(&a, &Fake::new())
        .unwrap_err()
        .to_string()
        .contains("shard 1/1"));
    for (f, bytes) in before {
        assert_eq!(
            std::fs::read(out.join(&f)).unwrap(),
            bytes,
            "{f} was modified"
        );
    }
    // A non-empty folder that is no run at all is refused as well.
    let junk = t.path().join("junk");
    std::fs::create_dir(&junk).unwrap();
    std::fs::write(junk.join("notes.txt"), "mine").unwrap();
    let e = run_cmd::run_with_backend(&run_args(&cfg, &junk), &Fake::new())
        .unwrap_err()
        .to_string();
    assert!(e.contains("not empty and holds no ridesweep run"), "{e}");
    assert_eq!(std::fs::read_dir(&junk).unwrap().count(), 1);
}

#[test]
fn a_step_beyond_the_rk4_limit_is_refused_before_running() {
    let t = tempfile::tempdir().unwrap();
    let text = config_text("[sweep]\ninstances = 2\n").replace("dt_s = 2.5e-4", "dt_s = 2e-3");
    let cfg = t.path().join("dt.toml");
    std::fs::write(&cfg, text).unwrap();
    let fake = Fake::new();
    let e = run_cmd::run_with_backend(&run_args(&cfg, &t.path().join("o")), &fake)
        .unwrap_err()
        .to_string();
    assert!(e.contains("RK4 stability limit"), "{e}");
    assert_eq!(fake.calls.load(std::sync::atomic::Ordering::SeqCst), 0);
}

#[test]
fn a_seat_factor_beyond_the_rk4_limit_is_refused_naming_the_parameter() {
    // b_seat_scale = 1000 on the paper's seat (500 → 5e5 N·s/m on 28 kg): the linearised
    // car's RK4 step limit falls to 1.5e-4 s, below dt = 2.5e-4 s (factor 1: 3.7e-4 s).
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(
        t.path(),
        "seat.toml",
        "[sweep]\ninstances = 4\n[sweep.params]\nb_seat_scale = { dist = \"list\", list = [1.0, 1000.0] }\n",
    );
    let fake = Fake::new();
    let e = format!(
        "{:#}",
        run_cmd::run_with_backend(&run_args(&cfg, &t.path().join("o")), &fake).unwrap_err()
    );
    assert!(e.contains("RK4 stability limit"), "{e}");
    assert!(e.contains("sweep.params.b_seat_scale = 1000"), "{e}");
    assert!(e.contains("of 4 instances break the RK4 step limit"), "{e}");
    assert_eq!(fake.calls.load(std::sync::atomic::Ordering::SeqCst), 0);
    // A spring factor of 0 takes the spring away: refused with its key.
    let e = err_of("[sweep]\ninstances = 2\n[sweep.params]\nk_susp_scale = 0.0\n");
    assert!(e.contains("sweep.params.k_susp_scale"), "{e}");
    assert!(e.contains("domain"), "{e}");
}
