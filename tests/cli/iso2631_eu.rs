//! `ridesweep iso2631 FILE.csv` reports the EU Directive 2002/44/EC figures of measured
//! data: A(8) from its a_w for the given daily exposure, and the hours to the action value.

use crate::common;

#[test]
fn iso2631_prints_and_jsons_the_directive_figures() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sine.csv");
    let fs = 500.0;
    let mut text = String::from("t,z\n");
    for n in 0..(40.0 * fs) as usize {
        let t = n as f64 / fs;
        text.push_str(&format!(
            "{t},{}\n",
            1.2 * (std::f64::consts::TAU * 4.0 * t).sin()
        ));
    }
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let out = common::ridesweep(&["iso2631", p, "--exposure", "2h", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let a_w = v["channels"][0]["a_w"].as_f64().unwrap();
    let eu = &v["eu_directive_2002_44"][0];
    let a8 = eu["a8"].as_f64().unwrap();
    // A(8) = a_w·√(2 h / 8 h); the A(8) form reaches 0.5 m/s² after 8 h·(0.5/a_w)².
    assert!((a8 - 0.5 * a_w).abs() < 1e-12, "{a8} vs {a_w}");
    let h = eu["hours_to_eav"].as_f64().unwrap();
    assert!(h <= 8.0 * (0.5 / a_w).powi(2) + 1e-9);
    let out = common::ridesweep(&["iso2631", p]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("EU Directive 2002/44/EC, daily exposure 8 h"),
        "{text}"
    );
    assert!(
        text.lines()
            .any(|l| l.starts_with("z ") && l.contains("A(8)")),
        "{text}"
    );
}
