//! The mergeable statistics of a set of instances, per scenario: for every kept metric
//! column its count, non-finite values, moments, exact sum, quantile sketch (and counts
//! per category for a category column), and every exceedance event's counts. The runner
//! keeps them per part (`parts/part-NNNNNN.agg.json`, beside the part's rows), a finished
//! folder as the merge of its parts (`aggregates.json`), and `merge` combines the shards'
//! without reading a row. Files carry every float as its exact bit pattern
//! (`stats::sketch::floats_to_bits`), so a merge reads back the numbers that were written.

use serde::{Deserialize, Serialize};

use super::summary::{events, Event, Exceedance, MetricRow, MetricSummary};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::sim::metric_names_cached;
use crate::stats::mergeable::{EventCount, ExactSum, Moments};
use crate::stats::sketch::{bits_to_floats, floats_to_bits, QuantileSketch};
use crate::sweep::config::SweepConfig;
use crate::sweep::planning::columns::Layout;
use crate::sweep::planning::plan::Plan;
use crate::sweep::units;

/// A folder's aggregates file.
pub const AGG_FILE: &str = "aggregates.json";

/// One metric column of one scenario.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ColumnAggregate {
    /// Count, mean (Welford), m2, min, max of the finite values; non-finite ones counted.
    pub moments: Moments,
    /// The exact sum of the finite values (the mean in files is this over n: the same
    /// bits however the instances were split into parts and shards).
    pub sum: ExactSum,
    /// Quantile sketch of the finite values.
    pub sketch: QuantileSketch,
    /// For a category column: finite values per category (index = rounded value, as
    /// summary.csv counts them); empty otherwise.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub categories: Vec<u64>,
}

impl ColumnAggregate {
    fn new(categories: usize) -> Self {
        ColumnAggregate {
            categories: vec![0; categories],
            ..Default::default()
        }
    }

    /// Adds one value (a non-finite one is counted, not added).
    pub fn add(&mut self, v: f64) {
        self.moments.add(v);
        self.sketch.add(v);
        if v.is_finite() {
            self.sum.add(v);
            // `round() as usize` saturates below 0, as summary.csv's category count does.
            if let Some(c) = self.categories.get_mut(v.round() as usize) {
                *c += 1;
            }
        }
    }

    fn merge(&mut self, o: &ColumnAggregate) -> Result<()> {
        self.moments.merge(&o.moments);
        self.sum.merge(&o.sum);
        self.sketch
            .merge(&o.sketch)
            .map_err(|e| Error::Other(e.to_string()))?;
        for (a, b) in self.categories.iter_mut().zip(&o.categories) {
            *a += b;
        }
        Ok(())
    }

    /// The exact mean of the finite values (None without any).
    pub fn mean(&self) -> Option<f64> {
        (self.moments.n > 0).then(|| self.sum.value() / self.moments.n as f64)
    }
}

/// One scenario's aggregates.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ScenarioAggregate {
    /// Scenario name.
    pub name: String,
    /// Instances (count).
    pub rows: u64,
    /// Of those, diverged (count).
    pub diverged: u64,
    /// Per kept metric column, in the layout's order.
    pub metrics: Vec<ColumnAggregate>,
    /// Per exceedance event, in `summary::events` order.
    pub events: Vec<EventCount>,
}

/// The aggregates of a part, a shard or a run.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Aggregates {
    /// The kept metric columns (names), so that a file of another layout is refused.
    pub columns: Vec<String>,
    /// The events' names, likewise.
    pub events: Vec<String>,
    /// Per scenario, in the plan's order.
    pub scenarios: Vec<ScenarioAggregate>,
}

/// What adding rows needs: the layout and the events (built once per run).
pub struct Aggregator {
    layout: std::sync::Arc<Layout>,
    events: Vec<Event>,
    empty: Aggregates,
}

impl Aggregator {
    /// For a run of `plan` whose table keeps `layout`.
    pub fn new(
        cfg: &Config,
        sw: &SweepConfig,
        plan: &Plan,
        layout: std::sync::Arc<Layout>,
    ) -> Self {
        let names = metric_names_cached();
        let ev = events(cfg, sw);
        let cats: Vec<usize> = layout
            .kept()
            .iter()
            .map(|&k| units::categories(&names[k]).map_or(0, |l| l.len()))
            .collect();
        let empty = Aggregates {
            columns: layout.names(),
            events: ev.iter().map(|e| e.0.clone()).collect(),
            scenarios: plan
                .scenarios
                .iter()
                .map(|sc| ScenarioAggregate {
                    name: sc.name.clone(),
                    rows: 0,
                    diverged: 0,
                    metrics: cats.iter().map(|&c| ColumnAggregate::new(c)).collect(),
                    events: vec![EventCount::default(); ev.len()],
                })
                .collect(),
        };
        Aggregator {
            layout,
            events: ev,
            empty,
        }
    }

