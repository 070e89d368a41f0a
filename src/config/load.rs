//! Reading and validating a configuration file. Every error names the file, the dotted
//! key and, where it can be found, the line.

use std::path::{Path, PathBuf};

use super::schema::{
    Config, ControllerConfig, ControllerKind, HarmonicPhase, ModelConfig, RoadConfig,
};
use crate::error::{Error, Result};

/// 1-based line of byte offset `pos` in `text`.
fn line_of(text: &str, pos: usize) -> usize {
    text[..pos.min(text.len())].matches('\n').count() + 1
}

/// End of the line holding byte offset `pos`.
fn line_end(text: &str, pos: usize) -> usize {
    let pos = pos.min(text.len());
    text[pos..].find('\n').map_or(text.len(), |i| pos + i)
}

/// The `[section]` (dotted) in force at byte offset `pos`: a header on that very line
/// counts (an error at `[vehicle]` concerns `vehicle`, not the section before it).
fn section_at(text: &str, pos: usize) -> String {
    let mut section = String::new();
    for line in text[..line_end(text, pos)].lines() {
        let t = line.trim();
        if t.starts_with('[') && t.ends_with(']') {
            section = t.trim_matches(|c| c == '[' || c == ']').trim().to_string();
        }
    }
    section
}

/// Line of `key` inside `[section]` (dotted key `section.key`), if the file spells it out.
pub fn key_line(text: &str, dotted: &str) -> Option<usize> {
    let (section, key) = match dotted.rfind('.') {
        Some(i) => (&dotted[..i], &dotted[i + 1..]),
        None => ("", dotted),
    };
    let key = key.split('[').next().unwrap_or(key);
    let mut current = String::new();
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') && t.ends_with(']') {
            current = t.trim_matches(|c| c == '[' || c == ']').trim().to_string();
        } else if current == section {
            if let Some((k, _)) = t.split_once('=') {
                if k.trim() == key {
                    return Some(i + 1);
                }
            }
        }
    }
    None
}

/// The dotted key a TOML error at byte offset `pos` of `text` concerns: the `key = …` of
/// its line (or of the assignment a multi-line value continues), in the `[section]` in
/// force there; a field named in the message (`missing field `x``) is appended.
fn key_at(text: &str, pos: usize, message: &str) -> String {
    let pos = pos.min(text.len());
    let section = section_at(text, pos);
    let join = |k: &str| match (section.is_empty(), k.is_empty()) {
        (true, _) => k.to_string(),
        (false, true) => section.clone(),
        (false, false) => format!("{section}.{k}"),
    };
    let missing = message
        .strip_prefix("missing field `")
        .and_then(|m| m.split('`').next());
    if let Some(field) = missing {
        return join(field);
    }
    // The nearest line at or before `pos` that assigns a key (not a section header).
    let upto = &text[..line_end(text, pos)];
    for line in upto.lines().rev() {
        let t = line.trim();
        if t.starts_with('[') && t.ends_with(']') {
            break;
        }
        if let Some((k, _)) = t.split_once('=') {
            let k = k.trim().trim_matches('"');
            if !k.is_empty() && !k.contains(['[', ',', '{', '"']) {
                return join(k);
            }
        }
    }
    section
}

/// A message that begins with its own dotted key (`sweep.params.speed.dist: unknown …`,
/// from the hand-written deserialisers, which name their key): that key and the rest, so
/// that the error says the key once, in the key's place, and finds its line from it.
fn embedded_key(message: &str) -> Option<(String, String)> {
    let (k, rest) = message.split_once(": ")?;
    let ok = k.contains('.')
        && k.starts_with(|c: char| c.is_ascii_alphabetic())
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || "._[]".contains(c));
    ok.then(|| (k.to_string(), rest.to_string()))
}

