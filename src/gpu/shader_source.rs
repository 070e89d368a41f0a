//! The WGSL sources, embedded at build time, and the tiny preprocessor that composes them.
//!
//! Two directives, each on a line of its own:
//! - `#include "shared/NAME.wgsl"` splices that file in (once per composed shader: a second
//!   include of the same file is dropped, so shared pieces may include each other);
//! - `#generated NAME` splices the generated piece NAME (see [`super::codegen`]).
//!
//! Everything else passes through unchanged, so line-level errors from naga point at
//! recognisable text.

use crate::error::{Error, Result};

/// Every embedded WGSL file, by its path under `shaders/`.
pub const FILES: [(&str, &str); 12] = [
    ("iso_eval.wgsl", include_str!("../../shaders/iso_eval.wgsl")),
    (
        "road_synth.wgsl",
        include_str!("../../shaders/road_synth.wgsl"),
    ),
    (
        "integrate.wgsl",
        include_str!("../../shaders/integrate.wgsl"),
    ),
    (
        "probe_rng.wgsl",
        include_str!("../../shaders/probe_rng.wgsl"),
    ),
    (
        "probe_rhs.wgsl",
        include_str!("../../shaders/probe_rhs.wgsl"),
    ),
    ("fma_peak.wgsl", include_str!("../../shaders/fma_peak.wgsl")),
    (
        "shared/types.wgsl",
        include_str!("../../shaders/shared/types.wgsl"),
    ),
    (
        "shared/rng.wgsl",
        include_str!("../../shaders/shared/rng.wgsl"),
    ),
    (
        "shared/fixed_point.wgsl",
        include_str!("../../shaders/shared/fixed_point.wgsl"),
    ),
    (
        "shared/road_lookup.wgsl",
        include_str!("../../shaders/shared/road_lookup.wgsl"),
    ),
    (
        "shared/controller.wgsl",
        include_str!("../../shaders/shared/controller.wgsl"),
    ),
    (
        "shared/numerics.wgsl",
        include_str!("../../shaders/shared/numerics.wgsl"),
    ),
];

/// The stage files (entry points live there), for tests that compose every shader.
pub const STAGES: [&str; 6] = [
    "fma_peak.wgsl",
    "iso_eval.wgsl",
    "road_synth.wgsl",
    "integrate.wgsl",
    "probe_rng.wgsl",
    "probe_rhs.wgsl",
];

/// The text of an embedded file.
pub fn file(name: &str) -> Result<&'static str> {
    FILES
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| Error::Gpu(format!("no embedded shader file `{name}`")))
}

/// Composes stage `name`, splicing includes and the generated pieces `generated`
/// ((name, text) pairs).
pub fn compose(name: &str, generated: &[(&str, &str)]) -> Result<String> {
    let mut out = String::new();
    let mut seen = Vec::new();
    splice(name, generated, &mut seen, &mut out, 0)?;
    Ok(out)
}

fn splice(
    name: &str,
    generated: &[(&str, &str)],
    seen: &mut Vec<String>,
    out: &mut String,
    depth: usize,
) -> Result<()> {
    if depth > 8 {
        return Err(Error::Gpu(format!(
            "shader includes nest too deep at `{name}`"
        )));
    }
    if seen.iter().any(|s| s == name) {
        return Ok(());
    }
    seen.push(name.to_string());
    for line in file(name)?.lines() {
        let t = line.trim();
        if let Some(rest) = t.strip_prefix("#include") {
            let inc = rest.trim().trim_matches('"');
            out.push_str(&format!("// ---- {inc} ----\n"));
            splice(inc, generated, seen, out, depth + 1)?;
        } else if let Some(rest) = t.strip_prefix("#generated") {
            let key = rest.trim();
            let text = generated
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, t)| *t)
                .ok_or_else(|| {
                    Error::Gpu(format!(
                        "`{name}` wants generated piece `{key}`, none given"
                    ))
                })?;
            out.push_str(text);
            out.push('\n');
        } else {
            out.push_str(line);
            out.push('\n');
        }
    }
    Ok(())
}
