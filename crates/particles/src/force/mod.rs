//! Forces (slides "Types of Forces" to "Spring Force (with damping)").
//!
//! Every force is one type implementing [`Force`]: it *adds* its
//! contribution to a force buffer and, where it can, its Jacobian products
//! (∂F/∂x)·dx and (∂F/∂v)·dv for the implicit schemes, its stored energy,
//! and the power it dissipates or feeds in (for the [energy
//! ledger](crate::ledger)). Forces compose two ways:
//! - statically: `()`, tuples and `Option<F>` are forces, so a
//!   `ParticleSystem<(Gravity, Springs)>` runs exactly those two loops;
//! - dynamically: a [`ForceList`] of boxed forces, which is what JSON scenes
//!   build from the [`registry`]. A new force is one file (the type, its
//!   JSON spec and a [`ForceEntry`]) plus one line in [`registry`]; it is
//!   then available to every scene, drawn if it links particles
//!   ([`Force::for_each_link`]) and counted in the ledger.

mod drag;
mod field;
mod gravity;
mod magnet;
mod pairwise;
mod propulsion;
mod registry;
mod sheet;
mod spring;
mod wind;

pub use drag::Drag;
pub use field::Field;
pub use gravity::Gravity;
pub use magnet::Magnets;
pub use pairwise::Pairwise;
pub use propulsion::Propulsion;
pub use registry::{BuildCtx, ForceEntry, registry};
pub use sheet::Sheet;
pub use spring::{Spring, Springs};
pub use wind::Wind;

use serde::Serialize;

use crate::store::Particles;
use crate::v3::{V3, add};

/// Energy stored by forces at one state (for the run invariants).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Energy {
    /// Potential energy of conservative fields (gravity, magnets, pairwise),
    /// in J, relative to each force's documented zero.
    pub potential: f64,
    /// Elastic energy of springs ½k(|d| − L)², in J.
    pub spring: f64,
}

impl std::ops::Add for Energy {
    type Output = Energy;
    fn add(self, o: Energy) -> Energy {
        Energy {
            potential: self.potential + o.potential,
            spring: self.spring + o.spring,
        }
    }
}

/// Power of a force at one state (W), split for the energy ledger: what
/// it turns into heat and what it feeds in from outside the system. A
/// conservative force has neither (its work is the change of its
/// [`Force::energy`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Power {
    /// Dissipated by drag relative to the air, ≥ 0.
    pub drag: f64,
    /// Dissipated by spring dampers, ≥ 0.
    pub damping: f64,
    /// Fed in by time-dependent or external forces (wind, moving air,
    /// self-propulsion); signed.
    pub external: f64,
    /// Fed in by kinematic particles through forces (a spring pulled by a
    /// particle on a path): −Σ F_k·v_k over kinematic particles k.
    pub kinematic: f64,
}

impl std::ops::Add for Power {
    type Output = Power;
    fn add(self, o: Power) -> Power {
        Power {
            drag: self.drag + o.drag,
            damping: self.damping + o.damping,
            external: self.external + o.external,
            kinematic: self.kinematic + o.kinematic,
        }
    }
}

/// The part of a force that is the same affine function of the velocity
/// for every dynamic particle i: Fᵢ = mᵢ`accel` + `force` − `damping`·vᵢ
/// (gravity, still-air drag, uniform wind). When it is all of the force
/// (`complete`), a symplectic Euler step runs as one fused pass
/// ([`crate::Simulation`]); `accel` + `force`/m is also the acceleration
/// that presses a resting particle onto a surface.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Uniform {
    /// Acceleration (m/s²) shared by every particle (gravity).
    pub accel: V3,
    /// Force (N) shared by every particle (uniform wind).
    pub force: V3,
    /// Linear drag coefficient (kg/s).
    pub damping: f64,
    /// The force is exactly this (nothing particle-specific on top).
    pub complete: bool,
}

impl Uniform {
    /// Nothing uniform, and that is all of it (the empty force).
    pub const ZERO: Uniform = Uniform {
        accel: [0.0; 3],
        force: [0.0; 3],
        damping: 0.0,
        complete: true,
    };
    /// No uniform part, and the force is not uniform.
    pub const NONE: Uniform = Uniform {
        complete: false,
        ..Uniform::ZERO
    };
}

impl std::ops::Add for Uniform {
    type Output = Uniform;
    fn add(self, o: Uniform) -> Uniform {
        Uniform {
            accel: add(self.accel, o.accel),
            force: add(self.force, o.force),
            damping: self.damping + o.damping,
            complete: self.complete && o.complete,
        }
    }
}

