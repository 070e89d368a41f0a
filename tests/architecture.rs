//! The layering the code keeps, read from its `use` lines and paths: no import loop
//! between the files of one folder, and nothing in `src/sweep/` reaching into
//! `src/report/` (the report reads a run's results; the sweep never calls its
//! presentation).
//!
//! Every `crate::…` and `super::…` path in a file (in `use` lines and inline, comments
//! left out) is resolved to the file of the longest module prefix that exists.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// A module path, e.g. `["sweep", "runner"]`; the crate root is `[]`.
type ModPath = Vec<String>;

/// Source files of the library by module path.
fn modules(src: &Path) -> BTreeMap<ModPath, PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for e in std::fs::read_dir(dir).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }
    let mut files = Vec::new();
    walk(src, &mut files);
    let mut m = BTreeMap::new();
    for f in files {
        let rel = f.strip_prefix(src).unwrap();
        let mut parts: Vec<String> = rel
            .iter()
            .map(|s| s.to_string_lossy().into_owned())
            .collect();
        let last = parts.pop().unwrap();
        match last.as_str() {
            "main.rs" if parts.is_empty() => continue, // the binary, not the library
            "lib.rs" if parts.is_empty() => {}
            "mod.rs" => {}
            other => parts.push(other.trim_end_matches(".rs").to_string()),
        }
        m.insert(parts, f);
    }
    m
}

/// The code of a file without its comments (line comments and `/* */` blocks).
fn strip_comments(text: &str) -> String {
    let mut out = String::new();
    let mut in_block = false;
    for line in text.lines() {
        let mut l = line;
        let mut kept = String::new();
        loop {
            if in_block {
                match l.find("*/") {
                    Some(i) => {
                        in_block = false;
                        l = &l[i + 2..];
                    }
                    None => break,
                }
            } else {
                let lc = l.find("//");
                let bc = l.find("/*");
                match (lc, bc) {
                    (Some(a), Some(b)) if b < a => {
                        kept.push_str(&l[..b]);
                        in_block = true;
                        l = &l[b + 2..];
                    }
                    (Some(a), _) => {
                        kept.push_str(&l[..a]);
                        break;
                    }
                    (None, Some(b)) => {
                        kept.push_str(&l[..b]);
                        in_block = true;
                        l = &l[b + 2..];
                    }
                    (None, None) => {
                        kept.push_str(l);
                        break;
                    }
                }
            }
        }
        out.push_str(&kept);
        out.push('\n');
    }
    out
}

fn is_ident(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Reads `a::b::c` (and `{x, y::z}` groups one level deep) from the start of `s`: every
/// path it names, as segments.
fn read_paths(s: &str) -> Vec<Vec<String>> {
    let mut segs = Vec::new();
    let mut rest = s;
    if rest.starts_with('{') {
        return group(&segs, &rest[1..]);
    }
    loop {
        let n = rest.find(|c: char| !is_ident(c)).unwrap_or(rest.len());
        if n == 0 {
            break;
        }
        segs.push(rest[..n].to_string());
        rest = &rest[n..];
        if let Some(r) = rest.strip_prefix("::") {
            rest = r.trim_start();
            if let Some(g) = rest.strip_prefix('{') {
                return group(&segs, g);
            }
        } else {
            break;
        }
    }
    vec![segs]
}

/// The paths of a `{a, b::c}` group (`g` is what follows the `{`) under `prefix`.
fn group(prefix: &[String], g: &str) -> Vec<Vec<String>> {
    let end = g.find('}').unwrap_or(g.len());
    g[..end]
        .split(',')
        .map(|item| {
            let mut p = prefix.to_vec();
            for inner in read_paths(item.trim()) {
                p.extend(inner);
            }
            p
        })
        .collect()
}

/// Inline modules (`mod name { … }`) of a file: (start, end, name) by byte offsets, found
/// by brace matching (braces in strings are balanced in this code base's format strings).
fn inline_modules(code: &str) -> Vec<(usize, usize, String)> {
    let mut out = Vec::new();
    for (i, _) in code.match_indices("mod ") {
        if i > 0 && is_ident(code[..i].chars().next_back().unwrap()) {
            continue;
        }
        let rest = &code[i + 4..];
        let n = rest.find(|c: char| !is_ident(c)).unwrap_or(rest.len());
        let after = rest[n..].trim_start();
        if n == 0 || !after.starts_with('{') {
            continue;
        }
        let open = code.len() - after.len();
        let mut depth = 0usize;
        let mut end = code.len();
        for (k, c) in code[open..].char_indices() {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        end = open + k;
                        break;
                    }
                }
                _ => {}
            }
        }
        out.push((open, end, rest[..n].to_string()));
    }
    out
}

