//! Spearman rank correlation and standardised regression coefficients.

use ridesweep::stats::{
    latin_hypercube, pearson, ranks, spearman, spearman_inputs, src, StatsError,
};

#[test]
fn average_ranks_for_ties() {
    assert_eq!(
        ranks(&[10.0, 20.0, 10.0, 30.0, 20.0, 20.0]).unwrap(),
        vec![1.5, 4.0, 1.5, 6.0, 4.0, 4.0]
    );
}

#[test]
fn spearman_of_a_monotone_nonlinear_relation_is_one() {
    let x: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
    let y: Vec<f64> = x.iter().map(|v| v.exp()).collect();
    assert_eq!(spearman(&x, &y).unwrap(), 1.0);
    // Pearson sees the curvature.
    assert!(pearson(&x, &y).unwrap() < 0.95);
    let z: Vec<f64> = x.iter().map(|v| -v.powi(3)).collect();
    assert_eq!(spearman(&x, &z).unwrap(), -1.0);
}

#[test]
fn spearman_with_ties_matches_a_hand_computation() {
    // x ranks 1,2,3,4,5; y ranks 1, 2.5, 2.5, 4, 5:
    // ρ = Pearson of the ranks = 4.5 / √(10·9.5) = 0.461690...·(…): computed below.
    let x = [1.0, 2.0, 3.0, 4.0, 5.0];
    let y = [1.0, 3.0, 3.0, 4.0, 9.0];
    // Centred ranks: x: −2 −1 0 1 2; y: −2, −0.5, −0.5, 1, 2 → Σxy = 4+0.5+0+1+4 = 9.5,
    // Σx² = 10, Σy² = 4+0.25+0.25+1+4 = 9.5 → ρ = 9.5/√95 = 0.97467943...
    let want = 9.5 / 95.0f64.sqrt();
    assert!((spearman(&x, &y).unwrap() - want).abs() < 1e-14);
}

#[test]
fn src_recovers_linear_coefficients() {
    // y = 3 + 2 x1 − 1 x2 + 0.5 x3 + 0 x4 exactly, with x_j uniform on [0, 1)·w_j.
    let w = [1.0, 2.0, 4.0, 1.0];
    let design = latin_hypercube(500, 4, 3).unwrap();
    let x: Vec<Vec<f64>> = design
        .iter()
        .map(|p| p.iter().zip(&w).map(|(u, w)| u * w).collect())
        .collect();
    let c = [2.0, -1.0, 0.5, 0.0];
    let y: Vec<f64> = x
        .iter()
        .map(|p| 3.0 + p.iter().zip(&c).map(|(a, b)| a * b).sum::<f64>())
        .collect();
    let r = src(&x, &y).unwrap();
    // SRC_j = c_j·std(x_j)/std(y), with the sample stds.
    let sd = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (v.iter().map(|a| (a - m).powi(2)).sum::<f64>() / (v.len() - 1) as f64).sqrt()
    };
    let sy = sd(&y);
    for j in 0..4 {
        let col: Vec<f64> = x.iter().map(|p| p[j]).collect();
        let want = c[j] * sd(&col) / sy;
        assert!(
            (r.coefficients[j] - want).abs() < 1e-10,
            "SRC{j} = {} want {want}",
            r.coefficients[j]
        );
    }
    assert!((r.r_squared - 1.0).abs() < 1e-12);
    // With noise-free data the signs and order are those of c_j·w_j: 2, −2, 2, 0.
    assert!(r.coefficients[1] < 0.0 && r.coefficients[3].abs() < 1e-10);

    // A monotone nonlinear term lowers R² below 1 while ρ stays high.
    let y2: Vec<f64> = x.iter().map(|p| p[0] + p[1].powi(4)).collect();
    let r2 = src(&x, &y2).unwrap();
    assert!(
        r2.r_squared < 0.95 && r2.r_squared > 0.5,
        "{}",
        r2.r_squared
    );
    let rho = spearman_inputs(&x, &y2).unwrap();
    assert_eq!(rho.len(), 4);
    println!("R² = {}, ρ = {rho:?}", r2.r_squared);
    assert!(rho[1] > 0.9 && rho[2].abs() < 0.15, "{rho:?}");
}

#[test]
fn degenerate_inputs_are_errors() {
    let x: Vec<Vec<f64>> = (0..10).map(|i| vec![i as f64, 1.0]).collect();
    let y: Vec<f64> = (0..10).map(|i| i as f64).collect();
    let e = src(&x, &y).unwrap_err();
    assert!(e.to_string().contains("input 1"), "{e}");
    let e = spearman_inputs(&x, &y).unwrap_err();
    assert!(e.to_string().contains("input 1"), "{e}");
    let collinear: Vec<Vec<f64>> = (0..10)
        .map(|i| vec![i as f64, 2.0 * i as f64 + 1.0])
        .collect();
    assert!(matches!(
        src(&collinear, &y),
        Err(StatsError::Collinear { .. })
    ));
    assert!(matches!(
        spearman(&[1.0, 2.0], &[1.0]),
        Err(StatsError::LengthMismatch { .. })
    ));
    assert!(src(&x[..3], &y[..3]).is_err());
}

#[test]
fn small_spread_far_from_zero_is_not_constant() {
    // Values 1e9 + i: a variance threshold relative to Σx² would call this constant.
    let x: Vec<Vec<f64>> = (0..10).map(|i| vec![1e9 + i as f64]).collect();
    let y: Vec<f64> = (0..10)
        .map(|i| 2.0 * i as f64 + ((i * 7) % 3) as f64)
        .collect();
    let r = src(&x, &y).unwrap();
    assert!(r.coefficients[0] > 0.9, "{:?}", r.coefficients);
    assert!(pearson(&[1e9, 1e9 + 1.0, 1e9 + 2.0], &[1.0, 2.0, 3.0]).unwrap() > 0.999_999);
}
