//! JSON scenes: particles, forces, colliders, integrator and outputs in one
//! file, validated with the JSON path of every bad value. Every field, its
//! unit, its range and its default is listed in `crates/particles/SCENES.md`
//! (a test checks that page against this parser).
//!
//! Particle indices (used by springs) count the `particles` list first, then
//! each `lattices` block in order (x fastest, then y, then z), then each
//! `cloths` grid (u fastest), then each emitter's pool. Unknown fields are
//! rejected. Forces are named by their key in [`crate::force::registry`]
//! and summed in registry order, cloth springs last.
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

mod spec;

pub use spec::{
    BallContactSpec, CameraSpec, ClothSpec, ColliderSpec, ColorBy, LatticeSpec, OutputSpec,
    ParticleSpec, SceneSpec, TrajectoryFormat, TrajectorySpec, View,
};

use crate::collide::{Collider, Material, Shape, Side};
use crate::emitter::Emitter;
use crate::error::ParticleError;
use crate::force::{BuildCtx, ForceList, Sheet, registry};
use crate::path::Path;
use crate::run::Simulation;
use crate::store::{MAX_PARTICLES, Particles};
use crate::system::ParticleSystem;
use crate::v3::{add, scale};
use crate::validate::{
    FINITE, MAX_DAMPING_RATIO, MAX_STIFFNESS_RATIO, bad, check, check_path, check_v3, unit,
};

/// The forces of a scene: an open list built from the registry.
pub type SceneForces = ForceList;

/// A validated scene: the spec, the system built from it and its emitters.
#[derive(Debug)]
pub struct Scene {
    /// The file as read (normals normalised).
    pub spec: SceneSpec,
    /// The particle system.
    pub system: ParticleSystem<SceneForces>,
    /// The emitters (their pools are in the system's particles).
    pub emitters: Vec<Emitter>,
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

/// Bytes a particle needs at least while a scene runs (its initial state,
/// the run's state, the per-DOF inverse mass of generic steppers and a
/// stepper's workspace); the memory check compares count × this with the
/// memory the system reports available.
pub const BYTES_PER_PARTICLE: u64 = 192;

/// Memory available to this process (Linux: `MemAvailable` of
/// /proc/meminfo), if known.
pub fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kb.checked_mul(1024)
}

/// Check a particle count before anything is allocated.
fn check_count(count: u128, field: String) -> Result<(), ParticleError> {
    if count > MAX_PARTICLES as u128 {
        return Err(ParticleError::TooManyParticles {
            field,
            count,
            limit: MAX_PARTICLES as u128,
            reason: "particle indices are 32-bit",
        });
    }
    if let Some(mem) = available_memory() {
        let limit = (mem / BYTES_PER_PARTICLE) as u128;
        if count > limit {
            return Err(ParticleError::TooManyParticles {
                field,
                count,
                limit,
                reason: "memory available, at 192 bytes per particle",
            });
        }
    }
    Ok(())
}

