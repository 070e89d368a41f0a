//! The ready studies in configs/ parse, validate and plan to the documented sizes
//! (`ridesweep run configs/study_<name>.toml` runs one; see the README).

use std::path::Path;

use ridesweep::sweep::{load, Plan};

fn plan(name: &str) -> (Plan, ridesweep::sweep::SweepConfig) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("configs/study_{name}.toml"));
    let (cfg, sw) = load(&path, None).unwrap_or_else(|e| panic!("{name}: {e}"));
    (Plan::new(&cfg, &sw).unwrap(), sw)
}

fn points(p: &Plan) -> Vec<ridesweep::sweep::plan::Point> {
    (0..p.n_points()).map(|k| p.point(k).unwrap()).collect()
}

#[test]
fn paper_study_compares_controllers_on_500_common_roads() {
    let (p, sw) = plan("paper");
    assert_eq!((p.n_points(), p.scenarios.len(), p.len()), (500, 3, 1500));
    assert!(p.dims.is_empty());
    assert!(sw.report.paper);
    assert!(points(&p)
        .iter()
        .all(|x| x.values.c == 0.9527e-6 && x.values.speed == 20.0));
}

#[test]
fn gains_study_is_a_saltelli_design_reaching_tau_of_005_and_beyond() {
    let (p, _) = plan("gains");
    assert_eq!(p.dims, ["gamma", "alpha", "tau", "force_limit"]);
    assert_eq!(p.len(), 256 * 6);
    let taus: Vec<f64> = points(&p).iter().map(|x| x.values.tau).collect();
    assert!(taus.iter().any(|&t| t < 0.02) && taus.iter().filter(|&&t| t >= 0.05).count() > 300);
}

#[test]
fn road_class_study_is_a_class_by_speed_grid() {
    let (p, _) = plan("road_classes");
    assert_eq!(p.grid.as_deref(), Some(&[5usize, 5][..]));
    assert_eq!(p.len(), 1000);
    let classes: std::collections::BTreeSet<char> =
        points(&p).iter().map(|x| x.values.class).collect();
    assert_eq!(classes.into_iter().collect::<String>(), "ABCDE");
    let speeds: std::collections::BTreeSet<u64> = points(&p)
        .iter()
        .map(|x| x.values.speed.to_bits())
        .collect();
    assert_eq!(speeds.len(), 5);
}
