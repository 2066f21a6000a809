//! The energy ledger of a run: where the energy went.
//!
//! E(t) = K + U + S (kinetic, potential of conservative fields, elastic)
//! is not conserved by a scene with collisions, friction, drag, dampers,
//! wind or moving bodies. The ledger books every such exchange as it
//! happens, so that
//!
//! E(t) + dissipated(t) − fed_in(t) = E(0) + residual(t),
//!
//! with residual(t) → 0 as Δt → 0: it is the integrator's own energy error
//! plus that of projecting penetrating particles back onto surfaces, and it
//! is the number to look at instead of the drift of E.
//!
//! How each term is measured:
//! - **collisions, friction**: at every response, ½m(|V|² − |V'|²) split
//!   into its normal part ½m(1 − c_R²)|V_N|² and its tangential part, with
//!   V the velocity relative to the surface's material point (for a pair of
//!   balls, relative to each other with the reduced mass): exact per
//!   response.
//! - **kinematic_work**: a moving or spinning collider changes a particle's
//!   world-frame kinetic energy by what it lost in the collider's frame plus
//!   m w·(V' − V), w the surface velocity at the contact; a kinematic
//!   particle likewise, in ball contacts and through forces (−F_k·v_k).
//! - **drag, damping, external_work**: the rates of [`crate::force::Power`]
//!   integrated with the trapezoidal rule over each step (second order).
//! - **emitted**: the energy of particles at birth minus that of particles
//!   at death (emitters).

use serde::Serialize;

/// Energy exchanged since t = 0 (J), cumulative. JSON keys as named.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EnergyLedger {
    /// Lost in collisions (restitution < 1), ≥ 0.
    pub collisions: f64,
    /// Lost to contact friction, ≥ 0.
    pub friction: f64,
    /// Lost to drag (relative to the air), ≥ 0.
    pub drag: f64,
    /// Lost in spring dampers, ≥ 0.
    pub damping: f64,
    /// Fed in by time-dependent and external forces (wind, moving air,
    /// self-propulsion); signed.
    pub external_work: f64,
    /// Fed in by kinematic bodies (moving colliders, kinematic particles);
    /// signed.
    pub kinematic_work: f64,
    /// Carried in by born particles minus carried out by dead ones; signed.
    pub emitted: f64,
}

impl EnergyLedger {
    /// collisions + friction + drag + damping.
    pub fn dissipated(&self) -> f64 {
        self.collisions + self.friction + self.drag + self.damping
    }

    /// external_work + kinematic_work + emitted.
    pub fn fed_in(&self) -> f64 {
        self.external_work + self.kinematic_work + self.emitted
    }
}

/// The energy budget of a whole run (`RunReport.energy`), for tables:
/// every value in J except the relative residual. JSON keys as named.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct EnergyBudget {
    /// E(0) = K + U + S at the start.
    pub initial: f64,
    /// E at the end.
    pub last: f64,
    /// The ledger at the end.
    pub ledger: EnergyLedger,
    /// `ledger.dissipated()` at the end.
    pub dissipated: f64,
    /// `ledger.fed_in()` at the end.
    pub fed_in: f64,
    /// E(end) + dissipated − fed_in − E(0).
    pub residual: f64,
    /// Largest |residual| over the samples.
    pub max_abs_residual: f64,
    /// The energy scale residuals are judged against:
    /// K(0) + |U(0)| + S(0) + max(fed_in, 0) (the energy the run had to
    /// work with; |U| because the zero of a potential is arbitrary).
    pub scale: f64,
    /// max_abs_residual / scale.
    pub relative_residual: f64,
}
