//! Issue 31's third round, the items of messages and the main job: `validate --duration
//! 1e300` in 300 digits, `[sweep.params]`' list of names without the passive factors and
//! NaN shown as a dash, `export --help`'s compression (item 17); a column selection
//! refused one dropped column at a time (item 18); the README's main job, which must make
//! the committed study (item 19).

use crate::common::sweep_fake::{passive_and_smc, write_config};
use crate::hostile_support;

use hostile_support::{repo, ridesweep, s};

#[test]
fn validate_sweep_params_and_export_help_messages_read_plainly() {
    let o = ridesweep(
        &["validate", "configs/paper.toml", "--duration", "1e300"],
        60.0,
    );
    o.refused_with("validate --duration 1e300", &["--duration 1e300"]);
    assert!(!o.stderr.contains("00000000"), "{}", o.stderr);

    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(
        t.path(),
        "u.toml",
        "[sweep]\ninstances = 2\n[sweep.params]\nspring_scale = 1.0\n",
    );
    let o = ridesweep(&["run", s(&cfg), "--out", s(&t.path().join("o"))], 60.0);
    o.refused_with(
        "an unknown [sweep.params] name",
        &[
            "unknown parameter `spring_scale`",
            "k_susp_scale",
            "b_susp_scale",
            "k_seat_scale",
            "b_seat_scale",
        ],
    );
    let cfg = write_config(
        t.path(),
        "n.toml",
        "[sweep]\ninstances = 2\n[sweep.params]\ntau = nan\n",
    );
    let o = ridesweep(&["run", s(&cfg), "--out", s(&t.path().join("o"))], 60.0);
    o.refused_with("tau = nan", &["sweep.params.tau", "value NaN"]);
    assert!(!o.stderr.contains('–'), "{}", o.stderr);

    let o = ridesweep(&["export", "--help"], 60.0);
    o.ok("export --help");
    assert!(
        o.stdout.contains("zstd") && !o.stdout.contains("Snappy"),
        "{}",
        o.stdout
    );
}

/// Item 18: `columns = ["seat.*"]` with the default exceedances was refused for one FDP
/// column at a time (14 retries, then 4 for travel).
#[test]
fn a_column_selection_names_every_dropped_column_and_the_globs_that_keep_them() {
    let t = tempfile::tempdir().unwrap();
    let sweep = |columns: &str| {
        passive_and_smc(
            4,
            7,
            4,
            &[],
            &format!("[sweep.output]\nformat = \"parquet\"\ncolumns = {columns}\n"),
        )
    };
    let cfg = write_config(t.path(), "a.toml", &sweep("[\"seat.*\"]"));
    let e = ridesweep::sweep::load(&cfg, None)
        .map(|_| ())
        .unwrap_err()
        .to_string();
    let fdp: Vec<&str> = ridesweep::sim::metrics::segment_channels()
        .into_iter()
        .filter(|c| *c != "seat")
        .collect();
    assert!(fdp.len() >= 10, "{fdp:?}");
    for seg in &fdp {
        assert!(e.contains(&format!("`{seg}.fdp_hours`")), "{seg}: {e}");
    }
    for c in 1..=4 {
        assert!(e.contains(&format!("`travel_{c}.peak`")), "{e}");
    }
    assert!(
        e.contains("sweep.output.columns")
            && e.contains("\"*.fdp_hours\"")
            && e.contains("\"travel_*.peak\""),
        "{e}"
    );
    // The globs it names keep them: the selection with them loads.
    let cfg = write_config(
        t.path(),
        "b.toml",
        &sweep("[\"seat.*\", \"*.fdp_hours\", \"travel_*.peak\"]"),
    );
    ridesweep::sweep::load(&cfg, None).unwrap();
}

/// Item 19: the README's main job ran `auto` (the shader path where no bench record says
/// otherwise) while the committed studies are made on the f64 CPU path
/// (`scripts/regenerate-studies.sh`): its summary.csv differed in 6 440 cells. The main job
/// is the regeneration's command, output folder aside. (That it reproduces the committed
/// files byte for byte is checked by running it: `scripts/check-studies-unchanged.sh
/// SCRATCH paper`, release build, 1.5 min on 2 cores.)
#[test]
fn the_readme_main_job_is_the_command_the_committed_study_was_made_with() {
    let readme = std::fs::read_to_string(repo().join("README.md")).unwrap();
    let main = readme
        .lines()
        .find(|l| l.contains("# main job"))
        .expect("the README names its main job");
    let args: Vec<&str> = main
        .split('#')
        .next()
        .unwrap()
        .split_once(" -- ")
        .expect("cargo run … -- ARGS")
        .1
        .split_whitespace()
        .collect();
    let script = std::fs::read_to_string(repo().join("scripts/regenerate-studies.sh")).unwrap();
    let regen = script
        .lines()
        .find(|l| l.contains("target/release/ridesweep run"))
        .unwrap();
    // run "configs/study_$s.toml" --out "$out" --backend cpu
    let pinned: Vec<String> = regen
        .split("ridesweep ")
        .nth(1)
        .unwrap()
        .replace("\"configs/study_$s.toml\"", "configs/study_paper.toml")
        .split_whitespace()
        .map(String::from)
        .collect();
    let without_out = |a: &[String]| -> Vec<String> {
        let mut v = Vec::new();
        let mut it = a.iter();
        while let Some(x) = it.next() {
            if x == "--out" {
                it.next();
            } else {
                v.push(x.clone());
            }
        }
        v
    };
    let main_args: Vec<String> = args.iter().map(|a| a.to_string()).collect();
    assert_eq!(
        without_out(&main_args),
        without_out(&pinned),
        "README: {main}\nscripts/regenerate-studies.sh: {regen}"
    );
}

/// Item 17, `export`: `--to parquet` of a Parquet run named a missing instances.csv, and
/// `--out /nonexistent/sub/x.parquet` the temporary file it could not create.
#[test]
fn export_names_the_flags_it_was_given() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(
        t.path(),
        "p.toml",
        &passive_and_smc(4, 7, 2, &[], "[sweep.output]\nformat = \"parquet\"\n"),
    );
    let run = t.path().join("run");
    ridesweep(
        &["run", s(&cfg), "--out", s(&run), "--backend", "synthetic"],
        120.0,
    )
    .ok("a Parquet run");
    let o = ridesweep(&["export", s(&run), "--to", "parquet"], 60.0);
    o.refused_with(
        "export --to parquet of a Parquet run",
        &["holds its table as Parquet already", "--to csv"],
    );
    assert!(
        !o.stderr.contains("instances.csv: No such file"),
        "{}",
        o.stderr
    );
    let o = ridesweep(
        &[
            "export",
            s(&run),
            "--to",
            "csv",
            "--out",
            "/nonexistent/sub/x.csv",
        ],
        60.0,
    );
    o.refused_with(
        "export --out in a missing folder",
        &[
            "--out /nonexistent/sub/x.csv",
            "/nonexistent/sub does not exist",
        ],
    );
    assert!(!o.stderr.contains(".tmp"), "{}", o.stderr);
}
