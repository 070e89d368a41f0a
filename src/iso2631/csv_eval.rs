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
use std::io::{Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// Allowed deviation of each time step from the sampling interval, as a fraction of it.
/// The interval is the least-squares slope of `t` against the row index over the whole
/// file, so rounded timestamps (256 Hz printed with 6 decimals, Unix-epoch seconds at
/// 1 kHz) are judged against the true rate. Default 1 %: generous for rounding and clock
/// jitter, tight enough to reject a dropped sample (100 %) or a rate change.
pub const SAMPLING_TOLERANCE: f64 = 0.01;

/// Units of a header's `[unit]` or `(unit)` that mark an acceleration column in m/s².
const ACCELERATION_UNITS: [&str; 4] = ["m/s²", "m/s^2", "m/s2", "m s-2"];

/// Splits a header cell `name [unit]` or `name (unit)` into its name and unit.
pub fn split_header(cell: &str) -> (&str, Option<&str>) {
    let c = cell.trim();
    for (open, close) in [('[', ']'), ('(', ')')] {
        if let (Some(i), true) = (c.rfind(open), c.ends_with(close)) {
            return (c[..i].trim(), Some(c[i + 1..c.len() - 1].trim()));
        }
    }
    (c, None)
}

/// A column left out of the evaluation, with why.
#[derive(Clone, Debug, PartialEq)]
pub struct SkippedColumn {
    /// Column header.
    pub name: String,
    /// Why it was not evaluated (e.g. "unit N, not m/s²").
    pub reason: String,
}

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
    /// Sampling rate used, Hz: the least-squares fit of `t` against the row index.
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
    /// Columns that were not evaluated (not in m/s², or not asked for).
    pub skipped: Vec<SkippedColumn>,
}

impl CsvEvaluation {
    /// Duration the metrics cover, s (the same for every channel).
    pub fn duration_s(&self) -> f64 {
        self.channels.first().map_or(0.0, |c| c.metrics.duration_s)
    }
}

/// Evaluates the CSV file at `path`. `start_s` is a time on the file's `t` axis: rows before
/// it only settle the filters (a start before the first row means the whole record).
/// Columns whose header gives a unit other than m/s² (`tyre_force_1 [N]`) are skipped.
pub fn evaluate_csv(path: &Path, weighting: Weighting, start_s: f64) -> Result<CsvEvaluation> {
    evaluate_csv_columns(path, weighting, start_s, &[])
}

/// [`evaluate_csv`] of the named columns only (all acceleration columns when empty).
pub fn evaluate_csv_columns(
    path: &Path,
    weighting: Weighting,
    start_s: f64,
    columns: &[String],
) -> Result<CsvEvaluation> {
    let mut file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    // The file is read twice (the rate first); a pipe or terminal (`/dev/stdin`) cannot be
    // rewound, so it is read into memory once instead of failing with "Illegal seek".
    let regular = file.metadata().map(|m| m.is_file()).unwrap_or(false);
    if !regular {
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes)
            .map_err(|e| Error::io(path, e))?;
        return evaluate_csv_reader(
            std::io::Cursor::new(bytes),
            path,
            weighting,
            start_s,
            columns,
        );
    }
    evaluate_csv_reader(
        std::io::BufReader::new(file),
        path,
        weighting,
        start_s,
        columns,
    )
}

/// Least-squares line t = a + k·Δt through the rows' times (k the 0-based row index),
/// accumulated in one pass with the times taken relative to the first row.
/// The shortest and longest time steps are kept with their lines, to say where the
/// sampling is not uniform.
#[derive(Default)]
struct RateFit {
    n: f64,
    t_first: f64,
    t_last: f64,
    sum_u: f64,
    sum_ku: f64,
    /// (step, its line) of the shortest and longest step.
    min_step: Option<(f64, Option<u64>)>,
    max_step: Option<(f64, Option<u64>)>,
}

