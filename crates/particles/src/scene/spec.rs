//! The scene file's types (`SCENES.md` documents every field; a test checks
//! the two against each other).

use serde::{Deserialize, Serialize};

use crate::collide::{Shape, Side, Spin};
use crate::emitter::EmitterSpec;
use crate::path::Path;
use crate::run::Guard;
use crate::v3::V3;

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
    /// Emitters: particles born at a rate, living for a lifetime.
    #[serde(default)]
    pub emitters: Vec<EmitterSpec>,
    /// Forces by registry key ([`crate::force::registry`]), e.g.
    /// `{ "gravity": [0, -9.81, 0], "drag": { "k": 0.1 } }`.
    #[serde(default)]
    pub forces: serde_json::Map<String, serde_json::Value>,
    /// Colliders.
    #[serde(default)]
    pub colliders: Vec<ColliderSpec>,
    /// Sphere–sphere collisions among particles with a radius.
    #[serde(default)]
    pub ball_contacts: Option<BallContactSpec>,
    /// Opt-in guard ending the run at the first step past a bound.
    #[serde(default)]
    pub guard: Guard,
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
/// (and optionally shear) damped springs at their initial lengths, all with
/// the same k and k_d ([`crate::Sheet`], nothing stored per spring).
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
    /// μ_s ≥ μ_k; absent = μ_k (static equals kinetic).
    #[serde(default)]
    pub static_friction: Option<f64>,
    /// μ_k ≥ 0.
    #[serde(default)]
    pub kinetic_friction: f64,
    /// Translation path of the shape (kinematic collider).
    #[serde(default)]
    pub path: Option<Path>,
    /// Constant rotation of the shape about a pivot.
    #[serde(default)]
    pub spin: Option<Spin>,
}

/// Sphere–sphere contacts.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BallContactSpec {
    /// c_R in [0, 1].
    pub restitution: f64,
    /// μ_s ≥ μ_k; absent = μ_k.
    #[serde(default)]
    pub static_friction: Option<f64>,
    /// μ_k ≥ 0.
    #[serde(default)]
    pub kinetic_friction: f64,
}

/// Which projection a picture shows.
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
    /// An orthographic 3-D view from the direction set by `output.camera`
    /// (yaw about y, then pitch down), y up.
    Oblique,
}

/// Direction of the oblique camera (degrees).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Turn about the vertical y axis (degrees), finite.
    #[serde(default = "yaw")]
    pub yaw: f64,
    /// Look down by this much (degrees), in [−90, 90].
    #[serde(default = "pitch")]
    pub pitch: f64,
}

fn yaw() -> f64 {
    35.0
}
fn pitch() -> f64 {
    25.0
}

impl Default for CameraSpec {
    fn default() -> Self {
        CameraSpec {
            yaw: yaw(),
            pitch: pitch(),
        }
    }
}

/// What particles are coloured by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ColorBy {
    /// `charge` if particles have charges, `age` with emitters, else `kind`.
    #[default]
    Auto,
    /// A palette indexed by kind.
    Kind,
    /// Red positive, blue negative, grey neutral (with a legend).
    Charge,
    /// Emitted particles from yellow (newborn) to dark red (end of life),
    /// with a legend.
    Age,
}

/// A file of positions over time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrajectoryFormat {
    /// `<name>_trajectory.csv`: one row per particle and frame:
    /// `frame,t,particle,alive,x,y,z`.
    Csv,
    /// `<name>_trajectory.json`: `{ "particles": n, "frames": [{ "t", "x": [x₀, y₀, z₀, x₁, …] }] }`.
    Json,
}

/// Positions over time, on request.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// File format.
    pub format: TrajectoryFormat,
    /// Evenly spaced frames (the first at t = 0), ≥ 1.
    pub frames: usize,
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
    /// Number of evenly spaced numbered PNG frames `frames/frame_0001.png`,
    /// … (0 = none).
    #[serde(default)]
    pub sequence: usize,
    /// Positions over time (`null` = none).
    #[serde(default)]
    pub trajectory: Option<TrajectorySpec>,
    /// Projection.
    #[serde(default)]
    pub view: View,
    /// Direction of the oblique view.
    #[serde(default)]
    pub camera: CameraSpec,
    /// What particles are coloured by.
    #[serde(default)]
    pub color: ColorBy,
    /// Picture size in pixels, each in [16, 4096].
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
            sequence: 0,
            trajectory: None,
            view: View::Xy,
            camera: CameraSpec::default(),
            color: ColorBy::Auto,
            size: size(),
        }
    }
}
