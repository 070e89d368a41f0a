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
//! - every other column (the parameters and the kept metrics): Float64. The table is
//!   written in f64 on purpose: the host finishes every metric in f64 (the assessments, the
//!   SEAT values, the IRI), so f32 would change digits the CSV holds. A run may ask for its
//!   metric columns as Float32 (`[sweep.output] metric_precision = "f32"`, lossy: see the
//!   schema); the readers take either, and write an f32 value to CSV as the f64 it widens
//!   to, so that the export reads back as the very numbers the table holds.
//!
//! # Encoding ([`writer_properties`])
//!
//! Float columns BYTE_STREAM_SPLIT (the 8 bytes of every value in 8 streams: the
//! exponent bytes of a column of similar magnitudes compress well), integers
//! DELTA_BINARY_PACKED (index and point grow by small steps), categories dictionary; every
//! page zstd level 3; no per-column statistics (min/max of 443 float columns per page cost
//! bytes that no reader of this table filters on). Measured on a synthetic run: see
//! results/bench/growth.md.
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

use arrow_array::builder::{
    Float32Builder, Float64Builder, StringDictionaryBuilder, UInt32Builder, UInt64Builder,
};
use arrow_array::types::Int32Type;
use arrow_array::{
    Array, ArrayRef, DictionaryArray, Float32Array, Float64Array, RecordBatch, StringArray,
    UInt32Array, UInt64Array,
};
use arrow_schema::{DataType, Field, Schema, SchemaRef};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use parquet::basic::Compression;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::{WriterProperties, WriterPropertiesBuilder};

use parquet::arrow::ProjectionMask;
use parquet::basic::{Encoding, ZstdLevel};
use parquet::file::properties::EnabledStatistics;
use parquet::schema::types::ColumnPath;

use super::table::{
    header_of, num, parse_row, Metrics, Record, CONTROL_START, LEAD_COLUMNS, PASSIVE_START, STATUS,
};
use crate::error::{Error, Result};
use crate::sim::InstanceOutcome;
use crate::sweep::config::{MetricPrecision, SweepConfig};
use crate::sweep::fsio::write_atomic_with;
use crate::sweep::identity::RunIdentity;
use crate::sweep::planning::columns::Layout;
use crate::sweep::planning::plan::Plan;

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
    schema_of(&Layout::all())
}

/// The Arrow schema of a table keeping the metric columns of `layout`.
pub fn schema_of(layout: &Layout) -> SchemaRef {
    schema_with(layout, MetricPrecision::F64)
}

/// [`schema_of`] with the metric columns stored as `precision` says.
pub fn schema_with(layout: &Layout, precision: MetricPrecision) -> SchemaRef {
    let fields: Vec<Field> = header_of(layout)
        .split(',')
        .enumerate()
        .map(|(j, n)| {
            let t = match precision {
                MetricPrecision::F32 if j >= LEAD_COLUMNS.len() => DataType::Float32,
                _ => data_type(column_kind(n)),
            };
            Field::new(n, t, true)
        })
        .collect();
    Arc::new(Schema::new(fields))
}

/// How every table is written (see the module text): encodings per column kind, zstd,
/// no statistics, row groups of [`ROWS_PER_GROUP`], `metadata` in the footer.
pub fn writer_properties(schema: &Schema, metadata: &[(String, String)]) -> WriterProperties {
    writer_properties_builder(schema, metadata).build()
}

