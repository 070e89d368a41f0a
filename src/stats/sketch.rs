//! A mergeable quantile sketch in bounded memory: DDSketch (Masson, Rim & Lee, VLDB 2019;
//! crate `sketches-ddsketch`), wrapped with this project's stated accuracy, its handling
//! of non-finite values and a serialised form that shards can carry.
//!
//! # Stated error
//!
//! For a probability q, [`QuantileSketch::quantile`] returns x̂ with
//! |x̂ − x₍ᵣ₎| ≤ [`RELATIVE_ERROR`] · |x₍ᵣ₎|, where x₍ᵣ₎ is the sample's order statistic of
//! 0-based rank r = ⌊q (n − 1)⌋ (the exact type-7 quantile of `stats::quantile` lies
//! between x₍ᵣ₎ and x₍ᵣ₊₁₎). It holds for every |x| ≥ [`MIN_MAGNITUDE`] (smaller
//! magnitudes are counted as exactly 0), and while the values of one sign span at most
//! γ^[`MAX_BINS`] ≈ 10³⁵ in ratio (γ = (1+α)/(1−α)); beyond that the lowest bins are
//! folded together and only the low quantiles lose accuracy. q = 0 and q = 1 are the exact
//! minimum and maximum. Memory: at most 2 × [`MAX_BINS`] 8-byte counts (≈ 128 kB), in
//! practice the ≈ 230 bins per decade the values occupy.
//!
//! Merging is exact: a sketch merged from parts is the sketch of the union (same bins, same
//! counts), so the stated error holds for merged sketches too.

use serde::{Deserialize, Serialize};
use sketches_ddsketch::{Config, DDSketch};

use super::error::{StatsError, StatsResult};

/// The relative accuracy α of every quantile (dimensionless: 0.005 = 0.5 %). Half a per
/// cent is below the spread of any metric across roads and keeps ≈ 230 bins per decade.
pub const RELATIVE_ERROR: f64 = 0.005;
/// Bins per sign before the lowest are folded (count). 8192 covers a ratio of ≈ 10³⁵.
pub const MAX_BINS: u32 = 8192;
/// Magnitudes below this are counted as 0 (in the metric's unit): far below any
/// acceleration, force or duration the sweep writes.
pub const MIN_MAGNITUDE: f64 = 1e-12;

/// How the error is stated in files people read (summary.csv, the report).
pub fn error_statement() -> String {
    format!(
        "DDSketch, relative error {} % of the order statistic of rank floor(q(n-1))",
        RELATIVE_ERROR * 100.0
    )
}

/// A mergeable quantile sketch of the finite values of one column; non-finite values are
/// counted apart ([`QuantileSketch::excluded`]), never added.
#[derive(Clone, Serialize, Deserialize)]
pub struct QuantileSketch {
    /// None until the first finite value (an empty DDSketch holds ±∞ as its min and max,
    /// which JSON cannot carry).
    sketch: Option<DDSketch>,
    /// Non-finite values seen (NaN, ±∞).
    excluded: u64,
}

impl Default for QuantileSketch {
    fn default() -> Self {
        Self::new()
    }
}

impl std::fmt::Debug for QuantileSketch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "QuantileSketch {{ count: {}, excluded: {} }}",
            self.count(),
            self.excluded
        )
    }
}

fn config() -> Config {
    Config::new(RELATIVE_ERROR, MAX_BINS, MIN_MAGNITUDE)
}

impl QuantileSketch {
    /// An empty sketch with the stated accuracy.
    pub fn new() -> Self {
        QuantileSketch {
            sketch: None,
            excluded: 0,
        }
    }

    /// Adds one value (a non-finite one is counted in `excluded`).
    pub fn add(&mut self, x: f64) {
        if x.is_finite() {
            self.sketch
                .get_or_insert_with(|| DDSketch::new(config()))
                .add(x);
        } else {
            self.excluded += 1;
        }
    }

    /// Finite values added (count).
    pub fn count(&self) -> u64 {
        self.sketch.as_ref().map_or(0, |s| s.count() as u64)
    }

    /// Non-finite values seen (count).
    pub fn excluded(&self) -> u64 {
        self.excluded
    }

    /// The q-quantile (q in [0, 1]) within the stated error; None when no finite value was
    /// added.
    pub fn quantile(&self, q: f64) -> StatsResult<Option<f64>> {
        if !(0.0..=1.0).contains(&q) {
            return Err(StatsError::Probability { p: q });
        }
        match &self.sketch {
            None => Ok(None),
            Some(s) => s.quantile(q).map_err(|e| StatsError::Merge {
                what: "quantile sketch",
                why: e.to_string(),
            }),
        }
    }

