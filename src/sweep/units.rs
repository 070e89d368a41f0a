//! What a reader needs to read a metric: its unit, whether it is a category (and the
//! categories' names), and how an FDP allowance beyond the boundary table is shown.

use crate::iso2631::assess::COMFORT_LABELS;

/// Names of the health-zone categories (`seat.health_zone` = 0, 1, 2).
pub const HEALTH_ZONE_LABELS: [&str; 3] = [
    "below the caution zone",
    "inside the caution zone",
    "above the caution zone",
];

/// The unit of metric column `name` (see [`crate::sim::metric_names`]); `-` for a ratio
/// and `category` for a categorical column. A paired difference `m: s − s0` has m's unit.
pub fn metric_unit(name: &str) -> &'static str {
    let name = name.split(": ").next().unwrap_or(name);
    if categories(name).is_some() {
        return "category";
    }
    // A band label may hold a decimal point itself (`seat.band_1.25`).
    if name.contains(".band_") {
        return "m/s²";
    }
    let (head, last) = name.rsplit_once('.').unwrap_or(("", name));
    if let Some(unit) = regime_unit(head, last) {
        return unit;
    }
    if head.starts_with("travel_") {
        return "m";
    }
    if head.starts_with("tyre_force_") || head.starts_with("actuator_force_") {
        return "N";
    }
    match last {
        "rms" | "a_w" | "mtvv" | "peak" => "m/s²",
        "vdv" => "m/s^1.75",
        "msdv" => "m/s^1.5",
        "crest_factor" | "fdp_ratio_24h" => "-",
        "fdp_hours" => "h",
        "motion_sickness_pct" | "seat_pct" | "seat_vdv_pct" => "%",
        "a8" => "m/s²",
        "vdv_exp" => "m/s^1.75",
        "hours_to_eav" | "hours_to_elv" => "h",
        "iri_left" | "iri_right" => "m/km",
        b if b.starts_with("band_") => "m/s²",
        _ => "",
    }
}

/// The units of the regime columns (`sim::regime`), if `head.last` is one.
fn regime_unit(head: &str, last: &str) -> Option<&'static str> {
    let unit = match (head, last) {
        (h, _) if h.starts_with("tyre_load_") => "N",
        (h, "dlc") if h.starts_with("tyre_force_") => "-",
        (h, "share") if h.starts_with("airborne_") || h.starts_with("stop_") => "-",
        (h, "liftoffs") if h.starts_with("airborne_") => "count",
        (h, "longest_s") if h.starts_with("airborne_") => "s",
        (h, "peak_force") if h.starts_with("stop_") => "N",
        ("regime", "dlc_max" | "airborne_share_max" | "stop_share_max") => "-",
        ("regime", "liftoffs_max") => "count",
        ("regime", "longest_airborne_s") => "s",
        ("regime", "min_tyre_load" | "stop_peak_force") => "N",
        _ => return None,
    };
    Some(unit)
}

/// Which form of the Directive 2002/44/EC exposure reaches a value first
/// (`seat.eav_form`, `seat.elv_form`: 0 the A(8) form, 1 the VDV form).
pub const GOVERNING_FORM_LABELS: [&str; 2] = ["A(8) governs", "VDV governs"];

/// The category names of a categorical metric column (index = value), if it is one.
pub fn categories(name: &str) -> Option<&'static [&'static str]> {
    match name {
        "seat.comfort_index" => Some(&COMFORT_LABELS),
        "seat.health_zone" => Some(&HEALTH_ZONE_LABELS),
        "seat.eav_form" | "seat.elv_form" => Some(&GOVERNING_FORM_LABELS),
        "regime.code" => Some(&crate::sim::regime::REGIME_LABELS),
        _ => None,
    }
}

