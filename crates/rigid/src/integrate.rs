//! Integrators for rigid bodies, each an id, and the simulation that runs
//! one with contacts.
//!
//! | id | what it is | conserves (free body) |
//! |---|---|---|
//! | any id of `ode::Catalog::standard()` (`forward_euler`, `rk4`, ...) | the stepper on y = (x, q, P, L), then q ← q/\|q\| | P exactly (Ṗ = 0 is integrated exactly by every RK method); L exactly in the world frame for a torque-free body (L̇ = 0); neither kinetic energy nor the body-frame \|L\| beyond the method's order, because the attitude drifts; energy grows for `forward_euler` |
//! | `symplectic_splitting` | kick–drift–kick (Strang) with the drift's rotation split into exact rotations about the principal axes (McLachlan 1993; Dullweber, Leimkuhler & McLachlan, J. Chem. Phys. 107, 5840, 1997) | P and world L exactly (the drift never changes L; the kicks add the impulse of the forces); \|L\| exactly; kinetic energy to a bounded O(Δt²) error with no drift (symplectic, time-reversible, order 2) |
//!
//! # The splitting
//! The free rigid body has H = T(L_b) with T = Σₖ L_bk²/(2Iₖ), L_b = Rᵀ L.
//! The flow of each term Tₖ alone is a rotation about the body axis eₖ by
//! the angle t L_bk/Iₖ, with L fixed in the world (L_bk is constant along
//! it): R ← R exp(t (L_bk/Iₖ) \[eₖ\]×), i.e. q ← q ⊗ exp(t L_bk/(2Iₖ) eₖ).
//! The symmetric composition Φ₁(h/2) Φ₂(h/2) Φ₃(h) Φ₂(h/2) Φ₁(h/2) is a
//! symplectic, time-reversible method of order 2 for the rotation; the
//! translation x += h P/m is exact. Forces enter as half kicks
//! P += (h/2) F, L += (h/2) τ before and after the drift, and the contact
//! impulses as a kick right before the drift (so a resting body's drift
//! sees the velocity after its contact impulse and does not sink).
//!
//! # A step with contacts
//! Explicit ids: detect and solve contacts at (tₙ, yₙ), then one step of
//! the stepper, renormalise q, prescribe kinematic bodies, project out of
//! penetration. The splitting: half kick, detect and solve contacts, drift,
//! half kick, prescribe, project.

use ode::{Catalog, DynStepper, OdeError, OdeSystem, StepStats};
use serde::Serialize;

use crate::body::{L, P, Q, STRIDE, X, quat, set_quat, v3};
use crate::contact::{ContactParams, ContactStats, Solver};
use crate::error::RigidError;
use crate::force::BodyForce;
use crate::math::{V3, mtv, norm, qexp, qmul, rotation};
use crate::system::{Invariants, RigidSystem, drift};

/// Id of the structure-preserving splitting.
pub const SPLITTING: &str = "symplectic_splitting";

/// Every integrator id a rigid scene may name: the first-order catalog's
/// and [`SPLITTING`].
pub fn integrator_ids() -> Vec<String> {
    let mut ids: Vec<String> = Catalog::global().ids().map(str::to_string).collect();
    ids.push(SPLITTING.to_string());
    ids
}

/// The ids the rigid-body study compares: the explicit family of the
/// catalog, then the splitting.
pub fn study_ids() -> Vec<String> {
    let cat = Catalog::global();
    let mut ids: Vec<String> = cat
        .entries()
        .iter()
        .filter(|e| e.family == ode::Family::Explicit)
        .map(|e| e.id.clone())
        .collect();
    ids.push(SPLITTING.to_string());
    ids
}

enum Driver {
    Explicit(DynStepper),
    Splitting,
}

/// Summary of a run.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Integrator id.
    pub integrator: String,
    /// Step size (s).
    pub dt: f64,
    /// Steps taken.
    pub steps: u64,
    /// Summed step statistics of the explicit stepper (zero for the splitting
    /// except `rhs_evals`, counting its force evaluations).
    pub stats: StepStats,
    /// Invariants at t₀, every `sample_every` steps and at the end.
    pub samples: Vec<Invariants>,
    /// Largest number of contact points in one step.
    pub max_contacts: usize,
    /// Largest number of Gauss–Seidel sweeps in one step.
    pub max_sweeps: usize,
}

