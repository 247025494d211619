//! The crate's layering, read from its source: every `crate::`, `super::`, `self::` and
//! child-module path of every file in `src/` (outside `#[cfg(test)]` code) is resolved to the file
//! it names, and
//! - no top-level module may import one of a higher layer than its own, where the layers are the
//!   table in `src/lib.rs`'s documentation (the lines `//! N. module, module: …`);
//! - no file may reach itself through imports (no import circle between files).
//!
//! Both lists of exceptions, `KNOWN_CIRCLES` and `KNOWN_UPWARD`, are empty; a listed one that no
//! longer exists fails too, so they can only shrink.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

mod common;

/// Import circles still to be untangled, each as its sorted files (none now; the list may only
/// shrink).
const KNOWN_CIRCLES: &[&[&str]] = &[];

/// Upward imports (`from → to`, top-level modules) still to be untangled (none now).
const KNOWN_UPWARD: &[(&str, &str)] = &[];

/// A module path (`["engine", "osc"]`) for a file under `src/`.
fn module_of(src: &Path, file: &Path) -> Vec<String> {
    let rel = file.strip_prefix(src).unwrap().with_extension("");
    let mut parts: Vec<String> = rel
        .components()
        .map(|c| c.as_os_str().to_string_lossy().into_owned())
        .collect();
    if parts
        .last()
        .is_some_and(|p| p == "mod" || p == "lib" || p == "main")
    {
        parts.pop();
    }
    parts
}

/// The file that defines module `path`, if there is one.
fn file_of(src: &Path, path: &[String]) -> Option<PathBuf> {
    if path.is_empty() {
        return Some(src.join("lib.rs"));
    }
    let base = path.iter().fold(src.to_path_buf(), |p, s| p.join(s));
    [base.with_extension("rs"), base.join("mod.rs")]
        .into_iter()
        .find(|f| f.is_file())
}

/// The longest prefix of `path` that names a module file.
fn resolve(src: &Path, path: &[String]) -> Option<PathBuf> {
    (0..=path.len())
        .rev()
        .find_map(|n| file_of(src, &path[..n]))
}

/// The code of a file without comments, string literals and `#[cfg(test)]` items.
fn code(text: &str) -> String {
    let text = match text.find("#[cfg(test)]") {
        Some(i) => &text[..i],
        None => text,
    };
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '/' if chars.peek() == Some(&'/') => {
                for c in chars.by_ref() {
                    if c == '\n' {
                        out.push('\n');
                        break;
                    }
                }
            }
            '"' => {
                let mut escaped = false;
                for c in chars.by_ref() {
                    if c == '"' && !escaped {
                        break;
                    }
                    escaped = c == '\\' && !escaped;
                }
                out.push_str("\"\"");
            }
            '\'' => {
                // A char literal ('x', '\n') or a lifetime ('a): keep lifetimes.
                let mut look = chars.clone();
                let lit = matches!(
                    (look.next(), look.next()),
                    (Some('\\'), _) | (Some(_), Some('\''))
                );
                if lit {
                    while let Some(c) = chars.next() {
                        if c == '\'' {
                            break;
                        }
                        if c == '\\' {
                            chars.next();
                        }
                    }
                } else {
                    out.push(c);
                }
            }
            c => out.push(c),
        }
    }
    out
}

