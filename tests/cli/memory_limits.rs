//! Issue 31 item 8: the default `--memory` of `run`, `report` and `merge` is a quarter of
//! what this process may use, not of the machine: the address-space and data-segment
//! limits (`ulimit -v`, `ulimit -d`: RLIMIT_AS, RLIMIT_DATA) and the cgroup's memory
//! limit (a Slurm job's allocation) bound it, and the command says which one did.

use crate::common::sweep_fake::*;
use crate::hostile_support::{run_limited, s};

#[test]
fn the_default_memory_budget_is_a_quarter_of_the_address_space_limit() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(
        t.path(),
        "m.toml",
        &passive_and_smc(
            4,
            8,
            4,
            &[SPEED_10_30],
            "\n[sweep.output]\nformat = \"parquet\"\n",
        ),
    );
    let out = t.path().join("out");
    // 1 600 000 KiB of address space: a budget of 400 000 KiB = 390.6 MiB.
    let script = format!(
        "ulimit -v 1600000 && exec \"$0\" run {} --out {} --backend synthetic --quiet",
        s(&cfg),
        s(&out)
    );
    let mut c = std::process::Command::new("sh");
    c.arg("-c")
        .arg(&script)
        .arg(env!("CARGO_BIN_EXE_ridesweep"));
    let r = run_limited(c, None, 120.0);
    r.ok("run under ulimit -v");
    assert!(
        r.stderr.contains("memory budget 390.6 MiB")
            && r.stderr
                .contains("address-space limit (ulimit -v) of 1.5 GiB"),
        "{}",
        r.stderr
    );
    // Once per command, not once per use.
    assert_eq!(r.stderr.matches("memory budget").count(), 1, "{}", r.stderr);
    // --memory given: nothing to say.
    let script = format!(
        "ulimit -v 1600000 && exec \"$0\" report {} --memory 64M",
        s(&out)
    );
    let mut c = std::process::Command::new("sh");
    c.arg("-c")
        .arg(&script)
        .arg(env!("CARGO_BIN_EXE_ridesweep"));
    let r = run_limited(c, None, 120.0);
    r.ok("report with --memory");
    assert!(!r.stderr.contains("memory budget"), "{}", r.stderr);
}