/// Rigid bodies with their state, integrator and contact solver.
///
/// ```
/// use rigid::{Body, BodyShape, Motion, RigidSystem, Simulation, mass};
/// // A torque-free asymmetric body: the splitting keeps |L| exactly.
/// let p = mass::MassProperties { mass: 1.0, com: [0.0; 3], moments: [1.0, 2.0, 3.0],
///                                frame: [1.0, 0.0, 0.0, 0.0] };
/// let b = Body::new(BodyShape::Box { half_extents: [0.5; 3] }, &p, Motion::Dynamic, Default::default());
/// let sys = RigidSystem::new(vec![b], ());
/// let y0 = sys.initial_state(&[[0.0; 3]], &[[1.0, 0.0, 0.0, 0.0]], &[[0.0; 3]], &[[0.01, 1.0, 0.0]]);
/// let mut sim = Simulation::new(sys, y0, "symplectic_splitting", 1e-2).unwrap();
/// let l0 = sim.invariants().angular_momentum;
/// sim.run(10.0, 100, |_, _| {}).unwrap();
/// let l1 = sim.invariants().angular_momentum;
/// assert!((0..3).all(|k| (l1[k] - l0[k]).abs() < 1e-14));
/// ```
pub struct Simulation<F: BodyForce + 'static> {
    sys: RigidSystem<F>,
    driver: Driver,
    solver: Solver,
    params: ContactParams,
    id: String,
    dt: f64,
    t: f64,
    steps: u64,
    y: Vec<f64>,
    kick: Vec<f64>,
    stats: StepStats,
    max_contacts: usize,
    max_sweeps: usize,
}

