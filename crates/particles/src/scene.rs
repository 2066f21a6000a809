//! JSON scenes: particles, forces, colliders, integrator and outputs in one
//! file, validated with the JSON path of every bad value.
//!
//! Particle indices (used by springs) count the `particles` list first, then
//! each `lattices` block in order (x fastest, then y, then z), then each
//! `cloths` grid (u fastest). Unknown fields are rejected.
//!
//! ```
//! use particles::{Scene, run_scene};
//! let scene = Scene::from_json(r#"{
//!     "name": "drop", "integrator": "symplectic_euler", "dt": 0.001, "t_end": 0.5,
//!     "particles": [ { "position": [0.0, 1.0, 0.0], "mass": 1.0 } ],
//!     "forces": { "gravity": [0.0, -9.81, 0.0] },
//!     "colliders": [ { "shape": { "plane": { "point": [0, 0, 0], "normal": [0, 2, 0] } },
//!                      "restitution": 0.5 } ]
//! }"#).unwrap();
//! let out = run_scene(&scene, None).unwrap();
//! assert_eq!(out.report.steps, 500);
//! // Normals are normalised on load.
//! assert!(matches!(scene.system.colliders()[0].shape,
//!     particles::Shape::Plane { normal: [0.0, 1.0, 0.0], .. }));
//! let err = Scene::from_json(r#"{"name": "x", "integrator": "rk4", "dt": -1, "t_end": 1}"#);
//! assert_eq!(err.unwrap_err().to_string(), "scene field `dt` = -1: must be > 0 and finite");
//! ```

use serde::{Deserialize, Serialize};

use crate::collide::{Collider, Material, Shape, Side};
use crate::error::ParticleError;
use crate::force::{Drag, Field, Gravity, Magnets, Pairwise, Spring, Springs, Wind};
use crate::path::Path;
use crate::store::Particles;
use crate::system::ParticleSystem;
use crate::v3::{V3, add, norm, scale};

/// The forces a JSON scene can switch on; an absent one costs one branch.
pub type SceneForces = (
    Option<Gravity>,
    Option<Wind>,
    Option<Drag>,
    Option<Magnets>,
    Option<Springs>,
    Option<Pairwise>,
);

/// A scene file.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneSpec {
    /// Scene name (used for output file names).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Integrator id (first-order catalog or mechanical stepper).
    pub integrator: String,
    /// Step size Δt (s), > 0.
    pub dt: f64,
    /// Duration (s), ≥ 0.
    pub t_end: f64,
    /// Individual particles.
    #[serde(default)]
    pub particles: Vec<ParticleSpec>,
    /// Blocks of identical dynamic particles on a lattice.
    #[serde(default)]
    pub lattices: Vec<LatticeSpec>,
    /// Cloth sheets: particle grids joined by springs.
    #[serde(default)]
    pub cloths: Vec<ClothSpec>,
    /// Forces.
    #[serde(default)]
    pub forces: ForcesSpec,
    /// Colliders.
    #[serde(default)]
    pub colliders: Vec<ColliderSpec>,
    /// Sphere–sphere collisions among particles with a radius.
    #[serde(default)]
    pub ball_contacts: Option<BallContactSpec>,
    /// What to record and draw.
    #[serde(default)]
    pub output: OutputSpec,
}

/// One particle: dynamic (with `mass`) or kinematic (with `path`).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Initial position (m); required for a dynamic particle.
    #[serde(default)]
    pub position: Option<V3>,
    /// Initial velocity (m/s).
    #[serde(default)]
    pub velocity: V3,
    /// Mass (kg), > 0; required unless `path` is given.
    #[serde(default)]
    pub mass: Option<f64>,
    /// Prescribed path: makes the particle kinematic (infinite mass).
    #[serde(default)]
    pub path: Option<Path>,
    /// Radius (m), ≥ 0 (for contacts and colliders).
    #[serde(default)]
    pub radius: Option<f64>,
    /// Magnetic monopole charge q.
    #[serde(default)]
    pub charge: Option<f64>,
    /// Kind / colour index.
    #[serde(default)]
    pub kind: Option<u32>,
}

