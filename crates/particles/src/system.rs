//! A particle system as a mechanical system (slide "Newton's Second Law":
//! F = ma, rewritten as ẋ = v, v̇ = F/m), with collisions applied where the
//! steppers call their velocity hooks (slide "A Newmark Method...", steps 2
//! and 5: "Modify v in some cases, e.g. collisions").

use std::cell::Cell;

use ode::mechanical::{MechanicalSystem, VelocityHook};
use serde::Serialize;

use crate::collide::{BallContacts, Collider};
use crate::force::{Energy, Force};
use crate::store::Particles;
use crate::v3::{get, set};

/// Invariants of one state (slide "Collision Response": a good response
/// should "conserve linear ... momentum" and "remove interpenetrations").
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Invariants {
    /// Time (s).
    pub t: f64,
    /// Kinetic energy Σ ½mv² of dynamic particles (J).
    pub kinetic: f64,
    /// Potential energy of the conservative fields (J).
    pub potential: f64,
    /// Elastic energy of springs (J).
    pub spring: f64,
    /// kinetic + potential + spring (J).
    pub total: f64,
    /// Linear momentum Σ mv of dynamic particles (kg m/s).
    pub momentum: [f64; 3],
    /// Largest penetration found by the collision hooks of the last step,
    /// before the response projected it away (m).
    pub penetration: f64,
    /// Largest penetration of the state itself, after the response (m).
    pub residual_penetration: f64,
}

/// Particles, the forces `F` acting on them (a tuple of [`Force`]s), static
/// or moving colliders and, optionally, sphere–sphere contacts.
///
/// Implements [`MechanicalSystem`] with 3 degrees of freedom per particle
/// (x flattened as x₀, y₀, z₀, x₁, ...), and through
/// [`ode::mechanical::FirstOrder`] every first-order `ode` stepper runs it.
///
/// ```
/// use particles::{Gravity, ParticleSystem, Particles};
/// use ode::mechanical::MechanicalSystem;
/// let mut p = Particles::new();
/// p.push_dynamic(1.0, [0.0, 1.0, 0.0], [0.0; 3]);
/// let sys = ParticleSystem::new(p, (Gravity::new([0.0, -9.8, 0.0]),));
/// let mut f = [0.0; 3];
/// sys.force(0.0, sys.particles().x0(), sys.particles().v0(), &mut f);
/// assert_eq!(f, [0.0, -9.8, 0.0]);
/// ```
#[derive(Debug, Clone)]
pub struct ParticleSystem<F> {
    particles: Particles,
    /// The forces (public so a caller can tune a coefficient between runs).
    pub forces: F,
    colliders: Vec<Collider>,
    contacts: Option<BallContacts>,
    last_depth: Cell<f64>,
}

impl<F: Force> ParticleSystem<F> {
    /// A system without colliders or contacts.
    pub fn new(particles: Particles, forces: F) -> Self {
        ParticleSystem {
            particles,
            forces,
            colliders: Vec::new(),
            contacts: None,
            last_depth: Cell::new(0.0),
        }
    }

    /// Add a collider.
    pub fn with_collider(mut self, c: Collider) -> Self {
        self.colliders.push(c);
        self
    }

    /// Enable sphere–sphere collisions with restitution `c_r` (particles need
    /// a radius).
    pub fn with_ball_contacts(mut self, c_r: f64) -> Self {
        self.contacts = Some(BallContacts::new(&self.particles, c_r));
        self
    }

    /// The particles.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The colliders.
    pub fn colliders(&self) -> &[Collider] {
        &self.colliders
    }

    /// The sphere contacts, if enabled.
    pub fn ball_contacts(&self) -> Option<&BallContacts> {
        self.contacts.as_ref()
    }

    /// Apply every collision response to (x, v) at time t: sphere contacts
    /// first, then colliders (so that walls have the last word on
    /// penetration). Returns the largest penetration found.
    pub fn collide(&self, t: f64, x: &mut [f64], v: &mut [f64]) -> f64 {
        let mut depth: f64 = 0.0;
        if let Some(c) = &self.contacts {
            depth = depth.max(c.resolve(&self.particles, x, v));
        }
        let radius = self.particles.radius();
        // Collider-outer order: each particle still meets the colliders in
        // list order, and the collider's motion is evaluated once per step.
        for c in &self.colliders {
            let (o, cw) = c.offset(t);
            for (i, &w) in self.particles.inv_mass().iter().enumerate() {
                if w == 0.0 {
                    continue;
                }
                let r = radius.map_or(0.0, |r| r[i]);
                let (mut xi, mut vi) = (get(x, i), get(v, i));
                depth = depth.max(c.resolve_at(o, cw, r, &mut xi, &mut vi));
                set(x, i, xi);
                set(v, i, vi);
            }
        }
        depth
    }

