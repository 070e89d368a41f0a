//! The instance table as Apache Parquet (`instances.parquet`): the columns of
//! `instances.csv` ([`super::table::header`]) with their names, typed, and the run's
//! identity in the file's key–value metadata. pandas, polars, DuckDB and Arrow read it
//! directly; a column is read without the others.
//!
//! # Columns
//!
//! - integers (`index`, `point`, `road_index`, `steps`, `diverged_step`): UInt64;
//!   `road_seed`: UInt32;
//! - categories (`scenario`, `controller`, `class`, `status`, `diverged_message`):
//!   dictionary-encoded strings (Int32 keys), a few distinct values stored once;
//! - every other column (the parameters and the 443 metrics): Float64. The table is
//!   written in f64 on purpose: the host finishes every metric in f64 (the assessments, the
//!   SEAT values, the IRI), so f32 would change digits the CSV holds, and Parquet's
//!   dictionary and Snappy encoding already take most of the CSV's text overhead away.
//!
//! An empty CSV field (a diverged instance's metrics, an ok instance's divergence columns)
//! is a null, and a null is written back as an empty field, so that
//! CSV → Parquet → CSV gives the same bytes ([`csv_to_parquet`], [`parquet_to_csv`]).
//! Both stream in row groups of [`ROWS_PER_GROUP`] rows: memory is bounded by a row group,
//! not by the table.

use std::fs::File;
use std::io::{BufRead, BufReader, BufWriter, Write};
use std::path::Path;
use std::sync::Arc;

use arrow_array::builder::{Float64Builder, StringDictionaryBuilder, UInt32Builder, UInt64Builder};
use arrow_array::types::Int32Type;
use arrow_array::{
    Array, ArrayRef, DictionaryArray, Float64Array, RecordBatch, StringArray, UInt32Array,
    UInt64Array,
};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;

use super::fsio::write_atomic_with;
use super::identity::RunIdentity;
use super::table::{header, num, parse_row, Record};
use crate::error::{Error, Result};

/// The table's file name in a run folder.
pub const PARQUET_FILE: &str = "instances.parquet";
/// Rows per row group (count): 8192 rows × 465 columns × 8 bytes ≈ 30 MB in memory at a time,
/// large enough for Parquet's encodings to pay.
pub const ROWS_PER_GROUP: usize = 8192;
/// Metadata key prefix of the run's identity.
pub const META_PREFIX: &str = "ridesweep.";

/// How one column is stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColumnKind {
    /// Unsigned 64-bit integer.
    U64,
    /// Unsigned 32-bit integer (the road seed).
    U32,
    /// A category: dictionary-encoded string.
    Category,
    /// IEEE double.
    F64,
}

/// The storage of column `name`.
pub fn column_kind(name: &str) -> ColumnKind {
    match name {
        "index" | "point" | "road_index" | "steps" | "diverged_step" => ColumnKind::U64,
        "road_seed" => ColumnKind::U32,
        "scenario" | "controller" | "class" | "status" | "diverged_message" => ColumnKind::Category,
        _ => ColumnKind::F64,
    }
}

fn data_type(kind: ColumnKind) -> DataType {
    match kind {
        ColumnKind::U64 => DataType::UInt64,
        ColumnKind::U32 => DataType::UInt32,
        ColumnKind::Category => {
            DataType::Dictionary(Box::new(DataType::Int32), Box::new(DataType::Utf8))
        }
        ColumnKind::F64 => DataType::Float64,
    }
}

/// The Arrow schema of this version's table (every column nullable: an empty CSV field).
pub fn schema() -> SchemaRef {
    let fields: Vec<Field> = header()
        .split(',')
        .map(|n| Field::new(n, data_type(column_kind(n)), true))
        .collect();
    Arc::new(Schema::new(fields))
}

