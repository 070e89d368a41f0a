//! The crate's error type: every failure reaches the caller as one of these, never as a
//! panic or a silently zeroed result.

use std::path::PathBuf;

/// Errors that ridesweep reports to its user.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration file could not be parsed or holds an invalid value.
    /// `key` is the dotted path of the offending key, `line` its 1-based line when known.
    #[error(
        "{file}: {}{}{message}",
        line.map(|l| format!("line {l}: ")).unwrap_or_default(),
        if key.is_empty() { String::new() } else { format!("{key}: ") }
    )]
    Config {
        file: PathBuf,
        key: String,
        line: Option<usize>,
        message: String,
    },
    /// A parameter value is outside what the model or integrator accepts.
    #[error("invalid parameter `{key}`: {message}")]
    InvalidParameter { key: String, message: String },
    /// An input data file (CSV of measured accelerations, a results folder…) is malformed.
    #[error("{file}: {}{message}", line.map(|l| format!("line {l}: ")).unwrap_or_default())]
    Input {
        file: PathBuf,
        line: Option<usize>,
        message: String,
    },
    /// An instance's state became non-finite.
    #[error("instance {instance} diverged at t = {time_s} s (step {step}): {message}")]
    Diverged {
        instance: u64,
        step: u64,
        time_s: f64,
        message: String,
    },
    /// No GPU adapter, a lost device, a validation error, a cut-short kernel…
    #[error("GPU: {0}")]
    Gpu(String),
    /// Filesystem trouble (the cause follows in the error chain).
    #[error("{}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Anything else, with its explanation.
    #[error("{0}")]
    Other(String),
}

/// Shorthand for results carrying [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// Wraps an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            source,
        }
    }

    /// An invalid parameter named by its dotted config key. A message that quotes an
    /// error about the same key (`format!("a sampled point is invalid: {e}")`) names the
    /// key once: the inner "invalid parameter `key`: " is dropped.
    pub fn param(key: impl Into<String>, message: impl Into<String>) -> Self {
        let key = key.into();
        let message = message
            .into()
            .replace(&format!("invalid parameter `{key}`: "), "");
        Error::InvalidParameter { key, message }
    }
}