    /// Adds `other`'s values to this one: the result is the sketch of the union. Refused
    /// for a sketch of another accuracy (read from a file of another version).
    pub fn merge(&mut self, other: &QuantileSketch) -> StatsResult<()> {
        self.excluded += other.excluded;
        let Some(o) = &other.sketch else {
            return Ok(());
        };
        match &mut self.sketch {
            None => {
                if let Some(why) = foreign(o) {
                    return Err(StatsError::Merge {
                        what: "quantile sketch",
                        why,
                    });
                }
                self.sketch = Some(o.clone());
                Ok(())
            }
            Some(s) => s.merge(o).map_err(|_| StatsError::Merge {
                what: "quantile sketch",
                why: foreign(o).unwrap_or_else(|| "configurations differ".into()),
            }),
        }
    }

    /// The serialised form (JSON), for shards to carry. Every float is carried as its
    /// exact bit pattern (`"f64:<16 hex digits>"`): JSON's decimal floats do not always
    /// parse back to the same f64, and a sketch whose γ moved by one ulp could no longer be
    /// merged.
    pub fn to_json(&self) -> String {
        let v = serde_json::to_value(self).expect("a sketch of finite values serialises");
        serde_json::to_string(&floats_to_bits(v)).expect("a JSON value serialises")
    }

    /// Reads [`QuantileSketch::to_json`]'s form back; refused (with the reason) when it is
    /// not a sketch or was made with another accuracy.
    pub fn from_json(text: &str) -> StatsResult<Self> {
        let bad = |why: String| StatsError::Merge {
            what: "quantile sketch",
            why,
        };
        let v: serde_json::Value =
            serde_json::from_str(text).map_err(|e| bad(format!("not JSON: {e}")))?;
        let v = bits_to_floats(v).map_err(bad)?;
        let s: QuantileSketch =
            serde_json::from_value(v).map_err(|e| bad(format!("not a sketch: {e}")))?;
        if let Some(why) = s.sketch.as_ref().and_then(foreign) {
            return Err(bad(why));
        }
        Ok(s)
    }
}

const BITS_TAG: &str = "f64:";

/// Every float of `v` as its exact bit pattern (`"f64:<hex>"`), for JSON that must read back bit for bit.
pub fn floats_to_bits(v: serde_json::Value) -> serde_json::Value {
    use serde_json::Value;
    match v {
        Value::Number(n) if n.is_f64() => {
            let x = n.as_f64().expect("is_f64");
            Value::String(format!("{BITS_TAG}{:016x}", x.to_bits()))
        }
        Value::Array(a) => Value::Array(a.into_iter().map(floats_to_bits).collect()),
        Value::Object(o) => {
            Value::Object(o.into_iter().map(|(k, v)| (k, floats_to_bits(v))).collect())
        }
        v => v,
    }
}

/// [`floats_to_bits`] undone.
pub fn bits_to_floats(v: serde_json::Value) -> Result<serde_json::Value, String> {
    use serde_json::Value;
    Ok(match v {
        Value::String(s) if s.starts_with(BITS_TAG) => {
            let bits = u64::from_str_radix(&s[BITS_TAG.len()..], 16)
                .map_err(|_| format!("`{s}` is not a float's bit pattern"))?;
            let x = f64::from_bits(bits);
            Value::Number(
                serde_json::Number::from_f64(x).ok_or_else(|| format!("`{s}` is not finite"))?,
            )
        }
        Value::Array(a) => Value::Array(
            a.into_iter()
                .map(bits_to_floats)
                .collect::<Result<_, _>>()?,
        ),
        Value::Object(o) => Value::Object(
            o.into_iter()
                .map(|(k, v)| bits_to_floats(v).map(|v| (k, v)))
                .collect::<Result<_, _>>()?,
        ),
        v => v,
    })
}

/// Why a sketch's configuration is not this version's, if it is not.
fn foreign(s: &DDSketch) -> Option<String> {
    // The crate keeps the configuration private; compare by merging into an empty sketch
    // of ours, which the crate refuses exactly when the configurations differ.
    let mut probe = DDSketch::new(config());
    probe.merge(s).err().map(|_| {
        format!(
            "made with another accuracy than this version's ({})",
            error_statement()
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_sketch_round_trips_and_says_none() {
        let s = QuantileSketch::new();
        let t = QuantileSketch::from_json(&s.to_json()).unwrap();
        assert_eq!(t.quantile(0.5).unwrap(), None);
        assert!(matches!(
            s.quantile(1.5),
            Err(StatsError::Probability { .. })
        ));
    }
}