/// Counts per category of a categorical column's values (non-finite or out-of-range
/// values are not counted), as `name n` pairs in category order, e.g.
/// `not uncomfortable 12, a little uncomfortable 3`.
pub fn category_counts(labels: &[&str], values: impl Iterator<Item = f64>) -> String {
    let mut counts = vec![0u64; labels.len()];
    for v in values.filter(|v| v.is_finite() && *v >= 0.0) {
        if let Some(c) = counts.get_mut(v.round() as usize) {
            *c += 1;
        }
    }
    labels
        .iter()
        .zip(&counts)
        .filter(|(_, &n)| n > 0)
        .map(|(l, n)| format!("{l} {n}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The longest exposure of the FDP boundary table, h: an allowance at it means "at least
/// this long" (the table ends there), shown as `> 24 h`, not as 24.00.
pub const FDP_TABLE_TOP_H: f64 = 24.0;

/// Whether `name` is an FDP allowance column (`….fdp_hours`).
pub fn is_fdp_hours(name: &str) -> bool {
    name.ends_with(".fdp_hours")
}

/// A count with its noun, singular or plural: `1 scenario`, `3 scenarios`.
pub fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}

/// Smallest Saltelli base size n whose Sobol' indices the report presents without a flag
/// (below it the estimators' scatter is of the order of the indices themselves).
pub const MIN_SOBOL_BASE: u64 = 64;

/// The name a value has in the config (its serde name, e.g. `sliding_mode`, `wilson`),
/// so that outputs spell settings as the user wrote them, not as Rust's `Debug` does.
pub fn config_name<T: serde::Serialize>(v: &T) -> String {
    match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(other) => other.to_string(),
        Err(_) => String::new(),
    }
}

/// An exceedance event's name as a reader sees it: its threshold with the unit of the
/// quantity compared (`seat.a_w > 0.315` → `seat.a_w > 0.315 m/s²`, `max travel peak >
/// 0.1` → `… > 0.1 m`). Names without a numeric threshold, or of a category or a
/// dimensionless quantity, are returned unchanged.
pub fn event_label(name: &str) -> String {
    for op in [" > ", " < ", " ≥ ", " ≤ "] {
        let Some((lhs, rhs)) = name.split_once(op) else {
            continue;
        };
        let (num, rest) = rhs.split_once(' ').unwrap_or((rhs, ""));
        if num.parse::<f64>().is_err() {
            return name.to_string();
        }
        let quantity = lhs.rsplit(' ').find(|w| w.contains('.') || w.contains('_'));
        let unit = if lhs.contains("actuator_force") {
            "N"
        } else if lhs.contains("travel") {
            "m"
        } else {
            quantity.map(metric_unit).unwrap_or("")
        };
        if matches!(unit, "" | "-" | "category") {
            return name.to_string();
        }
        let sep = if rest.is_empty() { "" } else { " " };
        return format!("{lhs}{op}{num} {unit}{sep}{rest}");
    }
    name.to_string()
}

/// A per-corner or per-segment triple (Γ, α) for a message: one number when the three
/// are equal (`3.228e5 1/s, all three`), else the list, each to 4 significant digits.
pub fn triple(v: &[f64; 3], unit: &str) -> String {
    use crate::sweep::number::fmt;
    if v[0] == v[1] && v[1] == v[2] {
        format!("{} {unit}, all three", fmt(v[0]))
    } else {
        format!("[{}, {}, {}] {unit}", fmt(v[0]), fmt(v[1]), fmt(v[2]))
    }
}

/// A column header with its unit in the report's convention, `name (unit)`; a
/// dimensionless quantity is marked `(-)`, as `summary.csv`'s unit column marks it.
pub fn with_unit(name: &str, unit: &str) -> String {
    format!("{name} ({})", if unit.is_empty() { "-" } else { unit })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every column a sweep writes names its unit (or is a category), so that no number
    /// in summary.csv or a report table goes out without one.
    #[test]
    fn every_metric_column_has_a_unit() {
        for name in crate::sim::metric_names() {
            assert_ne!(metric_unit(&name), "", "{name} has no unit");
        }
    }

    /// Thresholds carry the compared quantity's unit; categories and ratios stay bare.
    #[test]
    fn event_thresholds_carry_units() {
        assert_eq!(event_label("seat.a_w > 0.315"), "seat.a_w > 0.315 m/s²");
        assert_eq!(
            event_label("seat.a8 > 0.5 (EU EAV)"),
            "seat.a8 > 0.5 m/s² (EU EAV)"
        );
        assert_eq!(event_label("head.fdp_hours < 8"), "head.fdp_hours < 8 h");
        assert_eq!(
            event_label("max actuator_force peak ≥ 3000"),
            "max actuator_force peak ≥ 3000 N"
        );
        assert_eq!(
            event_label("max travel peak > 0.1"),
            "max travel peak > 0.1 m"
        );
        assert_eq!(
            event_label("seat.health_zone ≥ 1 (caution zone reached)"),
            "seat.health_zone ≥ 1 (caution zone reached)"
        );
        assert_eq!(
            event_label("pelvis.fdp_ratio_24h > 1"),
            "pelvis.fdp_ratio_24h > 1"
        );
    }
}
