//! Linear stability of the BDF and NDF formulas at constant step.
//!
//! In backward differences (∇y_{n+1} = y_{n+1} − y_n) the formulas are
//!
//! Σ_{j=1}^k (1/j) ∇^j y_{n+1} − κ_k γ_k ∇^{k+1} y_{n+1} = h f_{n+1},
//!
//! γ_k = Σ_{j=1}^k 1/j, with κ_k = 0 for BDF and Klopfenstein–Shampine's
//! κ = (−0.1850, −1/9, −0.0823, −0.0415, 0) for NDF1–5 (Shampine &
//! Reichelt, *The MATLAB ODE Suite*, SIAM J. Sci. Comput. 18 (1997),
//! Table 1). On y' = λy with z = hλ the step is the recurrence
//! ρ(E) y = z σ(E) y with σ(ζ) = ζ^m and ρ(ζ) = ζ^m·Σ … (1 − ζ⁻¹)^j
//! (m = k for BDF, k + 1 for NDF with κ_k ≠ 0). It is stable at z when every
//! root of ρ(ζ) − zσ(ζ) lies in the closed unit disk (simple on the circle).
//!
//! - The **boundary locus** z(θ) = ρ(e^{iθ})/σ(e^{iθ}) =
//!   Σ (1/j) w^j − κγ w^{k+1}, w = 1 − e^{−iθ}, is where a root crosses the
//!   unit circle; the stability region of BDF is the exterior of the closed
//!   curve it draws.
//! - **A(α)**: the largest α with the sector |arg(−z)| ≤ α inside the
//!   region, α = min over the locus points in the open left half-plane of
//!   π − |arg z(θ)| (90° when the locus stays in Re z ≥ 0). Literature:
//!   BDF 90°, 90°, 86.03°, 73.35°, 51.84°, 17.84°; NDF 90°, 90°, 80°, 66°,
//!   51° (Shampine & Reichelt, Table 1).
//! - **Zero-stability**: the root condition at z = 0. BDF1–6 satisfy it;
//!   BDF7 does not (a root of ρ leaves the unit disk), which is why no code
//!   goes beyond order 6.

use num_complex::Complex64;
use serde::Serialize;

/// Which family of formulas.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum LmmKind {
    /// Backward differentiation formulas (κ = 0).
    Bdf,
    /// Klopfenstein–Shampine numerical differentiation formulas.
    Ndf,
}

/// NDF constants κ_k, k = 1…5 (index k − 1), Shampine & Reichelt Table 1.
pub const NDF_KAPPA: [f64; 5] = [-0.1850, -1.0 / 9.0, -0.0823, -0.0415, 0.0];

/// γ_k = Σ_{j=1}^k 1/j.
pub fn gamma(k: usize) -> f64 {
    (1..=k).map(|j| 1.0 / j as f64).sum()
}

/// One constant-step formula of a family and order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct Lmm {
    /// BDF or NDF.
    pub kind: LmmKind,
    /// Order k ≥ 1 (NDF: 1…5).
    pub order: usize,
}

/// What the analysis of one formula finds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LmmAnalysis {
    /// Method id (`bdf`, `ndf`).
    pub id: &'static str,
    /// Order k.
    pub order: usize,
    /// A(α) angle in degrees, from the boundary locus.
    pub alpha_degrees: f64,
    /// Left end of the stable interval of the negative real axis, found by
    /// the root condition; `None` when the whole negative real axis is
    /// stable (up to −10⁸, the largest |z| checked).
    pub real_axis_left: Option<f64>,
    /// The root condition holds at z = 0.
    pub zero_stable: bool,
}

impl Lmm {
    /// BDF of order k.
    pub fn bdf(order: usize) -> Self {
        Lmm {
            kind: LmmKind::Bdf,
            order,
        }
    }
    /// NDF of order k (1…5).
    pub fn ndf(order: usize) -> Self {
        Lmm {
            kind: LmmKind::Ndf,
            order,
        }
    }

