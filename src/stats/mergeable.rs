//! Statistics that shards and parts can compute apart and combine exactly (or to rounding):
//! moments (count, mean, variance, min, max) and counted events (exceedances). With
//! [`super::sketch::QuantileSketch`] for the quantiles, they are what a summary needs
//! without holding its column.

use serde::{Deserialize, Serialize};

use super::error::StatsResult;
use super::intervals::{proportion, IntervalMethod, Proportion};

/// Count, mean, sum of squared deviations, min and max of the finite values of a column
/// (Welford's update; Chan, Golub & LeVeque's pairwise combination for [`Moments::merge`]).
/// Non-finite values are counted in `excluded`, never added.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Moments {
    /// Finite values (count).
    pub n: u64,
    /// Their mean (the column's unit).
    pub mean: f64,
    /// Σ (x − mean)² (the unit squared).
    pub m2: f64,
    /// Smallest value (+∞ while empty; serialised as null).
    #[serde(with = "opt_inf")]
    pub min: f64,
    /// Largest value (−∞ while empty; serialised as null).
    #[serde(with = "opt_inf")]
    pub max: f64,
    /// Non-finite values seen (count).
    pub excluded: u64,
}

/// ±∞ as JSON null (JSON has no infinity), read back by the sign of the field's role.
mod opt_inf {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    pub fn serialize<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
        x.is_finite().then_some(*x).serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        // An empty aggregate's min and max are both null; `Moments::merge` and the
        // accessors look at `n` first, so NaN stands for "none" after a round trip.
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
    }
}

impl Default for Moments {
    fn default() -> Self {
        Moments {
            n: 0,
            mean: 0.0,
            m2: 0.0,
            min: f64::INFINITY,
            max: f64::NEG_INFINITY,
            excluded: 0,
        }
    }
}

impl Moments {
    /// Adds one value.
    pub fn add(&mut self, x: f64) {
        if !x.is_finite() {
            self.excluded += 1;
            return;
        }
        if self.n == 0 {
            self.min = x;
            self.max = x;
        } else {
            self.min = self.min.min(x);
            self.max = self.max.max(x);
        }
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
    }

    /// Combines with `o`: the moments of the union (to rounding: a few ulp of the mean and
    /// of m2, which the tests bound).
    pub fn merge(&mut self, o: &Moments) {
        self.excluded += o.excluded;
        if o.n == 0 {
            return;
        }
        if self.n == 0 {
            let excluded = self.excluded;
            *self = *o;
            self.excluded = excluded;
            return;
        }
        let (na, nb) = (self.n as f64, o.n as f64);
        let n = na + nb;
        let d = o.mean - self.mean;
        self.mean += d * nb / n;
        self.m2 += o.m2 + d * d * na * nb / n;
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
        self.n += o.n;
    }

    /// Sample variance (n − 1 in the denominator; None below 2 values), the unit squared.
    pub fn variance(&self) -> Option<f64> {
        (self.n >= 2).then(|| self.m2 / (self.n - 1) as f64)
    }

    /// Sample standard deviation, the column's unit.
    pub fn std_dev(&self) -> Option<f64> {
        self.variance().map(f64::sqrt)
    }
}

/// A counted event: trials (instances with a value), events among them, and instances
/// without a value (NaN: not a trial).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct EventCount {
    /// Instances that were trials (count).
    pub trials: u64,
    /// Trials in which the event happened (count).
    pub events: u64,
    /// Instances that were no trial (count).
    pub excluded: u64,
}

impl EventCount {
    /// Records one instance: `Some(happened)`, or `None` for no trial.
    pub fn add(&mut self, outcome: Option<bool>) {
        match outcome {
            Some(e) => {
                self.trials += 1;
                self.events += e as u64;
            }
            None => self.excluded += 1,
        }
    }

    /// Combines with `o` (exact: integer counts).
    pub fn merge(&mut self, o: &EventCount) {
        self.trials += o.trials;
        self.events += o.events;
        self.excluded += o.excluded;
    }

    /// The proportion and its interval at `level` (None without trials).
    pub fn proportion(
        &self,
        method: IntervalMethod,
        level: f64,
    ) -> StatsResult<Option<Proportion>> {
        if self.trials == 0 {
            return Ok(None);
        }
        proportion(self.events, self.trials, method, level).map(Some)
    }
}

/// Bins of [`ExactSum`]: 2⁶⁴ − … f64 exponents (−1074 … 971 for the lowest mantissa bit)
/// span 2046 bits, in 32-bit bins.
const SUM_BINS: usize = 64;
/// Bits per bin of [`ExactSum`].
const BIN_BITS: i32 = 32;

