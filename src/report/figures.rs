//! Figures through plotters (PNG and SVG), with the DejaVu font embedded in the binary so that
//! text renders on a machine without system fonts.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;
use std::sync::Once;

static FONT: Once = Once::new();

/// Register the embedded font under the family name plotters asks for.
pub fn register_font() {
    FONT.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular())
            .unwrap_or_else(|_| panic!("the embedded DejaVu font is valid"));
    });
}

type DrawResult = Result<(), Box<dyn std::error::Error>>;

/// Draw the same figure into `<stem>.png` and `<stem>.svg`.
pub fn both(
    stem: &Path,
    size: (u32, u32),
    draw: impl Fn(&DrawingArea<SVGBackend, Shift>) -> DrawResult,
    draw_png: impl Fn(&DrawingArea<BitMapBackend, Shift>) -> DrawResult,
) -> DrawResult {
    register_font();
    let png = stem.with_extension("png");
    let svg = stem.with_extension("svg");
    {
        let root = BitMapBackend::new(&png, size).into_drawing_area();
        root.fill(&WHITE)?;
        draw_png(&root)?;
        root.present()?;
    }
    let root = SVGBackend::new(&svg, size).into_drawing_area();
    root.fill(&WHITE)?;
    draw(&root)?;
    root.present()?;
    Ok(())
}

/// A perceptually ordered colour for `t` in [0, 1] (blue → green → yellow → red).
pub fn colour(t: f64) -> RGBColor {
    let t = t.clamp(0.0, 1.0);
    let stops = [
        (0.0, (48, 18, 200)),
        (0.35, (30, 160, 200)),
        (0.6, (90, 200, 80)),
        (0.8, (240, 200, 40)),
        (1.0, (200, 30, 20)),
    ];
    for w in stops.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let f = (t - t0) / (t1 - t0);
            let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
            return RGBColor(mix(c0.0, c1.0), mix(c0.1, c1.1), mix(c0.2, c1.2));
        }
    }
    RGBColor(200, 30, 20)
}

pub use crate::study::case_a::Frame;

/// Panels of particle positions coloured by plastic strain (0 … `eps_max`).
pub fn shapes<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, frames: &[Frame], eps_max: f64) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let cols = 3;
    let rows = frames.len().div_ceil(cols);
    let (main, bar) = root.split_horizontally(root.dim_in_pixel().0 - 90);
    let panels = main.split_evenly((rows, cols));
    // Equal scales on both axes (a round particle must look round): the y range follows from the
    // plotting area's aspect, its size being the panel less margins, label areas and caption.
    const MARGIN: u32 = 6;
    const X_LABELS: u32 = 30;
    const Y_LABELS: u32 = 40;
    const CAPTION: u32 = 26;
    let (x_lo, x_hi, y_lo) = (-2.0f64, 2.0f64, -1.2f64);
    for (panel, frame) in panels.iter().zip(frames) {
        let (pw, ph) = panel.dim_in_pixel();
        let plot_w = pw.saturating_sub(2 * MARGIN + Y_LABELS).max(1) as f64;
        let plot_h = ph.saturating_sub(2 * MARGIN + X_LABELS + CAPTION).max(1) as f64;
        let y_hi = y_lo + (x_hi - x_lo) * plot_h / plot_w;
        let mut chart = ChartBuilder::on(panel)
            .caption(format!("t = {:.0} ns", frame.time_ns), ("sans-serif", 18))
            .margin(MARGIN)
            .x_label_area_size(X_LABELS)
            .y_label_area_size(Y_LABELS)
            .build_cartesian_2d(x_lo..x_hi, y_lo..y_hi)?;
        chart.configure_mesh().x_desc("x / D").y_desc("y / D").label_style(("sans-serif", 12)).draw()?;
        chart.draw_series(
            frame
                .points
                .iter()
                .filter(|p| p.0 > x_lo && p.0 < x_hi && p.1 > y_lo && p.1 < y_hi)
                .map(|&(x, y, eps, _)| Circle::new((x, y), 2, colour(eps / eps_max).filled())),
        )?;
    }
    let mut legend = ChartBuilder::on(&bar)
        .margin_top(30)
        .margin_bottom(30)
        .y_label_area_size(45)
        .caption("ε_p", ("sans-serif", 16))
        .build_cartesian_2d(0.0f64..1.0f64, 0.0f64..eps_max)?;
    legend.configure_mesh().disable_x_mesh().disable_x_axis().label_style(("sans-serif", 12)).draw()?;
    let n = 100;
    legend.draw_series((0..n).map(|k| {
        let a = eps_max * k as f64 / n as f64;
        let b = eps_max * (k + 1) as f64 / n as f64;
        Rectangle::new([(0.0, a), (1.0, b)], colour(a / eps_max).filled())
    }))?;
    Ok(())
}