    /// The catalog id of the family.
    pub fn id(&self) -> &'static str {
        match self.kind {
            LmmKind::Bdf => "bdf",
            LmmKind::Ndf => "ndf",
        }
    }

    /// κ_k.
    pub fn kappa(&self) -> f64 {
        match self.kind {
            LmmKind::Bdf => 0.0,
            LmmKind::Ndf => NDF_KAPPA
                .get(self.order.wrapping_sub(1))
                .copied()
                .unwrap_or(0.0),
        }
    }

    /// Coefficients aᵢ of y_{n+1−i}, i = 0…m, in Σ aᵢ y_{n+1−i} = h f_{n+1}.
    pub fn coefficients(&self) -> Vec<f64> {
        let k = self.order;
        let kg = self.kappa() * gamma(k);
        let m = if kg != 0.0 { k + 1 } else { k };
        let mut a = vec![0.0; m + 1];
        // ∇^j y_{n+1} = Σ_{i=0}^j (−1)^i C(j, i) y_{n+1−i}.
        let mut add = |j: usize, w: f64| {
            let mut binom = 1.0;
            for (i, ai) in a.iter_mut().enumerate().take(j + 1) {
                let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
                *ai += w * sign * binom;
                binom = binom * (j - i) as f64 / (i + 1) as f64;
            }
        };
        for j in 1..=k {
            add(j, 1.0 / j as f64);
        }
        if kg != 0.0 {
            add(k + 1, -kg);
        }
        a
    }

    /// The boundary locus z(θ) = Σ (1/j) w^j − κγ w^{k+1}, w = 1 − e^{−iθ}.
    pub fn locus(&self, theta: f64) -> Complex64 {
        let w = Complex64::new(1.0, 0.0) - Complex64::from_polar(1.0, -theta);
        let k = self.order;
        let mut z = Complex64::new(0.0, 0.0);
        let mut wp = w;
        for j in 1..=k {
            z += wp / j as f64;
            wp *= w;
        }
        z - wp * (self.kappa() * gamma(k))
    }

    /// `samples` points of the boundary locus for θ ∈ [0, 2π].
    pub fn boundary_locus(&self, samples: usize) -> Vec<Complex64> {
        let s = samples.max(2);
        (0..s)
            .map(|i| self.locus(2.0 * std::f64::consts::PI * i as f64 / (s - 1) as f64))
            .collect()
    }

    /// Roots of ρ(ζ) − z σ(ζ) (σ(ζ) = ζ^m).
    pub fn roots(&self, z: Complex64) -> Vec<Complex64> {
        let a = self.coefficients();
        // ρ(ζ) − zζ^m = Σ aᵢ ζ^{m−i} − z ζ^m: leading coefficient a₀ − z.
        let mut c: Vec<Complex64> = a.iter().map(|&v| Complex64::new(v, 0.0)).collect();
        c[0] -= z;
        polynomial_roots(&c)
    }

    /// Largest root modulus of ρ(ζ) − zσ(ζ).
    pub fn spectral_radius(&self, z: Complex64) -> f64 {
        self.roots(z).iter().map(|r| r.norm()).fold(0.0, f64::max)
    }

    /// The root condition at z = 0: |ζ| ≤ 1, roots on the circle simple.
    pub fn zero_stable(&self) -> bool {
        let r = self.roots(Complex64::new(0.0, 0.0));
        let tol = 1e-9;
        r.iter().enumerate().all(|(i, a)| {
            let m = a.norm();
            if m > 1.0 + tol {
                return false;
            }
            if m < 1.0 - tol {
                return true;
            }
            // On the circle: no other root may coincide.
            r.iter()
                .enumerate()
                .all(|(j, b)| i == j || (a - b).norm() > 1e-6)
        })
    }

    /// A(α) in degrees: min over the locus points with Re z < 0 of
    /// π − |arg z|, by a scan of θ ∈ (0, π] refined by golden sections
    /// (the locus is symmetric, z(−θ) = conj z(θ)).
    pub fn alpha_degrees(&self) -> f64 {
        let angle = |th: f64| {
            let z = self.locus(th);
            if z.re < 0.0 {
                std::f64::consts::PI - z.arg().abs()
            } else {
                std::f64::consts::FRAC_PI_2
            }
        };
        let n = 4000;
        let pi = std::f64::consts::PI;
        let (mut best, mut at) = (std::f64::consts::FRAC_PI_2, 0usize);
        for i in 1..=n {
            let a = angle(pi * i as f64 / n as f64);
            if a < best {
                best = a;
                at = i;
            }
        }
        if at > 0 {
            // Golden-section refinement around the best sample.
            let (mut lo, mut hi) = (
                pi * (at as f64 - 1.0) / n as f64,
                pi * ((at + 1).min(n) as f64) / n as f64,
            );
            let g = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..100 {
                let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
                if angle(x1) < angle(x2) {
                    hi = x2;
                } else {
                    lo = x1;
                }
            }
            best = best.min(angle(0.5 * (lo + hi)));
        }
        best.to_degrees()
    }

    /// Left end of the stable part of the negative real axis by the root
    /// condition on a log grid of z ∈ [−10⁻³, −10⁸] refined by bisection;
    /// `None` if stable on the whole grid.
    pub fn real_axis_left(&self) -> Option<f64> {
        let unstable = |x: f64| self.spectral_radius(Complex64::new(-x, 0.0)) > 1.0 + 1e-12;
        let n = 2200;
        let mut prev = 1e-3;
        for i in 1..=n {
            let x = 1e-3 * 10f64.powf(11.0 * i as f64 / n as f64);
            if unstable(x) {
                let (mut lo, mut hi) = (prev, x);
                for _ in 0..200 {
                    let mid = 0.5 * (lo + hi);
                    if unstable(mid) {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                }
                return Some(-0.5 * (lo + hi));
            }
            prev = x;
        }
        None
    }

    /// The full analysis.
    pub fn analyse(&self) -> LmmAnalysis {
        LmmAnalysis {
            id: self.id(),
            order: self.order,
            alpha_degrees: self.alpha_degrees(),
            real_axis_left: self.real_axis_left(),
            zero_stable: self.zero_stable(),
        }
    }
}

