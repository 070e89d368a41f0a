//! Test crate `sweep`: `src/stats/`, `src/sweep/` (the plan, running, sharding, resuming,
//! merging, the results files) and `src/report/` (report.md and its tables), mostly with
//! the fake backend of `crate::common::sweep_fake`, so that the bookkeeping is tested fast
//! and apart from the physics. The hostile cases (`*_hostile.rs`, `report_units.rs`) stand
//! beside the tests of what they attack.
//!
//! One binary for all of them, so that the library and wgpu are linked once. To add a test
//! file: put `tests/sweep/<topic>.rs` here, add its `mod` line below (sorted), and reach
//! the shared harness as `crate::common` (see `tests/README.md`). The heap-counting plan
//! test is a binary of its own (`tests/plan_streaming.rs`: its global allocator counts
//! every thread's allocations).

#[path = "../common/mod.rs"]
mod common;

// src/stats/
mod stats_correlation;
mod stats_intervals;
mod stats_sampling;
mod stats_sketch;
mod stats_sobol_indices;
mod stats_summary;
mod stats_transform;

// src/sweep/: the plan
mod plan_memory;
mod plan_results;

// src/sweep/: the instance table as Parquet, `ridesweep export`, bounded memory
mod bounded_pairs;
mod columnar;
mod columnar_f32;
mod memory_limits;
mod parquet_identity;
mod parquet_table;
mod publish_crash;
mod streamed_join;

// src/sweep/: configs, running, resuming, sharding, statistics
mod sweep_bad_configs;
mod sweep_cpu_end_to_end;
mod sweep_hostile;
mod sweep_passive_scales;
mod sweep_reproducible;
mod sweep_statistics;
mod sweep_studies;
mod sweep_ten_million;
mod synthetic_backend;

// src/report/
mod report_companion;
mod report_hostile;
mod report_paper_hours;
mod report_regenerate;
mod report_units;
