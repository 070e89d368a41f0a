//! Acceptance: the `iso2631` command on good and bad CSV files (issue 3), through the
//! library's command module (`ridesweep::cli::iso2631_cmd`).

use ridesweep::cli::iso2631_cmd::{self, evaluate, parse_duration_s, render_text, Iso2631Args};
use ridesweep::iso2631::{evaluate_csv, Weighting};
use ridesweep::Error;
use std::f64::consts::PI;
use std::io::Write;
use std::path::Path;

fn write_csv(dir: &Path, name: &str, text: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::File::create(&p)
        .unwrap()
        .write_all(text.as_bytes())
        .unwrap();
    p
}

fn sine_csv(fs: f64, secs: f64, f: f64, amp: f64) -> String {
    let mut s = String::from("t,seat,head\n");
    for n in 0..(fs * secs) as usize {
        let t = n as f64 / fs;
        let x = amp * (2.0 * PI * f * t).sin();
        s.push_str(&format!("{t:.6},{x:.9},{:.9}\n", 0.5 * x));
    }
    s
}

fn args(file: std::path::PathBuf) -> Iso2631Args {
    Iso2631Args {
        file,
        weighting: Weighting::Wk,
        exposure: 8.0 * 3600.0,
        json: true,
        start: 0.0,
        limits: None,
        columns: Vec::new(),
    }
}

/// The error must be an input error on `line` whose message contains `needle`.
fn expect_input_error(text: &str, line: Option<usize>, needle: &str) {
    let dir = tempfile::tempdir().unwrap();
    let p = write_csv(dir.path(), "bad.csv", text);
    match evaluate_csv(&p, Weighting::Wk, 0.0) {
        Err(Error::Input {
            line: l, message, ..
        }) => {
            println!("{:?}: {message}", l);
            assert_eq!(l, line, "{message}");
            assert!(message.contains(needle), "`{message}` lacks `{needle}`");
        }
        Err(e) => panic!("wrong error kind: {e}"),
        Ok(_) => panic!("accepted bad input:\n{text}"),
    }
    // The command reports it too (as an error, not a panic).
    assert!(evaluate(&args(p)).is_err());
}

#[test]
fn bad_inputs_are_errors_with_line_numbers() {
    let good = sine_csv(1000.0, 0.01, 5.0, 1.0);
    // Empty file and header only.
    expect_input_error("", Some(1), "empty file");
    expect_input_error("t,seat\n", Some(2), "no data rows");
    // One data row.
    expect_input_error("t,seat\n0,1\n", Some(2), "fewer than 2 rows");
    // No t column.
    expect_input_error("time,seat\n0,1\n0.001,2\n", Some(1), "no `t` column");
    // Only t.
    expect_input_error("t\n0\n0.001\n", Some(1), "no acceleration column");
    // Non-numeric and missing cells (line 4 = third data row).
    let mut lines: Vec<&str> = good.lines().collect();
    let bad_num = {
        let mut l = lines.clone();
        l[3] = "0.002000,abc,0.1";
        l.join("\n")
    };
    expect_input_error(&bad_num, Some(4), "`abc` is not a finite number");
    let missing = {
        let mut l = lines.clone();
        l[3] = "0.002000,,0.1";
        l.join("\n")
    };
    expect_input_error(&missing, Some(4), "missing value in column `seat`");
    let short = {
        let mut l = lines.clone();
        l[5] = "0.004000,0.1";
        l.join("\n")
    };
    expect_input_error(&short, Some(6), "2 cells where the header has 3");
    let nan = {
        let mut l = lines.clone();
        l[2] = "0.001000,NaN,0.1";
        l.join("\n")
    };
    expect_input_error(&nan, Some(3), "not a finite number");
    // Non-uniform sampling: a dropped sample at line 6, and a non-increasing start.
    lines.remove(5);
    expect_input_error(&lines.join("\n"), Some(6), "non-uniform sampling");
    expect_input_error("t,seat\n0,1\n0,2\n", Some(3), "does not increase");
    // Too slow a rate for the 80 Hz bands.
    expect_input_error("t,seat\n0,1\n0.01,2\n0.02,3\n", Some(3), "at least 250 Hz");
    // A start time after the end.
    let dir = tempfile::tempdir().unwrap();
    let p = write_csv(dir.path(), "ok.csv", &good);
    assert!(matches!(
        evaluate_csv(&p, Weighting::Wk, 100.0),
        Err(Error::Input { .. })
    ));
    // A missing file is an I/O error.
    assert!(matches!(
        evaluate_csv(&dir.path().join("none.csv"), Weighting::Wk, 0.0),
        Err(Error::Io { .. })
    ));
}

#[test]
fn small_jitter_in_t_is_accepted() {
    // Times printed to 4 decimals at 1 kHz are exact; jitter of 0.5 % of a step passes.
    let mut s = String::from("t,a\n");
    for n in 0..3000 {
        let jitter = if n % 7 == 3 { 0.000005 } else { 0.0 };
        s.push_str(&format!(
            "{:.6},{}\n",
            n as f64 / 1000.0 + jitter,
            (n % 10) as f64
        ));
    }
    let dir = tempfile::tempdir().unwrap();
    let p = write_csv(dir.path(), "jitter.csv", &s);
    let e = evaluate_csv(&p, Weighting::Wk, 0.0).unwrap();
    assert_eq!(e.rows, 3000);
    // The rate is a fit over the whole file: the jitter moves it by well under 1 ppm.
    assert!(
        (e.sample_rate_hz - 1000.0).abs() < 1e-3,
        "{}",
        e.sample_rate_hz
    );
}

