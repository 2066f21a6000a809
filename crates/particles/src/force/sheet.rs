//! A uniform cloth sheet: a grid of particles joined by structural and
//! shear springs that share one stiffness and one damping (slide "Types of
//! Forces": "if particles are used to model cloth, we require elastic or
//! spring forces between them"). The springs are implied by the grid, so a
//! sheet stores nothing per spring.

use super::spring::Law;
use super::{Energy, Force, Power};
use crate::store::Particles;
use crate::v3::{V3, norm, sub};

/// An `nu` × `nw` grid of particles `base + j·nu + i` joined by damped
/// springs (the [`super::Springs`] law) along u (rest |u|), along w (rest
/// |w|) and, with `shear`, along both diagonals (rest |u + w| and |u − w|),
/// all with stiffness `k` and damping `kd`.
///
/// ```
/// use particles::{Force, Particles, Sheet};
/// let mut p = Particles::new();
/// for j in 0..3 { for i in 0..3 { p.push_dynamic(1.0, [i as f64, 0.0, j as f64], [0.0; 3]); } }
/// let s = Sheet::new(0, 3, 3, [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], true, 10.0, 0.1);
/// let mut links = 0;
/// s.for_each_link(&mut |_, _| links += 1);
/// assert_eq!(links, 12 + 8); // 2·3·2 structural, 2·2·2 shear
/// assert_eq!(s.energy(&p, 0.0, p.x0()).spring, 0.0); // at rest length
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Sheet {
    base: usize,
    nu: usize,
    nw: usize,
    shear: bool,
    /// Stiffness k (N/m).
    pub k: f64,
    /// Damping k_d (kg/s).
    pub kd: f64,
    rest: [f64; 4],
}

impl Sheet {
    /// A sheet of `nu` × `nw` particles starting at index `base`, grid
    /// steps `u` and `w`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        base: usize,
        nu: usize,
        nw: usize,
        u: V3,
        w: V3,
        shear: bool,
        k: f64,
        kd: f64,
    ) -> Self {
        Sheet {
            base,
            nu,
            nw,
            shear,
            k,
            kd,
            rest: [
                norm(u),
                norm(w),
                norm(crate::v3::add(u, w)),
                norm(sub(w, u)),
            ],
        }
    }

    /// Number of springs.
    pub fn springs(&self) -> usize {
        let (nu, nw) = (self.nu, self.nw);
        let s = (nu - 1) * nw + nu * (nw - 1);
        if self.shear {
            s + 2 * (nu - 1) * (nw - 1)
        } else {
            s
        }
    }

    #[inline]
    fn each(&self, mut f: impl FnMut(usize, usize, &Law)) {
        let laws = self.rest.map(|rest| Law {
            k: self.k,
            kd: self.kd,
            rest,
        });
        let id = |i: usize, j: usize| self.base + j * self.nu + i;
        for j in 0..self.nw {
            for i in 0..self.nu {
                if i + 1 < self.nu {
                    f(id(i, j), id(i + 1, j), &laws[0]);
                }
                if j + 1 < self.nw {
                    f(id(i, j), id(i, j + 1), &laws[1]);
                }
                if self.shear && i + 1 < self.nu && j + 1 < self.nw {
                    f(id(i, j), id(i + 1, j + 1), &laws[2]);
                    f(id(i + 1, j), id(i, j + 1), &laws[3]);
                }
            }
        }
    }
}

impl Force for Sheet {
    fn accumulate(&self, _p: &Particles, _t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        self.each(|a, b, l| l.accumulate(x, v, f, a, b));
    }
    fn add_dx(
        &self,
        _p: &Particles,
        _t: f64,
        x: &[f64],
        v: &[f64],
        dx: &[f64],
        out: &mut [f64],
    ) -> bool {
        self.each(|a, b, l| l.add_dx(x, v, dx, out, a, b));
        true
    }
    fn add_dv(
        &self,
        _p: &Particles,
        _t: f64,
        x: &[f64],
        _v: &[f64],
        dv: &[f64],
        out: &mut [f64],
    ) -> bool {
        self.each(|a, b, l| l.add_dv(x, dv, out, a, b));
        true
    }
    fn add_dv_diagonal(
        &self,
        _p: &Particles,
        _t: f64,
        x: &[f64],
        _v: &[f64],
        out: &mut [f64],
    ) -> bool {
        self.each(|a, b, l| l.add_dv_diagonal(x, out, a, b));
        true
    }
    fn velocity_dependent(&self) -> bool {
        self.kd != 0.0
    }
    fn linear_in_v(&self) -> bool {
        true
    }
    fn energy(&self, _p: &Particles, _t: f64, x: &[f64]) -> Energy {
        let mut spring = 0.0;
        self.each(|a, b, l| spring += l.energy(x, a, b));
        Energy {
            potential: 0.0,
            spring,
        }
    }
    fn power(&self, p: &Particles, _t: f64, x: &[f64], v: &[f64]) -> Power {
        let (mut damping, mut kinematic) = (0.0, 0.0);
        self.each(|a, b, l| {
            let (d, k) = l.power(p, x, v, a, b);
            damping += d;
            kinematic += k;
        });
        Power {
            damping,
            kinematic,
            ..Power::default()
        }
    }
    fn for_each_link(&self, each: &mut dyn FnMut(usize, usize)) {
        self.each(|a, b, _| each(a, b));
    }
    fn max_stretch(&self, x: &[f64]) -> Option<f64> {
        let mut m: Option<f64> = None;
        self.each(|a, b, l| {
            if let Some(s) = l.stretch(x, a, b) {
                m = Some(m.map_or(s, |m| m.max(s)));
            }
        });
        m
    }
}
