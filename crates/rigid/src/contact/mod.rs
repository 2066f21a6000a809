//! Contact: detection against the particle crate's colliders and between
//! bodies, and the lecture's collision response generalised to rotation.
//!
//! # Response (lecture slides "Collision Response" to "Friction")
//! At a contact point p with unit normal n (pointing from b to a), arms
//! r_a = p − x_a, r_b = p − x_b, the relative velocity is
//! u = (v_a + ω_a × r_a) − (v_b + ω_b × r_b). An impulse j n changes it by
//! j K_n n·n with the effective inverse mass along n
//!
//! K_n = 1/m_a + 1/m_b + (r_a × n)·I_a⁻¹(r_a × n) + (r_b × n)·I_b⁻¹(r_b × n),
//!
//! (the terms of a kinematic body or a collider are zero: infinite mass), so
//! the lecture's normal impulse becomes j_n = −(1 + c_R) u_n / K_n. Friction
//! follows in the lecture's order: with the tangential velocity u_T after
//! the normal impulse, the impulse that stops it along t̂ = u_T/|u_T| is
//! j_stick = |u_T|/K_t; static friction holds if j_stick ≤ μ_s j_n,
//! otherwise the kinetic impulse min(μ_k j_n, j_stick) is applied (the
//! lecture's clamp "max(0, 1 − μ|j_n|/(m|V_T|))": friction slows, never
//! reverses). For a particle (K_n = K_t = 1/m) this is exactly the
//! lecture's formula.
//!
//! # One step of contact handling
//! 1. **Detection** at the start of the step (contacts up to `margin` apart).
//! 2. **Impacts**: contacts approaching faster than `resting_speed` that
//!    would close within the step get the sequential impulse above, pass
//!    after pass (at most `impact_passes`) until none approaches. Each
//!    impulse acts along a fixed direction and moves the relative velocity
//!    along it from u to between −c_R u and u, so it changes the kinetic
//!    energy by j (u + u′)/2 ≤ 0: impacts never create energy for c_R ≤ 1.
//! 3. **Resting contact** by projected Gauss–Seidel (sequential impulses,
//!    Catto 2005; Erleben 2007) with c_R = 0: accumulated impulses per
//!    contact, λ_n ≥ 0 and friction λ_t in the disc of μ_s λ_n (static);
//!    a stick impulse outside it is scaled to μ_k λ_n (kinetic, static
//!    first as in the lecture). At most `iterations` sweeps, stopping when a sweep changes no impulse
//!    by more than `tolerance` × the largest normal impulse. Contacts still
//!    `sep` > 0 apart may approach at sep/Δt. The sweeps work on the
//!    velocities only, with each direction's angular Jacobians r × d and
//!    I⁻¹(r × d) computed once per step; the accumulated impulse of each
//!    contact reaches the momenta once, at the end of the phase.
//! 4. **Projection out of penetration** after the positions are advanced
//!    (lecture: "adjust the position ... to move it to the surface"):
//!    non-linear Gauss–Seidel on positions only, `position_iterations`
//!    sweeps moving each penetrating pair apart by β (depth − slop) along n
//!    with the same effective mass (translation and rotation). Velocities are
//!    untouched, so projection adds no kinetic energy.

mod convex;
mod detect;
mod solve;

pub use detect::Detector;

use serde::{Deserialize, Serialize};

use crate::math::V3;

/// Settings of the contact handling (units SI; defaults in brackets).
///
/// The Gauss–Seidel sweeps are warm-started with the impulses of the same
/// contact in the previous step (same pair, nearest anchor on the first
/// body within `margin`, normal within 11°), the standard
/// remedy for the slow convergence of projected Gauss–Seidel on stacks
/// (Catto, "Iterative dynamics with temporal coherence", GDC 2005).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ContactParams {
    /// Largest number of Gauss–Seidel sweeps per step (default 60). The
    /// steps that reach it are the first ~50 of a freshly stacked tower,
    /// whose statically indeterminate face contacts (four corners a face)
    /// converge slowly; measured on the five-cube stack over 10 s (largest
    /// displacement 0.6 mm at 60, 0.5 mm at 100, 1.3 mm at 50), the sweeps
    /// past 60 bought nothing the drift shows and cost a third of the
    /// run's solver time. Later steps, warm-started, take one to a few.
    pub iterations: usize,
    /// Stop when a sweep changes no impulse by more than this fraction of the
    /// largest normal impulse (default 1e-5). Measured on the five-cube
    /// stack over 10 s: 1e-6 and 1e-5 give the same largest displacement
    /// (0.60 mm) at 9.2 and 7.1 sweeps per step; 1e-3 lets it grow to
    /// 8.4 mm.
    pub tolerance: f64,
    /// Contacts are kept up to this distance apart (m) (default 0.01).
    pub margin: f64,
    /// Penetration left alone by the projection (m) (default 1e-4).
    pub slop: f64,
    /// Fraction β of the remaining penetration removed per projection
    /// sweep (default 0.8).
    pub projection: f64,
    /// Projection sweeps per step (default 10).
    pub position_iterations: usize,
    /// Approach speeds below this are resting contacts (no bounce), m/s.
    /// 0 means "2|g|Δt" (what gravity adds in two steps), set by the
    /// simulation (default 0).
    pub resting_speed: f64,
    /// Largest number of impact passes per step (default 8).
    pub impact_passes: usize,
    /// Start each step's sweeps from the previous step's impulses (default true).
    pub warm_start: bool,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            iterations: 60,
            tolerance: 1e-5,
            margin: 0.01,
            slop: 1e-4,
            projection: 0.8,
            position_iterations: 10,
            resting_speed: 0.0,
            impact_passes: 8,
            warm_start: true,
        }
    }
}

/// What a contact's second side is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Other {
    /// Another body (index).
    Body(usize),
    /// A collider of the system (index).
    Collider(usize),
}

/// One contact point as found by detection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactPoint {
    /// The body pushed along +n.
    pub a: usize,
    /// What it touches.
    pub b: Other,
    /// Unit normal, from b towards a (world).
    pub n: V3,
    /// Contact point on a's surface (world, m).
    pub pa: V3,
    /// Contact point on b's surface (world, m); sep = (pa − pb)·n.
    pub pb: V3,
    /// Signed separation (m): < 0 penetrating.
    pub sep: f64,
    /// Restitution c_R.
    pub restitution: f64,
    /// Static friction μ_s.
    pub static_friction: f64,
    /// Kinetic friction μ_k.
    pub kinetic_friction: f64,
    /// Velocity of the collider's surface (m/s); unused for bodies.
    pub wall_velocity: V3,
    /// Which features touch (vertex and wall, or parry's feature ids), so a
    /// contact can be recognised in the next step (warm starting).
    pub feature: u64,
}

/// Work and residuals of the last contact step.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ContactStats {
    /// Contact points detected.
    pub contacts: usize,
    /// Impact impulses applied.
    pub impacts: usize,
    /// Gauss–Seidel sweeps used.
    pub sweeps: usize,
    /// Largest change of an impulse in the last sweep, relative to the
    /// largest normal impulse.
    pub residual: f64,
    /// Largest penetration at detection (m).
    pub penetration: f64,
    /// Contacts warm-started from the previous step.
    pub warm: usize,
}

pub use solve::Solver;
