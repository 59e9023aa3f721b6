//! The file-level import graph of a crate's `src/` tree and its circles
//! (issue 27: the layers read top-down, so no two files import each other,
//! directly or round a longer loop).
//!
//! What counts as an edge from file A to file B: a path in A's non-test code
//! that starts with `crate::`, `super::` or `self::` (in a `use` or inline,
//! use-tree groups expanded) and names an item of B, B being the longest
//! module prefix of the path that is a file. Not counted:
//!
//! - edges from a module to its own descendants (a folder's `mod.rs`
//!   declaring and re-exporting its children is its front door, not a layer
//!   above them); a child reaching up to its parent's items does count;
//! - test code: `#[cfg(test)]` items (`mod tests { … }`, and files declared
//!   by `#[cfg(test)] mod name;`);
//! - comments and string literals.
//!
//! The scan reads the text only (no macro expansion, no name resolution), so
//! an item re-exported by a `mod.rs` counts as an edge to that `mod.rs`.
//!
//! To see the circles of the workspace today:
//! `cargo test --release -p slushsim --test it structure` (and
//! `-p slushsim-cli`); a failing run lists every circle with its edges.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;
use std::path::{Path, PathBuf};

/// One circle: files that reach each other through their imports (a strongly
/// connected component of more than one file).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Circle {
    /// The files, relative to the scanned `src/`, `/`-separated, sorted.
    pub files: Vec<String>,
    /// The edges between them, `(from, to)`, sorted.
    pub edges: Vec<(String, String)>,
}

impl fmt::Display for Circle {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:", self.files.join(" ~ "))?;
        for (a, b) in &self.edges {
            write!(f, "\n    {a} -> {b}")?;
        }
        Ok(())
    }
}

/// The import graph of one `src/` tree.
#[derive(Debug, Default)]
pub struct Graph {
    /// Module path (`a::b`, the crate root is `""`) → file, relative to `src/`.
    files: BTreeMap<String, String>,
    /// Module path → the module paths (files) it imports from.
    edges: BTreeMap<String, BTreeSet<String>>,
}

impl Graph {
    /// Scans every `.rs` file below `src`.
    pub fn scan(src: &Path) -> std::io::Result<Graph> {
        let mut rels = Vec::new();
        collect(src, src, &mut rels)?;
        let mut g = Graph::default();
        for rel in &rels {
            g.files.insert(module_of(rel), rel.clone());
        }
        let mut test_files = BTreeSet::new();
        let mut parsed = Vec::new();
        for rel in &rels {
            let text = std::fs::read_to_string(src.join(rel))?;
            let (toks, test_mods) = strip_tests(tokenize(&text));
            let here = module_of(rel);
            for m in test_mods {
                test_files.insert(join(&here, &m));
            }
            parsed.push((here, toks));
        }
        for (here, toks) in parsed {
            if test_files.contains(&here) {
                continue;
            }
            let mut to = BTreeSet::new();
            for path in paths(&toks, &split(&here)) {
                if let Some(t) = g.resolve(&path)
                    && t != here
                    && !is_within(&t, &here)
                    && !test_files.contains(&t)
                {
                    to.insert(t);
                }
            }
            g.edges.insert(here, to);
        }
        Ok(g)
    }

    /// The edges as `(from file, to file)`, sorted.
    pub fn edges(&self) -> Vec<(String, String)> {
        let mut out = Vec::new();
        for (a, tos) in &self.edges {
            for b in tos {
                out.push((self.files[a].clone(), self.files[b].clone()));
            }
        }
        out.sort();
        out
    }

    /// Every circle, the largest first.
    pub fn circles(&self) -> Vec<Circle> {
        let mut out: Vec<Circle> = sccs(&self.edges)
            .into_iter()
            .filter(|c| c.len() > 1)
            .map(|c| {
                let set: BTreeSet<&String> = c.iter().collect();
                let mut edges = Vec::new();
                for a in &c {
                    for b in &self.edges[a] {
                        if set.contains(b) {
                            edges.push((self.files[a].clone(), self.files[b].clone()));
                        }
                    }
                }
                edges.sort();
                let mut files: Vec<String> = c.iter().map(|m| self.files[m].clone()).collect();
                files.sort();
                Circle { files, edges }
            })
            .collect();
        out.sort_by(|a, b| {
            b.files
                .len()
                .cmp(&a.files.len())
                .then(a.files.cmp(&b.files))
        });
        out
    }

