//! Unit road synthesis in lanes (`lanes::road::unit_roads`) against the scalar
//! `RoadGrid::synthesize_unit`, bit for bit: several roads of different lengths (the lanes
//! of one group run to the longest), an odd count (a short group), and a road whose two
//! tracks are the same.

use crate::common;

use ridesweep::road::RoadGrid;

#[test]
fn lane_roads_equal_the_scalar_synthesis_bit_for_bit() {
    let scn = common::scenario_with(|_| {});
    let model = &scn.road;
    let tables: Vec<_> = [3u32, 17, 99, 1234, 77777]
        .iter()
        .map(|&s| model.phase_table(s))
        .collect();
    let lengths = [100.0, 37.5, 140.25, 12.0, 100.0];
    let roads: Vec<_> = tables.iter().zip(lengths).collect();
    let lane = ridesweep::sim::lanes::road::unit_roads(
        model,
        &roads.iter().map(|(t, l)| (*t, *l)).collect::<Vec<_>>(),
    );
    for ((table, length), got) in roads.iter().zip(&lane) {
        let want = RoadGrid::synthesize_unit(model, table, *length);
        assert_eq!(got.dx.to_bits(), want.dx.to_bits());
        for k in 0..2 {
            assert_eq!(got.tracks[k].len(), want.tracks[k].len());
            for (j, (a, b)) in got.tracks[k].iter().zip(&want.tracks[k]).enumerate() {
                assert!(
                    a.to_bits() == b.to_bits(),
                    "track {k} sample {j}: {a:e} vs {b:e}"
                );
            }
        }
    }
    // Identical tracks (phase tables with equal phases) stay identical.
    let mut same = tables[0].clone();
    same.phi0_right = same.phi0_left.clone();
    let g = ridesweep::sim::lanes::road::unit_roads(model, &[(&same, 50.0)]);
    assert_eq!(g[0].tracks[0], g[0].tracks[1]);
    assert_eq!(g[0], RoadGrid::synthesize_unit(model, &same, 50.0));
}
