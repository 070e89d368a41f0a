//! Records the commit the binary is built from (`RIDESWEEP_GIT_COMMIT`, with `-dirty` when
//! the binary's sources differ from it; `unknown` outside a git checkout), so that a
//! manifest names the code that computed it, not whatever repository the user runs it in.
//! The logic, and why it never makes the next build dirty, is in `build/git_commit.rs`.

#[path = "build/git_commit.rs"]
mod git_commit;

use std::path::Path;

fn main() {
    for p in git_commit::INPUTS {
        println!("cargo:rerun-if-changed={p}");
    }
    let dir = std::env::var("CARGO_MANIFEST_DIR").unwrap_or_else(|_| ".".into());
    let found = git_commit::git_commit(Path::new(&dir));
    for p in &found.watched {
        println!("cargo:rerun-if-changed={}", p.display());
    }
    println!("cargo:rustc-env=RIDESWEEP_GIT_COMMIT={}", found.commit);
}