    /// The longest prefix of `path` that is a file's module.
    fn resolve(&self, path: &[String]) -> Option<String> {
        (0..=path.len())
            .rev()
            .map(|k| path[..k].join("::"))
            .find(|m| self.files.contains_key(m))
    }
}

/// The circles of the `src/` tree at `src`.
pub fn circles(src: &Path) -> std::io::Result<Vec<Circle>> {
    Ok(Graph::scan(src)?.circles())
}

/// Panics unless `circles` are exactly the `known` ones (each given by its
/// sorted files, with the reason it is left): a new circle fails, and so does
/// a known one that is gone (take it off the list).
pub fn assert_only_known(circles: &[Circle], known: &[(&[&str], &str)]) {
    let new: Vec<String> = circles
        .iter()
        .filter(|c| !known.iter().any(|(f, _)| c.files == *f))
        .map(Circle::to_string)
        .collect();
    let gone: Vec<String> = known
        .iter()
        .filter(|(f, _)| !circles.iter().any(|c| c.files == *f))
        .map(|(f, _)| f.join(" ~ "))
        .collect();
    assert!(
        new.is_empty() && gone.is_empty(),
        "import circles between files (the layers should read top-down):\n  {}\n\
         known circles no longer there (take them off the list): {:?}",
        new.join("\n  "),
        gone
    );
}

fn collect(root: &Path, dir: &Path, out: &mut Vec<String>) -> std::io::Result<()> {
    let mut entries: Vec<PathBuf> = std::fs::read_dir(dir)?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<_, _>>()?;
    entries.sort();
    for p in entries {
        if p.is_dir() {
            collect(root, &p, out)?;
        } else if p.extension().is_some_and(|e| e == "rs") {
            let rel = p.strip_prefix(root).unwrap_or(&p);
            let parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            out.push(parts.join("/"));
        }
    }
    Ok(())
}

/// `a/b.rs` → `a::b`; `a/mod.rs` → `a`; `lib.rs`, `main.rs` → `""`.
fn module_of(rel: &str) -> String {
    let stem = rel.strip_suffix(".rs").unwrap_or(rel);
    let mut parts: Vec<&str> = stem.split('/').collect();
    if matches!(parts.last(), Some(&"mod")) || parts == ["lib"] || parts == ["main"] {
        parts.pop();
    }
    parts.join("::")
}

fn split(module: &str) -> Vec<String> {
    if module.is_empty() {
        Vec::new()
    } else {
        module.split("::").map(str::to_owned).collect()
    }
}

fn join(module: &str, child: &str) -> String {
    if module.is_empty() {
        child.to_owned()
    } else {
        format!("{module}::{child}")
    }
}

/// Whether module `inner` lies strictly inside module `outer`.
fn is_within(inner: &str, outer: &str) -> bool {
    outer.is_empty() && !inner.is_empty() || inner.starts_with(&format!("{outer}::"))
}

#[derive(Debug, Clone, PartialEq, Eq)]
enum Tok {
    Ident(String),
    /// `::`
    Path,
    Punct(char),
}