impl RateFit {
    fn push(&mut self, t: f64, line: Option<u64>) {
        if self.n == 0.0 {
            self.t_first = t;
        } else {
            let step = t - self.t_last;
            if self.min_step.is_none_or(|(m, _)| step < m) {
                self.min_step = Some((step, line));
            }
            if self.max_step.is_none_or(|(m, _)| step > m) {
                self.max_step = Some((step, line));
            }
        }
        self.t_last = t;
        let u = t - self.t_first;
        self.sum_u += u;
        self.sum_ku += self.n * u;
        self.n += 1.0;
    }

    /// (a, Δt) of the fitted line; Σ(k − k̄)² = n(n² − 1)/12 exactly.
    fn line(&self) -> (f64, f64) {
        let n = self.n;
        let k_mean = (n - 1.0) / 2.0;
        let sxx = n * (n * n - 1.0) / 12.0;
        let dt = (self.sum_ku - k_mean * self.sum_u) / sxx;
        (self.t_first + self.sum_u / n - dt * k_mean, dt)
    }
}

/// Builds the input errors of one file: each names the file and, where known, the line.
#[derive(Clone, Copy)]
struct InputErrors<'a> {
    path: &'a Path,
}

impl InputErrors<'_> {
    /// An [`Error::Input`] at `line` (1-based) of the file.
    fn at(self, line: Option<u64>, message: String) -> Error {
        Error::Input {
            file: PathBuf::from(self.path),
            line: line.map(|l| l as usize),
            message,
        }
    }

    /// A CSV reader's error as an input error, a ragged row said in words.
    fn csv(self, e: csv::Error) -> Error {
        let line = e.position().map(|p| p.line());
        if let csv::ErrorKind::UnequalLengths {
            expected_len, len, ..
        } = e.kind()
        {
            self.at(
                line,
                format!("{len} cells where the header has {expected_len}"),
            )
        } else {
            self.at(line, e.to_string())
        }
    }
}

/// A CSV reader with every cell trimmed.
fn csv_builder() -> csv::ReaderBuilder {
    let mut b = csv::ReaderBuilder::new();
    b.trim(csv::Trim::All);
    b
}

/// [`evaluate_csv_columns`] on any seekable reader (read twice: once for the sampling
/// rate, once for the evaluation); `path` only names the input in errors.
pub fn evaluate_csv_reader<R: Read + Seek>(
    mut reader: R,
    path: &Path,
    weighting: Weighting,
    start_s: f64,
    columns: &[String],
) -> Result<CsvEvaluation> {
    let err = InputErrors { path };
    if !start_s.is_finite() {
        return Err(err.at(None, format!("start time {start_s} s is not finite")));
    }
    let mut rdr = csv_builder().from_reader(&mut reader);
    let headers = rdr.headers().map_err(|e| err.csv(e))?.clone();
    let t_col = check_header(&headers, columns, err)?;
    let (picked, skipped) = pick_columns(&headers, t_col, columns, err)?;
    let names: Vec<String> = picked.iter().map(|&i| headers[i].to_string()).collect();

    let mut record = csv::StringRecord::new();
    // Pass 1: the sampling interval from the whole `t` column (the filters need it first).
    let fit = fit_sampling(&mut rdr, &mut record, &headers, t_col, err)?;
    drop(rdr);
    let (t0, dt) = check_sampling(&fit, err)?;
    let t_first = fit.t_first;
    let design = EvaluatorDesign::new(EvaluatorConfig {
        fs_hz: 1.0 / dt,
        weighting,
        start_s: (start_s - t_first).max(0.0),
    })
    .map_err(|e| err.at(None, e.to_string()))?;
    let mut evaluators: Vec<Evaluator<f64>> =
        names.iter().map(|_| Evaluator::new(&design)).collect();

    // Pass 2: every cell checked, the steps checked against the interval, the channels fed.
    reader
        .seek(SeekFrom::Start(0))
        .map_err(|e| Error::io(path, e))?;
    let mut rdr = csv_builder().from_reader(&mut reader);
    rdr.headers().map_err(|e| err.csv(e))?;
    let columns_fed = ColumnsFed {
        headers: &headers,
        t_col,
        picked: &picked,
    };
    let (rows, t_prev) = feed_channels(
        &mut rdr,
        &mut record,
        columns_fed,
        (t0, dt),
        &mut evaluators,
        err,
    )?;

    let channels = finish_channels(names, &evaluators, err)?;
    if design.accumulated_counts(rows).weighted == 0 {
        return Err(no_samples_error(
            &design,
            (start_s, t_first, t_prev),
            rows,
            dt,
            err,
        ));
    }
    Ok(CsvEvaluation {
        sample_rate_hz: 1.0 / dt,
        t0_s: t_first,
        rows,
        weighting,
        design,
        channels,
        skipped,
    })
}

