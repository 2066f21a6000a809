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
//! drawn as crosses clipped to the chart's top edge. Lines are also broken
//! where a series records a gap ([`Series::gap`]), so a sweep that failed in
//! the middle is never joined across the failure.
//!
//! Filled regions ([`Fill`]) are contour paths: closed loops traced by
//! marching squares ([`crate::contour`]) and painted by nesting depth, so a
//! stability region costs a few hundred path points, not a rectangle per
//! grid cell.
//!
//! Readability rules the figures follow (and `tests/figures.rs` checks on
//! every written figure): no two labelled series of one chart share colour
//! and line style, and series whose plotted points coincide are named in a
//! note instead of hiding each other silently.

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::Shift;
use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use serde::{Deserialize, Serialize};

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
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    fn c(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
    /// This colour mixed with white: `alpha` of the colour, 1 − `alpha`
    /// white (an opaque tint, so overlapping layers never double up).
    pub fn tint(self, alpha: f64) -> Rgb {
        let m = |c: u8| (alpha * c as f64 + (1.0 - alpha) * 255.0).round() as u8;
        Rgb(m(self.0), m(self.1), m(self.2))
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

/// White.
pub const WHITE_RGB: Rgb = Rgb(255, 255, 255);

/// Point markers, cycled by series index together with the colour so that
/// series differ in both (and stay apart in greyscale print).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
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

/// Line style of a series.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub enum Dash {
    /// Continuous line (fixed-step runs, measured data).
    #[default]
    Solid,
    /// Long dashes (adaptive runs; theory curves in black).
    Dashed,
    /// Dots (a second cycle of colours; theory slopes).
    Dotted,
    /// Dash-dot (a second cycle of colours for adaptive runs).
    DashDot,
}

/// Colour and marker of the i-th series.
pub fn style_for(i: usize) -> (Rgb, Marker) {
    (PALETTE[i % PALETTE.len()], MARKERS[i % MARKERS.len()])
}

/// Colour, marker and line style of the i-th method of a chart: fixed-step
/// runs solid, adaptive runs dashed; past ten methods the colours repeat
/// with dotted (fixed) or dash-dot (adaptive) lines, so colour and line
/// style together stay unique for up to twenty methods of each kind.
pub fn method_style(i: usize, adaptive: bool) -> (Rgb, Marker, Dash) {
    let (c, m) = style_for(i);
    let second = (i / PALETTE.len()) % 2 == 1;
    let dash = match (adaptive, second) {
        (false, false) => Dash::Solid,
        (false, true) => Dash::Dotted,
        (true, false) => Dash::Dashed,
        (true, true) => Dash::DashDot,
    };
    (c, m, dash)
}

/// One axis.
#[derive(Debug, Clone, Serialize, Deserialize)]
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
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Series {
    /// Legend entry (empty: not in the legend).
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// Marker at each point.
    pub marker: Marker,
    /// Join the points by a line.
    pub line: bool,
    /// Line style.
    pub dash: Dash,
    /// The data.
    pub points: Vec<(f64, f64)>,
    /// Indices i into `points` where the line is broken between point
    /// i − 1 and point i (a failed run in between).
    #[serde(default)]
    pub breaks: Vec<usize>,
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
            dash: Dash::Solid,
            points,
            breaks: Vec::new(),
            failed: Vec::new(),
            marker_every: 1,
        }
    }
    /// Line with markers styled as the `i`-th method of a chart
    /// ([`method_style`]).
    pub fn method(i: usize, adaptive: bool, label: impl Into<String>) -> Self {
        let (color, marker, dash) = method_style(i, adaptive);
        Series {
            dash,
            color,
            marker,
            ..Series::indexed(i, label, Vec::new())
        }
    }
    /// A plain line (no markers).
    pub fn line(label: impl Into<String>, color: Rgb, points: Vec<(f64, f64)>) -> Self {
        Series {
            label: label.into(),
            color,
            marker: Marker::None,
            line: true,
            dash: Dash::Solid,
            points,
            breaks: Vec::new(),
            failed: Vec::new(),
            marker_every: 1,
        }
    }
    /// Make the line dashed.
    pub fn dashed(mut self) -> Self {
        self.dash = Dash::Dashed;
        self
    }
    /// Make the line dotted.
    pub fn dotted(mut self) -> Self {
        self.dash = Dash::Dotted;
        self
    }
    /// Markers only.
    pub fn markers_only(mut self) -> Self {
        self.line = false;
        self
    }
    /// Break the line before the next point pushed (a failure in between).
    pub fn gap(&mut self) {
        let n = self.points.len();
        if n > 0 && self.breaks.last() != Some(&n) {
            self.breaks.push(n);
        }
    }
    /// Record a failure at `x`: a cross on the top edge and a break in the line.
    pub fn fail(&mut self, x: f64) {
        self.failed.push(x);
        self.gap();
    }
}

