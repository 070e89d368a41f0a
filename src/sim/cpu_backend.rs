//! The CPU backend: f64 RK4 on all cores (rayon over lane groups, `crate::sim::lanes`), and the
//! scalar one-instance path every lane is checked against (`run_instance_on`).

use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};

use super::backend::{Backend, BackendInfo, Divergence, InstanceOutcome};
use super::evaluate::InstanceEvaluator;
use super::scenario::{InstanceParams, Scenario};
use super::vehicle_ode::{integrate_instance, road_grid};
use crate::error::{Error, Result};
use crate::road::RoadGrid;

/// Distinct roads whose grids the CPU backend holds at once (about 0.25 MB each for the
/// paper's 100 m at dx ≈ 1 cm, both tracks, f64): bounds the host memory of a batch of
/// distinct roads to ≈ 64 MB while a batch on common roads still synthesises each once.
pub const ROAD_GROUP: usize = 256;

/// The f64 reference path.
#[derive(Clone, Debug, Default)]
pub struct CpuBackend {
    /// Worker threads (0: rayon's default, all cores).
    pub threads: usize,
    /// Where to clock the stages (the bench's timed run); `None` in production.
    pub stages: Option<std::sync::Arc<crate::sim::lanes::StageTimes>>,
}

/// Runs one instance on the CPU and evaluates it: the reference every other path is checked against.
pub fn run_instance_cpu(scn: &Scenario, p: &InstanceParams, index: u64) -> InstanceOutcome {
    run_instance_on(scn, p, &road_grid(scn, p), index)
}

/// [`run_instance_cpu`] on the unit road `grid` of the instance's seed (shared by a batch).
pub fn run_instance_on(
    scn: &Scenario,
    p: &InstanceParams,
    grid: &RoadGrid,
    index: u64,
) -> InstanceOutcome {
    let mut eval = match InstanceEvaluator::new(scn, p) {
        Ok(e) => e,
        Err(e) => {
            return InstanceOutcome {
                params: *p,
                steps_taken: 0,
                metrics: Err(Divergence {
                    step: 0,
                    time_s: 0.0,
                    message: format!("evaluator: {e}"),
                }),
            }
        }
    };
    let mut samples = 0u64;
    let result = integrate_instance(scn, p, grid, index, |s| {
        eval.push(s);
        samples += 1;
    });
    let steps_taken = samples.saturating_sub(1);
    match result {
        Ok(_) => InstanceOutcome {
            params: *p,
            steps_taken,
            metrics: Ok(eval.finish(scn)),
        },
        Err(Error::Diverged {
            step,
            time_s,
            message,
            ..
        }) => InstanceOutcome {
            params: *p,
            steps_taken,
            metrics: Err(Divergence {
                step,
                time_s,
                message,
            }),
        },
        Err(e) => InstanceOutcome {
            params: *p,
            steps_taken,
            metrics: Err(Divergence {
                step: steps_taken,
                time_s: steps_taken as f64 * scn.dt,
                message: e.to_string(),
            }),
        },
    }
}

impl Backend for CpuBackend {
    fn info(&self) -> BackendInfo {
        let threads = if self.threads == 0 {
            rayon::current_num_threads()
        } else {
            self.threads
        };
        BackendInfo {
            kind: "cpu".into(),
            device: format!("{} ({threads} threads, f64)", cpu_model_name()),
        }
    }

    fn max_batch(&self, _scn: &Scenario) -> usize {
        4096
    }

    fn run_batch(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        progress: &(dyn Fn(u64) + Sync),
    ) -> Result<Vec<InstanceOutcome>> {
        for p in batch {
            scn.check_road(p.speed)?;
        }
        let done = AtomicU64::new(0);
        // Lanes integrate one model description per group: the scenario of each distinct
        // set of passive factors (`[sweep.params]` `*_scale`), made once per batch.
        let mut scaled: ScaledScenarios<'_> = HashMap::new();
        for p in batch {
            scaled
                .entry(p.passive.key())
                .or_insert_with(|| scn.scaled_for(&p.passive));
        }
        let work = || self.run_road_groups(scn, batch, &scaled, &done, progress);
        if self.threads == 0 {
            Ok(work())
        } else {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(self.threads)
                .build()
                .map_err(|e| Error::Other(format!("thread pool: {e}")))?;
            Ok(pool.install(work))
        }
    }
}

/// Passive-factor keys of a batch's instances (`[sweep.params]` `*_scale`), each with the
/// scenario scaled for it.
type ScaledScenarios<'a> = HashMap<[u64; 4], std::borrow::Cow<'a, Scenario>>;