/// Checks the header row: not empty, not semicolon-separated, names unique and non-empty,
/// a `t` column in s, and every column asked for present. Returns the `t` column's index.
fn check_header(
    headers: &csv::StringRecord,
    columns: &[String],
    err: InputErrors<'_>,
) -> Result<usize> {
    if headers.iter().all(|h| h.is_empty()) {
        return Err(err.at(Some(1), "empty file: no header row".into()));
    }
    if headers.len() == 1 && headers[0].contains(';') {
        return Err(err.at(
            Some(1),
            format!(
                "one column `{}`: the file seems to be separated by semicolons; ridesweep \
                 reads comma-separated files (a header like `t,seat`, `.` as the decimal point)",
                &headers[0]
            ),
        ));
    }
    check_unique_names(headers, err)?;
    let t_col = headers
        .iter()
        .position(|h| split_header(h).0 == "t")
        .ok_or_else(|| {
            err.at(
                Some(1),
                format!(
                    "no `t` column (header: {})",
                    headers.iter().collect::<Vec<_>>().join(",")
                ),
            )
        })?;
    if let Some(u) = split_header(&headers[t_col]).1 {
        if u != "s" {
            return Err(err.at(Some(1), format!("column `t` is in `{u}`: give it in s")));
        }
    }
    for c in columns {
        if !headers.iter().any(|h| h == c || split_header(h).0 == c) {
            return Err(err.at(
                Some(1),
                format!(
                    "no column `{c}` (header: {})",
                    headers.iter().collect::<Vec<_>>().join(",")
                ),
            ));
        }
    }
    Ok(t_col)
}

/// Names must be unique and non-empty, or the results could not be told apart.
fn check_unique_names(headers: &csv::StringRecord, err: InputErrors<'_>) -> Result<()> {
    for (i, h) in headers.iter().enumerate() {
        if split_header(h).0.is_empty() {
            return Err(err.at(Some(1), format!("column {} has no name", i + 1)));
        }
        // By name, whatever the units: `t [s],t` has two time columns.
        let name = split_header(h).0;
        if let Some(j) = headers
            .iter()
            .take(i)
            .position(|g| split_header(g).0 == name)
        {
            return Err(err.at(
                Some(1),
                format!(
                    "column `{name}` appears twice (columns {} `{}` and {} `{h}`)",
                    j + 1,
                    &headers[j],
                    i + 1
                ),
            ));
        }
    }
    Ok(())
}

/// The evaluated columns: accelerations in m/s² (a header without a unit is taken to
/// be one, as the format says), optionally only those named; and the columns skipped.
fn pick_columns(
    headers: &csv::StringRecord,
    t_col: usize,
    columns: &[String],
    err: InputErrors<'_>,
) -> Result<(Vec<usize>, Vec<SkippedColumn>)> {
    let mut picked: Vec<usize> = Vec::new();
    let mut skipped = Vec::new();
    for (i, h) in headers.iter().enumerate() {
        if i == t_col {
            continue;
        }
        let (name, unit) = split_header(h);
        let asked = columns.is_empty() || columns.iter().any(|c| c == h || c == name);
        let is_acc = unit.is_none_or(|u| ACCELERATION_UNITS.contains(&u));
        match (asked, is_acc) {
            (true, true) => picked.push(i),
            (true, false) if !columns.is_empty() => {
                return Err(err.at(
                    Some(1),
                    format!(
                        "column `{h}` is in `{}`, not an acceleration in m/s²",
                        unit.unwrap_or("")
                    ),
                ))
            }
            (true, false) => skipped.push(SkippedColumn {
                name: h.to_string(),
                reason: format!("unit {}, not m/s²", unit.unwrap_or("")),
            }),
            (false, _) => skipped.push(SkippedColumn {
                name: h.to_string(),
                reason: "not in --columns".into(),
            }),
        }
    }
    if picked.is_empty() {
        return Err(err.at(
            Some(1),
            format!(
                "no acceleration column (m/s²) besides `t`{}",
                if skipped.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; skipped: {}",
                        skipped
                            .iter()
                            .map(|c| format!("`{}` ({})", c.name, c.reason))
                            .collect::<Vec<_>>()
                            .join(", ")
                    )
                }
            ),
        ));
    }
    Ok((picked, skipped))
}

