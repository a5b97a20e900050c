//! Every crate's README, which is its page on crates.io, shows the example of its crate
//! documentation, which runs as a doctest: so the README shows code that compiles and passes.

use std::path::Path;

/// The lines of the first fenced code block whose info string is one of `infos`.
fn first_block<'a>(lines: impl Iterator<Item = &'a str>, infos: &[&str]) -> Vec<&'a str> {
    let mut lines = lines.skip_while(|l| {
        !l.trim_start()
            .strip_prefix("```")
            .is_some_and(|info| infos.contains(&info.trim()))
    });
    lines.next();
    lines.take_while(|l| l.trim_start() != "```").collect()
}

/// The example of the crate docs of `lib_rs` as rustdoc renders it (hidden `# ` lines left out).
fn docs_example(lib_rs: &str) -> Vec<String> {
    let docs = lib_rs
        .lines()
        .take_while(|l| l.starts_with("//!") || l.trim().is_empty())
        .filter_map(|l| l.strip_prefix("//!"))
        .map(|l| l.strip_prefix(' ').unwrap_or(l));
    first_block(docs, &["", "rust"])
        .into_iter()
        .filter(|l| *l != "#" && !l.starts_with("# "))
        .map(str::to_owned)
        .collect()
}

#[test]
fn every_library_readme_shows_its_crate_docs_example() {
    let crates = Path::new(env!("CARGO_MANIFEST_DIR")).join("../crates");
    let mut checked = Vec::new();
    for entry in std::fs::read_dir(&crates).unwrap() {
        let dir = entry.unwrap().path();
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        let name = dir.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            manifest.contains("readme = \"README.md\"") && dir.join("README.md").is_file(),
            "crates/{name} has no README.md named in its Cargo.toml"
        );
        if manifest.contains("publish = false") {
            continue; // not on crates.io (the Python module): its README documents the Python use
        }
        let Ok(lib) = std::fs::read_to_string(dir.join("src/lib.rs")) else {
            continue; // a binary crate: its README documents the commands
        };
        let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
        let readme: Vec<String> = first_block(readme.lines(), &["rust"])
            .into_iter()
            .map(str::to_owned)
            .collect();
        let docs = docs_example(&lib);
        assert!(
            !docs.is_empty(),
            "crates/{name}/src/lib.rs has no example in its crate docs"
        );
        assert_eq!(
            readme, docs,
            "crates/{name}/README.md's example differs from the example of its crate docs"
        );
        checked.push(name);
    }
    assert!(checked.len() >= 8, "only {checked:?} checked");
}

#[test]
fn first_block_takes_the_first_block_of_a_matching_kind() {
    let text = "a\n```toml\nx = 1\n```\n```rust\nlet a = 1;\nlet b = 2;\n```\n```rust\nno\n```";
    assert_eq!(
        first_block(text.lines(), &["rust"]),
        ["let a = 1;", "let b = 2;"]
    );
    let lib = "//! Doc.\n//!\n//! ```\n//! # use x;\n//! let y = 3;\n//! ```\n\nfn f() {}\n";
    assert_eq!(docs_example(lib), ["let y = 3;"]);
}
