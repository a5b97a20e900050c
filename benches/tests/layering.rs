//! The layering of ARCHITECTURE.md, checked on the sources: which workspace crate may use which
//! ("Arrows point down"), and no import cycle between the modules of a crate, whether a module
//! names another by its path (`crate::state::Nodes`) or by a name the crate root re-exports
//! (`use crate::Nodes`).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Each crate and the workspace crates it may depend on (normal dependencies; tests and
/// benchmarks may use more).
const ALLOWED: &[(&str, &[&str])] = &[
    ("mesh", &[]),
    ("random", &[]),
    ("roughness", &[]),
    ("forces", &["cellsim-mesh"]),
    ("division", &["cellsim-mesh", "cellsim-random"]),
    (
        "integrator",
        &["cellsim-mesh", "cellsim-forces", "cellsim-random"],
    ),
    (
        "disorder",
        &["cellsim-mesh", "cellsim-forces", "cellsim-random"],
    ),
    (
        "sim",
        &[
            "cellsim-mesh",
            "cellsim-forces",
            "cellsim-random",
            "cellsim-division",
            "cellsim-disorder",
            "cellsim-integrator",
        ],
    ),
    (
        "io",
        &[
            "cellsim-mesh",
            "cellsim-forces",
            "cellsim-sim",
            "cellsim-roughness",
        ],
    ),
    (
        "cli",
        &[
            "cellsim-mesh",
            "cellsim-sim",
            "cellsim-io",
            "cellsim-roughness",
        ],
    ),
    (
        "python",
        &[
            "cellsim-mesh",
            "cellsim-sim",
            "cellsim-io",
            "cellsim-roughness",
        ],
    ),
];

/// The `cellsim-*` names under `[dependencies]` of a manifest.
fn workspace_dependencies(manifest: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    let mut in_deps = false;
    for line in manifest.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_deps = line == "[dependencies]";
            continue;
        }
        if in_deps && line.starts_with("cellsim-") {
            let name: String = line
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '-')
                .collect();
            out.insert(name);
        }
    }
    out
}

#[test]
fn crates_use_only_the_crates_below_them() {
    let dir = root().join("crates");
    let mut seen = BTreeSet::new();
    let mut wrong = Vec::new();
    for entry in std::fs::read_dir(&dir).expect("crates/") {
        let path = entry.expect("a directory entry").path();
        let manifest = path.join("Cargo.toml");
        if !manifest.exists() {
            continue;
        }
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let Some((_, allowed)) = ALLOWED.iter().find(|(c, _)| *c == name) else {
            panic!("crates/{name} is not in the layering table of this test (and ARCHITECTURE.md)");
        };
        seen.insert(name.clone());
        let text = std::fs::read_to_string(&manifest).unwrap();
        for dep in workspace_dependencies(&text) {
            if !allowed.contains(&dep.as_str()) {
                wrong.push(format!("crates/{name} depends on {dep}"));
            }
        }
    }
    assert_eq!(seen.len(), ALLOWED.len(), "crates missing: {seen:?}");
    assert!(
        wrong.is_empty(),
        "against the layering:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn the_manifest_reader_finds_the_dependencies() {
    let text = "[package]\nname = \"x\"\n[dependencies]\ncellsim-mesh.workspace = true\n\
                cellsim-forces = { path = \"../forces\" }\nrayon = \"1\"\n\
                [dev-dependencies]\ncellsim-sim.workspace = true\n";
    let deps: Vec<String> = workspace_dependencies(text).into_iter().collect();
    assert_eq!(deps, ["cellsim-forces", "cellsim-mesh"]);
}

/// The top-level modules of a crate's `src/` and, for each, the top-level modules its sources
/// name through `crate::` (comments left out): paths into a module (`crate::state::Nodes`) and
/// names the crate root re-exports (`use crate::Nodes`, `use crate::{Nodes, Pair}`), which
/// belong to the module the root takes them from.
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files: Vec<(String, String)> = Vec::new();
    let mut root = String::new();
    for entry in std::fs::read_dir(src).unwrap() {
        let path = entry.unwrap().path();
        let name = path.file_stem().unwrap().to_string_lossy().to_string();
        if path.is_dir() {
            let mut stack = vec![path];
            while let Some(d) = stack.pop() {
                for e in std::fs::read_dir(&d).unwrap() {
                    let p = e.unwrap().path();
                    if p.is_dir() {
                        stack.push(p);
                    } else if p.extension().is_some_and(|e| e == "rs") {
                        files.push((name.clone(), std::fs::read_to_string(&p).unwrap()));
                    }
                }
            }
        } else if path.extension().is_some_and(|e| e == "rs") {
            let text = std::fs::read_to_string(&path).unwrap();
            if name == "lib" || name == "main" {
                root.push_str(&text);
            } else {
                files.push((name, text));
            }
        }
    }
    graph_of(&root, &files)
}

