//! CSV to exponents with `cellsim-roughness` alone: reads a `run,t,x,h` (or `run,t,theta,r`)
//! file, analyses it with the default options and prints the summary table.
//!
//! `cargo run -p cellsim-roughness --example rsos_csv -- rsos.csv` writes KPZ fronts to try it
//! on; then `cargo run -p cellsim-roughness --example analyse_csv -- rsos.csv`.

use cellsim_roughness::io::{CsvInput, CsvOptions, read_csv_path};
use cellsim_roughness::{AnalysisOptions, analyze};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: analyse_csv FILE.csv (a run,t,x,h or run,t,theta,r table)")?;
    let fronts = match read_csv_path(&path, &CsvOptions::default())? {
        CsvInput::Fronts(f) => f,
        CsvInput::Points(_) => {
            return Err(format!("{path}: point sets need a front extraction first").into());
        }
    };
    let analysis = analyze(&fronts, None, &AnalysisOptions::default())?;
    print!("{}", analysis.summary_table());
    Ok(())
}
