//! The lazy plan gives exactly the points of the eager plan it replaced: for every study in
//! configs/ and a set of synthetic sweeps (each sampling kind, fixed and swept values,
//! classes, lists, normal draws), a fingerprint of every point (road index and seed, every
//! value's bits) equals the one the eager construction (commit 52a4b34, `Plan.points`)
//! gave. Latin hypercube points changed on purpose (a keyed permutation per index instead
//! of a Fisher–Yates shuffle) and are checked for their stratification instead.

use std::path::{Path, PathBuf};

use ridesweep::sweep::{load, Plan};

/// FNV-1a 64 over a text, enough to tell two lists of points apart.
fn fnv(text: &str) -> u64 {
    text.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn fingerprint(p: &Plan) -> (usize, u64) {
    let mut s = String::new();
    let pts = all_points(p);
    for x in &pts {
        let v = &x.values;
        s.push_str(&format!(
            "{} {} {:x} {} {:x}",
            x.road_index,
            x.road_seed,
            v.c.to_bits(),
            v.class,
            v.speed.to_bits()
        ));
        for g in v.gamma.iter().chain(&v.alpha) {
            s.push_str(&format!(" {:x}", g.to_bits()));
        }
        s.push_str(&format!(
            " {:x} {:x}\n",
            v.tau.to_bits(),
            v.force_limit.to_bits()
        ));
    }
    (pts.len(), fnv(&s))
}

fn all_points(p: &Plan) -> Vec<ridesweep::sweep::plan::Point> {
    (0..p.n_points()).map(|k| p.point(k).unwrap()).collect()
}

fn synthetic(name: &str, sweep: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ridesweep-plan-results-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/paper.toml");
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, format!("base = \"{base}\"\n\n{sweep}")).unwrap();
    path
}

const SYNTHETIC: &[(&str, &str)] = &[
    ("random3", "[sweep]\ninstances = 300\nseed = 11\nsampling = \"random\"\n\n[sweep.params]\nc = { dist = \"uniform\", lo = 1e-6, hi = 4e-6 }\nspeed = { dist = \"log_uniform\", lo = 10.0, hi = 30.0 }\ntau = { dist = \"normal\", mean = 0.1, std = 0.01 }\nforce_limit = 3000.0\n\n[[sweep.scenario]]\nname = \"a\"\ncontroller = \"passive\"\n\n[[sweep.scenario]]\nname = \"b\"\ncontroller = \"sliding_mode\"\n"),
    ("sobol5", "[sweep]\ninstances = 257\nseed = 3\nsampling = \"sobol\"\n\n[sweep.params]\n\"gamma[0]\" = { dist = \"log_uniform\", lo = 50.0, hi = 2000.0 }\n\"gamma[2]\" = { dist = \"uniform\", lo = 100.0, hi = 900.0 }\n\"alpha[1]\" = { dist = \"uniform\", lo = 0.2, hi = 5.0 }\nc = { dist = \"classes\", classes = [\"A\", \"B\", \"C\"] }\nspeed = { dist = \"list\", list = [10.0, 20.0, 25.0] }\n"),
    ("saltelli2", "[sweep]\ninstances = 16\nseed = 5\nsampling = \"saltelli\"\n\n[sweep.params]\nspeed = { dist = \"uniform\", lo = 10.0, hi = 30.0 }\nc = { dist = \"log_uniform\", lo = 5e-7, hi = 4e-6 }\n"),
    ("grid3", "[sweep]\ninstances = 72\nseed = 2\nsampling = \"grid\"\n\n[sweep.params]\nspeed = { dist = \"uniform\", lo = 10.0, hi = 30.0, levels = 3 }\nc = { dist = \"classes\", classes = [\"A\", \"B\", \"C\", \"D\"] }\ntau = { dist = \"list\", list = [0.05, 0.1, 0.2] }\n"),
    ("unswept", "[sweep]\ninstances = 20\nseed = 9\nsampling = \"random\"\n\n[sweep.params]\ntau = 0.05\n"),
];

const STUDIES: &[&str] = &[
    "study_paper",
    "study_paper_calibrated",
    "study_gains",
    "study_gains_calibrated",
    "study_road_classes",
    "study_road_classes_calibrated",
];