/// Line of dotted `key` in `text`, or of the nearest enclosing key that the file spells
/// out (`sweep.params.speed.dist` is on the line of `speed = { dist = … }`), or of its
/// `[table]` header.
fn key_or_parent_line(text: &str, key: &str) -> Option<usize> {
    let mut k = key;
    loop {
        if let Some(l) = key_line(text, k) {
            return Some(l);
        }
        if let Some(i) = text.lines().position(|l| {
            let t = l.trim();
            t == format!("[{k}]") || t == format!("[[{k}]]")
        }) {
            return Some(i + 1);
        }
        match k.rfind('.') {
            Some(i) => k = &k[..i],
            None => return None,
        }
    }
}

/// Maps a TOML error with a span in `text` to an [`Error::Config`] naming key and line
/// (also for the other TOML files ridesweep reads, e.g. `iso2631 --limits`).
pub fn toml_error(text: &str, file: &Path, e: toml::de::Error) -> Error {
    let message = e.message().trim().to_string();
    if text.trim().is_empty() {
        return Error::Config {
            file: file.to_path_buf(),
            key: String::new(),
            line: None,
            message: "the file is empty: a config needs the sections [model], [road], \
                      [controller] and [simulation], or a `base = \"…\"` to build on"
                .into(),
        };
    }
    let (mut line, mut key) = match e.span() {
        Some(span) => (
            Some(line_of(text, span.start)),
            key_at(text, span.start, &message),
        ),
        None => (None, String::new()),
    };
    let mut message = message;
    if let Some((k, rest)) = embedded_key(&message) {
        line = key_or_parent_line(text, &k).or(line);
        (key, message) = (k, rest);
    }
    Error::Config {
        file: file.to_path_buf(),
        key,
        line,
        message,
    }
}

/// `rel` read beside the file `file` names: beside the file itself, not beside a
/// symbolic link to it (a config reached through a link builds on its own neighbours).
/// A file that is no link keeps its path as given, so that messages name it as the user did.
fn beside(file: &Path, rel: &Path) -> PathBuf {
    let is_link = std::fs::symlink_metadata(file).is_ok_and(|m| m.file_type().is_symlink());
    let real = match is_link {
        true => std::fs::canonicalize(file).unwrap_or_else(|_| file.to_path_buf()),
        false => file.to_path_buf(),
    };
    real.parent().unwrap_or(Path::new(".")).join(rel)
}

/// How deep `base = "…"` chains may go (a cycle would otherwise never end).
const MAX_BASE_DEPTH: usize = 8;

/// The file and the files it builds on: `[(file, text, table)]`, the file itself first.
fn config_sources(text: &str, file: &Path) -> Result<Vec<(PathBuf, String, toml::Table)>> {
    let mut sources = Vec::new();
    let (mut path, mut text) = (file.to_path_buf(), text.to_string());
    loop {
        let table: toml::Table = toml::from_str(&text).map_err(|e| toml_error(&text, &path, e))?;
        let base = match table.get("base") {
            None => None,
            Some(toml::Value::String(b)) => Some(b.clone()),
            Some(_) => {
                return Err(Error::Config {
                    file: path.clone(),
                    key: "base".into(),
                    line: key_line(&text, "base"),
                    message: "must be a string: the path of the config this one builds on".into(),
                })
            }
        };
        sources.push((path.clone(), text, table));
        let Some(base) = base else { break };
        let next = beside(&path, Path::new(&base));
        let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
            (Ok(x), Ok(y)) => x == y,
            _ => a == b,
        };
        if let Some(k) = sources.iter().position(|(p, _, _)| same(p, &next)) {
            let chain: Vec<String> = sources[k..]
                .iter()
                .map(|(p, _, _)| p.display().to_string())
                .chain([next.display().to_string()])
                .collect();
            return Err(Error::Config {
                file: path.clone(),
                key: "base".into(),
                line: key_line(&sources.last().unwrap().1, "base"),
                message: format!("the `base` files form a cycle: {}", chain.join(" → ")),
            });
        }
        if sources.len() > MAX_BASE_DEPTH {
            return Err(Error::Config {
                file: path.clone(),
                key: "base".into(),
                line: key_line(&sources.last().unwrap().1, "base"),
                message: format!(
                    "more than {MAX_BASE_DEPTH} nested `base` files: flatten the chain"
                ),
            });
        }
        text = std::fs::read_to_string(&next).map_err(|e| Error::Config {
            file: path.clone(),
            key: "base".into(),
            line: key_line(&sources.last().unwrap().1, "base"),
            message: format!("cannot read `{}`: {e}", next.display()),
        })?;
        path = next;
    }
    Ok(sources)
}

