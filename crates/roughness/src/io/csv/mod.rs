//! CSV readers of the three layouts: the header, the delimiter, the fields and their numbers
//! here; the grouping of the rows into fronts on a grid or point sets, which tables held in
//! memory share, in `grid`.

use crate::error::{Location, Result, RoughnessError};
use crate::front::{FrontEnsemble, PointEnsemble};
use std::collections::HashMap;
use std::io::Read;
use std::path::Path;

mod grid;

use grid::assemble;
pub use grid::{Table, from_table};

/// The three CSV layouts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Layout {
    /// `run,t,x,h`: linear height profiles.
    Profiles,
    /// `run,t,theta,r`: radial fronts (theta in radians about the centre of mass).
    Radial,
    /// `run,t,x,y`: point sets.
    Points,
}

impl Layout {
    /// The columns this layout needs.
    pub fn columns(self) -> [&'static str; 4] {
        match self {
            Layout::Profiles => ["run", "t", "x", "h"],
            Layout::Radial => ["run", "t", "theta", "r"],
            Layout::Points => ["run", "t", "x", "y"],
        }
    }
}

impl std::fmt::Display for Layout {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.columns().join(","))
    }
}

/// What a CSV file held.
#[derive(Debug, Clone, PartialEq)]
pub enum CsvInput {
    /// Linear profiles or radial fronts.
    Fronts(FrontEnsemble),
    /// Point sets.
    Points(PointEnsemble),
}

/// Options of the readers.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CsvOptions {
    /// Force a layout instead of detecting it from the header.
    pub layout: Option<Layout>,
    /// Treat linear profiles as open (non-periodic) instead of periodic.
    pub open: bool,
    /// Field delimiter (an ASCII byte such as `b','`, `b'\t'`, `b';'`); `None`: detected from
    /// the header line (the first of comma, tab, semicolon it contains; comma if none).
    pub delimiter: Option<u8>,
    /// Numbers are written with a decimal comma (`1,5`), as spreadsheets do in many locales;
    /// needs a delimiter other than the comma.
    pub decimal_comma: bool,
}

/// The delimiter a CLI user names: `comma`, `tab`, `semicolon`, `space` or one ASCII
/// character (`\t` for a tab).
pub fn parse_delimiter(name: &str) -> std::result::Result<u8, String> {
    match name {
        "comma" | "," => Ok(b','),
        "tab" | "\\t" | "\t" => Ok(b'\t'),
        "semicolon" | ";" => Ok(b';'),
        "space" | " " => Ok(b' '),
        s if s.len() == 1 && s.is_ascii() && s != "\"" && s != "#" => Ok(s.as_bytes()[0]),
        s => Err(format!(
            "'{s}' is not a delimiter; expected comma, tab, semicolon, space or one ASCII character other than '\"' and '#'"
        )),
    }
}

/// Checks the largest fraction of empty columns or bins allowed in one extracted front, named
/// `what` in the message (`--max-empty`, `max_empty`): a number in [0, 1].
pub fn check_max_empty(what: &str, value: f64) -> std::result::Result<f64, String> {
    parse_max_empty(&value.to_string()).map_err(|e| format!("{what} {e}"))
}

/// `--max-empty` as a CLI user writes it: a number in [0, 1] ([`check_max_empty`]).
pub fn parse_max_empty(s: &str) -> std::result::Result<f64, String> {
    let value: f64 = s
        .trim()
        .parse()
        .map_err(|_| format!("'{s}' is not a number; expected a fraction in [0, 1]"))?;
    if (0.0..=1.0).contains(&value) {
        Ok(value)
    } else {
        Err(format!(
            "{value} is not a fraction; expected a number in [0, 1]"
        ))
    }
}

