//! Issue 18's Parquet size experiment: rewrites the Parquet files given (a run's
//! `instances/` parts) with variants of the writer settings and prints each variant's
//! bytes per instance, so that a lossless setting that pays can be told from one that
//! does not. Nothing given is changed; the variants are written to a temporary folder.
//!
//! `cargo run --release --example parquet_recode -- DIR/instances/*.parquet`
//!
//! Variants: the table's own settings (`parquet_table::writer_properties`: zstd 3,
//! BYTE_STREAM_SPLIT floats, 8192-row groups, 1 MiB pages); zstd 9 and 19; 8 MiB pages;
//! 65 536-row groups; dictionaries on the float columns; PLAIN floats (no byte split);
//! and the metric columns cast to f32 (`metric_precision = "f32"`, lossy). The sizes it
//! measured are in `results/bench/growth.md`.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use arrow_array::{Array, ArrayRef, Float32Array, Float64Array, RecordBatch};
use arrow_schema::{DataType, Field, Schema};
use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
use parquet::arrow::ArrowWriter;
use parquet::basic::{Compression, Encoding, ZstdLevel};
use parquet::file::properties::{WriterProperties, WriterPropertiesBuilder};
use parquet::schema::types::ColumnPath;
use ridesweep::sweep::parquet_table::{
    column_kind, writer_properties, writer_properties_builder, ColumnKind,
};
use ridesweep::sweep::table::LEAD_COLUMNS;

type Variant = (&'static str, Box<dyn Fn(&Schema) -> WriterProperties>, bool);

fn base(schema: &Schema) -> WriterProperties {
    writer_properties(schema, &[])
}

/// The table's settings with `edit` applied to their builder.
fn edited(
    schema: &Schema,
    edit: &dyn Fn(WriterPropertiesBuilder) -> WriterPropertiesBuilder,
) -> WriterProperties {
    edit(writer_properties_builder(schema, &[])).build()
}

fn float_cols(schema: &Schema) -> Vec<ColumnPath> {
    schema
        .fields()
        .iter()
        .filter(|f| column_kind(f.name()) == ColumnKind::F64)
        .map(|f| ColumnPath::from(f.name().as_str()))
        .collect()
}

fn to_f32(batch: &RecordBatch) -> RecordBatch {
    let lead = LEAD_COLUMNS.len();
    let fields: Vec<Field> = batch
        .schema()
        .fields()
        .iter()
        .enumerate()
        .map(|(j, f)| {
            if j >= lead {
                Field::new(f.name(), DataType::Float32, true)
            } else {
                f.as_ref().clone()
            }
        })
        .collect();
    let cols: Vec<ArrayRef> = batch
        .columns()
        .iter()
        .enumerate()
        .map(|(j, c)| {
            if j >= lead {
                let a: &Float64Array = c.as_any().downcast_ref().unwrap();
                Arc::new(
                    a.iter()
                        .map(|v| v.map(|x| x as f32))
                        .collect::<Float32Array>(),
                )
            } else {
                c.clone()
            }
        })
        .collect();
    RecordBatch::try_new(Arc::new(Schema::new(fields)), cols).unwrap()
}

fn main() {
    let files: Vec<PathBuf> = std::env::args().skip(1).map(PathBuf::from).collect();
    assert!(!files.is_empty(), "usage: parquet_recode FILE.parquet…");
    let tmp = tempfile::tempdir().unwrap();
    let variants: Vec<Variant> = vec![
        (
            "table settings (zstd 3, BSS, 8192-row groups)",
            Box::new(base),
            false,
        ),
        (
            "zstd 9",
            Box::new(|s| {
                edited(s, &|b| {
                    b.set_compression(Compression::ZSTD(ZstdLevel::try_new(9).unwrap()))
                })
            }),
            false,
        ),
        (
            "zstd 19",
            Box::new(|s| {
                edited(s, &|b| {
                    b.set_compression(Compression::ZSTD(ZstdLevel::try_new(19).unwrap()))
                })
            }),
            false,
        ),
        (
            "8 MiB data pages",
            Box::new(|s| edited(s, &|b| b.set_data_page_size_limit(8 << 20))),
            false,
        ),
        (
            "65536-row groups",
            Box::new(|s| edited(s, &|b| b.set_max_row_group_row_count(Some(65536)))),
            false,
        ),
        (
            "float dictionaries on",
            Box::new(|s| {
                let cols = float_cols(s);
                edited(s, &|mut b| {
                    for c in &cols {
                        b = b.set_column_dictionary_enabled(c.clone(), true);
                    }
                    b
                })
            }),
            false,
        ),
        (
            "PLAIN floats (no byte split)",
            Box::new(|s| {
                let cols = float_cols(s);
                edited(s, &|mut b| {
                    for c in &cols {
                        b = b.set_column_encoding(c.clone(), Encoding::PLAIN);
                    }
                    b
                })
            }),
            false,
        ),
        (
            "metric columns f32 (lossy), table settings",
            Box::new(base),
            true,
        ),
    ];
    let mut rows = 0u64;
    let input: u64 = files
        .iter()
        .map(|f| std::fs::metadata(f).unwrap().len())
        .sum();
    for f in &files {
        let r = ParquetRecordBatchReaderBuilder::try_new(File::open(f).unwrap()).unwrap();
        rows += r.metadata().file_metadata().num_rows() as u64;
    }
    println!(
        "{} files, {rows} instances, {:.0} bytes/instance as given",
        files.len(),
        input as f64 / rows as f64
    );
    println!("| variant | bytes/instance | vs table settings | write s |\n|---|---|---|---|");
    let mut first = None;
    for (name, props, f32) in &variants {
        let t0 = std::time::Instant::now();
        let mut total = 0u64;
        for (k, f) in files.iter().enumerate() {
            let out = tmp.path().join(format!("{k}.parquet"));
            recode(f, &out, props.as_ref(), *f32);
            total += std::fs::metadata(&out).unwrap().len();
            std::fs::remove_file(&out).unwrap();
        }
        let per = total as f64 / rows as f64;
        let base = *first.get_or_insert(per);
        println!(
            "| {name} | {per:.0} | {:+.1} % | {:.1} |",
            100.0 * (per / base - 1.0),
            t0.elapsed().as_secs_f64()
        );
    }
}

fn recode(from: &Path, to: &Path, props: &dyn Fn(&Schema) -> WriterProperties, f32: bool) {
    let r = ParquetRecordBatchReaderBuilder::try_new(File::open(from).unwrap())
        .unwrap()
        .with_batch_size(8192)
        .build()
        .unwrap();
    let mut w: Option<ArrowWriter<File>> = None;
    for b in r {
        let b = b.unwrap();
        let b = if f32 { to_f32(&b) } else { b };
        let w = w.get_or_insert_with(|| {
            let s = b.schema();
            ArrowWriter::try_new(File::create(to).unwrap(), s.clone(), Some(props(&s))).unwrap()
        });
        w.write(&b).unwrap();
    }
    w.unwrap().close().unwrap();
}