/// The run's identity as metadata pairs: the whole `run.json` under `ridesweep.run`, and
/// its config hash, shard, instance count and backend under their own keys for a reader
/// who only wants those.
pub fn identity_metadata(id: &RunIdentity) -> Vec<(String, String)> {
    let mut m = vec![
        (
            "program".to_string(),
            format!("ridesweep {}", env!("CARGO_PKG_VERSION")),
        ),
        ("layout".to_string(), id.layout.to_string()),
        ("config_hash".to_string(), id.config_hash.clone()),
        ("shard".to_string(), id.shard.to_string()),
        (
            "total_instances".to_string(),
            id.total_instances.to_string(),
        ),
    ];
    if let Some(b) = &id.backend {
        m.push(("backend".to_string(), format!("{} on {}", b.kind, b.device)));
    }
    m.push((
        "run".to_string(),
        serde_json::to_string(id).expect("an identity serialises"),
    ));
    m.into_iter()
        .map(|(k, v)| (format!("{META_PREFIX}{k}"), v))
        .collect()
}

enum Builder {
    U64(UInt64Builder),
    U32(UInt32Builder),
    Category(StringDictionaryBuilder<Int32Type>),
    F64(Float64Builder),
}

impl Builder {
    fn new(kind: ColumnKind) -> Self {
        match kind {
            ColumnKind::U64 => Builder::U64(UInt64Builder::with_capacity(ROWS_PER_GROUP)),
            ColumnKind::U32 => Builder::U32(UInt32Builder::with_capacity(ROWS_PER_GROUP)),
            ColumnKind::Category => Builder::Category(StringDictionaryBuilder::new()),
            ColumnKind::F64 => Builder::F64(Float64Builder::with_capacity(ROWS_PER_GROUP)),
        }
    }

    /// Appends one CSV field; `Err(what)` says what it is not.
    fn push(&mut self, field: &str) -> std::result::Result<(), &'static str> {
        if field.is_empty() {
            match self {
                Builder::U64(b) => b.append_null(),
                Builder::U32(b) => b.append_null(),
                Builder::Category(b) => b.append_null(),
                Builder::F64(b) => b.append_null(),
            }
            return Ok(());
        }
        match self {
            Builder::U64(b) => b.append_value(field.parse().map_err(|_| "an integer")?),
            Builder::U32(b) => b.append_value(field.parse().map_err(|_| "a 32-bit integer")?),
            Builder::Category(b) => {
                b.append(field)
                    .map_err(|_| "a category (too many distinct values)")?;
            }
            Builder::F64(b) => b.append_value(field.parse().map_err(|_| "a number")?),
        }
        Ok(())
    }

    fn finish(&mut self) -> ArrayRef {
        match self {
            Builder::U64(b) => Arc::new(b.finish()),
            Builder::U32(b) => Arc::new(b.finish()),
            Builder::Category(b) => Arc::new(b.finish()),
            Builder::F64(b) => Arc::new(b.finish()),
        }
    }
}

fn pq_err(file: &Path, e: impl std::fmt::Display) -> Error {
    Error::Input {
        file: file.to_path_buf(),
        line: None,
        message: format!("Parquet: {e}"),
    }
}