/// A fit window a CLI user writes as `A:B` (for example `50:2000`): finite `A < B`.
pub fn parse_window(s: &str) -> std::result::Result<(f64, f64), String> {
    let (a, b) = s
        .split_once(':')
        .ok_or_else(|| format!("'{s}' is not a window; expected A:B, e.g. 50:2000"))?;
    let a: f64 = a
        .trim()
        .parse()
        .map_err(|_| format!("'{a}' in '{s}' is not a number; expected A:B, e.g. 50:2000"))?;
    let b: f64 = b
        .trim()
        .parse()
        .map_err(|_| format!("'{b}' in '{s}' is not a number; expected A:B, e.g. 50:2000"))?;
    if !(a.is_finite() && b.is_finite() && a < b) {
        return Err(format!("window '{s}' needs finite A < B"));
    }
    Ok((a, b))
}

/// Detects the layout from header names (lower-case, trimmed): `theta` and
/// `r` give [`Layout::Radial`], else `x` and `h` give [`Layout::Profiles`],
/// else `x` and `y` give [`Layout::Points`].
pub fn detect_layout(names: &[String]) -> Option<Layout> {
    let has = |n: &str| names.iter().any(|c| c == n);
    if has("theta") && has("r") {
        Some(Layout::Radial)
    } else if has("x") && has("h") {
        Some(Layout::Profiles)
    } else if has("x") && has("y") {
        Some(Layout::Points)
    } else {
        None
    }
}

/// Reads a CSV file from a path (see [`read_csv`]).
pub fn read_csv_path(path: impl AsRef<Path>, opts: &CsvOptions) -> Result<CsvInput> {
    let p = path.as_ref();
    let name = p.display().to_string();
    let f = std::fs::File::open(p).map_err(|e| RoughnessError::Io {
        path: name.clone(),
        source: e,
    })?;
    read_csv(std::io::BufReader::new(f), &name, opts)
}

/// One data row: its run (an index into the run labels), time, the layout's two values and
/// the line (or row) it came from.
struct Row {
    run: usize,
    t: f64,
    a: f64,
    b: f64,
    line: usize,
}

/// The location of a message: the input, its line and the column at fault.
fn loc(source: &str, line: usize, col: Option<(usize, &str)>) -> Location {
    Location {
        source: source.to_string(),
        line,
        column: col.map(|(c, n)| (c, n.to_string())),
    }
}

/// A field as a message quotes it: its first 40 characters.
fn short(s: &str) -> String {
    if s.chars().count() > 40 {
        format!("{}…", s.chars().take(40).collect::<String>())
    } else {
        s.to_string()
    }
}

/// A field the reader left quoted because of spaces before its opening quote.
fn unquote(s: &str) -> &str {
    let s = s.trim();
    if s.len() >= 2 && s.starts_with('"') && s.ends_with('"') {
        s[1..s.len() - 1].trim()
    } else {
        s
    }
}

fn parse_num(
    field: &str,
    decimal_comma: bool,
    source: &str,
    line: usize,
    col: usize,
    name: &str,
) -> Result<f64> {
    let f = field.trim();
    if f.is_empty() {
        return Err(RoughnessError::EmptyField {
            location: loc(source, line, Some((col, name))),
        });
    }
    let owned;
    let text = if decimal_comma && f.contains(',') {
        owned = f.replace(',', ".");
        owned.as_str()
    } else {
        f
    };
    match text.parse::<f64>() {
        Ok(v) if v.abs() > crate::MAX_MAGNITUDE && v.is_finite() => Err(RoughnessError::TooLarge {
            location: loc(source, line, Some((col, name))),
            value: short(f),
        }),
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(RoughnessError::NotFinite {
            location: loc(source, line, Some((col, name))),
            value: short(f),
        }),
        Err(_) => Err(RoughnessError::NotANumber {
            location: loc(source, line, Some((col, name))),
            value: short(f),
        }),
    }
}