#[test]
fn json_report_of_a_sine() {
    // 6.3 Hz, 1 m/s² amplitude at 1 kHz for 30 s, metrics from 10 s.
    let dir = tempfile::tempdir().unwrap();
    let p = write_csv(dir.path(), "sine.csv", &sine_csv(1000.0, 30.0, 6.3, 1.0));
    let mut a = args(p);
    a.start = 10.0;
    let report = evaluate(&a).unwrap();
    let v: serde_json::Value = serde_json::to_value(&report).unwrap();
    println!(
        "{}",
        serde_json::to_string_pretty(&v["channels"][0]).unwrap()
    );
    assert_eq!(v["sample_rate_hz"].as_f64().unwrap().round(), 1000.0);
    assert!((v["duration_s"].as_f64().unwrap() - 20.0).abs() < 1e-6);
    let seat = &v["channels"][0];
    assert_eq!(seat["name"], "seat");
    assert_eq!(seat["weighting"], "wk");
    // |Wk(6.3 Hz)| ≈ 1.05 (Table 3: 1.054 at nominal 6.3 Hz): a_w ≈ 0.74.
    let gain = ridesweep::iso2631::analog_response(Weighting::Wk, 6.3).norm();
    let aw = seat["a_w"].as_f64().unwrap();
    assert!((aw / (gain / 2f64.sqrt()) - 1.0).abs() < 0.01, "a_w {aw}");
    assert!((seat["crest_factor"].as_f64().unwrap() - 2f64.sqrt()).abs() < 0.01);
    // 0.74 m/s² is "fairly uncomfortable" (0.5–1), and inside the 8 h caution zone (0.43–0.86).
    assert_eq!(seat["comfort"], "fairly uncomfortable");
    assert_eq!(seat["health_zone"], "inside");
    // The 6.3 Hz band carries the sine's rms; FDP: 0.707 m/s² in 4–8 Hz is between the 4 h
    // (0.53) and 2.5 h (0.71) boundaries, right at 2.5 h.
    let bands = seat["bands"].as_object().unwrap();
    assert_eq!(bands.len(), 20);
    let json = serde_json::to_string(&report).unwrap();
    let pos = |k: &str| json.find(&format!("\"{k}\":")).unwrap();
    assert!(
        pos("1.25") < pos("2") && pos("8") < pos("10"),
        "bands in band order"
    );
    let b63 = bands["6.3"].as_f64().unwrap();
    assert!(
        (b63 / 2f64.sqrt().recip() - 1.0).abs() < 0.01,
        "6.3 Hz band {b63}"
    );
    let fdp = seat["fdp_allowed_hours"].as_f64().unwrap();
    assert!(fdp > 2.5 && fdp < 2.6, "fdp {fdp}");
    assert_eq!(seat["fdp_limiting_band_hz"].as_f64(), Some(6.3));
    // The head column is half the seat: half the a_w.
    let head = v["channels"][1]["a_w"].as_f64().unwrap();
    assert!((head / aw - 0.5).abs() < 1e-6);
    // The text output names every channel and band.
    let text = render_text(&report);
    println!("{text}");
    assert!(text.contains("seat") && text.contains("head") && text.contains("31.5"));
    // run() prints either form without error.
    iso2631_cmd::run(&a).unwrap();
    a.json = false;
    iso2631_cmd::run(&a).unwrap();
    // A limits file moves the caution zone: 0.745 m/s² is below a 0.8–1.6 zone.
    let limits = write_csv(
        dir.path(),
        "limits.toml",
        "health_lower_8h_ms2 = 0.8\nhealth_upper_8h_ms2 = 1.6\n",
    );
    a.limits = Some(limits);
    let r = evaluate(&a).unwrap();
    assert_eq!(
        serde_json::to_value(&r).unwrap()["channels"][0]["health_zone"],
        "below"
    );
    a.limits = Some(write_csv(dir.path(), "bad.toml", "health_lower = 0.8\n"));
    let e = evaluate(&a).unwrap_err();
    assert!(format!("{e:#}").contains("health_lower"), "{e:#}");
}

#[test]
fn exposure_parsing() {
    assert_eq!(parse_duration_s("8h"), Ok(28800.0));
    assert_eq!(parse_duration_s("30min"), Ok(1800.0));
    assert_eq!(parse_duration_s("90s"), Ok(90.0));
    assert_eq!(parse_duration_s("1.5 h"), Ok(5400.0));
    assert!(parse_duration_s("8").is_err());
    assert!(parse_duration_s("8d").is_err());
    assert!(parse_duration_s("-1h").is_err());
    assert!(parse_duration_s("xh").is_err());
}

#[test]
fn clap_parses_the_arguments() {
    use clap::Parser;
    #[derive(clap::Parser)]
    struct Cli {
        #[command(flatten)]
        args: Iso2631Args,
    }
    let c = Cli::try_parse_from([
        "x",
        "data.csv",
        "--weighting",
        "wd",
        "--exposure",
        "30min",
        "--json",
        "--start",
        "2.5",
    ])
    .unwrap();
    assert_eq!(c.args.weighting, Weighting::Wd);
    assert_eq!(c.args.exposure, 1800.0);
    assert!(c.args.json);
    assert_eq!(c.args.start, 2.5);
    let d = Cli::try_parse_from(["x", "data.csv"]).unwrap();
    assert_eq!(d.args.weighting, Weighting::Wk);
    assert_eq!(d.args.exposure, 28800.0);
    assert!(Cli::try_parse_from(["x", "data.csv", "--weighting", "wz"]).is_err());
}
