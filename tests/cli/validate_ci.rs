//! `ridesweep validate` as another project's CI runs it: JUnit XML that an independent
//! parser (roxmltree) reads, with one test case per metric family; a Markdown summary;
//! exit 0 passed, 1 failed (with <failure> elements), 2 for nonsense options — refused
//! before anything is computed. The GPU runs are real (llvmpipe where no GPU exists).

use crate::common::gpu_support;

use std::path::Path;
use std::process::Output;

use ridesweep::gpu::validation_report::family_of;

fn validate(args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_ridesweep"))
        .arg("validate")
        .arg("configs/paper.toml")
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("XDG_RUNTIME_DIR", std::env::temp_dir())
        .output()
        .expect("ridesweep runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// The families the JUnit file must hold, in column order, and the divergence case.
fn expected_cases() -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for n in ridesweep::sim::metric_names() {
        let f = family_of(&n);
        if !v.contains(&f) {
            v.push(f);
        }
    }
    v.push("divergence agreement".into());
    v
}

/// Checks the JUnit document's structure; returns the names of the failed cases.
fn check_junit(path: &Path, instances: usize, tolerance: &str) -> Vec<String> {
    let text = std::fs::read_to_string(path).unwrap();
    let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "testsuites");
    let suites: Vec<_> = root
        .children()
        .filter(|n| n.has_tag_name("testsuite"))
        .collect();
    assert_eq!(suites.len(), 1);
    let suite = suites[0];
    let prop = |name: &str| {
        suite
            .descendants()
            .find(|n| n.has_tag_name("property") && n.attribute("name") == Some(name))
            .and_then(|n| n.attribute("value"))
            .map(String::from)
    };
    assert_eq!(prop("instances").as_deref(), Some(&*instances.to_string()));
    assert_eq!(prop("tolerance").as_deref(), Some(tolerance));
    let cases: Vec<_> = suite
        .children()
        .filter(|n| n.has_tag_name("testcase"))
        .collect();
    let names: Vec<String> = cases
        .iter()
        .map(|c| c.attribute("name").unwrap().to_string())
        .collect();
    assert_eq!(names, expected_cases());
    assert_eq!(suite.attribute("tests"), Some(&*cases.len().to_string()));
    let mut failed = Vec::new();
    for c in &cases {
        let name = c.attribute("name").unwrap();
        let out = c
            .children()
            .find(|n| n.has_tag_name("system-out"))
            .and_then(|n| n.text())
            .unwrap_or_else(|| panic!("{name}: no system-out"));
        if name != "divergence agreement" && !c.children().any(|n| n.has_tag_name("skipped")) {
            // The worst difference, the tolerance and the instance that set it.
            assert!(out.contains("worst relative difference"), "{name}: {out}");
            assert!(
                out.contains(&format!("tolerance {tolerance}")),
                "{name}: {out}"
            );
            assert!(
                out.contains("at instance ") && out.contains("road seed"),
                "{name}: {out}"
            );
        }
        if let Some(f) = c.children().find(|n| n.has_tag_name("failure")) {
            assert!(
                f.attribute("message").unwrap().contains("tolerance"),
                "{name}"
            );
            failed.push(name.to_string());
        }
    }
    assert_eq!(
        suite.attribute("failures"),
        Some(&*failed.len().to_string())
    );
    assert_eq!(root.attribute("failures"), Some(&*failed.len().to_string()));
    failed
}

#[test]
fn a_passing_run_writes_junit_and_a_summary_and_a_forced_failure_exits_1() {
    if gpu_support::context().is_none() {
        return;
    }
    let t = tempfile::tempdir().unwrap();
    let (xml, md) = (t.path().join("v.xml"), t.path().join("s.md"));
    let (xs, ms) = (xml.to_str().unwrap(), md.to_str().unwrap());
    let common = [
        "--instances",
        "2",
        "--duration",
        "1.5",
        "--junit",
        xs,
        "--summary",
        ms,
    ];

    let o = validate(&common);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(check_junit(&xml, 2, "1e-3").is_empty());
    let summary = std::fs::read_to_string(&md).unwrap();
    assert!(
        summary.starts_with("### ridesweep validate: PASSED"),
        "{summary}"
    );
    for case in expected_cases() {
        assert!(
            summary.contains(&format!("| {case} |")),
            "{case} missing: {summary}"
        );
    }

    // The same run with an impossible tolerance: exit 1, <failure> elements, and the files
    // of the passing run replaced (validate wrote them).
    let mut forced = common.to_vec();
    forced.extend(["--tolerance", "1e-12"]);
    let o = validate(&forced);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(stderr(&o).contains("validation failed"), "{}", stderr(&o));
    let failed = check_junit(&xml, 2, "1e-12");
    // f32 against f64: every family that has a number differs by more than 1e-12.
    assert!(failed.len() >= 10, "{failed:?}");
    assert!(failed.iter().any(|f| f == "a_w") && failed.iter().any(|f| f == "vdv"));
    let summary = std::fs::read_to_string(&md).unwrap();
    assert!(summary.starts_with("### ridesweep validate: FAILED"));
    assert!(summary.contains("**FAIL**"));
}

#[test]
fn nonsense_options_exit_2_before_anything_runs() {
    for (args, says) in [
        (&["--tolerance=-1"][..], "finite number > 0"),
        (&["--tolerance", "nan"][..], "finite number > 0"),
        (&["--tolerance", "inf"][..], "finite number > 0"),
        (&["--tolerance", "0"][..], "finite number > 0"),
        (&["--instances", "0"][..], "at least 1"),
        (&["--instances=-3"][..], "--instances"),
        (&["--duration", "0"][..], "finite number > 0"),
        // Shorter than the start of the metrics window (ramp + axle delay).
        (&["--duration", "0.2"][..], "--duration 0.2"),
    ] {
        let o = validate(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(says), "{args:?}: {}", stderr(&o));
    }
    // A file that validate did not write is not overwritten.
    let t = tempfile::tempdir().unwrap();
    let mine = t.path().join("notes.xml");
    std::fs::write(&mine, "<notes>mine</notes>\n").unwrap();
    let o = validate(&["--junit", mine.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not overwritten"), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(&mine).unwrap(),
        "<notes>mine</notes>\n"
    );
}