/// A filled region: closed loops in data coordinates, each with its nesting
/// depth; even depths are painted in `color`, odd depths (holes) in `hole`,
/// from the outermost in, so islands inside holes come out right.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Fill {
    /// Legend entry (empty: none).
    pub label: String,
    /// Opaque fill colour (a [`Rgb::tint`]).
    pub color: Rgb,
    /// Colour of the holes (what lies under the region).
    pub hole: Rgb,
    /// (depth, closed loop); not written to the figure's JSON (the level
    /// function's samples are not data).
    #[serde(skip)]
    pub loops: Vec<(usize, Vec<(f64, f64)>)>,
}

/// Contour lines (outlines of filled regions) with one colour.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Outline {
    /// Colour.
    pub color: Rgb,
    /// Polylines (not written to the figure's JSON).
    #[serde(skip)]
    pub paths: Vec<Vec<(f64, f64)>>,
}

/// Where the legend sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Legend {
    /// Upper right corner.
    UpperRight,
    /// Lower right corner.
    LowerRight,
    /// Upper left corner.
    UpperLeft,
    /// Lower left corner.
    LowerLeft,
    /// To the right of the chart, outside the data (the default).
    Outside,
    /// No legend (a neighbouring panel of the page carries it).
    Hidden,
}

/// One chart.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Figure {
    /// Title above the chart.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Filled areas, drawn first (under the grid lines).
    pub fills: Vec<Fill>,
    /// Outlines, drawn over the fills.
    pub outlines: Vec<Outline>,
    /// Data series, drawn last.
    pub series: Vec<Series>,
    /// Short text lines printed under the chart.
    pub notes: Vec<String>,
    /// Legend position.
    pub legend: Legend,
    /// Names for the integer y values 0, 1, ... (a categorical axis); empty
    /// for a numeric axis.
    pub y_categories: Vec<String>,
}

impl Figure {
    /// An empty chart with the given title and axes, legend outside.
    pub fn new(title: impl Into<String>, x: Axis, y: Axis) -> Self {
        Figure {
            title: title.into(),
            x,
            y,
            fills: Vec::new(),
            outlines: Vec::new(),
            series: Vec::new(),
            notes: Vec::new(),
            legend: Legend::Outside,
            y_categories: Vec::new(),
        }
    }

    /// Pairs of labelled series that share colour and line style (and so
    /// could be mistaken for each other); empty for a readable chart.
    pub fn style_clashes(&self) -> Vec<(String, String)> {
        let labelled: Vec<&Series> = self.series.iter().filter(|s| !s.label.is_empty()).collect();
        let mut out = Vec::new();
        for (i, a) in labelled.iter().enumerate() {
            for b in &labelled[i + 1..] {
                let same_line = a.line == b.line && (!a.line || a.dash == b.dash);
                let same_marker = a.line || a.marker == b.marker;
                if a.color == b.color && same_line && same_marker {
                    out.push((a.label.clone(), b.label.clone()));
                }
            }
        }
        out
    }

