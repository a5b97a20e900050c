//! SVG and PNG plots with fitted lines: the plot description ([`Plot`]) and its rendering
//! ([`render`]); the plots of an analysis's curves ([`write_plots`]) and those of a study
//! ([`velocity_plot`], [`fronts_plot`]).
//!
//! Text is drawn with the DejaVu Sans font embedded in the crate
//! (`assets/DejaVuSans.ttf`, Bitstream Vera / DejaVu licence beside it), so
//! the PNGs render on machines without any system font.

use crate::error::{Result, RoughnessError};
use crate::io::output::{put_in_place, temporary_path};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

mod curves;
mod study;

pub use curves::write_plots;
pub use study::{composition_plot, fronts_plot, velocity_plot};

static FONT: &[u8] = include_bytes!("../../../assets/DejaVuSans.ttf");
static FONT_OK: OnceLock<bool> = OnceLock::new();

fn ensure_font() -> bool {
    *FONT_OK.get_or_init(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT).is_ok()
    })
}

/// The categorical colours of the series, in order.
const COLORS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(23, 190, 207),
];

/// Stops of a perceptually ordered map (viridis) for plots with more series than [`COLORS`].
const SEQUENTIAL: [(u8, u8, u8); 5] = [
    (68, 1, 84),
    (59, 82, 139),
    (33, 145, 140),
    (94, 201, 98),
    (253, 231, 37),
];

/// Colour of series `i` of `n`: the categorical colours while they suffice, else evenly spaced
/// colours of the sequential map (so that, say, eleven successive fronts are eleven colours in
/// time order).
fn series_color(i: usize, n: usize) -> RGBColor {
    if n <= COLORS.len() {
        return COLORS[i];
    }
    let t = i as f64 / (n - 1) as f64 * (SEQUENTIAL.len() - 1) as f64;
    let k = (t.floor() as usize).min(SEQUENTIAL.len() - 2);
    let f = t - k as f64;
    let (a, b) = (SEQUENTIAL[k], SEQUENTIAL[k + 1]);
    let mix = |x: u8, y: u8| (x as f64 + f * (y as f64 - x as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// One data series of a plot: points (x, y, standard error).
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Points (x, y, se); se = 0 draws no error bar.
    pub points: Vec<(f64, f64, f64)>,
    /// Join the points with a line.
    pub line: bool,
}

/// A fitted straight line in plot variables (log10 of x and y on log axes).
#[derive(Debug, Clone)]
pub struct FitLine {
    /// Legend label.
    pub label: String,
    /// Start and end of the line in data units of x.
    pub x_range: (f64, f64),
    /// Slope in plot variables.
    pub slope: f64,
    /// Intercept in plot variables.
    pub intercept: f64,
    /// Break point (data units) and second slope for a broken line.
    pub broken: Option<(f64, f64)>,
    /// Colour (RGB) and whether dashed; `None`: solid black.
    pub style: Option<([u8; 3], bool)>,
}

/// A plot description.
#[derive(Debug, Clone)]
pub struct Plot {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// log10 x axis.
    pub log_x: bool,
    /// log10 y axis.
    pub log_y: bool,
    /// Data series.
    pub series: Vec<Series>,
    /// Fitted lines.
    pub fits: Vec<FitLine>,
}

/// A tick label: three decimals at most between 1e-3 and 1e4, else scientific.
fn fmt_tick(v: f64) -> String {
    // a tick at zero computed as a sum of steps may come out as 1e-16
    if v.abs() < 1e-12 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e4).contains(&a) {
        let s = format!("{:.3}", v);
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{:.1e}", v)
    }
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    p: &Plot,
) -> std::result::Result<(), String> {
    let tx = |v: f64| if p.log_x { v.log10() } else { v };
    let ty = |v: f64| if p.log_y { v.log10() } else { v };
    let okx = |v: f64| v.is_finite() && (!p.log_x || v > 0.0);
    let oky = |v: f64| v.is_finite() && (!p.log_y || v > 0.0);
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for s in &p.series {
        for &(x, y, _) in &s.points {
            if okx(x) && oky(y) {
                x0 = x0.min(tx(x));
                x1 = x1.max(tx(x));
                y0 = y0.min(ty(y));
                y1 = y1.max(ty(y));
            }
        }
    }
    if !(x0.is_finite() && y0.is_finite()) {
        return Err("no positive finite data to plot".into());
    }
    let pad = |a: f64, b: f64| {
        let d = if b > a {
            0.05 * (b - a)
        } else {
            0.5_f64.max(0.05 * a.abs())
        };
        (a - d, b + d)
    };
    let (x0, x1) = pad(x0, x1);
    let (y0, y1) = pad(y0, y1);
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(e)?;
    let font = ("sans-serif", 22).into_font();
    let mut chart = ChartBuilder::on(&root)
        .caption(&p.title, font)
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(80)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(e)?;
    let lx = p.log_x;
    let ly = p.log_y;
    let fx = move |v: &f64| fmt_tick(if lx { 10f64.powf(*v) } else { *v });
    let fy = move |v: &f64| fmt_tick(if ly { 10f64.powf(*v) } else { *v });
    let xl = format!("{}{}", p.x_label, if lx { " (log scale)" } else { "" });
    let yl = format!("{}{}", p.y_label, if ly { " (log scale)" } else { "" });
    chart
        .configure_mesh()
        .x_desc(xl)
        .y_desc(yl)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .draw()
        .map_err(e)?;
    for (i, s) in p.series.iter().enumerate() {
        let c = series_color(i, p.series.len());
        let pts: Vec<(f64, f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|&(x, y, _)| okx(x) && oky(y))
            .collect();
        let xy: Vec<(f64, f64)> = pts.iter().map(|&(x, y, _)| (tx(x), ty(y))).collect();
        if s.line {
            chart
                .draw_series(LineSeries::new(xy.clone(), c.stroke_width(1)))
                .map_err(e)?;
        }
        chart
            .draw_series(xy.iter().map(|&q| Circle::new(q, 3, c.filled())))
            .map_err(e)?
            .label(s.label.clone())
            .legend(move |(x, y)| Circle::new((x + 10, y), 4, c.filled()));
        let bars: Vec<PathElement<(f64, f64)>> = pts
            .iter()
            .filter(|q| q.2 > 0.0)
            .map(|&(x, y, se)| {
                let lo = if p.log_y {
                    if y - se > 0.0 { (y - se).log10() } else { y0 }
                } else {
                    y - se
                };
                PathElement::new(vec![(tx(x), lo), (tx(x), ty(y + se))], c.stroke_width(1))
            })
            .collect();
        chart.draw_series(bars).map_err(e)?;
    }
    for f in &p.fits {
        let (a, b) = (f.x_range.0, f.x_range.1);
        if !(okx(a) && okx(b)) {
            continue;
        }
        let pts: Vec<(f64, f64)> = match f.broken {
            None => vec![
                (tx(a), f.intercept + f.slope * tx(a)),
                (tx(b), f.intercept + f.slope * tx(b)),
            ],
            Some((xc, s2)) => {
                let c = tx(xc);
                vec![
                    (tx(a), f.intercept + f.slope * (tx(a) - c)),
                    (c, f.intercept),
                    (tx(b), f.intercept + s2 * (tx(b) - c)),
                ]
            }
        };
        let (colour, dashed) = f
            .style
            .map_or((BLACK, false), |(c, d)| (RGBColor(c[0], c[1], c[2]), d));
        let style = colour.stroke_width(2);
        let drawn = if dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 8, 6, style))
                .map_err(e)?
        } else {
            chart.draw_series(LineSeries::new(pts, style)).map_err(e)?
        };
        drawn.label(f.label.clone()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
        });
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .position(SeriesLabelPosition::UpperLeft)
        .draw()
        .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// Renders `p` to `stem.svg` and `stem.png` (900 x 650 pixels).
