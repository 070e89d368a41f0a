//! Atomic file writes and the content hash that identifies a run.
//!
//! A result file is written to a temporary file in the same folder, flushed to disk
//! (fsync), then renamed over its final name, and the folder is synced: a crash leaves
//! either the old file, the new one, or a stray `.tmp` — never a truncated CSV under the
//! final name that looks complete. A write that fails removes its temporary file.

use std::fs::{self, File};
use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

/// Writes `bytes` to `path` atomically (temp file in the same folder, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    write_atomic_with(path, |tmp| {
        File::create(tmp)
            .and_then(|mut f| f.write_all(bytes))
            .map_err(|e| Error::io(tmp, e))
    })
}

/// Writes the file `path` atomically with a writer that only takes a path (a plotting
/// backend): `write` writes a temporary file in the same folder, which is then synced and
/// renamed over `path`. On failure the temporary file is removed and `path` is untouched
/// (a full disk leaves no half SVG under the final name, and no `.tmp` behind).
pub fn write_atomic_with(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| Error::Other(format!("{}: not a file path", path.display())))?;
    let tmp = dir.join(format!(".{}.tmp", name.to_string_lossy()));
    let done = write(&tmp)
        .and_then(|()| {
            File::open(&tmp)
                .and_then(|f| f.sync_all())
                .map_err(|e| Error::io(&tmp, e))
        })
        .and_then(|()| fs::rename(&tmp, path).map_err(|e| Error::io(path, e)));
    if let Err(e) = done {
        // A failed write (a full disk…) leaves nothing behind: the old file, if any, stays.
        let _ = fs::remove_file(&tmp);
        return Err(e);
    }
    // The rename is durable only once the folder's entry is on disk too.
    if let Ok(d) = File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Writes a file the user named on the command line (`--junit`, `--summary`): through a
/// symbolic link to the file it names (the link stays a link), into a device or FIFO as
/// that device (`/dev/stdout`, `/dev/null`: never replaced by a regular file), and
/// atomically otherwise.
pub fn write_named_file(path: &Path, bytes: &[u8]) -> Result<()> {
    let target = resolve_links(path)?;
    match fs::metadata(&target) {
        Ok(m) if !m.is_file() && !m.is_dir() => fs::OpenOptions::new()
            .write(true)
            .open(&target)
            .and_then(|mut f| f.write_all(bytes).and_then(|()| f.flush()))
            .map_err(|e| Error::io(&target, e)),
        _ => write_atomic(&target, bytes),
    }
}

/// The file `path` names after following its symbolic links (each relative link read
/// beside the link); `path` itself when it is not a link. A loop of links is an error.
pub fn resolve_links(path: &Path) -> Result<std::path::PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let to = fs::read_link(&p).map_err(|e| Error::io(&p, e))?;
                p = match p.parent() {
                    Some(dir) if to.is_relative() => dir.join(to),
                    _ => to,
                };
            }
            _ => return Ok(p),
        }
    }
    Err(Error::Other(format!(
        "{}: too many levels of symbolic links",
        path.display()
    )))
}

/// Whether two paths name the same file (after links; for files not yet there, the same
/// folder and name).
pub fn same_file(a: &Path, b: &Path) -> bool {
    let key = |p: &Path| -> Option<std::path::PathBuf> {
        let p = resolve_links(p).ok()?;
        if let Ok(c) = fs::canonicalize(&p) {
            return Some(c);
        }
        let dir = p
            .parent()
            .filter(|d| !d.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        Some(fs::canonicalize(dir).ok()?.join(p.file_name()?))
    };
    match (key(a), key(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// FNV-1a, 64 bit: a small, stable, dependency-free hash of a run's identity (not a
/// security measure: it tells runs apart, it does not authenticate them).
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// Creates a folder and its parents.
pub fn create_dir(path: &Path) -> Result<()> {
    fs::create_dir_all(path).map_err(|e| Error::io(path, e))
}

/// Name of the marker file that says which ridesweep command wrote a folder's files.
pub const OUTPUT_MARKER: &str = ".ridesweep-output";

/// Claims `dir` for the files of `command` (e.g. `simulate`), before anything is written.
///
/// A missing or empty folder is created and marked ([`OUTPUT_MARKER`] holds the command's
/// name). A folder marked by the same command holds only what an earlier run of it wrote,
/// and is reused: its files are replaced one by one. Anything else — an unrelated folder, a
/// finished `run` folder, the output of another command — is refused, touching nothing,
/// unless `force` (the user's explicit `--force`) says its files may be overwritten.
pub fn claim_output_dir(dir: &Path, command: &str, force: bool) -> Result<()> {
    let marker = dir.join(OUTPUT_MARKER);
    if dir.exists() {
        let mut others: Vec<String> = fs::read_dir(dir)
            .map_err(|e| Error::io(dir, e))?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .filter(|n| n != OUTPUT_MARKER)
            .collect();
        others.sort();
        let owner = fs::read_to_string(&marker).ok();
        let ours = owner.as_deref().map(str::trim) == Some(command);
        if !others.is_empty() && !ours && !force {
            let shown: Vec<&str> = others.iter().take(3).map(String::as_str).collect();
            let whose = match owner.as_deref().map(str::trim) {
                Some(o) => format!("written by `ridesweep {o}`"),
                None => "not written by ridesweep".to_string(),
            };
            return Err(Error::Other(format!(
                "{}: holds files {whose} ({}{}); nothing was overwritten: choose another \
                 --out, or pass --force to overwrite them",
                dir.display(),
                shown.join(", "),
                if others.len() > shown.len() {
                    format!(" and {} more", others.len() - shown.len())
                } else {
                    String::new()
                }
            )));
        }
        if ours {
            return Ok(());
        }
    } else {
        create_dir(dir)?;
    }
    write_atomic(&marker, format!("{command}\n").as_bytes())
}

/// Removes a temporary file when dropped, unless [`TempFile::keep`] was called: a command
/// that fails half-way (a full disk, a diverged integration) leaves nothing behind.
#[derive(Debug)]
pub struct TempFile(Option<std::path::PathBuf>);

impl TempFile {
    /// Guards `path`.
    pub fn new(path: &Path) -> Self {
        TempFile(Some(path.to_path_buf()))
    }

    /// The file was renamed into place (or is wanted): do not remove it.
    pub fn keep(&mut self) {
        self.0 = None;
    }
}

impl Drop for TempFile {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = fs::remove_file(p);
        }
    }
}