    /// Notes naming labelled series whose points coincide (same x, y within
    /// 10⁻⁹ relative at every point), which would otherwise hide each other.
    pub fn coincidence_notes(&self) -> Vec<String> {
        let labelled: Vec<&Series> = self
            .series
            .iter()
            .filter(|s| !s.label.is_empty() && !s.points.is_empty())
            .collect();
        let same = |a: &Series, b: &Series| {
            a.points.len() == b.points.len()
                && a.points.iter().zip(&b.points).all(|(p, q)| {
                    p.0 == q.0 && (p.1 - q.1).abs() <= 1e-9 * p.1.abs().max(q.1.abs())
                })
        };
        let mut seen = vec![false; labelled.len()];
        let mut notes = Vec::new();
        for i in 0..labelled.len() {
            if seen[i] {
                continue;
            }
            let group: Vec<usize> = (i..labelled.len())
                .filter(|&j| !seen[j] && same(labelled[i], labelled[j]))
                .collect();
            if group.len() > 1 {
                for &j in &group {
                    seen[j] = true;
                }
                let mut names: Vec<&str> = group
                    .iter()
                    .map(|&j| short_label(&labelled[j].label))
                    .collect();
                // Series of one method (e.g. "m: mean", "m: worst step")
                // are named in full.
                if names.windows(2).any(|w| w[0] == w[1]) {
                    names = group.iter().map(|&j| labelled[j].label.as_str()).collect();
                }
                notes.push(format!(
                    "{} coincide (drawn over each other)",
                    names.join(" = ")
                ));
            }
        }
        notes
    }
}

/// A label up to its first colon (the method id of "id: fitted order").
fn short_label(l: &str) -> &str {
    l.split(':').next().unwrap_or(l).trim()
}

/// A page of charts in a grid.
#[derive(Debug, Clone, Serialize, Deserialize)]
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

/// The figure's data file: the page with the schema version.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PageFile {
    /// [`crate::SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The page as drawn.
    #[serde(flatten)]
    pub page: Page,
}

/// `v` rounded to 6 significant digits (0 and non-finite values unchanged).
pub fn round6(v: f64) -> f64 {
    if v == 0.0 || !v.is_finite() {
        return v;
    }
    let text = format!("{v:.5e}");
    text.parse().unwrap_or(v)
}

/// Render `page` to `<dir>/<stem>.svg` (unless `svg` is false) and
/// `<dir>/<stem>.png` and its data to `<dir>/<stem>.json`, with notes added
/// for coinciding series; returns the paths written.
pub fn save_page(page: &Page, dir: &Path, stem: &str) -> Result<Vec<PathBuf>, StudyError> {
    save_page_as(page, dir, stem, true)
}

