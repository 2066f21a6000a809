//! The catalog of mechanical schemes, so studies iterate them by id.

use super::{DynMechStepper, LectureNewmark, Newmark, SymplecticEuler, Yoshida4};
use crate::OdeError;

/// Builds a mechanical stepper for a number of degrees of freedom.
pub type MechBuilder = fn(usize) -> Result<DynMechStepper, OdeError>;

/// One mechanical scheme.
#[derive(Debug, Clone, Copy)]
pub struct MechEntry {
    /// Stable id (the stepper's [`crate::Method::id`]).
    pub id: &'static str,
    /// Newmark β, for members of the Newmark family.
    pub beta: Option<f64>,
    /// Newmark γ, for members of the Newmark family.
    pub gamma: Option<f64>,
    /// Global order of accuracy in x and v (for the lecture's scheme the
    /// order with velocity-dependent forces; 2 without).
    pub order: u32,
    /// Constructor.
    pub build: MechBuilder,
}

/// Every mechanical scheme the crate ships, the Newmark presets first.
/// The general `newmark` (any β, γ) is [`Newmark::new`]; it has no fixed
/// parameters and so no entry.
///
/// ```
/// let ids: Vec<_> = ode::mechanical::catalog().iter().map(|e| e.id).collect();
/// assert!(ids.contains(&"lecture_newmark") && ids.contains(&"yoshida4"));
/// let cd = ode::mechanical::catalog()[1];
/// let s = (cd.build)(3).unwrap();
/// assert_eq!(s.id(), cd.id);
/// ```
pub fn catalog() -> Vec<MechEntry> {
    fn nm(id: &'static str, beta: f64, gamma: f64, build: MechBuilder) -> MechEntry {
        MechEntry {
            id,
            beta: Some(beta),
            gamma: Some(gamma),
            order: if gamma == 0.5 { 2 } else { 1 },
            build,
        }
    }
    vec![
        nm("constant_acceleration", 0.0, 0.0, |n| {
            Ok(Box::new(Newmark::constant_acceleration(n)))
        }),
        nm("central_difference", 0.0, 0.5, |n| {
            Ok(Box::new(Newmark::central_difference(n)))
        }),
        nm("average_acceleration", 0.25, 0.5, |n| {
            Ok(Box::new(Newmark::average_acceleration(n)))
        }),
        nm("linear_acceleration", 1.0 / 6.0, 0.5, |n| {
            Ok(Box::new(Newmark::linear_acceleration(n)))
        }),
        nm("fox_goodwin", 1.0 / 12.0, 0.5, |n| {
            Ok(Box::new(Newmark::fox_goodwin(n)))
        }),
        nm("newmark_dissipative", 0.3025, 0.6, |n| {
            Ok(Box::new(Newmark::newmark_dissipative(n)))
        }),
        MechEntry {
            id: "symplectic_euler",
            beta: None,
            gamma: None,
            order: 1,
            build: |n| Ok(Box::new(SymplecticEuler::new(n))),
        },
        MechEntry {
            id: "yoshida4",
            beta: None,
            gamma: None,
            order: 4,
            build: |n| Ok(Box::new(Yoshida4::new(n))),
        },
        MechEntry {
            id: "lecture_newmark",
            beta: None,
            gamma: None,
            order: 1,
            build: |n| Ok(Box::new(LectureNewmark::new(n))),
        },
    ]
}