/// Friction of a collider or ball-contact spec: an absent μ_s equals μ_k.
fn material(
    restitution: f64,
    static_friction: Option<f64>,
    kinetic_friction: f64,
    at: &str,
) -> Result<Material, ParticleError> {
    let m = Material {
        restitution,
        static_friction: static_friction.unwrap_or(kinetic_friction),
        kinetic_friction,
    };
    m.validate(at)?;
    Ok(m)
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
        check_output(&spec.output, spec.t_end)?;
        for (name, b) in [
            ("guard.energy", spec.guard.energy),
            ("guard.stretch", spec.guard.stretch),
        ] {
            if let Some(b) = b {
                check(b > 0.0, || name.into(), b, "> 0")?;
            }
        }
        // Count every particle before allocating any.
        let mut total: u128 = spec.particles.len() as u128;
        for (b, l) in spec.lattices.iter().enumerate() {
            let c = l
                .counts
                .iter()
                .fold(1u128, |a, &c| a.saturating_mul(c as u128));
            check_count(c, format!("lattices[{b}].counts"))?;
            total = total.saturating_add(c);
        }
        for (c, cl) in spec.cloths.iter().enumerate() {
            let n = (cl.nu as u128).saturating_mul(cl.nw as u128);
            check_count(n, format!("cloths[{c}].nu"))?;
            total = total.saturating_add(n);
        }
        for (k, e) in spec.emitters.iter_mut().enumerate() {
            check_emitter(e, &format!("emitters[{k}]"))?;
            total = total.saturating_add(e.pool() as u128);
        }
        check_count(total, "particles".into())?;

        let mut p = Particles::new();
        p.try_reserve(total as usize, "particles")?;
        for (i, ps) in spec.particles.iter_mut().enumerate() {
            let at = format!("particles[{i}]");
            check_v3(ps.velocity, || format!("{at}.velocity"))?;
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
                check_v3(x, || format!("{at}.position"))?;
                p.push_dynamic(m, x, ps.velocity)
            };
            if let Some(r) = ps.radius {
                check(r >= 0.0, || format!("{at}.radius"), r, ">= 0")?;
                p.set_radius(idx, r);
            }
            if let Some(q) = ps.charge {
                check(true, || format!("{at}.charge"), q, FINITE)?;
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
            check_v3(l.origin, || format!("{at}.origin"))?;
            check_v3(l.spacing, || format!("{at}.spacing"))?;
            check_v3(l.velocity, || format!("{at}.velocity"))?;
            if let Some(r) = l.radius {
                check(r >= 0.0, || format!("{at}.radius"), r, ">= 0")?;
            }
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
                            p.set_radius(idx, r);
                        }
                        if let Some(k) = l.kind {
                            p.set_kind(idx, k);
                        }
                    }
                }
            }
        }
        let mut sheets = Vec::new();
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
            check(
                spec.dt * spec.dt * cl.k / cl.mass <= MAX_STIFFNESS_RATIO,
                || format!("{at}.k"),
                cl.k,
                "<= 1e4 mass/dt^2 (dt^2 k/m <= 1e4)",
            )?;
            check(
                spec.dt * cl.kd / cl.mass <= MAX_DAMPING_RATIO,
                || format!("{at}.kd"),
                cl.kd,
                "<= 1e6 mass/dt (dt kd/m <= 1e6)",
            )?;
            check_v3(cl.origin, || format!("{at}.origin"))?;
            unit(cl.u, || format!("{at}.u"))?;
            unit(cl.w, || format!("{at}.w"))?;
            check_v3(cl.u, || format!("{at}.u"))?;
            check_v3(cl.w, || format!("{at}.w"))?;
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
            if let Some(r) = cl.radius {
                check(r >= 0.0, || format!("{at}.radius"), r, ">= 0")?;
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
                        p.set_radius(idx, r);
                    }
                }
            }
            sheets.push(Sheet::new(
                base, cl.nu, cl.nw, cl.u, cl.w, cl.shear, cl.k, cl.kd,
            ));
        }
        let emitters: Vec<Emitter> = spec
            .emitters
            .iter()
            .map(|e| Emitter::new(e.clone(), &mut p))
            .collect();
        if !emitters.is_empty() {
            p.make_mutable();
        }

        // Forces, in registry order; unknown keys are errors.
        let reg = registry();
        for key in spec.forces.keys() {
            if !reg.iter().any(|e| e.key == key) {
                return Err(ParticleError::Parse {
                    path: format!("forces.{key}"),
                    message: format!(
                        "unknown force `{key}`, expected one of {}",
                        reg.iter().map(|e| e.key).collect::<Vec<_>>().join(", ")
                    ),
                });
            }
        }
        let mut forces = ForceList::default();
        for entry in reg {
            if let Some(value) = spec.forces.get(entry.key) {
                let ctx = BuildCtx {
                    particles: &p,
                    dt: spec.dt,
                    at: format!("forces.{}", entry.key),
                };
                forces.0.push((entry.build)(value, &ctx)?);
            }
        }
        for s in sheets {
            forces.0.push(Box::new(s));
        }

        let max_r = p.max_radius();
        let mut colliders = Vec::new();
        for (k, c) in spec.colliders.iter_mut().enumerate() {
            let at = format!("colliders[{k}]");
            let m = material(c.restitution, c.static_friction, c.kinetic_friction, &at)?;
            check_shape(&mut c.shape, c.side, max_r, &at)?;
            if let Some(path) = &mut c.path {
                check_path(path, &format!("{at}.path"))?;
            }
            let mut col = Collider::new(c.shape.clone(), c.side, m);
            col.motion = c.path.clone();
            if let Some(s) = &c.spin {
                check_v3(s.pivot, || format!("{at}.spin.pivot"))?;
                check_v3(s.omega, || format!("{at}.spin.omega"))?;
                col.spin = Some(*s);
            }
            colliders.push(col);
        }
        let mut system = ParticleSystem::new(p, forces);
        for c in colliders {
            system = system.with_collider(c);
        }
        if let Some(b) = &spec.ball_contacts {
            let m = material(
                b.restitution,
                b.static_friction,
                b.kinetic_friction,
                "ball_contacts",
            )?;
            system = system.with_ball_material(m);
        }
        Ok(Scene {
            spec,
            system,
            emitters,
        })
    }

    /// A fresh simulation of this scene (its system built again from the
    /// spec, so the scene stays as it is and can be run again).
    pub fn simulation(&self) -> Result<Simulation<SceneForces>, ParticleError> {
        Scene::from_spec(self.spec.clone())?.into_simulation()
    }

    /// A simulation that takes over this scene's system: nothing is copied
    /// (the initial state becomes the run's state).
    pub fn into_simulation(self) -> Result<Simulation<SceneForces>, ParticleError> {
        Ok(
            Simulation::new(self.system, &self.spec.integrator, self.spec.dt)?
                .with_guard(self.spec.guard)
                .with_emitters(self.emitters),
        )
    }
}