/// Identifiers, `::` and punctuation; comments, strings, chars, numbers and
/// lifetimes are dropped.
fn tokenize(text: &str) -> Vec<Tok> {
    let c: Vec<char> = text.chars().collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        if ch.is_whitespace() {
            i += 1;
        } else if ch == '/' && c.get(i + 1) == Some(&'/') {
            while i < c.len() && c[i] != '\n' {
                i += 1;
            }
        } else if ch == '/' && c.get(i + 1) == Some(&'*') {
            let mut depth = 0;
            while i < c.len() {
                if c[i] == '/' && c.get(i + 1) == Some(&'*') {
                    depth += 1;
                    i += 2;
                } else if c[i] == '*' && c.get(i + 1) == Some(&'/') {
                    depth -= 1;
                    i += 2;
                    if depth == 0 {
                        break;
                    }
                } else {
                    i += 1;
                }
            }
        } else if ch == '"' {
            i = skip_string(&c, i + 1);
        } else if (ch == 'r' || ch == 'b')
            && let Some(end) = raw_or_byte_string(&c, i)
        {
            i = end;
        } else if ch == '\'' {
            if c.get(i + 1) == Some(&'\\') {
                i += 2;
                while i < c.len() && c[i] != '\'' {
                    i += 1;
                }
                i += 1;
            } else if c.get(i + 2) == Some(&'\'') {
                i += 3;
            } else {
                // a lifetime: drop the quote and its name
                i += 1;
                while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                    i += 1;
                }
            }
        } else if ch.is_alphabetic() || ch == '_' {
            let s = i;
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_') {
                i += 1;
            }
            out.push(Tok::Ident(c[s..i].iter().collect()));
        } else if ch.is_ascii_digit() {
            while i < c.len() && (c[i].is_alphanumeric() || c[i] == '_' || c[i] == '.') {
                if c[i] == '.' && !c.get(i + 1).is_some_and(char::is_ascii_digit) {
                    break;
                }
                i += 1;
            }
        } else if ch == ':' && c.get(i + 1) == Some(&':') {
            out.push(Tok::Path);
            i += 2;
        } else {
            out.push(Tok::Punct(ch));
            i += 1;
        }
    }
    out
}

/// The index after the closing quote of a string whose body starts at `i`.
fn skip_string(c: &[char], mut i: usize) -> usize {
    while i < c.len() {
        match c[i] {
            '\\' => i += 2,
            '"' => return i + 1,
            _ => i += 1,
        }
    }
    i
}

/// `r"…"`, `r#"…"#`, `b"…"`, `br"…"`, `b'x'` starting at `i`: the index after it.
fn raw_or_byte_string(c: &[char], i: usize) -> Option<usize> {
    if i > 0 && (c[i - 1].is_alphanumeric() || c[i - 1] == '_') {
        return None;
    }
    let mut j = i;
    if c[j] == 'b' {
        j += 1;
        match c.get(j) {
            Some('"') => return Some(skip_string(c, j + 1)),
            Some('\'') => {
                let mut k = j + 1;
                if c.get(k) == Some(&'\\') {
                    k += 1;
                }
                while k < c.len() && c[k] != '\'' {
                    k += 1;
                }
                return Some(k + 1);
            }
            Some('r') => {}
            _ => return None,
        }
    }
    if c.get(j) != Some(&'r') {
        return None;
    }
    j += 1;
    let mut hashes = 0;
    while c.get(j) == Some(&'#') {
        hashes += 1;
        j += 1;
    }
    if c.get(j) != Some(&'"') {
        return None;
    }
    j += 1;
    while j < c.len() {
        if c[j] == '"' && (1..=hashes).all(|h| c.get(j + h) == Some(&'#')) {
            return Some(j + 1 + hashes);
        }
        j += 1;
    }
    Some(j)
}

/// Drops the `#[cfg(test)]` items; returns the rest and the names of the
/// modules declared `#[cfg(test)] mod name;` (test files).
fn strip_tests(toks: Vec<Tok>) -> (Vec<Tok>, Vec<String>) {
    let mut out = Vec::new();
    let mut test_mods = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        if is_cfg_test(&toks[i..]) {
            i += 7;
            // further attributes of the same item
            while toks.get(i) == Some(&Tok::Punct('#')) && toks.get(i + 1) == Some(&Tok::Punct('['))
            {
                i = skip_group(&toks, i + 1);
            }
            let start = i;
            let end = skip_item(&toks, i);
            let item = &toks[start..end];
            if let Some(p) = item.iter().position(|t| *t == Tok::Ident("mod".into()))
                && let Some(Tok::Ident(name)) = item.get(p + 1)
                && item.get(p + 2) == Some(&Tok::Punct(';'))
            {
                test_mods.push(name.clone());
            }
            i = end;
        } else {
            out.push(toks[i].clone());
            i += 1;
        }
    }
    (out, test_mods)
}

fn is_cfg_test(t: &[Tok]) -> bool {
    let want = [
        Tok::Punct('#'),
        Tok::Punct('['),
        Tok::Ident("cfg".into()),
        Tok::Punct('('),
        Tok::Ident("test".into()),
        Tok::Punct(')'),
        Tok::Punct(']'),
    ];
    t.len() >= want.len() && t[..want.len()] == want
}

