//! The `ridesweep` binary: see `ridesweep --help`.

fn main() -> std::process::ExitCode {
    ridesweep::cli::main_entry()
}