/// The exact sum of f64 values (a superaccumulator: every value's 53-bit mantissa added
/// into the 32-bit-aligned bin of its exponent, in i128), so that a sum merged from parts
/// in any order is the same number bit for bit, and so is the mean derived from it: the
/// mean of a run equals the mean of its shards merged. Holds 2⁴² values per bin before an
/// i128 could overflow (4·10¹²; far beyond any sweep). Non-finite values are not added
/// (the caller counts them).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ExactSum {
    /// Non-zero bins: (bin, value as a decimal string: JSON has no 128-bit integers).
    #[serde(with = "sum_bins")]
    bins: Vec<i128>,
}

mod sum_bins {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};
    pub fn serialize<S: Serializer>(b: &[i128], s: S) -> Result<S::Ok, S::Error> {
        let pairs: Vec<(usize, String)> = b
            .iter()
            .enumerate()
            .filter(|(_, v)| **v != 0)
            .map(|(k, v)| (k, v.to_string()))
            .collect();
        pairs.serialize(s)
    }
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<i128>, D::Error> {
        let pairs = Vec::<(usize, String)>::deserialize(d)?;
        let mut b = vec![0i128; super::SUM_BINS];
        for (k, v) in pairs {
            let slot = b
                .get_mut(k)
                .ok_or_else(|| serde::de::Error::custom(format!("sum bin {k} out of range")))?;
            *slot = v
                .parse()
                .map_err(|_| serde::de::Error::custom(format!("`{v}` is not an integer")))?;
        }
        Ok(b)
    }
}

impl Default for ExactSum {
    fn default() -> Self {
        ExactSum {
            bins: vec![0; SUM_BINS],
        }
    }
}

impl ExactSum {
    /// Adds a finite value (a non-finite one is ignored: count it apart).
    pub fn add(&mut self, x: f64) {
        if !x.is_finite() || x == 0.0 {
            return;
        }
        let bits = x.to_bits();
        let exp = ((bits >> 52) & 0x7ff) as i32;
        let frac = (bits & ((1u64 << 52) - 1)) as i128;
        // x = m · 2^(e − 1074) with m the integer mantissa, e ≥ 0.
        let (m, e) = if exp == 0 {
            (frac, 0)
        } else {
            (frac | (1i128 << 52), exp - 1)
        };
        let m = if x < 0.0 { -m } else { m };
        let (bin, shift) = ((e / BIN_BITS) as usize, e % BIN_BITS);
        self.bins[bin] += m << shift;
    }

    /// Adds `o`'s values (exact).
    pub fn merge(&mut self, o: &ExactSum) {
        for (a, b) in self.bins.iter_mut().zip(&o.bins) {
            *a += b;
        }
    }

    /// The sum as an f64: the bins are first carried into their unique form (every bin but
    /// the top in [0, 2³²); a negative sum is carried as its magnitude, so that no two
    /// large digits of opposite sign cancel in floating point), which depends only on the
    /// exact sum, then added from the top down; so equal exact sums give equal f64s
    /// (within an ulp or two of the exact value).
    pub fn value(&self) -> f64 {
        fn carry(b: &mut [i128]) {
            for k in 0..b.len() - 1 {
                let c = b[k] >> BIN_BITS;
                b[k] -= c << BIN_BITS;
                b[k + 1] += c;
            }
        }
        let mut b = self.bins.clone();
        carry(&mut b);
        let negative = b[SUM_BINS - 1] < 0;
        if negative {
            b.iter_mut().for_each(|x| *x = -*x);
            carry(&mut b);
        }
        let mut s = 0.0f64;
        for k in (0..SUM_BINS).rev() {
            if b[k] != 0 {
                // 2^scale in two halves: 2^−1074 alone is below f64's range as a factor.
                let scale = (k as i32) * BIN_BITS - 1074;
                let half = scale / 2;
                s += (b[k] as f64) * 2f64.powi(half) * 2f64.powi(scale - half);
            }
        }
        if negative {
            -s
        } else {
            s
        }
    }
}

#[cfg(test)]
mod exact_sum_tests {
    use super::ExactSum;

    #[test]
    fn order_does_not_change_the_sum() {
        let xs: Vec<f64> = (0..1000)
            .map(|i| ((i as f64) * 0.37).sin() * 10f64.powi(i % 7 - 3))
            .collect();
        let mut a = ExactSum::default();
        xs.iter().for_each(|&x| a.add(x));
        let (mut b, mut c) = (ExactSum::default(), ExactSum::default());
        xs.iter().rev().step_by(2).for_each(|&x| b.add(x));
        xs.iter().rev().skip(1).step_by(2).for_each(|&x| c.add(x));
        c.merge(&b);
        assert_eq!(a.value().to_bits(), c.value().to_bits());
        let naive: f64 = xs.iter().sum();
        assert!((a.value() - naive).abs() < 1e-9, "{} vs {naive}", a.value());
        assert_eq!(ExactSum::default().value(), 0.0);
        let mut one = ExactSum::default();
        one.add(-2.5e-310);
        one.add(1e300);
        one.add(-1e300);
        assert_eq!(one.value(), -2.5e-310);
    }
}
