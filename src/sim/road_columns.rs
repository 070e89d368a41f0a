//! The road columns of an instance (`road.iri_left`, `road.iri_right`): properties of the
//! road it drives, computed on the host in f64 from that road's profile, so they are the
//! same whichever backend integrated the instance.
//!
//! The IRI costs a road synthesis (about as much as a fifth of a CPU instance), and sweeps
//! drive every road in every scenario (common random roads) and often at several C: the
//! values are cached per road (family, seed, driven length) at C = 1 m³, and scaled by √C,
//! which is exact because a synthetic road's heights are √C times those at C = 1 and the
//! IRI is linear in the heights (`tests/physics/road_iri.rs` checks the cache against the direct
//! computation).

use std::collections::HashMap;
use std::hash::{Hash, Hasher};
use std::sync::Mutex;

use super::scenario::{InstanceParams, Scenario};
use crate::road::iri::iri_m_per_km;
use crate::road::RoadGrid;

/// The road the instance's front wheels cover, [0, V·duration], without the simulation's
/// ramp-in (the ramp is how the simulation starts from rest, not part of the road), on the
/// road grid's spacing: the synthetic road of its seed and C, or its stretch of the
/// measured profile.
pub fn unramped_road(scn: &Scenario, p: &InstanceParams) -> RoadGrid {
    let length = scn.road_length(p.speed);
    match &scn.measured {
        Some(m) => m.grid(scn.road.dx, m.offset(p.road_seed, length), length, 0.0),
        None => RoadGrid::synthesize(
            &scn.road,
            &scn.road.phase_table(p.road_seed),
            p.c,
            0.0,
            length,
        ),
    }
}

/// IRI (m/km) of the left and right tracks the instance drives (`road::iri`), computed
/// from the road without the cache.
pub fn road_iri_uncached(scn: &Scenario, p: &InstanceParams) -> [f64; 2] {
    let grid = unramped_road(scn, p);
    let n = driven_samples(scn, p.speed, grid.dx, grid.tracks[0].len());
    [0, 1].map(|t| iri_m_per_km(&grid.tracks[t][..n], grid.dx))
}

/// Grid samples an instance at `speed` drives over (the IRI's profile length), at most `len`:
/// every path computes the IRI over exactly these.
pub fn driven_samples(scn: &Scenario, speed: f64, dx: f64, len: usize) -> usize {
    let driven = speed * scn.steps as f64 * scn.dt;
    ((driven / dx).floor() as usize + 1).min(len)
}

/// Cached IRIs at C = 1 (synthetic) or as measured, by road key.
static CACHE: Mutex<Option<HashMap<u64, [f64; 2]>>> = Mutex::new(None);
/// Entries kept before the cache starts afresh (about 3 MB).
const CACHE_LIMIT: usize = 100_000;

/// Computes the IRI of every distinct road of `batch` into the cache, in parallel, one
/// representative instance per road: what a backend can do while its device works.
pub fn prefill_iri(scn: &Scenario, batch: &[InstanceParams]) {
    use rayon::prelude::*;
    let mut seen = std::collections::HashSet::new();
    let reps: Vec<&InstanceParams> = batch
        .iter()
        .filter(|p| seen.insert((p.road_seed, p.speed.to_bits())))
        .collect();
    reps.par_iter().for_each(|p| {
        road_iri(scn, p);
    });
}

/// Caches the IRI of every distinct (road, speed) of `batch` from `roads`, the batch's unit
/// road grids by seed (C = 1, unramped: what `road_iri_uncached` would synthesise again).
/// Synthetic roads only; a measured road keeps its own path.
pub fn cache_iri_from_unit_roads(
    scn: &Scenario,
    batch: &[InstanceParams],
    roads: &HashMap<u32, RoadGrid>,
) {
    use rayon::prelude::*;
    if scn.measured.is_some() {
        return;
    }
    let mut seen = std::collections::HashSet::new();
    let reps: Vec<InstanceParams> = batch
        .iter()
        .filter(|p| p.c > 0.0 && seen.insert((p.road_seed, p.speed.to_bits())))
        .map(|p| InstanceParams { c: 1.0, ..*p })
        .collect();
    let values: Vec<(u64, [f64; 2])> = reps
        .par_iter()
        .filter_map(|unit| {
            let grid = roads.get(&unit.road_seed)?;
            let own = crate::road::grid::grid_len(scn.road_length(unit.speed), grid.dx);
            let n = driven_samples(scn, unit.speed, grid.dx, own.min(grid.tracks[0].len()));
            let v = [0, 1].map(|t| iri_m_per_km(&grid.tracks[t][..n], grid.dx));
            Some((road_key(scn, unit), v))
        })
        .collect();
    if let Ok(mut c) = CACHE.lock() {
        let m = c.get_or_insert_with(HashMap::new);
        if m.len() + values.len() >= CACHE_LIMIT {
            m.clear();
        }
        m.extend(values);
    }
}

/// Empties the IRI cache, so that the next instances compute their roads' IRI afresh (the
/// bench times each path with its own road work; results never depend on the cache).
pub fn clear_iri_cache() {
    if let Ok(mut c) = CACHE.lock() {
        *c = None;
    }
}

/// What determines the road an instance drives, apart from C: the road family (its model,
/// or the measured file), the seed, the grid, speed and steps (the driven length).
fn road_key(scn: &Scenario, p: &InstanceParams) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    format!("{:?}", scn.road).hash(&mut h);
    if let Some(m) = &scn.measured {
        m.source.hash(&mut h);
        m.distance.len().hash(&mut h);
    }
    (p.road_seed, p.speed.to_bits(), scn.steps, scn.dt.to_bits()).hash(&mut h);
    h.finish()
}

/// IRI (m/km) of the left and right tracks the instance drives (`road::iri`).
pub fn road_iri(scn: &Scenario, p: &InstanceParams) -> [f64; 2] {
    // A synthetic road scales with √C; a measured one does not depend on C.
    let (scale, unit) = match scn.measured {
        Some(_) => (1.0, *p),
        None if p.c > 0.0 => (p.c.sqrt(), InstanceParams { c: 1.0, ..*p }),
        None => return road_iri_uncached(scn, p),
    };
    let key = road_key(scn, &unit);
    let hit = CACHE
        .lock()
        .ok()
        .and_then(|c| c.as_ref().and_then(|m| m.get(&key).copied()));
    let base = match hit {
        Some(v) => v,
        None => {
            let v = road_iri_uncached(scn, &unit);
            if let Ok(mut c) = CACHE.lock() {
                let m = c.get_or_insert_with(HashMap::new);
                if m.len() >= CACHE_LIMIT {
                    m.clear();
                }
                m.insert(key, v);
            }
            v
        }
    };
    base.map(|v| v * scale)
}
