//! The layering of ARCHITECTURE.md, checked on the sources: which workspace crate may use which
//! ("Arrows point down"), and no import cycle between the modules of a crate.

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
    ("io", &["cellsim-mesh", "cellsim-forces", "cellsim-sim"]),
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
/// name through `crate::` (comments left out).
fn module_graph(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
    let mut files: Vec<(String, PathBuf)> = Vec::new();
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
                        files.push((name.clone(), p));
                    }
                }
            }
        } else if path.extension().is_some_and(|e| e == "rs") && name != "lib" && name != "main" {
            files.push((name, path));
        }
    }
    let modules: BTreeSet<String> = files.iter().map(|(m, _)| m.clone()).collect();
    let mut graph: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for (module, path) in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let edges = graph.entry(module.clone()).or_default();
        for line in text.lines() {
            let code = line.split("//").next().unwrap_or("");
            let mut rest = code;
            while let Some(at) = rest.find("crate::") {
                rest = &rest[at + "crate::".len()..];
                let used: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if used != *module && modules.contains(&used) {
                    edges.insert(used);
                }
            }
        }
    }
    graph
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
