//! Plotting: a small figure description rendered with plotters to SVG and PNG.
//!
//! Studies build [`Figure`]s from their results (plain data, serialisable,
//! so every plot's numbers can be written beside it as JSON) and hand them to
//! [`save_page`], which renders the same page once to SVG and once to PNG.
//! PNG text is drawn with the shipped DejaVu Sans font registered through
//! plotters' `ab_glyph` backend, so rendering never depends on system fonts.
//!
//! Data outside an axis range (or non-positive on a log axis) is never drawn
//! off-chart: lines are broken there and the points are listed as failures,
//! drawn as crosses clipped to the chart's top edge.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use serde::Serialize;

use crate::StudyError;

static FONT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/fonts/DejaVuSans.ttf"
));

static REGISTER: Once = Once::new();

/// Register the shipped font as plotters' `sans-serif` family (once).
pub fn register_font() -> Result<(), StudyError> {
    let mut result = Ok(());
    REGISTER.call_once(|| {
        for style in [FontStyle::Normal, FontStyle::Bold] {
            if plotters::style::register_font("sans-serif", style, FONT).is_err() {
                result = Err(StudyError::Plot(
                    "shipped DejaVuSans.ttf is not a valid font".into(),
                ));
            }
        }
    });
    result
}

/// An RGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    fn c(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// Ten colours that stay distinct in print and for common colour-vision
/// deficiencies (Tableau 10), cycled by series index.
pub const PALETTE: [Rgb; 10] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(214, 39, 40),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

/// Black, for exact solutions and reference lines.
pub const BLACK_RGB: Rgb = Rgb(0, 0, 0);

/// Point markers, cycled by series index together with the colour so that
/// series differ in both (and stay apart in greyscale print).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Marker {
    /// No marker (line only).
    None,
    /// Filled circle.
    Circle,
    /// Filled square.
    Square,
    /// Filled triangle.
    Triangle,
    /// Filled diamond.
    Diamond,
    /// Hollow circle.
    Ring,
    /// Hollow square.
    Box,
}

const MARKERS: [Marker; 6] = [
    Marker::Circle,
    Marker::Square,
    Marker::Triangle,
    Marker::Diamond,
    Marker::Ring,
    Marker::Box,
];

/// Colour and marker of the i-th series.
pub fn style_for(i: usize) -> (Rgb, Marker) {
    (PALETTE[i % PALETTE.len()], MARKERS[i % MARKERS.len()])
}

/// One axis.
#[derive(Debug, Clone, Serialize)]
pub struct Axis {
    /// Label with symbol or unit.
    pub label: String,
    /// Shown range.
    pub min: f64,
    /// Shown range.
    pub max: f64,
    /// Logarithmic scale.
    pub log: bool,
}