/// Merges `over` into `under`: tables merge key by key, everything else is replaced.
fn merge_tables(under: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (under.get_mut(&k), v) {
            (Some(toml::Value::Table(u)), toml::Value::Table(o)) => merge_tables(u, o),
            (_, v) => {
                under.insert(k, v);
            }
        }
    }
}

/// Keys that say the same thing in two ways (the road's unevenness as `c` or as an ISO
/// 8608 `class`): a file that gives one replaces the other of the file it builds on.
const ALTERNATIVES: [(&str, &str, &str); 1] = [("road", "c", "class")];

/// Removes from `merged` (the bases so far) the alternatives of the keys `over` sets.
fn drop_replaced_alternatives(merged: &mut toml::Table, over: &toml::Table) {
    for (section, a, b) in ALTERNATIVES {
        let (Some(toml::Value::Table(o)), Some(toml::Value::Table(m))) =
            (over.get(section), merged.get_mut(section))
        else {
            continue;
        };
        for (set, other) in [(a, b), (b, a)] {
            if o.contains_key(set) && !o.contains_key(other) {
                m.remove(other);
            }
        }
    }
}

/// The file (of `sources`) and line where the dotted `key`, or a bare token, is spelt out.
fn locate(sources: &[(PathBuf, String, toml::Table)], key: &str) -> (PathBuf, Option<usize>) {
    for (path, text, _) in sources {
        if let Some(line) = key_line(text, key) {
            return (path.clone(), Some(line));
        }
        // A table the key names (`[vehicle]`, unknown): its header.
        if let Some(i) = text.lines().position(|l| {
            let t = l.trim();
            t == format!("[{key}]") || t == format!("[[{key}]]")
        }) {
            return (path.clone(), Some(i + 1));
        }
        if !key.contains('.') {
            if let Some(i) = text.lines().position(|l| {
                l.trim_start()
                    .split_once('=')
                    .is_some_and(|(k, _)| k.trim() == key)
            }) {
                return (path.clone(), Some(i + 1));
            }
        }
    }
    (sources[0].0.clone(), None)
}

/// [`locate`] for `key`, else for the nearest enclosing key a file spells out
/// (`sweep.params.speed.dist` is set on the line `speed = { dist = … }`).
fn locate_or_parent(
    sources: &[(PathBuf, String, toml::Table)],
    key: &str,
) -> (PathBuf, Option<usize>) {
    let mut k = key;
    loop {
        let found = locate(sources, k);
        if found.1.is_some() {
            return found;
        }
        match k.rfind('.') {
            Some(i) => k = &k[..i],
            None => return found,
        }
    }
}