/// Velocity moments of the dynamic particles at one state, from which a
/// fused step computes the power of a uniform force without another pass
/// ([`Force::uniform_power`]).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Moments {
    /// Number of dynamic particles.
    pub n: f64,
    /// Σ v (m/s).
    pub s1: V3,
    /// Σ |v|² (m²/s²).
    pub s2: f64,
}

/// A force acting on a particle system, accumulated into a flat force
/// buffer (three entries per particle).
///
/// Kinematic particles (inverse mass 0) may receive force entries; the
/// system zeroes them (an infinite mass does not accelerate).
///
/// ```
/// use particles::{Force, Gravity, Particles};
/// let mut p = Particles::new();
/// p.push_dynamic(2.0, [0.0; 3], [0.0; 3]);
/// let mut f = [0.0; 3];
/// Gravity::new([0.0, -9.8, 0.0]).accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
/// assert_eq!(f, [0.0, -19.6, 0.0]);
/// ```
pub trait Force: std::fmt::Debug {
    /// Add F(t, x, v) into `f`.
    fn accumulate(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], f: &mut [f64]);

    /// Add (∂F/∂x)·dx into `out`; `false` if this force cannot.
    fn add_dx(
        &self,
        p: &Particles,
        t: f64,
        x: &[f64],
        v: &[f64],
        dx: &[f64],
        out: &mut [f64],
    ) -> bool {
        let _ = (p, t, x, v, dx, out);
        false
    }

    /// Add (∂F/∂v)·dv into `out`; `false` if this force cannot. The default
    /// is right for velocity-independent forces (nothing to add).
    fn add_dv(
        &self,
        p: &Particles,
        t: f64,
        x: &[f64],
        v: &[f64],
        dv: &[f64],
        out: &mut [f64],
    ) -> bool {
        let _ = (p, t, x, v, dv, out);
        !self.velocity_dependent()
    }

    /// Add diag(∂F/∂v) into `out` (the Jacobi preconditioner of the
    /// implicit velocity solves); `false` if this force cannot.
    fn add_dv_diagonal(
        &self,
        p: &Particles,
        t: f64,
        x: &[f64],
        v: &[f64],
        out: &mut [f64],
    ) -> bool {
        let _ = (p, t, x, v, out);
        !self.velocity_dependent()
    }

    /// `true` if F depends on v (drag, damped springs).
    fn velocity_dependent(&self) -> bool {
        false
    }

    /// `true` if F is affine in v (then an implicit velocity solve is one
    /// linear system). Velocity-independent forces are.
    fn linear_in_v(&self) -> bool {
        !self.velocity_dependent()
    }

    /// Stored energy at (t, x); non-conservative forces return zero.
    fn energy(&self, p: &Particles, t: f64, x: &[f64]) -> Energy {
        let _ = (p, t, x);
        Energy::default()
    }

    /// Dissipated and fed-in power at (t, x, v); conservative forces
    /// return zero (the default).
    fn power(&self, p: &Particles, t: f64, x: &[f64], v: &[f64]) -> Power {
        let _ = (p, t, x, v);
        Power::default()
    }

    /// The uniform part of the force at time t (see [`Uniform`]); the
    /// default says "nothing uniform, not uniform".
    fn uniform(&self, t: f64) -> Uniform {
        let _ = t;
        Uniform::NONE
    }

    /// [`Force::power`] of a force whose [`Force::uniform`] is complete,
    /// from the velocity moments alone (equal to `power` up to rounding;
    /// the default, zero, is right for conservative uniform forces).
    fn uniform_power(&self, t: f64, m: &Moments) -> Power {
        let _ = (t, m);
        Power::default()
    }

    /// Call `each(a, b)` for every pair of particles the force links
    /// (springs), for drawing.
    fn for_each_link(&self, each: &mut dyn FnMut(usize, usize)) {
        let _ = each;
    }

    /// Largest relative extension (|d| − L)/L over the force's springs of
    /// positive rest length at x, if it has any (for the stretch guard).
    fn max_stretch(&self, x: &[f64]) -> Option<f64> {
        let _ = x;
        None
    }
}

impl Force for () {
    fn accumulate(&self, _: &Particles, _: f64, _: &[f64], _: &[f64], _: &mut [f64]) {}
    fn add_dx(
        &self,
        _: &Particles,
        _: f64,
        _: &[f64],
        _: &[f64],
        _: &[f64],
        _: &mut [f64],
    ) -> bool {
        true
    }
    fn uniform(&self, _: f64) -> Uniform {
        Uniform::ZERO
    }
}

