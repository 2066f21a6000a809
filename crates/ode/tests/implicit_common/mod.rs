//! Test systems shared by the implicit-method test binaries (the problem
//! catalog of `ode::problems` is being written on another branch; these are
//! the few systems the implicit tests need, each with its analytic solution
//! or a published reference).
#![allow(dead_code)]

use ode::OdeSystem;

/// y' = λy (real λ); `linear` says whether it declares itself linear,
/// `jac` whether it gives its Jacobian.
pub struct Scalar {
    pub lambda: f64,
    pub linear: bool,
    pub jac: bool,
}

impl OdeSystem for Scalar {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = self.lambda * y[0];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j[0] = self.lambda;
        self.jac
    }
    fn is_linear(&self) -> bool {
        self.linear
    }
}

/// y' = λy for complex λ = a + ib as a real 2-vector (Re y, Im y).
pub struct Oscillator {
    pub re: f64,
    pub im: f64,
}

impl OdeSystem for Oscillator {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = self.re * y[0] - self.im * y[1];
        d[1] = self.im * y[0] + self.re * y[1];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j.copy_from_slice(&[self.re, self.im, -self.im, self.re]);
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

/// Logistic growth y' = y(1 − y); y(t) = 1/(1 + (1/y₀ − 1)e^{−t}).
pub struct Logistic;

impl Logistic {
    pub fn exact(y0: f64, t: f64) -> f64 {
        1.0 / (1.0 + (1.0 / y0 - 1.0) * (-t).exp())
    }
}

impl OdeSystem for Logistic {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[0] * (1.0 - y[0]);
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        j[0] = 1.0 - 2.0 * y[0];
        true
    }
}

/// Non-autonomous, nonlinear: y' = y² cos t; y(t) = 1/(1/y₀ − sin t).
/// No analytic Jacobian, so Newton uses finite differences.
pub struct CosSquare;

impl CosSquare {
    pub fn exact(y0: f64, t: f64) -> f64 {
        1.0 / (1.0 / y0 - t.sin())
    }
}

impl OdeSystem for CosSquare {
    fn dim(&self) -> usize {
        1
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[0] * y[0] * t.cos();
    }
}

/// Van der Pol in Hairer's stiff form y₁' = y₂, y₂' = μ((1 − y₁²)y₂ − y₁).
///
/// For large μ the solution follows the slow manifold (1 − y₁²)y₂ = y₁, on
/// which y₁' = y₁/(1 − y₁²), i.e. ln|y₁| − y₁²/2 = t + C (valid up to the
/// fold at |y₁| = 1, reached from y₁ = 2 at t = 3/2 − ln 2 ≈ 0.807), with
/// O(1/μ) error after the initial layer. The stiff eigenvalue is
/// ≈ μ(1 − y₁²) ≈ −3μ near y₁ = 2.
pub struct VanDerPol {
    pub mu: f64,
}

impl VanDerPol {
    /// y₁ on the reduced (slow-manifold) solution starting at y₁ = 2:
    /// solves ln y − y²/2 = t + ln 2 − 2 for y in (1, 2] by bisection.
    pub fn reduced_y1(t: f64) -> f64 {
        let target = t + 2f64.ln() - 2.0;
        let g = |y: f64| y.ln() - y * y / 2.0 - target;
        // g decreases on (1, 2] (g′ = 1/y − y < 0), so bisect on its sign.
        let (mut lo, mut hi) = (1.0, 2.0);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if g(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
}

impl OdeSystem for VanDerPol {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = self.mu * ((1.0 - y[0] * y[0]) * y[1] - y[0]);
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        // column-major [[0, 1], [μ(−2y₁y₂ − 1), μ(1 − y₁²)]]
        j[0] = 0.0;
        j[1] = self.mu * (-2.0 * y[0] * y[1] - 1.0);
        j[2] = 1.0;
        j[3] = self.mu * (1.0 - y[0] * y[0]);
        true
    }
}

/// Robertson's chemical kinetics (Robertson 1966; Hairer & Wanner II, IV.1):
/// y₁' = −0.04y₁ + 10⁴y₂y₃, y₂' = 0.04y₁ − 10⁴y₂y₃ − 3·10⁷y₂²,
/// y₃' = 3·10⁷y₂², y(0) = (1, 0, 0). y₁ + y₂ + y₃ = 1 is conserved.
pub struct Robertson;

impl Robertson {
    /// SUNDIALS `cvRoberts_dns` published output (rtol 1e-4, atol
    /// (1e-8, 1e-14, 1e-6)): (t, y) pairs.
    pub const REFERENCE: [(f64, [f64; 3]); 3] = [
        (0.4, [9.8517e-01, 3.3864e-05, 1.4794e-02]),
        (4.0, [9.0553e-01, 2.2406e-05, 9.4452e-02]),
        (40.0, [7.1579e-01, 9.1838e-06, 2.8420e-01]),
    ];
}

impl OdeSystem for Robertson {
    fn dim(&self) -> usize {
        3
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let (a, b, c) = (0.04 * y[0], 1e4 * y[1] * y[2], 3e7 * y[1] * y[1]);
        d[0] = -a + b;
        d[1] = a - b - c;
        d[2] = c;
    }
    fn jacobian(&self, _t: f64, y: &[f64], j: &mut [f64]) -> bool {
        let (y2, y3) = (y[1], y[2]);
        // column 0
        j[0] = -0.04;
        j[1] = 0.04;
        j[2] = 0.0;
        // column 1
        j[3] = 1e4 * y3;
        j[4] = -1e4 * y3 - 6e7 * y2;
        j[5] = 6e7 * y2;
        // column 2
        j[6] = 1e4 * y2;
        j[7] = -1e4 * y2;
        j[8] = 0.0;
        true
    }
}

/// Least-squares slope of ln(err) against ln(dt).
// Not every binary that includes this module fits an order.
#[allow(unused_imports)]
pub use ode::fit::loglog_slope as fitted_order;
