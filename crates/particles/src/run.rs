//! Running a particle system with an integrator chosen by id and Δt, and
//! recording its invariants over time (energies, momentum, penetration).

use ode::mechanical::{DynMechStepper, FirstOrder, MechanicalSystem, VelocityHook};
use ode::{Catalog, DynStepper, OdeError, StepStats};
use serde::Serialize;

use crate::error::ParticleError;
use crate::force::Force;
use crate::system::{Invariants, ParticleSystem};

enum Driver {
    First(DynStepper),
    Mechanical(DynMechStepper),
}

/// Ids of every integrator a scene may name: the first-order catalog's and
/// the mechanical steppers'.
pub fn integrator_ids() -> Vec<String> {
    let mut ids: Vec<String> = Catalog::standard().ids().map(str::to_string).collect();
    ids.extend(ode::mechanical::catalog().iter().map(|e| e.id.to_string()));
    ids
}

fn build_driver(id: &str, dof: usize) -> Result<Driver, ParticleError> {
    if let Some(e) = ode::mechanical::catalog().iter().find(|e| e.id == id) {
        return Ok(Driver::Mechanical((e.build)(dof)?));
    }
    match Catalog::standard().build(id, 2 * dof) {
        Ok(s) => Ok(Driver::First(s)),
        Err(OdeError::UnknownMethod { .. }) => Err(ParticleError::UnknownIntegrator {
            id: id.to_string(),
            known: integrator_ids().join(", "),
        }),
        Err(e) => Err(e.into()),
    }
}

/// The steppers check finiteness of every new state (so no extra pass
/// here); name the particle.
fn non_finite(e: OdeError, dof: usize) -> ParticleError {
    match e {
        OdeError::NonFinite { t, index, .. } => ParticleError::NonFinite {
            t,
            particle: (index % dof.max(1)) / 3,
        },
        e => e.into(),
    }
}

/// Summary of a run: the integrator, the work done and the invariants over
/// time.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Integrator id.
    pub integrator: String,
    /// Step size (s).
    pub dt: f64,
    /// Steps taken.
    pub steps: u64,
    /// Summed step statistics.
    pub stats: StepStats,
    /// Invariants at t₀ and every `sample_every` steps, and at the end.
    pub samples: Vec<Invariants>,
}

/// A particle system with its state and integrator.
///
/// First-order ids (any in `ode::Catalog::standard()`) step y = (x, v)
/// through [`FirstOrder`]; after each step the kinematic particles are put
/// on their paths and the collision hook (end of step) runs. Mechanical ids
/// call the system's hooks themselves.
///
/// ```
/// use particles::{Gravity, ParticleSystem, Particles, Simulation};
/// let mut p = Particles::new();
/// p.push_dynamic(1.0, [0.0; 3], [1.0, 0.0, 0.0]);
/// let sys = ParticleSystem::new(p, (Gravity::new([0.0, -9.8, 0.0]),));
/// let mut sim = Simulation::new(sys, "rk4", 0.01).unwrap();
/// let report = sim.run(1.0, 10, |_, _, _| {}).unwrap();
/// assert_eq!(report.steps, 100);
/// assert!((sim.x()[1] + 4.9).abs() < 1e-10); // rk4 is exact on a parabola
/// ```
pub struct Simulation<F: Force + 'static> {
    sys: FirstOrder<ParticleSystem<F>>,
    driver: Driver,
    id: String,
    dt: f64,
    t: f64,
    y: Vec<f64>,
    steps: u64,
    stats: StepStats,
}

