//! `--shard K/N`: which instances one machine of N runs.
//!
//! Shard K of N runs the instances i with i mod N = K − 1 (strided, not contiguous
//! blocks): neighbouring instances differ in cost (scenario, speed, grid cell), so
//! striding balances the shards, and every shard holds all scenarios of most points.

use std::fmt;
use std::str::FromStr;

/// A shard K/N, 1 ≤ K ≤ N.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    /// 1-based shard number K.
    pub k: u64,
    /// Number of shards N.
    pub n: u64,
}

impl Shard {
    /// The whole run.
    pub const WHOLE: Shard = Shard { k: 1, n: 1 };

    /// Whether instance i belongs to this shard.
    pub fn holds(&self, i: u64) -> bool {
        i % self.n == self.k - 1
    }

    /// The instances of this shard among 0..total, ascending.
    pub fn instances(&self, total: u64) -> Vec<u64> {
        (self.k - 1..total).step_by(self.n as usize).collect()
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

impl FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n) = s
            .split_once('/')
            .ok_or_else(|| format!("shard `{s}`: expected K/N, e.g. 2/8"))?;
        let k: u64 = k
            .trim()
            .parse()
            .map_err(|_| format!("shard `{s}`: K is not a whole number"))?;
        let n: u64 = n
            .trim()
            .parse()
            .map_err(|_| format!("shard `{s}`: N is not a whole number"))?;
        if n == 0 || k == 0 || k > n {
            return Err(format!(
                "shard `{s}`: K must lie in 1..=N (shards are numbered from 1), got K = {k}, N = {n}"
            ));
        }
        Ok(Shard { k, n })
    }
}
