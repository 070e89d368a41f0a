//! A sweep whose plan does not fit the memory available is an error naming the key, not an
//! abort: `run` on 10⁷ sample points under a 700 MB address-space limit (the plan would need
//! about 3 GB) exits 2 with a message, no panic, no signal.

use std::process::Command;

#[test]
fn a_plan_too_large_for_the_memory_limit_is_an_error() {
    let dir = std::env::temp_dir().join(format!("ridesweep-plan-memory-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let base = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/paper.toml");
    let cfg = dir.join("huge.toml");
    std::fs::write(
        &cfg,
        format!(
            "base = \"{base}\"\n\n[sweep]\ninstances = 10000000\nseed = 1\nsampling = \"random\"\n\n\
             [sweep.params]\nc = {{ dist = \"uniform\", lo = 1e-6, hi = 2e-6 }}\n"
        ),
    )
    .unwrap();
    let out = Command::new("bash")
        .arg("-c")
        .arg(format!(
            "ulimit -v 700000 && exec \"{}\" run \"{}\" --out \"{}\" --backend cpu",
            env!("CARGO_BIN_EXE_ridesweep"),
            cfg.display(),
            dir.join("out").display()
        ))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("exit {:?}; stderr: {stderr}", out.status.code());
    assert_eq!(
        out.status.code(),
        Some(2),
        "a clean error exit, not a signal: {stderr}"
    );
    assert!(
        stderr.contains("sweep.instances"),
        "names the key: {stderr}"
    );
    assert!(stderr.contains("MB"), "says how much memory: {stderr}");
    assert!(!stderr.contains("panicked"), "no panic: {stderr}");
    let _ = std::fs::remove_dir_all(&dir);
}
