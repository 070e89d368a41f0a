//! Issue 10 items 11, 12 and 16, through the real binary: bad input to every command
//! (configs and their bases, sweeps, CSVs, `--exposure`, `--limits`, shards, merge,
//! resume, report) ends with exit 2 and one message that names the bad input (its file,
//! key and line, or the option's value) and says nothing twice: no piece of text of 20
//! characters or more appears twice in it (an error wrapped in its own Display, a
//! context that repeats its source, `Γ1 ∈ [a, b], Γ2 ∈ [a, b], …`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p.display().to_string()
}

/// The longest piece of `s` (of at least `n` characters) that appears twice, without
/// overlap, if any.
fn repeated(s: &str, n: usize) -> Option<String> {
    let c: Vec<char> = s.chars().collect();
    for i in 0..c.len().saturating_sub(n) {
        let piece: String = c[i..i + n].iter().collect();
        let rest: String = c[i + n..].iter().collect();
        if rest.contains(&piece) {
            return Some(piece);
        }
    }
    None
}

/// What is compared: the folder of the test's files left out (a path prefix that a
/// message about two files names twice is not text said twice), and serde's list of the
/// allowed names (`expected one of `a`, `b`, …`, whose names share long parts).
fn normalised(stderr: &str, dir: &Path) -> String {
    let mut s = stderr.replace(&format!("{}/", dir.display()), "");
    s = s.replace(&format!("{}/", repo().display()), "");
    s.lines()
        .map(|l| match l.find("expected one of") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

struct Case {
    what: &'static str,
    args: Vec<String>,
    /// Texts the message must contain (the bad input named).
    names: Vec<&'static str>,
    /// Texts it must not contain (a wrong place blamed).
    not: Vec<&'static str>,
}

fn case(what: &'static str, args: &[&str], names: &[&'static str]) -> Case {
    Case {
        what,
        args: args.iter().map(|s| s.to_string()).collect(),
        names: names.to_vec(),
        not: Vec::new(),
    }
}

#[test]
fn every_bad_input_gets_one_message_that_names_it_and_says_nothing_twice() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path();
    let paper = repo().join("configs/paper.toml").display().to_string();
    let study = repo()
        .join("configs/study_road_classes.toml")
        .display()
        .to_string();
    let sweep_tail = "[sweep]\ninstances = 30\n[[sweep.scenario]]\nname = \"a\"\n";
    let k = write(
        d,
        "k.toml",
        &format!("base = {paper:?}\n[vehicle]\nmass = 1\n"),
    );
    let kc = write(d, "kc.toml", "base = \"k.toml\"\n");
    let t_ = write(
        d,
        "t.toml",
        &format!("base = {paper:?}\n[simulation]\ndt_s = \"x\"\n"),
    );
    write(
        d,
        "dt.toml",
        &format!("base = {paper:?}\n[simulation]\ndt_s = 0.01\n"),
    );
    let dtc = write(d, "dtc.toml", "base = \"dt.toml\"\n");
    let nope = write(d, "m.toml", "base = \"nope.toml\"\n");
    let cy = write(d, "cy1.toml", "base = \"cy2.toml\"\n");
    write(d, "cy2.toml", "base = \"cy1.toml\"\n");
    let gauss = write(
        d,
        "gauss.toml",
        &format!(
            "base = {study:?}\n[sweep.params]\nspeed = {{ dist = \"gauss\", lo = 1.0, hi = 2.0 }}\n"
        ),
    );
    let lo = write(
        d,
        "lo.toml",
        &format!(
            "base = {study:?}\n[sweep.params]\nspeed = {{ dist = \"uniform\", lo = \"a\", hi = 2.0 }}\n"
        ),
    );
    let normal = write(
        d,
        "normal.toml",
        &format!(
            "base = {paper:?}\n{sweep_tail}[sweep.params]\nspeed = {{ dist = \"normal\", mean = 1.0, std = 50.0 }}\n"
        ),
    );
    let gamma = write(
        d,
        "gamma.toml",
        &format!(
            "base = {paper:?}\n{sweep_tail}controller = \"sliding_mode\"\n[sweep.params]\ngamma = {{ dist = \"uniform\", lo = 1e5, hi = 1e6 }}\n"
        ),
    );
    let semi = write(d, "semi.csv", "t;x\n0;1\n");
    let rows: String = (0..2000)
        .map(|i| format!("{},{}\n", i as f64 / 1000.0, (i % 7) as f64 / 10.0))
        .collect();
    let good = write(d, "good.csv", &format!("t,acc_z [m/s²]\n{rows}"));
    let dup = write(d, "dup.csv", "t,a [m/s²],a [m/s²]\n0,1,1\n0.1,1,1\n");
    let lim = write(d, "lim.toml", "foo = 1\n");
    let lim3 = write(d, "lim3.toml", "fdp_durations_h = [1.0]\n");
    let foreign = d.join("foreign");
    std::fs::create_dir(&foreign).unwrap();
    std::fs::write(foreign.join("x.txt"), "x").unwrap();
    let foreign = foreign.display().to_string();
    let missing = d.join("nonexist").display().to_string();
    let out = |n: &str| d.join(n).display().to_string();

    let mut cases = vec![
        Case {
            not: vec!["kc.toml", ": simulation:"],
            ..case(
                "unknown table in a base",
                &["modes", &kc],
                &["k.toml", "line 2", "vehicle"],
            )
        },
        case(
            "bad type",
            &["freq", &t_, "--out", &out("f")],
            &["t.toml", "line 3", "dt_s"],
        ),
        Case {
            not: vec!["sweep: sweep.", "sweep.exceedance"],
            ..case(
                "unknown distribution in a child",
                &["run", &gauss, "--out", &out("r1")],
                &["gauss.toml", "line 3", "sweep.params.speed.dist", "gauss"],
            )
        },
        Case {
            not: vec!["sweep: sweep."],
            ..case(
                "wrong type inside a sweep parameter",
                &["run", &lo, "--out", &out("r2")],
                &["lo.toml", "line 3", "sweep.params.speed.lo"],
            )
        },
        case(
            "a sampled point outside the domain",
            &["run", &normal, "--out", &out("r3"), "--backend", "cpu"],
            &["normal.toml", "line 7", "sweep.params.speed"],
        ),
        case(
            "sampled gains beyond the RK4 limit",
            &["run", &gamma, "--out", &out("r4"), "--backend", "cpu"],
            &["30 of 30", "Γ", "dt_s"],
        ),
        case("missing base", &["modes", &nope], &["m.toml", "nope.toml"]),
        case(
            "base cycle",
            &["modes", &cy],
            &["cy1.toml", "cy2.toml", "cycle"],
        ),
        Case {
            not: vec!["invalid parameter"],
            ..case(
                "dt beyond the RK4 limit, set in a base",
                &["simulate", &dtc, "--out", &out("s")],
                &["dt.toml", "line 3", "simulation.dt_s"],
            )
        },
        case(
            "missing config",
            &["modes", &out("none.toml")],
            &["none.toml"],
        ),
        case(
            "semicolon CSV",
            &["iso2631", &semi],
            &["semi.csv", "semicolon"],
        ),
        case(
            "duplicate columns",
            &["iso2631", &dup],
            &["dup.csv", "a [m/s²]"],
        ),
        case(
            "bad exposure",
            &["iso2631", &good, "--exposure", "1e9h"],
            &["1e9h", "24 h"],
        ),
        Case {
            not: vec!["<assessment limits>"],
            ..case(
                "unknown limits key",
                &["iso2631", &good, "--limits", &lim],
                &["lim.toml", "line 1", "foo"],
            )
        },
        case(
            "invalid limits",
            &["iso2631", &good, "--limits", &lim3],
            &["lim3.toml", "line 1", "fdp_durations_h"],
        ),
        case(
            "missing limits",
            &["iso2631", &good, "--limits", &out("nolim.toml")],
            &["nolim.toml"],
        ),
        case(
            "bad shard",
            &["run", &study, "--shard", "3/2", "--out", &out("r5")],
            &["3/2"],
        ),
        case(
            "run into a foreign folder",
            &["run", &study, "--out", &foreign],
            &["foreign"],
        ),
        case(
            "resume a foreign folder",
            &["run", &study, "--out", &foreign, "--resume"],
            &["foreign"],
        ),
        case(
            "merge a foreign folder",
            &["merge", "--out", &out("m"), &foreign, &missing],
            &["foreign"],
        ),
        case("report of no run", &["report", &missing], &["nonexist"]),
        case(
            "biodynamics of a bad config",
            &["biodynamics", &k, "--out", &out("b")],
            &["k.toml", "vehicle"],
        ),
        case(
            "nonsense tolerance",
            &["validate", &paper, "--tolerance", "nan"],
            &["nan", "--tolerance"],
        ),
        case(
            "zero steps",
            &["bench", &paper, "--steps", "0"],
            &["--steps"],
        ),
    ];
    let mut bad = Vec::new();
    for c in cases.drain(..) {
        let o = Command::new(env!("CARGO_BIN_EXE_ridesweep"))
            .args(&c.args)
            .current_dir(d)
            .env("XDG_RUNTIME_DIR", d)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr).into_owned();
        let norm = normalised(&err, d);
        let mut say = |why: String| bad.push(format!("{}: {why}\n    {}", c.what, err.trim()));
        if o.status.code() != Some(2) {
            say(format!("exit {:?}, not 2", o.status.code()));
        }
        if !err.contains("error: ") {
            say("no error message".into());
        }
        if let Some(p) = repeated(&norm, 20) {
            say(format!("says `{p}` twice"));
        }
        for n in &c.names {
            if !err.contains(n) {
                say(format!("does not name `{n}`"));
            }
        }
        for n in &c.not {
            if err.contains(n) {
                say(format!("blames `{n}`"));
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

/// The repetition check itself finds what the sampled-point error used to say.
#[test]
fn the_repetition_check_finds_a_message_inside_itself() {
    let old = "error: invalid parameter `sweep.params.speed`: a sampled point is invalid: \
               invalid parameter `sweep.params.speed`: value -33.1 is outside its domain";
    assert!(repeated(old, 20).is_some());
    let old_gamma = "among those, Γ1 ∈ [147574.37734372338, 951506.426559832] 1/s, Γ2 ∈ \
                     [147574.37734372338, 951506.426559832]";
    assert!(repeated(old_gamma, 20).is_some());
    assert!(repeated("error: a.toml: line 3: model.m5: must be > 0, got -1", 20).is_none());
}