/// Module paths a file (module `file_mod`) refers to, unresolved: absolute segment lists.
fn references(file_mod: &ModPath, code: &str) -> Vec<Vec<String>> {
    let inline = inline_modules(code);
    // The module a position of the file is in: the file's, plus the inline modules around.
    let module_at = |i: usize| -> ModPath {
        let mut m = file_mod.clone();
        m.extend(
            inline
                .iter()
                .filter(|(a, b, _)| *a < i && i < *b)
                .map(|(_, _, n)| n.clone()),
        );
        m
    };
    let mut refs = Vec::new();
    for (i, _) in code.match_indices("::") {
        // The word just before `::`.
        let before = &code[..i];
        let start = before
            .rfind(|c: char| !is_ident(c))
            .map(|k| k + 1)
            .unwrap_or(0);
        let head = &before[start..];
        // Only the first `::` of a path starts one (crate:: / super::).
        if start >= 2 && &code[start - 2..start] == "::" {
            continue;
        }
        let base: ModPath = match head {
            "crate" => Vec::new(),
            "super" => {
                // The module of `src/x/a.rs` is x::a and of `src/x/mod.rs` x: either
                // way `super` is the module's parent.
                let mut b = module_at(i);
                b.pop();
                b
            }
            _ => continue,
        };
        let mut rest = &code[i + 2..];
        let mut base = base;
        while let Some(r) = rest.strip_prefix("super::") {
            base.pop();
            rest = r;
        }
        for p in read_paths(rest) {
            let mut full = base.clone();
            full.extend(p);
            refs.push(full);
        }
    }
    // `use child::…` (and `use self::…`): relative to the file's own module. Other crates
    // (`use std::…`) resolve to the file itself and are dropped by the caller.
    for (i, _) in code.match_indices("use ") {
        if i > 0 && is_ident(code[..i].chars().next_back().unwrap()) {
            continue;
        }
        let rest = code[i + 4..].trim_start();
        let rest = rest.strip_prefix("self::").unwrap_or(rest);
        if rest.starts_with("crate::") || rest.starts_with("super::") {
            continue;
        }
        for p in read_paths(rest) {
            let mut full = module_at(i);
            full.extend(p);
            refs.push(full);
        }
    }
    refs
}

/// The module (with a file) a path lands in: its longest prefix that is a module.
fn resolve(mods: &BTreeMap<ModPath, PathBuf>, path: &[String]) -> Option<ModPath> {
    (0..=path.len())
        .rev()
        .map(|n| path[..n].to_vec())
        .find(|p| mods.contains_key(p))
}

/// The code of a file as the reader sees it: comments and unit-test modules (at the end
/// of a file by convention, modules of their own whose `super` is the file) left out.
fn code_of(file: &Path) -> String {
    let text = std::fs::read_to_string(file).unwrap();
    strip_comments(text.split("#[cfg(test)]").next().unwrap_or(""))
}

/// Items a folder's `mod.rs` (or `lib.rs`) re-exports (`pub use child::Item`), by module:
/// item name → the module that defines it. A path through a re-export is a dependency on
/// the file that defines the item, not on `mod.rs`.
fn reexports(mods: &BTreeMap<ModPath, PathBuf>) -> BTreeMap<ModPath, BTreeMap<String, ModPath>> {
    let mut out: BTreeMap<ModPath, BTreeMap<String, ModPath>> = BTreeMap::new();
    for (m, file) in mods {
        let code = code_of(file);
        for (i, _) in code.match_indices("pub use ") {
            for p in read_paths(code[i + 8..].trim_start()) {
                let Some((item, path)) = p.split_last() else {
                    continue;
                };
                let mut full = m.clone();
                full.extend(path.iter().cloned());
                if let Some(t) = resolve(mods, &full) {
                    if &t != m {
                        out.entry(m.clone()).or_default().insert(item.clone(), t);
                    }
                }
            }
        }
    }
    out
}

/// Edges file → file of the library (self-references left out).
fn graph(src: &Path) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    let mods = modules(src);
    let re = reexports(&mods);
    let mut g: BTreeMap<PathBuf, BTreeSet<PathBuf>> = BTreeMap::new();
    for (m, file) in &mods {
        let code = code_of(file);
        let e = g.entry(file.clone()).or_default();
        for r in references(m, &code) {
            let Some(mut t) = resolve(&mods, &r) else {
                continue;
            };
            if let Some(via) = r.get(t.len()).and_then(|item| re.get(&t)?.get(item)) {
                t = via.clone();
            }
            if &t != m {
                e.insert(mods[&t].clone());
            }
        }
    }
    g
}

