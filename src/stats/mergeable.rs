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
