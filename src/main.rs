//! The `ridesweep` binary: see `ridesweep --help`.

fn main() -> std::process::ExitCode {
    // Mesa's drivers print "error: XDG_RUNTIME_DIR is invalid or not set" while probing on
    // headless machines; it is harmless but reads like a failure of ours. Give them a
    // directory when none is set (before any thread exists, so setting it is sound).
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        std::env::set_var("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    ridesweep::cli::main_entry()
}
