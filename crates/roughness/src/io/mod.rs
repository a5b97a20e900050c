//! Input and output: the only part of the crate that touches files.
//!
//! * [`csv`]: readers of the three CSV layouts (`run,t,x,h`,
//!   `run,t,theta,r`, `run,t,x,y`), from any [`std::io::Read`] or a path;
//! * [`output`]: curve CSVs and `exponents.json` for an [`crate::Analysis`];
//! * [`plot`]: SVG and PNG plots with the fitted lines.

pub mod csv;
pub mod output;
pub mod plot;

pub use csv::{
    CsvInput, CsvOptions, Layout, detect_layout, parse_delimiter, read_csv, read_csv_path,
};
pub use output::{write_all, write_curves, write_exponents_json};
pub use plot::write_plots;
