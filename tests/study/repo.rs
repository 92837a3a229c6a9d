//! Structure of the repository itself: each crate's modules import only the layers below
//! their own, never in a circle, and no tracked file names a path outside the repository.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The layers of each crate, bottom to top, and the layers each may import (`ARCHITECTURE.md`).
/// A layer is a folder of `src/` (or a root file such as `error.rs`); its modules may use one
/// another (never in a circle) and the layers listed here, nothing above.
/// Each layer with the layers it may import.
type Layers = &'static [(&'static str, &'static [&'static str])];

const SOLVER_LAYERS: Layers = &[
    ("error", &[]),
    ("numeric", &[]),
    ("beam", &["error", "numeric"]),
    ("input", &["error", "beam"]),
    ("model", &["error", "numeric", "beam", "input"]),
    ("observe", &["error", "numeric", "beam", "input", "model"]),
    (
        "solve",
        &["error", "numeric", "beam", "input", "model", "observe"],
    ),
    // the standards read resolved inputs; they never integrate or observe a passage
    ("standards", &["error", "beam", "input", "model"]),
    (
        "verify",
        &[
            "error",
            "numeric",
            "beam",
            "input",
            "model",
            "observe",
            "solve",
            "standards",
        ],
    ),
];
const STUDY_LAYERS: Layers = &[
    ("io", &[]),
    ("study", &["io"]),
    ("files", &["io", "study"]),
    ("analysis", &["io", "study", "files"]),
    ("report", &["io", "study", "files", "analysis"]),
    // a finished run writes its summaries and its report
    ("run", &["io", "study", "files", "analysis", "report"]),
    (
        "en1991",
        &["io", "study", "files", "analysis", "report", "run"],
    ),
    (
        "commands",
        &[
            "io", "study", "files", "analysis", "report", "run", "en1991",
        ],
    ),
];

