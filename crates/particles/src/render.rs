//! Pictures of a run: still frames as SVG or PNG and an animated GIF, drawn
//! with plotters in pixel coordinates (a 2-D projection on the scene's view
//! plane). PNG and GIF text uses the shipped DejaVu Sans font, registered
//! once with plotters' ab_glyph backend.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::collide::Shape;
use crate::error::ParticleError;
use crate::scene::{Scene, View};
use crate::v3::V3;

static FONT: &[u8] = include_bytes!(concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/fonts/DejaVuSans.ttf"
));
const FONT_NAME: &str = "DejaVuSans";

fn register_font() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| {
        // The bytes are the shipped TrueType file; a failure would only drop
        // the caption, never the picture.
        let _ = plotters::style::register_font(FONT_NAME, FontStyle::Normal, FONT);
    });
}

/// Positions of all particles at one time.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Time (s).
    pub t: f64,
    /// Positions, flattened.
    pub x: Vec<f64>,
}

/// Mapping from scene coordinates to pixels.
#[derive(Debug, Clone, Copy)]
struct Camera {
    view: View,
    lo: [f64; 2],
    span: f64,
    size: (u32, u32),
}

impl Camera {
    fn project(view: View, p: V3) -> [f64; 2] {
        match view {
            View::Xy => [p[0], p[1]],
            View::Xz => [p[0], p[2]],
            View::Zy => [p[2], p[1]],
        }
    }

    fn new(scene: &Scene, frames: &[Frame]) -> Camera {
        let view = scene.spec.output.view;
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        let mut grow = |q: [f64; 2]| {
            for d in 0..2 {
                if q[d].is_finite() {
                    lo[d] = lo[d].min(q[d]);
                    hi[d] = hi[d].max(q[d]);
                }
            }
        };
        for c in scene.system.colliders() {
            match &c.shape {
                Shape::Box { min, max } => {
                    grow(Self::project(view, *min));
                    grow(Self::project(view, *max));
                }
                Shape::Sphere { center, radius } => {
                    grow(Self::project(view, crate::v3::sub(*center, [*radius; 3])));
                    grow(Self::project(view, crate::v3::add(*center, [*radius; 3])));
                }
                _ => {}
            }
        }
        for f in frames {
            for p in f.x.chunks_exact(3) {
                grow(Self::project(view, [p[0], p[1], p[2]]));
            }
        }
        if !lo[0].is_finite() {
            lo = [-1.0; 2];
            hi = [1.0; 2];
        }
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9) * 1.1;
        let mid = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
        let s = scene.spec.output.size;
        Camera {
            view,
            lo: [mid[0] - span / 2.0, mid[1] - span / 2.0],
            span,
            size: (s[0].max(16), s[1].max(16)),
        }
    }

    fn px(&self, p: V3) -> (i32, i32) {
        let q = Self::project(self.view, p);
        let (w, h) = (self.size.0 as f64, self.size.1 as f64);
        let m = w.min(h);
        let x = (q[0] - self.lo[0]) / self.span * m + (w - m) / 2.0;
        let y = h - ((q[1] - self.lo[1]) / self.span * m + (h - m) / 2.0);
        (x.round() as i32, y.round() as i32)
    }

    fn len(&self, l: f64) -> i32 {
        (l / self.span * self.size.0.min(self.size.1) as f64).round() as i32
    }
}

