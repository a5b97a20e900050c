//! Input and output: the only part of the crate that touches files.
//!
//! * `csv` (feature `csv`): readers of the three CSV layouts (`run,t,x,h`,
//!   `run,t,theta,r`, `run,t,x,y`), from any [`std::io::Read`] or a path;
//! * [`output`]: curve CSVs, and `exponents.json` (feature `json`), for an [`crate::Analysis`];
//! * `plot` (feature `plots`): SVG and PNG plots with the fitted lines.

#[cfg(feature = "csv")]
pub mod csv;
pub mod output;
#[cfg(feature = "plots")]
pub mod plot;

#[cfg(feature = "csv")]
pub use csv::{
    CsvInput, CsvOptions, Layout, Table, check_max_empty, detect_layout, from_table,
    parse_delimiter, parse_max_empty, parse_window, read_csv, read_csv_path,
};
#[cfg(all(feature = "json", feature = "plots"))]
pub use output::write_all;
#[cfg(feature = "json")]
pub use output::write_exponents_json;
pub use output::{CurveTable, OUTPUT_FILES, curve_tables, remove_stale, write_curves};
#[cfg(feature = "plots")]
pub use plot::write_plots;

#[cfg(feature = "csv")]
use crate::error::{Result, RoughnessError};
#[cfg(feature = "csv")]
use crate::front::{ExtractOptions, FrontEnsemble, Geometry, PointEnsemble, extract_fronts};

/// The fronts to analyse from what a reader returned, as `cellsim analyze` and the Python module
/// take them: fronts as they are (a `geometry` given must be theirs), point sets with the front
/// extracted in the `geometry` given (required for them) with `extract`; the point sets are
/// returned too, for the colony's box counting. Callers prefix the input's name to messages.
#[cfg(feature = "csv")]
pub fn fronts_to_analyze(
    input: CsvInput,
    geometry: Option<Geometry>,
    extract: &ExtractOptions,
) -> Result<(FrontEnsemble, Option<PointEnsemble>)> {
    match input {
        CsvInput::Fronts(f) => match geometry {
            Some(g) if g != f.geometry() => Err(RoughnessError::InvalidArgument {
                what: "geometry".into(),
                message: format!(
                    "geometry {g} does not match the input's layout ({} fronts); use geometry {} or a point set 'run,t,x,y'",
                    f.geometry(),
                    f.geometry()
                ),
            }),
            _ => Ok((f, None)),
        },
        CsvInput::Points(p) => {
            let Some(g) = geometry else {
                return Err(RoughnessError::InvalidArgument {
                    what: "geometry".into(),
                    message: "point-set input ('run,t,x,y') needs geometry linear (with dx) or geometry radial to extract the front".into(),
                });
            };
            let f = extract_fronts(&p, g, extract)?;
            Ok((f, Some(p)))
        }
    }
}