/// The layer and module of a source file (`src/observe/response.rs` → (`observe`, `response`),
/// `src/error.rs` → (`error`, `error`)); `None` for the crate root and binaries.
fn unit_of(src: &Path, file: &Path) -> Option<(String, String)> {
    let rel = file.strip_prefix(src).ok()?;
    let parts: Vec<String> = rel
        .components()
        .map(|c| {
            c.as_os_str()
                .to_string_lossy()
                .trim_end_matches(".rs")
                .to_string()
        })
        .collect();
    match parts.as_slice() {
        [one] if one != "lib" && one != "main" => Some((one.clone(), one.clone())),
        [layer, module, ..] if layer != "bin" => Some((layer.clone(), module.clone())),
        _ => None,
    }
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The paths a line of code names after `crate::`, as their first two segments
/// (`crate::a::b::C` → [a, b]; `use crate::{a::b, c}` → [a, b], [c]). Comments are skipped.
fn crate_paths(line: &str) -> Vec<Vec<String>> {
    let code = line.split("//").next().unwrap_or("");
    let mut out = Vec::new();
    for (i, _) in code.match_indices("crate::") {
        let rest = &code[i + "crate::".len()..];
        let items: Vec<&str> = match rest.strip_prefix('{') {
            Some(group) => group.split('}').next().unwrap_or("").split(',').collect(),
            None => vec![rest],
        };
        for item in items {
            let segs: Vec<String> = item
                .trim()
                .split("::")
                .map(|s| {
                    s.split(|c: char| !(c.is_alphanumeric() || c == '_'))
                        .next()
                        .unwrap_or("")
                        .to_string()
                })
                .take(2)
                .collect();
            if segs.first().is_some_and(|s| !s.is_empty()) {
                out.push(segs);
            }
        }
    }
    out
}

/// (layer, module) → the (layer, module)s of the same crate it names; and every reference to
/// a lower-case `crate::name` that is not a layer (a root re-export used from inside: it would
/// hide the layer it reaches), as `file: name`.
type Graph = BTreeMap<(String, String), BTreeSet<(String, String)>>;
fn import_graph(src: &Path) -> (Graph, Vec<String>) {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let layers: BTreeSet<String> = files
        .iter()
        .filter_map(|f| unit_of(src, f))
        .map(|u| u.0)
        .collect();
    let mut graph = Graph::new();
    let mut hidden = Vec::new();
    for f in &files {
        let Some(unit) = unit_of(src, f) else {
            continue;
        };
        let text = std::fs::read_to_string(f).unwrap();
        let deps = graph.entry(unit.clone()).or_default();
        for line in text.lines() {
            for p in crate_paths(line) {
                let layer = &p[0];
                if !layers.contains(layer) {
                    if layer.starts_with(|c: char| c.is_lowercase()) {
                        hidden.push(format!("{}: crate::{layer}", f.display()));
                    }
                    continue;
                }
                let module = match p.get(1) {
                    // `crate::layer::module`, else the layer's own file (its `mod.rs` or re-exports)
                    Some(m)
                        if src.join(layer).join(format!("{m}.rs")).exists()
                            || src.join(layer).join(m).is_dir() =>
                    {
                        m.clone()
                    }
                    _ if layer == "error" => "error".to_string(),
                    _ => "mod".to_string(),
                };
                let target = (layer.clone(), module);
                if target != unit {
                    deps.insert(target);
                }
            }
        }
    }
    (graph, hidden)
}

/// The edges of the graph that go to a layer its entry does not allow.
fn layer_violations(graph: &Graph, allowed: &[(&str, &[&str])]) -> Vec<String> {
    let may = |from: &str, to: &str| {
        from == to || allowed.iter().any(|(l, ok)| *l == from && ok.contains(&to))
    };
    let mut bad = Vec::new();
    for ((fl, fm), deps) in graph {
        if !allowed.iter().any(|(l, _)| l == fl) {
            bad.push(format!("{fl}/{fm}: layer not in the list"));
        }
        for (tl, tm) in deps {
            if !may(fl, tl) {
                bad.push(format!("{fl}/{fm} -> {tl}/{tm}"));
            }
        }
    }
    bad
}

/// A cycle of the graph, if any (depth-first search).
fn find_cycle<N: Ord + Clone>(graph: &BTreeMap<N, BTreeSet<N>>) -> Option<Vec<N>> {
    fn visit<N: Ord + Clone>(
        g: &BTreeMap<N, BTreeSet<N>>,
        n: &N,
        stack: &mut Vec<N>,
        done: &mut BTreeSet<N>,
    ) -> Option<Vec<N>> {
        if let Some(i) = stack.iter().position(|s| s == n) {
            let mut c = stack[i..].to_vec();
            c.push(n.clone());
            return Some(c);
        }
        if done.contains(n) {
            return None;
        }
        stack.push(n.clone());
        for d in g.get(n).into_iter().flatten() {
            if let Some(c) = visit(g, d, stack, done) {
                return Some(c);
            }
        }
        stack.pop();
        done.insert(n.clone());
        None
    }
    let mut done = BTreeSet::new();
    for n in graph.keys() {
        if let Some(c) = visit(graph, n, &mut Vec::new(), &mut done) {
            return Some(c);
        }
    }
    None
}

fn crates() -> [(&'static str, Layers); 2] {
    [("tbi-solver", SOLVER_LAYERS), ("tbi-study", STUDY_LAYERS)]
}

#[test]
fn every_module_imports_only_the_layers_below_it() {
    for (krate, layers) in crates() {
        let src = root().join("crates").join(krate).join("src");
        let (g, hidden) = import_graph(&src);
        let found: BTreeSet<&str> = g.keys().map(|(l, _)| l.as_str()).collect();
        let listed: BTreeSet<&str> = layers.iter().map(|(l, _)| *l).collect();
        assert_eq!(
            found, listed,
            "{krate}: the layers on disk and in the list differ"
        );
        let bad = layer_violations(&g, layers);
        assert!(
            bad.is_empty(),
            "{krate}: imports against the layering:\n{}",
            bad.join("\n")
        );
        assert!(
            hidden.is_empty(),
            "{krate}: paths through root re-exports (name the layer):\n{}",
            hidden.join("\n")
        );
    }
}

#[test]
fn a_planted_upward_edge_is_detected() {
    let dir = tempfile::tempdir().unwrap();
    let src = dir.path();
    for d in ["model", "solve"] {
        std::fs::create_dir(src.join(d)).unwrap();
    }
    std::fs::write(
        src.join("model/bridge.rs"),
        "use crate::solve::newmark::Kernel; // up\n",
    )
    .unwrap();
    std::fs::write(
        src.join("solve/newmark.rs"),
        "use crate::{model::bridge::Bridge, error};\n",
    )
    .unwrap();
    std::fs::write(
        src.join("solve/mod.rs"),
        "pub mod newmark; // crate::case in a comment\n",
    )
    .unwrap();
    let (g, hidden) = import_graph(src);
    let bad = layer_violations(&g, SOLVER_LAYERS);
    assert_eq!(bad, ["model/bridge -> solve/newmark"]);
    assert_eq!(hidden.len(), 1, "{hidden:?}"); // `crate::error` is no layer of this tree
}

#[test]
fn no_module_imports_in_a_circle() {
    for (krate, _) in crates() {
        let src = root().join("crates").join(krate).join("src");
        let (g, _) = import_graph(&src);
        assert!(g.len() > 10, "{krate}: modules found: {:?}", g.keys());
        if let Some(c) = find_cycle(&g) {
            let names: Vec<String> = c.iter().map(|(l, m)| format!("{l}/{m}")).collect();
            panic!(
                "{krate}: modules import in a circle: {}",
                names.join(" -> ")
            );
        }
    }
    // the detector finds a planted cycle
    let mut g: BTreeMap<&str, BTreeSet<&str>> = BTreeMap::new();
    g.entry("a").or_default().insert("b");
    g.entry("b").or_default().insert("c");
    g.entry("c").or_default().insert("a");
    assert_eq!(find_cycle(&g).unwrap(), ["a", "b", "c", "a"]);
}

#[test]
fn no_tracked_file_names_a_path_outside_the_repository() {
    let out = std::process::Command::new("git")
        .args(["ls-files", "-z"])
        .current_dir(root())
        .output();
    let Some(out) = out.ok().filter(|o| o.status.success()) else {
        eprintln!("SKIPPED: not a git checkout");
        return;
    };
    // the names of the workplace's reference files, spelt so this file does not match itself
    let needles = [
        ["..", "/shared"].concat(),
        ["shared", "/reference"].concat(),
        ["MODEL", ".md"].concat(),
        ["PERFORMANCE", ".md"].concat(),
        ["TRAINS", ".md"].concat(),
        ["paper", ".txt"].concat(),
        ["STYLE", ".md"].concat(),
    ];
    let mut hits = Vec::new();
    for f in String::from_utf8_lossy(&out.stdout).split('\0') {
        if f.is_empty() {
            continue;
        }
        let Ok(text) = std::fs::read_to_string(root().join(f)) else {
            continue; // binary or removed in the work tree
        };
        for n in &needles {
            if let Some(i) = text.find(n.as_str()) {
                let line = text[..i].matches('\n').count() + 1;
                hits.push(format!("{f}:{line}: {n}"));
            }
        }
    }
    assert!(
        hits.is_empty(),
        "files name paths outside the repository:\n{}",
        hits.join("\n")
    );
}
