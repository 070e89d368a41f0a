//! The exclusive lock on a run's output folder, so that two commands never write one folder
//! at once (a `run` and a `run --resume` would otherwise race over the same part files and
//! journal).
//!
//! The lock is a file, `run.lock`, created exclusively (`create_new`, atomic on every local
//! file system) and holding the holder's pid and host. It is removed when the holder ends
//! (also on an error). A lock whose holder is gone — same host, no such process — is stale
//! (a `kill -9`): it is taken over, and the user is told. A lock held by a process on
//! another host cannot be checked and is refused with the way to clear it.

use std::fs::{self, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Name of the lock file in an output folder.
pub const LOCK_FILE: &str = "run.lock";

/// A held lock; dropping it releases the folder.
#[derive(Debug)]
pub struct FolderLock {
    path: PathBuf,
}

/// This machine's host name (the kernel's, else `$HOSTNAME`, else `unknown`).
pub fn host_name() -> String {
    fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "unknown".into())
}

/// Whether process `pid` exists on this host; `None` where that cannot be told (no /proc).
fn process_alive(pid: u32) -> Option<bool> {
    if !Path::new("/proc/self").exists() {
        return None;
    }
    Some(Path::new(&format!("/proc/{pid}")).exists())
}

/// The holder recorded in a lock file: (pid, host).
fn read_holder(path: &Path) -> Option<(u32, String)> {
    let text = fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    Some((v["pid"].as_u64()? as u32, v["host"].as_str()?.to_string()))
}

impl FolderLock {
    /// Takes the lock of folder `dir` (which must exist), or says who holds it.
    pub fn acquire(dir: &Path) -> Result<FolderLock> {
        let path = dir.join(LOCK_FILE);
        let host = host_name();
        let me = serde_json::json!({ "pid": std::process::id(), "host": host }).to_string();
        // Two tries: the second after removing a stale lock.
        for _ in 0..2 {
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut f) => {
                    f.write_all(me.as_bytes())
                        .and_then(|()| f.sync_all())
                        .map_err(|e| Error::io(&path, e))?;
                    return Ok(FolderLock { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = read_holder(&path);
                    let stale = match &holder {
                        Some((pid, h)) if *h == host => process_alive(*pid) == Some(false),
                        // Unreadable: a holder killed between creating and writing it, or
                        // one writing it right now; only an old one is stale.
                        None => fs::metadata(&path)
                            .and_then(|m| m.modified())
                            .ok()
                            .and_then(|t| t.elapsed().ok())
                            .is_some_and(|age| age.as_secs() > 60),
                        _ => false,
                    };
                    if !stale {
                        let who = match holder {
                            Some((pid, h)) => format!("process {pid} on host `{h}`"),
                            None => "another process".into(),
                        };
                        return Err(Error::Other(format!(
                            "{}: in use by {who} (lock file {}); wait for it to finish, or \
                             remove the lock file if that process is gone",
                            dir.display(),
                            path.display()
                        )));
                    }
                    eprintln!(
                        "{}: removing a stale lock ({}), its holder is gone",
                        dir.display(),
                        match holder {
                            Some((pid, h)) => format!("process {pid} on host `{h}`"),
                            None => "unreadable".into(),
                        }
                    );
                    fs::remove_file(&path).map_err(|e| Error::io(&path, e))?;
                }
                Err(e) => return Err(Error::io(&path, e)),
            }
        }
        Err(Error::Other(format!(
            "{}: could not take the lock {} (taken again at once by another process)",
            dir.display(),
            path.display()
        )))
    }
}

impl Drop for FolderLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}