/// [`writer_properties`] before it is built, for measuring variants of the settings
/// (`examples/parquet_recode.rs`).
pub fn writer_properties_builder(
    schema: &Schema,
    metadata: &[(String, String)],
) -> WriterPropertiesBuilder {
    let mut b = WriterProperties::builder()
        .set_compression(Compression::ZSTD(
            ZstdLevel::try_new(3).expect("level 3 is valid"),
        ))
        .set_statistics_enabled(EnabledStatistics::None)
        .set_dictionary_enabled(false)
        .set_max_row_group_row_count(Some(ROWS_PER_GROUP))
        .set_key_value_metadata(Some(
            metadata
                .iter()
                .map(|(k, v)| KeyValue::new(k.clone(), v.clone()))
                .collect(),
        ));
    for f in schema.fields() {
        let col = ColumnPath::from(f.name().as_str());
        b = match column_kind(f.name()) {
            ColumnKind::Category => b.set_column_dictionary_enabled(col, true),
            ColumnKind::F64 => b.set_column_encoding(col, Encoding::BYTE_STREAM_SPLIT),
            ColumnKind::U64 | ColumnKind::U32 => {
                b.set_column_encoding(col, Encoding::DELTA_BINARY_PACKED)
            }
        };
    }
    b
}

/// The file's column index of each metric `ks` (indices into `metric_names()`) in a table
/// laid out as `table`; an error naming the file and the first metric it lacks.
fn metric_file_columns(parquet: &Path, table: &Layout, ks: &[usize]) -> Result<Vec<usize>> {
    ks.iter()
        .map(|&k| {
            let j = table.position(k).ok_or_else(|| {
                pq_err(
                    parquet,
                    format!(
                        "lacks the column `{}`",
                        crate::sim::metric_names_cached()[k]
                    ),
                )
            })?;
            Ok(LEAD_COLUMNS.len() + j)
        })
        .collect()
}

/// The layout of a Parquet table's metric columns, checking that its lead columns and
/// types are this version's.
fn layout_of_schema(file: &Path, found: &Schema) -> Result<Layout> {
    let names: Vec<&str> = found.fields().iter().map(|f| f.name().as_str()).collect();
    let refuse = |why: String| {
        pq_err(
            file,
            format!("its columns differ from this version's instance table: {why}"),
        )
    };
    if names.len() < LEAD_COLUMNS.len() || names[..LEAD_COLUMNS.len()] != LEAD_COLUMNS {
        return Err(refuse("the identity and parameter columns".into()));
    }
    let layout = Layout::of_names(&names[LEAD_COLUMNS.len()..]).map_err(refuse)?;
    let expected = schema_of(&layout);
    for (j, (a, b)) in found.fields().iter().zip(expected.fields()).enumerate() {
        // A metric column may be stored as f32 (`metric_precision`).
        let f32_metric = j >= LEAD_COLUMNS.len() && *a.data_type() == DataType::Float32;
        if a.data_type() != b.data_type() && !f32_metric {
            return Err(refuse(format!(
                "column `{}` is {}, not {}",
                a.name(),
                a.data_type(),
                b.data_type()
            )));
        }
    }
    Ok(layout)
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
    F32(Float32Builder),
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

    /// The builder of a column of schema type `t` (f32 only for a metric column).
    fn of_field(f: &Field) -> Self {
        match f.data_type() {
            DataType::Float32 => Builder::F32(Float32Builder::with_capacity(ROWS_PER_GROUP)),
            _ => Builder::new(column_kind(f.name())),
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
                Builder::F32(b) => b.append_null(),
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
            Builder::F32(b) => b.append_value(field.parse().map_err(|_| "a number")?),
        }
        Ok(())
    }

    fn finish(&mut self) -> ArrayRef {
        match self {
            Builder::U64(b) => Arc::new(b.finish()),
            Builder::U32(b) => Arc::new(b.finish()),
            Builder::Category(b) => Arc::new(b.finish()),
            Builder::F64(b) => Arc::new(b.finish()),
            Builder::F32(b) => Arc::new(b.finish()),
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
    csv_to_parquet_expecting(csv, parquet, metadata, None)
}

/// [`csv_to_parquet`] refusing, before `parquet` appears, a table of other than
/// `expected` rows (a file cut short, rows added: its manifest's count).
pub fn csv_to_parquet_expecting(
    csv: &Path,
    parquet: &Path,
    metadata: &[(String, String)],
    expected: Option<u64>,
) -> Result<u64> {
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
    let layout = super::table::layout_of_header(&head).map_err(|m| bad(1, m))?;
    let schema = schema_of(&layout);
    let names: Vec<String> = schema.fields().iter().map(|f| f.name().clone()).collect();
    let props = writer_properties(&schema, metadata);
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
        rows_as_expected(csv, rows, expected)?;
        let inner = w.into_inner().map_err(|e| pq_err(tmp, e))?;
        inner
            .into_inner()
            .map_err(|e| Error::io(tmp, e.into_error()))?
            .sync_all()
            .map_err(|e| Error::io(tmp, e))
    })?;
    Ok(rows)
}

