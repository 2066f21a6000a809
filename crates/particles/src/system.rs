//! A particle system as a mechanical system (slide "Newton's Second Law":
//! F = ma, rewritten as ẋ = v, v̇ = F/m), with collisions applied where the
//! steppers call their velocity hooks (slide "A Newmark Method...", steps 2
//! and 5: "Modify v in some cases, e.g. collisions").

use std::cell::{Cell, RefCell};

use ode::mechanical::{MechanicalSystem, VelocityHook};
use serde::Serialize;

use crate::collide::{
    BallContacts, Collider, ContactEnergy, ContactInput, Frame, Material, Pressing, Start,
};
use crate::force::{Energy, Force, Uniform};
use crate::store::Particles;
use crate::v3::{add, get, scale, set, sub};

/// Invariants of one state (slide "Collision Response": a good response
/// should "conserve linear ... momentum" and "remove interpenetrations"),
/// with the energy ledger of the run up to that time.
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
    /// E = kinetic + potential + spring (J).
    pub total: f64,
    /// Linear momentum Σ mv of dynamic particles (kg m/s).
    pub momentum: [f64; 3],
    /// Largest penetration found by the collision hooks of the last step,
    /// before the response projected it away (m).
    pub penetration: f64,
    /// Largest penetration of the state itself, after the response (m).
    pub residual_penetration: f64,
    /// Energy dissipated and fed in since t = 0 ([`crate::ledger`]); zero
    /// outside a [`crate::Simulation`].
    pub ledger: crate::ledger::EnergyLedger,
    /// E(t) + dissipated(t) − fed in(t) − E(0): what the ledger does not
    /// explain (the integrator's and the contact projection's energy
    /// error; 0 for exact dynamics) (J).
    pub residual: f64,
}

/// Particles, the forces `F` acting on them (a tuple of [`Force`]s or a
/// [`crate::ForceList`]), static or moving colliders and, optionally,
/// sphere–sphere contacts.
///
/// Implements [`MechanicalSystem`] with 3 degrees of freedom per particle
/// (x flattened as x₀, y₀, z₀, x₁, ...), and through
/// [`ode::mechanical::FirstOrder`] every first-order `ode` stepper runs it.
/// The collision hook ([`MechanicalSystem::modify_velocity`]) applies the
/// ball contacts, then the colliders, with resting-contact detection (the
/// step length times the uniform acceleration of the forces,
/// [`Force::uniform`]), sweeping of fast particles and the sticking
/// correction (see [`crate::collide`]).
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
    hooks: Hooks,
}

/// State the collision hooks keep between calls (they get `&self`).
#[derive(Debug, Clone, Default)]
struct Hooks {
    /// Largest depth seen since the step began.
    depth: Cell<f64>,
    /// Time of the previous response (or of the step's start).
    last: Cell<f64>,
    /// Time at the start of the step.
    start: Cell<f64>,
    /// Length of the step (s).
    dt: Cell<f64>,
    /// Positions at the start of the step, kept only when static friction
    /// needs them and the step is not fused (24 B per particle).
    x_start: RefCell<Vec<f64>>,
    /// Contact energies since t = 0.
    energy: Cell<ContactEnergy>,
    /// (now, start, end) frames of the colliders for the current hook.
    frames: RefCell<Vec<[Frame; 3]>>,
}

impl<F: Force> ParticleSystem<F> {
    /// A system without colliders or contacts.
    pub fn new(particles: Particles, forces: F) -> Self {
        ParticleSystem {
            particles,
            forces,
            colliders: Vec::new(),
            contacts: None,
            hooks: Hooks::default(),
        }
    }

    /// Add a collider.
    pub fn with_collider(mut self, c: Collider) -> Self {
        self.colliders.push(c);
        self.hooks.frames.get_mut().reserve(1);
        self
    }

    /// Enable frictionless sphere–sphere collisions with restitution `c_r`
    /// (particles need a radius).
    pub fn with_ball_contacts(self, c_r: f64) -> Self {
        self.with_ball_material(Material {
            restitution: c_r,
            static_friction: 0.0,
            kinetic_friction: 0.0,
        })
    }

    /// Enable sphere–sphere collisions with restitution and friction.
    pub fn with_ball_material(mut self, m: Material) -> Self {
        self.contacts = Some(BallContacts::with_material(&self.particles, m));
        self
    }

