//! The memory the statistics of a run may hold (`--memory BYTES` of `run`, `report` and
//! `merge`): within it, quantiles are exact (the values of a group of columns are read
//! into memory, sorted and interpolated, as they always were) and the report reads the
//! rows it tabulates; beyond it, quantiles come from the mergeable sketches every part
//! carries ([`crate::stats::sketch`], error stated in summary.csv and the report), and the
//! report is written from the aggregates alone.

use crate::error::Error;

/// Share of the machine's memory taken by default (dimensionless): a quarter leaves the
/// rest to the backend, the page cache that reading the table relies on, and whatever
/// else runs on the machine (a 24 GB workstation: 6 GB, enough for exact quantiles of
/// ≈ 10⁸ values of one column).
pub const DEFAULT_SHARE: f64 = 0.25;
/// The default where neither the machine's memory nor a limit can be read (bytes): 2 GiB.
pub const FALLBACK_BYTES: u64 = 2 << 30;
/// Bytes a row read for the report or for exact statistics holds besides its metric
/// values (index, point, scenario and class names, parameters, allocation overhead): the
/// struct is ≈ 250 B and its two short strings two 32-byte allocations. Checked against
/// `/usr/bin/time -v`: 10⁶ rows of 9 kept columns at `--memory 512M` estimate 392 MB and
/// peaked at 444 MB RSS, the binary and the page of aggregates included
/// (results/bench/growth.md, `sel6-parquet`).
pub const ROW_OVERHEAD_BYTES: u64 = 320;

/// What bounds the memory this process may use, bytes (None: no such limit, or not read).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Limits {
    /// `MemTotal` of `/proc/meminfo`.
    pub mem_total: Option<u64>,
    /// The soft address-space limit (RLIMIT_AS, `ulimit -v`).
    pub address_space: Option<u64>,
    /// The soft data-segment limit (RLIMIT_DATA, `ulimit -d`): the heap counts against it.
    pub data: Option<u64>,
    /// The smallest memory limit of this process's cgroup and its ancestors (cgroup v2
    /// `memory.max`, v1 `memory.limit_in_bytes`: a Slurm job's allocation, a container's),
    /// with the file that set it.
    pub cgroup: Option<(u64, String)>,
}

impl Limits {
    /// This process's limits, read from `/proc` and `/sys/fs/cgroup`.
    pub fn of_this_process() -> Self {
        Self::under(std::path::Path::new("/"))
    }

    /// The limits as the files under `root` state them (`root/proc/meminfo`,
    /// `root/proc/self/limits`, `root/proc/self/cgroup`, `root/sys/fs/cgroup/…`): a test
    /// builds such a tree.
    pub fn under(root: &std::path::Path) -> Self {
        let read = |p: &str| std::fs::read_to_string(root.join(p)).ok();
        let mem_total = read("proc/meminfo").and_then(|t| {
            t.lines()
                .find_map(|l| l.strip_prefix("MemTotal:"))
                .and_then(|v| v.trim().strip_suffix("kB"))
                .and_then(|v| v.trim().parse::<u64>().ok())
                .map(|kb| kb * 1024)
        });
        let limits = read("proc/self/limits").unwrap_or_default();
        Limits {
            mem_total,
            address_space: rlimit(&limits, "Max address space"),
            data: rlimit(&limits, "Max data size"),
            cgroup: cgroup_limit(root, &read("proc/self/cgroup").unwrap_or_default()),
        }
    }

    /// The budget these limits give ([`DEFAULT_SHARE`] of the smallest) and, where a limit
    /// smaller than the machine's memory set it, what to tell the user.
    pub fn default_budget(&self) -> (u64, Option<String>) {
        let mut bound: Vec<(u64, String)> = Vec::new();
        if let Some(b) = self.address_space {
            bound.push((b, "the address-space limit (ulimit -v)".into()));
        }
        if let Some(b) = self.data {
            bound.push((b, "the data-segment limit (ulimit -d)".into()));
        }
        if let Some((b, file)) = &self.cgroup {
            bound.push((*b, format!("the cgroup memory limit ({file})")));
        }
        let Some(total) = self.mem_total else {
            let smallest = bound.into_iter().min_by_key(|b| b.0);
            return match smallest {
                Some((b, what)) => share_of(b, what),
                None => (FALLBACK_BYTES, None),
            };
        };
        match bound
            .into_iter()
            .filter(|b| b.0 < total)
            .min_by_key(|b| b.0)
        {
            Some((b, what)) => share_of(b, what),
            None => ((total as f64 * DEFAULT_SHARE) as u64, None),
        }
    }
}

fn share_of(limit: u64, what: String) -> (u64, Option<String>) {
    let b = (limit as f64 * DEFAULT_SHARE) as u64;
    let say = format!(
        "memory budget {}: a quarter of {what} of {}; pass --memory to set it",
        human(b),
        human(limit)
    );
    (b, Some(say))
}

