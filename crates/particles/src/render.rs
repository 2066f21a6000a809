//! Pictures of a run: still frames as SVG or PNG, numbered PNG sequences and
//! an animated GIF, drawn with plotters in pixel coordinates through an
//! orthographic [`Camera`] (one of the coordinate planes, or an oblique 3-D
//! view). PNG and GIF text uses the shipped DejaVu Sans font, registered
//! once with plotters' ab_glyph backend.
//!
//! What is drawn: colliders at their pose in the frame (planes as their
//! trace, or a patch in the oblique view; boxes and polyhedra as outlines of
//! their corners, edges in the oblique view; spheres as discs), the links
//! of every force that links particles ([`crate::Force::for_each_link`]),
//! then the particles back to front, balls with an outline, coloured by
//! kind, charge (with a legend) or age (emitters, with a legend); kinematic
//! particles black, inert (unborn, dead) ones not at all.

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::collide::{Collider, Frame as Pose, Shape, Side};
use crate::error::ParticleError;
use crate::force::Force;
use crate::scene::{CameraSpec, ColorBy, Scene, View};
use crate::v3::{V3, add, cross, dot, norm, scale, sub};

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
    /// Per particle, age (s) if alive or NaN if inert, for scenes with
    /// emitters; `None` otherwise.
    pub age: Option<Vec<f32>>,
}

impl Frame {
    /// The frame of a scene's state at time t (ages from the particles'
    /// birth times and inverse masses when the scene has emitters).
    pub fn capture(p: &crate::Particles, t: f64, x: &[f64]) -> Frame {
        let age = p.birth().map(|b| {
            (0..p.len())
                .map(|i| {
                    let kinematic = p.kinematic().iter().any(|(k, _)| *k == i);
                    if p.inv_mass_of(i) > 0.0 || kinematic {
                        (t - b.get(i)) as f32
                    } else {
                        f32::NAN
                    }
                })
                .collect()
        });
        Frame {
            t,
            x: x.to_vec(),
            age,
        }
    }
}

/// An orthographic camera: screen right R, screen up U, and B = R × U
/// pointing at the viewer; a point p is drawn at (R·p, U·p), nearer points
/// (larger B·p) over farther ones.
///
/// ```
/// use particles::render::Camera;
/// use particles::scene::{CameraSpec, View};
/// let c = Camera::fit(View::Xy, CameraSpec::default(), (100, 100), [[0.0; 3], [1.0, 1.0, 0.0]]);
/// let (a, b) = (c.px([0.0; 3]), c.px([1.0, 1.0, 0.0]));
/// assert!(b.0 > a.0 && b.1 < a.1); // right and up (pixel rows grow down)
/// ```
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    right: V3,
    up: V3,
    back: V3,
    lo: [f64; 2],
    span: f64,
    size: (u32, u32),
}

/// Pixels kept free at the top of a picture for the caption and legend.
pub const BAND: u32 = 28;

