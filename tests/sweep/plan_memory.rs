//! A sweep of 10⁷ sample points runs under a 700 MB address-space limit: the plan is lazy
//! (an instance is a function of its index), so the eager plan's ~1.6 GB are never
//! needed. `run` of shard 1/5000000 plans all 10⁷ points and computes the two of its
//! shard, instances 0 and 5 000 000 (CPU backend, a 1.5 s drive), exit 0.

use std::process::Command;

#[test]
fn a_ten_million_point_sweep_plans_under_a_700_mb_limit() {
    let dir = std::env::temp_dir().join(format!("ridesweep-plan-memory-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let base =
        include_str!("../../configs/paper.toml").replace("duration_s = 5.0", "duration_s = 1.5");
    assert!(
        base.contains("duration_s = 1.5"),
        "the paper config sets duration_s = 5.0"
    );
    let cfg = dir.join("huge.toml");
    std::fs::write(
        &cfg,
        format!(
            "{base}\n\n[sweep]\ninstances = 10000000\nseed = 1\nsampling = \"random\"\n\n\
             [sweep.params]\nc = {{ dist = \"uniform\", lo = 1e-6, hi = 2e-6 }}\n"
        ),
    )
    .unwrap();
    let out_dir = dir.join("out");
    let out = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -v 700000 && exec \"{}\" run \"{}\" --out \"{}\" --backend cpu --shard 1/5000000",
            env!("CARGO_BIN_EXE_ridesweep"),
            cfg.display(),
            out_dir.display()
        ))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("exit {:?}; stderr: {stderr}", out.status.code());
    assert_eq!(out.status.code(), Some(0), "runs: {stderr}");
    assert!(!stderr.contains("panicked"), "no panic: {stderr}");
    let table = std::fs::read_to_string(out_dir.join("instances.csv")).unwrap();
    let index: Vec<&str> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(index, ["0", "5000000"], "the shard's two instances");
    let _ = std::fs::remove_dir_all(&dir);
}