/// Every path a `use` tree names, expanded (`a::{b, c::d}` → `a::b`, `a::c::d`).
fn expand(tree: &str) -> Vec<String> {
    let renames = regex::Regex::new(r"\s+as\s+\w+").unwrap();
    let tree: String = renames
        .replace_all(tree, "")
        .chars()
        .filter(|c| !c.is_whitespace())
        .collect();
    fn go(prefix: &str, tree: &str, out: &mut Vec<String>) {
        match tree.find('{') {
            None => {
                for part in tree.split(',').filter(|p| !p.is_empty()) {
                    out.push(format!("{prefix}{part}"));
                }
            }
            Some(open) => {
                let head = &tree[..open];
                let close = matching(tree, open);
                let inner = &tree[open + 1..close];
                let rest = &tree[close + 1..];
                // Items before the group at this level: `x, a::{..}` splits at top level.
                let prefix_here = format!("{prefix}{head}");
                for part in split_top(inner) {
                    go(&prefix_here, part, out);
                }
                for part in split_top(rest.trim_start_matches(',')) {
                    go(prefix, part, out);
                }
            }
        }
    }
    fn matching(s: &str, open: usize) -> usize {
        let mut depth = 0;
        for (i, c) in s.char_indices().skip(open) {
            match c {
                '{' => depth += 1,
                '}' => {
                    depth -= 1;
                    if depth == 0 {
                        return i;
                    }
                }
                _ => {}
            }
        }
        s.len() - 1
    }
    fn split_top(s: &str) -> Vec<&str> {
        let (mut depth, mut start, mut parts) = (0, 0, Vec::new());
        for (i, c) in s.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    parts.push(&s[start..i]);
                    start = i + 1;
                }
                _ => {}
            }
        }
        parts.push(&s[start..]);
        parts.into_iter().filter(|p| !p.is_empty()).collect()
    }
    let mut out = Vec::new();
    // A top-level list (`use a::b, c::d;` is not Rust, but groups are).
    for part in split_top(&tree) {
        go("", part, &mut out);
    }
    out
}