/// Parses one record's cell in column `i` as a finite number; errors name the line.
fn parse_cell(
    record: &csv::StringRecord,
    headers: &csv::StringRecord,
    i: usize,
    err: InputErrors<'_>,
) -> Result<f64> {
    let line = record.position().map(|p| p.line());
    let name = &headers[i];
    let text = record.get(i).unwrap_or("");
    if text.is_empty() {
        return Err(err.at(line, format!("missing value in column `{name}`")));
    }
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        _ => Err(err.at(
            line,
            format!("column `{name}`: `{text}` is not a finite number"),
        )),
    }
}

/// Pass 1: fits the sampling line to the whole `t` column, which must increase, and
/// checks that there are at least two data rows.
fn fit_sampling<R: Read>(
    rdr: &mut csv::Reader<R>,
    record: &mut csv::StringRecord,
    headers: &csv::StringRecord,
    t_col: usize,
    err: InputErrors<'_>,
) -> Result<RateFit> {
    let mut fit = RateFit::default();
    let mut t_prev = f64::NEG_INFINITY;
    while rdr.read_record(record).map_err(|e| err.csv(e))? {
        let t = parse_cell(record, headers, t_col, err)?;
        if t <= t_prev {
            return Err(err.at(
                record.position().map(|p| p.line()),
                format!(
                    "time does not increase: t = {} s after {} s",
                    short(t),
                    short(t_prev)
                ),
            ));
        }
        fit.push(t, record.position().map(|p| p.line()));
        t_prev = t;
    }
    if fit.n == 0.0 {
        return Err(err.at(Some(2), "empty file: no data rows".into()));
    }
    if fit.n < 2.0 {
        return Err(err.at(
            Some(2),
            "fewer than 2 rows: the sampling rate is unknown".into(),
        ));
    }
    Ok(fit)
}

/// The fitted (t0, Δt), checked: the rate high enough for the 80 Hz band, and no step
/// (a dropped sample, a rate change) further from Δt than the tolerance.
fn check_sampling(fit: &RateFit, err: InputErrors<'_>) -> Result<(f64, f64)> {
    let (t0, dt) = fit.line();
    if 1.0 / dt < MIN_SAMPLE_RATE_HZ {
        return Err(err.at(
            Some(3),
            format!(
                "sampling rate {} Hz (step {} s over the whole file): need at least \
                 {MIN_SAMPLE_RATE_HZ} Hz for the 80 Hz band",
                short(1.0 / dt),
                short(dt)
            ),
        ));
    }
    // The steps furthest from the interval: a dropped sample, a rate change.
    let worst = [fit.max_step, fit.min_step]
        .into_iter()
        .flatten()
        .max_by(|a, b| (a.0 - dt).abs().total_cmp(&(b.0 - dt).abs()));
    if let Some((step, line)) = worst {
        if (step - dt).abs() > SAMPLING_TOLERANCE * dt {
            return Err(err.at(
                line,
                format!(
                    "non-uniform sampling: a step of {} s where the file's interval is {} s \
                     ({} Hz, a fit over the whole file; tolerance {} % of a step)",
                    short(step),
                    short(dt),
                    short(1.0 / dt),
                    SAMPLING_TOLERANCE * 100.0
                ),
            ));
        }
    }
    Ok((t0, dt))
}