/// Source text without its comments (what follows `//` on each line).
fn code_of(text: &str) -> String {
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The leading identifier of `s`.
fn ident(s: &str) -> String {
    s.chars()
        .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
        .collect()
}

/// The first segment of every path of a `use` tree (`a::B`, `{a::B, C}`, `{self, x::{y, z}}`):
/// for `crate::TREE`, the crate's items it names at the top.
fn tree_heads(tree: &str) -> Vec<String> {
    let tree = tree.trim_start();
    let Some(inner) = tree.strip_prefix('{') else {
        return vec![ident(tree)];
    };
    // Split the group at its top-level commas.
    let (mut depth, mut start, mut heads) = (0usize, 0usize, Vec::new());
    for (i, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                heads.push(ident(inner[start..i].trim_start()));
                break;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                heads.push(ident(inner[start..i].trim_start()));
                start = i + 1;
            }
            _ => {}
        }
    }
    heads.retain(|h| !h.is_empty());
    heads
}

/// The names the crate root imports from each of its modules, which its modules may then name
/// as `crate::NAME` (`pub use state::{Nodes, Pair}`: `Nodes` and `Pair` belong to `state`; also
/// `pub(crate) use`, a plain `use` and paths written from `crate::` or `self::`).
fn reexports(root: &str, modules: &BTreeSet<String>) -> BTreeMap<String, String> {
    let code = code_of(root);
    let mut out = BTreeMap::new();
    let mut rest = code.as_str();
    while let Some(at) = rest.find("use ") {
        // A `use` item, not the end of a word such as `because`.
        let starts_item = rest[..at]
            .chars()
            .next_back()
            .is_none_or(|c| c.is_whitespace() || c == ')' || c == ';' || c == '}');
        rest = &rest[at + "use ".len()..];
        if !starts_item {
            continue;
        }
        let end = rest.find(';').unwrap_or(rest.len());
        let item = rest[..end].trim_start();
        let item = item
            .strip_prefix("crate::")
            .or_else(|| item.strip_prefix("self::"))
            .unwrap_or(item);
        let module = ident(item);
        if modules.contains(&module)
            && let Some(tree) = item.strip_prefix(&format!("{module}::"))
        {
            // The names this re-export brings to the root: the last segment of each path.
            let names = tree.split([',', '{', '}']).filter_map(|p| {
                let p = p.trim();
                let last = p.rsplit("::").next().unwrap_or("");
                let name = match last.split_once(" as ") {
                    Some((_, alias)) => alias.trim(),
                    None => last,
                };
                (!name.is_empty() && name != "self").then(|| name.to_string())
            });
            for n in names {
                out.insert(n, module.clone());
            }
        }
        rest = &rest[end..];
    }
    out
}

/// The module graph of a crate from its root's text and its modules' (module, text) pairs.
fn graph_of(root: &str, files: &[(String, String)]) -> BTreeMap<String, BTreeSet<String>> {
    let modules: BTreeSet<String> = files.iter().map(|(m, _)| m.clone()).collect();
    let names = reexports(root, &modules);
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (module, text) in files {
        let code = code_of(text);
        let edges = graph.entry(module.clone()).or_default();
        let mut rest = code.as_str();
        while let Some(at) = rest.find("crate::") {
            rest = &rest[at + "crate::".len()..];
            for used in tree_heads(rest) {
                let target = if modules.contains(&used) {
                    Some(used)
                } else {
                    names.get(&used).cloned()
                };
                if let Some(t) = target.filter(|t| t != module) {
                    edges.insert(t);
                }
            }
        }
    }
    graph
}

