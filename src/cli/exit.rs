//! How a command's outcome becomes the process's exit code, and writing to standard output
//! without panicking.
//!
//! Exit codes: 0 success (also when the reader of standard output went away, e.g.
//! `ridesweep modes … | head -1`), 1 a check that ran and failed ([`CheckFailed`], e.g. a
//! validation beyond its tolerance), 2 a usage or input error or any other failure.

use std::io::Write;
use std::process::ExitCode;

/// The reader of standard output closed it (a closed pipe): not a failure of the command,
/// which ends quietly with exit 0.
#[derive(Debug, thiserror::Error)]
#[error("standard output was closed by its reader")]
pub struct StdoutClosed;

/// A check that ran to its end and did not pass (exit code 1, unlike the 2 of an error
/// that kept it from running). The message says what failed.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct CheckFailed(pub String);

/// Writes formatted text to standard output: a closed pipe becomes [`StdoutClosed`], any
/// other failure (a full device) an error that says so, never a panic.
pub fn write_stdout(args: std::fmt::Arguments) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_fmt(args).and_then(|()| out.flush()) {
        Ok(()) => Ok(()),
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(StdoutClosed.into()),
        Err(e) => Err(anyhow::Error::new(e).context("writing to standard output")),
    }
}

/// `println!` that returns an error instead of panicking (see [`write_stdout`]).
#[macro_export]
macro_rules! outln {
    () => { $crate::cli::exit::write_stdout(format_args!("\n")) };
    ($($arg:tt)*) => { $crate::cli::exit::write_stdout(format_args!("{}\n", format_args!($($arg)*))) };
}

/// `print!` that returns an error instead of panicking (see [`write_stdout`]).
#[macro_export]
macro_rules! out {
    ($($arg:tt)*) => { $crate::cli::exit::write_stdout(format_args!($($arg)*)) };
}

/// Whether `e` is (or was caused by) the reader of a pipe going away.
fn closed_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.is::<StdoutClosed>()
            || c.downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

/// The exit code of a command's result, printing its error (if any) on stderr.
pub fn exit_code(result: anyhow::Result<()>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) if closed_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            // Writing the error may fail too (stderr closed): nothing more can be said then.
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            if e.downcast_ref::<CheckFailed>().is_some() {
                ExitCode::from(1)
            } else {
                ExitCode::from(2)
            }
        }
    }
}

/// Safety net for output written with `println!` (which panics on a failed write): a
/// broken pipe ends quietly with exit 0, another failure to print is an error with exit 2;
/// every other panic keeps the default report.
pub fn install_print_panic_hook() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if let Some(cause) = msg.strip_prefix("failed printing to stdout: ") {
            if cause.starts_with("Broken pipe") {
                std::process::exit(0);
            }
            let _ = writeln!(
                std::io::stderr(),
                "error: writing to standard output: {cause}"
            );
            std::process::exit(2);
        }
        default(info)
    }));
}
