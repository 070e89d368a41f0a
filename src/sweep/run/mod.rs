//! Running a sweep through a backend, and joining its shards: the last stage, which may
//! import every other.
//!
//! - [`runner`]: batches, part files, the journal, `--resume`, `--shard`.
//! - [`lock`]: the exclusive lock on a run's output folder.
//! - [`merge`]: shards → one run.

pub mod lock;
pub mod merge;
pub mod runner;