impl<F: Force + ?Sized> Force for Box<F> {
    fn accumulate(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        (**self).accumulate(p, t, x, v, f)
    }
    fn add_dx(
        &self,
        p: &Particles,
        t: f64,
        x: &[f64],
        v: &[f64],
        d: &[f64],
        o: &mut [f64],
    ) -> bool {
        (**self).add_dx(p, t, x, v, d, o)
    }
    fn add_dv(
        &self,
        p: &Particles,
        t: f64,
        x: &[f64],
        v: &[f64],
        d: &[f64],
        o: &mut [f64],
    ) -> bool {
        (**self).add_dv(p, t, x, v, d, o)
    }
    fn add_dv_diagonal(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], o: &mut [f64]) -> bool {
        (**self).add_dv_diagonal(p, t, x, v, o)
    }
    fn velocity_dependent(&self) -> bool {
        (**self).velocity_dependent()
    }
    fn linear_in_v(&self) -> bool {
        (**self).linear_in_v()
    }
    fn energy(&self, p: &Particles, t: f64, x: &[f64]) -> Energy {
        (**self).energy(p, t, x)
    }
    fn power(&self, p: &Particles, t: f64, x: &[f64], v: &[f64]) -> Power {
        (**self).power(p, t, x, v)
    }
    fn uniform(&self, t: f64) -> Uniform {
        (**self).uniform(t)
    }
    fn uniform_power(&self, t: f64, m: &Moments) -> Power {
        (**self).uniform_power(t, m)
    }
    fn for_each_link(&self, each: &mut dyn FnMut(usize, usize)) {
        (**self).for_each_link(each)
    }
    fn max_stretch(&self, x: &[f64]) -> Option<f64> {
        (**self).max_stretch(x)
    }
}

impl<F: Force> Force for Option<F> {
    fn accumulate(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        if let Some(g) = self {
            g.accumulate(p, t, x, v, f);
        }
    }
    fn add_dx(
        &self,
        p: &Particles,
        t: f64,
        x: &[f64],
        v: &[f64],
        d: &[f64],
        o: &mut [f64],
    ) -> bool {
        self.as_ref().is_none_or(|g| g.add_dx(p, t, x, v, d, o))
    }
    fn add_dv(
        &self,
        p: &Particles,
        t: f64,
        x: &[f64],
        v: &[f64],
        d: &[f64],
        o: &mut [f64],
    ) -> bool {
        self.as_ref().is_none_or(|g| g.add_dv(p, t, x, v, d, o))
    }
    fn add_dv_diagonal(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], o: &mut [f64]) -> bool {
        self.as_ref()
            .is_none_or(|g| g.add_dv_diagonal(p, t, x, v, o))
    }
    fn velocity_dependent(&self) -> bool {
        self.as_ref().is_some_and(|g| g.velocity_dependent())
    }
    fn linear_in_v(&self) -> bool {
        self.as_ref().is_none_or(|g| g.linear_in_v())
    }
    fn energy(&self, p: &Particles, t: f64, x: &[f64]) -> Energy {
        self.as_ref().map(|g| g.energy(p, t, x)).unwrap_or_default()
    }
    fn power(&self, p: &Particles, t: f64, x: &[f64], v: &[f64]) -> Power {
        self.as_ref()
            .map(|g| g.power(p, t, x, v))
            .unwrap_or_default()
    }
    fn uniform(&self, t: f64) -> Uniform {
        self.as_ref().map_or(Uniform::ZERO, |g| g.uniform(t))
    }
    fn uniform_power(&self, t: f64, m: &Moments) -> Power {
        self.as_ref()
            .map(|g| g.uniform_power(t, m))
            .unwrap_or_default()
    }
    fn for_each_link(&self, each: &mut dyn FnMut(usize, usize)) {
        if let Some(g) = self {
            g.for_each_link(each);
        }
    }
    fn max_stretch(&self, x: &[f64]) -> Option<f64> {
        self.as_ref().and_then(|g| g.max_stretch(x))
    }
}

fn max_opt(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.max(b)),
        (a, b) => a.or(b),
    }
}

macro_rules! tuple_force {
    ($($name:ident . $idx:tt),+) => {
        impl<$($name: Force),+> Force for ($($name,)+) {
            fn accumulate(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
                $(self.$idx.accumulate(p, t, x, v, f);)+
            }
            fn add_dx(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], d: &[f64], o: &mut [f64]) -> bool {
                // Non-short-circuit `&`: every member must add its part.
                true $(& self.$idx.add_dx(p, t, x, v, d, o))+
            }
            fn add_dv(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], d: &[f64], o: &mut [f64]) -> bool {
                true $(& self.$idx.add_dv(p, t, x, v, d, o))+
            }
            fn add_dv_diagonal(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], o: &mut [f64]) -> bool {
                true $(& self.$idx.add_dv_diagonal(p, t, x, v, o))+
            }
            fn velocity_dependent(&self) -> bool {
                false $(|| self.$idx.velocity_dependent())+
            }
            fn linear_in_v(&self) -> bool {
                true $(&& self.$idx.linear_in_v())+
            }
            fn energy(&self, p: &Particles, t: f64, x: &[f64]) -> Energy {
                Energy::default() $(+ self.$idx.energy(p, t, x))+
            }
            fn power(&self, p: &Particles, t: f64, x: &[f64], v: &[f64]) -> Power {
                Power::default() $(+ self.$idx.power(p, t, x, v))+
            }
            fn uniform(&self, t: f64) -> Uniform {
                Uniform::ZERO $(+ self.$idx.uniform(t))+
            }
            fn uniform_power(&self, t: f64, m: &Moments) -> Power {
                Power::default() $(+ self.$idx.uniform_power(t, m))+
            }
            fn for_each_link(&self, each: &mut dyn FnMut(usize, usize)) {
                $(self.$idx.for_each_link(each);)+
            }
            fn max_stretch(&self, x: &[f64]) -> Option<f64> {
                let m = None;
                $(let m = max_opt(m, self.$idx.max_stretch(x));)+
                m
            }
        }
    };
}

