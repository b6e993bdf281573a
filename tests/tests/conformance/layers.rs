//! The layers hold: the GPU contract (`farol-gpu`) knows no scene, the
//! devices depend on it alone, the reference on it and the formulas
//! (`farol-formulas`), the formulas on the contract alone, no crate's modules import each other in a
//! cycle, and no module names an item through its crate's root where the
//! defining module exists.
//!
//! How it is checked: each crate's top-level modules (`src/*.rs`) are read
//! as text, their comments and test modules dropped; a path `crate::m…`
//! (also inside `use crate::{m::…, …}`) makes module `m` a dependency. A
//! cycle is a strongly connected set of modules. A root import is a path
//! `crate::Name` where `lib.rs` re-exports `Name` from one of the crate's
//! modules (`pub use m::{Name, …}`). The crates' `[dependencies]` are read
//! from their `Cargo.toml`.

#![allow(clippy::unwrap_used)] // a test that cannot unwrap has failed

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Every crate's `src` folder.
fn sources() -> Vec<PathBuf> {
    let mut dirs: Vec<PathBuf> = std::fs::read_dir(root().join("crates"))
        .unwrap()
        .map(|e| e.unwrap().path().join("src"))
        .filter(|p| p.join("lib.rs").exists())
        .collect();
    dirs.extend([root().join("apps/farol/src"), root().join("tests/src")]);
    dirs.sort();
    dirs
}

/// A module's code without its comments and its test module.
fn code(text: &str) -> String {
    let text = text
        .find("#[cfg(test)]\nmod tests")
        .map_or(text, |i| &text[..i]);
    text.lines()
        .map(|l| l.find("//").map_or(l, |i| &l[..i]))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The identifiers that start the paths after `crate::` in `code`,
/// including each one inside `crate::{…}`.
fn crate_paths(code: &str) -> Vec<&str> {
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(i) = rest.find("crate::") {
        rest = &rest[i + "crate::".len()..];
        if let Some(group) = rest.strip_prefix('{') {
            let end = group.find('}').unwrap_or(group.len());
            for item in group[..end].split(',') {
                let item = item.trim();
                let ident = item.split("::").next().unwrap_or("").trim();
                if !ident.is_empty() {
                    out.push(ident);
                }
            }
        } else {
            let end = rest
                .find(|c: char| !(c.is_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            out.push(&rest[..end]);
        }
    }
    out
}

/// The modules of a crate and their code.
fn modules(src: &Path) -> BTreeMap<String, String> {
    std::fs::read_dir(src)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "rs"))
        .map(|p| {
            (
                p.file_stem().unwrap().to_string_lossy().into_owned(),
                code(&std::fs::read_to_string(&p).unwrap()),
            )
        })
        .collect()
}

/// The names `lib.rs` re-exports from the crate's own modules.
fn reexports(lib: &str, modules: &BTreeMap<String, String>) -> BTreeMap<String, String> {
    let mut out = BTreeMap::new();
    for statement in lib.split(';') {
        let Some(path) = statement.trim().strip_prefix("pub use ") else {
            continue;
        };
        let Some((module, items)) = path.split_once("::") else {
            continue;
        };
        if !modules.contains_key(module) || module == "lib" {
            continue;
        }
        let items = items.trim().trim_start_matches('{').trim_end_matches('}');
        for item in items.split(',') {
            let name = item.trim();
            if name.chars().next().is_some_and(char::is_uppercase) {
                out.insert(name.to_owned(), module.to_owned());
            }
        }
    }
    out
}

/// The strongly connected sets of more than one module (Tarjan's).
fn cycles(graph: &BTreeMap<String, BTreeSet<String>>) -> Vec<Vec<String>> {
    struct Walk<'g> {
        graph: &'g BTreeMap<String, BTreeSet<String>>,
        index: BTreeMap<&'g str, usize>,
        low: BTreeMap<&'g str, usize>,
        stack: Vec<&'g str>,
        out: Vec<Vec<String>>,
    }
    fn visit<'g>(w: &mut Walk<'g>, v: &'g str) {
        let n = w.index.len();
        w.index.insert(v, n);
        w.low.insert(v, n);
        w.stack.push(v);
        for u in &w.graph[v] {
            let u = u.as_str();
            if !w.index.contains_key(u) {
                visit(w, u);
                let l = w.low[u].min(w.low[v]);
                w.low.insert(v, l);
            } else if w.stack.contains(&u) {
                let l = w.index[u].min(w.low[v]);
                w.low.insert(v, l);
            }
        }
        if w.low[v] == w.index[v] {
            let mut set = Vec::new();
            while let Some(u) = w.stack.pop() {
                set.push(u.to_owned());
                if u == v {
                    break;
                }
            }
            if set.len() > 1 {
                set.sort();
                w.out.push(set);
            }
        }
    }
    let mut w = Walk {
        graph,
        index: BTreeMap::new(),
        low: BTreeMap::new(),
        stack: Vec::new(),
        out: Vec::new(),
    };
    for v in graph.keys() {
        if !w.index.contains_key(v.as_str()) {
            visit(&mut w, v);
        }
    }
    w.out
}