/// Refuses a table `file` of `rows` rows where its manifest counts `expected`.
fn rows_as_expected(file: &Path, rows: u64, expected: Option<u64>) -> Result<()> {
    match expected.filter(|&n| n != rows) {
        None => Ok(()),
        Some(n) => Err(Error::Input {
            file: file.to_path_buf(),
            line: None,
            message: format!(
                "holds {rows} instances, its manifest {n}: the table is incomplete or holds \
                 rows twice; nothing was written"
            ),
        }),
    }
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
    F32(&'a Float32Array),
}

impl<'a> Column<'a> {
    /// The typed view of one column of a batch read with this file's schema (the kinds
    /// were checked against [`column_kind`] when the file was opened).
    fn of(c: &'a ArrayRef) -> Self {
        match c.data_type() {
            DataType::UInt64 => Column::U64(c.as_any().downcast_ref().expect("checked")),
            DataType::UInt32 => Column::U32(c.as_any().downcast_ref().expect("checked")),
            DataType::Float64 => Column::F64(c.as_any().downcast_ref().expect("checked")),
            DataType::Float32 => Column::F32(c.as_any().downcast_ref().expect("checked")),
            _ => {
                let d: &DictionaryArray<Int32Type> = c.as_any().downcast_ref().expect("checked");
                let v = d.values().as_any().downcast_ref().expect("checked");
                Column::Category(d, v)
            }
        }
    }
}

impl Column<'_> {
    /// Row i of a float column (an f32 widened), None where null or not a float column.
    fn float(&self, i: usize) -> Option<f64> {
        match self {
            Column::F64(a) if !a.is_null(i) => Some(a.value(i)),
            Column::F32(a) if !a.is_null(i) => Some(f64::from(a.value(i))),
            _ => None,
        }
    }

    fn write(&self, i: usize, out: &mut String) {
        use std::fmt::Write as _;
        let null = match self {
            Column::U64(a) => a.is_null(i),
            Column::U32(a) => a.is_null(i),
            Column::Category(a, _) => a.is_null(i),
            Column::F64(a) => a.is_null(i),
            Column::F32(a) => a.is_null(i),
        };
        if null {
            return;
        }
        match self {
            Column::U64(a) => write!(out, "{}", a.value(i)).expect("write to String"),
            Column::U32(a) => write!(out, "{}", a.value(i)).expect("write to String"),
            Column::Category(a, v) => out.push_str(v.value(a.keys().value(i) as usize)),
            Column::F64(a) => out.push_str(&num(a.value(i))),
            // The f64 the stored f32 widens to: read back, the same number.
            Column::F32(a) => out.push_str(&num(f64::from(a.value(i)))),
        }
    }
}

/// Calls `each(line)` with every row of the Parquet table `parquet` as the CSV line
/// `instances.csv` holds for it (no newline), in file order, one row group in memory at a
/// time. Refused, naming the file, when its columns are not this version's.
pub fn for_each_line(parquet: &Path, each: impl FnMut(&str) -> Result<()>) -> Result<u64> {
    for_each_line_by(parquet, ROWS_PER_GROUP, each)
}

