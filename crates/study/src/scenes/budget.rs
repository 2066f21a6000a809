//! The energy budget of a scene run: E(t) + dissipated(t) − fed in(t)
//! against E(0), read off the particle crate's energy ledger
//! (`particles::ledger`), which books every exchange as it happens.
//!
//! The total energy E = kinetic + potential + spring is not an invariant of
//! the shipped scenes — collisions, friction, drag and spring damping remove
//! energy, wind and moving kinematic bodies add it — so a drift column would
//! measure physics, not the integrator. The ledger accounts for every such
//! term (collisions and friction exactly per response, force powers by the
//! trapezoidal rule over each step) and leaves the integrator's own energy
//! error as the residual.

use serde::{Deserialize, Serialize};

use particles::RunReport;

/// The budget of one run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Budget {
    /// E(0) (J).
    pub e0: f64,
    /// E(t_end) (J).
    pub e_end: f64,
    /// Lost in collisions (restitution < 1) (J, ≥ 0).
    pub collisions: f64,
    /// Lost to contact friction (J, ≥ 0).
    pub friction: f64,
    /// Lost to drag (J, ≥ 0).
    pub drag: f64,
    /// Lost in spring dampers (J, ≥ 0).
    pub damping: f64,
    /// Fed in by wind and other external forces (J, signed).
    pub wind: f64,
    /// Fed in by kinematic bodies: moving colliders, kinematic particles
    /// (J, signed).
    pub kinematic: f64,
    /// Carried in by born particles minus carried out by dead ones (J).
    pub emitted: f64,
    /// collisions + friction + drag + damping (J).
    pub dissipated: f64,
    /// wind + kinematic + emitted (J).
    pub work_in: f64,
    /// max over the run of |E(t) + dissipated(t) − work in(t) − E(0)| (J).
    pub max_residual: f64,
    /// The scale the residual is measured against: K(0) + |U(0)| + S(0) +
    /// max(fed in, 0), the energy the run had to work with (J).
    pub scale: f64,
    /// `max_residual / scale`: the integrator's energy error as a fraction
    /// of the energy in play.
    pub relative_residual: f64,
    /// (t, E, dissipated, work in), every `sample_every` steps.
    pub samples: Vec<(f64, f64, f64, f64)>,
}

/// The budget of a finished run, from its report's ledger.
pub fn budget(report: &RunReport) -> Budget {
    let en = &report.energy;
    let l = &en.ledger;
    Budget {
        e0: en.initial,
        e_end: en.last,
        collisions: l.collisions,
        friction: l.friction,
        drag: l.drag,
        damping: l.damping,
        wind: l.external_work,
        kinematic: l.kinematic_work,
        emitted: l.emitted,
        dissipated: en.dissipated,
        work_in: en.fed_in,
        max_residual: en.max_abs_residual,
        scale: en.scale,
        relative_residual: en.relative_residual,
        samples: report
            .samples
            .iter()
            .map(|s| (s.t, s.total, s.ledger.dissipated(), s.ledger.fed_in()))
            .collect(),
    }
}
