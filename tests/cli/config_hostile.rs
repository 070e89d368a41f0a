//! Issue 10, config errors that say what is wrong and where: type errors keep key and
//! line (item 11), errors name the right key (item 12), a child's `class` replaces its
//! base's `c` (item 13), base chains too deep or cyclic are told apart (item 16).

use crate::common;

use ridesweep::config::load_config;
use std::path::Path;

fn write(dir: &Path, name: &str, body: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p
}

fn on_paper(body: &str) -> String {
    format!(
        "base = {:?}\n{body}",
        common::repo().join("configs/paper.toml").to_str().unwrap()
    )
}

fn err(dir: &Path, body: &str) -> String {
    let p = write(dir, "child.toml", body);
    match ridesweep::sweep::load(&p, None) {
        Err(e) => e.to_string(),
        Ok(_) => match load_config(&p) {
            Err(e) => e.to_string(),
            Ok(_) => panic!("accepted:\n{body}"),
        },
    }
}

#[test]
fn type_errors_name_the_key_and_line() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let cases: [(&str, &str, &str); 7] = [
        (
            "[model]\nm5 = \"heavy\"\n",
            "line 3: model.m5: invalid type",
            "based",
        ),
        (
            "[model]\nm_wheel = [1.0, 2.0]\n",
            "line 3: model.m_wheel: invalid length 2",
            "based",
        ),
        (
            "[controller]\nkind = \"smc\"\n",
            "line 3: controller.kind: unknown variant `smc`",
            "based",
        ),
        (
            "[sweep]\ninstances = 16.5\n",
            "line 3: sweep.instances: invalid type: floating point",
            "based",
        ),
        (
            "[sweep]\ninstances = 4\nseed = -1\n",
            "line 4: sweep.seed: invalid value",
            "based",
        ),
        (
            "[model]\nm5 = \"heavy\"\n",
            "line 2: model.m5: invalid type",
            "alone",
        ),
        (
            "[model]\nm_wheel = [1.0,\n  2.0]\n",
            "line 2: model.m_wheel: invalid length 2",
            "alone",
        ),
    ];
    for (body, want, how) in cases {
        let text = if how == "based" {
            on_paper(body)
        } else {
            body.to_string()
        };
        let e = err(d, &text);
        assert!(e.contains("child.toml") && e.contains(want), "{body}: {e}");
        assert!(!e.contains(": : "), "{body}: {e}");
    }
    let e = err(d, "");
    assert!(
        e.contains("the file is empty") && !e.contains(": : "),
        "{e}"
    );
}

#[test]
fn errors_blame_the_key_that_is_wrong() {
    let t = tempfile::tempdir().unwrap();
    let e = err(t.path(), &on_paper("[simulation]\nduration_s = 1e9\n"));
    assert!(
        e.contains("child.toml")
            && e.contains("line 3: simulation.duration_s")
            && e.contains("steps"),
        "{e}"
    );
    assert!(!e.contains("dt_s:"), "{e}");
}

#[test]
fn a_childs_class_replaces_its_bases_c_and_back() {
    let t = tempfile::tempdir().unwrap();
    let p = write(t.path(), "b.toml", &on_paper("[road]\nclass = \"B\"\n"));
    let cfg = load_config(&p).unwrap();
    assert_eq!(cfg.road.class.as_deref(), Some("B"));
    assert_eq!(cfg.road.c, None);
    let scn = ridesweep::sim::Scenario::new(cfg.clone()).unwrap();
    let want = ridesweep::road::spectrum::c_of_class("B", cfg.road.w).unwrap();
    assert_eq!(scn.base_c().unwrap(), want);
    // And a grandchild's `c` replaces the class again.
    let q = write(
        t.path(),
        "c.toml",
        "base = \"b.toml\"\n[road]\nc = 2.0e-6\n",
    );
    let cfg = load_config(&q).unwrap();
    assert_eq!((cfg.road.c, cfg.road.class), (Some(2.0e-6), None));
    // Both in one file is still refused.
    let e = err(t.path(), &on_paper("[road]\nclass = \"B\"\nc = 1e-6\n"));
    assert!(e.contains("either `c` or `class`"), "{e}");
}

#[test]
fn deep_base_chains_and_cycles_are_told_apart() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    std::fs::copy(common::repo().join("configs/paper.toml"), d.join("c0.toml")).unwrap();
    for k in 1..=9 {
        write(
            d,
            &format!("c{k}.toml"),
            &format!("base = \"c{}.toml\"\n", k - 1),
        );
    }
    let e = load_config(&d.join("c9.toml")).unwrap_err().to_string();
    assert!(e.contains("more than 8 nested `base` files"), "{e}");
    assert!(!e.contains("cycle"), "{e}");
    write(d, "x.toml", "base = \"y.toml\"\n");
    write(d, "y.toml", "base = \"x.toml\"\n");
    let e = load_config(&d.join("x.toml")).unwrap_err().to_string();
    assert!(
        e.contains("form a cycle") && e.contains("x.toml") && e.contains("y.toml"),
        "{e}"
    );
}