/// Parses TOML text into a [`Config`] and validates it. `file` names the source in errors.
///
/// A config may build on another: `base = "paper.toml"` (a path relative to the file) at the
/// top takes every value from that file, and the file's own values replace them key by key
/// (tables merge, values and arrays are replaced). The studies use it so the paper's model
/// is written once.
pub fn parse_config(text: &str, file: &Path) -> Result<Config> {
    let sources = config_sources(text, file)?;
    let cfg: Config = if sources.len() == 1 {
        toml::from_str(text).map_err(|e| toml_error(text, file, e))?
    } else {
        let mut merged = toml::Table::new();
        for (_, _, table) in sources.iter().rev() {
            let mut table = table.clone();
            table.remove("base");
            drop_replaced_alternatives(&mut merged, &table);
            merge_tables(&mut merged, table);
        }
        // Parsed from its TOML text, not from the table, so that an error has a place
        // (a span) from which its dotted key follows; the key then leads to the file and
        // line that set it.
        let merged_text = toml::to_string(&toml::Value::Table(merged))
            .map_err(|e| Error::Other(format!("{}: {e}", file.display())))?;
        toml::from_str(&merged_text).map_err(|e: toml::de::Error| {
            let message = e.message().trim().to_string();
            let (key, message) = match embedded_key(&message) {
                Some(km) => km,
                None => match e.span() {
                    Some(span) => (key_at(&merged_text, span.start, &message), message),
                    None => (message.split('`').nth(1).unwrap_or("").to_string(), message),
                },
            };
            let (path, line) = locate_or_parent(&sources, &key);
            Error::Config {
                file: path,
                key,
                line,
                message,
            }
        })?
    };
    let mut cfg = cfg;
    if let Some(p) = cfg.road.profile.as_mut() {
        // A profile path is relative to the file that names it (like `base`).
        if p.is_relative() {
            let (declared_in, _) = locate(&sources, "road.profile");
            *p = beside(&declared_in, p);
        }
        // Absolute, so that run.json names the same file from any working folder (a
        // resume or merge run elsewhere); a missing file is reported where it is read.
        if let Ok(abs) = std::fs::canonicalize(&*p) {
            *p = abs;
        }
    }
    validate(&cfg).map_err(|e| match e {
        Error::InvalidParameter { key, message } => {
            let (path, line) = locate(&sources, &key);
            Error::Config {
                file: path,
                line,
                key,
                message,
            }
        }
        other => other,
    })?;
    Ok(cfg)
}

/// An error about a config key found after the config was loaded (the RK4 step limit of
/// `Scenario::new`, a sampled sweep point outside its domain): as an [`Error::Config`]
/// naming the file (`file` or the base that sets the key) and line. Other errors, and
/// keys of no config section, are returned unchanged.
pub fn in_config(file: &Path, e: Error) -> Error {
    let Error::InvalidParameter { key, message } = e else {
        return e;
    };
    const SECTIONS: [&str; 6] = [
        "model",
        "road",
        "controller",
        "simulation",
        "assessment",
        "sweep",
    ];
    let section = key.split(['.', '[']).next().unwrap_or("");
    let sources = std::fs::read_to_string(file)
        .ok()
        .and_then(|text| config_sources(&text, file).ok());
    match sources {
        Some(sources) if SECTIONS.contains(&section) => {
            let (path, line) = locate_or_parent(&sources, &key);
            Error::Config {
                file: path,
                key,
                line,
                message,
            }
        }
        _ => Error::InvalidParameter { key, message },
    }
}

/// Reads and validates a configuration file.
pub fn load_config(path: &Path) -> Result<Config> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse_config(&text, path)
}

fn finite(key: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::param(key, format!("{v} is not a finite number")))
    }
}

fn positive(key: &str, v: f64) -> Result<()> {
    finite(key, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(Error::param(key, format!("must be > 0, got {v}")))
    }
}

fn non_negative(key: &str, v: f64) -> Result<()> {
    finite(key, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(Error::param(key, format!("must be ≥ 0, got {v}")))
    }
}

fn each(key: &str, vs: &[f64], check: fn(&str, f64) -> Result<()>) -> Result<()> {
    for (i, &v) in vs.iter().enumerate() {
        check(&format!("{key}[{i}]"), v)?;
    }
    Ok(())
}