/// The files `file` imports from: resolved `use` trees and inline `crate::`/`super::` paths.
fn imports(src: &Path, file: &Path) -> BTreeSet<PathBuf> {
    let text = code(&std::fs::read_to_string(file).unwrap());
    let here = module_of(src, file);
    let is_mod_file = file.ends_with("mod.rs") || file.ends_with("lib.rs");
    // The module that `super` names from this file.
    let parent: Vec<String> = if is_mod_file || here.is_empty() {
        here.iter()
            .take(here.len().saturating_sub(1))
            .cloned()
            .collect()
    } else {
        here[..here.len() - 1].to_vec()
    };
    // `self` (and a bare child name) from this file.
    let this: Vec<String> = here.clone();
    let mut paths: Vec<String> = Vec::new();
    let mut rest = text.as_str();
    while let Some(i) = rest.find("use ") {
        let before = rest[..i].chars().last();
        let after = &rest[i + 4..];
        let end = after.find(';').unwrap_or(after.len());
        if before.is_none_or(|c| !(c.is_alphanumeric() || c == '_')) {
            paths.extend(expand(&after[..end]));
        }
        rest = &after[end.min(after.len())..];
    }
    // Inline paths in code (`crate::a::b(…)`, `super::x::Y`, `child::f(…)` for a child module).
    let word = regex::Regex::new(r"[A-Za-z_][A-Za-z0-9_]*::").unwrap();
    for m in word.find_iter(&text) {
        let name = m.as_str().trim_end_matches("::");
        let before = text[..m.start()].chars().last();
        if before.is_some_and(|c| c.is_alphanumeric() || c == '_' || c == ':') {
            continue;
        }
        if !["crate", "super", "self", "std"].contains(&name)
            && file_of(src, &[this.clone(), vec![name.to_string()]].concat()).is_some()
        {
            let end = text[m.start()..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .map_or(text.len(), |e| m.start() + e);
            paths.push(text[m.start()..end].to_string());
        }
    }
    for start in ["crate::", "super::"] {
        let mut from = 0;
        while let Some(i) = text[from..].find(start) {
            let at = from + i;
            let before = text[..at].chars().last();
            let end = text[at..]
                .find(|c: char| !(c.is_alphanumeric() || c == '_' || c == ':'))
                .map_or(text.len(), |e| at + e);
            // `super::{a, b}` is a use tree's head (read above), not a path of its own.
            if before.is_none_or(|c| !(c.is_alphanumeric() || c == '_' || c == ':'))
                && !text[at..end].ends_with("::")
            {
                paths.push(text[at..end].to_string());
            }
            from = end.max(at + start.len());
        }
    }
    let mut out = BTreeSet::new();
    for path in paths {
        let segs: Vec<String> = path
            .split("::")
            .filter(|s| !s.is_empty() && *s != "*")
            .map(str::to_string)
            .collect();
        let Some(first) = segs.first() else { continue };
        let full: Vec<String> = match first.as_str() {
            "crate" => segs[1..].to_vec(),
            "super" => {
                let mut base = parent.clone();
                let mut tail = &segs[1..];
                while tail.first().is_some_and(|s| s == "super") {
                    base.pop();
                    tail = &tail[1..];
                }
                base.into_iter().chain(tail.iter().cloned()).collect()
            }
            "self" => this
                .iter()
                .cloned()
                .chain(segs[1..].iter().cloned())
                .collect(),
            name if file_of(src, &[this.clone(), vec![name.to_string()]].concat()).is_some()
                && name != "std" =>
            {
                this.iter().cloned().chain(segs.iter().cloned()).collect()
            }
            _ => continue,
        };
        if let Some(target) = resolve(src, &full)
            && target != file
        {
            out.insert(target);
        }
    }
    out
}

/// The layers `src/lib.rs` documents: module → layer number.
fn layers(src: &Path) -> BTreeMap<String, usize> {
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    let mut out = BTreeMap::new();
    for line in lib.lines() {
        let Some(line) = line.strip_prefix("//! ") else {
            continue;
        };
        let Some((n, rest)) = line.split_once(". ") else {
            continue;
        };
        let Ok(n) = n.trim().parse::<usize>() else {
            continue;
        };
        let names = rest.split(':').next().unwrap();
        for name in names.split(',') {
            let name = name.trim().trim_matches('`');
            out.insert(name.to_string(), n);
        }
    }
    out
}

fn sources(src: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = walkdir::WalkDir::new(src)
        .into_iter()
        .map(|e| e.unwrap().into_path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        // Test-only files (`#[cfg(test)] mod tests;`).
        .filter(|p| !p.ends_with("tests.rs"))
        .collect();
    files.sort();
    files
}

/// Every circle of the import graph, as the sorted files of each strongly connected part.
fn circles(graph: &BTreeMap<PathBuf, BTreeSet<PathBuf>>) -> Vec<Vec<PathBuf>> {
    // Tarjan's algorithm.
    struct State<'a> {
        graph: &'a BTreeMap<PathBuf, BTreeSet<PathBuf>>,
        index: BTreeMap<&'a PathBuf, usize>,
        low: BTreeMap<&'a PathBuf, usize>,
        stack: Vec<&'a PathBuf>,
        on: BTreeSet<&'a PathBuf>,
        out: Vec<Vec<PathBuf>>,
    }
    fn visit<'a>(s: &mut State<'a>, v: &'a PathBuf) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on.insert(v);
        for w in s.graph.get(v).into_iter().flatten() {
            if !s.graph.contains_key(w) {
                continue;
            }
            if !s.index.contains_key(w) {
                visit(s, w);
                let low = s.low[w].min(s.low[v]);
                s.low.insert(v, low);
            } else if s.on.contains(w) {
                let low = s.index[w].min(s.low[v]);
                s.low.insert(v, low);
            }
        }
        if s.low[v] == s.index[v] {
            let mut part = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(w);
                part.push(w.clone());
                if w == v {
                    break;
                }
            }
            if part.len() > 1 {
                part.sort();
                s.out.push(part);
            }
        }
    }
    let mut s = State {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !s.index.contains_key(v) {
            visit(&mut s, v);
        }
    }
    s.out
}

fn graph(src: &Path) -> BTreeMap<PathBuf, BTreeSet<PathBuf>> {
    sources(src)
        .into_iter()
        .map(|f| {
            let i = imports(src, &f);
            (f, i)
        })
        .collect()
}

fn relative(src: &Path, f: &Path) -> String {
    f.strip_prefix(src.parent().unwrap())
        .unwrap()
        .to_string_lossy()
        .into_owned()
}

