//! Which commit the binary is built from, and which paths Cargo must watch to know when
//! that answer may change. Shared by `build.rs` (through `#[path]`) and by the test
//! `tests/build_script.rs`, which runs it on repositories laid out in the ways that made
//! earlier versions rebuild the crate on every build.
//!
//! Two rules keep the next build clean:
//! - **Only existing paths are watched.** Cargo treats a `rerun-if-changed` path that does
//!   not exist as changed on every build, and `.git/packed-refs` (or the loose branch ref)
//!   is absent in many checkouts. Where the branch's loose ref is absent (its refs are
//!   packed), the folder a commit would create it in is watched instead.
//! - **Git is asked without writing.** `git status` refreshes the index it reads, which is
//!   one of the watched paths; `--no-optional-locks` (and `GIT_OPTIONAL_LOCKS=0`) make it
//!   read only.
//!
//! `-dirty` is judged on the binary's own inputs (`INPUTS`), the paths whose edits change
//! what is compiled; an edited README or test does not make a binary dirty.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The tracked paths the binary is compiled from; the build script reruns when they change.
pub const INPUTS: [&str; 6] = [
    "src",
    "shaders",
    "build",
    "Cargo.toml",
    "Cargo.lock",
    "build.rs",
];

/// What the build script tells Cargo.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GitCommit {
    /// The commit id, with `-dirty` when an input differs from it; `unknown` outside git.
    pub commit: String,
    /// Git paths to watch besides `INPUTS`; each exists when this is computed.
    pub watched: Vec<PathBuf>,
}

fn git(dir: &Path, args: &[&str]) -> Option<String> {
    let out = Command::new("git")
        .arg("--no-optional-locks")
        .arg("-C")
        .arg(dir)
        .args(args)
        // The build's own environment must not point git elsewhere.
        .env_remove("GIT_DIR")
        .env_remove("GIT_WORK_TREE")
        .env_remove("GIT_INDEX_FILE")
        .env("GIT_OPTIONAL_LOCKS", "0")
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// The commit of the repository at `dir` and the git paths that tell when it moves.
pub fn git_commit(dir: &Path) -> GitCommit {
    let Some(head) = git(dir, &["rev-parse", "HEAD"]).filter(|h| !h.is_empty()) else {
        return GitCommit {
            commit: "unknown".into(),
            watched: Vec::new(),
        };
    };
    let abs = |p: String| -> PathBuf {
        let p = PathBuf::from(p);
        if p.is_absolute() {
            p
        } else {
            dir.join(p)
        }
    };
    let mut candidates = Vec::new();
    // HEAD and the index of this worktree (in a worktree `.git` is a file, so the paths
    // come from git, not from reading `.git`).
    for what in ["HEAD", "index"] {
        if let Some(p) = git(dir, &["rev-parse", "--git-path", what]) {
            candidates.push(abs(p));
        }
    }
    // The branch: its loose ref where it exists (a commit rewrites it; `git pack-refs`
    // removes it, which Cargo sees as a change), else the folder a commit would create it
    // in (not the folder always: other branches' commits would then rebuild this one).
    if let Some(r) = git(dir, &["symbolic-ref", "-q", "HEAD"]) {
        if let Some(p) = git(dir, &["rev-parse", "--git-path", &r]) {
            let loose = abs(p);
            match loose.parent() {
                Some(parent) if !loose.exists() => candidates.push(parent.to_path_buf()),
                _ => candidates.push(loose),
            }
        }
    }
    if let Some(p) = git(dir, &["rev-parse", "--git-path", "packed-refs"]) {
        candidates.push(abs(p));
    }
    let watched = candidates.into_iter().filter(|p| p.exists()).collect();
    let mut status = vec!["status", "--porcelain", "--untracked-files=no", "--"];
    status.extend(INPUTS);
    let dirty = git(dir, &status).is_some_and(|s| !s.is_empty());
    let commit = if dirty { format!("{head}-dirty") } else { head };
    GitCommit { commit, watched }
}