/// Converts the CSV table `csv` (with its header) into `parquet` (written atomically),
/// with `metadata` pairs in the file's key–value metadata. Returns the rows written.
pub fn csv_to_parquet(csv: &Path, parquet: &Path, metadata: &[(String, String)]) -> Result<u64> {
    let f = File::open(csv).map_err(|e| Error::io(csv, e))?;
    let mut lines = BufReader::new(f).lines();
    let bad = |line: usize, message: String| Error::Input {
        file: csv.to_path_buf(),
        line: Some(line),
        message,
    };
    let head = lines
        .next()
        .transpose()
        .map_err(|e| Error::io(csv, e))?
        .unwrap_or_default();
    if head != header() {
        return Err(bad(
            1,
            "header differs from this version's columns (a table from another version?)".into(),
        ));
    }
    let schema = schema();
    let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    let props = WriterProperties::builder()
        .set_compression(Compression::SNAPPY)
        .set_max_row_group_row_count(Some(ROWS_PER_GROUP))
        .set_key_value_metadata(Some(
            metadata
                .iter()
                .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
                .collect(),
        ))
        .build();
    let mut rows = 0u64;
    write_atomic_with(parquet, |tmp| {
        let out = File::create(tmp).map_err(|e| Error::io(tmp, e))?;
        let mut w = ArrowWriter::try_new(BufWriter::new(out), schema.clone(), Some(props))
            .map_err(|e| pq_err(tmp, e))?;
        let mut builders: Vec<Builder> =
            names.iter().map(|n| Builder::new(column_kind(n))).collect();
        let mut in_group = 0usize;
        let flush = |builders: &mut Vec<Builder>,
                     w: &mut ArrowWriter<BufWriter<File>>|
         -> Result<()> {
            let cols: Vec<ArrayRef> = builders.iter_mut().map(Builder::finish).collect();
            let batch = RecordBatch::try_new(schema.clone(), cols).map_err(|e| pq_err(tmp, e))?;
            w.write(&batch).map_err(|e| pq_err(tmp, e))
        };
        for (k, line) in lines.enumerate() {
            let ln = k + 2;
            let line = line.map_err(|e| Error::io(csv, e))?;
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != names.len() {
                return Err(bad(
                    ln,
                    format!(
                        "{} fields, expected {} (truncated or from another version?)",
                        fields.len(),
                        names.len()
                    ),
                ));
            }
            for ((b, field), name) in builders.iter_mut().zip(&fields).zip(&names) {
                b.push(field)
                    .map_err(|what| bad(ln, format!("column `{name}`: `{field}` is not {what}")))?;
            }
            rows += 1;
            in_group += 1;
            if in_group == ROWS_PER_GROUP {
                flush(&mut builders, &mut w)?;
                in_group = 0;
            }
        }
        if in_group > 0 || rows == 0 {
            flush(&mut builders, &mut w)?;
        }
        let inner = w.into_inner().map_err(|e| pq_err(tmp, e))?;
        inner
            .into_inner()
            .map_err(|e| Error::io(tmp, e.into_error()))?
            .sync_all()
            .map_err(|e| Error::io(tmp, e))
    })?;
    Ok(rows)
}

/// The key–value metadata of a Parquet table (all pairs, the `ridesweep.` ones included).
pub fn read_metadata(parquet: &Path) -> Result<Vec<(String, String)>> {
    let f = File::open(parquet).map_err(|e| Error::io(parquet, e))?;
    let b = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| pq_err(parquet, e))?;
    Ok(b.metadata()
        .file_metadata()
        .key_value_metadata()
        .map(|kv| {
            kv.iter()
                .map(|p| (p.key.clone(), p.value.clone().unwrap_or_default()))
                .collect()
        })
        .unwrap_or_default())
}

