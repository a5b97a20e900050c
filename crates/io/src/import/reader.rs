//! The parsed file as the mapping reads it: values by section and key, read as CellSim3D reads
//! them (a missing key as 0), and what the import found on the way; the errors that name them.

use serde_json::{Map, Value};

/// An import error naming the file, the key or line, and what would be valid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ImportError {
    /// The text is not (commented) JSON.
    #[error("{file}:{line}:{column}: {message}")]
    Syntax {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// What is wrong.
        message: String,
    },
    /// A key holds a value of the wrong type.
    #[error("{file}: `{key}` = {value}: {expected}")]
    Type {
        /// The file.
        file: String,
        /// Dotted key, e.g. `core.particle_mass`.
        key: String,
        /// The value found.
        value: String,
        /// What would be valid.
        expected: String,
    },
    /// The mapped configuration is invalid.
    #[error("{file}: the imported configuration is invalid: {message}")]
    Invalid {
        /// The file.
        file: String,
        /// The validation message (naming cellsim's key and the CellSim3D key it came from).
        message: String,
    },
}

/// The file's sections, and what the import has found so far.
pub(super) struct Reader<'a> {
    /// The file, as messages name it.
    pub(super) file: &'a str,
    /// The top-level object.
    pub(super) root: &'a Map<String, Value>,
    /// Keys read as 0 because they are missing, as `section.key`.
    pub(super) missing: Vec<String>,
    /// Features the file turns on that cellsim does not implement.
    pub(super) unsupported: Vec<String>,
    /// Mappings to point out, keys without a counterpart, keys not known.
    pub(super) notes: Vec<String>,
}

/// A value as a message shows it: its JSON text, cut after 60 characters (a file may hold a
/// string of megabytes where a number belongs).
pub(super) fn brief(v: &Value) -> String {
    let text = v.to_string();
    let n = text.chars().count();
    if n <= 60 {
        text
    } else {
        format!(
            "{}… ({n} characters)",
            text.chars().take(60).collect::<String>()
        )
    }
}

/// Whether a value turns a feature on (non-zero, non-empty, or an object with such a value).
pub(super) fn truthy(v: &Value) -> bool {
    match v {
        Value::Bool(b) => *b,
        Value::Number(n) => n.as_f64().is_some_and(|x| x != 0.0),
        Value::String(s) => !s.is_empty(),
        Value::Array(a) => !a.is_empty(),
        Value::Object(o) => o.values().any(truthy),
        Value::Null => false,
    }
}

impl<'a> Reader<'a> {
    /// A reader of `root`, the parsed `file`, that has found nothing yet.
    pub(super) fn new(file: &'a str, root: &'a Map<String, Value>) -> Reader<'a> {
        Reader {
            file,
            root,
            missing: Vec::new(),
            unsupported: Vec::new(),
            notes: Vec::new(),
        }
    }

    pub(super) fn get(&self, section: &str, key: &str) -> Option<&Value> {
        self.root.get(section)?.as_object()?.get(key)
    }

    /// A number (booleans read as 0/1, as jsoncpp does); missing reads as 0 and is recorded.
    pub(super) fn num(&mut self, section: &str, key: &str) -> Result<f64, ImportError> {
        match self.get(section, key) {
            None | Some(Value::Null) => {
                self.missing.push(format!("{section}.{key}"));
                Ok(0.0)
            }
            Some(Value::Number(n)) => Ok(n.as_f64().unwrap_or(0.0)),
            Some(Value::Bool(b)) => Ok(f64::from(u8::from(*b))),
            Some(v) => Err(ImportError::Type {
                file: self.file.to_string(),
                key: format!("{section}.{key}"),
                value: brief(v),
                expected: "expected a number".into(),
            }),
        }
    }

    pub(super) fn flag(&mut self, section: &str, key: &str) -> Result<bool, ImportError> {
        Ok(self.num(section, key)? != 0.0)
    }

    /// `value` of `section.key` as a message shows it: "missing" where the file lacks the key.
    pub(super) fn shown(&self, section: &str, key: &str, value: f64) -> String {
        let dotted = format!("{section}.{key}");
        if self.missing.contains(&dotted) {
            "missing (CellSim3D reads a missing key as 0)".into()
        } else {
            value.to_string()
        }
    }

    /// A number that only matters when present (no "missing" record).
    pub(super) fn opt(&self, section: &str, key: &str) -> Option<f64> {
        match self.get(section, key)? {
            Value::Number(n) => n.as_f64(),
            Value::Bool(b) => Some(f64::from(u8::from(*b))),
            _ => None,
        }
    }
}