fn check_output(o: &OutputSpec, t_end: f64) -> Result<(), ParticleError> {
    if o.sample_every == 0 {
        return Err(bad("output.sample_every", 0, ">= 1"));
    }
    let _ = t_end;
    for (k, t) in o.frames.iter().enumerate() {
        // A time past t_end is drawn at the end (a shortened run keeps
        // its frame list).
        check(*t >= 0.0, || format!("output.frames[{k}]"), *t, ">= 0")?;
    }
    for (d, s) in o.size.iter().enumerate() {
        if !(16..=4096).contains(s) {
            return Err(bad(format!("output.size[{d}]"), s, "in [16, 4096]"));
        }
    }
    if o.gif_frames > 10_000 {
        return Err(bad("output.gif_frames", o.gif_frames, "<= 10000"));
    }
    if o.sequence > 100_000 {
        return Err(bad("output.sequence", o.sequence, "<= 100000"));
    }
    if let Some(tr) = &o.trajectory
        && !(1..=100_000).contains(&tr.frames)
    {
        return Err(bad("output.trajectory.frames", tr.frames, "in [1, 100000]"));
    }
    check(true, || "output.camera.yaw".into(), o.camera.yaw, FINITE)?;
    check(
        o.camera.pitch.abs() <= 90.0,
        || "output.camera.pitch".into(),
        o.camera.pitch,
        "in [-90, 90]",
    )
}

fn check_emitter(e: &mut crate::emitter::EmitterSpec, at: &str) -> Result<(), ParticleError> {
    check_v3(e.position, || format!("{at}.position"))?;
    e.direction = unit(e.direction, || format!("{at}.direction"))?;
    check(
        (0.0..=std::f64::consts::PI).contains(&e.spread),
        || format!("{at}.spread"),
        e.spread,
        "in [0, pi]",
    )?;
    check(e.speed >= 0.0, || format!("{at}.speed"), e.speed, ">= 0")?;
    check(
        (0.0..=1.0).contains(&e.speed_jitter),
        || format!("{at}.speed_jitter"),
        e.speed_jitter,
        "in [0, 1]",
    )?;
    check(e.rate > 0.0, || format!("{at}.rate"), e.rate, "> 0")?;
    check(
        e.lifetime > 0.0,
        || format!("{at}.lifetime"),
        e.lifetime,
        "> 0",
    )?;
    check(e.mass > 0.0, || format!("{at}.mass"), e.mass, "> 0")?;
    check(e.start >= 0.0, || format!("{at}.start"), e.start, ">= 0")?;
    if let Some(s) = e.stop {
        check(s >= e.start, || format!("{at}.stop"), s, ">= start")?;
    }
    if let Some(r) = e.radius {
        check(r >= 0.0, || format!("{at}.radius"), r, ">= 0")?;
    }
    // The pool is ⌈rate·lifetime⌉ + 1 particles.
    check_count(
        if e.pool().is_finite() {
            e.pool() as u128
        } else {
            u128::MAX
        },
        format!("{at}.rate"),
    )
}

/// Validate a shape (normalising normals); a container must be able to hold
/// the largest particle.
fn check_shape(shape: &mut Shape, side: Side, max_r: f64, at: &str) -> Result<(), ParticleError> {
    match shape {
        Shape::Plane { normal, point } => {
            check_v3(*point, || format!("{at}.shape.plane.point"))?;
            *normal = unit(*normal, || format!("{at}.shape.plane.normal"))?;
        }
        Shape::Sphere { radius, center } => {
            check_v3(*center, || format!("{at}.shape.sphere.center"))?;
            check(
                *radius > 0.0,
                || format!("{at}.shape.sphere.radius"),
                *radius,
                "> 0",
            )?;
            if side == Side::Inside {
                check(
                    max_r < *radius,
                    || format!("{at}.shape.sphere.radius"),
                    *radius,
                    "> the largest particle radius (a container must hold its particles)",
                )?;
            }
        }
        Shape::Box { min, max } => {
            check_v3(*min, || format!("{at}.shape.box.min"))?;
            check_v3(*max, || format!("{at}.shape.box.max"))?;
            for d in 0..3 {
                check(
                    max[d] > min[d],
                    || format!("{at}.shape.box.max[{d}]"),
                    max[d],
                    "> min on every axis",
                )?;
                if side == Side::Inside {
                    check(
                        max[d] - min[d] > 2.0 * max_r,
                        || format!("{at}.shape.box.max[{d}]"),
                        max[d],
                        "> min + 2 × the largest particle radius (a container must hold its particles)",
                    )?;
                }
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
            for (j, (q, n)) in planes.iter_mut().enumerate() {
                check_v3(*q, || format!("{at}.shape.polyhedron.planes[{j}][0]"))?;
                *n = unit(*n, || format!("{at}.shape.polyhedron.planes[{j}][1]"))?;
            }
        }
    }
    Ok(())
}