impl Axis {
    /// Linear axis.
    pub fn lin(label: impl Into<String>, min: f64, max: f64) -> Self {
        Axis {
            label: label.into(),
            min,
            max,
            log: false,
        }
    }
    /// Logarithmic axis.
    pub fn log(label: impl Into<String>, min: f64, max: f64) -> Self {
        Axis {
            label: label.into(),
            min,
            max,
            log: true,
        }
    }
    /// A log axis spanning the positive finite values, padded to whole decades.
    pub fn log_fit(label: impl Into<String>, values: impl IntoIterator<Item = f64>) -> Self {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            if v.is_finite() && v > 0.0 {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if !lo.is_finite() {
            (lo, hi) = (0.1, 10.0);
        }
        let (mut a, mut b) = (lo.log10().floor(), hi.log10().ceil());
        if b <= a {
            a -= 1.0;
            b += 1.0;
        }
        Axis::log(label, 10f64.powf(a), 10f64.powf(b))
    }
    /// A linear axis spanning the finite values with 5 % padding.
    pub fn lin_fit(label: impl Into<String>, values: impl IntoIterator<Item = f64>) -> Self {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values {
            if v.is_finite() {
                lo = lo.min(v);
                hi = hi.max(v);
            }
        }
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        if hi - lo < 1e-12 * (1.0 + lo.abs()) {
            lo -= 0.5 * (1.0 + lo.abs());
            hi += 0.5 * (1.0 + hi.abs());
        }
        let pad = 0.05 * (hi - lo);
        Axis::lin(label, lo - pad, hi + pad)
    }
    fn contains(&self, v: f64) -> bool {
        v.is_finite() && v >= self.min && v <= self.max && (!self.log || v > 0.0)
    }
}

/// A data series.
#[derive(Debug, Clone, Serialize)]
pub struct Series {
    /// Legend entry (empty: not in the legend).
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// Marker at each point.
    pub marker: Marker,
    /// Join the points by a line.
    pub line: bool,
    /// Dashed line (theory, reference).
    pub dashed: bool,
    /// The data.
    pub points: Vec<(f64, f64)>,
    /// x positions where the computation failed (blew up, diverged, exceeded
    /// its budget); drawn as crosses on the chart's top edge.
    pub failed: Vec<f64>,
    /// Draw a marker on every n-th point only (dense curves).
    pub marker_every: usize,
}

impl Series {
    /// Line with markers, styled as the `i`-th series.
    pub fn indexed(i: usize, label: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        let (color, marker) = style_for(i);
        Series {
            label: label.into(),
            color,
            marker,
            line: true,
            dashed: false,
            points,
            failed: Vec::new(),
            marker_every: 1,
        }
    }
    /// A plain line (no markers).
    pub fn line(label: impl Into<String>, color: Rgb, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            color,
            marker: Marker::None,
            line: true,
            dashed: false,
            points,
            failed: Vec::new(),
            marker_every: 1,
        }
    }
    /// Make the line dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
    /// Markers only.
    pub fn markers_only(mut self) -> Self {
        self.line = false;
        self
    }
}

/// A filled axis-aligned rectangle in data coordinates (regions are drawn as
/// row strips of these).
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Rect {
    /// Corner.
    pub x0: f64,
    /// Corner.
    pub y0: f64,
    /// Opposite corner.
    pub x1: f64,
    /// Opposite corner.
    pub y1: f64,
}

/// A set of filled rectangles with one colour.
#[derive(Debug, Clone, Serialize)]
pub struct Fill {
    /// Legend entry (empty: none).
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// Opacity 0..1.
    pub alpha: f64,
    /// Rectangles.
    #[serde(skip)]
    pub rects: Vec<Rect>,
}

/// Line segments (contour outlines) with one colour.
#[derive(Debug, Clone, Serialize)]
pub struct Segments {
    /// Colour.
    pub color: Rgb,
    /// The segments.
    #[serde(skip)]
    pub segs: Vec<[(f64, f64); 2]>,
}

/// Where the legend sits inside the chart.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Legend {
    /// Upper right corner.
    UpperRight,
    /// Lower right corner.
    LowerRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower left corner.
    LowerLeft,
    /// To the right of the chart, outside the data (for many series).
    Outside,
    /// No legend (a neighbouring panel of the page carries it).
    Hidden,
}

/// One chart.
#[derive(Debug, Clone, Serialize)]
pub struct Figure {
    /// Title above the chart.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Filled areas, drawn first.
    pub fills: Vec<Fill>,
    /// Outlines, drawn over the fills.
    pub outlines: Vec<Segments>,
    /// Data series, drawn last.
    pub series: Vec<Series>,
    /// Short text lines printed in the chart's lower-left corner.
    pub notes: Vec<String>,
    /// Legend position.
    pub legend: Legend,
    /// Names for the integer y values 0, 1, ... (a categorical axis); empty
    /// for a numeric axis.
    pub y_categories: Vec<String>,
}

impl Figure {
    /// An empty chart with the given title and axes.
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Figure {
            title: title.into(),
            x,
            y,
            fills: Vec::new(),
            outlines: Vec::new(),
            series: Vec::new(),
            notes: Vec::new(),
            legend: Legend::UpperRight,
            y_categories: Vec::new(),
        }
    }
}

/// A page of charts in a grid.
#[derive(Debug, Clone, Serialize)]
pub struct Page {
    /// Charts, row by row.
    pub panels: Vec<Figure>,
    /// Grid columns.
    pub cols: usize,
    /// Size of one panel in pixels.
    pub panel_size: (u32, u32),
}