#[test]
fn the_module_graph_sees_paths_groups_and_names_the_root_reexports() {
    let root = "mod a;\nmod b;\nmod c;\nmod d;\npub use a::{Thing, deep::Other as Renamed};\n\
                pub use c::Single;\n// pub use d::Commented;\n";
    let files = [
        ("a".to_string(), "pub struct Thing;".to_string()),
        (
            "b".to_string(),
            "use crate::Thing;\nuse crate::{\n    Renamed,\n    c::{x, y},\n};\n".to_string(),
        ),
        (
            "c".to_string(),
            "use crate::Single; // crate::d::x".to_string(),
        ),
        ("d".to_string(), "fn f() { crate::Commented; }".to_string()),
    ];
    let g = graph_of(root, &files);
    let edges = |m: &str| g[m].iter().cloned().collect::<Vec<_>>();
    assert_eq!(edges("b"), ["a", "c"]);
    // A module's own re-exported name is no edge, and neither is a comment.
    assert!(edges("c").is_empty(), "{:?}", edges("c"));
    // A name the root does not re-export (here only in a comment) belongs to no module.
    assert!(edges("d").is_empty(), "{:?}", edges("d"));
    assert!(edges("a").is_empty());
}

#[test]
fn a_cycle_through_names_the_root_reexports_is_found() {
    // `a` and `b` name each other only by the names the root re-exports: no `crate::a::` or
    // `crate::b::` path anywhere.
    let root = "mod a;\nmod b;\npub use a::Thing;\npub(crate) use self::b::{Other, inner::Deep};\n";
    let files = [
        (
            "a".to_string(),
            "use crate::{Deep, Other};\npub struct Thing;".to_string(),
        ),
        (
            "b".to_string(),
            "pub fn other() -> crate::Thing { todo!() }".to_string(),
        ),
    ];
    let g = graph_of(root, &files);
    let cycle = find_cycle(&g).expect("the cycle a -> b -> a");
    assert_eq!(cycle.first(), cycle.last());
    let members: BTreeSet<_> = cycle.iter().map(String::as_str).collect();
    assert_eq!(members, BTreeSet::from(["a", "b"]));
    // Without the root's imports the names belong to no module, and the same sources have no
    // cycle: the cycle above is found through them alone.
    assert!(find_cycle(&graph_of("mod a;\nmod b;\n", &files)).is_none());
}

/// A cycle of the graph, if it has one.
fn find_cycle(graph: &BTreeMap<String, BTreeSet<String>>) -> Option<Vec<String>> {
    fn visit(
        m: &str,
        graph: &BTreeMap<String, BTreeSet<String>>,
        state: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        state.insert(m.to_string(), 1);
        path.push(m.to_string());
        for n in graph.get(m).into_iter().flatten() {
            match state.get(n.as_str()).copied().unwrap_or(0) {
                1 => {
                    let start = path.iter().position(|p| p == n).unwrap();
                    let mut cycle = path[start..].to_vec();
                    cycle.push(n.clone());
                    return Some(cycle);
                }
                0 => {
                    if let Some(c) = visit(n, graph, state, path) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        path.pop();
        state.insert(m.to_string(), 2);
        None
    }
    let mut state = BTreeMap::new();
    for m in graph.keys() {
        if state.get(m.as_str()).copied().unwrap_or(0) == 0
            && let Some(c) = visit(m, graph, &mut state, &mut Vec::new())
        {
            return Some(c);
        }
    }
    None
}

#[test]
fn no_crate_has_an_import_cycle_between_its_modules() {
    let dir = root().join("crates");
    let mut cycles = Vec::new();
    let (mut checked, mut edges) = (0, 0);
    for entry in std::fs::read_dir(&dir).unwrap() {
        let src = entry.unwrap().path().join("src");
        if !src.is_dir() {
            continue;
        }
        checked += 1;
        let graph = module_graph(&src);
        edges += graph.values().map(BTreeSet::len).sum::<usize>();
        if let Some(c) = find_cycle(&graph) {
            cycles.push(format!("{}: {}", src.display(), c.join(" -> ")));
        }
    }
    assert!(checked >= 10, "only {checked} crates found");
    assert!(edges >= 40, "only {edges} uses between modules found");
    assert!(cycles.is_empty(), "import cycles:\n{}", cycles.join("\n"));
}

#[test]
fn the_cycle_finder_finds_a_cycle_and_only_a_cycle() {
    let g = |edges: &[(&str, &str)]| {
        let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (a, b) in edges {
            g.entry(a.to_string()).or_default().insert(b.to_string());
            g.entry(b.to_string()).or_default();
        }
        g
    };
    assert_eq!(find_cycle(&g(&[("a", "b"), ("b", "c"), ("a", "c")])), None);
    assert_eq!(
        find_cycle(&g(&[("a", "b"), ("b", "c"), ("c", "a")])),
        Some(vec!["a".into(), "b".into(), "c".into(), "a".into()])
    );
}
