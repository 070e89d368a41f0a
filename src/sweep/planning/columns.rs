//! Which metric columns a run's table keeps (`[sweep.output] columns`), and which columns
//! the rest of the run reads (exceedances, sensitivities, the report), so that a selection
//! that drops one of those is refused before anything runs.
//!
//! A [`Layout`] is the resolved selection: the kept metric columns by their index in
//! [`crate::sim::metric_names`] order (the table always writes them in that order, after
//! the identity and parameter columns of [`crate::sweep::tables::table::LEAD_COLUMNS`]).

use std::sync::Arc;

use crate::config::Config;
use crate::error::{Error, Result};
use crate::sim::metric_names;
use crate::sweep::config::{ColumnSelection, SweepConfig};

/// The metric columns of a table, in `metric_names` order.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// Kept metric columns: their index in `metric_names()`, ascending.
    kept: Vec<usize>,
    /// For every metric column, its position among the kept ones (`u32::MAX`: dropped).
    pos: Vec<u32>,
}

impl Layout {
    /// Every metric column.
    pub fn all() -> Arc<Layout> {
        Arc::new(Self::of_indices((0..crate::sim::metric_count()).collect()))
    }

    /// The layout keeping the metric columns `kept` (indices into `metric_names()`; sorted
    /// and deduplicated here).
    pub fn of_indices(mut kept: Vec<usize>) -> Layout {
        kept.sort_unstable();
        kept.dedup();
        let mut pos = vec![u32::MAX; crate::sim::metric_count()];
        for (j, &k) in kept.iter().enumerate() {
            pos[k] = j as u32;
        }
        Layout { kept, pos }
    }

    /// The layout of the metric columns named `names` (a table's header after its lead
    /// columns); `Err(name)` for a name that is not a metric column or out of order.
    pub fn of_names(names: &[&str]) -> std::result::Result<Layout, String> {
        let all = metric_names();
        let mut kept = Vec::with_capacity(names.len());
        for n in names {
            match all.iter().position(|m| m == n) {
                Some(k) if kept.last().is_none_or(|&l| k > l) => kept.push(k),
                Some(_) => return Err(format!("`{n}` is out of this version's column order")),
                None => return Err(format!("`{n}` is not a metric column of this version")),
            }
        }
        Ok(Self::of_indices(kept))
    }

    /// Kept metric columns (indices into `metric_names()`).
    pub fn kept(&self) -> &[usize] {
        &self.kept
    }

    /// Position of metric `k` among the kept columns, if kept.
    pub fn position(&self, k: usize) -> Option<usize> {
        match self.pos.get(k) {
            Some(&p) if p != u32::MAX => Some(p as usize),
            _ => None,
        }
    }

    /// Whether every metric column is kept.
    pub fn is_all(&self) -> bool {
        self.kept.len() == self.pos.len()
    }

    /// The kept columns' names.
    pub fn names(&self) -> Vec<String> {
        let all = metric_names();
        self.kept.iter().map(|&k| all[k].clone()).collect()
    }

    /// The columns of `self` also in `other` (a projection of a table to what a reader
    /// needs).
    pub fn intersect(&self, other: &Layout) -> Layout {
        Self::of_indices(
            self.kept
                .iter()
                .copied()
                .filter(|&k| other.position(k).is_some())
                .collect(),
        )
    }
}