/// (config, (points, fingerprint)) as the eager plan of commit 52a4b34 gave them.
const EAGER: &[(&str, (usize, u64))] = &[
    ("study_paper", (500, 3721700324485941290)),
    ("study_paper_calibrated", (300, 10376901653632785421)),
    ("study_gains", (1536, 789994815117093218)),
    ("study_gains_calibrated", (768, 1766771286082184699)),
    ("study_road_classes", (500, 16032648665030947116)),
    ("study_road_classes_calibrated", (300, 17790472776766694283)),
    ("random3", (300, 16682299300422380373)),
    ("sobol5", (257, 6182253635330523001)),
    ("saltelli2", (64, 18055174003286287576)),
    ("grid3", (72, 3886090639838482769)),
    ("unswept", (20, 9715983675954879667)),
];

fn config_of(name: &str) -> PathBuf {
    match SYNTHETIC.iter().find(|(n, _)| *n == name) {
        Some((_, text)) => synthetic(name, text),
        None => Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("configs/{name}.toml")),
    }
}

#[test]
fn the_lazy_plan_gives_the_eager_plans_points() {
    assert_eq!(EAGER.len(), STUDIES.len() + SYNTHETIC.len());
    for (name, want) in EAGER {
        let (cfg, sw) = load(&config_of(name), None).unwrap_or_else(|e| panic!("{name}: {e}"));
        let p = Plan::new(&cfg, &sw).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(&fingerprint(&p), want, "{name}");
    }
}

#[test]
fn the_lazy_plan_follows_the_whole_designs() {
    use ridesweep::stats;
    // Saltelli: point p is row p of SaltelliDesign::points(), mapped by the transforms.
    let (cfg, sw) = load(&config_of("saltelli2"), None).unwrap();
    let p = Plan::new(&cfg, &sw).unwrap();
    assert_eq!(p.dims, ["c", "speed"]);
    let rows = stats::saltelli(16, 2, 5).unwrap().points();
    assert_eq!(p.saltelli, Some(stats::SaltelliLayout { n: 16, d: 2 }));
    for (k, u) in rows.iter().enumerate() {
        let pt = p.point(k).unwrap();
        assert_eq!(
            pt.values.c,
            stats::log_uniform(u[0], 5e-7, 4e-6).unwrap(),
            "row {k}"
        );
        assert_eq!(
            pt.values.speed,
            stats::uniform(u[1], 10.0, 30.0).unwrap(),
            "row {k}"
        );
        // A and AB_i share road k, B has road n + k.
        assert_eq!(
            pt.road_index,
            if k / 16 == 1 {
                16 + k as u64 % 16
            } else {
                k as u64 % 16
            }
        );
    }
    // Grid: cell-major, replicate r on road r, levels at the ends.
    let (cfg, sw) = load(&config_of("grid3"), None).unwrap();
    let p = Plan::new(&cfg, &sw).unwrap();
    let cells = stats::full_grid_ends(p.grid.as_deref().unwrap()).unwrap();
    assert_eq!(cells.len(), 36);
    for k in 0..p.n_points() {
        let pt = p.point(k).unwrap();
        assert_eq!(pt.road_index, k as u64 % 2);
        let speed_dim = p.dims.iter().position(|d| d == "speed").unwrap();
        let u = cells[k / 2][speed_dim];
        assert_eq!(pt.values.speed, stats::uniform(u, 10.0, 30.0).unwrap());
    }
    assert!(
        p.point(72).is_err(),
        "past the end is an error, not a panic"
    );
}

#[test]
fn a_latin_hypercube_plan_is_the_stratified_design() {
    use ridesweep::stats;
    for n in [1usize, 2, 7, 40, 1000] {
        let text = format!("[sweep]\ninstances = {n}\nseed = 4\nsampling = \"latin_hypercube\"\n\n[sweep.params]\nspeed = {{ dist = \"uniform\", lo = 10.0, hi = 30.0 }}\ntau = {{ dist = \"uniform\", lo = 0.01, hi = 0.2 }}\n");
        let (cfg, sw) = load(&synthetic(&format!("lhs{n}"), &text), None).unwrap();
        let p = Plan::new(&cfg, &sw).unwrap();
        assert_eq!(p.dims, ["speed", "tau"]);
        let lhs = stats::LatinHypercube::new(n, 2, 4).unwrap();
        // One point per stratum of each unit coordinate (the transform is monotone).
        let mut count = vec![[0; 2]; n];
        for k in 0..n {
            let (v, u) = (p.point(k).unwrap().values, lhs.point(k));
            assert_eq!(v.speed, stats::uniform(u[0], 10.0, 30.0).unwrap());
            assert_eq!(v.tau, stats::uniform(u[1], 0.01, 0.2).unwrap());
            for j in 0..2 {
                count[(u[j] * n as f64) as usize][j] += 1;
            }
        }
        assert!(count.iter().all(|c| c == &[1, 1]), "n {n}");
    }
}
