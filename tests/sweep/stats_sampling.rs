//! Designs: the published Sobol' points, stratification, Latin hypercube strata,
//! Saltelli layout and reproducibility.

use ridesweep::stats::{
    full_grid, latin_hypercube, random, saltelli, sobol, sobol_scrambled, StatsError, MAX_SOBOL_DIM,
};

#[test]
fn sobol_matches_the_published_points() {
    // Joe & Kuo's example output for 3 dimensions, first 10 points, Gray-code order
    // (https://web.maths.unsw.edu.au/~fkuo/sobol/, also SALib's test of its sequence).
    let want = [
        [0.0, 0.0, 0.0],
        [0.5, 0.5, 0.5],
        [0.75, 0.25, 0.25],
        [0.25, 0.75, 0.75],
        [0.375, 0.375, 0.625],
        [0.875, 0.875, 0.125],
        [0.625, 0.125, 0.875],
        [0.125, 0.625, 0.375],
        [0.1875, 0.3125, 0.9375],
        [0.6875, 0.8125, 0.4375],
    ];
    let got = sobol(10, 3, 0).unwrap();
    for (i, (g, w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(g.as_slice(), w.as_slice(), "point {i}");
    }
    // Point 4 in 5 dimensions (dimensions 4 and 5 from the table).
    assert_eq!(
        sobol(1, 5, 4).unwrap()[0],
        vec![0.375, 0.375, 0.625, 0.875, 0.375]
    );
}

/// Every block of 2^m consecutive points starting at a multiple of 2^m has exactly one
/// point in each interval [k/2^m, (k+1)/2^m) of each coordinate.
fn assert_stratified(x: &[Vec<f64>], m: u32, what: &str) {
    let b = 1usize << m;
    for (blk, chunk) in x.chunks(b).enumerate() {
        for j in 0..chunk[0].len() {
            let mut seen = vec![false; b];
            for p in chunk {
                let k = (p[j] * b as f64) as usize;
                assert!(
                    !seen[k],
                    "{what}: block {blk} dim {j}: two points in cell {k}/{b}"
                );
                seen[k] = true;
            }
        }
    }
}

#[test]
fn sobol_is_stratified_in_every_dimension() {
    let x = sobol(1 << 10, MAX_SOBOL_DIM, 0).unwrap();
    for m in [1, 4, 7, 10] {
        assert_stratified(&x, m, "sobol");
    }
    let s = sobol_scrambled(1 << 10, MAX_SOBOL_DIM, 0, 42).unwrap();
    for m in [1, 4, 7, 10] {
        assert_stratified(&s, m, "scrambled sobol");
    }
    assert!(s.iter().flatten().all(|&u| (0.0..1.0).contains(&u)));
}

#[test]
fn sobol_two_dimensional_projections_are_nets() {
    // A (0, m, 2)-net in base 2: dimensions 1 and 2 of the first 2^m points put one
    // point in each of the 2^m elementary boxes 2^-a × 2^-(m−a). A check that the
    // direction numbers of dimension 2 are right, not only the marginals.
    let m = 8;
    let x = sobol(1 << m, 2, 0).unwrap();
    for a in 0..=m {
        let (na, nb) = (1usize << a, 1usize << (m - a));
        let mut seen = vec![false; 1 << m];
        for p in &x {
            let cell = (p[0] * na as f64) as usize * nb + (p[1] * nb as f64) as usize;
            assert!(!seen[cell], "box {a}: two points in cell {cell}");
            seen[cell] = true;
        }
    }
}

#[test]
fn scrambling_depends_on_the_seed_only() {
    let a = sobol_scrambled(64, 6, 0, 1).unwrap();
    assert_eq!(a, sobol_scrambled(64, 6, 0, 1).unwrap());
    assert_ne!(a, sobol_scrambled(64, 6, 0, 2).unwrap());
    assert_ne!(a, sobol(64, 6, 0).unwrap());
    // A scrambled point is uniform: its mean over many points is near 1/2.
    let big = sobol_scrambled(4096, 4, 0, 3).unwrap();
    for j in 0..4 {
        let m = big.iter().map(|p| p[j]).sum::<f64>() / 4096.0;
        assert!((m - 0.5).abs() < 1e-3, "dim {j} mean {m}");
    }
}

#[test]
fn latin_hypercube_has_one_point_per_stratum() {
    for n in [1, 7, 100, 1000] {
        let x = latin_hypercube(n, 9, 5).unwrap();
        assert_eq!(x.len(), n);
        for j in 0..9 {
            let mut count = vec![0; n];
            for p in &x {
                assert!((0.0..1.0).contains(&p[j]));
                count[(p[j] * n as f64) as usize] += 1;
            }
            assert!(count.iter().all(|&c| c == 1), "n {n} dim {j}");
        }
    }
    // The columns are permuted independently, not all alike.
    let x = latin_hypercube(50, 2, 5).unwrap();
    assert!(x
        .iter()
        .any(|p| (p[0] * 50.0) as usize != (p[1] * 50.0) as usize));
}

#[test]
fn random_designs_are_reproducible_and_uniform() {
    for design in [random, latin_hypercube] {
        let a = design(200, 5, 7).unwrap();
        assert_eq!(a, design(200, 5, 7).unwrap(), "same seed, same design");
        assert_ne!(a, design(200, 5, 8).unwrap(), "other seed, other design");
        assert!(a.iter().all(|p| p.len() == 5));
    }
    // Uniform marginals: mean 1/2 within 5 σ (σ = √(1/12/n)).
    let x = random(20_000, 3, 1).unwrap();
    for j in 0..3 {
        let m = x.iter().map(|p| p[j]).sum::<f64>() / 20_000.0;
        assert!(
            (m - 0.5).abs() < 5.0 * (1.0f64 / 12.0 / 20_000.0).sqrt(),
            "{m}"
        );
    }
    // The coordinates of a point are not the same draw reused.
    assert!(x.iter().all(|p| p[0] != p[1]));
}

#[test]
fn saltelli_layout() {
    let s = saltelli(16, 3, 9).unwrap();
    assert_eq!((s.n, s.d, s.runs()), (16, 3, 80));
    assert_eq!(s, saltelli(16, 3, 9).unwrap());
    // A and B are the two halves of one 6-dimensional scrambled Sobol' sequence.
    let base = sobol_scrambled(16, 6, 0, 9).unwrap();
    for (r, row) in base.iter().enumerate() {
        assert_eq!(s.a[r], row[..3]);
        assert_eq!(s.b[r], row[3..]);
        for i in 0..3 {
            for j in 0..3 {
                let want = if i == j { s.b[r][j] } else { s.a[r][j] };
                assert_eq!(s.ab[i][r][j], want);
            }
        }
    }
    // points(): blocks A, B, AB_0, AB_1, AB_2; split_outputs undoes it.
    let pts = s.points();
    assert_eq!(pts[0], s.a[0]);
    assert_eq!(pts[16 + 5], s.b[5]);
    assert_eq!(pts[16 * 4 + 3], s.ab[2][3]);
    let y: Vec<f64> = (0..80).map(f64::from).collect();
    let out = s.split_outputs(&y).unwrap();
    assert_eq!((out.fa[0], out.fb[0], out.fab[2][15]), (0.0, 16.0, 79.0));
    assert!(matches!(
        s.split_outputs(&y[..79]),
        Err(StatsError::LengthMismatch {
            expected: 80,
            found: 79,
            ..
        })
    ));
    assert!(saltelli(16, 33, 0).is_err());
}

#[test]
fn grid_and_size_errors() {
    let g = full_grid(&[3, 2, 4]).unwrap();
    assert_eq!(g.len(), 24);
    assert_eq!(g[23], vec![5.0 / 6.0, 0.75, 0.875]);
    assert!(matches!(
        sobol(0, 2, 0),
        Err(StatsError::EmptyDesign { .. })
    ));
    assert!(matches!(
        sobol(4, MAX_SOBOL_DIM + 1, 0),
        Err(StatsError::Dimensions { d: 65, max: 64, .. })
    ));
    assert!(random(3, 0, 0).is_err());
    assert!(full_grid(&[]).is_err());
    assert!(full_grid(&[usize::MAX, 3]).is_err());
}
