//! Forces (slides "Types of Forces" to "Spring Force (with damping)").
//!
//! Every force is one type implementing [`Force`]: it *adds* its
//! contribution to a force buffer and, where it can, its Jacobian products
//! (∂F/∂x)·dx and (∂F/∂v)·dv for the implicit schemes. `()` and tuples of
//! forces are forces, and `Option<F>` is a force that may be absent, so a
//! scene composed as `(Gravity, Springs)` runs exactly those two loops and an
//! unused force costs nothing (STYLE.md, "particles").

mod drag;
mod field;
mod gravity;
mod magnet;
mod pairwise;
mod spring;
mod wind;

pub use drag::Drag;
pub use field::Field;
pub use gravity::Gravity;
pub use magnet::Magnets;
pub use pairwise::Pairwise;
pub use spring::{Spring, Springs};
pub use wind::Wind;

use serde::Serialize;

use crate::store::Particles;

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

/// A force acting on a particle system, accumulated into a flat force
/// buffer (three entries per particle).
///
/// Kinematic particles (inverse mass 0) may receive force entries; the
/// steppers ignore them because a = M⁻¹F is zero there.
///
/// ```
/// use particles::{Force, Gravity, Particles};
/// let mut p = Particles::new();
/// p.push_dynamic(2.0, [0.0; 3], [0.0; 3]);
/// let mut f = [0.0; 3];
/// Gravity::new([0.0, -9.8, 0.0]).accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
/// assert_eq!(f, [0.0, -19.6, 0.0]);
/// ```
pub trait Force {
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