/// Which columns pass 2 reads: the header, the `t` column, the evaluated columns.
#[derive(Clone, Copy)]
struct ColumnsFed<'a> {
    headers: &'a csv::StringRecord,
    t_col: usize,
    picked: &'a [usize],
}

/// Pass 2: checks every cell and every time against the fitted line `(t0, dt)` and feeds
/// the evaluated columns to their evaluators. Returns (rows, time of the last row).
fn feed_channels<R: Read>(
    rdr: &mut csv::Reader<R>,
    record: &mut csv::StringRecord,
    cols: ColumnsFed<'_>,
    (t0, dt): (f64, f64),
    evaluators: &mut [Evaluator<f64>],
    err: InputErrors<'_>,
) -> Result<(u64, f64)> {
    let (mut rows, mut t_prev) = (0u64, f64::NAN);
    while rdr.read_record(record).map_err(|e| err.csv(e))? {
        let line = record.position().map(|p| p.line());
        let t = parse_cell(record, cols.headers, cols.t_col, err)?;
        let expected = t0 + rows as f64 * dt;
        let step_bad = rows > 0 && ((t - t_prev) - dt).abs() > SAMPLING_TOLERANCE * dt;
        if step_bad || (t - expected).abs() > 0.5 * dt {
            return Err(err.at(
                line,
                format!(
                    "non-uniform sampling: t = {} s where {} s was expected (step {} s, \
                     {} Hz, from a fit over the whole file; tolerance {} % of a step)",
                    short(t),
                    short(expected),
                    short(dt),
                    short(1.0 / dt),
                    SAMPLING_TOLERANCE * 100.0
                ),
            ));
        }
        for (e, &i) in evaluators.iter_mut().zip(cols.picked) {
            e.push(parse_cell(record, cols.headers, i, err)?);
        }
        rows += 1;
        t_prev = t;
    }
    Ok((rows, t_prev))
}

/// Each channel's metrics, refused where one is not finite (values far too large).
fn finish_channels(
    names: Vec<String>,
    evaluators: &[Evaluator<f64>],
    err: InputErrors<'_>,
) -> Result<Vec<CsvChannel>> {
    let mut channels = Vec::with_capacity(names.len());
    for (name, e) in names.into_iter().zip(evaluators) {
        let metrics = e.finish();
        if let Some((what, v)) = metrics.first_non_finite() {
            return Err(err.at(
                None,
                format!(
                    "column `{name}`: {what} is {v}: the values are too large to evaluate \
                     (are they in m/s²?)"
                ),
            ));
        }
        channels.push(CsvChannel { name, metrics });
    }
    Ok(channels)
}

/// The error for a record that left no weighted sample: `(start_s, t_first, t_last)`.
fn no_samples_error(
    design: &EvaluatorDesign,
    (start_s, t_first, t_prev): (f64, f64, f64),
    rows: u64,
    dt: f64,
    err: InputErrors<'_>,
) -> Error {
    // Either the start time is past the record, or the record is shorter than one
    // sample of the decimated weighting stage (a 1 GHz file of a few thousand rows).
    let why = if start_s > t_first {
        format!("start time {} s leaves no samples", short(start_s))
    } else {
        format!(
            "{rows} rows at {} Hz span {} s, shorter than one sample of the weighting \
             stage ({} Hz): too short to evaluate",
            short(1.0 / dt),
            short(t_prev - t_first),
            short(design.weighting_rate_hz())
        )
    };
    err.at(
        None,
        format!("{why} (record {} s to {} s)", short(t_first), short(t_prev)),
    )
}

/// A number for a message: at most 10 significant digits, so that float noise
/// (0.0019448572000000002) does not reach the reader.
fn short(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    // Very large or small magnitudes in exponent form (never 300 digits for 1e±300).
    if !(1e-6..1e9).contains(&x.abs()) {
        let e = format!("{x:.9e}");
        let (mantissa, exp) = e.split_once('e').unwrap_or((&e, "0"));
        let mantissa = mantissa.trim_end_matches('0').trim_end_matches('.');
        return format!("{mantissa}e{exp}");
    }
    let digits = (9 - x.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}