/// One column of a batch as CSV fields.
enum Column<'a> {
    U64(&'a UInt64Array),
    U32(&'a UInt32Array),
    Category(&'a DictionaryArray<Int32Type>, &'a StringArray),
    F64(&'a Float64Array),
}

impl Column<'_> {
    fn write(&self, i: usize, out: &mut String) {
        use std::fmt::Write as _;
        let null = match self {
            Column::U64(a) => a.is_null(i),
            Column::U32(a) => a.is_null(i),
            Column::Category(a, _) => a.is_null(i),
            Column::F64(a) => a.is_null(i),
        };
        if null {
            return;
        }
        match self {
            Column::U64(a) => write!(out, "{}", a.value(i)).expect("write to String"),
            Column::U32(a) => write!(out, "{}", a.value(i)).expect("write to String"),
            Column::Category(a, v) => out.push_str(v.value(a.keys().value(i) as usize)),
            Column::F64(a) => out.push_str(&num(a.value(i))),
        }
    }
}

/// Calls `each(line)` with every row of the Parquet table `parquet` as the CSV line
/// `instances.csv` holds for it (no newline), in file order, one row group in memory at a
/// time. Refused, naming the file, when its columns are not this version's.
pub fn for_each_line(parquet: &Path, mut each: impl FnMut(&str) -> Result<()>) -> Result<u64> {
    let f = File::open(parquet).map_err(|e| Error::io(parquet, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| pq_err(parquet, e))?;
    let expected = schema();
    let found = builder.schema().clone();
    let same = found.fields().len() == expected.fields().len()
        && found
            .fields()
            .iter()
            .zip(expected.fields())
            .all(|(a, b)| a.name() == b.name() && a.data_type() == b.data_type());
    if !same {
        return Err(pq_err(
            parquet,
            "its columns (names or types) differ from this version's instance table",
        ));
    }
    let reader = builder
        .with_batch_size(ROWS_PER_GROUP)
        .build()
        .map_err(|e| pq_err(parquet, e))?;
    let mut rows = 0u64;
    let mut line = String::with_capacity(8192);
    for batch in reader {
        let batch = batch.map_err(|e| pq_err(parquet, e))?;
        let cols: Vec<Column> = batch
            .columns()
            .iter()
            .map(|c| match c.data_type() {
                DataType::UInt64 => Column::U64(c.as_any().downcast_ref().expect("checked")),
                DataType::UInt32 => Column::U32(c.as_any().downcast_ref().expect("checked")),
                DataType::Float64 => Column::F64(c.as_any().downcast_ref().expect("checked")),
                _ => {
                    let d: &DictionaryArray<Int32Type> =
                        c.as_any().downcast_ref().expect("checked");
                    let v = d.values().as_any().downcast_ref().expect("checked");
                    Column::Category(d, v)
                }
            })
            .collect();
        for i in 0..batch.num_rows() {
            line.clear();
            for (j, c) in cols.iter().enumerate() {
                if j > 0 {
                    line.push(',');
                }
                c.write(i, &mut line);
            }
            each(&line)?;
            rows += 1;
        }
    }
    Ok(rows)
}

/// Converts the Parquet table `parquet` back into CSV (`instances.csv`'s exact format,
/// written atomically). Returns the rows written.
pub fn parquet_to_csv(parquet: &Path, csv: &Path) -> Result<u64> {
    let mut rows = 0;
    write_atomic_with(csv, |tmp| {
        let out = File::create(tmp).map_err(|e| Error::io(tmp, e))?;
        let mut w = BufWriter::new(out);
        let io = |e| Error::io(tmp, e);
        writeln!(w, "{}", header()).map_err(io)?;
        rows = for_each_line(parquet, |line| {
            w.write_all(line.as_bytes())
                .and_then(|()| w.write_all(b"\n"))
                .map_err(io)
        })?;
        w.into_inner()
            .map_err(|e| io(e.into_error()))?
            .sync_all()
            .map_err(io)
    })?;
    Ok(rows)
}

/// The records of the Parquet table `parquet`, as [`super::table::read_table`] reads them
/// from the CSV (each with its CSV line, so that a merge writes the same bytes).
pub fn read_records(parquet: &Path) -> Result<Vec<Record>> {
    let mut out = Vec::new();
    let mut ln = 1;
    for_each_line(parquet, |line| {
        ln += 1;
        out.push(parse_row(parquet, ln, line)?);
        Ok(())
    })?;
    Ok(out)
}

/// The instance table of run folder `dir`: `instances.csv` where it exists, else
/// `instances.parquet` (a run exported to Parquet and its CSV removed); the path read is
/// returned for messages. Neither: an error naming the CSV.
pub fn read_run_table(dir: &Path) -> Result<(std::path::PathBuf, Vec<Record>)> {
    let csv = dir.join("instances.csv");
    let pq = dir.join(PARQUET_FILE);
    if !csv.exists() && pq.exists() {
        return Ok((pq.clone(), read_records(&pq)?));
    }
    Ok((csv.clone(), super::table::read_table(&csv)?))
}
