//! The instance table, written and read back whatever its format (CSV or Parquet). Imports
//! the planning stage, never the results or the run.
//!
//! - [`table`]: `instances.csv`: its columns, how a row is written and read back.
//! - [`parquet_table`]: the table as Apache Parquet (typed columns, the run's identity in
//!   its metadata).
//! - [`table_source`]: a table read column group by column group, whatever its format.
//! - [`index_order`]: several shards' rows as one stream in index order (a k-way merge for
//!   merge's CSV join, the CSV export and the paired pass).
//! - [`table_check`]: whether a finished table is its run's.

pub mod index_order;
pub mod parquet_table;
pub mod table;
pub mod table_check;
pub mod table_source;