/// [`save_page`], optionally without the SVG.
pub fn save_page_as(
    page: &Page,
    dir: &Path,
    stem: &str,
    svg_too: bool,
) -> Result<Vec<PathBuf>, StudyError> {
    register_font()?;
    crate::output::create_dir(dir)?;
    let mut page = page.clone();
    for fig in &mut page.panels {
        let extra = fig.coincidence_notes();
        fig.notes.extend(extra);
    }
    let (w, h, rows) = page.size();
    let svg = dir.join(format!("{stem}.svg"));
    let png = dir.join(format!("{stem}.png"));
    let json = dir.join(format!("{stem}.json"));
    if svg_too {
        let root = SVGBackend::new(&svg, (w, h)).into_drawing_area();
        draw_page(&root, &page, rows)?;
        root.present()
            .map_err(|e| StudyError::Plot(format!("{}: {e}", svg.display())))?;
    }
    {
        let mut rgb = vec![255u8; 3 * w as usize * h as usize];
        {
            let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
            draw_page(&root, &page, rows)?;
            root.present()
                .map_err(|e| StudyError::Plot(format!("{}: {e}", png.display())))?;
        }
        crate::output::write_bytes(&png, &indexed_png(w, h, &rgb)?)?;
    }
    // The data file holds the plotted numbers, to the 6 significant digits
    // a plot can show (the full-precision results are in the reports).
    for fig in &mut page.panels {
        for s in &mut fig.series {
            for p in &mut s.points {
                *p = (round6(p.0), round6(p.1));
            }
            for x in &mut s.failed {
                *x = round6(*x);
            }
        }
    }
    let file = PageFile {
        schema_version: crate::SCHEMA_VERSION,
        page,
    };
    crate::output::write_bytes(&json, serde_json::to_string(&file)?.as_bytes())?;
    Ok(if svg_too {
        vec![svg, png, json]
    } else {
        vec![png, json]
    })
}
/// Encode an RGB image as an indexed PNG: the 255 most frequent colours
/// form the palette (a chart has few: background, grid, series, tints) and
/// every other pixel — antialiased edges and text — takes its nearest
/// palette colour. Deterministic, and 4–8 times smaller than the RGB file.
pub fn indexed_png(w: u32, h: u32, rgb: &[u8]) -> Result<Vec<u8>, StudyError> {
    use std::collections::HashMap;
    let mut count: HashMap<[u8; 3], u32> = HashMap::new();
    for p in rgb.chunks_exact(3) {
        *count.entry([p[0], p[1], p[2]]).or_insert(0) += 1;
    }
    let mut colours: Vec<([u8; 3], u32)> = count.into_iter().collect();
    // Most frequent first; ties by colour, so the palette is deterministic.
    colours.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let palette: Vec<[u8; 3]> = colours.iter().take(255).map(|c| c.0).collect();
    let mut index: HashMap<[u8; 3], u8> = palette
        .iter()
        .enumerate()
        .map(|(i, c)| (*c, i as u8))
        .collect();
    let nearest = |c: [u8; 3]| -> u8 {
        let d = |p: &[u8; 3]| {
            (0..3)
                .map(|k| (p[k] as i32 - c[k] as i32).pow(2))
                .sum::<i32>()
        };
        (0..palette.len())
            .min_by_key(|&i| d(&palette[i]))
            .unwrap_or(0) as u8
    };
    let mut data = Vec::with_capacity(rgb.len() / 3);
    for p in rgb.chunks_exact(3) {
        let c = [p[0], p[1], p[2]];
        let i = match index.get(&c) {
            Some(i) => *i,
            None => {
                let i = nearest(c);
                index.insert(c, i);
                i
            }
        };
        data.push(i);
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_color(png::ColorType::Indexed);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_palette(palette.concat());
        enc.set_compression(png::Compression::Best);
        enc.set_filter(png::FilterType::NoFilter);
        let perr = |e: png::EncodingError| StudyError::Plot(format!("PNG encoding: {e}"));
        let mut wr = enc.write_header().map_err(perr)?;
        wr.write_image_data(&data).map_err(perr)?;
    }
    Ok(out)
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

/// Split a series into the runs of points inside both axes (also breaking
/// at the series' recorded gaps); points above the chart or non-finite are
/// returned as failures (their x).
fn runs(fig: &Figure, s: &Series) -> (Vec<Vec<(f64, f64)>>, Vec<f64>) {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    let mut clipped = Vec::new();
    let mut above = false;
    for (i, &(x, y)) in s.points.iter().enumerate() {
        if s.breaks.contains(&i) && !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
        if fig.x.contains(x) && fig.y.contains(y) {
            cur.push((x, y));
            above = false;
        } else {
            // Only blow-ups count as failures; values below the scale (or
            // zero on a log axis) just end the line. One cross where a
            // curve leaves the top, not one per point above it.
            if fig.x.contains(x) && (!y.is_finite() || y > fig.y.max) {
                if !above {
                    clipped.push(x);
                }
                above = true;
            } else {
                above = false;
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

/// Legend glyph of a series at (x, y) in panel pixels: its line (with its
/// dash pattern) over 0..24 px and its marker at 12.
fn legend_glyph<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    s: &Series,
    x: i32,
    y: i32,
) -> Result<(), StudyError> {
    let c = s.color.c();
    let (fs, ss) = (c.filled(), c.stroke_width(2));
    if s.line {
        let pieces: &[(i32, i32)] = match s.dash {
            Dash::Solid => &[(0, 24)],
            Dash::Dashed => &[(0, 9), (15, 24)],
            Dash::Dotted => &[(0, 2), (6, 8), (12, 14), (18, 20), (23, 24)],
            Dash::DashDot => &[(0, 8), (11, 13), (16, 24)],
        };
        for &(a, b) in pieces {
            area.draw(&PathElement::new(vec![(x + a, y), (x + b, y)], ss))
                .map_err(perr)?;
        }
    }
    let (filled, hollow) = marker_shape(s.marker);
    let mv = |v: Pixels| -> Pixels { v.into_iter().map(|(a, b)| (a + x + 12, b + y)).collect() };
    if !filled.is_empty() {
        area.draw(&Polygon::new(mv(filled), fs)).map_err(perr)?;
    }
    if !hollow.is_empty() {
        area.draw(&PathElement::new(mv(hollow), ss)).map_err(perr)?;
    }
    Ok(())
}

/// Width of the legend strip right of a chart with an outside legend.
const LEGEND_WIDTH: i32 = 300;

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
        .any(|s| !runs(fig, s).1.is_empty() || s.failed.iter().any(|&x| fig.x.contains(x)));
    if any_failed {
        notes.push("× on top edge: failed or off-scale (clipped)".into());
    }
    let legend_items = fig.series.iter().filter(|s| !s.label.is_empty()).count()
        + fig.fills.iter().filter(|f| !f.label.is_empty()).count();
    let outside = fig.legend == Legend::Outside && legend_items > 0;
    let mut chart = ChartBuilder::on(area)
        .caption(&fig.title, ("sans-serif", 21))
        .margin(12)
        .margin_bottom(12 + 18 * notes.len() as i32)
        .margin_right(if outside { LEGEND_WIDTH } else { 12 })
        .x_label_area_size(48)
        .y_label_area_size(if fig.y_categories.is_empty() { 72 } else { 170 })
        .build_cartesian_2d(xs, ys)
        .map_err(perr)?;

    // Fills first, as opaque tints, so the grid drawn next stays visible
    // over them; vertices are clamped to the window (the contour tracer
    // closes loops along it).
    let clamp = |a: &Axis, v: f64| v.max(a.min).min(a.max);
    for fill in &fig.fills {
        let mut loops: Vec<&(usize, Vec<(f64, f64)>)> = fill.loops.iter().collect();
        loops.sort_by_key(|l| l.0);
        for (depth, pts) in loops {
            let color = if depth % 2 == 0 {
                fill.color
            } else {
                fill.hole
            };
            let poly: Vec<(f64, f64)> = pts
                .iter()
                .map(|&(x, y)| (clamp(&fig.x, x), clamp(&fig.y, y)))
                .collect();
            chart
                .draw_series(std::iter::once(Polygon::new(poly, color.c().filled())))
                .map_err(perr)?;
        }
    }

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
        // No light sub-grid: it doubles an SVG's size and adds little to
        // reading values off a log axis with labelled decades.
        .max_light_lines(0)
        .light_line_style(RGBColor(235, 235, 235).mix(0.8))
        .bold_line_style(RGBColor(190, 190, 190).mix(0.8))
        .draw()
        .map_err(perr)?;

    for o in &fig.outlines {
        let style = o.color.c().stroke_width(2);
        for p in &o.paths {
            // Outline pieces outside the window are dropped point-wise.
            let mut run: Vec<(f64, f64)> = Vec::new();
            for &(x, y) in p {
                if fig.x.contains(x) && fig.y.contains(y) {
                    run.push((x, y));
                } else if run.len() > 1 {
                    chart
                        .draw_series(std::iter::once(PathElement::new(
                            std::mem::take(&mut run),
                            style,
                        )))
                        .map_err(perr)?;
                } else {
                    run.clear();
                }
            }
            if run.len() > 1 {
                chart
                    .draw_series(std::iter::once(PathElement::new(run, style)))
                    .map_err(perr)?;
            }
        }
    }

    for s in &fig.series {
        let color = s.color.c();
        let line_style = color.stroke_width(2);
        let (segments, mut failed) = runs(fig, s);
        failed.extend(s.failed.iter().copied().filter(|&x| fig.x.contains(x)));
        if s.line {
            for run in &segments {
                let pts = run.iter().copied();
                match s.dash {
                    Dash::Solid => {
                        chart
                            .draw_series(LineSeries::new(pts, line_style))
                            .map_err(perr)?;
                    }
                    Dash::Dashed => {
                        chart
                            .draw_series(DashedLineSeries::new(pts, 9, 6, line_style))
                            .map_err(perr)?;
                    }
                    Dash::Dotted => {
                        chart
                            .draw_series(DashedLineSeries::new(pts, 2, 4, line_style))
                            .map_err(perr)?;
                    }
                    Dash::DashDot => {
                        // Dash-dot as two interleaved dash patterns.
                        chart
                            .draw_series(DashedLineSeries::new(pts.clone(), 8, 9, line_style))
                            .map_err(perr)?;
                        chart
                            .draw_series(DashedLineSeries::new(pts, 2, 15, line_style))
                            .map_err(perr)?;
                    }
                }
            }
        }
        let pts: Vec<(f64, f64)> = segments.concat();
        let (fs, ss) = (color.filled(), color.stroke_width(2));
        let (filled, hollow) = marker_shape(s.marker);
        // Dense lines get a marker every few points only (about 30 per
        // line): enough to tell series apart, not a smear of symbols.
        let every = if s.line {
            s.marker_every.max(pts.len().div_ceil(30)).max(1)
        } else {
            s.marker_every.max(1)
        };
        // One element per marker (a filled polygon or a hollow outline),
        // never an empty companion: SVG size is per element.
        if !filled.is_empty() {
            chart
                .draw_series(
                    pts.iter()
                        .step_by(every)
                        .map(|&p| EmptyElement::at(p) + Polygon::new(filled.clone(), fs)),
                )
                .map_err(perr)?;
        }
        if !hollow.is_empty() {
            chart
                .draw_series(
                    pts.iter()
                        .step_by(every)
                        .map(|&p| EmptyElement::at(p) + PathElement::new(hollow.clone(), ss)),
                )
                .map_err(perr)?;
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

    let (px, py) = chart.plotting_area().get_pixel_range();
    let (bx, by) = area.get_base_pixel();
    if fig.legend != Legend::Hidden && legend_items > 0 {
        let font = ("sans-serif", 14).into_font().color(&BLACK);
        let rows = legend_items as i32;
        let (x0, mut y) = match fig.legend {
            Legend::Outside => (px.end - bx + 14, py.start - by + 10),
            Legend::UpperLeft => (px.start - bx + 10, py.start - by + 14),
            Legend::LowerLeft => (px.start - bx + 10, py.end - by - 20 * rows),
            Legend::UpperRight => (px.end - bx - 260, py.start - by + 14),
            Legend::LowerRight => (px.end - bx - 260, py.end - by - 20 * rows),
            Legend::Hidden => unreachable!("hidden legends are not drawn"),
        };
        if fig.legend != Legend::Outside {
            area.draw(&Rectangle::new(
                [(x0 - 6, y - 12), (x0 + 254, y + 20 * rows - 8)],
                WHITE.mix(0.85).filled(),
            ))
            .map_err(perr)?;
        }
        for f in fig.fills.iter().filter(|f| !f.label.is_empty()) {
            area.draw(&Rectangle::new(
                [(x0 + 4, y - 6), (x0 + 20, y + 6)],
                f.color.c().filled(),
            ))
            .map_err(perr)?;
            area.draw_text(&f.label, &font, (x0 + 32, y - 8))
                .map_err(perr)?;
            y += 20;
        }
        for s in fig.series.iter().filter(|s| !s.label.is_empty()) {
            legend_glyph(area, s, x0, y)?;
            area.draw_text(&s.label, &font, (x0 + 32, y - 8))
                .map_err(perr)?;
            y += 20;
        }
    }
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