/// A lattice block of nx·ny·nz dynamic particles.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LatticeSpec {
    /// Position of the first particle (m).
    pub origin: V3,
    /// Particles along x, y, z.
    pub counts: [usize; 3],
    /// Spacing along x, y, z (m).
    pub spacing: V3,
    /// Mass of each (kg), > 0.
    pub mass: f64,
    /// Radius of each (m), ≥ 0.
    #[serde(default)]
    pub radius: Option<f64>,
    /// Common initial velocity (m/s).
    #[serde(default)]
    pub velocity: V3,
    /// Amplitude of a random velocity added per particle (m/s), ≥ 0.
    #[serde(default)]
    pub jitter: f64,
    /// Seed of that randomness.
    #[serde(default)]
    pub seed: u64,
    /// Kind / colour index.
    #[serde(default)]
    pub kind: Option<u32>,
}

/// A cloth: nu × nw particles at origin + i·u + j·w joined by structural
/// (and optionally shear) damped springs at their initial lengths.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClothSpec {
    /// Corner particle position (m).
    pub origin: V3,
    /// Step between neighbours along the first direction (m).
    pub u: V3,
    /// Step between neighbours along the second direction (m).
    pub w: V3,
    /// Particles along u, ≥ 2.
    pub nu: usize,
    /// Particles along w, ≥ 2.
    pub nw: usize,
    /// Mass of each particle (kg), > 0.
    pub mass: f64,
    /// Spring stiffness (N/m), ≥ 0.
    pub k: f64,
    /// Spring damping (kg/s), ≥ 0.
    #[serde(default)]
    pub kd: f64,
    /// Also add diagonal (shear) springs.
    #[serde(default = "yes")]
    pub shear: bool,
    /// Grid points [i, j] held by static kinematic particles.
    #[serde(default)]
    pub pinned: Vec<[usize; 2]>,
    /// Particle radius (m), ≥ 0, for collisions with colliders.
    #[serde(default)]
    pub radius: Option<f64>,
}

fn yes() -> bool {
    true
}

/// Forces to switch on.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForcesSpec {
    /// Gravity acceleration vector (m/s²).
    #[serde(default)]
    pub gravity: Option<V3>,
    /// Wind force fields (N).
    #[serde(default)]
    pub wind: Option<Vec<Field>>,
    /// Linear drag.
    #[serde(default)]
    pub drag: Option<DragSpec>,
    /// Magnetic monopoles among charged particles.
    #[serde(default)]
    pub magnets: Option<MagnetSpec>,
    /// Extra springs between particles (by index).
    #[serde(default)]
    pub springs: Vec<Spring>,
    /// Flock attraction / repulsion.
    #[serde(default)]
    pub flock: Option<Pairwise>,
}

/// Drag settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DragSpec {
    /// k_drag (kg/s), ≥ 0.
    pub k: f64,
    /// Air velocity fields (m/s); empty = still air.
    #[serde(default)]
    pub air: Vec<Field>,
}

/// Magnet settings.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagnetSpec {
    /// μ.
    pub mu: f64,
    /// Softening radius ε (m), > 0.
    pub softening: f64,
}

/// A collider.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColliderSpec {
    /// Geometry.
    pub shape: Shape,
    /// Which side particles stay on (default outside).
    #[serde(default)]
    pub side: Side,
    /// c_R in [0, 1].
    pub restitution: f64,
    /// μ_s ≥ 0.
    #[serde(default)]
    pub static_friction: f64,
    /// μ_k ≥ 0.
    #[serde(default)]
    pub kinetic_friction: f64,
    /// Translation path of the shape (kinematic collider).
    #[serde(default)]
    pub path: Option<Path>,
}

/// Sphere–sphere contacts.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallContactSpec {
    /// c_R in [0, 1].
    pub restitution: f64,
}

