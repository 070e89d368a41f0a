//! The passive factors as sweep parameters: the plan hands each instance its factors, the
//! instance table carries them in their own columns (1 where not swept), and they read back.

use crate::common::sweep_fake::*;
use ridesweep::cli::run_cmd;

#[test]
fn swept_factors_reach_the_instances_and_the_table() {
    let t = tempfile::tempdir().unwrap();
    let cfg = write_config(
        t.path(),
        "scales.toml",
        "[sweep]\ninstances = 6\nseed = 3\n[sweep.params]\n\
         k_susp_scale = { dist = \"list\", list = [0.5, 2.0] }\n\
         b_seat_scale = { dist = \"uniform\", lo = 0.8, hi = 1.2 }\nk_seat_scale = 1.5\n",
    );
    let (c, sw) = ridesweep::sweep::load(&cfg, None).unwrap();
    let plan = ridesweep::sweep::Plan::new(&c, &sw).unwrap();
    assert_eq!(plan.dims, ["k_susp_scale", "b_seat_scale"]);
    let params: Vec<_> = (0..plan.len())
        .map(|i| plan.params(&sw, i).unwrap())
        .collect();
    for p in &params {
        assert!([0.5, 2.0].contains(&p.passive.k_susp), "{:?}", p.passive);
        assert!((0.8..1.2).contains(&p.passive.b_seat), "{:?}", p.passive);
        assert_eq!((p.passive.b_susp, p.passive.k_seat), (1.0, 1.5));
    }
    let out = t.path().join("out");
    run_cmd::run_with_backend(&run_args(&cfg, &out), &Fake::new()).unwrap();
    let rows = ridesweep::sweep::table::read_table(&out.join("instances.csv")).unwrap();
    assert_eq!(rows.len(), params.len());
    let head = read(&out.join("instances.csv"));
    let head = head.lines().next().unwrap();
    assert!(
        head.contains(",force_limit,k_susp_scale,b_susp_scale,k_seat_scale,b_seat_scale,status,"),
        "{head}"
    );
    for (r, p) in rows.iter().zip(&params) {
        assert_eq!(r.param("k_susp_scale"), p.passive.k_susp);
        assert_eq!(r.param("b_susp_scale"), 1.0);
        assert_eq!(r.param("k_seat_scale"), 1.5);
        assert_eq!(r.param("b_seat_scale"), p.passive.b_seat);
    }
}
