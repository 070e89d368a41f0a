//! Evaluating a CSV of measured or simulated accelerations, streaming: one record at a time
//! through one [`Evaluator`] per column, so memory does not grow with the file.
//!
//! Format: a header row; a column `t` (s, uniformly sampled, increasing) and one or more
//! acceleration columns (m/s²), every other column being a channel. Cells are trimmed. Every
//! malformed input is an [`Error::Input`] with its 1-based line, never a panic.

use super::evaluator::{
    ChannelMetrics, Evaluator, EvaluatorConfig, EvaluatorDesign, MIN_SAMPLE_RATE_HZ,
};
use super::weighting::Weighting;
use crate::{Error, Result};
use std::io::Read;
use std::path::{Path, PathBuf};

/// Allowed deviation of each time step from the first one, as a fraction of the step.
/// Default 1 %: generous for times printed with a few significant digits, tight enough to
/// reject a dropped sample (100 %) or a rate change.
pub const SAMPLING_TOLERANCE: f64 = 0.01;

/// One channel's result.
#[derive(Clone, Debug, PartialEq)]
pub struct CsvChannel {
    /// Column header.
    pub name: String,
    /// Its metrics over the part of the record at or after the start time.
    pub metrics: ChannelMetrics,
}

/// The result of [`evaluate_csv`].
#[derive(Clone, Debug)]
pub struct CsvEvaluation {
    /// Sampling rate from the first time step, Hz.
    pub sample_rate_hz: f64,
    /// Time of the first row, s.
    pub t0_s: f64,
    /// Number of data rows.
    pub rows: u64,
    /// Weighting used for a_w, VDV, MTVV.
    pub weighting: Weighting,
    /// The design (rates, decimation) the channels were evaluated with.
    pub design: EvaluatorDesign,
    /// Per channel, in column order.
    pub channels: Vec<CsvChannel>,
}

impl CsvEvaluation {
    /// Duration the metrics cover, s (the same for every channel).
    pub fn duration_s(&self) -> f64 {
        self.channels.first().map_or(0.0, |c| c.metrics.duration_s)
    }
}

/// Evaluates the CSV file at `path`. `start_s` is a time on the file's `t` axis: rows before
/// it only settle the filters (a start before the first row means the whole record).
pub fn evaluate_csv(path: &Path, weighting: Weighting, start_s: f64) -> Result<CsvEvaluation> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    evaluate_csv_reader(std::io::BufReader::new(file), path, weighting, start_s)
}

