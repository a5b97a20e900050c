//! Error type of the crate.

use thiserror::Error;

/// Location of a problem in a text input: source name, 1-based line and,
/// where one column is at fault, its 1-based number and header name.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Location {
    /// Name of the input (file path, or a label such as `<stdin>`).
    pub source: String,
    /// 1-based line number.
    pub line: usize,
    /// 1-based column number and its header name, when one column is at fault.
    pub column: Option<(usize, String)>,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.column {
            Some((c, name)) => write!(f, "{}:{}:{} (column '{}')", self.source, self.line, c, name),
            None => write!(f, "{}:{}", self.source, self.line),
        }
    }
}

/// Everything that can go wrong when reading or analysing fronts.
///
/// Every variant that concerns a text input carries a [`Location`]; its
/// message says what was found and what would have been valid.
#[derive(Debug, Error)]
pub enum RoughnessError {
    /// The input holds no header line at all.
    #[error(
        "{source_name}: the file is empty; expected a header line such as 'run,t,x,h', 'run,t,theta,r' or 'run,t,x,y' followed by data rows"
    )]
    EmptyInput {
        /// Name of the input.
        source_name: String,
    },
    /// The input has a header but no data row.
    #[error(
        "{source_name}: the header is present but there are no data rows; expected at least one row per (run, t)"
    )]
    NoData {
        /// Name of the input.
        source_name: String,
    },
    /// Required columns are missing from the header.
    #[error(
        "{location}: missing column(s) {missing}; the header has [{found}]; valid layouts are 'run,t,x,h' (linear profiles), 'run,t,theta,r' (radial fronts) and 'run,t,x,y' (point sets), in any order, extra columns ignored"
    )]
    MissingColumns {
        /// Where (the header line).
        location: Location,
        /// Comma-separated list of missing columns.
        missing: String,
        /// Comma-separated list of the header's columns.
        found: String,
    },
    /// A header names the same column twice.
    #[error(
        "{location}: column '{name}' appears more than once in the header; each column name must be unique"
    )]
    DuplicateColumn {
        /// Where (the header line).
        location: Location,
        /// The duplicated name.
        name: String,
    },
    /// A data row has the wrong number of fields.
    #[error(
        "{location}: the row has {found} field(s) but the header has {expected}; every row needs one comma-separated value per header column"
    )]
    FieldCount {
        /// Where.
        location: Location,
        /// Fields found.
        found: usize,
        /// Fields expected.
        expected: usize,
    },
    /// A field is not a number.
    #[error(
        "{location}: '{value}' is not a number; expected a decimal number such as 12, -0.5 or 3.2e-4"
    )]
    NotANumber {
        /// Where.
        location: Location,
        /// The offending text (truncated to 40 characters).
        value: String,
    },
    /// A field that needs a number is empty.
    #[error("{location}: the field is empty; expected a number")]
    EmptyField {
        /// Where.
        location: Location,
    },
    /// A line is not valid CSV (an unterminated quote, …).
    #[error("{location}: {message}")]
    Malformed {
        /// Where.
        location: Location,
        /// The parser's message.
        message: String,
    },
    /// A field is NaN or infinite.
    #[error(
        "{location}: '{value}' is not finite; NaN and infinite values are not valid, expected a finite number"
    )]
    NotFinite {
        /// Where.
        location: Location,
        /// The offending text.
        value: String,
    },
    /// A field's magnitude is beyond [`crate::MAX_MAGNITUDE`].
    #[error(
        "{location}: '{value}' is beyond ±1e100; squares of such values overflow, so widths and correlations would be infinite: rescale the data (exponents do not depend on the unit)"
    )]
    TooLarge {
        /// Where.
        location: Location,
        /// The offending text.
        value: String,
    },
    /// The data do not form a valid grid (ragged, non-uniform, duplicated, …).
    #[error("{location}: {message}")]
    Grid {
        /// Where (the first offending row).
        location: Location,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// Front extraction from a point set left too many columns or bins empty.
    #[error(
        "run '{run}', t = {t}: {empty} of {total} {what} are empty (more than the allowed fraction {max_fraction}); use a larger column width / fewer bins, or raise the allowed fraction"
    )]
    TooManyEmptyBins {
        /// Run label.
        run: String,
        /// Time.
        t: f64,
        /// Empty bins.
        empty: usize,
        /// Total bins.
        total: usize,
        /// "columns" or "angular bins".
        what: &'static str,
        /// Allowed fraction.
        max_fraction: f64,
    },
    /// Not enough data for the requested quantity.
    #[error("too few points for {what}: got {got}, need at least {need}")]
    TooFewPoints {
        /// What was being computed.
        what: String,
        /// Points available.
        got: usize,
        /// Points needed.
        need: usize,
    },
    /// Fewer than two replicates of a radial colony grew to the cells a front needs
    /// ([`crate::radial_selection`]).
    #[error(
        "fewer than 2 replicates reach {min_cells} cells, the fewest a radial front can be analysed with ({} did not)",
        .left_out.join(", ")
    )]
    TooFewGrownRuns {
        /// The fewest cells a radial front is analysed with.
        min_cells: usize,
        /// The replicates that never reached them, in words.
        left_out: Vec<String>,
    },
    /// An invalid argument (option, window, …).
    #[error("invalid {what}: {message}")]
    InvalidArgument {
        /// Which argument.
        what: String,
        /// What is wrong and what would be valid.
        message: String,
    },
    /// An I/O error on a named file.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A plot could not be drawn.
    #[error("plot '{path}': {message}")]
    Plot {
        /// The output file.
        path: String,
        /// What went wrong.
        message: String,
    },
}

/// Result alias of the crate.
pub type Result<T> = std::result::Result<T, RoughnessError>;

pub(crate) fn invalid(what: &str, message: impl Into<String>) -> RoughnessError {
    RoughnessError::InvalidArgument {
        what: what.to_string(),
        message: message.into(),
    }
}