const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scene: &Scene,
    cam: &Camera,
    frame: &Frame,
    text: bool,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    let grey = RGBColor(150, 150, 150);
    for c in scene.system.colliders() {
        let o = c.offset(frame.t).0;
        match &c.shape {
            Shape::Plane { point, normal } => {
                // The plane's trace on the view: a line through the point,
                // normal to the projected normal.
                let n2 = Camera::project(cam.view, *normal);
                let d = [-n2[1], n2[0]];
                let big = cam.span * 4.0;
                let p = crate::v3::add(*point, o);
                let q = Camera::project(cam.view, p);
                let unproject = |a: [f64; 2]| match cam.view {
                    View::Xy => [a[0], a[1], 0.0],
                    View::Xz => [a[0], 0.0, a[1]],
                    View::Zy => [0.0, a[1], a[0]],
                };
                let a = cam.px(unproject([q[0] - big * d[0], q[1] - big * d[1]]));
                let b = cam.px(unproject([q[0] + big * d[0], q[1] + big * d[1]]));
                area.draw(&PathElement::new(vec![a, b], grey.stroke_width(2)))
                    .map_err(e)?;
            }
            Shape::Box { min, max } => {
                let a = cam.px(crate::v3::add(*min, o));
                let b = cam.px(crate::v3::add(*max, o));
                area.draw(&Rectangle::new([a, b], grey.stroke_width(2)))
                    .map_err(e)?;
            }
            Shape::Sphere { center, radius } => {
                let c0 = cam.px(crate::v3::add(*center, o));
                area.draw(&Circle::new(c0, cam.len(*radius), grey.mix(0.5).filled()))
                    .map_err(e)?;
            }
            Shape::Polyhedron { .. } => {}
        }
    }
    if let Some(s) = &scene.system.forces.4 {
        let line = RGBColor(120, 120, 200).stroke_width(1);
        for sp in &s.0 {
            let a = cam.px(crate::v3::get(&frame.x, sp.a));
            let b = cam.px(crate::v3::get(&frame.x, sp.b));
            area.draw(&PathElement::new(vec![a, b], line)).map_err(e)?;
        }
    }
    let p = scene.system.particles();
    let radius = p.radius();
    for i in 0..p.len() {
        let c = cam.px(crate::v3::get(&frame.x, i));
        let r = radius.map_or(0.0, |r| r[i]);
        let rp = cam.len(r).max(2);
        let color = if p.inv_mass()[i] == 0.0 {
            BLACK
        } else {
            PALETTE[p.kind().map_or(0, |k| k[i] as usize) % PALETTE.len()]
        };
        area.draw(&Circle::new(c, rp, color.filled())).map_err(e)?;
    }
    if text {
        let style = (FONT_NAME, 16).into_font().color(&BLACK);
        let caption = format!("{}   t = {:.2} s", scene.spec.name, frame.t);
        area.draw(&Text::new(caption, (8, 8), style)).map_err(e)?;
    }
    Ok(())
}

fn render_err(path: &std::path::Path) -> impl Fn(String) -> ParticleError + '_ {
    move |message| ParticleError::Render {
        path: path.display().to_string(),
        message,
    }
}

/// Write one frame as SVG.
pub fn svg(
    scene: &Scene,
    frames: &[Frame],
    k: usize,
    path: &std::path::Path,
) -> Result<(), ParticleError> {
    let cam = Camera::new(scene, frames);
    let area = SVGBackend::new(path, cam.size).into_drawing_area();
    draw(&area, scene, &cam, &frames[k], true).map_err(render_err(path))?;
    area.present().map_err(|e| render_err(path)(e.to_string()))
}

/// Write one frame as PNG.
pub fn png(
    scene: &Scene,
    frames: &[Frame],
    k: usize,
    path: &std::path::Path,
) -> Result<(), ParticleError> {
    register_font();
    let cam = Camera::new(scene, frames);
    let area = BitMapBackend::new(path, cam.size).into_drawing_area();
    draw(&area, scene, &cam, &frames[k], true).map_err(render_err(path))?;
    area.present().map_err(|e| render_err(path)(e.to_string()))
}

/// Write all frames as an animated GIF with `delay_ms` per frame.
pub fn gif(
    scene: &Scene,
    frames: &[Frame],
    delay_ms: u32,
    path: &std::path::Path,
) -> Result<(), ParticleError> {
    register_font();
    let cam = Camera::new(scene, frames);
    let area = BitMapBackend::gif(path, cam.size, delay_ms)
        .map_err(|e| render_err(path)(e.to_string()))?
        .into_drawing_area();
    for f in frames {
        draw(&area, scene, &cam, f, true).map_err(render_err(path))?;
        area.present()
            .map_err(|e| render_err(path)(e.to_string()))?;
    }
    Ok(())
}
