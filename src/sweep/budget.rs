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
/// The default where the machine's memory cannot be read (bytes): 2 GiB.
pub const FALLBACK_BYTES: u64 = 2 << 30;
/// Bytes a row read for the report or for exact statistics holds besides its metric
/// values (index, point, scenario and class names, parameters, allocation overhead): the
/// struct is ≈ 250 B and its two short strings two 32-byte allocations. Checked against
/// `/usr/bin/time -v`: 10⁶ rows of 9 kept columns at `--memory 512M` estimate 392 MB and
/// peaked at 444 MB RSS, the binary and the page of aggregates included
/// (results/bench/growth.md, `sel6-parquet`).
pub const ROW_OVERHEAD_BYTES: u64 = 320;

/// The default budget: [`DEFAULT_SHARE`] of `MemTotal` in `/proc/meminfo` (Linux), else
/// [`FALLBACK_BYTES`].
pub fn default_bytes() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find_map(|l| l.strip_prefix("MemTotal:"))
                .and_then(|v| v.trim().strip_suffix("kB"))
                .and_then(|v| v.trim().parse::<u64>().ok())
        })
        .map(|kb| (kb as f64 * 1024.0 * DEFAULT_SHARE) as u64)
        .unwrap_or(FALLBACK_BYTES)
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
