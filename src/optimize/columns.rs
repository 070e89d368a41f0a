//! The metric an objective or constraint reads from an instance's metric row: a column of
//! `instances.csv`, or the largest of the four corners' columns (`max_travel.peak`: the
//! largest corner's peak suspension travel).

use crate::error::{Error, Result};
use crate::sim::metric_names;
use crate::sim::metrics::CORNER_QUANTITIES;

/// Where a metric's value comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    /// One column (index into [`metric_names`]).
    Direct(usize),
    /// The largest of four columns (the corners 1–4 of one quantity and statistic).
    CornerMax([usize; 4]),
}

/// The names a metric may have besides the metric columns: `max_{quantity}.{rms|peak}`.
pub fn corner_max_names() -> Vec<String> {
    CORNER_QUANTITIES
        .iter()
        .flat_map(|q| ["rms", "peak"].map(|s| format!("max_{q}.{s}")))
        .collect()
}

impl Column {
    /// Resolves `name`; an unknown one is an error naming `key` and the choices.
    pub fn resolve(key: &str, name: &str) -> Result<Column> {
        let names = metric_names();
        let find = |n: &str| names.iter().position(|m| m == n);
        if let Some(i) = find(name) {
            return Ok(Column::Direct(i));
        }
        if let Some((q, stat)) = name
            .strip_prefix("max_")
            .and_then(|rest| rest.split_once('.'))
        {
            if CORNER_QUANTITIES.contains(&q) && (stat == "rms" || stat == "peak") {
                let idx = [1, 2, 3, 4].map(|c| find(&format!("{q}_{c}.{stat}")));
                if let [Some(a), Some(b), Some(c), Some(d)] = idx {
                    return Ok(Column::CornerMax([a, b, c, d]));
                }
            }
        }
        Err(Error::param(
            key,
            format!(
                "unknown metric `{name}`: expected a column of instances.csv (e.g. seat.a_w, \
                 seat.vdv, travel_1.peak) or one of {}",
                corner_max_names().join(", ")
            ),
        ))
    }

    /// The value in metric row `m`.
    pub fn value(&self, m: &[f64]) -> f64 {
        match self {
            Column::Direct(i) => m[*i],
            Column::CornerMax(ix) => ix.iter().map(|&i| m[i]).fold(f64::NEG_INFINITY, f64::max),
        }
    }
}

/// Unit of a metric name (corner maxima as their columns).
pub fn unit_of(name: &str) -> &'static str {
    let base = name.strip_prefix("max_").map(|r| r.replacen('.', "_1.", 1));
    crate::sweep::units::metric_unit(base.as_deref().unwrap_or(name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corner_maxima_resolve() {
        let c = Column::resolve("k", "max_travel.peak").unwrap();
        let names = metric_names();
        let mut m = vec![0.0; names.len()];
        let i3 = names.iter().position(|n| n == "travel_3.peak").unwrap();
        m[i3] = 0.07;
        assert_eq!(c.value(&m), 0.07);
        assert!(Column::resolve("k", "seat.a_w").is_ok());
        let e = Column::resolve("optimize.objective.metric", "seat.aw")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("optimize.objective.metric") && e.contains("seat.aw"),
            "{e}"
        );
    }
}
