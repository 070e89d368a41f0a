//! `iso2631` on a NumPy array: the channels through the crate's streaming evaluator (the
//! one `ridesweep iso2631` feeds from a CSV file), assessed by the CLI's own `assess`, and
//! returned as the JSON `ridesweep iso2631 --json` prints.

use std::path::Path;

use numpy::PyReadonlyArray2;
use pyo3::prelude::*;
use ridesweep::cli::iso2631_cmd::{assess, parse_duration_s};
use ridesweep::iso2631::{
    AssessmentLimits, CsvChannel, CsvEvaluation, Evaluator, EvaluatorConfig, EvaluatorDesign,
    Weighting,
};

use crate::{arg_error, guarded, to_py, OrPy};

/// The limits of `[assessment.limits]` from TOML text (a Python dict written as TOML),
/// errors naming the key.
fn limits_of(py: Python<'_>, text: Option<&str>) -> PyResult<AssessmentLimits> {
    let Some(text) = text else {
        return Ok(AssessmentLimits::default());
    };
    let file = Path::new("<limits>");
    let limits: AssessmentLimits = toml::from_str(text)
        .map_err(|e| ridesweep::config::load::toml_error(text, file, e))
        .or_py(py)?;
    limits.validate().map_err(|e| match e {
        ridesweep::Error::InvalidParameter { key, message } => {
            arg_error(py, &key.replacen("iso2631.limits", "limits", 1), message)
        }
        other => to_py(py, &other.into()),
    })?;
    Ok(limits)
}

/// Checks the array and the rate: at least 2 rows and 1 column, every value finite, one
/// name per column, fs finite and ≥ the evaluator's minimum.
fn check_input(
    py: Python<'_>,
    a: &numpy::ndarray::ArrayView2<f64>,
    fs: f64,
    names: &[String],
) -> PyResult<()> {
    let (rows, cols) = a.dim();
    if rows == 0 || cols == 0 {
        return Err(arg_error(
            py,
            "signal",
            format!("is empty (shape ({rows}, {cols})): give samples × channels"),
        ));
    }
    if rows < 2 {
        return Err(arg_error(
            py,
            "signal",
            "one sample: the record needs at least 2",
        ));
    }
    if let Some(((r, c), v)) = a.indexed_iter().find(|(_, v)| !v.is_finite()) {
        return Err(arg_error(
            py,
            "signal",
            format!("signal[{r}, {c}] is {v}: every sample must be a finite number (m/s²)"),
        ));
    }
    if names.len() != cols {
        return Err(arg_error(
            py,
            "names",
            format!("{} names for {cols} columns", names.len()),
        ));
    }
    let min = ridesweep::iso2631::evaluator::MIN_SAMPLE_RATE_HZ;
    if !(fs.is_finite() && fs > 0.0) {
        return Err(arg_error(
            py,
            "fs",
            format!("{fs} Hz: must be a finite rate > 0"),
        ));
    }
    if fs < min {
        return Err(arg_error(
            py,
            "fs",
            format!("{fs} Hz: need at least {min} Hz for the 80 Hz band"),
        ));
    }
    Ok(())
}

/// Every column through its own evaluator (the evaluators run in parallel with the GIL
/// released), with the CSV path's checks of the results.
fn evaluate(
    py: Python<'_>,
    a: numpy::ndarray::ArrayView2<f64>,
    design: &EvaluatorDesign,
    names: &[String],
) -> PyResult<Vec<CsvChannel>> {
    let (rows, cols) = a.dim();
    let metrics: Vec<_> = py.detach(|| {
        use rayon::prelude::*;
        (0..cols)
            .into_par_iter()
            .map(|c| {
                let mut e = Evaluator::<f64>::new(design);
                for x in a.column(c) {
                    e.push(*x);
                }
                e.finish()
            })
            .collect()
    });
    if design.accumulated_counts(rows as u64).weighted == 0 {
        return Err(arg_error(
            py,
            "signal",
            format!(
                "{rows} samples leave no sample after start_s for the weighting stage ({} Hz): \
                 too short to evaluate",
                design.weighting_rate_hz()
            ),
        ));
    }
    let mut channels = Vec::new();
    for (name, m) in names.iter().zip(metrics) {
        if let Some((what, v)) = m.first_non_finite() {
            return Err(arg_error(
                py,
                "signal",
                format!("column `{name}`: {what} is {v}: the values are too large (m/s²?)"),
            ));
        }
        channels.push(CsvChannel {
            name: name.clone(),
            metrics: m,
        });
    }
    Ok(channels)
}

/// `ridesweep iso2631 --weighting W --exposure E --start S --json` on `signal` (samples ×
/// channels, m/s², sampled at `fs` Hz): the same JSON object, `file` = "<array>".
#[pyfunction]
#[pyo3(signature = (signal, fs, names, weighting="wk", exposure="8h", start_s=0.0, limits=None))]
#[allow(clippy::too_many_arguments)]
pub fn iso2631(
    py: Python<'_>,
    signal: PyReadonlyArray2<'_, f64>,
    fs: f64,
    names: Vec<String>,
    weighting: &str,
    exposure: &str,
    start_s: f64,
    limits: Option<&str>,
) -> PyResult<String> {
    guarded(py, || {
        let a = signal.as_array();
        check_input(py, &a, fs, &names)?;
        let weighting: Weighting = weighting
            .parse()
            .map_err(|e: String| arg_error(py, "weighting", e))?;
        let exposure_s = parse_duration_s(exposure).map_err(|e| arg_error(py, "exposure_h", e))?;
        if !(start_s.is_finite() && start_s >= 0.0) {
            return Err(arg_error(
                py,
                "start_s",
                format!("{start_s} s: must be ≥ 0"),
            ));
        }
        let limits = limits_of(py, limits)?;
        let design = EvaluatorDesign::new(EvaluatorConfig {
            fs_hz: fs,
            weighting,
            start_s,
        })
        .map_err(|e| arg_error(py, "fs", e))?;
        let channels = evaluate(py, a, &design, &names)?;
        let eval = CsvEvaluation {
            sample_rate_hz: fs,
            t0_s: 0.0,
            rows: a.nrows() as u64,
            weighting,
            design,
            channels,
            skipped: Vec::new(),
        };
        let report = assess(Path::new("<array>"), &eval, exposure_s, &limits);
        // As `ridesweep iso2631 --json`: the report and the EU Directive's figures.
        let eu = report.eu_directive();
        let mut v = serde_json::to_value(&report).or_py(py)?;
        v["eu_directive_2002_44"] = serde_json::to_value(&eu).or_py(py)?;
        serde_json::to_string(&v).or_py(py)
    })
}
