//! Issue 10, the real binary under hostile use: closed pipes and full devices (item 2),
//! folders it did not write (item 1), concurrent writers (item 4), the build's commit
//! (item 7) and nonsense arguments (item 15).

use crate::common;

use std::io::Read;
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ridesweep"));
    c.current_dir(common::repo());
    c
}

fn stderr_of(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A 20 s, 1 kHz CSV of a 4 Hz sine (m/s²) for `iso2631`.
fn sine_csv(dir: &Path) -> std::path::PathBuf {
    let mut s = String::from("t,seat\n");
    for n in 0..20_000 {
        let t = n as f64 / 1000.0;
        s.push_str(&format!(
            "{t:.3},{:.6}\n",
            (2.0 * std::f64::consts::PI * 4.0 * t).sin()
        ));
    }
    let p = dir.join("sine.csv");
    std::fs::write(&p, s).unwrap();
    p
}

#[test]
fn a_closed_pipe_ends_quietly_and_a_full_device_is_a_clean_error() {
    let t = tempfile::tempdir().unwrap();
    let csv = sine_csv(t.path());
    let csv = csv.to_str().unwrap();
    let cases: Vec<Vec<&str>> = vec![
        vec!["modes", "configs/paper.toml"],
        vec!["modes", "configs/paper.toml", "--json"],
        vec!["iso2631", csv],
        vec!["iso2631", csv, "--json"],
    ];
    for args in &cases {
        // The reader goes away before anything is written: `… | head -0`.
        let mut child = bin()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let mut err = String::new();
        child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        let status = child.wait().unwrap();
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            status.code() == Some(0) || status.code() == Some(141),
            "{args:?}: closed pipe gave {status:?}: {err}"
        );
        assert!(
            !err.contains("error"),
            "{args:?}: closed pipe is no error: {err}"
        );

        // A full device: a clean error, exit 2.
        let full = std::fs::OpenOptions::new().write(true).open("/dev/full");
        let Ok(full) = full else {
            eprintln!("no /dev/full here: the full-device half is not checked");
            continue;
        };
        let o = bin().args(args).stdout(full).output().unwrap();
        let err = stderr_of(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(
            err.contains("writing to standard output") && err.contains("No space left"),
            "{args:?}: {err}"
        );
    }
}

#[test]
fn simulate_and_freq_refuse_a_folder_they_did_not_write() {
    let t = tempfile::tempdir().unwrap();
    for cmd in ["simulate", "freq"] {
        let dir = t.path().join(cmd);
        std::fs::create_dir(&dir).unwrap();
        std::fs::write(dir.join("history.csv"), "my own measurements\n").unwrap();
        std::fs::write(dir.join("response_psd.csv"), "keep me\n").unwrap();
        let extra: &[&str] = if cmd == "simulate" {
            &["--every", "400"]
        } else {
            &["--points", "20"]
        };
        let run = |force: bool| {
            let mut c = bin();
            c.args([cmd, "configs/paper.toml", "--out", dir.to_str().unwrap()])
                .args(extra);
            if force {
                c.arg("--force");
            }
            c.output().unwrap()
        };
        let o = run(false);
        let err = stderr_of(&o);
        assert_eq!(o.status.code(), Some(2), "{cmd}: {err}");
        assert!(
            err.contains("not written by ridesweep") && err.contains("--force"),
            "{cmd}: {err}"
        );
        assert_eq!(
            std::fs::read_to_string(dir.join("history.csv")).unwrap(),
            "my own measurements\n",
            "{cmd} overwrote a file it did not write"
        );
        assert_eq!(
            std::fs::read_dir(&dir).unwrap().count(),
            2,
            "{cmd} wrote into it"
        );
        // --force overwrites; then the folder is the command's own and is reused freely.
        let o = run(true);
        assert!(o.status.success(), "{cmd} --force: {}", stderr_of(&o));
        let o = run(false);
        assert!(o.status.success(), "{cmd} again: {}", stderr_of(&o));
    }
    // A finished run folder is refused by simulate, and simulate's folder by freq.
    let sim = t.path().join("simulate");
    let o = bin()
        .args(["freq", "configs/paper.toml", "--points", "20", "--out"])
        .arg(&sim)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr_of(&o).contains("written by `ridesweep simulate`"),
        "{}",
        stderr_of(&o)
    );
    let study = common::repo().join("results/study_paper");
    if study.join("run.json").exists() {
        let before = std::fs::read(study.join("summary.csv")).unwrap();
        let o = bin()
            .args(["simulate", "configs/paper.toml", "--every", "400", "--out"])
            .arg(&study)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", stderr_of(&o));
        assert_eq!(std::fs::read(study.join("summary.csv")).unwrap(), before);
        assert!(!study.join("history.csv").exists());
    }
}

/// A sweep config of `instances` points, one per batch, on the paper base.
fn sweep_config(dir: &Path, instances: u32, duration_s: f64) -> std::path::PathBuf {
    let p = dir.join("sweep.toml");
    let base = common::repo().join("configs/paper.toml");
    std::fs::write(
        &p,
        format!(
            "base = {:?}\n[simulation]\nduration_s = {duration_s}\n[sweep]\ninstances = \
             {instances}\nseed = 5\nbatch = 1\n",
            base.to_str().unwrap()
        ),
    )
    .unwrap();
    p
}