impl Camera {
    /// The axes of a view.
    pub fn axes(view: View, cam: CameraSpec) -> (V3, V3) {
        match view {
            View::Xy => ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]),
            View::Xz => ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            View::Zy => ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]),
            View::Oblique => {
                let (y, p) = (cam.yaw.to_radians(), cam.pitch.to_radians());
                let back = [y.sin() * p.cos(), p.sin(), y.cos() * p.cos()];
                let right = [y.cos(), 0.0, -y.sin()];
                (right, cross(back, right))
            }
        }
    }

    /// A camera of `size` pixels that shows all `points` with a 5 % margin.
    pub fn fit(
        view: View,
        cam: CameraSpec,
        size: (u32, u32),
        points: impl IntoIterator<Item = V3>,
    ) -> Camera {
        let (right, up) = Self::axes(view, cam);
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for p in points {
            let q = [dot(right, p), dot(up, p)];
            for d in 0..2 {
                if q[d].is_finite() {
                    lo[d] = lo[d].min(q[d]);
                    hi[d] = hi[d].max(q[d]);
                }
            }
        }
        if !lo[0].is_finite() || !lo[1].is_finite() {
            lo = [-1.0; 2];
            hi = [1.0; 2];
        }
        let span = (hi[0] - lo[0]).max(hi[1] - lo[1]).max(1e-9) * 1.1;
        let mid = [(lo[0] + hi[0]) / 2.0, (lo[1] + hi[1]) / 2.0];
        Camera {
            right,
            up,
            back: cross(right, up),
            lo: [mid[0] - span / 2.0, mid[1] - span / 2.0],
            span,
            size: (size.0.max(16), size.1.max(16)),
        }
    }

    /// The drawing area below the caption band (pixels).
    fn area(&self) -> (f64, f64) {
        let (w, h) = (self.size.0 as f64, self.size.1 as f64);
        (w, (h - BAND as f64).max(8.0))
    }

    /// Pixel position of p.
    pub fn px(&self, p: V3) -> (i32, i32) {
        let q = [dot(self.right, p), dot(self.up, p)];
        let (w, h) = self.area();
        let m = w.min(h);
        let x = (q[0] - self.lo[0]) / self.span * m + (w - m) / 2.0;
        let y = BAND as f64 + h - ((q[1] - self.lo[1]) / self.span * m + (h - m) / 2.0);
        (x.round() as i32, y.round() as i32)
    }

    /// Distance towards the viewer (larger is nearer).
    pub fn depth(&self, p: V3) -> f64 {
        dot(self.back, p)
    }

    /// Pixels of a length l.
    pub fn len(&self, l: f64) -> i32 {
        let (w, h) = self.area();
        (l / self.span * w.min(h)).round() as i32
    }

    /// World length of the picture's shorter side.
    pub fn span(&self) -> f64 {
        self.span
    }

    /// Picture size in pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// `true` for the oblique (3-D) view.
    fn is_3d(&self) -> bool {
        self.back.iter().filter(|c| c.abs() > 1e-12).count() > 1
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
const POSITIVE: RGBColor = RGBColor(214, 39, 40);
const NEGATIVE: RGBColor = RGBColor(31, 119, 180);
const NEUTRAL: RGBColor = RGBColor(150, 150, 150);
const GREY: RGBColor = RGBColor(150, 150, 150);

/// Age colour: yellow at birth, through orange, to dark red at the end of
/// life (s ∈ [0, 1]).
fn age_color(s: f64) -> RGBColor {
    let s = s.clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64, u: f64| (a + (b - a) * u).round() as u8;
    if s < 0.5 {
        let u = 2.0 * s;
        RGBColor(
            lerp(255.0, 240.0, u),
            lerp(225.0, 110.0, u),
            lerp(60.0, 20.0, u),
        )
    } else {
        let u = 2.0 * s - 1.0;
        RGBColor(
            lerp(240.0, 110.0, u),
            lerp(110.0, 15.0, u),
            lerp(20.0, 15.0, u),
        )
    }
}

fn darker(c: RGBColor) -> RGBColor {
    RGBColor(
        (c.0 as f64 * 0.55) as u8,
        (c.1 as f64 * 0.55) as u8,
        (c.2 as f64 * 0.55) as u8,
    )
}

/// A collider's outline: corners (shape coordinates) and the edges between
/// corners that share two faces; computed once per picture.
struct Outline {
    vertices: Vec<V3>,
    edges: Vec<(usize, usize)>,
}

fn outline(c: &Collider) -> Outline {
    let vertices = c.shape.vertices();
    let planes: Vec<(V3, V3)> = match &c.shape {
        Shape::Box { min, max } => (0..6)
            .map(|f| {
                let k = f / 2;
                let mut n = [0.0; 3];
                n[k] = if f % 2 == 0 { -1.0 } else { 1.0 };
                (if f % 2 == 0 { *min } else { *max }, n)
            })
            .collect(),
        Shape::Polyhedron { planes } => planes.clone(),
        _ => Vec::new(),
    };
    let on = |v: V3| -> Vec<usize> {
        (0..planes.len())
            .filter(|&k| dot(sub(v, planes[k].0), planes[k].1).abs() < 1e-9)
            .collect()
    };
    let faces: Vec<Vec<usize>> = vertices.iter().map(|v| on(*v)).collect();
    let mut edges = Vec::new();
    for a in 0..vertices.len() {
        for b in a + 1..vertices.len() {
            if faces[a].iter().filter(|f| faces[b].contains(f)).count() >= 2 {
                edges.push((a, b));
            }
        }
    }
    Outline { vertices, edges }
}

/// Convex hull of pixel points (monotone chain), counter-clockwise.
fn hull(mut pts: Vec<(i32, i32)>) -> Vec<(i32, i32)> {
    pts.sort();
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross2 = |o: (i32, i32), a: (i32, i32), b: (i32, i32)| {
        (a.0 - o.0) as i64 * (b.1 - o.1) as i64 - (a.1 - o.1) as i64 * (b.0 - o.0) as i64
    };
    let mut lower: Vec<(i32, i32)> = Vec::new();
    for &p in &pts {
        while lower.len() >= 2 && cross2(lower[lower.len() - 2], lower[lower.len() - 1], p) <= 0 {
            lower.pop();
        }
        lower.push(p);
    }
    let mut upper: Vec<(i32, i32)> = Vec::new();
    for &p in pts.iter().rev() {
        while upper.len() >= 2 && cross2(upper[upper.len() - 2], upper[upper.len() - 1], p) <= 0 {
            upper.pop();
        }
        upper.push(p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Draw one collider at its pose.
pub fn draw_collider<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    cam: &Camera,
    c: &Collider,
    pose: &Pose,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let line = GREY.stroke_width(2);
    match &c.shape {
        Shape::Plane { point, normal } => {
            let p = pose.to_world(*point);
            let n = pose.dir_to_world(*normal);
            // Two directions in the plane: the screen's projection of it.
            let t1 = {
                let a = cross(n, cam.back);
                if norm(a) > 1e-9 {
                    scale(1.0 / norm(a), a)
                } else {
                    cam.right
                }
            };
            let big = cam.span * 4.0;
            if cam.is_3d() {
                let t2 = cross(n, t1);
                let h = 0.6 * cam.span;
                let corners: Vec<(i32, i32)> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .iter()
                    .map(|(a, b)| cam.px(add(p, add(scale(a * h, t1), scale(b * h, t2)))))
                    .collect();
                area.draw(&Polygon::new(corners.clone(), GREY.mix(0.15).filled()))
                    .map_err(e)?;
                let mut closed = corners;
                closed.push(closed[0]);
                area.draw(&PathElement::new(closed, GREY.stroke_width(1)))
                    .map_err(e)?;
            } else if norm(cross(n, cam.back)) > 1e-9 {
                let a = cam.px(add(p, scale(-big, t1)));
                let b = cam.px(add(p, scale(big, t1)));
                area.draw(&PathElement::new(vec![a, b], line)).map_err(e)?;
            }
        }
        Shape::Sphere { center, radius } => {
            let c0 = cam.px(pose.to_world(*center));
            let fill = if c.side == Side::Inside {
                WHITE.mix(0.0)
            } else {
                GREY.mix(0.5)
            };
            area.draw(&Circle::new(c0, cam.len(*radius), fill.filled()))
                .map_err(e)?;
            area.draw(&Circle::new(c0, cam.len(*radius), GREY.stroke_width(1)))
                .map_err(e)?;
        }
        Shape::Box { .. } | Shape::Polyhedron { .. } => {
            let o = outline(c);
            let px: Vec<(i32, i32)> = o
                .vertices
                .iter()
                .map(|v| cam.px(pose.to_world(*v)))
                .collect();
            if px.is_empty() {
                return Ok(());
            }
            let shape = hull(px.clone());
            if c.side == Side::Outside {
                area.draw(&Polygon::new(shape.clone(), GREY.mix(0.35).filled()))
                    .map_err(e)?;
            }
            if cam.is_3d() {
                for (a, b) in &o.edges {
                    area.draw(&PathElement::new(
                        vec![px[*a], px[*b]],
                        GREY.stroke_width(1),
                    ))
                    .map_err(e)?;
                }
            } else {
                let mut closed = shape;
                closed.push(closed[0]);
                area.draw(&PathElement::new(closed, line)).map_err(e)?;
            }
        }
    }
    Ok(())
}

/// How a scene's particles are coloured.
fn color_mode(scene: &Scene) -> ColorBy {
    match scene.spec.output.color {
        ColorBy::Auto if scene.system.particles().charge().is_some() => ColorBy::Charge,
        ColorBy::Auto if !scene.emitters.is_empty() => ColorBy::Age,
        ColorBy::Auto => ColorBy::Kind,
        c => c,
    }
}

fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scene: &Scene,
    mode: ColorBy,
    text: bool,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let (w, _) = area.dim_in_pixel();
    let style = (FONT_NAME, 13).into_font().color(&BLACK);
    let y = (BAND / 2) as i32;
    match mode {
        ColorBy::Charge => {
            let q = scene.system.particles().charge();
            let has = |f: fn(f64) -> bool| q.is_some_and(|q| q.iter().any(f));
            let items: Vec<(RGBColor, &str)> = [
                (POSITIVE, "+ charge", has(|q| q > 0.0)),
                (NEGATIVE, "− charge", has(|q| q < 0.0)),
                (NEUTRAL, "no charge", has(|q| q == 0.0)),
            ]
            .into_iter()
            .filter(|i| i.2)
            .map(|i| (i.0, i.1))
            .collect();
            let mut x = w as i32 - 8 - 82 * items.len() as i32;
            for (c, label) in items {
                area.draw(&Circle::new((x + 6, y), 5, c.filled()))
                    .map_err(e)?;
                area.draw(&Circle::new((x + 6, y), 5, darker(c).stroke_width(1)))
                    .map_err(e)?;
                if text {
                    area.draw(&Text::new(label, (x + 15, y - 7), style.clone()))
                        .map_err(e)?;
                }
                x += 82;
            }
        }
        ColorBy::Age => {
            let life = scene
                .emitters
                .iter()
                .map(|e| e.spec.lifetime)
                .fold(0.0, f64::max);
            let (bw, bx) = (90, w as i32 - 200);
            for k in 0..bw {
                let c = age_color(k as f64 / (bw - 1) as f64);
                area.draw(&Rectangle::new(
                    [(bx + k, y - 5), (bx + k + 1, y + 5)],
                    c.filled(),
                ))
                .map_err(e)?;
            }
            if text {
                area.draw(&Text::new(
                    format!("age 0 … {life:.1} s"),
                    (bx + bw + 6, y - 7),
                    style,
                ))
                .map_err(e)?;
            }
        }
        _ => {}
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scene: &Scene,
    cam: &Camera,
    frame: &Frame,
    text: bool,
) -> Result<(), String> {
    let e = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    area.fill(&WHITE).map_err(e)?;
    for c in scene.system.colliders() {
        draw_collider(area, cam, c, &c.frame(frame.t))?;
    }
    let p = scene.system.particles();
    let alive = |i: usize| frame.age.as_ref().is_none_or(|a| !a[i].is_nan());
    let pos = |i: usize| crate::v3::get(&frame.x, i);
    let link = RGBColor(120, 120, 200).stroke_width(1);
    let mut err = Ok(());
    scene.system.forces.for_each_link(&mut |a, b| {
        if err.is_ok() && alive(a) && alive(b) {
            err = area
                .draw(&PathElement::new(
                    vec![cam.px(pos(a)), cam.px(pos(b))],
                    link,
                ))
                .map_err(|x| x.to_string());
        }
    });
    err?;
    let mode = color_mode(scene);
    let kinematic: std::collections::HashSet<usize> =
        p.kinematic().iter().map(|(i, _)| *i).collect();
    let mut order: Vec<usize> = (0..p.len()).filter(|&i| alive(i)).collect();
    if cam.is_3d() {
        order.sort_by(|&a, &b| cam.depth(pos(a)).total_cmp(&cam.depth(pos(b))));
    }
    let life = scene
        .emitters
        .iter()
        .map(|e| e.spec.lifetime)
        .fold(0.0, f64::max);
    for i in order {
        // Inert particles that are not emitter-managed (none today) and
        // dead ones are skipped by `alive`; a kinematic particle is black.
        let c = cam.px(pos(i));
        let r = p.radius_of(i);
        let rp = cam.len(r).max(2);
        let color = if kinematic.contains(&i) {
            BLACK
        } else if p.inv_mass_of(i) == 0.0 && frame.age.is_none() {
            GREY
        } else {
            match mode {
                ColorBy::Charge => {
                    let q = p.charge().map_or(0.0, |q| q.get(i));
                    if q > 0.0 {
                        POSITIVE
                    } else if q < 0.0 {
                        NEGATIVE
                    } else {
                        NEUTRAL
                    }
                }
                ColorBy::Age => {
                    let age = frame.age.as_ref().map_or(0.0, |a| a[i] as f64);
                    age_color(if life > 0.0 { age / life } else { 0.0 })
                }
                _ => PALETTE[p.kind().map_or(0, |k| k.get(i) as usize) % PALETTE.len()],
            }
        };
        area.draw(&Circle::new(c, rp, color.filled())).map_err(e)?;
        if r > 0.0 {
            area.draw(&Circle::new(c, rp, darker(color).stroke_width(1)))
                .map_err(e)?;
        }
    }
    legend(area, scene, mode, text)?;
    if text {
        let style = (FONT_NAME, 16).into_font().color(&BLACK);
        let caption = format!("{}   t = {:.2} s", scene.spec.name, frame.t);
        area.draw(&Text::new(caption, (8, 6), style)).map_err(e)?;
    }
    Ok(())
}

/// The camera shared by every frame of a run: it shows the colliders'
/// corners and spheres and every particle of every frame.
pub fn camera(scene: &Scene, frames: &[Frame]) -> Camera {
    let o = &scene.spec.output;
    let mut pts: Vec<V3> = Vec::new();
    for c in scene.system.colliders() {
        let pose = c.frame(frames.first().map_or(0.0, |f| f.t));
        match &c.shape {
            Shape::Sphere { center, radius } => {
                let c0 = pose.to_world(*center);
                for d in 0..3 {
                    let mut off = [0.0; 3];
                    off[d] = *radius;
                    pts.push(add(c0, off));
                    pts.push(sub(c0, off));
                }
            }
            Shape::Plane { point, .. } => pts.push(pose.to_world(*point)),
            s => pts.extend(s.vertices().into_iter().map(|v| pose.to_world(v))),
        }
    }
    for f in frames {
        for (i, p) in f.x.chunks_exact(3).enumerate() {
            if f.age.as_ref().is_none_or(|a| !a[i].is_nan()) {
                pts.push([p[0], p[1], p[2]]);
            }
        }
    }
    Camera::fit(o.view, o.camera, (o.size[0], o.size[1]), pts)
}

fn render_err(path: &std::path::Path) -> impl Fn(String) -> ParticleError + '_ {
    move |message| ParticleError::Render {
        path: path.display().to_string(),
        message,
    }
}

/// Write one frame as SVG with camera `cam`.
pub fn svg(
    scene: &Scene,
    cam: &Camera,
    frame: &Frame,
    path: &std::path::Path,
) -> Result<(), ParticleError> {
    let area = SVGBackend::new(path, cam.size).into_drawing_area();
    draw(&area, scene, cam, frame, true).map_err(render_err(path))?;
    area.present().map_err(|e| render_err(path)(e.to_string()))
}

/// Write one frame as PNG with camera `cam`.
pub fn png(
    scene: &Scene,
    cam: &Camera,
    frame: &Frame,
    path: &std::path::Path,
) -> Result<(), ParticleError> {
    register_font();
    let area = BitMapBackend::new(path, cam.size).into_drawing_area();
    draw(&area, scene, cam, frame, true).map_err(render_err(path))?;
    area.present().map_err(|e| render_err(path)(e.to_string()))
}

/// Write frames as an animated GIF with `delay_ms` per frame.
pub fn gif(
    scene: &Scene,
    cam: &Camera,
    frames: &[Frame],
    delay_ms: u32,
    path: &std::path::Path,
) -> Result<(), ParticleError> {
    register_font();
    let area = BitMapBackend::gif(path, cam.size, delay_ms)
        .map_err(|e| render_err(path)(e.to_string()))?
        .into_drawing_area();
    for f in frames {
        draw(&area, scene, cam, f, true).map_err(render_err(path))?;
        area.present()
            .map_err(|e| render_err(path)(e.to_string()))?;
    }
    Ok(())
}