impl<F: Force + 'static> Simulation<F> {
    /// Set up `sys` at its initial state with the integrator `id` and step `dt`.
    pub fn new(sys: ParticleSystem<F>, id: &str, dt: f64) -> Result<Self, ParticleError> {
        let driver = build_driver(id, sys.dof())?;
        Self::with_driver(sys, driver, id, dt)
    }

    /// Set up with a caller-supplied mechanical stepper.
    pub fn with_stepper(
        sys: ParticleSystem<F>,
        stepper: DynMechStepper,
        dt: f64,
    ) -> Result<Self, ParticleError> {
        let id = stepper.id().to_string();
        Self::with_driver(sys, Driver::Mechanical(stepper), &id, dt)
    }

    fn with_driver(
        sys: ParticleSystem<F>,
        driver: Driver,
        id: &str,
        dt: f64,
    ) -> Result<Self, ParticleError> {
        ode::error::check_dt(dt)?;
        let n = sys.dof();
        let mut y = Vec::with_capacity(2 * n);
        y.extend_from_slice(sys.particles().x0());
        y.extend_from_slice(sys.particles().v0());
        let (x, v) = y.split_at_mut(n);
        sys.prescribe(0.0, x, v);
        Ok(Simulation {
            sys: FirstOrder(sys),
            driver,
            id: id.to_string(),
            dt,
            t: 0.0,
            y,
            steps: 0,
            stats: StepStats::default(),
        })
    }

    /// The system.
    pub fn system(&self) -> &ParticleSystem<F> {
        &self.sys.0
    }

    /// Current time.
    pub fn t(&self) -> f64 {
        self.t
    }

    /// Current positions (flattened).
    pub fn x(&self) -> &[f64] {
        &self.y[..self.sys.0.dof()]
    }

    /// Current velocities (flattened).
    pub fn v(&self) -> &[f64] {
        &self.y[self.sys.0.dof()..]
    }

    /// Mutable positions and velocities (to set a custom initial state).
    pub fn state_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        let n = self.sys.0.dof();
        self.y.split_at_mut(n)
    }

    /// Invariants of the current state.
    pub fn invariants(&self) -> Invariants {
        self.sys.0.invariants(self.t, self.x(), self.v())
    }

    /// One step of size Δt.
    pub fn step(&mut self) -> Result<StepStats, ParticleError> {
        // Times are step counts × Δt (no drift from t += Δt); the step
        // actually taken is the exact difference (Sterbenz), so a stepper's
        // t + Δt lands on the same number the paths are evaluated at.
        let t = self.t;
        let t_next = (self.steps + 1) as f64 * self.dt;
        let dt = t_next - t;
        let n = self.sys.0.dof();
        self.sys.0.clear_depth();
        let stats = match &mut self.driver {
            Driver::First(s) => {
                let st = s
                    .step(&self.sys, t, dt, &mut self.y)
                    .map_err(|e| non_finite(e, n))?;
                let (x, v) = self.y.split_at_mut(n);
                self.sys.0.prescribe(t_next, x, v);
                self.sys
                    .0
                    .modify_velocity(VelocityHook::EndOfStep, t_next, x, v);
                st
            }
            Driver::Mechanical(s) => {
                let (x, v) = self.y.split_at_mut(n);
                s.step(&self.sys.0 as &dyn MechanicalSystem, t, dt, x, v)
                    .map_err(|e| non_finite(e, n))?
            }
        };
        self.steps += 1;
        self.stats += stats;
        self.t = t_next;
        Ok(stats)
    }

    /// Step until t ≥ `t_end` (whole steps of Δt), sampling invariants at the
    /// start, every `sample_every` steps (≥ 1) and at the end; `observe(t, x,
    /// v)` is called after every step (for frames).
    pub fn run(
        &mut self,
        t_end: f64,
        sample_every: usize,
        mut observe: impl FnMut(f64, &[f64], &[f64]),
    ) -> Result<RunReport, ParticleError> {
        let every = sample_every.max(1) as u64;
        let mut samples = vec![self.invariants()];
        let n_steps = ((t_end - self.t) / self.dt - 1e-9).ceil().max(0.0) as u64;
        for k in 1..=n_steps {
            self.step()?;
            observe(self.t, self.x(), self.v());
            if k % every == 0 || k == n_steps {
                samples.push(self.invariants());
            }
        }
        Ok(RunReport {
            integrator: self.id.clone(),
            dt: self.dt,
            steps: self.steps,
            stats: self.stats,
            samples,
        })
    }
}