pub fn render(p: &Plot, stem: &Path) -> Result<Vec<PathBuf>> {
    ensure_font();
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    fn perr(path: &Path) -> impl Fn(String) -> RoughnessError + '_ {
        move |m| RoughnessError::Plot {
            path: path.display().to_string(),
            message: m,
        }
    }
    // Each under a temporary name, renamed when complete.
    let tmp = temporary_path(&svg);
    let drawn = draw(SVGBackend::new(&tmp, (900, 650)).into_drawing_area(), p).map_err(perr(&svg));
    put_in_place(&tmp, &svg, drawn)?;
    let tmp = temporary_path(&png);
    let drawn =
        draw(BitMapBackend::new(&tmp, (900, 650)).into_drawing_area(), p).map_err(perr(&png));
    put_in_place(&tmp, &png, drawn)?;
    Ok(vec![svg, png])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn series_colours_are_distinct_for_many_series() {
        for n in [1, 6, 7, 11, 30] {
            let c: Vec<RGBColor> = (0..n).map(|i| series_color(i, n)).collect();
            for i in 0..n {
                for j in i + 1..n {
                    assert_ne!(c[i], c[j], "series {i} and {j} of {n} share a colour");
                }
            }
        }
        assert_eq!(series_color(0, 11), RGBColor(68, 1, 84));
        assert_eq!(series_color(10, 11), RGBColor(253, 231, 37));
    }
}