/// Roots of Σ cᵢ ζ^{d−i} (c₀ ≠ 0) by the Durand–Kerner iteration, polished
/// by Newton steps; degree ≤ ~10 (the formulas here have degree ≤ 8).
pub fn polynomial_roots(c: &[Complex64]) -> Vec<Complex64> {
    let d = c.len() - 1;
    if d == 0 {
        return Vec::new();
    }
    let lead = c[0];
    let p: Vec<Complex64> = c.iter().map(|v| v / lead).collect();
    let eval = |z: Complex64| {
        p.iter()
            .fold(Complex64::new(0.0, 0.0), |acc, &a| acc * z + a)
    };
    let deriv = |z: Complex64| {
        let mut acc = Complex64::new(0.0, 0.0);
        for (i, &a) in p.iter().enumerate().take(d) {
            acc = acc * z + a * (d - i) as f64;
        }
        acc
    };
    // Starting points on a circle of the Cauchy bound's radius.
    let radius = 1.0 + p[1..].iter().map(|a| a.norm()).fold(0.0, f64::max);
    let mut z: Vec<Complex64> = (0..d)
        .map(|j| {
            Complex64::from_polar(
                radius,
                0.4 + 2.0 * std::f64::consts::PI * j as f64 / d as f64,
            )
        })
        .collect();
    for _ in 0..2000 {
        let mut moved = 0.0f64;
        for i in 0..d {
            let mut den = Complex64::new(1.0, 0.0);
            for j in 0..d {
                if i != j {
                    den *= z[i] - z[j];
                }
            }
            let step = eval(z[i]) / den;
            z[i] -= step;
            moved = moved.max(step.norm());
        }
        if moved < 1e-15 {
            break;
        }
    }
    for r in z.iter_mut() {
        for _ in 0..3 {
            let dp = deriv(*r);
            if dp.norm() > 0.0 {
                *r -= eval(*r) / dp;
            }
        }
    }
    z
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bdf2_coefficients_and_locus() {
        // BDF2: (3/2)y_{n+1} − 2y_n + (1/2)y_{n−1} = h f_{n+1}.
        let a = Lmm::bdf(2).coefficients();
        assert_eq!(a, vec![1.5, -2.0, 0.5]);
        // z(π) = w + w²/2 with w = 2: 4.
        assert!(
            (Lmm::bdf(2).locus(std::f64::consts::PI) - Complex64::new(4.0, 0.0)).norm() < 1e-14
        );
    }

    #[test]
    fn roots_of_a_known_polynomial() {
        // (ζ − 1)(ζ − 2)(ζ + 3) = ζ³ − 7ζ + 6.
        let c: Vec<Complex64> = [1.0, 0.0, -7.0, 6.0]
            .iter()
            .map(|&v| Complex64::new(v, 0.0))
            .collect();
        let mut r: Vec<f64> = polynomial_roots(&c).iter().map(|z| z.re).collect();
        r.sort_by(|a, b| a.partial_cmp(b).unwrap());
        for (got, want) in r.iter().zip([-3.0, 1.0, 2.0]) {
            assert!((got - want).abs() < 1e-12, "{r:?}");
        }
    }
}
