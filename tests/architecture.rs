//! The layering the code keeps, read from its `use` lines and paths:
//!
//! - **between folders**: a file of one `src/` folder imports another folder only where
//!   ARCHITECTURE.md's layer table ("Layers: which folder may import which") says it may;
//!   the table is read from ARCHITECTURE.md itself, so the rule a reader sees is the rule
//!   this test applies, and a folder without a row fails until it has one;
//!   a folder may have rows for its sub-folders (the sweep's stages, `sweep/run/`): a
//!   file's unit is the deepest folder with a row, a stage's row may list only its
//!   sibling stages, its parent's files and what its parent's row allows, and the
//!   parent's `mod.rs` may re-export its stages;
//! - **inside a folder**: no import loop between its files.
//!
//! Every `crate::…` and `super::…` path in a file (in `use` lines and inline, comments and
//! unit-test modules left out) is resolved to the file of the longest module prefix that
//! exists, through the `pub use` re-exports (and `as` renames) to the file that defines
//! the item.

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

/// A path a `use` tree or an inline path names, as segments, with the name it is bound
/// to where it is renamed (`a::b as c`).
type Named = (Vec<String>, Option<String>);

/// Reads `a::b::c` (and `{x, y::z as w}` groups one level deep) from the start of `s`:
/// every path it names, as segments, each with its `as` name if any.
fn read_paths(s: &str) -> Vec<Named> {
    let mut segs = Vec::new();
    let mut rest = s;
    if let Some(g) = rest.strip_prefix('{') {
        return group(&segs, g);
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
    vec![(segs, alias(rest))]
}

/// The name after a path's ` as ` (what follows the path in `rest`), if it is renamed.
fn alias(rest: &str) -> Option<String> {
    let r = rest.trim_start().strip_prefix("as ")?.trim_start();
    let n = r.find(|c: char| !is_ident(c)).unwrap_or(r.len());
    (n > 0).then(|| r[..n].to_string())
}

/// The paths of a `{a, b::c}` group (`g` is what follows the `{`) under `prefix`.
fn group(prefix: &[String], g: &str) -> Vec<Named> {
    let end = g.find('}').unwrap_or(g.len());
    g[..end]
        .split(',')
        .flat_map(|item| {
            read_paths(item.trim()).into_iter().map(|(inner, name)| {
                let mut p = prefix.to_vec();
                p.extend(inner);
                (p, name)
            })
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

/// Module paths a file (module `file_mod`) refers to, unresolved: absolute segment lists,
/// each with the byte offset in `code` where it is named.
fn references(file_mod: &ModPath, code: &str) -> Vec<(usize, Vec<String>)> {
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
        for (p, _) in read_paths(rest) {
            let mut full = base.clone();
            full.extend(p);
            refs.push((start, full));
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
        for (p, _) in read_paths(rest) {
            let mut full = module_at(i);
            full.extend(p);
            refs.push((i, full));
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
/// Line for line the file's, so that an offset in it is on the file's line.
fn code_of(file: &Path) -> String {
    let text = std::fs::read_to_string(file).unwrap();
    strip_comments(text.split("#[cfg(test)]").next().unwrap_or(""))
}

/// The absolute path of `segs` as written in module `m` (`crate::`, `super::`, `self::`
/// or relative to `m`).
fn absolute(m: &ModPath, segs: &[String]) -> Vec<String> {
    let mut base = m.clone();
    let mut rest = segs;
    match rest.first().map(String::as_str) {
        Some("crate") => {
            base.clear();
            rest = &rest[1..];
        }
        Some("self") => rest = &rest[1..],
        _ => {}
    }
    while rest.first().map(String::as_str) == Some("super") {
        base.pop();
        rest = &rest[1..];
    }
    base.extend(rest.iter().cloned());
    base
}

/// What each module re-exports (`pub use path::Item`, `pub use path as Name`), by module:
/// the name it binds → the absolute path it stands for. A path through a re-export is a
/// dependency on the file that defines the item, not on the file that re-exports it.
type Reexports = BTreeMap<ModPath, BTreeMap<String, Vec<String>>>;

fn reexports(mods: &BTreeMap<ModPath, PathBuf>) -> Reexports {
    let mut out: Reexports = BTreeMap::new();
    for (m, file) in mods {
        let code = code_of(file);
        for (i, _) in code.match_indices("pub use ") {
            for (p, name) in read_paths(code[i + 8..].trim_start()) {
                let Some(last) = p.last() else { continue };
                let name = name.unwrap_or_else(|| last.clone());
                if name == "self" || name == "*" {
                    continue;
                }
                out.entry(m.clone())
                    .or_default()
                    .insert(name, absolute(m, &p));
            }
        }
    }
    out
}

/// The module a path lands in, through re-exports: resolve it, and while the next segment
/// is a name that module re-exports, follow it to what it stands for.
fn land(mods: &BTreeMap<ModPath, PathBuf>, re: &Reexports, path: &[String]) -> Option<ModPath> {
    let mut path = path.to_vec();
    let mut t = resolve(mods, &path)?;
    // A re-export chain is short (mod.rs → file); the bound guards a re-export loop.
    for _ in 0..16 {
        let Some(via) = path.get(t.len()).and_then(|item| re.get(&t)?.get(item)) else {
            break;
        };
        let mut next = via.clone();
        next.extend(path[t.len() + 1..].iter().cloned());
        let Some(n) = resolve(mods, &next) else { break };
        if n == t && next == path {
            break;
        }
        path = next;
        t = n;
    }
    Some(t)
}

/// Edges file → file of the library (self-references left out), each with the first line
/// of the source file that names its target.
type Graph = BTreeMap<PathBuf, BTreeMap<PathBuf, usize>>;

fn graph(src: &Path) -> Graph {
    let mods = modules(src);
    let re = reexports(&mods);
    let mut g: Graph = BTreeMap::new();
    for (m, file) in &mods {
        let code = code_of(file);
        let e = g.entry(file.clone()).or_default();
        for (at, r) in references(m, &code) {
            let Some(t) = land(&mods, &re, &r) else {
                continue;
            };
            if &t != m {
                let line = code[..at].matches('\n').count() + 1;
                let l = e.entry(mods[&t].clone()).or_insert(line);
                *l = (*l).min(line);
            }
        }
    }
    g
}

/// A cycle among the edges that stay within one folder, if any (as its files).
fn folder_cycle(g: &Graph) -> Option<Vec<PathBuf>> {
    let same = |a: &PathBuf, b: &PathBuf| a.parent() == b.parent();
    // Depth-first search with colours: 0 new, 1 on the stack, 2 done.
    fn dfs(
        n: &PathBuf,
        g: &Graph,
        same: &dyn Fn(&PathBuf, &PathBuf) -> bool,
        colour: &mut BTreeMap<PathBuf, u8>,
        stack: &mut Vec<PathBuf>,
    ) -> Option<Vec<PathBuf>> {
        colour.insert(n.clone(), 1);
        stack.push(n.clone());
        for t in g
            .get(n)
            .into_iter()
            .flat_map(|e| e.keys())
            .filter(|t| same(n, t))
        {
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

/// The layer table: for each unit of `src/` (a folder, `sweep`, a stage of one,
/// `sweep/run`, or a file at the root, `error`), what its files may import besides their
/// own unit: whole units (a folder with its stages), or single files of one
/// (`sweep/fsio.rs`).
type Layers = BTreeMap<String, Vec<String>>;

/// The unit of a file, by its path relative to `src/`: the deepest of its folders that
/// has a row (`sweep/run` for `sweep/run/merge.rs`, `sweep` for `sweep/fsio.rs`), else its
/// first folder, or for a file at the root its name without `.rs`. `lib.rs` (which
/// declares every module) has none.
fn unit_of(rel: &Path, layers: &Layers) -> Option<String> {
    let first = rel.iter().next()?.to_string_lossy().into_owned();
    match first.strip_suffix(".rs") {
        Some("lib") | Some("main") => None,
        Some(stem) => Some(stem.to_string()),
        None => {
            let dirs = folder_of(rel);
            (1..=dirs.len())
                .rev()
                .map(|n| dirs[..n].join("/"))
                .find(|u| layers.contains_key(u))
                .or(Some(first))
        }
    }
}

/// The folders of a file's path relative to `src/` (`["sweep", "run"]`).
fn folder_of(rel: &Path) -> Vec<String> {
    rel.parent()
        .into_iter()
        .flat_map(|p| p.iter())
        .map(|s| s.to_string_lossy().into_owned())
        .collect()
}

/// Whether an entry of a row (`sweep`, `sweep/run`, `sweep/fsio.rs`) covers a file of
/// unit `to` (`file` its path relative to `src/`): the file itself, its unit, or a folder
/// around it (`sweep` covers its stages).
fn covers(entry: &str, to: &str, file: &str) -> bool {
    entry == file || entry == to || to.starts_with(&format!("{entry}/"))
}

/// Reads the layer table from a Markdown text: the table under the heading that starts
/// with `## Layers`, one row per unit, `` | `sweep/` | `config/`, `error.rs` (why) | ``.
/// The first cell names the unit; every `` `code` `` of the second cell before its first
/// `(` a unit (`x/`, `x.rs`) or one file (`x/f.rs`) it may import; the reasons (in
/// parentheses, after the list) and `—` are read as nothing.
fn parse_layers(markdown: &str) -> Layers {
    let section = markdown
        .split("\n## ")
        .find(|s| s.starts_with("Layers"))
        .expect("a `## Layers` section");
    let mut out = Layers::new();
    for line in section.lines().filter(|l| l.starts_with("| `")) {
        let cells: Vec<&str> = line.split('|').map(str::trim).collect();
        let code = |cell: &str| -> Vec<String> {
            cell.split('`')
                .skip(1)
                .step_by(2)
                .map(|c| {
                    let c = c.trim_end_matches('/');
                    // A unit at the root is named as its file, `error.rs`; a file of a
                    // folder keeps its path.
                    match c.strip_suffix(".rs") {
                        Some(stem) if !stem.contains('/') => stem.to_string(),
                        _ => c.to_string(),
                    }
                })
                .collect()
        };
        let (Some(&unit), Some(&may)) = (cells.get(1), cells.get(2)) else {
            continue;
        };
        let list = may.split('(').next().unwrap_or("");
        if let Some(u) = code(unit).first() {
            out.insert(u.clone(), code(list));
        }
    }
    out
}

/// Every import of `g` the table does not allow, one line each: the file and line, the
/// forbidden arrow and what the unit may import; and every unit without a row.
fn layer_violations(src: &Path, g: &Graph, layers: &Layers) -> Vec<String> {
    let rel = |p: &Path| p.strip_prefix(src).unwrap().to_path_buf();
    let show = |p: &Path| format!("src/{}", rel(p).display());
    let mut bad = Vec::new();
    let mut missing = BTreeSet::new();
    for (f, targets) in g {
        let Some(from) = unit_of(&rel(f), layers) else {
            continue;
        };
        let Some(may) = layers.get(&from) else {
            missing.insert(from);
            continue;
        };
        // A folder of a unit with stages is a stage of its own, and needs its row.
        let folder = folder_of(&rel(f)).join("/");
        if folder != from && layers.keys().any(|k| k.starts_with(&format!("{from}/"))) {
            missing.insert(folder);
        }
        // A folder's `mod.rs` declares and re-exports its stages.
        let parent_mod = rel(f) == Path::new(&from).join("mod.rs");
        for (t, line) in targets {
            let Some(to) = unit_of(&rel(t), layers) else {
                continue;
            };
            let file = rel(t).to_string_lossy().into_owned();
            if to == from
                || (parent_mod && to.starts_with(&format!("{from}/")))
                || may.iter().any(|m| covers(m, &to, &file))
            {
                continue;
            }
            bad.push(format!(
                "{}:{line}: {from} → {to} ({}) is not allowed: ARCHITECTURE.md's layer \
                 table lets {from} import only [{}]",
                show(f),
                show(t),
                may.join(", ")
            ));
        }
    }
    for u in missing {
        bad.push(format!(
            "src/{u}: no row in ARCHITECTURE.md's layer table (say what it may import)"
        ));
    }
    bad
}

/// A loop among the units of the table (a unit reaching itself through what the units may
/// import), if any: an arrow that runs back up.
fn layer_cycle(layers: &Layers) -> Option<Vec<String>> {
    // The units an entry reaches: a file's unit (the deepest folder around it with a row),
    // or a unit with its stages.
    fn units(target: &str, layers: &Layers) -> Vec<String> {
        if target.ends_with(".rs") {
            let dirs: Vec<&str> = target.split('/').collect();
            let dirs = &dirs[..dirs.len() - 1];
            let u = (1..=dirs.len())
                .rev()
                .map(|n| dirs[..n].join("/"))
                .find(|u| layers.contains_key(u))
                .unwrap_or_else(|| dirs[0].to_string());
            return vec![u];
        }
        let mut out = vec![target.to_string()];
        out.extend(
            layers
                .keys()
                .filter(|k| k.starts_with(&format!("{target}/")))
                .cloned(),
        );
        out
    }
    fn dfs(
        n: &str,
        layers: &Layers,
        colour: &mut BTreeMap<String, u8>,
        stack: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        colour.insert(n.to_string(), 1);
        stack.push(n.to_string());
        for t in layers
            .get(n)
            .into_iter()
            .flatten()
            .flat_map(|t| units(t, layers))
        {
            match colour.get(&t).copied().unwrap_or(0) {
                1 => {
                    let k = stack.iter().position(|x| *x == t).unwrap();
                    let mut c = stack[k..].to_vec();
                    c.push(t);
                    return Some(c);
                }
                0 => {
                    if let Some(c) = dfs(&t, layers, colour, stack) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        stack.pop();
        colour.insert(n.to_string(), 2);
        None
    }
    let mut colour = BTreeMap::new();
    for n in layers.keys() {
        if colour.get(n).copied().unwrap_or(0) == 0 {
            if let Some(c) = dfs(n, layers, &mut colour, &mut Vec::new()) {
                return Some(c);
            }
        }
    }
    None
}

fn src() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn layers() -> Layers {
    let md = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("ARCHITECTURE.md");
    parse_layers(&std::fs::read_to_string(md).unwrap())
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
    let has = |a: &str, b: &str| g[&s.join(a)].contains_key(&s.join(b));
    assert!(
        has("sweep/run/runner.rs", "sweep/planning/plan.rs"),
        "use crate::sweep::planning::plan::Plan"
    );
    assert!(
        has("report/markdown.rs", "sweep/results/output.rs"),
        "use crate::sweep::output::…, through sweep's `pub use results::{{…, output, …}}`"
    );
    assert!(
        has("report/markdown.rs", "report/stability.rs"),
        "inline super::stability::…"
    );
    assert!(
        has("sweep/mod.rs", "sweep/run/runner.rs"),
        "pub use run::runner::…"
    );
    assert!(
        has("cli/run_cmd.rs", "sweep/run/runner.rs"),
        "sweep::RunOptions is runner's, through the re-export"
    );
    assert!(
        has("sweep/planning/plan.rs", "config/sweep_schema.rs"),
        "crate::sweep::config::ParamSpec, through sweep's `pub use crate::config::sweep_schema as config`"
    );
    assert!(
        has("sweep/planning/plan.rs", "config/road_class.rs"),
        "crate::road::spectrum::c_of_class, re-exported by road::spectrum from config"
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
fn every_import_between_folders_is_one_the_layer_table_allows() {
    let bad = layer_violations(&src(), &graph(&src()), &layers());
    assert!(
        bad.is_empty(),
        "imports against the layers:\n{}",
        bad.join("\n")
    );
}

#[test]
fn the_layer_table_runs_one_way() {
    let l = layers();
    // The rows the rules below rest on are there (a table that failed to parse would
    // allow nothing and pass this test vacuously).
    for unit in [
        "config", "road", "sim", "sweep", "report", "cli", "optimize",
    ] {
        assert!(l.contains_key(unit), "no row for {unit}: {l:?}");
    }
    assert!(l["road"].contains(&"config".to_string()), "{:?}", l["road"]);
    if let Some(c) = layer_cycle(&l) {
        panic!("the layer table has a loop: {}", c.join(" → "));
    }
    // The sweep is in stages, and a stage imports only what the sweep may, its files and
    // the stages before it.
    for stage in [
        "sweep/planning",
        "sweep/tables",
        "sweep/results",
        "sweep/run",
    ] {
        assert!(l.contains_key(stage), "no row for {stage}: {l:?}");
    }
    for (unit, may) in l.iter().filter(|(u, _)| u.contains('/')) {
        let parent = &unit[..unit.rfind('/').unwrap()];
        for m in may {
            assert!(
                m.starts_with(&format!("{parent}/")) || l[parent].contains(m),
                "{unit} may import {m}, which {parent} may not"
            );
        }
    }
    // Nothing imports the CLI, and only the CLI imports the optimiser.
    for (unit, may) in &l {
        assert!(!may.iter().any(|m| m == "cli"), "{unit} may import cli");
        if unit != "cli" {
            assert!(
                !may.iter().any(|m| m == "optimize"),
                "{unit} may import optimize"
            );
        }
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
            ts.keys()
                .filter(|t| t.starts_with(&report))
                .map(move |t| format!("{} → {}", rel(f), rel(t)))
        })
        .collect();
    assert!(bad.is_empty(), "src/sweep imports src/report: {bad:?}");
    assert!(
        !layers()["sweep"].contains(&"report".to_string()),
        "the table must not allow sweep → report"
    );
}

#[test]
fn the_config_layer_imports_nothing_above_it() {
    // Issue 19 item 4: config once named sweep::SweepConfig and road::spectrum.
    let g = graph(&src());
    let config = src().join("config");
    let up: Vec<String> = g
        .iter()
        .filter(|(f, _)| f.starts_with(&config))
        .flat_map(|(f, ts)| {
            ts.keys()
                .filter(|t| t.starts_with(src().join("sweep")) || t.starts_with(src().join("road")))
                .map(move |t| format!("{} → {}", rel(f), rel(t)))
        })
        .collect();
    assert!(up.is_empty(), "{up:?}");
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
    assert!(g[&s.join("a/x.rs")].contains_key(&s.join("a/y.rs")));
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

/// A synthetic library: `config` naming the sweep on its line 3 (forbidden), `analysis`
/// reaching `sweep::fsio` (allowed, that file only) and `sweep::plan` (forbidden), the
/// sweep reaching config's schema through a renamed re-export (allowed), and a folder
/// the table has no row for.
#[test]
fn a_forbidden_import_is_named_with_its_file_line_and_arrow() {
    let t = tempfile::tempdir().unwrap();
    let s = t.path();
    for d in ["config", "sweep", "analysis", "extra"] {
        std::fs::create_dir_all(s.join(d)).unwrap();
    }
    let w = |p: &str, text: &str| std::fs::write(s.join(p), text).unwrap();
    w(
        "lib.rs",
        "pub mod analysis;\npub mod config;\npub mod error;\npub mod extra;\npub mod sweep;\n",
    );
    w("error.rs", "pub struct Error;\n");
    w(
        "config/mod.rs",
        "pub mod schema;\npub use schema::Config;\n",
    );
    w(
        "config/schema.rs",
        "use crate::error::Error;\n// crate::sweep::plan in a comment is no import\npub struct Config(crate::sweep::plan::Plan);\n",
    );
    w(
        "sweep/mod.rs",
        "pub mod fsio;\npub mod plan;\npub use crate::config::schema as config;\n",
    );
    w("sweep/fsio.rs", "pub fn write() {}\n");
    w(
        "sweep/plan.rs",
        "use super::config::Config;\npub struct Plan(Config);\n",
    );
    w(
        "analysis/mod.rs",
        "fn f() {\n    crate::sweep::fsio::write();\n    let _ = crate::sweep::plan::Plan;\n}\n",
    );
    w("extra/mod.rs", "use crate::error::Error;\n");
    let table = "# A\n\n## Layers: which folder may import which\n\n| folder | may import |\n|---|---|\n\
                 | `error.rs` | — |\n\
                 | `config/` | `error.rs` |\n\
                 | `sweep/` | `config/`, `error.rs` |\n\
                 | `analysis/` | `error.rs`, `sweep/fsio.rs` (the atomic write only, not `sweep/plan.rs`) |\n\n## Next\n\n| `x/` | `y/` |\n";
    let layers = parse_layers(table);
    assert_eq!(layers["analysis"], ["error", "sweep/fsio.rs"]);
    assert_eq!(layers["error"], Vec::<String>::new());
    assert!(
        !layers.contains_key("x"),
        "a table of another section is not read"
    );
    let g = graph(s);
    assert!(
        g[&s.join("sweep/plan.rs")].contains_key(&s.join("config/schema.rs")),
        "through the renamed re-export: {:?}",
        g[&s.join("sweep/plan.rs")]
    );
    let bad = layer_violations(s, &g, &layers);
    assert_eq!(bad.len(), 3, "{bad:#?}");
    assert!(
        bad[0].starts_with(
            "src/analysis/mod.rs:3: analysis → sweep (src/sweep/plan.rs) is not allowed"
        ),
        "{bad:#?}"
    );
    assert!(
        bad[1].starts_with(
            "src/config/schema.rs:3: config → sweep (src/sweep/plan.rs) is not allowed"
        ) && bad[1].contains("lets config import only [error]"),
        "{bad:#?}"
    );
    assert!(bad[2].starts_with("src/extra: no row"), "{bad:#?}");
    // The table itself: config ↔ sweep both ways is a loop.
    let mut looped = layers.clone();
    looped.get_mut("config").unwrap().push("sweep".into());
    let c = layer_cycle(&looped).expect("config → sweep → config");
    assert!(
        c.contains(&"config".to_string()) && c.contains(&"sweep".to_string()),
        "{c:?}"
    );
    assert!(layer_cycle(&layers).is_none());
}

/// A synthetic library with a folder in stages: `sweep/a` below `sweep/b`, both on the
/// sweep's own `fsio.rs`; `a` reaching back up into `b` is named, the parent's `mod.rs`
/// re-exporting both is not, and a stage folder without a row is.
#[test]
fn a_stage_that_imports_a_later_stage_is_named() {
    let t = tempfile::tempdir().unwrap();
    let s = t.path();
    for d in ["sweep/a", "sweep/b", "sweep/c"] {
        std::fs::create_dir_all(s.join(d)).unwrap();
    }
    let w = |p: &str, text: &str| std::fs::write(s.join(p), text).unwrap();
    w("lib.rs", "pub mod sweep;\n");
    w(
        "sweep/mod.rs",
        "pub mod a;\npub mod b;\npub mod c;\npub mod fsio;\npub use a::x;\npub use b::y::Y;\n",
    );
    w("sweep/fsio.rs", "pub fn write() {}\n");
    w("sweep/a/mod.rs", "pub mod x;\n");
    w(
        "sweep/a/x.rs",
        "fn f() {\n    crate::sweep::fsio::write();\n    let _ = crate::sweep::Y;\n}\n",
    );
    w("sweep/b/mod.rs", "pub mod y;\n");
    w(
        "sweep/b/y.rs",
        "pub struct Y;\nfn f() {\n    crate::sweep::x::f();\n    crate::sweep::fsio::write();\n}\n",
    );
    w("sweep/c/mod.rs", "fn f() {}\n");
    let table = "# A\n\n## Layers\n\n| folder | may import |\n|---|---|\n\
                 | `sweep/` | — |\n\
                 | `sweep/a/` | `sweep/fsio.rs` |\n\
                 | `sweep/b/` | `sweep/a/`, `sweep/fsio.rs` |\n";
    let layers = parse_layers(table);
    let bad = layer_violations(s, &graph(s), &layers);
    assert_eq!(bad.len(), 2, "{bad:#?}");
    assert!(
        bad[0]
            .starts_with("src/sweep/a/x.rs:3: sweep/a → sweep/b (src/sweep/b/y.rs) is not allowed"),
        "{bad:#?}"
    );
    assert!(bad[1].starts_with("src/sweep/c: no row"), "{bad:#?}");
    assert!(layer_cycle(&layers).is_none());
    let mut looped = layers.clone();
    looped.get_mut("sweep/a").unwrap().push("sweep/b".into());
    assert!(layer_cycle(&looped).is_some(), "a ↔ b is a loop");
}