#[test]
fn the_import_reader_resolves_use_trees_and_relative_paths() {
    assert_eq!(
        expand("crate::a::{b, c::{d, e as f}}, g"),
        ["crate::a::b", "crate::a::c::d", "crate::a::c::e", "g"]
    );
    let src = common::repo().join("src");
    let got = imports(&src, &src.join("pipeline/running.rs"));
    assert!(got.contains(&src.join("segment/mod.rs")), "{got:?}");
    assert!(got.contains(&src.join("pipeline/naming.rs")), "{got:?}");
    assert!(got.contains(&src.join("pipeline/output.rs")), "{got:?}");
    assert!(!got.contains(&src.join("pipeline/running.rs")));
}

#[test]
fn no_import_circle_between_files() {
    let src = common::repo().join("src");
    let found: BTreeSet<Vec<String>> = circles(&graph(&src))
        .into_iter()
        .map(|c| c.iter().map(|f| relative(&src, f)).collect())
        .collect();
    let known: BTreeSet<Vec<String>> = KNOWN_CIRCLES
        .iter()
        .map(|c| c.iter().map(|s| s.to_string()).collect())
        .collect();
    let new: Vec<_> = found.difference(&known).collect();
    let gone: Vec<_> = known.difference(&found).collect();
    assert!(new.is_empty(), "import circles: {new:#?}");
    assert!(
        gone.is_empty(),
        "no longer circles, take them off KNOWN_CIRCLES: {gone:#?}"
    );
}

#[test]
fn no_module_imports_one_of_a_higher_layer() {
    let src = common::repo().join("src");
    let layers = layers(&src);
    let top = |f: &Path| module_of(&src, f).first().cloned().unwrap_or_default();
    // Every module `lib.rs` declares has a layer.
    let lib = std::fs::read_to_string(src.join("lib.rs")).unwrap();
    for line in lib.lines() {
        if let Some(name) = line
            .strip_prefix("pub mod ")
            .and_then(|l| l.strip_suffix(';'))
        {
            assert!(
                layers.contains_key(name),
                "src/lib.rs gives {name} no layer"
            );
        }
    }
    let mut found = BTreeSet::new();
    for (file, targets) in graph(&src) {
        let from = top(&file);
        let Some(&lf) = layers.get(&from) else {
            continue;
        };
        for t in targets {
            let to = top(&t);
            if let Some(&lt) = layers.get(&to)
                && lt > lf
            {
                found.insert((from.clone(), to.clone(), relative(&src, &file)));
            }
        }
    }
    let known: BTreeSet<(String, String)> = KNOWN_UPWARD
        .iter()
        .map(|(a, b)| (a.to_string(), b.to_string()))
        .collect();
    let pairs: BTreeSet<(String, String)> = found
        .iter()
        .map(|(a, b, _)| (a.clone(), b.clone()))
        .collect();
    let new: Vec<_> = found
        .iter()
        .filter(|(a, b, _)| !known.contains(&(a.clone(), b.clone())))
        .collect();
    let gone: Vec<_> = known.difference(&pairs).collect();
    assert!(new.is_empty(), "imports of a higher layer: {new:#?}");
    assert!(
        gone.is_empty(),
        "no longer upward, take them off KNOWN_UPWARD: {gone:#?}"
    );
}

/// The command line's crate stays in the command line: the library derives nothing from clap
/// (its choices are mapped onto the library's enums in `src/cli/choices.rs`).
#[test]
fn clap_is_used_only_by_the_command_line() {
    let src = common::repo().join("src");
    let users: Vec<String> = sources(&src)
        .into_iter()
        .filter(|f| !f.starts_with(src.join("cli")) && !f.ends_with("main.rs"))
        .filter(|f| {
            let text = code(&std::fs::read_to_string(f).unwrap());
            text.contains("clap::") || text.contains("use clap")
        })
        .map(|f| relative(&src, &f))
        .collect();
    assert!(users.is_empty(), "the library uses clap in {users:?}");
}
