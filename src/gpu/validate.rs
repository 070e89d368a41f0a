//! naga parse and validation of composed WGSL, without a device: used before pipeline
//! creation (for messages that name the line) and by the structure tests.

use crate::error::{Error, Result};

/// Parses and validates `source`; returns the module and its validation info.
pub fn validate_wgsl(label: &str, source: &str) -> Result<(naga::Module, naga::valid::ModuleInfo)> {
    let module = naga::front::wgsl::parse_str(source).map_err(|e| {
        Error::Gpu(format!(
            "{label}: WGSL parse error: {}",
            e.emit_to_string(source)
        ))
    })?;
    let info = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::empty(),
    )
    .validate(&module)
    .map_err(|e| {
        Error::Gpu(format!(
            "{label}: WGSL validation error: {}",
            e.emit_to_string(source)
        ))
    })?;
    Ok((module, info))
}