/// A crate's module graph and its root imports (`module: crate::Name`).
fn check(src: &Path) -> (BTreeMap<String, BTreeSet<String>>, Vec<String>) {
    let modules = modules(src);
    let exported = reexports(modules.get("lib").map_or("", String::as_str), &modules);
    let mut graph = BTreeMap::new();
    let mut roots = Vec::new();
    for (name, code) in modules.iter().filter(|(n, _)| *n != "lib") {
        let mut deps = BTreeSet::new();
        for ident in crate_paths(code) {
            if ident != name && ident != "lib" && modules.contains_key(ident) {
                deps.insert(ident.to_owned());
            }
            if let Some(module) = exported.get(ident) {
                roots.push(format!("{name}: crate::{ident} (defined in {module})"));
            }
        }
        graph.insert(name.clone(), deps);
    }
    (graph, roots)
}

#[test]
fn no_crate_has_an_import_cycle_or_a_root_import() {
    let mut problems = Vec::new();
    let mut modules = 0;
    for src in sources() {
        let (graph, roots) = check(&src);
        modules += graph.len();
        for cycle in cycles(&graph) {
            problems.push(format!("{}: a cycle among {cycle:?}", src.display()));
        }
        for r in roots {
            problems.push(format!("{}: {r}", src.display()));
        }
    }
    assert!(modules > 60, "only {modules} modules read");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn the_check_finds_a_cycle_and_a_root_import_where_there_are() {
    // The checker on a crate made to fail: a ↔ b, and c naming `crate::B`.
    let dir = std::env::temp_dir().join(format!("farol-layers-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let write = |name: &str, text: &str| std::fs::write(dir.join(name), text).unwrap();
    write("lib.rs", "mod a;\nmod b;\nmod c;\npub use b::{B, Other};\n");
    write(
        "a.rs",
        "use crate::b::B; // crate::c in a comment is no import\n",
    );
    write(
        "b.rs",
        "pub struct B;\npub struct Other;\nfn f() { crate::a::g() }\n",
    );
    write(
        "c.rs",
        "use crate::{B};\n#[cfg(test)]\nmod tests {\n    use crate::a::A;\n}\n",
    );
    let (graph, roots) = check(&dir);
    std::fs::remove_dir_all(&dir).unwrap();
    assert_eq!(cycles(&graph), vec![vec!["a".to_owned(), "b".to_owned()]]);
    assert_eq!(roots, vec!["c: crate::B (defined in b)".to_owned()]);
    assert!(
        graph["c"].is_empty(),
        "a test module's imports are not the module's"
    );
}

/// The `[dependencies]` table of a crate's manifest, by name.
fn dependencies(manifest: &str) -> BTreeSet<String> {
    let text = std::fs::read_to_string(root().join(manifest)).unwrap();
    let table = text
        .split("\n[")
        .find(|t| t.starts_with("dependencies]"))
        .unwrap_or("");
    table
        .lines()
        .skip(1)
        .filter_map(|l| l.split(['.', '=', ' ']).next())
        .filter(|n| !n.is_empty() && !n.starts_with('#'))
        .map(str::to_owned)
        .collect()
}

#[test]
fn each_layer_depends_only_on_the_layers_below_it() {
    for device in [
        "crates/backend-gl/Cargo.toml",
        "crates/backend-wgpu/Cargo.toml",
    ] {
        let deps = dependencies(device);
        let farol: Vec<_> = deps.iter().filter(|d| d.starts_with("farol-")).collect();
        assert_eq!(farol, ["farol-gpu"], "{device}: {deps:?}");
    }
    // The reference: the contract and the formulas; the formulas: the
    // contract alone (they know no scene).
    for (krate, want) in [
        (
            "crates/reference/Cargo.toml",
            &["farol-formulas", "farol-gpu"][..],
        ),
        ("crates/formulas/Cargo.toml", &["farol-gpu"][..]),
    ] {
        let deps = dependencies(krate);
        let farol: Vec<_> = deps.iter().filter(|d| d.starts_with("farol-")).collect();
        assert_eq!(farol, want, "{krate}: {deps:?}");
    }
    let contract = dependencies("crates/gpu/Cargo.toml");
    assert!(
        contract.iter().all(|d| !d.starts_with("farol-")) && contract.contains("glam"),
        "farol-gpu: {contract:?}"
    );
}