impl Page {
    /// A page with a single chart.
    pub fn single(fig: Figure) -> Self {
        Page {
            panels: vec![fig],
            cols: 1,
            panel_size: (900, 640),
        }
    }
    /// A grid page.
    pub fn grid(panels: Vec<Figure>, cols: usize, panel_size: (u32, u32)) -> Self {
        Page {
            panels,
            cols: cols.max(1),
            panel_size,
        }
    }
    fn size(&self) -> (u32, u32, usize) {
        let rows = self.panels.len().div_ceil(self.cols).max(1);
        (
            self.panel_size.0 * self.cols as u32,
            self.panel_size.1 * rows as u32,
            rows,
        )
    }
}

/// Render `page` to `<dir>/<stem>.svg` and `<dir>/<stem>.png` and its data to
/// `<dir>/<stem>.json`; returns the PNG path.
pub fn save_page(page: &Page, dir: &Path, stem: &str) -> Result<PathBuf, StudyError> {
    register_font()?;
    std::fs::create_dir_all(dir)?;
    let (w, h, rows) = page.size();
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    {
        let root = SVGBackend::new(&svg, (w, h)).into_drawing_area();
        draw_page(&root, page, rows)?;
        root.present().map_err(perr)?;
    }
    {
        let root = BitMapBackend::new(&png, (w, h)).into_drawing_area();
        draw_page(&root, page, rows)?;
        root.present().map_err(perr)?;
    }
    let json = serde_json::to_string(page)?;
    std::fs::write(dir.join(format!("{stem}.json")), json)?;
    Ok(png)
}

fn perr<E: std::fmt::Display>(e: E) -> StudyError {
    StudyError::Plot(e.to_string())
}

fn draw_page<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    page: &Page,
    rows: usize,
) -> Result<(), StudyError> {
    root.fill(&WHITE).map_err(perr)?;
    let areas = root.split_evenly((rows, page.cols));
    for (fig, area) in page.panels.iter().zip(areas.iter()) {
        let (x, y) = (&fig.x, &fig.y);
        match (x.log, y.log) {
            (false, false) => draw_chart(area, fig, x.min..x.max, y.min..y.max),
            (true, false) => draw_chart(area, fig, (x.min..x.max).log_scale(), y.min..y.max),
            (false, true) => draw_chart(area, fig, x.min..x.max, (y.min..y.max).log_scale()),
            (true, true) => draw_chart(
                area,
                fig,
                (x.min..x.max).log_scale(),
                (y.min..y.max).log_scale(),
            ),
        }?;
    }
    Ok(())
}

/// Tick labels of a linear axis: as [`tick`], with round-off around zero
/// (mesh lines at ±1e-17 from accumulated steps) shown as 0.
pub fn tick_lin(v: f64) -> String {
    if v.abs() < 1e-12 { "0".into() } else { tick(v) }
}

/// Tick labels: plain decimals in a readable range, powers of ten otherwise.
pub fn tick(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.3}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        let e = a.log10().floor();
        let m = v / 10f64.powf(e);
        if (m.abs() - 1.0).abs() < 1e-6 {
            format!("{}1e{}", if v < 0.0 { "-" } else { "" }, e as i32)
        } else {
            format!("{m:.1}e{}", e as i32)
        }
    }
}