    /// The particles.
    pub fn particles(&self) -> &Particles {
        &self.particles
    }

    /// The particles, mutably (emitters, custom initial states).
    pub fn particles_mut(&mut self) -> &mut Particles {
        &mut self.particles
    }

    /// The colliders.
    pub fn colliders(&self) -> &[Collider] {
        &self.colliders
    }

    /// The sphere contacts, if enabled.
    pub fn ball_contacts(&self) -> Option<&BallContacts> {
        self.contacts.as_ref()
    }

    /// Energy lost in and fed in by collision responses since the start
    /// (colliders and ball contacts).
    pub fn contact_energy(&self) -> ContactEnergy {
        self.hooks.energy.get()
    }

    /// `true` if some surface has static friction, so that holding a
    /// particle needs its position at the start of the step.
    pub fn has_static_friction(&self) -> bool {
        self.colliders
            .iter()
            .any(|c| c.material.static_friction > 0.0)
            || self
                .contacts
                .as_ref()
                .is_some_and(|c| c.material.static_friction > 0.0)
    }

    /// The uniform part of the forces at t (gravity; see [`Uniform`]).
    pub fn uniform(&self, t: f64) -> Uniform {
        self.forces.uniform(t)
    }

    /// Apply every collision response to (x, v) at time t with the
    /// lecture's bare formulas (no resting detection, no sweep): sphere
    /// contacts first, then colliders (so that walls have the last word on
    /// penetration). Returns the largest penetration found.
    pub fn collide(&self, t: f64, x: &mut [f64], v: &mut [f64]) -> f64 {
        self.respond(t, x, v, 0.0, StartMode::Unknown)
    }

    /// Start a step of length `dt` at time t from positions x (resting
    /// detection works at the resolution of the step) and, if
    /// `keep_start`, remember x for the sticking correction.
    pub(crate) fn begin_step(&self, t: f64, dt: f64, x: &[f64], keep_start: bool) {
        self.hooks.depth.set(0.0);
        self.hooks.last.set(t);
        self.hooks.start.set(t);
        self.hooks.dt.set(dt);
        if keep_start {
            let mut xs = self.hooks.x_start.borrow_mut();
            xs.clear();
            xs.extend_from_slice(x);
        }
    }

    pub(crate) fn record(&self, depth: f64, e: ContactEnergy, t: f64) {
        self.hooks.depth.set(self.hooks.depth.get().max(depth));
        let mut acc = self.hooks.energy.get();
        acc += e;
        self.hooks.energy.set(acc);
        self.hooks.last.set(t);
    }

