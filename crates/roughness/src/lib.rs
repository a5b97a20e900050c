//! Kinetic-roughening analysis of growing fronts.
//!
//! Given replicated fronts — linear height profiles h(x,t), radial fronts
//! r(theta,t), or point sets (cell centres, mesh nodes) from which an
//! overhang-corrected front is extracted — this crate computes, per time and
//! averaged over runs with standard errors:
//!
//! * the mean height ⟨h⟩(t) (or mean radius ⟨R⟩(t)) and the front velocity;
//! * the global width W(L,t) and the growth exponent beta (W ~ t^beta);
//! * the local width w(l,t) and alpha_loc (w ~ l^alpha_loc);
//! * the height-height correlation C(l,t) and zeta (C ~ l^(2 zeta)), with a
//!   two-regime fit and a fitted crossover length;
//! * the step height C(1,t) and lambda (C(1,t) ~ t^(2 lambda));
//! * the structure factor S(k,t) and the global alpha
//!   (S ~ k^-(2 alpha + 1) at small k);
//! * box-counting fractal dimensions of the front and of the colony;
//! * the one-point distribution of h - ⟨h⟩ (skewness, excess kurtosis beside
//!   the Tracy–Widom and Gaussian values) and its spatial covariance rescaled
//!   by the correlation length ([`distribution`]);
//!
//! then fits a straight line to each ensemble-averaged curve (least squares,
//! log–log or lin–lin), takes the error of every exponent from the spread
//! between runs (delete-one jackknife: the whole estimate repeated without
//! each run), tests the line's goodness of fit with Hotelling's T^2 using the
//! covariance of the curve's points across runs ([`fit::line_test`]), gives
//! each run's own value, and compares the exponents with KPZ, qKPZ, EW and
//! MBE. The points of one curve come from the same fronts and are correlated,
//! so none of this treats them as independent; the calibration test of the
//! crate shows the errors cover the known values of model ensembles at the
//! nominal rates.
//!
//! A study of replicates gets its results in the form of the paper's Table III ([`table`]),
//! beside the paper's values and the classes, with a table of each replicate's own exponents;
//! [`radial_selection`] leaves out the replicates of a radial colony too small for a front.
//!
//! Files are the [`io`] module's: the CSV readers (feature `csv`), `exponents.json`
//! (feature `json`) and the plots (feature `plots`), all on by default; with
//! `default-features = false` the crate is the statistics alone.
//!
//! # Conventions
//!
//! * **Width**: squares are averaged first, W = sqrt(< mean_x (h - mean_x h)^2 >_runs);
//!   its error is the delta-method error of the ensemble mean of W^2.
//! * **Local width**: w(l) = sqrt(< mean over all window positions of the
//!   variance inside a window of n = l/dx points >_runs), the window mean
//!   subtracted ([`Detrend::WindowMean`], default) or a local straight line
//!   ([`Detrend::LocalLinear`]); periodic fronts use every one of the L
//!   window positions with wrap-around.
//! * **Correlation**: C(l) = < (h(x+l) - h(x))^2 >_x (not halved); circular
//!   shift for periodic fronts, 1/(L - n) normalisation for open ones.
//! * **Structure factor**: h_k = L^{-1/2} sum_x (h_x - ⟨h⟩) e^{-ikx} with L
//!   the number of grid points, S(k) = <|h_k|^2>, k = 2 pi m / (L dx),
//!   m = 1..L/2; so sum_m S over all m (both signs) equals L W^2.
//! * **Radial fronts**: r is measured from the colony's centre of mass,
//!   computed per run and time (co-moving frame); the lateral coordinate
//!   is the arc length, spacing ⟨R⟩(t) dtheta with ⟨R⟩(t) the ensemble-mean
//!   radius at that time.
//! * **Fits** are unweighted least squares in log10–log10 variables (lin–lin
//!   for the velocity). Windows are automatic (rules in docs/roughness.md) or
//!   explicit; the window used is always reported. A single run has no spread
//!   between runs: its errors are the fit's residual scatter and it has no
//!   p-value ([`Analysis::error_method`] and the notes say so).
//! * **Zero width**: values below [`analysis::ZERO_WIDTH_RELATIVE`] times
//!   the data scale are zero; an exponent whose whole window is zero is
//!   [`Estimate::Undefined`] with the reason, never NaN.
//!
//! # Example
//!
//! ```
//! use cellsim_roughness::{analyze, AnalysisOptions, FrontEnsemble, Geometry, Snapshot};
//! use std::f64::consts::TAU;
//!
//! // Two runs of a sinusoidal front (4 periods) growing in amplitude, 64 points, dx = 1.
//! let snaps: Vec<Snapshot> = (1..=20)
//!     .map(|t| {
//!         let t = t as f64;
//!         let front = |phase: f64| -> Vec<f64> {
//!             (0..64)
//!                 .map(|x| 2.0 * t + t.sqrt() * (x as f64 * TAU * 4.0 / 64.0 + phase).sin())
//!                 .collect()
//!         };
//!         Snapshot { t, origin: 0.0, step: 1.0, fronts: vec![front(0.0), front(1.0)] }
//!     })
//!     .collect();
//! let ens = FrontEnsemble::new(Geometry::Linear, true, vec!["a".into(), "b".into()], snaps)?;
//! let result = analyze(&ens, None, &AnalysisOptions::default())?;
//! let v = result.exponents.velocity.value().expect("velocity is defined");
//! assert!((v.0 - 2.0).abs() < 1e-9);
//! println!("{}", result.summary_table());
//! # Ok::<(), cellsim_roughness::RoughnessError>(())
//! ```

pub mod analysis;
pub mod classify;
pub mod composition;
pub mod distribution;
pub mod error;
pub mod estimate;
pub mod fit;
pub mod front;
pub mod io;
mod resample;
pub mod selection;
pub mod stats;
pub mod table;

pub use analysis::{
    Analysis, AnalysisOptions, BoxCounts, CurveTimes, FitWindows, Fluctuations, TimeCurves,
    TimeSeries, analyze,
};
pub use classify::{CLASSES, ClassExponents, Classification, ClassifyOptions, classify};
pub use composition::{
    COMPOSITION_HEADER, CompositionRow, FrontComposition, Spread, TypedPoints, composition_csv,
    composition_markdown, front_composition,
};
pub use distribution::{Covariance, DistributionSummary, Moments, REFERENCE_DISTRIBUTIONS};
pub use error::{Location, Result, RoughnessError};
pub use estimate::{
    Curve, ErrorMethod, Estimate, Exponent, Exponents, Measurement, PerRun, TwoRegime, Window,
};
pub use fit::{
    BrokenLineFit, FitError, Goodness, LineFit, chi2_survival, fit_broken_line, fit_line, line_test,
};
pub use front::{
    ExtractOptions, ExtractionReport, FrontEnsemble, Geometry, MAX_MAGNITUDE, MIN_FRONT_POINTS,
    PointEnsemble, PointSnapshot, Snapshot, extract_fronts,
};
pub use resample::student_factor;
pub use selection::{MIN_RADIAL_CELLS, radial_selection};
pub use stats::{Detrend, Spectral};
#[cfg(feature = "json")]
pub use table::table_json;
pub use table::{
    PaperValues, REPLICATES_FILE, ReplicateRecord, Study, replicates_csv, table_markdown,
};

mod report;
