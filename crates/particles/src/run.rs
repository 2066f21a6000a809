//! Running a particle system with an integrator chosen by id and Δt, and
//! recording its invariants over time (energies, momentum, penetration) and
//! its energy ledger.

use ode::mechanical::{DynMechStepper, FirstOrder, MechCatalog, MechanicalSystem, VelocityHook};
use ode::{Catalog, DynStepper, OdeError, StepStats};
use serde::{Deserialize, Serialize};

use crate::emitter::Emitter;
use crate::error::ParticleError;
use crate::force::{Force, Power};
use crate::ledger::{EnergyBudget, EnergyLedger};
use crate::system::{Invariants, ParticleSystem};

enum Driver {
    /// Symplectic Euler over uniform forces in one pass ([`crate::fused`]).
    Fused,
    First(DynStepper),
    Mechanical(DynMechStepper),
}

/// Ids of every integrator a scene may name: the first-order catalog's and
/// the mechanical steppers'.
pub fn integrator_ids() -> Vec<String> {
    integrator_ids_in(Catalog::global(), &MechCatalog::standard())
}

/// The integrator ids of the given catalogs (first-order, then mechanical).
pub fn integrator_ids_in(first: &Catalog, mech: &MechCatalog) -> Vec<String> {
    let mut ids: Vec<String> = first.ids().map(str::to_string).collect();
    ids.extend(mech.ids().map(str::to_string));
    ids
}

fn build_driver(
    id: &str,
    dof: usize,
    first: &Catalog,
    mech: &MechCatalog,
) -> Result<Driver, ParticleError> {
    if mech.get(id).is_some() {
        return Ok(Driver::Mechanical(mech.build(id, dof)?));
    }
    match first.build(id, 2 * dof) {
        Ok(s) => Ok(Driver::First(s)),
        Err(OdeError::UnknownMethod { .. }) => Err(ParticleError::UnknownIntegrator {
            id: id.to_string(),
            known: integrator_ids_in(first, mech).join(", "),
        }),
        Err(e) => Err(e.into()),
    }
}

/// Name the particle of a stepper's non-finite component.
fn non_finite(e: OdeError, dof: usize) -> ParticleError {
    match e {
        OdeError::NonFinite { t, index, .. } => {
            let n = dof.max(1);
            ParticleError::NonFinite {
                t,
                particle: (index % n) / 3,
                quantity: if index < n { "position" } else { "velocity" },
            }
        }
        e => e.into(),
    }
}

/// An opt-in guard that ends a run with [`ParticleError::GuardTripped`] at
/// the first step past a bound (a blow-up should not run to the end
/// silently). JSON: `"guard": { "energy": 0.5, "stretch": 0.3 }`.
///
/// ```
/// use particles::Guard;
/// let g: Guard = serde_json::from_str(r#"{ "energy": 0.1 }"#).unwrap();
/// assert_eq!(g, Guard { energy: Some(0.1), stretch: None });
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Guard {
    /// Largest |residual| of the energy budget as a fraction of the energy
    /// scale (K(0) + |U(0)| + S(0) + energy fed in so far), > 0: energy the
    /// ledger cannot explain, i.e. made by the integrator. Checked every
    /// step (one energy evaluation per step).
    #[serde(default)]
    pub energy: Option<f64>,
    /// Largest relative spring extension (|d| − L)/L, > 0. Checked every
    /// step.
    #[serde(default)]
    pub stretch: Option<f64>,
}

impl Guard {
    /// `true` if any bound is set.
    pub fn is_on(&self) -> bool {
        self.energy.is_some() || self.stretch.is_some()
    }
}

/// Summary of a run: the integrator, the work done, the invariants over
/// time and the energy budget.
#[derive(Debug, Clone, Serialize)]
pub struct RunReport {
    /// Integrator id.
    pub integrator: String,
    /// How steps were taken: `fused` (one pass, [`crate::fused`]),
    /// `first_order` (a first-order stepper on y = (x, v)) or `mechanical`.
    pub driver: &'static str,
    /// Step size (s).
    pub dt: f64,
    /// Steps taken.
    pub steps: u64,
    /// Summed step statistics.
    pub stats: StepStats,
    /// Invariants at the start, every `sample_every` steps, and at the end.
    pub samples: Vec<Invariants>,
    /// Where the energy went ([`crate::ledger`]).
    pub energy: EnergyBudget,
}