impl<F: BodyForce + 'static> Simulation<F> {
    /// Set up `sys` at state `y0` with the integrator `id` and step `dt`.
    ///
    /// A `resting_speed` of 0 in the system's contact settings becomes
    /// 2Δt·max|F/m| over the bodies at t = 0 (for gravity 2|g|Δt: what
    /// the forces add to an approach speed in two steps).
    pub fn new(sys: RigidSystem<F>, y0: Vec<f64>, id: &str, dt: f64) -> Result<Self, RigidError> {
        ode::error::check_dt(dt)?;
        let n = sys.dim();
        ode::error::check_dim("initial state", n, y0.len())?;
        let driver = if id == SPLITTING {
            Driver::Splitting
        } else {
            match Catalog::global().build(id, n.max(1)) {
                Ok(s) => Driver::Explicit(s),
                Err(OdeError::UnknownMethod { .. }) => {
                    return Err(RigidError::UnknownIntegrator {
                        id: id.to_string(),
                        known: integrator_ids().join(", "),
                    });
                }
                Err(e) => return Err(e.into()),
            }
        };
        let mut params = sys.contact;
        let mut kick = vec![0.0; n];
        if params.resting_speed == 0.0 {
            sys.forces_into(0.0, &y0, &mut kick);
            let mut acc: f64 = 0.0;
            for (i, b) in sys.bodies.iter().enumerate() {
                if b.is_dynamic() {
                    acc = acc.max(norm(v3(&kick, i, P)) * b.inv_mass);
                }
            }
            params.resting_speed = 2.0 * dt * acc;
        }
        let solver = Solver::new(&sys.bodies, &sys.colliders);
        let mut y = y0;
        sys.prescribe(0.0, &mut y);
        Ok(Simulation {
            sys,
            driver,
            solver,
            params,
            id: id.to_string(),
            dt,
            t: 0.0,
            steps: 0,
            y,
            kick,
            stats: StepStats::default(),
            max_contacts: 0,
            max_sweeps: 0,
        })
    }

    /// Start again from state `y0` at t = 0, keeping every buffer (and so
    /// their sizes) but forgetting the warm-start impulses; a replay of the
    /// same run is then bit-identical.
    pub fn restart(&mut self, y0: &[f64]) {
        self.y.copy_from_slice(y0);
        self.sys.prescribe(0.0, &mut self.y);
        self.t = 0.0;
        self.steps = 0;
        self.stats = StepStats::default();
        self.max_contacts = 0;
        self.max_sweeps = 0;
        self.solver.forget();
        if let Driver::Explicit(s) = &mut self.driver {
            s.reset();
        }
    }

    /// The system.
    pub fn system(&self) -> &RigidSystem<F> {
        &self.sys
    }
    /// Current time (s).
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Integrator id.
    pub fn id(&self) -> &str {
        &self.id
    }
    /// Step size (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }
    /// Current state (x, q, P, L) per body.
    pub fn state(&self) -> &[f64] {
        &self.y
    }
    /// Mutable state (to set up a custom initial condition).
    pub fn state_mut(&mut self) -> &mut [f64] {
        &mut self.y
    }
    /// The contact settings in force (with the resolved resting speed).
    pub fn contact_params(&self) -> &ContactParams {
        &self.params
    }
    /// Work and residuals of the last step's contact handling.
    pub fn contact_stats(&self) -> ContactStats {
        self.solver.stats
    }
    /// The contact solver (its detector holds the last contact points).
    pub fn solver_mut(&mut self) -> &mut Solver {
        &mut self.solver
    }
    /// Position, orientation and (v, ω) of body i now.
    pub fn body_state(&self, i: usize) -> (V3, [f64; 4], V3, V3) {
        let (v, w) = self.sys.bodies[i].velocities(i, self.t, &self.y);
        (v3(&self.y, i, X), quat(&self.y, i), v, w)
    }

    /// Invariants of the current state (penetration of the last detection).
    pub fn invariants(&self) -> Invariants {
        let mut inv = self.sys.invariants(self.t, &self.y);
        inv.penetration = self.solver.stats.penetration;
        inv
    }

    fn half_kick(&mut self, t: f64, h: f64) {
        self.sys.forces_into(t, &self.y, &mut self.kick);
        self.stats.rhs_evals += 1;
        for (i, b) in self.sys.bodies.iter().enumerate() {
            if b.is_dynamic() {
                let (f, tau) = (v3(&self.kick, i, P), v3(&self.kick, i, L));
                drift(&mut self.y, i, P, h, f);
                drift(&mut self.y, i, L, h, tau);
            }
        }
    }

    /// The splitting's drift: exact translation and the symmetric
    /// composition of exact principal-axis rotations.
    fn rotate_and_translate(&mut self, h: f64) {
        for (i, b) in self.sys.bodies.iter().enumerate() {
            if !b.is_dynamic() {
                continue;
            }
            let p = v3(&self.y, i, P);
            drift(&mut self.y, i, X, h * b.inv_mass, p);
            if b.inv_moments == [0.0; 3] {
                continue;
            }
            let l = v3(&self.y, i, L);
            let mut q = quat(&self.y, i);
            for (k, tau) in [
                (0, 0.5 * h),
                (1, 0.5 * h),
                (2, h),
                (1, 0.5 * h),
                (0, 0.5 * h),
            ] {
                let lb = mtv(&rotation(q), l);
                let mut axis = [0.0; 3];
                axis[k] = tau * lb[k] * b.inv_moments[k];
                q = qmul(q, qexp(axis));
            }
            set_quat(&mut self.y, i, q);
        }
    }

    fn check_finite(&self, t: f64) -> Result<(), RigidError> {
        if let Some(k) = self.y.iter().position(|v| !v.is_finite()) {
            return Err(non_finite(t, k));
        }
        Ok(())
    }

    /// One step of size Δt with contacts.
    pub fn step(&mut self) -> Result<(), RigidError> {
        let t = self.t;
        let t_next = (self.steps + 1) as f64 * self.dt;
        let dt = t_next - t;
        let (bodies, colliders) = (&self.sys.bodies, &self.sys.colliders);
        let contacts = !colliders.is_empty() || bodies.len() > 1;
        match &mut self.driver {
            Driver::Explicit(s) => {
                if contacts {
                    self.solver
                        .detect(bodies, colliders, t, dt, &self.y, &self.params);
                    self.solver.solve_velocities(
                        bodies,
                        colliders,
                        t,
                        dt,
                        &mut self.y,
                        &self.params,
                    );
                }
                let st = s
                    .step(&self.sys as &dyn OdeSystem, t, dt, &mut self.y)
                    .map_err(|e| match e {
                        OdeError::NonFinite { index, .. } => non_finite(t_next, index),
                        e => e.into(),
                    })?;
                self.stats += st;
                self.sys.renormalize(&mut self.y);
            }
            Driver::Splitting => {
                self.half_kick(t, 0.5 * dt);
                if contacts {
                    let (bodies, colliders) = (&self.sys.bodies, &self.sys.colliders);
                    self.solver
                        .detect(bodies, colliders, t, dt, &self.y, &self.params);
                    self.solver.solve_velocities(
                        bodies,
                        colliders,
                        t,
                        dt,
                        &mut self.y,
                        &self.params,
                    );
                }
                self.rotate_and_translate(dt);
                self.half_kick(t_next, 0.5 * dt);
            }
        }
        self.sys.prescribe(t_next, &mut self.y);
        if contacts {
            self.solver.project(
                &self.sys.bodies,
                &self.sys.colliders,
                t_next,
                &mut self.y,
                &self.params,
            );
            self.max_contacts = self.max_contacts.max(self.solver.stats.contacts);
            self.max_sweeps = self.max_sweeps.max(self.solver.stats.sweeps);
        }
        self.check_finite(t_next)?;
        self.steps += 1;
        self.t = t_next;
        Ok(())
    }

    /// Step until t ≥ `t_end`, sampling invariants at the start, every
    /// `sample_every` steps (≥ 1) and at the end; `observe(t, y)` after
    /// every step.
    pub fn run(
        &mut self,
        t_end: f64,
        sample_every: usize,
        mut observe: impl FnMut(f64, &[f64]),
    ) -> Result<RunReport, RigidError> {
        let every = sample_every.max(1) as u64;
        let mut samples = vec![self.invariants()];
        let n = ((t_end - self.t) / self.dt - 1e-9).ceil().max(0.0) as u64;
        for k in 1..=n {
            self.step()?;
            observe(self.t, &self.y);
            if k % every == 0 || k == n {
                samples.push(self.invariants());
            }
        }
        Ok(RunReport {
            integrator: self.id.clone(),
            dt: self.dt,
            steps: self.steps,
            stats: self.stats,
            samples,
            max_contacts: self.max_contacts,
            max_sweeps: self.max_sweeps,
        })
    }
}

fn non_finite(t: f64, index: usize) -> RigidError {
    let off = index % STRIDE;
    RigidError::NonFinite {
        t,
        body: index / STRIDE,
        component: if off < Q {
            "position"
        } else if off < P {
            "orientation"
        } else if off < L {
            "momentum"
        } else {
            "angular momentum"
        },
    }
}
