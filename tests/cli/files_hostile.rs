//! Issue 17, files as a hostile user names them: validate's --summary/--junit onto links,
//! devices and each other (item 4), profiles separated by semicolons or tabs or opened by
//! a byte-order mark (item 18), and a config reached through a symbolic link (item 19).

use crate::hostile_support;

use std::os::unix::fs::{symlink, FileTypeExt};
use std::path::Path;

use hostile_support::{ridesweep, s};

/// validate on 2 instances of 1 s (a few seconds on llvmpipe).
fn validate(extra: &[&str]) -> hostile_support::Outcome {
    let mut args = vec![
        "validate",
        "configs/paper.toml",
        "--instances",
        "2",
        "--duration",
        "1.0",
    ];
    args.extend_from_slice(extra);
    ridesweep(&args, 300.0)
}

#[test]
fn item4_two_outputs_never_share_a_path() {
    let t = tempfile::tempdir().unwrap();
    let x = t.path().join("x.md");
    validate(&["--junit", s(&x), "--summary", s(&x)])
        .refused_with("--junit X --summary X", &["same file"]);
    // The same file under two names (a link to it) is the same file too.
    std::fs::write(&x, "").unwrap();
    let link = t.path().join("link.md");
    symlink(&x, &link).unwrap();
    validate(&["--junit", s(&x), "--summary", s(&link)])
        .refused_with("--junit X --summary link-to-X", &["same file"]);
}

#[test]
fn item4_outputs_go_through_links_and_into_devices() {
    let t = tempfile::tempdir().unwrap();
    // A link to a file: the file gets the summary, the link stays a link.
    let target = t.path().join("target.md");
    let link = t.path().join("summary.md");
    symlink("target.md", &link).unwrap();
    // A device node of our own (the null device), so that a failure cannot replace /dev/null.
    let dev = t.path().join("null");
    let made = std::process::Command::new("mknod")
        .args([s(&dev), "c", "1", "3"])
        .status()
        .is_ok_and(|st| st.success());
    let junit = if made {
        dev.clone()
    } else {
        t.path().join("junit.xml")
    };
    let o = validate(&["--summary", s(&link), "--junit", s(&junit)]);
    assert!(o.code == Some(0) || o.code == Some(1), "{o:?}");
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink(),
        "the link was replaced by a file"
    );
    let text = std::fs::read_to_string(&target).expect("the link's target written");
    assert!(text.starts_with("### ridesweep validate:"), "{text}");
    if made {
        let ft = std::fs::symlink_metadata(&dev).unwrap().file_type();
        assert!(ft.is_char_device(), "the device was replaced by a {ft:?}");
    } else {
        eprintln!("mknod unavailable: the device half is not checked");
    }
}

fn profile(
    dir: &Path,
    name: &str,
    text: &str,
) -> ridesweep::Result<ridesweep::road::MeasuredProfile> {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    ridesweep::road::MeasuredProfile::load(&p)
}

#[test]
fn item18_profiles_say_which_separator_they_use() {
    let t = tempfile::tempdir().unwrap();
    let rows = |sep: &str| -> String {
        (0..50)
            .map(|k| format!("{}{sep}{}{sep}0.001\n", k as f64 * 0.1, 0.002))
            .collect()
    };
    for (name, sep, said) in [("semi.csv", ";", "semicolons"), ("tab.csv", "\t", "tabs")] {
        let e = profile(
            t.path(),
            name,
            &format!("distance_m{sep}left_m{sep}right_m\n{}", rows(sep)),
        )
        .expect_err(name);
        let m = e.to_string();
        assert!(m.contains(said) && m.contains(name), "{m}");
        assert!(!m.contains("0 data rows"), "{m}");
    }
    // A byte-order mark before a header-less file is not an invisible character in a cell.
    let p = profile(t.path(), "bom.csv", &format!("\u{feff}{}", rows(",")))
        .expect("a BOM before the data rows");
    assert_eq!(p.distance.len(), 50);
    // A second row of words is an error, not a second header.
    let e = profile(
        t.path(),
        "words.csv",
        &format!("d,l,r\n{}x,y,z\n", rows(",")),
    )
    .expect_err("words");
    assert!(e.to_string().contains("not a finite number"), "{e}");
}

#[test]
fn item19_a_config_through_a_link_builds_on_the_files_neighbours() {
    let t = tempfile::tempdir().unwrap();
    let real = t.path().join("real");
    let elsewhere = t.path().join("elsewhere");
    std::fs::create_dir_all(&real).unwrap();
    std::fs::create_dir_all(&elsewhere).unwrap();
    std::fs::copy(
        hostile_support::repo().join("configs/paper.toml"),
        real.join("paper.toml"),
    )
    .unwrap();
    std::fs::write(
        real.join("study.toml"),
        "base = \"paper.toml\"\n[simulation]\nduration_s = 2.0\n",
    )
    .unwrap();
    let link = elsewhere.join("study.toml");
    symlink(real.join("study.toml"), &link).unwrap();
    let cfg =
        ridesweep::config::load_config(&link).expect("base read beside the file, not the link");
    assert_eq!(cfg.simulation.duration_s, 2.0);
    ridesweep(&["modes", s(&link)], 60.0).ok("modes through a link");
}
