//! `ridesweep._native`: the Python extension. Every function takes a config as its TOML
//! text and the path that names it (a file's own path, or a virtual `<dir>/<string>` for a
//! config given as text or a dict), calls the same crate functions the CLI calls, and
//! returns JSON text or NumPy arrays; the `ridesweep` Python package turns those into
//! DataFrames. Errors become `ridesweep.RidesweepError` (with `key`, `line` and `file`
//! where the crate names them) and panics are caught at this boundary, so that nothing
//! ends the interpreter.

use std::panic::{catch_unwind, AssertUnwindSafe};

use pyo3::exceptions::PyException;
use pyo3::prelude::*;

mod config;
mod iso;
mod runs;
mod simulate;

pyo3::create_exception!(
    _native,
    RidesweepError,
    PyException,
    "An error ridesweep reports: a bad config (`key`, `line` and `file` name it), a bad \
     argument (`key` names it), a refused output folder, a failed backend."
);

/// The error `e` as a [`RidesweepError`], with the key, line and file of a config error.
pub(crate) fn to_py(py: Python<'_>, e: &anyhow::Error) -> PyErr {
    use ridesweep::Error;
    let (key, line, file) = match e.downcast_ref::<Error>() {
        Some(Error::Config {
            file, key, line, ..
        }) => (Some(key.clone()), *line, Some(file.display().to_string())),
        Some(Error::InvalidParameter { key, .. }) => (Some(key.clone()), None, None),
        Some(Error::Input { file, line, .. }) => (None, *line, Some(file.display().to_string())),
        Some(Error::Io { path, .. }) => (None, None, Some(path.display().to_string())),
        _ => (None, None, None),
    };
    let err = RidesweepError::new_err(format!("{e:#}"));
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail in practice; if it
    // did, the message still names everything.
    let _ = value.setattr("key", key.filter(|k| !k.is_empty()));
    let _ = value.setattr("line", line);
    let _ = value.setattr("file", file);
    err
}

/// A [`RidesweepError`] about the argument `key` (an array, a rate, an option).
pub(crate) fn arg_error(py: Python<'_>, key: &str, message: impl std::fmt::Display) -> PyErr {
    let e = anyhow::Error::new(ridesweep::Error::param(key, message.to_string()));
    to_py(py, &e)
}

/// Runs `f`, turning its error into a [`RidesweepError`] and a panic into one that says
/// it is a bug (the interpreter goes on).
pub(crate) fn guarded<T>(py: Python<'_>, f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let msg = payload
                .downcast_ref::<String>()
                .map(String::as_str)
                .or_else(|| payload.downcast_ref::<&str>().copied())
                .unwrap_or("(no message)");
            Err(to_py(
                py,
                &anyhow::anyhow!("internal error (a bug in ridesweep, please report it): {msg}"),
            ))
        }
    }
}

/// `Result<T, anyhow::Error>` as a `PyResult`.
pub(crate) trait OrPy<T> {
    fn or_py(self, py: Python<'_>) -> PyResult<T>;
}

impl<T, E: Into<anyhow::Error>> OrPy<T> for Result<T, E> {
    fn or_py(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| to_py(py, &e.into()))
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("RidesweepError", m.py().get_type::<RidesweepError>())?;
    m.add("VERSION", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(config::check_config, m)?)?;
    m.add_function(wrap_pyfunction!(config::json_to_toml, m)?)?;
    m.add_function(wrap_pyfunction!(config::absolute_base, m)?)?;
    m.add_function(wrap_pyfunction!(config::modes_json, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(iso::iso2631, m)?)?;
    m.add_function(wrap_pyfunction!(runs::run, m)?)?;
    m.add_function(wrap_pyfunction!(runs::optimize, m)?)?;
    Ok(())
}