/// From an opening bracket at `i`, the index after its matching close.
fn skip_group(toks: &[Tok], mut i: usize) -> usize {
    let mut depth = 0i32;
    while i < toks.len() {
        match toks[i] {
            Tok::Punct('(' | '[' | '{') => depth += 1,
            Tok::Punct(')' | ']' | '}') => {
                depth -= 1;
                if depth == 0 {
                    return i + 1;
                }
            }
            _ => {}
        }
        i += 1;
    }
    i
}

/// One item from `i`: up to a `;` outside brackets, or through its first
/// top-level `{ … }` block.
fn skip_item(toks: &[Tok], mut i: usize) -> usize {
    while i < toks.len() {
        match toks[i] {
            Tok::Punct(';') => return i + 1,
            Tok::Punct('{') => return skip_group(toks, i),
            Tok::Punct('(' | '[') => i = skip_group(toks, i),
            _ => i += 1,
        }
    }
    i
}

/// Every `crate::`/`super::`/`self::` path in `toks`, made absolute, groups
/// expanded.
fn paths(toks: &[Tok], here: &[String]) -> Vec<Vec<String>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < toks.len() {
        let after_path = i > 0 && toks[i - 1] == Tok::Path;
        if let Tok::Ident(head) = &toks[i]
            && !after_path
            && toks.get(i + 1) == Some(&Tok::Path)
        {
            let base = match head.as_str() {
                "crate" => Some(Vec::new()),
                "self" => Some(here.to_vec()),
                "super" => Some(here[..here.len().saturating_sub(1)].to_vec()),
                _ => None,
            };
            if let Some(base) = base {
                i = tree(toks, i + 2, base, &mut out);
                continue;
            }
        }
        i += 1;
    }
    out
}

/// A use tree after a `::` at `i`, under `prefix`: pushes its leaves, returns
/// the index after it.
fn tree(toks: &[Tok], mut i: usize, mut prefix: Vec<String>, out: &mut Vec<Vec<String>>) -> usize {
    loop {
        match toks.get(i) {
            Some(Tok::Ident(s)) if s == "super" => {
                prefix.pop();
            }
            Some(Tok::Ident(s)) if s == "self" => {}
            Some(Tok::Ident(s)) => prefix.push(s.clone()),
            Some(Tok::Punct('{')) => {
                i += 1;
                loop {
                    match toks.get(i) {
                        None => return i,
                        Some(Tok::Punct('}')) => return i + 1,
                        Some(Tok::Punct(',')) => i += 1,
                        Some(Tok::Ident(s)) if s == "self" => {
                            out.push(prefix.clone());
                            i += 1;
                        }
                        Some(Tok::Ident(_)) => i = tree(toks, i, prefix.clone(), out),
                        Some(_) => i += 1,
                    }
                }
            }
            _ => {
                // `*`, or anything else: the prefix is the leaf
                out.push(prefix);
                return i;
            }
        }
        i += 1;
        if toks.get(i) == Some(&Tok::Path) {
            i += 1;
        } else {
            out.push(prefix);
            return i;
        }
    }
}