/// A cycle among the edges that stay within one folder, if any (as its files).
fn folder_cycle(g: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> Option<Vec<PathBuf>> {
    let same = |a: &PathBuf, b: &PathBuf| a.parent() == b.parent();
    // Depth-first search with colours: 0 new, 1 on the stack, 2 done.
    fn dfs(
        n: &PathBuf,
        g: &BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        same: &dyn Fn(&PathBuf, &PathBuf) -> bool,
        colour: &mut BTreeMap<PathBuf, u8>,
        stack: &mut Vec<PathBuf>,
    ) -> Option<Vec<PathBuf>> {
        colour.insert(n.clone(), 1);
        stack.push(n.clone());
        for t in g.get(n).into_iter().flatten().filter(|t| same(n, t)) {
            match colour.get(t).copied().unwrap_or(0) {
                1 => {
                    let k = stack.iter().position(|x| x == t).unwrap();
                    let mut c = stack[k..].to_vec();
                    c.push(t.clone());
                    return Some(c);
                }
                0 => {
                    if let Some(c) = dfs(t, g, same, colour, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        colour.insert(n.clone(), 2);
        None
    }
    let mut colour = BTreeMap::new();
    for n in g.keys() {
        if colour.get(n).copied().unwrap_or(0) == 0 {
            let mut stack = Vec::new();
            if let Some(c) = dfs(n, g, &same, &mut colour, &mut stack) {
                return Some(c);
            }
        }
    }
    None
}

fn src() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rel(p: &Path) -> String {
    p.strip_prefix(env!("CARGO_MANIFEST_DIR"))
        .unwrap_or(p)
        .display()
        .to_string()
}

#[test]
fn the_reader_sees_the_edges_it_must() {
    // Guards the checks below against a reader that sees nothing.
    let g = graph(&src());
    let s = src();
    let has = |a: &str, b: &str| g[&s.join(a)].contains(&s.join(b));
    assert!(
        has("sweep/runner.rs", "sweep/plan.rs"),
        "use super::plan::Plan"
    );
    assert!(
        has("report/markdown.rs", "sweep/output.rs"),
        "use crate::sweep::output::…"
    );
    assert!(
        has("report/markdown.rs", "report/stability.rs"),
        "inline super::stability::…"
    );
    assert!(has("sweep/mod.rs", "sweep/runner.rs"), "pub use runner::…");
    assert!(
        has("cli/run_cmd.rs", "sweep/runner.rs"),
        "sweep::RunOptions is runner's, through the re-export"
    );
}

#[test]
fn no_import_loop_between_files_of_a_folder() {
    let g = graph(&src());
    if let Some(c) = folder_cycle(&g) {
        let names: Vec<String> = c.iter().map(|p| rel(p)).collect();
        panic!("import loop: {}", names.join(" → "));
    }
}

#[test]
fn the_sweep_does_not_import_the_report() {
    let g = graph(&src());
    let (sweep, report) = (src().join("sweep"), src().join("report"));
    let bad: Vec<String> = g
        .iter()
        .filter(|(f, _)| f.starts_with(&sweep))
        .flat_map(|(f, ts)| {
            ts.iter()
                .filter(|t| t.starts_with(&report))
                .map(move |t| format!("{} → {}", rel(f), rel(t)))
        })
        .collect();
    assert!(bad.is_empty(), "src/sweep imports src/report: {bad:?}");
}

#[test]
fn a_loop_is_found_and_comments_do_not_count() {
    let t = tempfile::tempdir().unwrap();
    let s = t.path();
    std::fs::create_dir_all(s.join("a")).unwrap();
    std::fs::write(s.join("lib.rs"), "pub mod a;\n").unwrap();
    std::fs::write(s.join("a/mod.rs"), "pub mod x;\npub mod y;\npub mod z;\n").unwrap();
    std::fs::write(s.join("a/x.rs"), "use super::{y::Y, z};\n").unwrap();
    std::fs::write(
        s.join("a/y.rs"),
        "// use super::x;\npub struct Y;\n#[cfg(test)]\nmod tests {\n    use super::*;\n}\n",
    )
    .unwrap();
    std::fs::write(s.join("a/z.rs"), "fn f() { crate::a::x::g(); }\n").unwrap();
    let g = graph(s);
    assert!(g[&s.join("a/x.rs")].contains(&s.join("a/y.rs")));
    assert!(
        g[&s.join("a/y.rs")].is_empty(),
        "a comment is no import, nor a test module's super"
    );
    let c = folder_cycle(&g).expect("x → z → x is a loop");
    assert!(
        c.contains(&s.join("a/x.rs")) && c.contains(&s.join("a/z.rs")),
        "{c:?}"
    );
    std::fs::write(s.join("a/z.rs"), "fn f() {}\n").unwrap();
    assert!(folder_cycle(&graph(s)).is_none());
}