    /// Empty aggregates of this run's shape.
    pub fn empty(&self) -> Aggregates {
        self.empty.clone()
    }

    /// Adds one instance of scenario `s`: its metrics (None: diverged).
    pub fn add(&self, a: &mut Aggregates, s: usize, metrics: Option<&MetricRow>) {
        let sa = &mut a.scenarios[s];
        sa.rows += 1;
        let Some(m) = metrics else {
            sa.diverged += 1;
            return;
        };
        for (c, &k) in sa.metrics.iter_mut().zip(self.layout.kept()) {
            c.add(m[k]);
        }
        for (e, (_, _, test)) in sa.events.iter_mut().zip(&self.events) {
            e.add(test(m));
        }
    }
}

impl Aggregates {
    /// Adds `o`'s instances (the aggregates of the union).
    pub fn merge(&mut self, o: &Aggregates) -> Result<()> {
        if o.columns != self.columns
            || o.events != self.events
            || o.scenarios.len() != self.scenarios.len()
        {
            return Err(Error::Other(
                "aggregates of another layout (columns, events or scenarios differ)".into(),
            ));
        }
        for (a, b) in self.scenarios.iter_mut().zip(&o.scenarios) {
            a.rows += b.rows;
            a.diverged += b.diverged;
            for (x, y) in a.metrics.iter_mut().zip(&b.metrics) {
                x.merge(y)?;
            }
            for (x, y) in a.events.iter_mut().zip(&b.events) {
                x.merge(y);
            }
        }
        Ok(())
    }

    /// Instances (count).
    pub fn rows(&self) -> u64 {
        self.scenarios.iter().map(|s| s.rows).sum()
    }

    /// Diverged instances (count).
    pub fn diverged(&self) -> u64 {
        self.scenarios.iter().map(|s| s.diverged).sum()
    }

    /// The file form (JSON, floats as bit patterns).
    pub fn to_json(&self) -> String {
        let v = serde_json::to_value(self).expect("aggregates serialise");
        serde_json::to_string(&floats_to_bits(v)).expect("a JSON value serialises")
    }

    /// Reads [`Aggregates::to_json`]'s form from `file`, refusing one of another shape
    /// than `expected` (another run's, or another version's).
    pub fn read(file: &std::path::Path, expected: &Aggregates) -> Result<Aggregates> {
        let bad = |m: String| Error::Input {
            file: file.to_path_buf(),
            line: None,
            message: m,
        };
        let text = std::fs::read_to_string(file).map_err(|e| Error::io(file, e))?;
        let v: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| bad(format!("not JSON: {e}")))?;
        let v = bits_to_floats(v).map_err(bad)?;
        let a: Aggregates = serde_json::from_value(v)
            .map_err(|e| bad(format!("not a ridesweep aggregates file: {e}")))?;
        let shape = |x: &Aggregates| {
            (
                x.columns.clone(),
                x.events.clone(),
                x.scenarios
                    .iter()
                    .map(|s| s.name.clone())
                    .collect::<Vec<_>>(),
            )
        };
        if shape(&a) != shape(expected) {
            return Err(bad(
                "its columns, events or scenarios are not this run's (another run's or version's)"
                    .into(),
            ));
        }
        Ok(a)
    }
}

/// The summary of one column from its aggregates alone: count, exact mean, standard
/// deviation (Welford, merged), min and max, and the sketch's quantiles.
pub fn sketched_summary(
    scenario: &str,
    name: &str,
    diverged: u64,
    a: &ColumnAggregate,
) -> MetricSummary {
    let m = &a.moments;
    let q = |p: f64| a.sketch.quantile(p).ok().flatten().unwrap_or(f64::NAN);
    MetricSummary {
        scenario: scenario.to_string(),
        name: name.to_string(),
        paired: false,
        excluded: (diverged + m.excluded) as usize,
        summary: a.mean().map(|mean| crate::stats::Summary {
            n: m.n as usize,
            mean,
            std: m.std_dev(),
            min: m.min,
            p05: q(0.05),
            p50: q(0.5),
            p95: q(0.95),
            max: m.max,
        }),
        sketched: true,
    }
}

/// Exceedance probabilities per scenario from the aggregates' event counts (the same
/// integers as [`exceedances`] counts from the rows).
pub fn exceedances_of(
    cfg: &Config,
    sw: &SweepConfig,
    aggs: &Aggregates,
) -> Result<Vec<Exceedance>> {
    let ev = events(cfg, sw);
    let mut out = Vec::new();
    for sa in &aggs.scenarios {
        for ((name, threshold, _), c) in ev.iter().zip(&sa.events) {
            out.push(Exceedance {
                scenario: sa.name.clone(),
                name: name.clone(),
                threshold: *threshold,
                proportion: super::summary::interval(sw, c.events, c.trials)?,
            });
        }
    }
    Ok(out)
}
