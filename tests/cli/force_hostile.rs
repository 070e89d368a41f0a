//! Issue 10 item 1, for every command that writes: a folder or file holding something the
//! command did not write is refused with a message that names it, touching nothing, and
//! `--force` (where the command offers it) is the only way to overwrite — and then only
//! the command's own files (another file in the folder stays).
//!
//! Offered by simulate, freq, biodynamics, calibrate and validate. `run` and `merge`
//! offer no `--force`: they refuse any folder that is not their own run (a `--force`
//! would have to remove another run's part files safely; it is not offered). `report DIR`
//! rewrites only report.md and plots/ of a folder that holds a ridesweep run.

use crate::common::gpu_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn ridesweep(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ridesweep"))
        .args(args)
        .current_dir(dir)
        .env("XDG_RUNTIME_DIR", dir)
        .output()
        .unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A folder holding one file of the user's.
fn foreign_folder(parent: &Path, name: &str) -> PathBuf {
    let d = parent.join(name);
    std::fs::create_dir(&d).unwrap();
    std::fs::write(d.join("notes.txt"), "mine\n").unwrap();
    d
}

fn untouched(d: &Path) -> bool {
    std::fs::read_to_string(d.join("notes.txt")).ok().as_deref() == Some("mine\n")
        && std::fs::read_dir(d).unwrap().count() == 1
}

#[test]
fn folder_commands_refuse_a_foreign_folder_and_force_overwrites_only_their_files() {
    let t = tempfile::tempdir().unwrap();
    let paper = repo().join("configs/paper.toml");
    let paper = paper.to_str().unwrap();
    for (cmd, own) in [
        ("simulate", "history.csv"),
        ("freq", "rms.csv"),
        ("biodynamics", "responses.csv"),
    ] {
        let d = foreign_folder(t.path(), cmd);
        let ds = d.to_str().unwrap();
        let o = ridesweep(&[cmd, paper, "--out", ds], t.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        for names in [ds, "notes.txt", "--force"] {
            assert!(err.contains(names), "{cmd}: `{names}` not named: {err}");
        }
        assert!(untouched(&d), "{cmd} wrote into a foreign folder");
        let o = ridesweep(&[cmd, paper, "--out", ds, "--force"], t.path());
        assert!(o.status.success(), "{cmd} --force: {}", stderr(&o));
        assert!(d.join(own).exists(), "{cmd} --force wrote no {own}");
        assert_eq!(
            std::fs::read_to_string(d.join("notes.txt")).unwrap(),
            "mine\n",
            "{cmd} --force touched a file it did not write"
        );
    }
}

#[test]
fn calibrate_refuses_an_existing_file_and_force_lifts_only_that() {
    let t = tempfile::tempdir().unwrap();
    let out = t.path().join("overlay.toml");
    std::fs::write(&out, "# mine\n").unwrap();
    let paper = repo().join("configs/paper.toml");
    let o = ridesweep(
        &[
            "calibrate",
            paper.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
        t.path(),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("overlay.toml") && err.contains("--force"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "# mine\n");
    // With --force the refusal is lifted: the command goes on to read its config (here a
    // bad one, so that the minute-long fit is not run) and fails on that instead; the
    // file is still untouched, as nothing was fitted.
    let bad = t.path().join("bad.toml");
    std::fs::write(&bad, format!("base = {:?}\n[model]\nm5 = -1\n", paper)).unwrap();
    let o = ridesweep(
        &[
            "calibrate",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--force",
        ],
        t.path(),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("bad.toml") && err.contains("model.m5"),
        "{err}"
    );
    assert!(!err.contains("overlay.toml"), "{err}");
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "# mine\n");
}

#[test]
fn validate_refuses_a_foreign_report_file_and_force_replaces_it() {
    let t = tempfile::tempdir().unwrap();
    let paper = repo().join("configs/paper.toml");
    let paper = paper.to_str().unwrap();
    let xml = t.path().join("notes.xml");
    let md = t.path().join("notes.md");
    std::fs::write(&xml, "<notes/>\n").unwrap();
    std::fs::write(&md, "# mine\n").unwrap();
    let cheap = ["--instances", "2", "--duration", "1.5"];
    for (flag, file) in [("--junit", &xml), ("--summary", &md)] {
        let mut args = vec!["validate", paper, flag, file.to_str().unwrap()];
        args.extend(cheap);
        let o = ridesweep(&args, t.path());
        let err = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{flag}: {err}");
        let name = file.file_name().unwrap().to_str().unwrap();
        assert!(
            err.contains(name) && err.contains("--force"),
            "{flag}: {err}"
        );
    }
    assert_eq!(std::fs::read_to_string(&xml).unwrap(), "<notes/>\n");
    assert_eq!(std::fs::read_to_string(&md).unwrap(), "# mine\n");
    // A folder is never a report file, --force or not.
    let o = ridesweep(
        &[
            "validate",
            paper,
            "--junit",
            t.path().to_str().unwrap(),
            "--force",
        ],
        t.path(),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("is a folder"), "{}", stderr(&o));
    // --force replaces both (this needs an adapter: llvmpipe counts).
    let mut args = vec![
        "validate",
        paper,
        "--junit",
        xml.to_str().unwrap(),
        "--summary",
        md.to_str().unwrap(),
        "--force",
    ];
    args.extend(cheap);
    if gpu_support::context().is_none() {
        return; // said loudly by gpu_support
    }
    let o = ridesweep(&args, t.path());
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(1),
        "{}",
        stderr(&o)
    );
    assert!(std::fs::read_to_string(&xml)
        .unwrap()
        .contains("<testsuites name=\"ridesweep validate\""));
    assert!(std::fs::read_to_string(&md)
        .unwrap()
        .contains("### ridesweep validate:"));
}

#[test]
fn run_merge_and_report_refuse_a_foreign_folder_and_offer_no_force() {
    let t = tempfile::tempdir().unwrap();
    let study = repo().join("configs/study_road_classes.toml");
    let study = study.to_str().unwrap();
    let d = foreign_folder(t.path(), "f_run");
    let ds = d.to_str().unwrap();
    let o = ridesweep(&["run", study, "--out", ds, "--backend", "cpu"], t.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(ds) && err.contains("nothing was overwritten"),
        "{err}"
    );
    assert!(untouched(&d));
    // `--force` is not an option of run (nor of merge): refused as unknown.
    let o = ridesweep(&["run", study, "--out", ds, "--force"], t.path());
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--force"), "{}", stderr(&o));
    assert!(untouched(&d));

    // A small real run, then: merge into a foreign folder, report of a foreign folder.
    let cfg = t.path().join("tiny.toml");
    std::fs::write(
        &cfg,
        format!(
            "base = {:?}\n[simulation]\nduration_s = 1.0\n[sweep]\ninstances = 2\n\
             [[sweep.scenario]]\nname = \"a\"\n",
            repo().join("configs/paper.toml")
        ),
    )
    .unwrap();
    let run_dir = t.path().join("run");
    let o = ridesweep(
        &[
            "run",
            cfg.to_str().unwrap(),
            "--out",
            run_dir.to_str().unwrap(),
            "--backend",
            "cpu",
            "--quiet",
        ],
        t.path(),
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let m = foreign_folder(t.path(), "f_merge");
    let o = ridesweep(
        &[
            "merge",
            "--out",
            m.to_str().unwrap(),
            run_dir.to_str().unwrap(),
        ],
        t.path(),
    );
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains(m.to_str().unwrap()) && err.contains("nothing was overwritten"));
    assert!(untouched(&m));
    let r = foreign_folder(t.path(), "f_report");
    let o = ridesweep(&["report", r.to_str().unwrap()], t.path());
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(r.to_str().unwrap()) && err.contains("run.json"),
        "{err}"
    );
    assert!(untouched(&r));
    // In a run folder, report rewrites its own files only.
    std::fs::write(run_dir.join("notes.txt"), "mine\n").unwrap();
    std::fs::write(run_dir.join("plots/notes.txt"), "mine\n").unwrap();
    let o = ridesweep(&["report", run_dir.to_str().unwrap()], t.path());
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(run_dir.join("notes.txt")).unwrap(),
        "mine\n"
    );
    assert_eq!(
        std::fs::read_to_string(run_dir.join("plots/notes.txt")).unwrap(),
        "mine\n"
    );
}