/// Reads a CSV with a header line: any column order, extra columns ignored,
/// blank lines and lines starting with `#` skipped, fields optionally in
/// double quotes (with `""` for a quote inside), spaces around fields ignored, CRLF or LF line
/// ends, an optional UTF-8 byte-order mark; the delimiter given in `opts` or detected from the
/// header. `source` names the input in error messages.
///
/// Linear profiles and radial fronts must form, at every time, the same
/// uniform grid for every run (radial: theta in radians covering the full
/// circle); every run must have data at every time. Errors name the
/// source, line and column and say what would be valid.
pub fn read_csv(mut reader: impl Read, source: &str, opts: &CsvOptions) -> Result<CsvInput> {
    let mut bytes = Vec::new();
    reader
        .read_to_end(&mut bytes)
        .map_err(|e| RoughnessError::Io {
            path: source.to_string(),
            source: e,
        })?;
    let text = match std::str::from_utf8(&bytes) {
        Ok(t) => t,
        Err(e) => {
            let line = bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&b| b == b'\n')
                .count()
                + 1;
            return Err(RoughnessError::Grid {
                location: loc(source, line, None),
                message: "the file is not valid UTF-8 text; expected a plain-text CSV file".into(),
            });
        }
    };
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let skip = |l: &str| {
        let t = l.trim();
        t.is_empty() || t.starts_with('#')
    };
    let Some((hline, header)) = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .find(|(_, l)| !skip(l))
    else {
        return Err(RoughnessError::EmptyInput {
            source_name: source.to_string(),
        });
    };
    let delimiter = opts.delimiter.unwrap_or_else(|| {
        [b',', b'\t', b';']
            .into_iter()
            .find(|d| header.as_bytes().contains(d))
            .unwrap_or(b',')
    });
    if opts.decimal_comma && delimiter == b',' {
        return Err(RoughnessError::Grid {
            location: loc(source, hline, None),
            message: "numbers with a decimal comma need another field delimiter (tab or semicolon); the header is separated by commas".into(),
        });
    }
    // The records are the lines that are neither blank nor comments, numbered as in the file:
    // the csv reader sees only those lines, so record k is kept line k (a quoted field that
    // runs over a line end is refused, which keeps the two in step).
    let mut numbers = Vec::new();
    let mut kept = String::with_capacity(text.len());
    for (i, l) in text.lines().enumerate() {
        if !skip(l) {
            numbers.push(i + 1);
            kept.push_str(l);
            kept.push('\n');
        }
    }
    let mut reader = ::csv::ReaderBuilder::new()
        .delimiter(delimiter)
        .has_headers(false)
        .flexible(true)
        .trim(::csv::Trim::All)
        .from_reader(kept.as_bytes());
    let mut records = reader.records();
    let mut k = 0usize;
    let mut next_record = || -> Option<Result<(usize, ::csv::StringRecord)>> {
        let r = records.next()?;
        let line = numbers.get(k).copied().unwrap_or(0);
        k += 1;
        Some(match r {
            Ok(rec) if rec.iter().any(|f| f.contains('\n')) => Err(RoughnessError::Malformed {
                location: loc(source, line, None),
                message: "a quoted field is not closed on its line (an unterminated quote, or a quoted line break); every record must be on one line".into(),
            }),
            Ok(rec) => Ok((line, rec)),
            Err(e) => Err(RoughnessError::Malformed {
                location: loc(source, line, None),
                message: format!("not valid CSV: {e}"),
            }),
        })
    };
    let Some(first) = next_record() else {
        return Err(RoughnessError::EmptyInput {
            source_name: source.to_string(),
        });
    };
    let (hline, hrec) = first?;
    let names: Vec<String> = hrec
        .iter()
        .map(|s| unquote(s).to_ascii_lowercase())
        .collect();
    // One field only, and another delimiter in the header: the delimiter (given or detected)
    // is not the file's.
    let delimiter_name = |d: u8| match d {
        b',' => "comma".to_string(),
        b'\t' => "tab".to_string(),
        b';' => "semicolon".to_string(),
        b' ' => "space".to_string(),
        other => format!("'{}'", other as char),
    };
    if names.len() == 1
        && let Some(other) = [b',', b'\t', b';', b' ']
            .into_iter()
            .find(|&o| o != delimiter && header.trim().as_bytes().contains(&o))
    {
        let how = if opts.delimiter.is_some() {
            "the delimiter given"
        } else {
            "the delimiter detected"
        };
        return Err(RoughnessError::Malformed {
            location: loc(source, hline, None),
            message: format!(
                "the header has no {} ({how}) but a {}: the file looks {}-separated; give that \
                 delimiter (--delimiter {}){}",
                delimiter_name(delimiter),
                delimiter_name(other),
                delimiter_name(other),
                delimiter_name(other),
                if opts.delimiter.is_some() && other != b' ' {
                    ", or leave the option out to detect it"
                } else {
                    ""
                }
            ),
        });
    }
    for (i, n) in names.iter().enumerate() {
        if !n.is_empty() && names[..i].contains(n) {
            return Err(RoughnessError::DuplicateColumn {
                location: loc(source, hline, Some((i + 1, n))),
                name: n.clone(),
            });
        }
    }
    let layout = match opts.layout.or_else(|| detect_layout(&names)) {
        Some(l) => l,
        None => {
            let mut missing: Vec<&str> = ["run", "t"]
                .into_iter()
                .filter(|c| !names.iter().any(|n| n == c))
                .collect();
            missing.push("one of the pairs (x,h), (theta,r), (x,y)");
            return Err(RoughnessError::MissingColumns {
                location: loc(source, hline, None),
                missing: missing.join(", "),
                found: names.join(","),
            });
        }
    };
    let cols = layout.columns();
    let mut idx = [0usize; 4];
    let mut missing = Vec::new();
    for (k, c) in cols.iter().enumerate() {
        match names.iter().position(|n| n == c) {
            Some(i) => idx[k] = i,
            None => missing.push(*c),
        }
    }
    if !missing.is_empty() {
        return Err(RoughnessError::MissingColumns {
            location: loc(source, hline, None),
            missing: format!("{} (layout {layout})", missing.join(", ")),
            found: names.join(","),
        });
    }
    let mut runs: Vec<String> = Vec::new();
    let mut run_ix: HashMap<String, usize> = HashMap::new();
    let mut rows = Vec::new();
    while let Some(rec) = next_record() {
        let (ln, rec) = rec?;
        let fields: Vec<&str> = rec.iter().map(unquote).collect();
        if fields.len() != names.len() {
            return Err(RoughnessError::FieldCount {
                location: loc(source, ln, None),
                found: fields.len(),
                expected: names.len(),
            });
        }
        let run = fields[idx[0]];
        if run.is_empty() {
            return Err(RoughnessError::Grid {
                location: loc(source, ln, Some((idx[0] + 1, "run"))),
                message:
                    "the run id is empty; expected a replicate label such as 0, 1, 2 or a name"
                        .into(),
            });
        }
        let r = match run_ix.get(run) {
            Some(&r) => r,
            None => {
                runs.push(run.to_string());
                run_ix.insert(run.to_string(), runs.len() - 1);
                runs.len() - 1
            }
        };
        let t = parse_num(
            fields[idx[1]],
            opts.decimal_comma,
            source,
            ln,
            idx[1] + 1,
            cols[1],
        )? + 0.0;
        let a = parse_num(
            fields[idx[2]],
            opts.decimal_comma,
            source,
            ln,
            idx[2] + 1,
            cols[2],
        )?;
        let b = parse_num(
            fields[idx[3]],
            opts.decimal_comma,
            source,
            ln,
            idx[3] + 1,
            cols[3],
        )?;
        rows.push(Row {
            run: r,
            t,
            a,
            b,
            line: ln,
        });
    }
    assemble(layout, runs, rows, source, idx, !opts.open)
}