/// Bytes for people: MiB below 1 GiB, else GiB, one decimal.
fn human(b: u64) -> String {
    let mib = b as f64 / (1u64 << 20) as f64;
    if mib < 1024.0 {
        format!("{mib:.1} MiB")
    } else {
        format!("{:.1} GiB", mib / 1024.0)
    }
}

/// The soft limit on the line of `/proc/self/limits` named `name` (None: unlimited).
fn rlimit(limits: &str, name: &str) -> Option<u64> {
    let line = limits.lines().find(|l| l.starts_with(name))?;
    line[name.len()..].split_whitespace().next()?.parse().ok()
}

/// Limits at or beyond this are "no limit" (cgroup v1 writes 2⁶³ rounded to a page).
const NO_LIMIT: u64 = 1 << 60;

/// The smallest memory limit on the path of this process's cgroups (`cgroup`: the text
/// of `/proc/self/cgroup`) up to the hierarchy's root, v2 and v1, with its file.
fn cgroup_limit(root: &std::path::Path, cgroup: &str) -> Option<(u64, String)> {
    let mut found: Vec<(u64, String)> = Vec::new();
    for line in cgroup.lines() {
        let mut f = line.splitn(3, ':');
        let (Some(_), Some(controllers), Some(path)) = (f.next(), f.next(), f.next()) else {
            continue;
        };
        let (base, file) = if controllers.is_empty() {
            ("sys/fs/cgroup", "memory.max")
        } else if controllers.split(',').any(|c| c == "memory") {
            ("sys/fs/cgroup/memory", "memory.limit_in_bytes")
        } else {
            continue;
        };
        // The cgroup and each ancestor: a job's step inside its allocation is bounded by
        // both. (In a container the path may not exist under the mount: its root counts.)
        let mut dir = std::path::PathBuf::from(path.trim_start_matches('/'));
        loop {
            let p = root.join(base).join(&dir).join(file);
            if let Some(v) = std::fs::read_to_string(&p)
                .ok()
                .and_then(|t| t.trim().parse::<u64>().ok())
                .filter(|&v| v < NO_LIMIT)
            {
                let shown = std::path::Path::new("/").join(base).join(&dir).join(file);
                found.push((v, shown.display().to_string()));
            }
            if !dir.pop() {
                break;
            }
        }
    }
    found.into_iter().min_by_key(|f| f.0)
}

/// The default budget: [`DEFAULT_SHARE`] of the smallest of the machine's memory
/// (`MemTotal`), this process's address-space and data limits and its cgroup's memory
/// limit ([`Limits`]), else [`FALLBACK_BYTES`]. A limit below the machine's memory is said
/// once per command on stderr: on a cluster it is the job's, and `--memory` overrides it.
pub fn default_bytes() -> u64 {
    static SAID: std::sync::Once = std::sync::Once::new();
    let (bytes, say) = Limits::of_this_process().default_budget();
    if let Some(say) = say {
        SAID.call_once(|| eprintln!("{say}"));
    }
    bytes
}

/// Parses `--memory`: bytes, with an optional K, M, G or T suffix (powers of 1024; `KiB`,
/// `MB` … read the same), at least 1 MiB (less could not hold one part's aggregates).
pub fn parse_bytes(s: &str) -> std::result::Result<u64, String> {
    let t = s.trim();
    let digits = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (num, unit) = t.split_at(digits);
    let x: f64 = num
        .parse()
        .map_err(|_| format!("`{s}` is not a size (e.g. 500M, 2G, 1073741824)"))?;
    let mult: u64 = match unit.trim().to_ascii_uppercase().trim_end_matches('B') {
        "" => 1,
        "K" | "KI" => 1 << 10,
        "M" | "MI" => 1 << 20,
        "G" | "GI" => 1 << 30,
        "T" | "TI" => 1 << 40,
        _ => return Err(format!("`{s}`: unknown unit (use K, M, G or T)")),
    };
    let bytes = x * mult as f64;
    if !(bytes.is_finite() && bytes >= (1u64 << 20) as f64) {
        return Err(format!(
            "`{s}` is below 1M, too little to hold one part's aggregates"
        ));
    }
    Ok(bytes as u64)
}

/// The budget in force: `given` (bytes) or the default.
pub fn resolve(given: Option<u64>) -> u64 {
    given.unwrap_or_else(default_bytes)
}

/// An error for a budget too small for something that has no fallback.
pub fn too_small(what: &str, need: u64, budget: u64) -> Error {
    Error::Other(format!(
        "{what} needs about {need} bytes in memory, more than the budget of {budget} bytes; \
         raise --memory"
    ))
}

#[cfg(test)]
mod tests {
    use super::parse_bytes;

    #[test]
    fn sizes_parse_with_binary_units() {
        assert_eq!(parse_bytes("2G").unwrap(), 2 << 30);
        assert_eq!(parse_bytes("500M").unwrap(), 500 << 20);
        assert_eq!(parse_bytes("1.5GiB").unwrap(), 3 << 29);
        assert_eq!(parse_bytes("1048576").unwrap(), 1 << 20);
        assert!(parse_bytes("12").is_err());
        assert!(parse_bytes("3X").is_err());
    }
}