tuple_force!(A.0);
tuple_force!(A.0, B.1);
tuple_force!(A.0, B.1, C.2);
tuple_force!(A.0, B.1, C.2, D.3);
tuple_force!(A.0, B.1, C.2, D.3, E.4);
tuple_force!(A.0, B.1, C.2, D.3, E.4, G.5);
tuple_force!(A.0, B.1, C.2, D.3, E.4, G.5, H.6);
tuple_force!(A.0, B.1, C.2, D.3, E.4, G.5, H.6, I.7);

/// A list of boxed forces, summed in order: the open composition a JSON
/// scene builds from the [`registry`] (one dynamic call per force and per
/// evaluation, not per particle).
///
/// ```
/// use particles::{Force, ForceList, Gravity, Particles};
/// let mut p = Particles::new();
/// p.push_dynamic(1.0, [0.0; 3], [0.0; 3]);
/// let list = ForceList(vec![
///     Box::new(Gravity::new([0.0, -9.8, 0.0])),
///     Box::new(Gravity::new([1.0, 0.0, 0.0])),
/// ]);
/// let mut f = [0.0; 3];
/// list.accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
/// assert_eq!(f, [1.0, -9.8, 0.0]);
/// assert!(list.uniform(0.0).complete);
/// ```
#[derive(Debug, Default)]
pub struct ForceList(pub Vec<Box<dyn Force + Send>>);

impl Force for ForceList {
    fn accumulate(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        for g in &self.0 {
            g.accumulate(p, t, x, v, f);
        }
    }
    fn add_dx(
        &self,
        p: &Particles,
        t: f64,
        x: &[f64],
        v: &[f64],
        d: &[f64],
        o: &mut [f64],
    ) -> bool {
        self.0
            .iter()
            .fold(true, |ok, g| g.add_dx(p, t, x, v, d, o) & ok)
    }
    fn add_dv(
        &self,
        p: &Particles,
        t: f64,
        x: &[f64],
        v: &[f64],
        d: &[f64],
        o: &mut [f64],
    ) -> bool {
        self.0
            .iter()
            .fold(true, |ok, g| g.add_dv(p, t, x, v, d, o) & ok)
    }
    fn add_dv_diagonal(&self, p: &Particles, t: f64, x: &[f64], v: &[f64], o: &mut [f64]) -> bool {
        self.0
            .iter()
            .fold(true, |ok, g| g.add_dv_diagonal(p, t, x, v, o) & ok)
    }
    fn velocity_dependent(&self) -> bool {
        self.0.iter().any(|g| g.velocity_dependent())
    }
    fn linear_in_v(&self) -> bool {
        self.0.iter().all(|g| g.linear_in_v())
    }
    fn energy(&self, p: &Particles, t: f64, x: &[f64]) -> Energy {
        self.0
            .iter()
            .fold(Energy::default(), |e, g| e + g.energy(p, t, x))
    }
    fn power(&self, p: &Particles, t: f64, x: &[f64], v: &[f64]) -> Power {
        self.0
            .iter()
            .fold(Power::default(), |e, g| e + g.power(p, t, x, v))
    }
    fn uniform(&self, t: f64) -> Uniform {
        self.0.iter().fold(Uniform::ZERO, |u, g| u + g.uniform(t))
    }
    fn uniform_power(&self, t: f64, m: &Moments) -> Power {
        self.0
            .iter()
            .fold(Power::default(), |e, g| e + g.uniform_power(t, m))
    }
    fn for_each_link(&self, each: &mut dyn FnMut(usize, usize)) {
        for g in &self.0 {
            g.for_each_link(each);
        }
    }
    fn max_stretch(&self, x: &[f64]) -> Option<f64> {
        self.0
            .iter()
            .fold(None, |m, g| max_opt(m, g.max_stretch(x)))
    }
}
