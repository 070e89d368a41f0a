//! The build script's commit detection (`build/git_commit.rs`) on repositories laid out the
//! ways that once made every build recompile the crate: no `packed-refs`, refs packed after
//! the fact, and a `git status` that rewrote the index Cargo watches.

#[path = "../build/git_commit.rs"]
#[allow(dead_code)]
mod git_commit;

use std::path::Path;
use std::process::Command;

fn git(dir: &Path, args: &[&str]) -> String {
    let out = Command::new("git")
        .arg("-C")
        .arg(dir)
        .args([
            "-c",
            "user.name=t",
            "-c",
            "user.email=t@t",
            "-c",
            "commit.gpgsign=false",
        ])
        .args(args)
        .env_remove("GIT_DIR")
        .env_remove("GIT_WORK_TREE")
        .env_remove("GIT_INDEX_FILE")
        .output()
        .expect("git runs");
    assert!(
        out.status.success(),
        "git {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).trim().to_string()
}

fn repo() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    git(d, &["init", "-q", "-b", "main"]);
    std::fs::create_dir(d.join("src")).unwrap();
    std::fs::write(d.join("src/lib.rs"), "// lib\n").unwrap();
    std::fs::write(d.join("README.md"), "readme\n").unwrap();
    git(d, &["add", "."]);
    git(d, &["commit", "-q", "-m", "first"]);
    dir
}

#[test]
fn a_repository_without_packed_refs_watches_only_existing_paths() {
    let dir = repo();
    let d = dir.path();
    assert!(
        !d.join(".git/packed-refs").exists(),
        "a fresh repository has no packed refs"
    );
    let found = git_commit::git_commit(d);
    assert_eq!(found.commit, git(d, &["rev-parse", "HEAD"]));
    assert!(
        found.watched.len() >= 3,
        "HEAD, index and the branch: {:?}",
        found.watched
    );
    assert!(
        found.watched.iter().any(|p| p.ends_with("refs/heads/main")),
        "{:?}",
        found.watched
    );
    for p in &found.watched {
        assert!(
            p.exists(),
            "watched path {} does not exist: Cargo would rebuild for ever",
            p.display()
        );
    }
}

#[test]
fn packed_refs_are_watched_once_they_exist_with_the_folder_of_the_missing_loose_ref() {
    let dir = repo();
    let d = dir.path();
    git(d, &["pack-refs", "--all"]);
    assert!(
        !d.join(".git/refs/heads/main").exists(),
        "pack-refs removes the loose ref"
    );
    let found = git_commit::git_commit(d);
    assert!(
        found.watched.iter().any(|p| p.ends_with("packed-refs")),
        "{:?}",
        found.watched
    );
    assert!(
        found.watched.iter().any(|p| p.ends_with("refs/heads")),
        "{:?}",
        found.watched
    );
    assert!(
        !found.watched.iter().any(|p| p.ends_with("refs/heads/main")),
        "{:?}",
        found.watched
    );
    for p in &found.watched {
        assert!(p.exists(), "{}", p.display());
    }
}

#[test]
fn asking_for_the_commit_does_not_rewrite_the_index() {
    let dir = repo();
    let d = dir.path();
    // Make the index stale (a touched file git must re-stat), the case where a plain
    // `git status` refreshes and rewrites it.
    std::thread::sleep(std::time::Duration::from_millis(1100));
    std::fs::write(d.join("src/lib.rs"), "// lib\n").unwrap();
    let index = d.join(".git/index");
    let before = std::fs::metadata(&index).unwrap().modified().unwrap();
    let found = git_commit::git_commit(d);
    let after = std::fs::metadata(&index).unwrap().modified().unwrap();
    assert_eq!(before, after, "the index Cargo watches was rewritten");
    assert!(
        !found.commit.ends_with("-dirty"),
        "same content is clean: {}",
        found.commit
    );
}

#[test]
fn dirty_means_the_binarys_inputs_differ() {
    let dir = repo();
    let d = dir.path();
    let head = git(d, &["rev-parse", "HEAD"]);
    std::fs::write(d.join("README.md"), "edited\n").unwrap();
    assert_eq!(
        git_commit::git_commit(d).commit,
        head,
        "a README edit changes no input"
    );
    std::fs::write(d.join("src/lib.rs"), "// edited\n").unwrap();
    assert_eq!(git_commit::git_commit(d).commit, format!("{head}-dirty"));
}

#[test]
fn outside_git_the_commit_is_unknown() {
    let dir = tempfile::tempdir().unwrap();
    let found = git_commit::git_commit(dir.path());
    assert_eq!(found.commit, "unknown");
    assert!(found.watched.is_empty());
}
