//! Kill + `--resume` gives the same best.toml: the search is stopped after generation 3 by
//! the test hook (`RIDESWEEP_OPTIMIZE_STOP_AFTER`, as a kill after that generation's
//! history was written), resumed, and compared with an uninterrupted run. Its own test
//! binary: the hook is an environment variable of the process.

mod common;
#[path = "optimize/fake.rs"]
mod fake;

use std::sync::atomic::Ordering;

use fake::{args, write_config, FakeOpt};
use ridesweep::cli::optimize_cmd::run_with_backend;
use ridesweep::optimize::STOP_AFTER_ENV;

#[test]
fn kill_and_resume_gives_the_same_best_toml() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = write_config(dir.path(), "a.toml", "", "");
    let text = std::fs::read_to_string(&cfg)
        .unwrap()
        .replace("generations = 12", "generations = 6");
    std::fs::write(&cfg, text).unwrap();
    let whole = dir.path().join("whole");
    run_with_backend(&args(&cfg, &whole, false, vec![]), &FakeOpt::default()).unwrap();

    let cut = dir.path().join("cut");
    std::env::set_var(STOP_AFTER_ENV, "3");
    let e = run_with_backend(&args(&cfg, &cut, false, vec![]), &FakeOpt::default())
        .unwrap_err()
        .to_string();
    std::env::remove_var(STOP_AFTER_ENV);
    assert!(e.contains("stopped after generation 3"), "{e}");
    assert!(!cut.join("best.toml").exists());
    let hist = std::fs::read_to_string(cut.join("history.csv")).unwrap();
    assert_eq!(hist.lines().count(), 1 + 3 * 8, "{hist}");

    let resumed = FakeOpt::default();
    run_with_backend(&args(&cfg, &cut, true, vec![]), &resumed).unwrap();
    // Generations 0–2 were replayed, not recomputed: 3 more generations + the check.
    assert_eq!(resumed.calls.load(Ordering::SeqCst), 3 + 1);
    for f in ["best.toml", "history.csv"] {
        assert_eq!(
            std::fs::read_to_string(whole.join(f)).unwrap(),
            std::fs::read_to_string(cut.join(f)).unwrap(),
            "{f} differs after kill + resume"
        );
    }
}
