//! Import of a CellSim3D input file (`inp.json`) into a [`Config`].
//!
//! The file is JSON with `//` and `/* */` comments; as in CellSim3D, a missing key reads as 0
//! (or false), and the import lists every key it read as 0 that way. Every supported key of the
//! parameter table is mapped (stiffnesses multiplied by `Youngs_mod`, the wall stiffness
//! `100 Youngs_mod`, `div_time_steps + non_div_time_steps` steps, the division-plane basis, the
//! box with its Lees–Edwards shear, the noise, apoptosis, the centre-of-mass corrections,
//! asymmetric division, counting); every feature cellsim does not implement (ECM, colloids, a
//! second cell type, soft cells, restarts, ...) is named
//! in [`Import::unsupported`] when the file turns it on, and keys that only steer CellSim3D's own
//! outputs or capacities are listed in [`Import::notes`]. Nothing is dropped silently.

mod comments;
mod extras;
mod reader;
mod sections;
mod types;
mod unsupported;

use serde_json::Value;

use cellsim_sim::config::Config;

pub use comments::strip_comments;
pub use reader::ImportError;
use reader::{Reader, brief};

/// The result of an import.
#[derive(Clone, Debug, PartialEq)]
pub struct Import {
    /// The configuration.
    pub config: Config,
    /// Features the file turns on that cellsim does not implement, one line each.
    pub unsupported: Vec<String>,
    /// Keys read as 0 because they are missing (CellSim3D's behaviour).
    pub missing: Vec<String>,
    /// Keys that were read but have no counterpart (outputs, capacities), and keys not known.
    pub notes: Vec<String>,
}

/// Imports a CellSim3D `inp.json` text. `file` names it in messages.
pub fn import_cellsim3d(text: &str, file: &str) -> Result<Import, ImportError> {
    // A byte-order mark, as some editors on Windows write one.
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let clean = strip_comments(text).map_err(|(line, column, message)| ImportError::Syntax {
        file: file.to_string(),
        line,
        column,
        message,
    })?;
    let value: Value = serde_json::from_str(&clean).map_err(|e| ImportError::Syntax {
        file: file.to_string(),
        line: e.line(),
        column: e.column(),
        message: e.to_string(),
    })?;
    let Value::Object(root) = &value else {
        return Err(ImportError::Type {
            file: file.to_string(),
            key: "(top level)".into(),
            value: brief(&value),
            expected: "expected an object with sections such as \"core\" and \"boxParams\"".into(),
        });
    };
    for (name, v) in root {
        if !v.is_object() && unsupported::is_known_section(name) {
            return Err(ImportError::Type {
                file: file.to_string(),
                key: name.clone(),
                value: brief(v),
                expected: "expected an object of key–value pairs".into(),
            });
        }
    }
    let mut r = Reader::new(file, root);
    let mut c = Config::default();
    sections::map_sections(&mut r, &mut c)?;
    unsupported::features_and_notes(&mut r);
    c.validate(file).map_err(|e| ImportError::Invalid {
        file: file.to_string(),
        message: match e {
            cellsim_sim::ConfigError::Invalid {
                key,
                value,
                expected,
                ..
            } => format!(
                "`{key}` = {value} {expected}{}",
                sections::origin_hint(&key, &r.missing)
            ),
            other => other.to_string(),
        },
    })?;
    Ok(Import {
        config: c,
        unsupported: r.unsupported,
        missing: r.missing,
        notes: r.notes,
    })
}

/// `text` with control characters (line breaks included) escaped, fit for a one-line comment.
fn comment_safe(text: &str) -> String {
    text.chars()
        .flat_map(|c| {
            let v: Vec<char> = if c.is_control() {
                c.escape_default().collect()
            } else {
                vec![c]
            };
            v
        })
        .collect()
}

/// A TOML text of the import: the configuration, preceded by comments listing the unsupported
/// features, the missing keys and the notes.
pub fn to_commented_toml(import: &Import, file: &str) -> String {
    let mut s = format!(
        "# Imported from the CellSim3D input {} by `cellsim import-cellsim3d`.\n",
        comment_safe(file)
    );
    let mut section = |title: &str, items: &[String]| {
        if !items.is_empty() {
            s.push_str(&format!("#\n# {title}:\n"));
            for i in items {
                s.push_str(&format!("#   - {}\n", comment_safe(i)));
            }
        }
    };
    section(
        "NOT SUPPORTED by cellsim (turned on in the input, not simulated)",
        &import.unsupported,
    );
    section("Missing keys, read as 0 as CellSim3D does", &import.missing);
    section("Notes", &import.notes);
    s.push('\n');
    s.push_str(&import.config.to_toml());
    s
}