/// Split a polyline into the runs of points inside both axes; the points
/// outside are returned as failures (their x).
fn runs(fig: &Figure, pts: &[(f64, f64)]) -> (Vec<Vec<(f64, f64)>>, Vec<f64>) {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    let mut clipped = Vec::new();
    for &(x, y) in pts {
        if fig.x.contains(x) && fig.y.contains(y) {
            cur.push((x, y));
        } else {
            // Only blow-ups count as failures; values below the scale (or
            // zero on a log axis) just end the line.
            if fig.x.contains(x) && (!y.is_finite() || y > fig.y.max) {
                clipped.push(x);
            }
            if !cur.is_empty() {
                out.push(std::mem::take(&mut cur));
            }
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    (out, clipped)
}

fn draw_chart<'a, DB, X, Y>(
    area: &'a DrawingArea<DB, Shift>,
    fig: &Figure,
    xs: X,
    ys: Y,
) -> Result<(), StudyError>
where
    DB: DrawingBackend + 'a,
    X: AsRangedCoord<Value = f64>,
    Y: AsRangedCoord<Value = f64>,
    X::CoordDescType: ValueFormatter<f64>,
    Y::CoordDescType: ValueFormatter<f64>,
{
    // Notes go in a strip below the x-axis label, clear of data and legend.
    let mut notes = fig.notes.clone();
    let any_failed = fig
        .series
        .iter()
        .any(|s| !runs(fig, &s.points).1.is_empty() || s.failed.iter().any(|&x| fig.x.contains(x)));
    if any_failed {
        notes.push("× on top edge: failed or off-scale (clipped)".into());
    }
    let mut chart = ChartBuilder::on(area)
        .caption(&fig.title, ("sans-serif", 22))
        .margin(12)
        .margin_bottom(12 + 18 * notes.len() as i32)
        .margin_right(if fig.legend == Legend::Outside {
            290
        } else {
            12
        })
        .x_label_area_size(48)
        .y_label_area_size(if fig.y_categories.is_empty() { 72 } else { 170 })
        .build_cartesian_2d(xs, ys)
        .map_err(perr)?;
    let xlog = fig.x.log;
    let ylog = fig.y.log;
    let fmt_x = move |v: &f64| if xlog { tick(*v) } else { tick_lin(*v) };
    let cats = &fig.y_categories;
    let fmt_y = move |v: &f64| {
        if !cats.is_empty() {
            let i = v.round();
            if (v - i).abs() < 1e-6 && i >= 0.0 && (i as usize) < cats.len() {
                return cats[i as usize].clone();
            }
            return String::new();
        }
        if ylog { tick(*v) } else { tick_lin(*v) }
    };
    chart
        .configure_mesh()
        .x_desc(fig.x.label.as_str())
        .y_desc(fig.y.label.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .y_labels(if fig.y_categories.is_empty() {
            10
        } else {
            fig.y_categories.len() + 1
        })
        .x_label_formatter(&fmt_x)
        .y_label_formatter(&fmt_y)
        .light_line_style(RGBColor(235, 235, 235))
        .bold_line_style(RGBColor(205, 205, 205))
        .draw()
        .map_err(perr)?;

    for fill in &fig.fills {
        let style = fill.color.c().mix(fill.alpha).filled();
        let inside = |r: &Rect| {
            let c = |a: &Axis, v: f64| v.max(a.min).min(a.max);
            Rectangle::new(
                [
                    (c(&fig.x, r.x0), c(&fig.y, r.y0)),
                    (c(&fig.x, r.x1), c(&fig.y, r.y1)),
                ],
                style,
            )
        };
        let drawn = chart
            .draw_series(fill.rects.iter().map(inside))
            .map_err(perr)?;
        if !fill.label.is_empty() {
            drawn
                .label(fill.label.as_str())
                .legend(move |(x, y)| Rectangle::new([(x + 4, y - 6), (x + 20, y + 6)], style));
        }
    }
    for o in &fig.outlines {
        let style = o.color.c().stroke_width(2);
        chart
            .draw_series(o.segs.iter().filter_map(|s| {
                let ok = s
                    .iter()
                    .all(|&(x, y)| fig.x.contains(x) && fig.y.contains(y));
                ok.then(|| PathElement::new(s.to_vec(), style))
            }))
            .map_err(perr)?;
    }

    for s in &fig.series {
        let color = s.color.c();
        let line_style = color.stroke_width(2);
        let (segments, mut failed) = runs(fig, &s.points);
        failed.extend(s.failed.iter().copied().filter(|&x| fig.x.contains(x)));
        if s.line {
            for run in &segments {
                if s.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(run.iter().copied(), 8, 5, line_style))
                        .map_err(perr)?;
                } else {
                    chart
                        .draw_series(LineSeries::new(run.iter().copied(), line_style))
                        .map_err(perr)?;
                }
            }
        }
        let pts: Vec<(f64, f64)> = segments.concat();
        let (fs, ss) = (color.filled(), color.stroke_width(2));
        let (filled, hollow) = marker_shape(s.marker);
        let anno = chart
            .draw_series(pts.iter().step_by(s.marker_every.max(1)).map(|&p| {
                EmptyElement::at(p)
                    + Polygon::new(filled.clone(), fs)
                    + PathElement::new(hollow.clone(), ss)
            }))
            .map_err(perr)?;
        if !s.label.is_empty() {
            // One concrete element type for every marker, as plotters'
            // legend closure needs: line (or dashes) plus marker polygon.
            // Glyph drawn from the anchor rightwards (plotters puts the
            // anchor at the legend box's left margin): line over 0..24 px
            // with the marker at 12.
            let shift = |v: Pixels| -> Pixels { v.into_iter().map(|(a, b)| (a + 12, b)).collect() };
            let (filled, hollow) = marker_shape(s.marker);
            let (filled, hollow) = (shift(filled), shift(hollow));
            let (head, tail) = match (s.line, s.dashed) {
                (false, _) => (vec![], vec![]),
                (true, false) => (vec![(0, 0), (24, 0)], vec![]),
                (true, true) => (vec![(0, 0), (8, 0)], vec![(16, 0), (24, 0)]),
            };
            anno.label(s.label.as_str()).legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + PathElement::new(head.clone(), ss)
                    + PathElement::new(tail.clone(), ss)
                    + Polygon::new(filled.clone(), fs)
                    + PathElement::new(hollow.clone(), ss)
            });
        }
        if !failed.is_empty() {
            // Failures sit on the top edge, clipped, in the series' colour.
            let top = fig.y.max;
            chart
                .draw_series(failed.iter().map(|&x| {
                    EmptyElement::at((x, top)) + Cross::new((0, 5), 5, color.stroke_width(2))
                }))
                .map_err(perr)?;
        }
    }

    if fig.legend == Legend::Outside {
        // Drawn by hand in the right margin, in panel pixels.
        let (px, py) = chart.plotting_area().get_pixel_range();
        let (bx, by) = area.get_base_pixel();
        let x0 = px.end - bx + 14;
        let mut y = py.start - by + 10;
        for s in fig.series.iter().filter(|s| !s.label.is_empty()) {
            let c = s.color.c();
            let (fs, ss) = (c.filled(), c.stroke_width(2));
            let (filled, hollow) = marker_shape(s.marker);
            let mv = |v: Pixels| -> Pixels {
                v.into_iter().map(|(a, b)| (a + x0 + 12, b + y)).collect()
            };
            if s.line {
                area.draw(&PathElement::new(vec![(x0, y), (x0 + 24, y)], ss))
                    .map_err(perr)?;
            }
            area.draw(&Polygon::new(mv(filled), fs)).map_err(perr)?;
            area.draw(&PathElement::new(mv(hollow), ss)).map_err(perr)?;
            area.draw_text(
                &s.label,
                &("sans-serif", 14).into_font().color(&BLACK),
                (x0 + 32, y - 8),
            )
            .map_err(perr)?;
            y += 20;
        }
    } else if fig.legend != Legend::Hidden && fig.series.iter().any(|s| !s.label.is_empty())
        || fig.fills.iter().any(|f| !f.label.is_empty())
    {
        let plot_w = chart.plotting_area().dim_in_pixel().0 as i32;
        chart
            .configure_series_labels()
            .position(match fig.legend {
                Legend::UpperRight => SeriesLabelPosition::UpperRight,
                Legend::LowerRight => SeriesLabelPosition::LowerRight,
                Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
                Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
                Legend::Outside | Legend::Hidden => SeriesLabelPosition::Coordinate(plot_w + 12, 0),
            })
            .label_font(("sans-serif", 14))
            .legend_area_size(32)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(perr)?;
    }
    let (px, _) = chart.plotting_area().get_pixel_range();
    let (bx, _) = area.get_base_pixel();
    let (_, h) = area.dim_in_pixel();
    let mut y0 = h as i32 - 6 - 18 * notes.len() as i32;
    for n in &notes {
        area.draw_text(
            n,
            &("sans-serif", 14).into_font().color(&BLACK),
            (px.start - bx, y0),
        )
        .map_err(perr)?;
        y0 += 18;
    }
    Ok(())
}