#[test]
fn a_second_writer_is_refused_while_the_first_holds_the_folder() {
    let t = tempfile::tempdir().unwrap();
    let cfg = sweep_config(t.path(), 96, 3.0);
    let out = t.path().join("out");
    let run = |resume: bool| {
        let mut c = bin();
        c.args([
            "run",
            cfg.to_str().unwrap(),
            "--backend",
            "cpu",
            "--quiet",
            "--out",
        ])
        .arg(&out);
        if resume {
            c.arg("--resume");
        }
        c.stdout(Stdio::null()).stderr(Stdio::piped());
        c
    };
    let first = run(false).spawn().unwrap();
    // Wait for the first to hold the lock and to have finished a batch.
    let started = Instant::now();
    while !(out.join("run.lock").exists() && out.join("parts/part-000000.csv").exists()) {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "first run never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    let second = run(true).output().unwrap();
    let first = first.wait_with_output().unwrap();
    assert!(first.status.success(), "first: {}", stderr_of(&first));
    let err = stderr_of(&second);
    assert_eq!(second.status.code(), Some(2), "second: {err}");
    assert!(
        err.contains("in use by process") && err.contains("run.lock"),
        "{err}"
    );
    assert!(
        !out.join("run.lock").exists(),
        "the lock outlives its holder"
    );
    // One journal line per batch: nothing computed twice.
    let journal = std::fs::read_to_string(out.join("journal.jsonl")).unwrap();
    let mut batches: Vec<u64> = journal
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["batch"]
                .as_u64()
                .unwrap()
        })
        .collect();
    let n = batches.len();
    batches.sort();
    batches.dedup();
    assert_eq!((n, batches.len()), (96, 96));
    // Now the folder is free: a resume re-derives it.
    let again = run(true).output().unwrap();
    assert!(again.status.success(), "{}", stderr_of(&again));
}

#[test]
fn a_lock_of_a_live_process_is_refused_and_a_stale_one_taken_over() {
    let t = tempfile::tempdir().unwrap();
    let cfg = sweep_config(t.path(), 2, 1.5);
    let out = t.path().join("out");
    std::fs::create_dir(&out).unwrap();
    let host = ridesweep::sweep::lock::host_name();
    // This test's own process is alive: its lock holds.
    let me = std::process::id();
    std::fs::write(
        out.join("run.lock"),
        format!("{{\"pid\":{me},\"host\":\"{host}\"}}"),
    )
    .unwrap();
    let run = || {
        bin()
            .args([
                "run",
                cfg.to_str().unwrap(),
                "--backend",
                "cpu",
                "--quiet",
                "--out",
            ])
            .arg(&out)
            .output()
            .unwrap()
    };
    let o = run();
    let err = stderr_of(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains(&format!("in use by process {me} on host `{host}`")),
        "{err}"
    );
    assert!(
        !out.join("run.json").exists(),
        "a refused run wrote into the folder"
    );
    // A pid that cannot exist: the lock is stale, taken over, and the user told.
    std::fs::write(
        out.join("run.lock"),
        format!("{{\"pid\":4294967295,\"host\":\"{host}\"}}"),
    )
    .unwrap();
    let o = run();
    let err = stderr_of(&o);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("removing a stale lock"), "{err}");
    assert!(out.join("manifest.json").exists());
    assert!(!out.join("run.lock").exists());
}

#[test]
fn the_manifest_names_the_commit_the_binary_was_built_from() {
    let t = tempfile::tempdir().unwrap();
    let cfg = sweep_config(t.path(), 2, 1.5);
    let out = t.path().join("out");
    // Run from a folder outside any checkout, with git pointed at nothing: the manifest
    // must still name the build's commit, and git must not be asked at run time.
    let o = bin()
        .current_dir(t.path())
        .env("GIT_DIR", t.path().join("no-such-git"))
        .env("PATH", "/nonexistent")
        .args([
            "run",
            cfg.to_str().unwrap(),
            "--backend",
            "cpu",
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr_of(&o));
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    let commit = m["git_commit"].as_str().unwrap();
    assert_eq!(commit, env!("RIDESWEEP_GIT_COMMIT"));
    let hash = commit.trim_end_matches("-dirty");
    let in_checkout = common::repo().join(".git").exists();
    if in_checkout {
        assert!(
            hash.len() == 40 && hash.chars().all(|c| c.is_ascii_hexdigit()),
            "{commit}"
        );
    }
}

#[test]
fn nonsense_arguments_and_a_missing_adapter_are_refused() {
    for args in [
        vec![
            "run",
            "configs/study_paper.toml",
            "--instances",
            "0",
            "--out",
            "/nonexistent/x",
        ],
        vec!["bench", "configs/paper.toml", "--instances", "0"],
        vec!["bench", "configs/paper.toml", "--steps", "0"],
        vec![
            "simulate",
            "configs/paper.toml",
            "--every",
            "0",
            "--out",
            "/nonexistent/x",
        ],
    ] {
        let o = bin().args(&args).output().unwrap();
        let err = stderr_of(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("'0'") && err.contains("1.."),
            "{args:?}: {err}"
        );
    }
    // No adapter at all (the Vulkan and GL loaders pointed at nothing): exit non-zero.
    let o = bin()
        .arg("devices")
        .env("VK_ICD_FILENAMES", "/nonexistent.json")
        .env("VK_DRIVER_FILES", "/nonexistent.json")
        .env("__EGL_VENDOR_LIBRARY_FILENAMES", "/nonexistent.json")
        .env("LIBGL_DRIVERS_PATH", "/nonexistent")
        .output()
        .unwrap();
    let err = stderr_of(&o);
    assert_eq!(
        o.status.code(),
        Some(1),
        "devices without an adapter: {err}"
    );
    assert!(err.contains("no GPU adapter"), "{err}");
}