impl CpuBackend {
    /// The batch's work on the current thread pool: distinct roads in order of first
    /// appearance, synthesised ROAD_GROUP at a time (the host holds at most that many
    /// grids whatever the batch size), each group's instances in lane groups.
    fn run_road_groups(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        scaled: &ScaledScenarios<'_>,
        done: &AtomicU64,
        progress: &(dyn Fn(u64) + Sync),
    ) -> Vec<InstanceOutcome> {
        let (order, users) = roads_in_order(batch);
        let mut out: Vec<Option<InstanceOutcome>> = vec![None; batch.len()];
        for seeds in order.chunks(ROAD_GROUP) {
            let members: Vec<usize> = seeds.iter().flat_map(|s| users[s].clone()).collect();
            let group: Vec<InstanceParams> = members.iter().map(|&i| batch[i]).collect();
            let t0 = std::time::Instant::now();
            let roads = unit_roads(scn, &group);
            // The roads' IRI from these same grids, once per (road, speed): the metric
            // columns then find it cached and no road is synthesised twice.
            crate::sim::road_columns::cache_iri_from_unit_roads(scn, &group, &roads);
            if let Some(st) = &self.stages {
                st.add_road(t0.elapsed().as_nanos() as u64);
            }
            // Lane groups of consecutive members (one road's instances side by side) of
            // one description (members split by their passive factors, in order of first
            // appearance), rayon over the groups: each lane equals `run_instance_on` bit
            // for bit.
            let width = crate::sim::lanes::lane_width();
            let (keys, by_key) = by_passive_factors(batch, &members);
            let lane_groups: Vec<(&Scenario, &[usize])> = keys
                .iter()
                .flat_map(|k| {
                    let s: &Scenario = scaled[k].as_ref();
                    by_key[k].chunks(width).map(move |c| (s, c))
                })
                .collect();
            let results: Vec<(usize, InstanceOutcome)> = lane_groups
                .par_iter()
                .flat_map_iter(|&(scn, chunk)| {
                    let outcomes = self.run_lane_group(scn, batch, chunk, &roads);
                    let d = done.fetch_add(scn.steps * chunk.len() as u64, Ordering::Relaxed)
                        + scn.steps * chunk.len() as u64;
                    progress(d);
                    chunk.iter().copied().zip(outcomes).collect::<Vec<_>>()
                })
                .collect();
            for (i, o) in results {
                out[i] = Some(o);
            }
        }
        out.into_iter()
            .map(|o| o.expect("every instance belongs to one road group"))
            .collect()
    }

    /// One lane group, the instances `chunk` of `batch`, on their shared `roads` (or, on a
    /// measured profile, each instance's own stretch).
    fn run_lane_group(
        &self,
        scn: &Scenario,
        batch: &[InstanceParams],
        chunk: &[usize],
        roads: &HashMap<u32, RoadGrid>,
    ) -> Vec<InstanceOutcome> {
        // A measured profile: each instance's own stretch.
        let own: Vec<Option<RoadGrid>> = chunk
            .iter()
            .map(|&i| {
                let p = &batch[i];
                (!roads.contains_key(&p.road_seed)).then(|| road_grid(scn, p))
            })
            .collect();
        let group: Vec<crate::sim::lanes::Member> = chunk
            .iter()
            .zip(&own)
            .map(|(&i, own)| crate::sim::lanes::Member {
                params: batch[i],
                grid: own.as_ref().unwrap_or_else(|| &roads[&batch[i].road_seed]),
                index: i as u64,
            })
            .collect();
        crate::sim::lanes::run_group(scn, &group, self.stages.as_deref())
    }
}

/// The batch's distinct road seeds in order of first appearance, with each one's instances.
fn roads_in_order(batch: &[InstanceParams]) -> (Vec<u32>, HashMap<u32, Vec<usize>>) {
    let mut order: Vec<u32> = Vec::new();
    let mut users: HashMap<u32, Vec<usize>> = HashMap::new();
    for (i, p) in batch.iter().enumerate() {
        users
            .entry(p.road_seed)
            .or_insert_with(|| {
                order.push(p.road_seed);
                Vec::new()
            })
            .push(i);
    }
    (order, users)
}

/// Instances by their passive-factor key.
type PassiveGroups = HashMap<[u64; 4], Vec<usize>>;

/// The `members`' passive-factor keys in order of first appearance, with each key's
/// members (in order).
fn by_passive_factors(
    batch: &[InstanceParams],
    members: &[usize],
) -> (Vec<[u64; 4]>, PassiveGroups) {
    let mut keys: Vec<[u64; 4]> = Vec::new();
    let mut by_key: PassiveGroups = HashMap::new();
    for &i in members {
        by_key
            .entry(batch[i].passive.key())
            .or_insert_with_key(|k| {
                keys.push(*k);
                Vec::new()
            })
            .push(i);
    }
    (keys, by_key)
}

/// Each distinct road of `batch` synthesised once (in parallel), at unit roughness and as
/// long as the longest road any of its instances needs: a batch on common random roads
/// (scenarios, grid cells, speeds, C levels on one road index) pays one synthesis per road.
/// The samples do not depend on the grid's length, so an instance reads the same values as
/// from a grid of its own (`tests/gpu/shared_roads.rs`).
/// Empty on a measured profile, whose stretches are per instance ([`road_grid`]).
pub fn unit_roads(scn: &Scenario, batch: &[InstanceParams]) -> HashMap<u32, RoadGrid> {
    if scn.measured.is_some() {
        return HashMap::new();
    }
    let mut lengths: HashMap<u32, f64> = HashMap::new();
    for p in batch {
        let l = lengths.entry(p.road_seed).or_insert(0.0);
        *l = l.max(scn.road_length(p.speed));
    }
    let mut seeds: Vec<(u32, f64)> = lengths.into_iter().collect();
    seeds.sort_by_key(|s| s.0);
    let tables: Vec<_> = seeds
        .par_iter()
        .map(|&(seed, _)| scn.road.phase_table(seed))
        .collect();
    // Lane groups of roads (two tracks each), rayon over the groups; each grid equals
    // `unit_road` bit for bit.
    let per_group = (crate::sim::lanes::lane_width() / 2).max(1);
    let roads: Vec<(&crate::road::profile::PhaseTable, f64)> =
        tables.iter().zip(&seeds).map(|(t, s)| (t, s.1)).collect();
    let grids: Vec<RoadGrid> = roads
        .par_chunks(per_group)
        .flat_map_iter(|chunk| crate::sim::lanes::road::unit_roads(&scn.road, chunk))
        .collect();
    seeds.iter().map(|s| s.0).zip(grids).collect()
}

/// The CPU's model name from /proc/cpuinfo, or "unknown CPU".
pub fn cpu_model_name() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into())
}