/// Whether `name` matches `pattern`, where `*` stands for any run of characters (the only
/// wildcard: column names hold no other special character).
fn matches(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !name.starts_with(first) || name.len() < first.len() + last.len() || !name.ends_with(last) {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for p in &parts[1..parts.len() - 1] {
        match rest.find(p) {
            Some(i) => rest = &rest[i + p.len()..],
            None => return false,
        }
    }
    true
}

/// The columns `sw` reads besides its table's own: (the key that reads it, metric name).
pub fn required(cfg: &Config, sw: &SweepConfig) -> Vec<(String, String)> {
    let mut out: Vec<(String, String)> = Vec::new();
    let mut need = |key: &str, m: String| out.push((key.to_string(), m));
    let e = &sw.exceedance;
    if e.comfort_a_w.is_some() {
        need("sweep.exceedance.comfort_a_w", "seat.a_w".into());
    }
    if e.health_zone {
        need("sweep.exceedance.health_zone", "seat.health_zone".into());
    }
    if !e.fdp_hours.is_empty() {
        for seg in crate::sim::metrics::segment_channels() {
            need("sweep.exceedance.fdp_hours", format!("{seg}.fdp_hours"));
        }
    }
    // The EU Directive's EAV/ELV probabilities are always counted.
    need(
        "sweep.exceedance (EU A(8) action and limit values)",
        "seat.a8".into(),
    );
    if e.actuator_force.or(cfg.controller.force_limit).is_some() {
        for c in 1..=4 {
            need(
                "sweep.exceedance.actuator_force",
                format!("actuator_force_{c}.peak"),
            );
        }
    }
    if e.travel.is_some() {
        for c in 1..=4 {
            need("sweep.exceedance.travel", format!("travel_{c}.peak"));
        }
    }
    for (k, x) in e.extra.iter().enumerate() {
        need(&format!("sweep.exceedance.extra[{k}]"), x.metric.clone());
    }
    for m in &sw.sensitivity.outputs {
        need("sweep.sensitivity.outputs", m.clone());
    }
    for m in &sw.report.metrics {
        need("sweep.report.metrics", m.clone());
    }
    if sw.params.0.contains_key("c") || sw.params.0.contains_key("class") {
        // The report's IRI section (C swept).
        for m in crate::sim::metrics::ROAD_COLUMNS {
            need("sweep.params.c (the report's IRI section)", m.to_string());
        }
    }
    if sw.report.paper {
        for seg in crate::sim::metrics::segment_channels() {
            for b in crate::sim::metrics::BAND_LABELS {
                need("sweep.report.paper", format!("{seg}.band_{b}"));
            }
            need("sweep.report.paper", format!("{seg}.fdp_hours"));
        }
    }
    out
}

/// The layout `sw` asks for: every column, or those its `columns` list matches. Refused,
/// naming `sweep.output.columns`: a name or glob that matches no metric column, and a
/// selection that drops a column another key reads (naming that key).
pub fn layout(cfg: &Config, sw: &SweepConfig) -> Result<Arc<Layout>> {
    let ColumnSelection::Some(patterns) = &sw.output.columns else {
        return Ok(Layout::all());
    };
    const KEY: &str = "sweep.output.columns";
    if patterns.is_empty() {
        return Err(Error::param(
            KEY,
            "an empty list keeps no metric column; name the columns to keep (e.g. \
             [\"seat.*\"]) or write \"all\"",
        ));
    }
    let names = metric_names();
    let mut kept = Vec::new();
    for p in patterns {
        let hit: Vec<usize> = (0..names.len())
            .filter(|&k| matches(p, &names[k]))
            .collect();
        if hit.is_empty() {
            return Err(Error::param(
                KEY,
                format!(
                    "`{p}` matches no metric column (names as in instances.csv's header, \
                     e.g. seat.a_w, pelvis.fdp_hours; `*` matches any run of characters, \
                     e.g. \"seat.*\")"
                ),
            ));
        }
        kept.extend(hit);
    }
    let l = Layout::of_indices(kept);
    let dropped = dropped_required(cfg, sw, &l);
    if !dropped.is_empty() {
        return Err(Error::param(KEY, dropped_message(&dropped, &l)));
    }
    Ok(Arc::new(l))
}

/// The required columns ([`required`]) that layout `l` drops: (key that reads it, name),
/// every one, so that one message can name them all.
fn dropped_required(cfg: &Config, sw: &SweepConfig, l: &Layout) -> Vec<(String, String)> {
    let names = metric_names();
    let mut out: Vec<(String, String)> = Vec::new();
    for (key, m) in required(cfg, sw) {
        // An unknown name is refused where it is set.
        let Some(k) = names.iter().position(|n| *n == m) else {
            continue;
        };
        if l.position(k).is_none() && !out.iter().any(|(_, n)| *n == m) {
            out.push((key, m));
        }
    }
    out
}

/// Globs that could keep `name`: itself, `*.TAIL` (every segment's), `HEAD-with-digits-
/// starred.TAIL` (every corner's), `*.TAIL-less-its-number*` (every band).
fn candidate_globs(name: &str) -> Vec<String> {
    let mut c = vec![name.to_string()];
    if let Some((head, tail)) = name.split_once('.') {
        c.push(format!("*.{tail}"));
        let starred: String = head
            .split(|ch: char| ch.is_ascii_digit())
            .collect::<Vec<_>>()
            .join("*");
        if starred != head {
            c.push(format!("{}.{tail}", starred.replace("**", "*")));
        }
        let stem = tail.trim_end_matches(|ch: char| ch.is_ascii_digit() || ch == '.');
        if stem != tail && !stem.is_empty() {
            c.push(format!("*.{stem}*"));
        }
    }
    c
}

/// Few globs that keep every name of `missing` (greedy: for the first name left, its
/// candidate covering the most).
fn covering_globs(missing: &[&str], l: &Layout) -> Vec<String> {
    let names = metric_names();
    let harmless = |k: usize| missing.contains(&names[k].as_str()) || l.position(k).is_some();
    let mut left: Vec<&str> = missing.to_vec();
    let mut globs = Vec::new();
    while let Some(first) = left.first().copied() {
        // The first name's candidates all match it (its own name among them), so each
        // round keeps at least that name: the loop ends.
        // A glob may keep a few columns besides (`*.fdp_hours` also keeps the floor's and
        // the body's): at most half as many as the dropped ones it keeps, so that `*.peak`
        // is not offered for four travel peaks.
        let covered = |g: &str| left.iter().filter(|n| matches(g, n)).count();
        let extra = |g: &str| {
            (0..names.len())
                .filter(|&k| matches(g, &names[k]) && !harmless(k))
                .count()
        };
        let best = candidate_globs(first)
            .into_iter()
            .filter(|g| 2 * extra(g) <= covered(g))
            .max_by_key(|g| covered(g))
            .unwrap_or_else(|| first.to_string());
        left.retain(|n| *n != first && !matches(&best, n));
        globs.push(best);
    }
    globs
}

/// One message naming every dropped column, the keys that read them, and the globs to add.
fn dropped_message(dropped: &[(String, String)], l: &Layout) -> String {
    let mut keys: Vec<&str> = Vec::new();
    for (k, _) in dropped {
        if !keys.contains(&k.as_str()) {
            keys.push(k);
        }
    }
    let per_key: Vec<String> = keys
        .iter()
        .map(|k| {
            let cols: Vec<&str> = dropped
                .iter()
                .filter(|(key, _)| key == k)
                .map(|(_, m)| m.as_str())
                .collect();
            let cols: Vec<String> = cols.iter().map(|c| format!("`{c}`")).collect();
            format!("{} (read by {k})", cols.join(", "))
        })
        .collect();
    let missing: Vec<&str> = dropped.iter().map(|(_, m)| m.as_str()).collect();
    let globs: Vec<String> = covering_globs(&missing, l)
        .iter()
        .map(|g| format!("\"{g}\""))
        .collect();
    format!(
        "drops {}: {} column{} that other keys read; keep them (add {}) or change those keys",
        per_key.join("; "),
        dropped.len(),
        if dropped.len() == 1 { "" } else { "s" },
        globs.join(", ")
    )
}

/// The metric columns beyond the validity columns that the report's comparison with a
/// companion run (`[sweep.report] compare_with`) tabulates, where the table keeps them.
pub const COMPANION_COLUMNS: [&str; 2] = ["seat.a_w", "seat.hours_to_eav"];

/// The metric columns the statistics and the report read of a table with layout `table`:
/// the required columns of [`required`] that it keeps.

pub fn needed(cfg: &Config, sw: &SweepConfig, table: &Layout) -> Layout {
    let names = metric_names();
    // The report's validity section reads the regime columns where the table keeps them
    // (never required: a table of `seat.*` alone is still a valid run).
    let validity = crate::sim::regime::VALIDITY_COLUMNS.map(String::from);
    // The comparison with a companion run reads its columns likewise.
    let companion = sw
        .report
        .compare_with
        .as_ref()
        .map(|_| COMPANION_COLUMNS.map(String::from))
        .into_iter()
        .flatten();
    let want: Vec<usize> = required(cfg, sw)
        .into_iter()
        .map(|(_, m)| m)
        .chain(validity)
        .chain(companion)
        .filter_map(|m| names.iter().position(|n| *n == m))
        .collect();
    table.intersect(&Layout::of_indices(want))
}

#[cfg(test)]
mod tests {
    use super::matches;

    #[test]
    fn globs_match_prefixes_and_inner_runs() {
        assert!(matches("seat.*", "seat.a_w"));
        assert!(!matches("seat.*", "head.a_w"));
        assert!(matches("*.fdp_hours", "pelvis.fdp_hours"));
        assert!(matches("travel_*.p*k", "travel_3.peak"));
        assert!(!matches("travel_*.p*k", "travel_3.rms"));
        assert!(matches("seat.a_w", "seat.a_w"));
        assert!(!matches("seat.a_w", "seat.a_wx"));
    }
}
