//! The road columns of an instance (`road.iri_left`, `road.iri_right`): properties of the
//! road it drives, computed on the host in f64 from that road's profile, so they are the
//! same whichever backend integrated the instance.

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

/// IRI (m/km) of the left and right tracks the instance drives (`road::iri`).
pub fn road_iri(scn: &Scenario, p: &InstanceParams) -> [f64; 2] {
    let grid = unramped_road(scn, p);
    let driven = p.speed * scn.steps as f64 * scn.dt;
    let n = ((driven / grid.dx).floor() as usize + 1).min(grid.tracks[0].len());
    [0, 1].map(|t| iri_m_per_km(&grid.tracks[t][..n], grid.dx))
}