/// A line figure of named series, drawn into `<stem>.png` and `<stem>.svg`.
pub fn line_figure<S: AsRef<str>>(
    stem: &Path,
    size: (u32, u32),
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[(S, Vec<(f64, f64)>)],
) -> DrawResult {
    both(stem, size, |r| lines(r, title, x_desc, y_desc, series), |r| lines(r, title, x_desc, y_desc, series))
}

/// Line plot of several series against x.
pub fn lines<DB: DrawingBackend, S: AsRef<str>>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    x_desc: &str,
    y_desc: &str,
    series: &[(S, Vec<(f64, f64)>)],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (x0, x1, y0, y1) = bounds(series.iter().flat_map(|s| s.1.iter().copied()));
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)?;
    chart.configure_mesh().x_desc(x_desc).y_desc(y_desc).label_style(("sans-serif", 13)).draw()?;
    for (k, (name, pts)) in series.iter().enumerate() {
        let c = Palette99::pick(k).to_rgba();
        chart
            .draw_series(LineSeries::new(pts.iter().copied(), c.stroke_width(2)))?
            .label(name.as_ref())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 13))
        .draw()?;
    Ok(())
}

fn bounds(points: impl Iterator<Item = (f64, f64)>) -> (f64, f64, f64, f64) {
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, f64::INFINITY, f64::NEG_INFINITY);
    for (x, y) in points.filter(|p| p.0.is_finite() && p.1.is_finite()) {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    if !x0.is_finite() {
        return (0.0, 1.0, 0.0, 1.0);
    }
    let pad = 0.05 * (y1 - y0).max(1e-12);
    (x0, x1.max(x0 + 1e-12), y0 - pad, y1 + pad)
}

/// One window study for the window figure.
pub struct WindowSeries<'a> {
    pub name: &'a str,
    /// (speed m/s, rebound distance µm, deposited)
    pub points: Vec<(f64, f64, bool)>,
}

/// Rebound distance against speed (deposited: filled circles, rebounded: crosses), the published
/// windows as bars, and below it the A−R reconstruction.
pub fn window<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    studies: &[WindowSeries],
    published: &[(String, f64, f64)],
    a_minus_r: &[(f64, f64)],
) -> DrawResult
where
    DB::ErrorType: 'static,
{
    let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 * 3 / 5);
    let y_max = studies.iter().flat_map(|s| s.points.iter().map(|p| p.1)).fold(1.0f64, f64::max) * 1.6;
    let mut chart = ChartBuilder::on(&top)
        .caption("Deposition window: 25 µm Al on AISI 304", ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(250.0f64..1250.0f64, -0.05 * y_max..y_max)?;
    chart
        .configure_mesh()
        .x_desc("impact speed (m/s)")
        .y_desc("rebound distance (µm)")
        .label_style(("sans-serif", 13))
        .draw()?;
    for (k, (name, lo, hi)) in published.iter().enumerate() {
        let y = y_max * (0.95 - 0.05 * k as f64);
        let c = Palette99::pick(k + 4).to_rgba();
        chart
            .draw_series(std::iter::once(PathElement::new(vec![(*lo, y), (*hi, y)], c.stroke_width(4))))?
            .label(format!("published: {name}"))
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(4)));
    }
    for (k, s) in studies.iter().enumerate() {
        let c = Palette99::pick(k).to_rgba();
        chart
            .draw_series(s.points.iter().filter(|p| p.2).map(|&(v, d, _)| Circle::new((v, d), 5, c.filled())))?
            .label(format!("{}: deposited", s.name))
            .legend(move |(x, y)| Circle::new((x + 9, y), 5, c.filled()));
        chart
            .draw_series(s.points.iter().filter(|p| !p.2).map(|&(v, d, _)| Cross::new((v, d), 5, c.stroke_width(2))))?
            .label(format!("{}: rebounded", s.name))
            .legend(move |(x, y)| Cross::new((x + 9, y), 5, c.stroke_width(2)));
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 12))
        .draw()?;
    let (_, _, y0, y1) = bounds(a_minus_r.iter().copied());
    let mut ar = ChartBuilder::on(&bottom)
        .caption("A − R energy model (RECONSTRUCTION fitted to 480 and 1000 m/s)", ("sans-serif", 16))
        .margin(12)
        .x_label_area_size(40)
        .y_label_area_size(60)
        .build_cartesian_2d(250.0f64..1250.0f64, y0..y1)?;
    ar.configure_mesh().x_desc("impact speed (m/s)").y_desc("A − R (nJ)").label_style(("sans-serif", 13)).draw()?;
    ar.draw_series(LineSeries::new(a_minus_r.iter().copied(), BLUE.stroke_width(2)))?;
    ar.draw_series(LineSeries::new(vec![(250.0, 0.0), (1250.0, 0.0)], BLACK.stroke_width(1)))?;
    Ok(())
}