/// A particle system with its state and integrator.
///
/// First-order ids (any in `ode::Catalog::standard()`) step y = (x, v)
/// through [`FirstOrder`]; after each step the kinematic particles are put
/// on their paths and the collision hook (end of step) runs. Mechanical ids
/// call the system's hooks themselves. `symplectic_euler` over forces that
/// are uniform ([`crate::force::Uniform`]: gravity, drag, uniform wind)
/// runs as one fused pass. Every path checks the state after the collision
/// response: a non-finite one is [`ParticleError::NonFinite`] naming the
/// particle and the time.
///
/// The simulation takes the initial state out of the system's particles
/// (it becomes its state; no copy is kept).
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
/// assert!(report.energy.relative_residual < 1e-11); // and conserves E here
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
    keep_start: bool,
    guard: Guard,
    emitters: Vec<Emitter>,
    /// Force power at the current state (the trapezoid's left end).
    power: Power,
    /// Ledger of the force terms and emitters (contacts live in the system).
    forces_ledger: EnergyLedger,
    e0: f64,
    scale0: f64,
    samples: Vec<Invariants>,
}

impl<F: Force + 'static> Simulation<F> {
    /// Set up `sys` at its initial state with the integrator `id` and step `dt`.
    pub fn new(sys: ParticleSystem<F>, id: &str, dt: f64) -> Result<Self, ParticleError> {
        // The built-in symplectic Euler on forces that are uniform per
        // particle runs as one fused pass (bit for bit the layered step).
        if id == "symplectic_euler" && sys.forces.uniform(0.0).complete {
            return Self::with_driver(sys, Driver::Fused, id, dt);
        }
        Self::with_catalogs(sys, id, dt, Catalog::global(), &MechCatalog::standard())
    }

    /// [`Simulation::new`] looking `id` up in the given catalogs, so a
    /// method registered there runs a scene like a built-in one:
    /// mechanical schemes first, then first-order methods on (x, v). Never
    /// fused (the catalog's entry is what runs).
    pub fn with_catalogs(
        sys: ParticleSystem<F>,
        id: &str,
        dt: f64,
        first: &Catalog,
        mech: &MechCatalog,
    ) -> Result<Self, ParticleError> {
        let driver = build_driver(id, sys.dof(), first, mech)?;
        Self::with_driver(sys, driver, id, dt)
    }

    /// Set up with a caller-supplied mechanical stepper (never fused).
    pub fn with_stepper(
        sys: ParticleSystem<F>,
        stepper: DynMechStepper,
        dt: f64,
    ) -> Result<Self, ParticleError> {
        let id = stepper.id().to_string();
        Self::with_driver(sys, Driver::Mechanical(stepper), &id, dt)
    }

    fn with_driver(
        mut sys: ParticleSystem<F>,
        driver: Driver,
        id: &str,
        dt: f64,
    ) -> Result<Self, ParticleError> {
        ode::error::check_dt(dt)?;
        let n = sys.dof();
        let (mut y, v0) = sys.particles_mut().take_initial_state();
        if y.len() != n || v0.len() != n {
            return Err(ParticleError::OutOfRange {
                field: "particles".into(),
                value: format!(
                    "{} initial coordinates for {} particles",
                    y.len() / 3,
                    n / 3
                ),
                allowed: "an initial state not yet taken by another simulation",
            });
        }
        y.extend_from_slice(&v0);
        drop(v0);
        let (x, v) = y.split_at_mut(n);
        sys.prescribe(0.0, x, v);
        // The sticking correction needs the step's start positions; the
        // fused pass keeps them in registers, other paths in a buffer.
        let fused_alone = matches!(driver, Driver::Fused) && sys.ball_contacts().is_none();
        let keep_start = sys.has_static_friction() && !fused_alone;
        let power = sys.forces.power(sys.particles(), 0.0, x, v);
        let mut sim = Simulation {
            sys: FirstOrder(sys),
            driver,
            id: id.to_string(),
            dt,
            t: 0.0,
            y,
            steps: 0,
            stats: StepStats::default(),
            keep_start,
            guard: Guard::default(),
            emitters: Vec::new(),
            power,
            forces_ledger: EnergyLedger::default(),
            e0: 0.0,
            scale0: 0.0,
            samples: Vec::new(),
        };
        sim.reset_budget();
        Ok(sim)
    }

    fn reset_budget(&mut self) {
        let i = self.sys.0.invariants(self.t, self.x(), self.v());
        self.e0 = i.total;
        self.scale0 = i.kinetic + i.potential.abs() + i.spring.abs();
    }

    /// End the run at the first step past the guard's bounds.
    pub fn with_guard(mut self, guard: Guard) -> Self {
        self.guard = guard;
        self
    }

    /// Let `emitters` give birth to (and retire) particles of their pools
    /// after every step.
    pub fn with_emitters(mut self, emitters: Vec<Emitter>) -> Self {
        self.emitters = emitters;
        let t = self.t;
        self.update_emitters(t);
        // The births at t₀ are part of E(0), not energy carried in later:
        // counting them in `emitted` too would start the budget at −E(0).
        self.restart_budget();
        self
    }

    /// The emitters.
    pub fn emitters(&self) -> &[Emitter] {
        &self.emitters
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

    /// Mutable positions and velocities (to set a custom initial state;
    /// the energy budget restarts from the state as it is after the next
    /// call to [`Simulation::restart_budget`]).
    pub fn state_mut(&mut self) -> (&mut [f64], &mut [f64]) {
        let n = self.sys.0.dof();
        self.y.split_at_mut(n)
    }

    /// Take the current state as E(0) of the energy budget (after editing
    /// it with [`Simulation::state_mut`]).
    pub fn restart_budget(&mut self) {
        let n = self.sys.0.dof();
        let (x, v) = self.y.split_at(n);
        self.power = self
            .sys
            .0
            .forces
            .power(self.sys.0.particles(), self.t, x, v);
        self.forces_ledger = EnergyLedger::default();
        self.reset_budget();
    }

    /// The ledger now: force and emitter terms plus the contacts'.
    pub fn ledger(&self) -> EnergyLedger {
        let c = self.sys.0.contact_energy();
        let mut l = self.forces_ledger;
        l.collisions += c.collisions;
        l.friction += c.friction;
        l.kinematic_work += c.kinematic_work;
        l
    }

    /// Invariants of the current state with the ledger.
    pub fn invariants(&self) -> Invariants {
        let mut i = self.sys.0.invariants(self.t, self.x(), self.v());
        i.ledger = self.ledger();
        i.residual = i.total + i.ledger.dissipated() - i.ledger.fed_in() - self.e0;
        i
    }

    /// The energy scale residuals are judged against.
    fn scale(&self, ledger: &EnergyLedger) -> f64 {
        self.scale0 + ledger.fed_in().max(0.0)
    }

    /// The report of the samples recorded by the last [`Simulation::run`]
    /// (up to its failure, if it failed).
    pub fn report(&self) -> RunReport {
        let last = self.samples.last().copied().unwrap_or_default();
        let max_abs_residual = self
            .samples
            .iter()
            .map(|s| s.residual.abs())
            .fold(0.0, f64::max);
        let scale = self.scale(&last.ledger);
        RunReport {
            integrator: self.id.clone(),
            driver: match self.driver {
                Driver::Fused => "fused",
                Driver::First(_) => "first_order",
                Driver::Mechanical(_) => "mechanical",
            },
            dt: self.dt,
            steps: self.steps,
            stats: self.stats,
            samples: self.samples.clone(),
            energy: EnergyBudget {
                initial: self.e0,
                last: last.total,
                ledger: last.ledger,
                dissipated: last.ledger.dissipated(),
                fed_in: last.ledger.fed_in(),
                residual: last.residual,
                max_abs_residual,
                scale,
                relative_residual: if scale > 0.0 {
                    max_abs_residual / scale
                } else if max_abs_residual == 0.0 {
                    0.0
                } else {
                    f64::INFINITY
                },
            },
        }
    }

    fn update_emitters(&mut self, t: f64) -> usize {
        if self.emitters.is_empty() {
            return 0;
        }
        let n = self.sys.0.dof();
        let (x, v) = self.y.split_at_mut(n);
        let sys = &mut self.sys.0;
        // Births and deaths change E by the energy the particles carry.
        let before = sys.invariants(t, x, v).total;
        let mut changed = 0;
        for e in &mut self.emitters {
            changed += e.update(t, sys.particles_mut(), x, v);
        }
        if changed > 0 {
            self.forces_ledger.emitted += sys.invariants(t, x, v).total - before;
            self.power = sys.forces.power(sys.particles(), t, x, v);
        }
        changed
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
        {
            let (x, _) = self.y.split_at(n);
            self.sys.0.begin_step(t, dt, x, self.keep_start);
        }
        let mut moments = None;
        let stats = match &mut self.driver {
            Driver::Fused => {
                let sys = &self.sys.0;
                let u = sys.forces.uniform(t);
                let alone = sys.ball_contacts().is_none();
                let (x, v) = self.y.split_at_mut(n);
                let pass = crate::fused::step(sys, &u, t_next, dt, x, v, alone);
                let mut bad = pass.non_finite;
                if alone {
                    sys.prescribe(t_next, x, v);
                    moments = Some(pass.moments);
                } else {
                    sys.modify_velocity(VelocityHook::EndOfStep, t_next, x, v);
                    sys.prescribe(t_next, x, v);
                    bad = crate::fused::first_non_finite(x, v);
                }
                if let Some((particle, quantity)) = bad {
                    return Err(ParticleError::NonFinite {
                        t: t_next,
                        particle,
                        quantity,
                    });
                }
                StepStats {
                    rhs_evals: 1,
                    ..StepStats::default()
                }
            }
            Driver::First(s) => {
                let st = s
                    .step(&self.sys, t, dt, &mut self.y)
                    .map_err(|e| non_finite(e, n))?;
                let (x, v) = self.y.split_at_mut(n);
                self.sys.0.prescribe(t_next, x, v);
                self.sys
                    .0
                    .modify_velocity(VelocityHook::EndOfStep, t_next, x, v);
                self.sys.0.prescribe(t_next, x, v);
                // The stepper checked its own result; the response may
                // still have overflowed.
                if let Some((particle, quantity)) = crate::fused::first_non_finite(x, v) {
                    return Err(ParticleError::NonFinite {
                        t: t_next,
                        particle,
                        quantity,
                    });
                }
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
        if self.update_emitters(t_next) > 0 {
            moments = None;
            if let Driver::First(s) = &mut self.driver {
                s.reset();
            } else if let Driver::Mechanical(s) = &mut self.driver {
                s.reset();
            }
        }
        // Trapezoidal rule for the force terms of the ledger.
        let (x, v) = self.y.split_at(n);
        let sys = &self.sys.0;
        let p1 = match moments {
            Some(m) => sys.forces.uniform_power(t_next, &m),
            None => sys.forces.power(sys.particles(), t_next, x, v),
        };
        let p0 = std::mem::replace(&mut self.power, p1);
        let l = &mut self.forces_ledger;
        l.drag += 0.5 * dt * (p0.drag + p1.drag);
        l.damping += 0.5 * dt * (p0.damping + p1.damping);
        l.external_work += 0.5 * dt * (p0.external + p1.external);
        l.kinematic_work += 0.5 * dt * (p0.kinematic + p1.kinematic);
        if self.guard.is_on() {
            self.check_guard()?;
        }
        Ok(stats)
    }

    fn check_guard(&self) -> Result<(), ParticleError> {
        let trip = |what, value: f64, bound| ParticleError::GuardTripped {
            what,
            value,
            bound,
            t: self.t,
            step: self.steps,
        };
        if let Some(bound) = self.guard.energy {
            let i = self.invariants();
            let scale = self.scale(&i.ledger);
            let value = i.residual.abs() / scale.max(f64::MIN_POSITIVE);
            if value.is_nan() || value > bound {
                return Err(trip("energy", value, bound));
            }
        }
        if let Some(bound) = self.guard.stretch
            && let Some(s) = self.sys.0.forces.max_stretch(self.x())
            && (s.is_nan() || s > bound)
        {
            return Err(trip("stretch", s, bound));
        }
        Ok(())
    }

    /// Step until t ≥ `t_end` (whole steps of Δt), sampling invariants at the
    /// start, every `sample_every` steps (≥ 1) and at the end; `observe(t, x,
    /// v)` is called after every step (for frames). On an error the samples
    /// so far stay available through [`Simulation::report`].
    pub fn run(
        &mut self,
        t_end: f64,
        sample_every: usize,
        mut observe: impl FnMut(f64, &[f64], &[f64]),
    ) -> Result<RunReport, ParticleError> {
        self.run_with(t_end, sample_every, |s| observe(s.t, s.x(), s.v()))
    }

    /// [`Simulation::run`] with an observer that sees the whole simulation
    /// after every step (its particles' attributes too, e.g. emitters'
    /// births).
    pub fn run_with(
        &mut self,
        t_end: f64,
        sample_every: usize,
        mut observe: impl FnMut(&Self),
    ) -> Result<RunReport, ParticleError> {
        let every = sample_every.max(1) as u64;
        self.samples.clear();
        let first = self.invariants();
        self.samples.push(first);
        let n_steps = ((t_end - self.t) / self.dt - 1e-9).ceil().max(0.0) as u64;
        for k in 1..=n_steps {
            if let Err(e) = self.step() {
                let last = self.invariants();
                self.samples.push(last);
                return Err(e);
            }
            observe(self);
            if k % every == 0 || k == n_steps {
                let s = self.invariants();
                self.samples.push(s);
            }
        }
        Ok(self.report())
    }
}