/// [`for_each_line`] decoding `batch_rows` rows at a time (a reader among many, as in a
/// k-way merge of shards, decodes fewer than a row group to keep its memory small).
pub fn for_each_line_by(
    parquet: &Path,
    batch_rows: usize,
    mut each: impl FnMut(&str) -> Result<()>,
) -> Result<u64> {
    let f = File::open(parquet).map_err(|e| Error::io(parquet, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| pq_err(parquet, e))?;
    layout_of_schema(parquet, &builder.schema().clone())?;
    let reader = builder
        .with_batch_size(batch_rows.max(1))
        .build()
        .map_err(|e| pq_err(parquet, e))?;
    let mut rows = 0u64;
    let mut line = String::with_capacity(8192);
    for batch in reader {
        let batch = batch.map_err(|e| pq_err(parquet, e))?;
        let cols: Vec<Column> = batch.columns().iter().map(|c| Column::of(c)).collect();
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
        writeln!(w, "{}", header_of(&parquet_layout(parquet)?)).map_err(io)?;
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

/// The layout of the Parquet table `parquet`'s metric columns.
pub fn parquet_layout(parquet: &Path) -> Result<Layout> {
    let f = File::open(parquet).map_err(|e| Error::io(parquet, e))?;
    let b = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| pq_err(parquet, e))?;
    layout_of_schema(parquet, &b.schema().clone())
}

/// The precision of the Parquet table `parquet`'s metric columns (None: it keeps none);
/// refused, naming the file, when they are of both.
pub fn metric_precision_of(parquet: &Path) -> Result<Option<MetricPrecision>> {
    let f = File::open(parquet).map_err(|e| Error::io(parquet, e))?;
    let b = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| pq_err(parquet, e))?;
    let metrics = &b.schema().fields()[LEAD_COLUMNS.len().min(b.schema().fields().len())..];
    let f32s = metrics
        .iter()
        .filter(|f| *f.data_type() == DataType::Float32)
        .count();
    Ok(match (f32s, metrics.len()) {
        (_, 0) => None,
        (0, _) => Some(MetricPrecision::F64),
        (n, m) if n == m => Some(MetricPrecision::F32),
        (n, m) => {
            return Err(pq_err(
                parquet,
                format!("{n} of its {m} metric columns are f32, the others f64"),
            ))
        }
    })
}

/// Rows of the Parquet table `parquet` (from its footer, reading no data page).
pub fn parquet_rows(parquet: &Path) -> Result<u64> {
    let f = File::open(parquet).map_err(|e| Error::io(parquet, e))?;
    let b = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| pq_err(parquet, e))?;
    Ok(b.metadata().file_metadata().num_rows().max(0) as u64)
}

/// The records of the Parquet table `parquet`, as [`super::table::read_table`] reads them
/// from the CSV.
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

fn f64_col(b: &RecordBatch, j: usize) -> &Float64Array {
    b.column(j).as_any().downcast_ref().expect("checked schema")
}
fn u64_col(b: &RecordBatch, j: usize) -> &UInt64Array {
    b.column(j).as_any().downcast_ref().expect("checked schema")
}