/// `[model.bump_stops]`: clearances inside the travel a road vehicle can have (0, 1] m,
/// rates and damping ≥ 0 with a stop that pushes (k1 > 0).
fn validate_bump_stops(b: &super::contact_schema::BumpStopsConfig) -> Result<()> {
    for (key, vs) in [
        ("model.bump_stops.jounce_clearance_m", &b.jounce_clearance_m),
        (
            "model.bump_stops.rebound_clearance_m",
            &b.rebound_clearance_m,
        ),
    ] {
        each(key, vs, positive)?;
        for (i, &v) in vs.iter().enumerate() {
            if v > 1.0 {
                return Err(Error::param(
                    &format!("{key}[{i}]"),
                    format!("{v} m is beyond the 1 m a suspension can travel"),
                ));
            }
        }
    }
    positive("model.bump_stops.k1_n_per_m", b.k1_n_per_m)?;
    non_negative("model.bump_stops.k3_n_per_m3", b.k3_n_per_m3)?;
    non_negative("model.bump_stops.c_n_s_per_m", b.c_n_s_per_m)
}

/// Checks every value for range and finiteness. Errors carry the dotted key.
pub fn validate(cfg: &Config) -> Result<()> {
    validate_model(&cfg.model)?;
    validate_road(&cfg.road)?;
    validate_controller(&cfg.controller)?;
    validate_assessment(cfg)?;
    validate_simulation(cfg)
}

/// The `[model]` table: masses, stiffnesses and lengths positive, dampings non-negative.
fn validate_model(m: &ModelConfig) -> Result<()> {
    for (k, v) in [
        ("model.m5", m.m5),
        ("model.i_theta", m.i_theta),
        ("model.i_alpha", m.i_alpha),
        ("model.m_seat", m.m_seat),
        ("model.k_seat", m.k_seat),
        ("model.k159", m.k159),
        ("model.a", m.a),
        ("model.b", m.b),
        ("model.c", m.c),
        ("model.d", m.d),
    ] {
        positive(k, v)?;
    }
    for (k, v) in [("model.b_seat", m.b_seat), ("model.b159", m.b159)] {
        non_negative(k, v)?;
    }
    finite("model.s_y", m.s_y)?;
    finite("model.s_a", m.s_a)?;
    each("model.m_wheel", &m.m_wheel, positive)?;
    each("model.k_susp", &m.k_susp, positive)?;
    each("model.k_tyre", &m.k_tyre, positive)?;
    each("model.b_susp", &m.b_susp, non_negative)?;
    each("model.b_tyre", &m.b_tyre, non_negative)?;
    each("model.m_body", &m.m_body, positive)?;
    each("model.k_body", &m.k_body, positive)?;
    each("model.b_body", &m.b_body, non_negative)?;
    if let Some(stops) = &m.bump_stops {
        validate_bump_stops(stops)?;
    }
    Ok(())
}

/// The `[road]` table: one of `c` and `class`, the spectrum's and the synthesis's parameters.
fn validate_road(r: &RoadConfig) -> Result<()> {
    match (r.c, &r.class) {
        (Some(_), Some(_)) => {
            return Err(Error::param(
                "road.c",
                "give either `c` or `class`, not both",
            ))
        }
        (None, None) => {
            return Err(Error::param(
                "road.c",
                "missing: give `c` (m³) or an ISO 8608 `class`",
            ))
        }
        (Some(c), None) => non_negative("road.c", c)?,
        (None, Some(class)) => {
            super::road_class::c_of_class(class, r.w)?;
        }
    }
    positive("road.w", r.w)?;
    finite("road.q", r.q)?;
    if !(0.0..1.0).contains(&r.q) {
        return Err(Error::param(
            "road.q",
            format!("must lie in [0, 1), got {}", r.q),
        ));
    }
    positive("road.l_min", r.l_min)?;
    positive("road.l_max", r.l_max)?;
    if r.l_min >= r.l_max {
        return Err(Error::param(
            "road.l_min",
            format!("must be below road.l_max ({} ≥ {})", r.l_min, r.l_max),
        ));
    }
    positive("road.l1", r.l1)?;
    if r.harmonics == 0 || r.harmonics > 2048 {
        return Err(Error::param(
            "road.harmonics",
            format!(
                "must lie in 1..=2048, got {} (the GPU synthesis loops over them, and \
                 llvmpipe cuts loops at 65 535 iterations)",
                r.harmonics
            ),
        ));
    }
    if r.samples_per_min_wavelength < 4 {
        return Err(Error::param(
            "road.samples_per_min_wavelength",
            format!(
                "must be ≥ 4 for the cubic interpolation to resolve L_m, got {}",
                r.samples_per_min_wavelength
            ),
        ));
    }
    if let HarmonicPhase::Fixed(p) = r.harmonic_phase {
        finite("road.harmonic_phase", p)?;
    }
    Ok(())
}

