//! The paired differences (each later scenario minus the first, at the same sample point,
//! for each `[sweep.report] metrics`) of a table whose rows do not fit the memory budget:
//! one pass over the report metrics' columns in instance order, each difference added to
//! a mergeable aggregate (count, exact sum, moments, DDSketch), so that the summary holds
//! the same counts and exclusions as the exact one and quantiles within the sketch's
//! stated error.
//!
//! Why a pass and not per-part aggregates: instance i = point · S + scenario, and shards
//! are strided (i ≡ K − 1 mod N), so the two members of a pair sit in different shards
//! whenever S does not divide their distance by N — for N a multiple of S no shard holds
//! a single pair, and carrying the unpaired halves forward would carry every row. In
//! instance order a point's S instances are adjacent, so the pass holds one point's base
//! values at a time; a merged table is read shard by shard at once and merged by index
//! (`sweep::index_order`), decoding only the index, status and report metric columns. Memory: the (S − 1) × metrics aggregates and a chunk of rows
//! per shard, whatever the number of instances.

use super::aggregate::{sketched_summary, ColumnAggregate};
use super::summary::MetricSummary;
use crate::error::{Error, Result};
use crate::sim::metric_names_cached;
use crate::sweep::config::SweepConfig;
use crate::sweep::planning::plan::Plan;
use crate::sweep::tables::table_source::TableSource;

/// The paired-difference summaries of `table` (a run of `plan`), in the order
/// `summary::paired_summaries` gives them, with sketch quantiles (`sketched`). A later
/// scenario's instance whose first-scenario partner is not in the table (a shard), or
/// either of which diverged, is excluded, as in the exact summary.
pub fn paired_sketched(
    plan: &Plan,
    sw: &SweepConfig,
    table: &TableSource,
) -> Result<Vec<MetricSummary>> {
    let n_scen = plan.scenarios.len();
    if n_scen < 2 {
        return Ok(Vec::new());
    }
    let names = metric_names_cached();
    let ks: Vec<usize> = sw
        .report
        .metrics
        .iter()
        .map(|m| names.iter().position(|n| n == m).expect("validated metric"))
        .collect();
    // Per later scenario (s − 1) and report metric: the differences, and those excluded
    // for want of a pair.
    let mut aggs = vec![vec![ColumnAggregate::default(); ks.len()]; n_scen - 1];
    let mut unpaired = vec![vec![0u64; ks.len()]; n_scen - 1];
    // The point whose first-scenario instance was read last, and its values (None: it
    // diverged).
    let mut base: Option<(usize, Option<Vec<f64>>)> = None;
    let total = plan.len();
    table.for_each_values_ordered(&ks, &mut |(i, values)| {
        if i >= total {
            return Err(Error::Input {
                file: table.path(),
                line: None,
                message: format!("holds instance {i}, the plan {total} instances"),
            });
        }
        let (p, s) = plan.split(i);
        if s == 0 {
            base = Some((p, values));
            return Ok(());
        }
        let b = match &base {
            Some((bp, Some(b))) if *bp == p => Some(b),
            _ => None,
        };
        for j in 0..ks.len() {
            match (b, &values) {
                (Some(b), Some(v)) => aggs[s - 1][j].add(v[j] - b[j]),
                _ => unpaired[s - 1][j] += 1,
            }
        }
        Ok(())
    })?;
    let first = &plan.scenarios[0].name;
    let mut out = Vec::new();
    for (s, sc) in plan.scenarios.iter().enumerate().skip(1) {
        for (j, m) in sw.report.metrics.iter().enumerate() {
            let mut x = sketched_summary(
                &sc.name,
                &format!("{m}: {} − {first}", sc.name),
                unpaired[s - 1][j],
                &aggs[s - 1][j],
            );
            x.paired = true;
            out.push(x);
        }
    }
    Ok(out)
}