    /// Largest penetration of state x into any collider (m); sphere overlaps
    /// are not included (they are reported by the hooks).
    pub fn penetration(&self, t: f64, x: &[f64]) -> f64 {
        let radius = self.particles.radius();
        let mut depth: f64 = 0.0;
        for (i, &w) in self.particles.inv_mass().iter().enumerate() {
            if w == 0.0 {
                continue;
            }
            let r = radius.map_or(0.0, |r| r[i]);
            for c in &self.colliders {
                depth = depth.max(c.depth(t, r, get(x, i)));
            }
        }
        depth
    }

    /// Energies, momentum and penetration at (t, x, v).
    pub fn invariants(&self, t: f64, x: &[f64], v: &[f64]) -> Invariants {
        let mut kinetic = 0.0;
        let mut momentum = [0.0; 3];
        for (i, &w) in self.particles.inv_mass().iter().enumerate() {
            if w > 0.0 {
                let vi = get(v, i);
                let m = 1.0 / w;
                kinetic += 0.5 * m * crate::v3::dot(vi, vi);
                for d in 0..3 {
                    momentum[d] += m * vi[d];
                }
            }
        }
        let Energy { potential, spring } = self.forces.energy(&self.particles, t, x);
        Invariants {
            t,
            kinetic,
            potential,
            spring,
            total: kinetic + potential + spring,
            momentum,
            penetration: self.last_depth.get(),
            residual_penetration: self.penetration(t, x),
        }
    }

    /// Forget the depth recorded by the hooks (start of a step).
    pub(crate) fn clear_depth(&self) {
        self.last_depth.set(0.0);
    }
}

impl<F: Force> MechanicalSystem for ParticleSystem<F> {
    fn dof(&self) -> usize {
        3 * self.particles.len()
    }
    fn inv_mass(&self) -> &[f64] {
        self.particles.inv_mass_dof()
    }
    fn force(&self, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        f.fill(0.0);
        self.forces.accumulate(&self.particles, t, x, v, f);
        // Kinematic particles carry no force: an infinite reaction there
        // would otherwise become 0·∞ = NaN in a = M⁻¹F of first-order
        // steppers (ode::mechanical::FirstOrder multiplies by the inverse mass).
        for (i, _) in self.particles.kinematic() {
            set(f, *i, [0.0; 3]);
        }
    }
    fn velocity_dependent(&self) -> bool {
        self.forces.velocity_dependent()
    }
    fn prescribe(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        self.particles.prescribe(t, x, v);
    }
    fn force_dx(&self, t: f64, x: &[f64], v: &[f64], dx: &[f64], out: &mut [f64]) -> bool {
        out.fill(0.0);
        self.forces.add_dx(&self.particles, t, x, v, dx, out)
    }
    fn force_dv(&self, t: f64, x: &[f64], v: &[f64], dv: &[f64], out: &mut [f64]) -> bool {
        out.fill(0.0);
        self.forces.add_dv(&self.particles, t, x, v, dv, out)
    }
    fn force_dv_diagonal(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        out.fill(0.0);
        self.forces.add_dv_diagonal(&self.particles, t, x, v, out)
    }
    fn linear_in_v(&self) -> bool {
        self.forces.linear_in_v()
    }
    fn modify_velocity(&self, hook: VelocityHook, t: f64, x: &mut [f64], v: &mut [f64]) {
        // At the end of a step put kinematic particles on their paths before
        // they take part in contacts (steppers prescribe after the hook).
        // At the half step x is still xₙ, so the paths are left alone.
        if hook == VelocityHook::EndOfStep {
            self.particles.prescribe(t, x, v);
        }
        let d = self.collide(t, x, v);
        self.last_depth.set(self.last_depth.get().max(d));
    }
}
