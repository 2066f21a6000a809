//! Errors of the particle crate: bad scenes, unknown integrators, solver
//! failures and output problems, each with the context needed to fix it.

use ode::OdeError;

/// Everything that can go wrong building, running or drawing a particle scene.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ParticleError {
    /// The scene text is not valid JSON for the schema (syntax error, wrong
    /// type, unknown field); `path` is the JSON path of the offending value,
    /// e.g. `particles[2].velocity`.
    #[error("scene JSON at `{path}`: {message}")]
    Parse {
        /// JSON path of the offending value (`.` when the error is at the root).
        path: String,
        /// What serde reported.
        message: String,
    },
    /// A value is out of its allowed range.
    #[error("scene field `{field}` = {value}: must be {allowed}")]
    OutOfRange {
        /// JSON path of the field, e.g. `colliders[0].restitution`.
        field: String,
        /// The offending value as written.
        value: String,
        /// The allowed range, e.g. `in [0, 1]`.
        allowed: &'static str,
    },
    /// A spring or other reference names a particle that does not exist.
    #[error(
        "scene field `{field}` refers to particle {index}, but the scene has {count} particles"
    )]
    MissingParticle {
        /// JSON path of the reference.
        field: String,
        /// The index used.
        index: usize,
        /// Number of particles in the scene.
        count: usize,
    },
    /// The integrator id is in neither the first-order nor the mechanical catalog.
    #[error("unknown integrator `{id}`; known ids: {known}")]
    UnknownIntegrator {
        /// The id asked for.
        id: String,
        /// Comma-separated list of the ids that exist.
        known: String,
    },
    /// The state stopped being finite (usually Δt beyond the stability
    /// limit, or magnitudes near the end of the floating-point range).
    #[error(
        "{quantity} of particle {particle} not finite at t = {t}; Δt too large for this integrator?"
    )]
    NonFinite {
        /// Time at the end of the step that produced it.
        t: f64,
        /// First particle with a non-finite coordinate.
        particle: usize,
        /// `position` or `velocity`.
        quantity: &'static str,
    },
    /// A scene asks for more particles than the index limit or the memory
    /// allows; checked before anything is allocated.
    #[error("scene field `{field}` asks for {count} particles; at most {limit} fit ({reason})")]
    TooManyParticles {
        /// JSON path of the block that asks (e.g. `lattices[0].counts`).
        field: String,
        /// Particles asked for (saturating).
        count: u128,
        /// Largest count that fits.
        limit: u128,
        /// What limits it.
        reason: &'static str,
    },
    /// The opt-in guard ([`crate::Guard`]) ended the run at the first step
    /// past its bound.
    #[error("guard: {what} = {value:.6e} exceeds its bound {bound:.6e} at t = {t} (step {step})")]
    GuardTripped {
        /// `energy` (the budget residual over the energy scale) or
        /// `stretch` (largest relative spring extension).
        what: &'static str,
        /// The value measured.
        value: f64,
        /// The bound.
        bound: f64,
        /// Time at the end of the step.
        t: f64,
        /// Step number.
        step: u64,
    },
    /// A stepper failed.
    #[error("integrator failed: {0}")]
    Ode(#[from] OdeError),
    /// Reading a scene or writing an output file failed.
    #[error("{action} `{path}`: {source}")]
    Io {
        /// What was being done (`reading scene`, `writing frame`).
        action: &'static str,
        /// File involved.
        path: String,
        /// Underlying error.
        source: std::io::Error,
    },
    /// Drawing a frame failed (plotters backend error).
    #[error("rendering `{path}`: {message}")]
    Render {
        /// Output file.
        path: String,
        /// Backend message.
        message: String,
    },
}