/// [`evaluate_csv`] on any reader; `path` only names the input in errors.
pub fn evaluate_csv_reader<R: Read>(
    reader: R,
    path: &Path,
    weighting: Weighting,
    start_s: f64,
) -> Result<CsvEvaluation> {
    let err = |line: Option<u64>, message: String| Error::Input {
        file: PathBuf::from(path),
        line: line.map(|l| l as usize),
        message,
    };
    let csv_err = |e: csv::Error| {
        let line = e.position().map(|p| p.line());
        if let csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } = e.kind()
        {
            err(
                line,
                format!("{len} cells where the header has {expected_len}"),
            )
        } else {
            err(line, e.to_string())
        }
    };
    if !start_s.is_finite() {
        return Err(err(None, format!("start time {start_s} s is not finite")));
    }
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_reader(reader);
    let headers = rdr.headers().map_err(csv_err)?.clone();
    if headers.iter().all(|h| h.is_empty()) {
        return Err(err(Some(1), "empty file: no header row".into()));
    }
    let t_col = headers.iter().position(|h| h == "t").ok_or_else(|| {
        err(
            Some(1),
            format!(
                "no `t` column (header: {})",
                headers.iter().collect::<Vec<_>>().join(",")
            ),
        )
    })?;
    let names: Vec<String> = headers
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != t_col)
        .map(|(_, h)| h.to_string())
        .collect();
    if names.is_empty() {
        return Err(err(Some(1), "no acceleration column besides `t`".into()));
    }

    let mut record = csv::StringRecord::new();
    let mut values = vec![0.0; names.len()];
    // Parses one record into (t, values); errors name the line and column.
    let parse = |record: &csv::StringRecord, values: &mut [f64]| -> Result<f64> {
        let line = record.position().map(|p| p.line());
        let cell = |i: usize, name: &str| -> Result<f64> {
            let text = record.get(i).unwrap_or("");
            if text.is_empty() {
                return Err(err(line, format!("missing value in column `{name}`")));
            }
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => Err(err(
                    line,
                    format!("column `{name}`: `{text}` is not a finite number"),
                )),
            }
        };
        let t = cell(t_col, "t")?;
        let mut k = 0;
        for (i, name) in headers.iter().enumerate() {
            if i != t_col {
                values[k] = cell(i, name)?;
                k += 1;
            }
        }
        Ok(t)
    };

    // The first two rows fix the sampling rate, which the filter design needs.
    let mut first = vec![0.0; names.len()];
    if !rdr.read_record(&mut record).map_err(csv_err)? {
        return Err(err(Some(2), "empty file: no data rows".into()));
    }
    let t0 = parse(&record, &mut first)?;
    if !rdr.read_record(&mut record).map_err(csv_err)? {
        return Err(err(
            Some(2),
            "fewer than 2 rows: the sampling rate is unknown".into(),
        ));
    }
    let line2 = record.position().map(|p| p.line());
    let t1 = parse(&record, &mut values)?;
    let dt = t1 - t0;
    if dt <= 0.0 {
        return Err(err(
            line2,
            format!("time does not increase: t = {t1} s after {t0} s"),
        ));
    }
    if 1.0 / dt < MIN_SAMPLE_RATE_HZ {
        return Err(err(
            line2,
            format!(
                "sampling rate {} Hz (step {dt} s from the first rows): need at least \
                 {MIN_SAMPLE_RATE_HZ} Hz for the 80 Hz band",
                1.0 / dt
            ),
        ));
    }
    let design = EvaluatorDesign::new(EvaluatorConfig {
        fs_hz: 1.0 / dt,
        weighting,
        start_s: (start_s - t0).max(0.0),
    })
    .map_err(|e| err(line2, e.to_string()))?;
    let mut evaluators: Vec<Evaluator<f64>> =
        names.iter().map(|_| Evaluator::new(&design)).collect();
    for (e, (&a, &b)) in evaluators.iter_mut().zip(first.iter().zip(&values)) {
        e.push(a);
        e.push(b);
    }

    let (mut rows, mut t_prev) = (2u64, t1);
    while rdr.read_record(&mut record).map_err(csv_err)? {
        let line = record.position().map(|p| p.line());
        let t = parse(&record, &mut values)?;
        let expected = t0 + rows as f64 * dt;
        if ((t - t_prev) - dt).abs() > SAMPLING_TOLERANCE * dt || (t - expected).abs() > 0.5 * dt {
            return Err(err(
                line,
                format!(
                    "non-uniform sampling: t = {t} s where {expected} s was expected \
                     (step {dt} s from the first rows, tolerance {} %)",
                    SAMPLING_TOLERANCE * 100.0
                ),
            ));
        }
        for (e, &v) in evaluators.iter_mut().zip(&values) {
            e.push(v);
        }
        rows += 1;
        t_prev = t;
    }

    let channels: Vec<CsvChannel> = names
        .into_iter()
        .zip(&evaluators)
        .map(|(name, e)| CsvChannel {
            name,
            metrics: e.finish(),
        })
        .collect();
    if design.accumulated_counts(rows).weighted == 0 {
        return Err(err(
            None,
            format!("start time {start_s} s leaves no samples (record {t0} s to {t_prev} s)"),
        ));
    }
    Ok(CsvEvaluation {
        sample_rate_hz: 1.0 / dt,
        t0_s: t0,
        rows,
        weighting,
        design,
        channels,
    })
}