/// Which coordinate plane a picture shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum View {
    /// Horizontal x, vertical y.
    #[default]
    Xy,
    /// Horizontal x, vertical z.
    Xz,
    /// Horizontal z, vertical y.
    Zy,
}

/// Recording and pictures.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Record invariants every this many steps, ≥ 1.
    #[serde(default = "ten")]
    pub sample_every: usize,
    /// Times of still frames (SVG and PNG).
    #[serde(default)]
    pub frames: Vec<f64>,
    /// Number of evenly spaced GIF frames (0 = no GIF).
    #[serde(default)]
    pub gif_frames: usize,
    /// Projection plane.
    #[serde(default)]
    pub view: View,
    /// Picture size in pixels.
    #[serde(default = "size")]
    pub size: [u32; 2],
}

fn ten() -> usize {
    10
}
fn size() -> [u32; 2] {
    [480, 480]
}

impl Default for OutputSpec {
    fn default() -> Self {
        OutputSpec {
            sample_every: 10,
            frames: Vec::new(),
            gif_frames: 0,
            view: View::Xy,
            size: size(),
        }
    }
}

/// A validated scene: the spec and the system built from it.
#[derive(Debug, Clone)]
pub struct Scene {
    /// The file as read (normals normalised).
    pub spec: SceneSpec,
    /// The particle system.
    pub system: ParticleSystem<SceneForces>,
}

fn bad(field: String, value: impl std::fmt::Display, allowed: &'static str) -> ParticleError {
    ParticleError::OutOfRange {
        field,
        value: value.to_string(),
        allowed,
    }
}

fn check(
    ok: bool,
    field: impl FnOnce() -> String,
    value: f64,
    allowed: &'static str,
) -> Result<(), ParticleError> {
    if ok && value.is_finite() {
        Ok(())
    } else {
        Err(bad(field(), value, allowed))
    }
}

fn unit(v: V3, field: impl FnOnce() -> String) -> Result<V3, ParticleError> {
    let l = norm(v);
    if l > 0.0 && l.is_finite() {
        Ok(scale(1.0 / l, v))
    } else {
        Err(bad(field(), format!("{v:?}"), "a non-zero vector"))
    }
}

fn check_path(p: &mut Path, at: &str) -> Result<(), ParticleError> {
    if let Path::Keyframes { times, points } = p {
        if times.is_empty() || times.len() != points.len() {
            return Err(bad(
                format!("{at}.keyframes.times"),
                times.len(),
                "non-empty, one time per point",
            ));
        }
        for k in 1..times.len() {
            check(
                times[k] > times[k - 1],
                || format!("{at}.keyframes.times[{k}]"),
                times[k],
                "strictly increasing",
            )?;
        }
    }
    if let Path::Circle { e1, e2, .. } = p {
        *e1 = unit(*e1, || format!("{at}.circle.e1"))?;
        *e2 = unit(*e2, || format!("{at}.circle.e2"))?;
    }
    Ok(())
}

fn check_fields(fields: &mut [Field], at: &str) -> Result<(), ParticleError> {
    for (k, f) in fields.iter_mut().enumerate() {
        match f {
            Field::Gust { period, .. } => check(
                *period > 0.0,
                || format!("{at}[{k}].gust.period"),
                *period,
                "> 0",
            )?,
            Field::Vortex { axis, core, .. } => {
                *axis = unit(*axis, || format!("{at}[{k}].vortex.axis"))?;
                check(
                    *core > 0.0,
                    || format!("{at}[{k}].vortex.core"),
                    *core,
                    "> 0",
                )?;
            }
            Field::Uniform { .. } => {}
        }
    }
    Ok(())
}

fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    // Uniform in [-1, 1).
    (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
}