/// Tarjan's strongly connected components.
fn sccs(edges: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct St<'a> {
        edges: &'a BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'a str, usize>,
        low: BTreeMap<&'a str, usize>,
        stack: Vec<&'a str>,
        on: BTreeSet<&'a str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'a>(s: &mut St<'a>, v: &'a str) {
        let n = s.index.len();
        s.index.insert(v, n);
        s.low.insert(v, n);
        s.stack.push(v);
        s.on.insert(v);
        if let Some(ws) = s.edges.get(v) {
            for w in ws {
                let w = w.as_str();
                if !s.index.contains_key(w) {
                    visit(s, w);
                    let lw = s.low[w];
                    let lv = s.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(lw);
                } else if s.on.contains(w) {
                    let iw = s.index[w];
                    let lv = s.low.get_mut(v).expect("visited");
                    *lv = (*lv).min(iw);
                }
            }
        }
        if s.low[v] == s.index[v] {
            let mut comp = Vec::new();
            while let Some(w) = s.stack.pop() {
                s.on.remove(w);
                comp.push(w.to_owned());
                if w == v {
                    break;
                }
            }
            s.out.push(comp);
        }
    }
    let mut s = St {
        edges,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        on: BTreeSet::new(),
        out: Vec::new(),
    };
    for v in edges.keys() {
        if !s.index.contains_key(v.as_str()) {
            visit(&mut s, v);
        }
    }
    s.out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A scratch `src/` tree with the given files.
    fn tree_of(files: &[(&str, &str)]) -> tempfile_free::Dir {
        let d = tempfile_free::Dir::new();
        for (rel, text) in files {
            let p = d.0.join(rel);
            std::fs::create_dir_all(p.parent().unwrap()).unwrap();
            std::fs::write(p, text).unwrap();
        }
        d
    }

    /// A temp dir without a dependency (removed on drop).
    mod tempfile_free {
        pub struct Dir(pub std::path::PathBuf);
        impl Dir {
            pub fn new() -> Dir {
                use std::sync::atomic::{AtomicUsize, Ordering};
                static N: AtomicUsize = AtomicUsize::new(0);
                let p = std::env::temp_dir().join(format!(
                    "slushsim-testkit-{}-{}",
                    std::process::id(),
                    N.fetch_add(1, Ordering::Relaxed)
                ));
                std::fs::create_dir_all(&p).unwrap();
                Dir(p)
            }
        }
        impl Drop for Dir {
            fn drop(&mut self) {
                let _ = std::fs::remove_dir_all(&self.0);
            }
        }
    }

    #[test]
    fn siblings_that_import_each_other_are_a_circle() {
        let d = tree_of(&[
            ("lib.rs", "pub mod a;\npub mod b;\n"),
            ("a.rs", "use crate::b::{B, other::{X}};\npub struct A;\n"),
            (
                "b.rs",
                "pub struct B;\nfn f() -> crate::a::A { crate::a::A }\n",
            ),
        ]);
        let c = circles(&d.0).unwrap();
        assert_eq!(c.len(), 1, "{c:?}");
        assert_eq!(c[0].files, ["a.rs", "b.rs"]);
        assert_eq!(
            c[0].edges,
            [
                ("a.rs".into(), "b.rs".into()),
                ("b.rs".into(), "a.rs".into())
            ]
        );
    }

    #[test]
    fn a_three_file_loop_through_super_paths_is_found() {
        let d = tree_of(&[
            ("m/mod.rs", "mod x; mod y;\nuse crate::other::O;\n"),
            ("m/x.rs", "use super::y::Y;\n"),
            (
                "m/y.rs",
                "pub struct Y; fn f() { super::super::other::g(); }\n",
            ),
            ("other.rs", "pub fn g() {}\npub struct O(crate::m::x::X);\n"),
        ]);
        let c = circles(&d.0).unwrap();
        assert_eq!(c.len(), 1, "{c:?}");
        assert_eq!(c[0].files, ["m/x.rs", "m/y.rs", "other.rs"]);
    }

    #[test]
    fn a_front_door_and_its_children_are_not_a_circle() {
        // mod.rs re-exports its children; the children use the parent's items
        let d = tree_of(&[
            ("m/mod.rs", "mod x;\npub use self::x::X;\npub struct P;\n"),
            ("m/x.rs", "use super::P;\npub struct X(P);\n"),
        ]);
        assert_eq!(circles(&d.0).unwrap(), []);
    }

    #[test]
    fn test_code_comments_and_strings_do_not_count() {
        let d = tree_of(&[
            ("lib.rs", "pub mod a;\npub mod b;\n"),
            (
                "a.rs",
                "use crate::b::B;\n\
                 #[cfg(test)]\n#[allow(unused)]\nmod tests { use crate::a::A; use crate::lib; }\n",
            ),
            (
                "b.rs",
                "pub struct B;\n// crate::a::A\n/* crate::a::A */\n\
                 const S: &str = \"crate::a::A\"; const R: &str = r#\"crate::a::A\"#;\n\
                 fn l<'a>(x: &'a str) -> char { '\"' }\n\
                 #[cfg(test)]\nfn helper() -> crate::a::A { todo!() }\n\
                 #[cfg(test)]\nmod tests;\n",
            ),
            ("b/tests.rs", "use crate::a::A;\n"),
        ]);
        let g = Graph::scan(&d.0).unwrap();
        assert_eq!(g.edges(), [("a.rs".to_string(), "b.rs".to_string())]);
        assert_eq!(g.circles(), []);
    }
}