/// Calls `each` with every row of the Parquet table `parquet` as a record holding the
/// metric columns of `keep` (a subset of the table's): only those columns and the lead
/// ones are read and decoded (Parquet's column projection). In file order.
pub fn for_each_record(
    parquet: &Path,
    keep: &Arc<Layout>,
    each: &mut dyn FnMut(Record) -> Result<()>,
) -> Result<u64> {
    let f = File::open(parquet).map_err(|e| Error::io(parquet, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| pq_err(parquet, e))?;
    let table = layout_of_schema(parquet, &builder.schema().clone())?;
    let mut cols: Vec<usize> = (0..LEAD_COLUMNS.len()).collect();
    cols.extend(metric_file_columns(parquet, &table, keep.kept())?);
    let mask = ProjectionMask::roots(builder.parquet_schema(), cols);
    let reader = builder
        .with_projection(mask)
        .with_batch_size(ROWS_PER_GROUP)
        .build()
        .map_err(|e| pq_err(parquet, e))?;
    let mut rows = 0u64;
    let mut lead = String::new();
    for batch in reader {
        let batch = batch.map_err(|e| pq_err(parquet, e))?;
        let text_cols: Vec<Column> = (0..LEAD_COLUMNS.len())
            .map(|j| Column::of(batch.column(j)))
            .collect();
        let field = |j: usize, i: usize| {
            let mut t = String::new();
            text_cols[j].write(i, &mut t);
            t
        };
        let (index, point, road_index) =
            (u64_col(&batch, 0), u64_col(&batch, 1), u64_col(&batch, 4));
        let pstart = super::table::PARAM_START;
        let (c, speed) = (f64_col(&batch, pstart), f64_col(&batch, pstart + 2));
        let control: Vec<&Float64Array> =
            (0..8).map(|j| f64_col(&batch, CONTROL_START + j)).collect();
        let passive: Vec<&Float64Array> =
            (0..4).map(|j| f64_col(&batch, PASSIVE_START + j)).collect();
        // status, steps, diverged_step, diverged_time_s, diverged_message follow the factors.
        let status = STATUS;
        let metric_cols: Vec<Column> = (0..keep.kept().len())
            .map(|j| Column::of(batch.column(LEAD_COLUMNS.len() + j)))
            .collect();
        let bad =
            |i: usize, what: &str| pq_err(parquet, format!("row {}: {what}", rows + i as u64 + 1));
        for i in 0..batch.num_rows() {
            let state = field(status, i);
            let (metrics, divergence) = match state.as_str() {
                "ok" => {
                    let vals = metric_cols
                        .iter()
                        .map(|a| {
                            a.float(i)
                                .ok_or_else(|| bad(i, "a metric of an ok row is empty"))
                        })
                        .collect::<Result<Vec<f64>>>()?;
                    (Some(Metrics::new(vals, keep.clone())), None)
                }
                "diverged" => {
                    let step = u64_col(&batch, status + 2);
                    let t = f64_col(&batch, status + 3);
                    (
                        None,
                        Some((step.value(i), t.value(i), field(status + 4, i))),
                    )
                }
                other => {
                    return Err(bad(
                        i,
                        &format!("status `{other}` is neither ok nor diverged"),
                    ))
                }
            };
            let nums = [
                index.is_null(i),
                point.is_null(i),
                road_index.is_null(i),
                c.is_null(i),
                speed.is_null(i),
            ];
            if nums.iter().any(|&n| n) || control.iter().chain(&passive).any(|a| a.is_null(i)) {
                return Err(bad(i, "an identity or parameter field is empty"));
            }
            lead.clear();
            if metrics.is_none() {
                for j in 0..LEAD_COLUMNS.len() {
                    if j > 0 {
                        lead.push(',');
                    }
                    text_cols[j].write(i, &mut lead);
                }
            }
            each(Record {
                index: index.value(i),
                point: point.value(i) as usize,
                scenario: field(2, i),
                road_index: road_index.value(i),
                c: c.value(i),
                class: field(pstart + 1, i),
                speed: speed.value(i),
                control: std::array::from_fn(|j| control[j].value(i)),
                passive: std::array::from_fn(|j| passive[j].value(i)),
                metrics,
                divergence,
                line: lead.clone(),
            })?;
        }
        rows += batch.num_rows() as u64;
    }
    Ok(rows)
}

/// One row's index and, for an ok instance, the values of some metric columns (None:
/// diverged): what a pass over a few columns needs, without the row's other fields.
pub type ValueRow = (u64, Option<Vec<f64>>);

/// Calls `each` with every row of `parquet` as its index and the values of the metric
/// columns `ks` (indices in `metric_names()` order, which the table must keep), in file
/// order, decoding only those columns, the index and the status, `batch_rows` rows at a
/// time: a pass over 10⁸ rows of a few columns reads a few of the table's 465 columns.
pub fn for_each_value_row(
    parquet: &Path,
    ks: &[usize],
    batch_rows: usize,
    each: &mut dyn FnMut(ValueRow) -> Result<()>,
) -> Result<u64> {
    let f = File::open(parquet).map_err(|e| Error::io(parquet, e))?;
    let builder = ParquetRecordBatchReaderBuilder::try_new(f).map_err(|e| pq_err(parquet, e))?;
    let table = layout_of_schema(parquet, &builder.schema().clone())?;
    let mut cols = vec![0, STATUS];
    cols.extend(metric_file_columns(parquet, &table, ks)?);
    // The projection keeps the file's column order: where each asked column landed.
    let mut order: Vec<usize> = cols.clone();
    order.sort_unstable();
    order.dedup();
    let at = |c: usize| order.iter().position(|&o| o == c).expect("projected");
    let mask = ProjectionMask::roots(builder.parquet_schema(), order.iter().copied());
    let reader = builder
        .with_projection(mask)
        .with_batch_size(batch_rows.max(1))
        .build()
        .map_err(|e| pq_err(parquet, e))?;
    let mut rows = 0u64;
    for batch in reader {
        let batch = batch.map_err(|e| pq_err(parquet, e))?;
        let index = u64_col(&batch, at(0));
        let status = Column::of(batch.column(at(STATUS)));
        let metrics: Vec<Column> = cols[2..]
            .iter()
            .map(|&c| Column::of(batch.column(at(c))))
            .collect();
        let mut state = String::new();
        for i in 0..batch.num_rows() {
            let bad = |what: &str| pq_err(parquet, format!("row {}: {what}", rows + i as u64 + 1));
            if index.is_null(i) {
                return Err(bad("its index is empty"));
            }
            state.clear();
            status.write(i, &mut state);
            let values = match state.as_str() {
                "ok" => Some(
                    metrics
                        .iter()
                        .map(|c| {
                            c.float(i)
                                .ok_or_else(|| bad("a metric of an ok row is empty"))
                        })
                        .collect::<Result<Vec<f64>>>()?,
                ),
                "diverged" => None,
                other => return Err(bad(&format!("status `{other}` is neither ok nor diverged"))),
            };
            each((index.value(i), values))?;
        }
        rows += batch.num_rows() as u64;
    }
    Ok(rows)
}

/// A Parquet part file being written (`runner`): rows go in as the backend returns them,
/// straight from the outcomes into Arrow columns (no text), one row group at a time.
pub struct PartWriter {
    w: ArrowWriter<BufWriter<File>>,
    schema: SchemaRef,
    layout: Arc<Layout>,
    path: std::path::PathBuf,
}

impl PartWriter {
    /// Starts the part `path` (a temporary file: the caller renames it into place).
    pub fn create(
        path: &Path,
        layout: &Arc<Layout>,
        metadata: &[(String, String)],
        precision: MetricPrecision,
    ) -> Result<Self> {
        let schema = schema_with(layout, precision);
        let props = writer_properties(&schema, metadata);
        let out = File::create(path).map_err(|e| Error::io(path, e))?;
        let w = ArrowWriter::try_new(BufWriter::new(out), schema.clone(), Some(props))
            .map_err(|e| pq_err(path, e))?;
        Ok(PartWriter {
            w,
            schema,
            layout: layout.clone(),
            path: path.to_path_buf(),
        })
    }

    /// Appends the rows of instances `idx` with outcomes `out` (as `table::row_of` writes
    /// them to CSV: the same fields, typed).
    pub fn write(
        &mut self,
        plan: &Plan,
        sw: &SweepConfig,
        idx: &[u64],
        out: &[InstanceOutcome],
    ) -> Result<()> {
        let n = idx.len();
        let mut b: Vec<Builder> = self
            .schema
            .fields()
            .iter()
            .map(|f| Builder::of_field(f))
            .collect();
        for (&i, o) in idx.iter().zip(out) {
            let (p, s) = plan.split(i);
            let pt = plan.point(p)?;
            let sc = &plan.scenarios[s];
            let ctl = plan.control_of(sw, &pt.values, s);
            let u = |b: &mut Builder, v: Option<u64>| match (b, v) {
                (Builder::U64(b), Some(v)) => b.append_value(v),
                (Builder::U64(b), None) => b.append_null(),
                _ => unreachable!("column kinds are fixed"),
            };
            let f = |b: &mut Builder, v: Option<f64>| match (b, v) {
                (Builder::F64(b), Some(v)) => b.append_value(v),
                (Builder::F64(b), None) => b.append_null(),
                // A metric column kept as f32: rounded to nearest.
                (Builder::F32(b), Some(v)) => b.append_value(v as f32),
                (Builder::F32(b), None) => b.append_null(),
                _ => unreachable!("column kinds are fixed"),
            };
            let cat = |b: &mut Builder, v: Option<&str>| match (b, v) {
                (Builder::Category(b), Some(v)) => b
                    .append(v)
                    .map(|_| ())
                    .map_err(|e| Error::Other(format!("Parquet category: {e}"))),
                (Builder::Category(b), None) => {
                    b.append_null();
                    Ok(())
                }
                _ => unreachable!("column kinds are fixed"),
            };
            u(&mut b[0], Some(i));
            u(&mut b[1], Some(p as u64));
            cat(&mut b[2], Some(&sc.name))?;
            cat(
                &mut b[3],
                Some(if ctl.active {
                    "sliding_mode"
                } else {
                    "passive"
                }),
            )?;
            u(&mut b[4], Some(pt.road_index));
            match &mut b[5] {
                Builder::U32(x) => x.append_value(pt.road_seed),
                _ => unreachable!("column kinds are fixed"),
            }
            f(&mut b[6], Some(pt.values.c));
            cat(&mut b[7], Some(&pt.values.class.to_string()))?;
            f(&mut b[8], Some(pt.values.speed));
            let controls = ctl.gamma.iter().chain(&ctl.alpha);
            let controls = controls.chain([&ctl.tau, &ctl.force_limit]);
            for (j, x) in controls.enumerate() {
                f(&mut b[CONTROL_START + j], Some(*x));
            }
            // The passive factors, as the CSV row writes them (`table::row`).
            for (j, x) in pt.values.passive.values().iter().enumerate() {
                f(&mut b[PASSIVE_START + j], Some(*x));
            }
            // status, steps, diverged_step, diverged_time_s, diverged_message
            let st = STATUS;
            u(&mut b[st + 1], Some(o.steps_taken));
            let lead = LEAD_COLUMNS.len();
            match &o.metrics {
                Ok(m) => {
                    cat(&mut b[st], Some("ok"))?;
                    u(&mut b[st + 2], None);
                    f(&mut b[st + 3], None);
                    cat(&mut b[st + 4], None)?;
                    for (j, &k) in self.layout.kept().iter().enumerate() {
                        f(&mut b[lead + j], Some(m[k]));
                    }
                }
                Err(d) => {
                    cat(&mut b[st], Some("diverged"))?;
                    u(&mut b[st + 2], Some(d.step));
                    f(&mut b[st + 3], Some(d.time_s));
                    cat(&mut b[st + 4], Some(&super::table::text(&d.message)))?;
                    for j in 0..self.layout.kept().len() {
                        f(&mut b[lead + j], None);
                    }
                }
            }
        }
        let _ = n;
        let cols: Vec<ArrayRef> = b.iter_mut().map(Builder::finish).collect();
        let batch =
            RecordBatch::try_new(self.schema.clone(), cols).map_err(|e| pq_err(&self.path, e))?;
        self.w.write(&batch).map_err(|e| pq_err(&self.path, e))
    }

    /// Writes the footer and syncs the file.
    pub fn finish(self) -> Result<()> {
        let path = self.path.clone();
        let inner = self.w.into_inner().map_err(|e| pq_err(&path, e))?;
        inner
            .into_inner()
            .map_err(|e| Error::io(&path, e.into_error()))?
            .sync_all()
            .map_err(|e| Error::io(&path, e))
    }
}
