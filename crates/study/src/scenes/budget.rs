//! The energy budget of a scene run: E(t) + dissipated(t) − work in(t)
//! against E(0).
//!
//! The total energy E = kinetic + potential + spring is not an invariant of
//! the shipped scenes — collisions, drag and spring damping remove energy,
//! wind and moving kinematic bodies add it — so a drift column would measure
//! physics, not the integrator. The budget accounts for every such term and
//! leaves the integrator's own energy error as the residual:
//!
//! - collisions: the change of E across every velocity hook the stepper
//!   calls (the lecture's steps 2 and 5: impulses, friction, projection);
//!   a hook that removes energy counts as dissipation, one that adds it (a
//!   moving kinematic body pushing, a particle projected out of a surface)
//!   as work in;
//! - drag, wind and spring damping: the power Σᵢ Fᵢ·vᵢ of each force on the
//!   dynamic particles, integrated by the trapezoidal rule over the steps
//!   (spring damping is F_springs(x, v) − F_springs(x, 0));
//! - kinematic particles: −Σ F·v over the forces the system exerts on them
//!   (their prescribed motion does work through springs and fields).
//!
//! The run replays the scene's integrator step by step through a wrapper
//! system that records the hooks (the same calls `particles::Simulation`
//! makes), so the budget is computed from the public API alone.

use std::cell::Cell;

use ode::mechanical::{FirstOrder, MechanicalSystem, VelocityHook};
use ode::{Catalog, OdeError};
use serde::{Deserialize, Serialize};

use particles::scene::SceneForces;
use particles::{Force, ParticleSystem, Scene};

/// The budget of one run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Budget {
    /// E(0) (J).
    pub e0: f64,
    /// E(t_end) (J).
    pub e_end: f64,
    /// Net energy change at collision hooks (J; negative = dissipated).
    pub collisions: f64,
    /// The part of it from hooks that added energy (J, ≥ 0).
    pub collisions_in: f64,
    /// Work of drag (J).
    pub drag: f64,
    /// Work of spring damping (J).
    pub damping: f64,
    /// Work of wind (J).
    pub wind: f64,
    /// Work done by kinematic particles (J).
    pub kinematic: f64,
    /// Energy removed: by the hooks that removed energy, drag and damping (J).
    pub dissipated: f64,
    /// Energy put in: by the hooks that added energy, wind and kinematic
    /// particles (J).
    pub work_in: f64,
    /// max over the run of |E(t) + dissipated(t) − work in(t) − E(0)| (J).
    pub max_residual: f64,
    /// The scale the residual is measured against: the largest of |E(0)|,
    /// |E(t)|, the energy dissipated and the work in (J).
    pub scale: f64,
    /// `max_residual / scale`: the integrator's energy error as a fraction
    /// of the energy in play.
    pub relative_residual: f64,
    /// (t, E, dissipated, work in), every `sample_every` steps.
    pub samples: Vec<(f64, f64, f64, f64)>,
}

/// The scene's system with a record of the energy changed at hooks.
struct Ledger {
    sys: ParticleSystem<SceneForces>,
    hook: Cell<f64>,
    hook_in: Cell<f64>,
}

impl MechanicalSystem for Ledger {
    fn dof(&self) -> usize {
        self.sys.dof()
    }
    fn inv_mass(&self) -> &[f64] {
        self.sys.inv_mass()
    }
    fn force(&self, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        self.sys.force(t, x, v, f)
    }
    fn velocity_dependent(&self) -> bool {
        self.sys.velocity_dependent()
    }
    fn prescribe(&self, t: f64, x: &mut [f64], v: &mut [f64]) {
        self.sys.prescribe(t, x, v)
    }
    fn force_dx(&self, t: f64, x: &[f64], v: &[f64], dx: &[f64], out: &mut [f64]) -> bool {
        self.sys.force_dx(t, x, v, dx, out)
    }
    fn force_dv(&self, t: f64, x: &[f64], v: &[f64], dv: &[f64], out: &mut [f64]) -> bool {
        self.sys.force_dv(t, x, v, dv, out)
    }
    fn force_dx_diagonal(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.sys.force_dx_diagonal(t, x, v, out)
    }
    fn force_dv_diagonal(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.sys.force_dv_diagonal(t, x, v, out)
    }
    fn force_jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        self.sys.force_jacobian_pattern()
    }
    fn force_dx_values(&self, t: f64, x: &[f64], v: &[f64], values: &mut [f64]) -> bool {
        self.sys.force_dx_values(t, x, v, values)
    }
    fn force_dv_values(&self, t: f64, x: &[f64], v: &[f64], values: &mut [f64]) -> bool {
        self.sys.force_dv_values(t, x, v, values)
    }
    fn linear_in_v(&self) -> bool {
        self.sys.linear_in_v()
    }
    fn modify_velocity(&self, hook: VelocityHook, t: f64, x: &mut [f64], v: &mut [f64]) {
        let e0 = self.sys.invariants(t, x, v).total;
        self.sys.modify_velocity(hook, t, x, v);
        let e1 = self.sys.invariants(t, x, v).total;
        self.hook.set(self.hook.get() + e1 - e0);
        if e1 > e0 {
            self.hook_in.set(self.hook_in.get() + e1 - e0);
        }
    }
}

