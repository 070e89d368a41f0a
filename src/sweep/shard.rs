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

    /// The instances of this shard among 0..total, ascending (materialised: for checks of
    /// small shards; a run walks [`Self::batches`]).
    pub fn instances(&self, total: u64) -> Vec<u64> {
        (self.k - 1..total).step_by(self.n as usize).collect()
    }

    /// How many of the instances 0..total this shard holds.
    pub fn count(&self, total: u64) -> u64 {
        total.saturating_sub(self.k - 1).div_ceil(self.n)
    }

    /// This shard's instances among 0..total in batches of `batch`, each made when asked
    /// for: a run holds one batch's indices at a time, whatever the shard's size.
    pub fn batches(&self, total: u64, batch: usize) -> ShardBatches {
        ShardBatches {
            first: self.k - 1,
            stride: self.n,
            count: self.count(total),
            batch: batch.max(1) as u64,
        }
    }
}

/// The batches of a shard (see [`Shard::batches`]): batch b holds the shard's instances
/// b·B … (b+1)·B − 1 in shard order, instance j of the shard being first + j·stride.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ShardBatches {
    first: u64,
    stride: u64,
    count: u64,
    batch: u64,
}

impl ShardBatches {
    /// Number of batches.
    pub fn len(&self) -> usize {
        self.count.div_ceil(self.batch) as usize
    }

    /// Whether there is no batch.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Instances in all batches.
    pub fn instances(&self) -> u64 {
        self.count
    }

    /// The instance indices of batch `b` (empty past the last).
    pub fn get(&self, b: usize) -> Vec<u64> {
        let lo = (b as u64).saturating_mul(self.batch).min(self.count);
        let hi = lo.saturating_add(self.batch).min(self.count);
        (lo..hi).map(|j| self.first + j * self.stride).collect()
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

#[cfg(test)]
mod batch_tests {
    use super::*;

    /// The batches made on demand are the materialised list cut into chunks, for shards
    /// that do and do not divide the total, and batches that do and do not divide the shard.
    #[test]
    fn batches_are_the_listed_instances_in_chunks() {
        for (k, n, total, b) in [
            (1, 1, 10, 3),
            (2, 3, 20, 4),
            (3, 3, 2, 5),
            (1, 4, 17, 1),
            (4, 4, 17, 2),
        ] {
            let s = Shard { k, n };
            let listed = s.instances(total);
            let batches = s.batches(total, b);
            assert_eq!(batches.instances(), listed.len() as u64);
            assert_eq!(s.count(total), listed.len() as u64);
            let chunks: Vec<Vec<u64>> = listed.chunks(b).map(<[u64]>::to_vec).collect();
            assert_eq!(batches.len(), chunks.len(), "{k}/{n} of {total} by {b}");
            for (j, c) in chunks.iter().enumerate() {
                assert_eq!(&batches.get(j), c);
            }
            assert!(batches.get(batches.len()).is_empty());
        }
        // 10⁹ instances: nothing is listed until a batch is asked for.
        let huge = Shard { k: 1, n: 1 }.batches(1_000_000_000, 1000);
        assert_eq!(huge.len(), 1_000_000);
        assert_eq!(huge.get(999_999)[999], 999_999_999);
    }
}
