//! `stats::sketch` (quantiles in bounded memory, mergeable) and `stats::mergeable`
//! (moments and event counts): known distributions within the stated error, merged parts
//! equal to one pass, and the serialised form that shards carry.

use ridesweep::road::rng::{uniform_f64_hi, Stream};
use ridesweep::stats::sketch::RELATIVE_ERROR;
use ridesweep::stats::{quantile, EventCount, Moments, QuantileSketch};

/// n uniforms in [0, 1) from the sampling stream with seed `seed` (named, counter-based).
fn uniforms(seed: u32, n: u64) -> Vec<f64> {
    (0..n)
        .map(|i| uniform_f64_hi(seed, Stream::Sampling as u32, i))
        .collect()
}

/// Standard normals by Box–Muller on pairs of uniforms.
fn normals(seed: u32, n: u64) -> Vec<f64> {
    let u = uniforms(seed, 2 * n);
    u.chunks(2)
        .map(|p| (-2.0 * (1.0 - p[0]).ln()).sqrt() * (std::f64::consts::TAU * p[1]).cos())
        .collect()
}

const QS: [f64; 9] = [0.0, 0.01, 0.05, 0.25, 0.5, 0.75, 0.95, 0.99, 1.0];

/// Every q of QS: the sketch within RELATIVE_ERROR of the order statistic of rank
/// ⌊q(n−1)⌋, as stated in src/stats/sketch.rs.
fn assert_within_stated_error(xs: &[f64], s: &QuantileSketch, what: &str) {
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    assert_eq!(s.count(), xs.len() as u64);
    for q in QS {
        let r = (q * (sorted.len() - 1) as f64).floor() as usize;
        let exact = sorted[r];
        let got = s.quantile(q).unwrap().unwrap();
        assert!(
            (got - exact).abs() <= RELATIVE_ERROR * exact.abs() * (1.0 + 1e-12),
            "{what}: q = {q}: sketch {got}, order statistic {exact}"
        );
        // and therefore close to the interpolated (type-7) quantile of stats::quantile
        let t7 = quantile(xs, q).unwrap();
        let next = sorted[(r + 1).min(sorted.len() - 1)];
        let (lo, hi) = (exact.min(next), exact.max(next));
        assert!(
            got >= lo - RELATIVE_ERROR * lo.abs() && got <= hi + RELATIVE_ERROR * hi.abs(),
            "{what}: q = {q}: sketch {got} vs type-7 {t7}"
        );
    }
}

fn sketch_of(xs: &[f64]) -> QuantileSketch {
    let mut s = QuantileSketch::new();
    xs.iter().for_each(|&x| s.add(x));
    s
}

#[test]
fn sketch_quantiles_of_uniform_lognormal_and_point_mass_within_stated_error() {
    let uni: Vec<f64> = uniforms(1, 100_000).iter().map(|u| 2.0 + 3.0 * u).collect();
    assert_within_stated_error(&uni, &sketch_of(&uni), "uniform(2, 5)");
    let logn: Vec<f64> = normals(2, 100_000)
        .iter()
        .map(|z| (0.3 * z - 1.2).exp())
        .collect();
    assert_within_stated_error(&logn, &sketch_of(&logn), "lognormal(-1.2, 0.3)");
    // a heavy lognormal spanning many decades
    let wide: Vec<f64> = normals(3, 50_000).iter().map(|z| (3.0 * z).exp()).collect();
    assert_within_stated_error(&wide, &sketch_of(&wide), "lognormal(0, 3)");
    let point = vec![0.315; 10_000];
    assert_within_stated_error(&point, &sketch_of(&point), "point mass at 0.315");
    // negative values and exact zeros (a passive run's actuator force is 0 everywhere)
    let zeros = vec![0.0; 1000];
    let s = sketch_of(&zeros);
    assert_eq!(s.quantile(0.5).unwrap(), Some(0.0));
    let neg: Vec<f64> = uni.iter().map(|x| -x).collect();
    assert_within_stated_error(&neg, &sketch_of(&neg), "uniform(-5, -2)");
}

#[test]
fn sketch_merged_from_parts_equals_sketch_of_union_and_survives_serialisation() {
    let xs: Vec<f64> = normals(4, 60_000).iter().map(|z| (0.5 * z).exp()).collect();
    let whole = sketch_of(&xs);
    let mut merged = QuantileSketch::new();
    for part in xs.chunks(7_001) {
        // each part as a shard would carry it: serialised and read back
        let carried = QuantileSketch::from_json(&sketch_of(part).to_json()).unwrap();
        merged.merge(&carried).unwrap();
    }
    merged.add(f64::NAN);
    assert_eq!(merged.count(), whole.count());
    assert_eq!(merged.excluded(), 1, "a NaN is counted apart, not added");
    for q in QS {
        // the same bins with the same counts: identical answers
        assert_eq!(
            merged.quantile(q).unwrap(),
            whole.quantile(q).unwrap(),
            "q = {q}"
        );
    }
    assert_within_stated_error(&xs, &merged, "merged lognormal");
    assert!(QuantileSketch::from_json("{\"sketch\": 3}").is_err());
}

#[test]
fn moments_and_counts_merged_from_parts_equal_single_pass() {
    let xs: Vec<f64> = normals(5, 30_001).iter().map(|z| 10.0 + 2.0 * z).collect();
    let mut one = Moments::default();
    let mut ev_one = EventCount::default();
    for &x in &xs {
        one.add(x);
        ev_one.add(Some(x > 12.0));
    }
    one.add(f64::INFINITY);
    ev_one.add(None);
    let mut merged = Moments::default();
    let mut ev = EventCount::default();
    for part in xs.chunks(1_000) {
        let mut m = Moments::default();
        let mut e = EventCount::default();
        part.iter().for_each(|&x| {
            m.add(x);
            e.add(Some(x > 12.0));
        });
        let m: Moments = serde_json::from_str(&serde_json::to_string(&m).unwrap()).unwrap();
        merged.merge(&m);
        ev.merge(&e);
    }
    merged.merge(&Moments::default()); // an empty part changes nothing
    let mut inf = Moments::default();
    inf.add(f64::INFINITY);
    merged.merge(&inf);
    let mut none = EventCount::default();
    none.add(None);
    ev.merge(&none);

    assert_eq!(ev, ev_one, "counts are exact");
    assert_eq!((merged.n, merged.excluded), (one.n, one.excluded));
    assert_eq!((merged.min, merged.max), (one.min, one.max));
    // To rounding: the mean to 1e-13 relative, the variance to 1e-10 relative.
    assert!(
        (merged.mean - one.mean).abs() <= 1e-13 * one.mean.abs(),
        "{} {}",
        merged.mean,
        one.mean
    );
    let (v1, v2) = (one.variance().unwrap(), merged.variance().unwrap());
    assert!((v1 - v2).abs() <= 1e-10 * v1, "{v1} {v2}");
    // and against the library's two-pass summary of the same values
    let s = ridesweep::stats::summarize(&xs).unwrap();
    assert!((s.mean - one.mean).abs() <= 1e-12 * s.mean.abs());
    let sd = s.std.unwrap();
    assert!((sd - one.std_dev().unwrap()).abs() <= 1e-10 * sd);
    let p = ev
        .proportion(ridesweep::stats::IntervalMethod::Wilson, 0.95)
        .unwrap()
        .unwrap();
    assert!(p.lower <= p.estimate && p.estimate <= p.upper);
}