    /// The collider frames at `t`, at the step's start and at its end, in
    /// a buffer reused between hooks.
    pub(crate) fn frames(&self, t: f64) -> std::cell::Ref<'_, Vec<[Frame; 3]>> {
        {
            let mut f = self.hooks.frames.borrow_mut();
            f.clear();
            let t0 = self.hooks.start.get();
            let t1 = t0 + self.hooks.dt.get();
            f.extend(
                self.colliders
                    .iter()
                    .map(|c| [c.frame(t), c.frame(t0), c.frame(t1)]),
            );
        }
        self.hooks.frames.borrow()
    }

    /// Contacts then colliders, with resting detection for steps of `h` (0 = none)
    /// and the step's start positions as `start`.
    fn respond(&self, t: f64, x: &mut [f64], v: &mut [f64], h: f64, start: StartMode) -> f64 {
        let u = if h > 0.0 {
            self.forces.uniform(t)
        } else {
            Uniform::ZERO
        };
        let press = Pressing {
            accel: u.accel,
            force: u.force,
            h,
        };
        let mut depth: f64 = 0.0;
        let mut energy = ContactEnergy::default();
        let xs = self.hooks.x_start.borrow();
        if let Some(c) = &self.contacts {
            let known = (start == StartMode::Known && !xs.is_empty()).then_some(&xs[..]);
            depth = depth.max(c.resolve_pressed(&self.particles, x, v, &press, known));
            energy += c.stats().energy;
        }
        if !self.colliders.is_empty() {
            let frames = self.frames(t);
            let dt = t - self.hooks.start.get();
            // Collider-outer order: each particle still meets the colliders
            // in list order, and a collider's frame is evaluated once.
            for (c, [now, then, end]) in self.colliders.iter().zip(frames.iter()) {
                self.particles.inv_mass().for_each_run(|r, w| {
                    if w == 0.0 {
                        return;
                    }
                    let m = 1.0 / w;
                    let accel = press.of(w);
                    for i in r {
                        let (mut xi, mut vi) = (get(x, i), get(v, i));
                        let input = ContactInput {
                            radius: self.particles.radius_of(i),
                            accel,
                            h,
                            start: match start {
                                StartMode::Unknown => Start::Unknown,
                                StartMode::Drift => Start::Drift { end: *end, dt: h },
                                StartMode::Known if !xs.is_empty() => Start::Exact(get(&xs, i)),
                                StartMode::Known => Start::Estimate(sub(xi, scale(dt, vi))),
                            },
                        };
                        let o = c.resolve_particle(now, then, &input, &mut xi, &mut vi);
                        depth = depth.max(o.depth);
                        energy.collisions += m * o.energy.collisions;
                        energy.friction += m * o.energy.friction;
                        energy.kinematic_work += m * o.energy.kinematic_work;
                        set(x, i, xi);
                        set(v, i, vi);
                    }
                });
            }
        }
        if h > 0.0 {
            self.record(depth, energy, t);
        }
        depth
    }

    /// Largest penetration of state x into any collider (m); sphere overlaps
    /// are not included (they are reported by the hooks).
    pub fn penetration(&self, t: f64, x: &[f64]) -> f64 {
        let mut depth: f64 = 0.0;
        for c in &self.colliders {
            let f = c.frame(t);
            self.particles.inv_mass().for_each_run(|r, w| {
                if w == 0.0 {
                    return;
                }
                for i in r {
                    let q = f.to_local(get(x, i));
                    c.contacts(q, self.particles.radius_of(i), |s, _| depth = depth.max(-s));
                }
            });
        }
        depth
    }

    /// Kinetic energy and momentum of the dynamic particles.
    pub fn kinetic(&self, v: &[f64]) -> (f64, [f64; 3]) {
        let mut kinetic = 0.0;
        let mut momentum = [0.0; 3];
        self.particles.inv_mass().for_each_run(|r, w| {
            if w > 0.0 {
                let m = 1.0 / w;
                let (mut k, mut p) = (0.0, [0.0; 3]);
                for i in r {
                    let vi = get(v, i);
                    k += crate::v3::dot(vi, vi);
                    p = add(p, vi);
                }
                kinetic += 0.5 * m * k;
                momentum = add(momentum, scale(m, p));
            }
        });
        (kinetic, momentum)
    }

    /// Energies, momentum and penetration at (t, x, v) (the ledger fields
    /// are left zero; a [`crate::Simulation`] fills them).
    pub fn invariants(&self, t: f64, x: &[f64], v: &[f64]) -> Invariants {
        let (kinetic, momentum) = self.kinetic(v);
        let Energy { potential, spring } = self.forces.energy(&self.particles, t, x);
        Invariants {
            t,
            kinetic,
            potential,
            spring,
            total: kinetic + potential + spring,
            momentum,
            penetration: self.hooks.depth.get(),
            residual_penetration: self.penetration(t, x),
            ..Invariants::default()
        }
    }
}

#[derive(Clone, Copy, PartialEq)]
enum StartMode {
    /// Unknown (a hook outside a step).
    Unknown,
    /// Positions unchanged since the step began (the half-step hook).
    Drift,
    /// From the buffer if kept, else estimated as x − Δt v.
    Known,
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
        // At the half step x is still xₙ, so the paths are left alone, and
        // there is no displacement to sweep or undo.
        let start = if hook == VelocityHook::EndOfStep {
            self.particles.prescribe(t, x, v);
            StartMode::Known
        } else {
            StartMode::Drift
        };
        // Resting detection at the step's resolution; a hook called
        // outside a step (no time since the last response) applies the
        // bare formulas.
        let h = if t > self.hooks.last.get() {
            self.hooks.dt.get()
        } else {
            0.0
        };
        self.respond(t, x, v, h, start);
        self.hooks.last.set(t);
    }
}