/// The `[controller]` table: gains, references, the time constant, the force limit.
fn validate_controller(c: &ControllerConfig) -> Result<()> {
    each("controller.gamma", &c.gamma, non_negative)?;
    each("controller.alpha", &c.alpha, non_negative)?;
    each("controller.x_ref", &c.x_ref, finite)?;
    each("controller.v_ref", &c.v_ref, finite)?;
    if c.kind == ControllerKind::SlidingMode || c.tau != 0.0 {
        positive("controller.tau", c.tau)?;
    }
    if let Some(f) = c.force_limit {
        positive("controller.force_limit", f)?;
    }
    Ok(())
}

/// The `[assessment]` table: the daily exposure and the limits (keys `assessment.limits.…`).
fn validate_assessment(cfg: &Config) -> Result<()> {
    positive(
        "assessment.daily_exposure_h",
        cfg.assessment.daily_exposure_h,
    )?;
    cfg.assessment.limits.validate().map_err(|e| match e {
        Error::InvalidParameter { key, message } => Error::InvalidParameter {
            key: key.replacen("iso2631.limits", "assessment.limits", 1),
            message,
        },
        other => other,
    })?;
    Ok(())
}

/// The `[simulation]` table, then the ranges of a road vehicle (`bounds`) and the step count.
fn validate_simulation(cfg: &Config) -> Result<()> {
    let s = &cfg.simulation;
    positive("simulation.duration_s", s.duration_s)?;
    positive("simulation.dt_s", s.dt_s)?;
    positive("simulation.speed_mps", s.speed_mps)?;
    non_negative("simulation.ramp_s", s.ramp_s)?;
    if let Some(t0) = s.metrics_start_s {
        non_negative("simulation.metrics_start_s", t0)?;
        if t0 >= s.duration_s {
            return Err(Error::param(
                "simulation.metrics_start_s",
                format!("{t0} s leaves no time before the end at {} s", s.duration_s),
            ));
        }
    }
    // Signs and finiteness above; the range of a road vehicle here.
    super::bounds::check(cfg)?;
    if s.duration_s / s.dt_s > 1e9 {
        return Err(Error::param(
            "simulation.duration_s",
            format!(
                "{} s at dt_s = {} s is {:.3e} steps, more than 1e9: refused",
                super::bounds::show(s.duration_s),
                super::bounds::show(s.dt_s),
                s.duration_s / s.dt_s
            ),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A key that a message names first is taken out of it; a number or prose is not.
    #[test]
    fn embedded_keys() {
        assert_eq!(
            embedded_key("sweep.params.speed.dist: unknown distribution `gauss`"),
            Some((
                "sweep.params.speed.dist".into(),
                "unknown distribution `gauss`".into()
            ))
        );
        assert_eq!(embedded_key("0.5: not a key"), None);
        assert_eq!(embedded_key("invalid type: string, expected f64"), None);
        assert_eq!(embedded_key("unknown field `x`, expected one of `a`"), None);
    }

    /// An error at a table header concerns that table, not the one before it.
    #[test]
    fn a_header_is_its_own_section() {
        let text = "[simulation]\ndt_s = 1\n[vehicle]\nmass = 1\n";
        let at = text.find("[vehicle]").unwrap() + 1;
        assert_eq!(key_at(text, at, "unknown field `vehicle`"), "vehicle");
        assert_eq!(
            key_at(text, text.find("dt_s").unwrap(), "x"),
            "simulation.dt_s"
        );
    }
}