/// Powers at one state: (drag, damping, wind, kinematic) in W.
fn powers(sys: &ParticleSystem<SceneForces>, t: f64, x: &[f64], v: &[f64]) -> [f64; 4] {
    let p = sys.particles();
    let n = x.len();
    let w = p.inv_mass_dof();
    let dyn_power = |f: &[f64]| -> f64 {
        f.iter()
            .zip(v)
            .zip(w)
            .filter(|(_, w)| **w > 0.0)
            .map(|((f, v), _)| f * v)
            .sum()
    };
    let kin_power = |f: &[f64]| -> f64 {
        f.iter()
            .zip(v)
            .zip(w)
            .filter(|(_, w)| **w == 0.0)
            .map(|((f, v), _)| -f * v)
            .sum()
    };
    let forces = &sys.forces;
    let mut f = vec![0.0; n];
    let mut each = |force: &dyn Fn(&mut [f64])| {
        f.fill(0.0);
        force(&mut f);
        f.clone()
    };
    let drag = each(&|f| forces.2.accumulate(p, t, x, v, f));
    let wind = each(&|f| forces.1.accumulate(p, t, x, v, f));
    let springs_v = each(&|f| forces.4.accumulate(p, t, x, v, f));
    let zero = vec![0.0; n];
    let springs_0 = each(&|f| forces.4.accumulate(p, t, x, &zero, f));
    let damping: Vec<f64> = springs_v
        .iter()
        .zip(&springs_0)
        .map(|(a, b)| a - b)
        .collect();
    let internal = each(&|f| {
        forces.3.accumulate(p, t, x, v, f);
        forces.4.accumulate(p, t, x, v, f);
        forces.5.accumulate(p, t, x, v, f);
    });
    [
        dyn_power(&drag),
        dyn_power(&damping),
        dyn_power(&wind),
        kin_power(&internal),
    ]
}

/// Replay `scene` with its integrator for `t_end` and account its energy.
pub fn budget(scene: &Scene, t_end: f64) -> Result<Budget, OdeError> {
    let spec = &scene.spec;
    let dt = spec.dt;
    let ledger = Ledger {
        sys: scene.system.clone(),
        hook: Cell::new(0.0),
        hook_in: Cell::new(0.0),
    };
    let dof = ledger.dof();
    let mut x = ledger.sys.particles().x0().to_vec();
    let mut v = ledger.sys.particles().v0().to_vec();
    ledger.sys.prescribe(0.0, &mut x, &mut v);
    let mech = ode::mechanical::catalog()
        .into_iter()
        .find(|e| e.id == spec.integrator);
    let fo = FirstOrder(ledger);
    let (mut mstep, mut fstep) = match mech {
        Some(e) => (Some((e.build)(dof)?), None),
        None => (
            None,
            Some(Catalog::standard().build(&spec.integrator, 2 * dof)?),
        ),
    };
    let mut y = vec![0.0; 2 * dof];
    let n_steps = (t_end / dt - 1e-9).ceil().max(0.0) as u64;
    let energy = |x: &[f64], v: &[f64], t: f64| fo.0.sys.invariants(t, x, v).total;
    let e0 = energy(&x, &v, 0.0);
    let mut acc = [0.0f64; 4];
    let mut p_prev = powers(&fo.0.sys, 0.0, &x, &v);
    let mut max_residual = 0.0f64;
    let mut samples = vec![(0.0, e0, 0.0, 0.0)];
    let every = spec.output.sample_every.max(1) as u64;
    let mut e = e0;
    let (mut dissipated, mut work_in) = (0.0, 0.0);
    for k in 0..n_steps {
        let t = k as f64 * dt;
        let t1 = (k + 1) as f64 * dt;
        let h = t1 - t;
        if let Some(s) = mstep.as_mut() {
            s.step(&fo.0 as &dyn MechanicalSystem, t, h, &mut x, &mut v)?;
        } else if let Some(s) = fstep.as_mut() {
            y[..dof].copy_from_slice(&x);
            y[dof..].copy_from_slice(&v);
            s.step(&fo, t, h, &mut y)?;
            x.copy_from_slice(&y[..dof]);
            v.copy_from_slice(&y[dof..]);
            fo.0.sys.prescribe(t1, &mut x, &mut v);
            fo.0.modify_velocity(VelocityHook::EndOfStep, t1, &mut x, &mut v);
        }
        let p = powers(&fo.0.sys, t1, &x, &v);
        for i in 0..4 {
            acc[i] += 0.5 * h * (p[i] + p_prev[i]);
        }
        p_prev = p;
        e = energy(&x, &v, t1);
        let (net, added) = (fo.0.hook.get(), fo.0.hook_in.get());
        dissipated = -((net - added) + acc[0] + acc[1]);
        work_in = added + acc[2] + acc[3];
        max_residual = max_residual.max((e + dissipated - work_in - e0).abs());
        if (k + 1) % every == 0 || k + 1 == n_steps {
            samples.push((t1, e, dissipated, work_in));
        }
    }
    let emax = samples.iter().fold(e0.abs(), |m, s| m.max(s.1.abs()));
    let scale = emax.max(dissipated.abs()).max(work_in.abs()).max(1e-300);
    Ok(Budget {
        e0,
        e_end: e,
        collisions: fo.0.hook.get(),
        collisions_in: fo.0.hook_in.get(),
        drag: acc[0],
        damping: acc[1],
        wind: acc[2],
        kinematic: acc[3],
        dissipated,
        work_in,
        max_residual,
        scale,
        relative_residual: max_residual / scale,
        samples,
    })
}
