//! Records the commit the binary is built from (`RIDESWEEP_GIT_COMMIT`, with `-dirty` when
//! tracked files differ from it; `unknown` outside a git checkout), so that a manifest
//! names the code that computed it, not whatever repository the user runs it in.
//!
//! Cargo reruns this script when HEAD moves (a commit, a checkout), when the branch it
//! points to moves, when the index changes (`git add`) and when the sources change (which
//! may make the tree dirty or clean). In a worktree `.git` is a file, so the paths come
//! from `git rev-parse`, not from reading `.git` directly.

use std::path::{Path, PathBuf};
use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let dir = std::env::var("CARGO_MANIFEST_DIR").ok()?;
    let out = Command::new("git")
        .arg("-C")
        .arg(&dir)
        .args(args)
        // The build's own environment must not point git elsewhere.
        .env_remove("GIT_DIR")
        .env_remove("GIT_WORK_TREE")
        .env_remove("GIT_INDEX_FILE")
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

fn main() {
    for p in ["src", "shaders", "Cargo.toml", "Cargo.lock", "build.rs"] {
        println!("cargo:rerun-if-changed={p}");
    }
    let commit = match git(&["rev-parse", "HEAD"]).filter(|h| !h.is_empty()) {
        Some(head) => {
            let abs = |p: String| -> PathBuf {
                let p = PathBuf::from(p);
                if p.is_absolute() {
                    p
                } else {
                    Path::new(&std::env::var("CARGO_MANIFEST_DIR").unwrap_or_default()).join(p)
                }
            };
            // HEAD and the index of this worktree; the branch ref, possibly packed, in the
            // common git folder.
            for what in ["HEAD", "index"] {
                if let Some(p) = git(&["rev-parse", "--git-path", what]) {
                    println!("cargo:rerun-if-changed={}", abs(p).display());
                }
            }
            if let Some(r) = git(&["symbolic-ref", "-q", "HEAD"]) {
                if let Some(p) = git(&["rev-parse", "--git-path", &r]) {
                    println!("cargo:rerun-if-changed={}", abs(p).display());
                }
            }
            if let Some(p) = git(&["rev-parse", "--git-path", "packed-refs"]) {
                println!("cargo:rerun-if-changed={}", abs(p).display());
            }
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{head}-dirty")
            } else {
                head
            }
        }
        None => "unknown".into(),
    };
    println!("cargo:rustc-env=RIDESWEEP_GIT_COMMIT={commit}");
}