impl Scene {
    /// Parse and validate a scene from JSON text.
    pub fn from_json(text: &str) -> Result<Scene, ParticleError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let spec: SceneSpec =
            serde_path_to_error::deserialize(de).map_err(|e| ParticleError::Parse {
                path: e.path().to_string(),
                message: e.inner().to_string(),
            })?;
        Scene::from_spec(spec)
    }

    /// Read, parse and validate a scene file.
    pub fn load(path: impl AsRef<std::path::Path>) -> Result<Scene, ParticleError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| ParticleError::Io {
            action: "reading scene",
            path: path.display().to_string(),
            source,
        })?;
        Scene::from_json(&text)
    }

    /// Validate a spec and build its system.
    pub fn from_spec(mut spec: SceneSpec) -> Result<Scene, ParticleError> {
        check(spec.dt > 0.0, || "dt".into(), spec.dt, "> 0 and finite")?;
        check(
            spec.t_end >= 0.0,
            || "t_end".into(),
            spec.t_end,
            ">= 0 and finite",
        )?;
        if !crate::run::integrator_ids().contains(&spec.integrator) {
            return Err(ParticleError::UnknownIntegrator {
                id: spec.integrator.clone(),
                known: crate::run::integrator_ids().join(", "),
            });
        }
        if spec.output.sample_every == 0 {
            return Err(bad("output.sample_every".into(), 0, ">= 1"));
        }
        let mut p = Particles::new();
        for (i, ps) in spec.particles.iter_mut().enumerate() {
            let at = format!("particles[{i}]");
            let idx = if let Some(path) = &mut ps.path {
                check_path(path, &format!("{at}.path"))?;
                p.push_kinematic(path.clone())
            } else {
                let m = ps.mass.ok_or_else(|| {
                    bad(
                        format!("{at}.mass"),
                        "missing",
                        "> 0 for a dynamic particle",
                    )
                })?;
                check(
                    m > 0.0,
                    || format!("{at}.mass"),
                    m,
                    "> 0 for a dynamic particle",
                )?;
                let x = ps.position.ok_or_else(|| {
                    bad(
                        format!("{at}.position"),
                        "missing",
                        "given for a dynamic particle",
                    )
                })?;
                p.push_dynamic(m, x, ps.velocity)
            };
            if let Some(r) = ps.radius {
                check(r >= 0.0, || format!("{at}.radius"), r, ">= 0")?;
                p.set_radius(idx, r);
            }
            if let Some(q) = ps.charge {
                check(true, || format!("{at}.charge"), q, "finite")?;
                p.set_charge(idx, q);
            }
            if let Some(k) = ps.kind {
                p.set_kind(idx, k);
            }
        }
        for (b, l) in spec.lattices.iter().enumerate() {
            let at = format!("lattices[{b}]");
            check(
                l.mass > 0.0,
                || format!("{at}.mass"),
                l.mass,
                "> 0 for a dynamic particle",
            )?;
            check(l.jitter >= 0.0, || format!("{at}.jitter"), l.jitter, ">= 0")?;
            let mut rng = l.seed ^ 0x5DEE_CE66;
            for kz in 0..l.counts[2] {
                for ky in 0..l.counts[1] {
                    for kx in 0..l.counts[0] {
                        let x = [
                            l.origin[0] + kx as f64 * l.spacing[0],
                            l.origin[1] + ky as f64 * l.spacing[1],
                            l.origin[2] + kz as f64 * l.spacing[2],
                        ];
                        let j = [splitmix(&mut rng), splitmix(&mut rng), splitmix(&mut rng)];
                        let idx = p.push_dynamic(l.mass, x, add(l.velocity, scale(l.jitter, j)));
                        if let Some(r) = l.radius {
                            check(r >= 0.0, || format!("{at}.radius"), r, ">= 0")?;
                            p.set_radius(idx, r);
                        }
                        if let Some(k) = l.kind {
                            p.set_kind(idx, k);
                        }
                    }
                }
            }
        }
        let mut springs = Vec::new();
        for (c, cl) in spec.cloths.iter().enumerate() {
            let at = format!("cloths[{c}]");
            check(
                cl.mass > 0.0,
                || format!("{at}.mass"),
                cl.mass,
                "> 0 for a dynamic particle",
            )?;
            check(cl.k >= 0.0, || format!("{at}.k"), cl.k, ">= 0")?;
            check(cl.kd >= 0.0, || format!("{at}.kd"), cl.kd, ">= 0")?;
            if cl.nu < 2 || cl.nw < 2 {
                return Err(bad(
                    format!("{at}.nu"),
                    format!("{}x{}", cl.nu, cl.nw),
                    "nu >= 2 and nw >= 2",
                ));
            }
            for (k, pin) in cl.pinned.iter().enumerate() {
                if pin[0] >= cl.nu || pin[1] >= cl.nw {
                    return Err(bad(
                        format!("{at}.pinned[{k}]"),
                        format!("{pin:?}"),
                        "a grid point [i < nu, j < nw]",
                    ));
                }
            }
            let base = p.len();
            for j in 0..cl.nw {
                for i in 0..cl.nu {
                    let x = add(cl.origin, add(scale(i as f64, cl.u), scale(j as f64, cl.w)));
                    let idx = if cl.pinned.contains(&[i, j]) {
                        p.push_kinematic(Path::Static { at: x })
                    } else {
                        p.push_dynamic(cl.mass, x, [0.0; 3])
                    };
                    if let Some(r) = cl.radius {
                        check(r >= 0.0, || format!("{at}.radius"), r, ">= 0")?;
                        p.set_radius(idx, r);
                    }
                }
            }
            let id = |i: usize, j: usize| base + j * cl.nu + i;
            let mut link = |a: usize, b: usize| {
                let d = crate::v3::sub(crate::v3::get(p.x0(), a), crate::v3::get(p.x0(), b));
                springs.push(Spring {
                    a,
                    b,
                    k: cl.k,
                    kd: cl.kd,
                    rest: norm(d),
                });
            };
            for j in 0..cl.nw {
                for i in 0..cl.nu {
                    if i + 1 < cl.nu {
                        link(id(i, j), id(i + 1, j));
                    }
                    if j + 1 < cl.nw {
                        link(id(i, j), id(i, j + 1));
                    }
                    if cl.shear && i + 1 < cl.nu && j + 1 < cl.nw {
                        link(id(i, j), id(i + 1, j + 1));
                        link(id(i + 1, j), id(i, j + 1));
                    }
                }
            }
        }
        let n = p.len();
        let f = &mut spec.forces;
        for (k, s) in f.springs.iter().enumerate() {
            for (end, idx) in [("a", s.a), ("b", s.b)] {
                if idx >= n {
                    return Err(ParticleError::MissingParticle {
                        field: format!("forces.springs[{k}].{end}"),
                        index: idx,
                        count: n,
                    });
                }
            }
            if s.a == s.b {
                return Err(bad(
                    format!("forces.springs[{k}].b"),
                    s.b,
                    "a particle other than `a`",
                ));
            }
            check(s.k >= 0.0, || format!("forces.springs[{k}].k"), s.k, ">= 0")?;
            check(
                s.kd >= 0.0,
                || format!("forces.springs[{k}].kd"),
                s.kd,
                ">= 0",
            )?;
            check(
                s.rest >= 0.0,
                || format!("forces.springs[{k}].rest"),
                s.rest,
                ">= 0",
            )?;
        }
        springs.extend_from_slice(&f.springs);
        if let Some(g) = f.gravity {
            for (d, c) in g.iter().enumerate() {
                check(true, || format!("forces.gravity[{d}]"), *c, "finite")?;
            }
        }
        if let Some(w) = &mut f.wind {
            check_fields(w, "forces.wind")?;
        }
        if let Some(d) = &mut f.drag {
            check(d.k >= 0.0, || "forces.drag.k".into(), d.k, ">= 0")?;
            check_fields(&mut d.air, "forces.drag.air")?;
        }
        if let Some(m) = &f.magnets {
            check(true, || "forces.magnets.mu".into(), m.mu, "finite")?;
            check(
                m.softening > 0.0,
                || "forces.magnets.softening".into(),
                m.softening,
                "> 0",
            )?;
        }
        if let Some(fl) = &f.flock {
            check(
                fl.repulsion_length > 0.0,
                || "forces.flock.repulsion_length".into(),
                fl.repulsion_length,
                "> 0",
            )?;
            check(
                fl.attraction_length > 0.0,
                || "forces.flock.attraction_length".into(),
                fl.attraction_length,
                "> 0",
            )?;
            check(
                fl.cutoff > 0.0,
                || "forces.flock.cutoff".into(),
                fl.cutoff,
                "> 0",
            )?;
        }
        let forces: SceneForces = (
            f.gravity.map(Gravity::new),
            f.wind.clone().map(|fields| Wind { fields }),
            f.drag.clone().map(|d| Drag { k: d.k, air: d.air }),
            f.magnets
                .as_ref()
                .map(|m| Magnets::new(&p, m.mu, m.softening)),
            (!springs.is_empty()).then_some(Springs(springs)),
            f.flock,
        );
        let mut colliders = Vec::new();
        for (k, c) in spec.colliders.iter_mut().enumerate() {
            let at = format!("colliders[{k}]");
            check(
                (0.0..=1.0).contains(&c.restitution),
                || format!("{at}.restitution"),
                c.restitution,
                "in [0, 1]",
            )?;
            check(
                c.static_friction >= 0.0,
                || format!("{at}.static_friction"),
                c.static_friction,
                ">= 0",
            )?;
            check(
                c.kinetic_friction >= 0.0,
                || format!("{at}.kinetic_friction"),
                c.kinetic_friction,
                ">= 0",
            )?;
            match &mut c.shape {
                Shape::Plane { normal, .. } => {
                    *normal = unit(*normal, || format!("{at}.shape.plane.normal"))?
                }
                Shape::Sphere { radius, .. } => check(
                    *radius > 0.0,
                    || format!("{at}.shape.sphere.radius"),
                    *radius,
                    "> 0",
                )?,
                Shape::Box { min, max } => {
                    for d in 0..3 {
                        check(
                            max[d] > min[d],
                            || format!("{at}.shape.box.max[{d}]"),
                            max[d],
                            "> min on every axis",
                        )?;
                    }
                }
                Shape::Polyhedron { planes } => {
                    if planes.is_empty() {
                        return Err(bad(
                            format!("{at}.shape.polyhedron.planes"),
                            "[]",
                            "at least one plane",
                        ));
                    }
                    for (j, (_, n)) in planes.iter_mut().enumerate() {
                        *n = unit(*n, || format!("{at}.shape.polyhedron.planes[{j}][1]"))?;
                    }
                }
            }
            if let Some(path) = &mut c.path {
                check_path(path, &format!("{at}.path"))?;
            }
            colliders.push(Collider {
                shape: c.shape.clone(),
                side: c.side,
                material: Material {
                    restitution: c.restitution,
                    static_friction: c.static_friction,
                    kinetic_friction: c.kinetic_friction,
                },
                motion: c.path.clone(),
            });
        }
        let mut system = ParticleSystem::new(p, forces);
        for c in colliders {
            system = system.with_collider(c);
        }
        if let Some(b) = &spec.ball_contacts {
            check(
                (0.0..=1.0).contains(&b.restitution),
                || "ball_contacts.restitution".into(),
                b.restitution,
                "in [0, 1]",
            )?;
            system = system.with_ball_contacts(b.restitution);
        }
        Ok(Scene { spec, system })
    }

    /// A simulation of this scene with its integrator and Δt.
    pub fn simulation(&self) -> Result<crate::run::Simulation<SceneForces>, ParticleError> {
        crate::run::Simulation::new(self.system.clone(), &self.spec.integrator, self.spec.dt)
    }
}
