//! The 1-D Brusselator with diffusion, a stiff reaction–diffusion system
//! with a sparse (banded) Jacobian.

use super::Problem;
use crate::OdeSystem;

/// The Brusselator with diffusion on N interior grid points (Hairer–Wanner
/// II, §IV.1, eq. (1.6)), x_i = i/(N+1), c = α(N+1)²:
///
/// u_i' = A + u_i²v_i − (B+1)u_i + c(u_{i−1} − 2u_i + u_{i+1}),
/// v_i' = B u_i − u_i²v_i + c(v_{i−1} − 2v_i + v_{i+1}),
///
/// with α = 1/50, A = 1, B = 3, Dirichlet values u₀ = u_{N+1} = A = 1,
/// v₀ = v_{N+1} = B = 3, and u_i(0) = 1 + sin(2πx_i), v_i(0) = 3 on [0, 10].
/// Unknowns are interleaved, y = (u₁, v₁, u₂, v₂, …), so the Jacobian is
/// banded with half-bandwidth 2 and has at most 4 entries per row
/// ([`jacobian_pattern`](OdeSystem::jacobian_pattern)). Diffusion puts
/// eigenvalues down to ≈ −4c, which makes the problem stiff for N ≳ 20.
/// No closed form. Name `brusselator_1d`.
///
/// ```
/// use ode::{OdeSystem, problems::{Brusselator1d, Problem}};
/// let b = Brusselator1d::new(10);
/// assert_eq!(b.dim(), 20);
/// assert_eq!(b.jacobian_pattern().unwrap().len(), 4 * 20 - 4);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Brusselator1d {
    n: usize,
    /// Diffusion coefficient α (default 1/50).
    pub alpha: f64,
    /// Reaction parameter A (default 1).
    pub a: f64,
    /// Reaction parameter B (default 3).
    pub b: f64,
}

impl Brusselator1d {
    /// N ≥ 1 interior points with α = 1/50, A = 1, B = 3.
    pub fn new(n: usize) -> Self {
        Brusselator1d {
            n,
            alpha: 1.0 / 50.0,
            a: 1.0,
            b: 3.0,
        }
    }

    /// Number of grid points N (the system has dimension 2N).
    pub fn grid_points(&self) -> usize {
        self.n
    }

    fn coef(&self) -> f64 {
        let h = (self.n + 1) as f64;
        self.alpha * h * h
    }

    /// Calls `f(row, col, value)` for every Jacobian entry at `y`, in the
    /// order of [`OdeSystem::jacobian_pattern`].
    fn for_each_entry(&self, y: &[f64], mut f: impl FnMut(usize, usize, f64)) {
        let n = self.n;
        let c = self.coef();
        for i in 0..n {
            let (u, v) = (y[2 * i], y[2 * i + 1]);
            let (ru, rv) = (2 * i, 2 * i + 1);
            if i > 0 {
                f(ru, ru - 2, c);
            }
            f(ru, ru, 2.0 * u * v - (self.b + 1.0) - 2.0 * c);
            f(ru, rv, u * u);
            if i + 1 < n {
                f(ru, ru + 2, c);
            }
            if i > 0 {
                f(rv, rv - 2, c);
            }
            f(rv, ru, self.b - 2.0 * u * v);
            f(rv, rv, -u * u - 2.0 * c);
            if i + 1 < n {
                f(rv, rv + 2, c);
            }
        }
    }
}

impl OdeSystem for Brusselator1d {
    #[inline]
    fn dim(&self) -> usize {
        2 * self.n
    }
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let n = self.n;
        let c = self.coef();
        for i in 0..n {
            let (u, v) = (y[2 * i], y[2 * i + 1]);
            let (ul, vl) = if i > 0 {
                (y[2 * i - 2], y[2 * i - 1])
            } else {
                (self.a, self.b)
            };
            let (ur, vr) = if i + 1 < n {
                (y[2 * i + 2], y[2 * i + 3])
            } else {
                (self.a, self.b)
            };
            let uuv = u * u * v;
            d[2 * i] = self.a + uuv - (self.b + 1.0) * u + c * (ul - 2.0 * u + ur);
            d[2 * i + 1] = self.b * u - uuv + c * (vl - 2.0 * v + vr);
        }
    }
    fn jacobian(&self, _t: f64, y: &[f64], jac: &mut [f64]) -> bool {
        let dim = self.dim();
        jac.fill(0.0);
        self.for_each_entry(y, |r, c, v| jac[r + c * dim] = v);
        true
    }
    fn jvp(&self, _t: f64, y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        out.fill(0.0);
        self.for_each_entry(y, |r, c, val| out[r] += val * v[c]);
        true
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        let mut p = Vec::with_capacity(8 * self.n);
        self.for_each_entry(&vec![0.0; self.dim()], |r, c, _| p.push((r, c)));
        Some(p)
    }
    fn jacobian_sparse_values(&self, _t: f64, y: &[f64], values: &mut [f64]) -> bool {
        let mut k = 0;
        self.for_each_entry(y, |_, _, v| {
            values[k] = v;
            k += 1;
        });
        true
    }
}

impl Problem for Brusselator1d {
    fn name(&self) -> &str {
        "brusselator_1d"
    }
    fn y0(&self) -> Vec<f64> {
        let h = 1.0 / (self.n + 1) as f64;
        let mut y = Vec::with_capacity(self.dim());
        for i in 1..=self.n {
            y.push(1.0 + (2.0 * std::f64::consts::PI * i as f64 * h).sin());
            y.push(3.0);
        }
        y
    }
    fn t1(&self) -> f64 {
        10.0
    }
    fn is_stiff(&self) -> bool {
        4.0 * self.coef() * self.t1() > 200.0
    }
}