/// A polyline in pixel offsets.
type Pixels = Vec<(i32, i32)>;

/// Marker outline in pixel offsets: (filled polygon, hollow outline).
fn marker_shape(m: Marker) -> (Pixels, Pixels) {
    let circle: Vec<(i32, i32)> = (0..=12)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 12.0;
            (
                (4.5 * a.cos()).round() as i32,
                (4.5 * a.sin()).round() as i32,
            )
        })
        .collect();
    let square = vec![(-4, -4), (4, -4), (4, 4), (-4, 4), (-4, -4)];
    match m {
        Marker::None => (vec![], vec![]),
        Marker::Circle => (circle, vec![]),
        Marker::Ring => (vec![], circle),
        Marker::Square => (square, vec![]),
        Marker::Box => (vec![], square),
        Marker::Triangle => (vec![(0, -5), (5, 4), (-5, 4)], vec![]),
        Marker::Diamond => (vec![(0, -6), (5, 0), (0, 6), (-5, 0)], vec![]),
    }
}

/// Fill the cells of a uniform grid over the chart where `inside(x, y)`
/// holds, merged into row strips (few rectangles, small SVG); also returns
/// the outline of the set by marching squares on `level(x, y)` (the set is
/// `level ≤ 0`).
pub fn region(
    x: (f64, f64),
    y: (f64, f64),
    n: usize,
    level: impl Fn(f64, f64) -> f64,
) -> (Vec<Rect>, Vec<[(f64, f64); 2]>) {
    let (nx, ny) = (n, n);
    let hx = (x.1 - x.0) / nx as f64;
    let hy = (y.1 - y.0) / ny as f64;
    // Node values, row-major over (ny+1) × (nx+1).
    let level = |a: f64, b: f64| {
        let v = level(a, b);
        if v.is_nan() { f64::INFINITY } else { v }
    };
    let vals: Vec<f64> = (0..=ny)
        .flat_map(|j| (0..=nx).map(move |i| (i, j)))
        .map(|(i, j)| level(x.0 + i as f64 * hx, y.0 + j as f64 * hy))
        .collect();
    let at = |i: usize, j: usize| vals[j * (nx + 1) + i];
    let mut rects = Vec::new();
    for j in 0..ny {
        let mut start: Option<usize> = None;
        for i in 0..=nx {
            let inside = i < nx && {
                let c = level(x.0 + (i as f64 + 0.5) * hx, y.0 + (j as f64 + 0.5) * hy);
                c <= 0.0
            };
            match (inside, start) {
                (true, None) => start = Some(i),
                (false, Some(s)) => {
                    rects.push(Rect {
                        x0: x.0 + s as f64 * hx,
                        y0: y.0 + j as f64 * hy,
                        x1: x.0 + i as f64 * hx,
                        y1: y.0 + (j + 1) as f64 * hy,
                    });
                    start = None;
                }
                _ => {}
            }
        }
    }
    let mut segs = Vec::new();
    let interp = |p: (f64, f64), q: (f64, f64), a: f64, b: f64| {
        let t = if (b - a).abs() > 0.0 && a.is_finite() && b.is_finite() {
            (a / (a - b)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        (p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1))
    };
    for j in 0..ny {
        for i in 0..nx {
            let px = |ii: usize, jj: usize| (x.0 + ii as f64 * hx, y.0 + jj as f64 * hy);
            let c = [
                (px(i, j), at(i, j)),
                (px(i + 1, j), at(i + 1, j)),
                (px(i + 1, j + 1), at(i + 1, j + 1)),
                (px(i, j + 1), at(i, j + 1)),
            ];
            let mut cross = Vec::with_capacity(4);
            for k in 0..4 {
                let (p, a) = c[k];
                let (q, b) = c[(k + 1) % 4];
                if (a <= 0.0) != (b <= 0.0) {
                    cross.push(interp(p, q, a, b));
                }
            }
            if cross.len() == 2 {
                segs.push([cross[0], cross[1]]);
            } else if cross.len() == 4 {
                segs.push([cross[0], cross[1]]);
                segs.push([cross[2], cross[3]]);
            }
        }
    }
    (rects, segs)
}
