//! What the issue-17 tests (tests/cli/*_hostile.rs of issue 17) share: the real binary run with a time
//! limit (a hang is a failure, not a stuck test), its outcome, and small input files.
#![allow(dead_code)]

use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The binary, to run in the repository root.
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_ridesweep"));
    c.current_dir(repo());
    c
}

/// How a run of the binary ended.
#[derive(Debug)]
pub struct Outcome {
    /// Exit code (None when a signal ended it or it was killed for its time limit).
    pub code: Option<i32>,
    /// The signal that ended it, if any.
    pub signal: Option<i32>,
    /// Whether it ran past its time limit (and was killed).
    pub timed_out: bool,
    pub stdout: String,
    pub stderr: String,
    /// Wall time, s.
    pub seconds: f64,
}

impl Outcome {
    /// A panic (exit 101), an abort or other signal, or a hang: never acceptable.
    pub fn crashed(&self) -> Option<String> {
        if self.timed_out {
            return Some(format!("hung: still running after {:.0} s", self.seconds));
        }
        if let Some(s) = self.signal {
            return Some(format!("killed by signal {s}"));
        }
        if self.code == Some(101) || self.stderr.contains("panicked") {
            return Some("panicked".into());
        }
        None
    }

    /// Asserts exit 2 with a message containing every one of `needles`.
    pub fn refused_with(&self, what: &str, needles: &[&str]) {
        assert_eq!(
            self.code,
            Some(2),
            "{what}: expected a clean refusal (exit 2), got {self:?}"
        );
        for n in needles {
            assert!(
                self.stderr.contains(n),
                "{what}: the message should name `{n}`: {}",
                self.stderr
            );
        }
    }

    /// Asserts exit 0.
    pub fn ok(&self, what: &str) {
        assert_eq!(self.code, Some(0), "{what}: expected success, got {self:?}");
    }
}

/// Runs `cmd` with `stdin` fed to it, killing it after `limit_s` seconds.
pub fn run_limited(mut cmd: Command, stdin: Option<&[u8]>, limit_s: f64) -> Outcome {
    cmd.stdout(Stdio::piped()).stderr(Stdio::piped());
    cmd.stdin(if stdin.is_some() {
        Stdio::piped()
    } else {
        Stdio::null()
    });
    let t0 = Instant::now();
    let mut child = cmd.spawn().expect("the binary starts");
    if let (Some(bytes), Some(mut pipe)) = (stdin, child.stdin.take()) {
        let bytes = bytes.to_vec();
        std::thread::spawn(move || {
            let _ = pipe.write_all(&bytes);
        });
    }
    let mut out = child.stdout.take().unwrap();
    let mut err = child.stderr.take().unwrap();
    let t_out = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = out.read_to_end(&mut s);
        s
    });
    let t_err = std::thread::spawn(move || {
        let mut s = Vec::new();
        let _ = err.read_to_end(&mut s);
        s
    });
    let mut timed_out = false;
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if t0.elapsed() > Duration::from_secs_f64(limit_s) {
            timed_out = true;
            let _ = child.kill();
            break child.wait().expect("wait after kill");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let stdout = String::from_utf8_lossy(&t_out.join().unwrap()).into_owned();
    let stderr = String::from_utf8_lossy(&t_err.join().unwrap()).into_owned();
    use std::os::unix::process::ExitStatusExt;
    Outcome {
        code: if timed_out { None } else { status.code() },
        signal: if timed_out { None } else { status.signal() },
        timed_out,
        stdout,
        stderr,
        seconds: t0.elapsed().as_secs_f64(),
    }
}

/// Runs the binary with `args` in the repository root, limited to `limit_s` seconds.
pub fn ridesweep(args: &[&str], limit_s: f64) -> Outcome {
    let mut c = bin();
    c.args(args);
    run_limited(c, None, limit_s)
}

/// The paper's config with each `(line start, replacement line)` edit applied to the line
/// that starts with it (every edit must match a line) and `extra` appended; written to
/// `dir/name`.
pub fn paper_with(dir: &Path, name: &str, edits: &[(&str, &str)], extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("configs/paper.toml")).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    for (start, new) in edits {
        let l = lines
            .iter_mut()
            .find(|l| l.starts_with(start))
            .unwrap_or_else(|| panic!("no line starts with `{start}`"));
        *l = new.to_string();
    }
    let path = dir.join(name);
    std::fs::write(&path, lines.join("\n") + "\n" + extra).unwrap();
    path
}

/// A CSV of a 4 Hz sine (m/s²) at `rate_hz` for `seconds`, header `header`.
pub fn sine_csv(dir: &Path, name: &str, header: &str, rate_hz: f64, seconds: f64) -> PathBuf {
    let mut s = format!("{header}\n");
    let n = (rate_hz * seconds).round() as u64;
    let cols = header.split(',').count() - 1;
    for k in 0..n {
        let t = k as f64 / rate_hz;
        let a = (std::f64::consts::TAU * 4.0 * t).sin();
        s.push_str(&format!("{t:.9}"));
        for _ in 0..cols {
            s.push_str(&format!(",{a:.6}"));
        }
        s.push('\n');
    }
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

/// A measured profile of `length_m` at 5 cm spacing: a 2 m wave of 5 mm amplitude times
/// `scale`.
pub fn profile_csv(dir: &Path, name: &str, length_m: f64, scale: f64) -> PathBuf {
    let mut s = String::from("distance_m,left_m,right_m\n");
    let n = (length_m / 0.05) as usize;
    for k in 0..=n {
        let x = k as f64 * 0.05;
        let z = 0.005 * scale * (std::f64::consts::TAU * x / 2.0).sin();
        s.push_str(&format!("{x:.2},{z:e},{z:e}\n"));
    }
    let p = dir.join(name);
    std::fs::write(&p, s).unwrap();
    p
}

/// The path as a `&str` (the tests' temporary paths are UTF-8).
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}
