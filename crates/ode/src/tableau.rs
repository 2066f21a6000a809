//! Butcher tableaus (lecture slides "Runge-Kutta Schemes").
//!
//! A Runge–Kutta method with s stages is given by (A, b, c):
//!
//! kᵢ = f(tₙ + cᵢΔt, yₙ + Δt Σⱼ aᵢⱼ kⱼ),  yₙ₊₁ = yₙ + Δt Σᵢ bᵢ kᵢ.
//!
//! On y' = λy it gives yₙ₊₁ = R(z) yₙ with z = λΔt and the stability
//! function R(z) = 1 + z bᵀ(I − zA)⁻¹𝟙, which [`Tableau::stability`]
//! evaluates exactly from the coefficients.

use num_complex::Complex64;
use serde::Serialize;

use crate::OdeError;

/// Tolerance for the consistency checks (c = A·𝟙, order conditions): loose
/// enough for coefficients typed as decimals, tight enough to catch a typo.
pub const TABLEAU_TOL: f64 = 1e-12;

/// A validated Butcher tableau, explicit or implicit, optionally with an
/// embedded weight vector for error estimation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Tableau {
    id: String,
    order: u32,
    /// Row-major s×s.
    a: Vec<f64>,
    b: Vec<f64>,
    c: Vec<f64>,
    embedded: Option<(Vec<f64>, u32)>,
}

impl Tableau {
    /// Build and validate a tableau with s stages: `a` has s rows of length
    /// s, `b` and `c` have length s, cᵢ = Σⱼ aᵢⱼ within [`TABLEAU_TOL`], all
    /// entries finite, and the claimed `order` ≥ 1 satisfies the Runge–Kutta
    /// order conditions (rooted trees, see [`crate::order_conditions`]).
    ///
    /// ```
    /// use ode::Tableau;
    /// // Heun's method (= SSP RK2).
    /// let t = Tableau::new("heun", 2, vec![vec![0.0, 0.0], vec![1.0, 0.0]],
    ///                      vec![0.5, 0.5], vec![0.0, 1.0]).unwrap();
    /// assert!(t.is_explicit());
    /// // A typo in b breaks second order and is caught at construction.
    /// assert!(Tableau::new("bad", 2, vec![vec![0.0, 0.0], vec![1.0, 0.0]],
    ///                      vec![0.4, 0.6], vec![0.0, 1.0]).is_err());
    /// ```
    pub fn new(
        id: impl Into<String>,
        order: u32,
        a: Vec<Vec<f64>>,
        b: Vec<f64>,
        c: Vec<f64>,
    ) -> Result<Self, OdeError> {
        let id = id.into();
        let bad = |reason: String| OdeError::InvalidTableau {
            id: id.clone(),
            reason,
        };
        let s = b.len();
        if s == 0 {
            return Err(bad("no stages (b is empty)".into()));
        }
        if c.len() != s {
            return Err(bad(format!("c has {} entries, b has {s}", c.len())));
        }
        if a.len() != s {
            return Err(bad(format!("A has {} rows, expected {s}", a.len())));
        }
        if let Some((i, r)) = a.iter().enumerate().find(|(_, r)| r.len() != s) {
            return Err(bad(format!(
                "A row {i} has {} entries, expected {s}",
                r.len()
            )));
        }
        let flat: Vec<f64> = a.into_iter().flatten().collect();
        if flat.iter().chain(&b).chain(&c).any(|v| !v.is_finite()) {
            return Err(bad("non-finite coefficient".into()));
        }
        for i in 0..s {
            let row: f64 = flat[i * s..(i + 1) * s].iter().sum();
            if (row - c[i]).abs() > TABLEAU_TOL * (1.0 + c[i].abs()) {
                return Err(bad(format!(
                    "c[{i}] = {} but row {i} of A sums to {row} (need c = A·1)",
                    c[i]
                )));
            }
        }
        if order == 0 {
            return Err(bad("claimed order must be ≥ 1".into()));
        }
        let t = Tableau {
            id: id.clone(),
            order,
            a: flat,
            b,
            c,
            embedded: None,
        };
        let got = crate::order_conditions::satisfied_order(&t.a, &t.b, order, TABLEAU_TOL);
        if got < order {
            return Err(OdeError::InvalidTableau {
                id,
                reason: format!(
                    "claims order {order} but satisfies the order conditions only up to order {got}"
                ),
            });
        }
        Ok(t)
    }

    /// Add an embedded weight vector b̂ of order `order` (for error
    /// estimation); validated like the main weights.
    pub fn with_embedded(mut self, b_hat: Vec<f64>, order: u32) -> Result<Self, OdeError> {
        let s = self.stages();
        let bad = |reason: String| OdeError::InvalidTableau {
            id: self.id.clone(),
            reason,
        };
        if b_hat.len() != s {
            return Err(bad(format!(
                "embedded weights have {} entries, expected {s}",
                b_hat.len()
            )));
        }
        if b_hat.iter().any(|v| !v.is_finite()) {
            return Err(bad("non-finite embedded weight".into()));
        }
        let got = crate::order_conditions::satisfied_order(&self.a, &b_hat, order, TABLEAU_TOL);
        if got < order {
            return Err(bad(format!(
                "embedded weights claim order {order} but satisfy only order {got}"
            )));
        }
        self.embedded = Some((b_hat, order));
        Ok(self)
    }

    /// The tableau's id.
    pub fn id(&self) -> &str {
        &self.id
    }
    /// Claimed (and verified) order.
    #[inline]
    pub fn order(&self) -> u32 {
        self.order
    }
    /// Number of stages s.
    #[inline]
    pub fn stages(&self) -> usize {
        self.b.len()
    }
    /// aᵢⱼ.
    #[inline]
    pub fn a(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.stages() + j]
    }
    /// A, row-major s×s.
    #[inline]
    pub fn a_flat(&self) -> &[f64] {
        &self.a
    }
    /// Weights b.
    #[inline]
    pub fn b(&self) -> &[f64] {
        &self.b
    }
    /// Nodes c.
    #[inline]
    pub fn c(&self) -> &[f64] {
        &self.c
    }
    /// Embedded weights b̂ and their order, if any.
    pub fn embedded(&self) -> Option<(&[f64], u32)> {
        self.embedded.as_ref().map(|(b, p)| (b.as_slice(), *p))
    }
    /// `true` if A is strictly lower triangular.
    pub fn is_explicit(&self) -> bool {
        let s = self.stages();
        (0..s).all(|i| (i..s).all(|j| self.a(i, j) == 0.0))
    }
    /// `true` if A is lower triangular (diagonally implicit).
    pub fn is_diagonally_implicit(&self) -> bool {
        let s = self.stages();
        (0..s).all(|i| (i + 1..s).all(|j| self.a(i, j) == 0.0))
    }

    /// Non-zero entries (j, aᵢⱼ) with j < i of each row of A, so explicit
    /// stage loops skip the zeros (SSP and RK4 rows are mostly zero) instead
    /// of streaming extra stage vectors through memory.
    pub(crate) fn lower_nonzeros(&self) -> Vec<Vec<(usize, f64)>> {
        (0..self.stages())
            .map(|i| {
                (0..i)
                    .filter(|&j| self.a(i, j) != 0.0)
                    .map(|j| (j, self.a(i, j)))
                    .collect()
            })
            .collect()
    }

    /// Non-zero weights (i, bᵢ), for the same reason.
    pub(crate) fn nonzero_weights(&self) -> Vec<(usize, f64)> {
        self.b
            .iter()
            .enumerate()
            .filter(|(_, b)| **b != 0.0)
            .map(|(i, b)| (i, *b))
            .collect()
    }

    /// R(z) = 1 + z bᵀ(I − zA)⁻¹𝟙. An explicit tableau evaluates it by
    /// forward substitution (exact to rounding at any |z|: the stability
    /// polynomial as the method itself computes it); otherwise by Gaussian
    /// elimination with partial pivoting on the s×s complex system, `None`
    /// where I − zA is singular (a pole of R). For a stiffly accurate tableau (b = last row of A)
    /// the same value is read off as the last stage of (I − zA)Y = 𝟙,
    /// which stays accurate at large |z|.
    pub fn stability(&self, z: Complex64) -> Option<Complex64> {
        stability_with(&self.a, &self.b, z)
    }
}

/// R(z) = 1 + z bᵀ(I − zA)⁻¹𝟙 for a row-major A and weights b.
pub(crate) fn stability_with(a: &[f64], b: &[f64], z: Complex64) -> Option<Complex64> {
    let s = b.len();
    if (0..s).all(|i| (i..s).all(|j| a[i * s + j] == 0.0)) {
        return explicit_stability(a, b, z);
    }
    let mut m: Vec<Complex64> = (0..s * s)
        .map(|k| {
            let (i, j) = (k / s, k % s);
            let id = if i == j { 1.0 } else { 0.0 };
            Complex64::new(id, 0.0) - z * a[k]
        })
        .collect();
    let mut rhs = vec![Complex64::new(1.0, 0.0); s];
    for col in 0..s {
        let p =
            (col..s).max_by(|&i, &j| m[i * s + col].norm().total_cmp(&m[j * s + col].norm()))?;
        if m[p * s + col].norm() < 1e-300 {
            return None;
        }
        if p != col {
            for j in 0..s {
                m.swap(p * s + j, col * s + j);
            }
            rhs.swap(p, col);
        }
        let piv = m[col * s + col];
        for i in col + 1..s {
            let f = m[i * s + col] / piv;
            if f != Complex64::new(0.0, 0.0) {
                for j in col..s {
                    let v = m[col * s + j];
                    m[i * s + j] -= f * v;
                }
                let r = rhs[col];
                rhs[i] -= f * r;
            }
        }
    }
    for i in (0..s).rev() {
        let mut acc = rhs[i];
        for j in i + 1..s {
            acc -= m[i * s + j] * rhs[j];
        }
        rhs[i] = acc / m[i * s + i];
    }
    // rhs is now the stage vector Y = (I − zA)⁻¹𝟙 of y' = λy from y₀ = 1.
    // Stiffly accurate (b = last row of A): R = Y_s exactly, which avoids
    // 1 + z bᵀY cancelling at large |z| (an ESDIRK's z·b₁ ≈ 10¹² at
    // z = −10¹² leaves R at rounding noise ≈ 10⁻⁴ instead of ≈ 10⁻¹¹).
    let r = if s > 0 && a[(s - 1) * s..] == *b {
        rhs[s - 1]
    } else {
        let btk: Complex64 = b.iter().zip(&rhs).map(|(bi, ki)| ki * *bi).sum();
        Complex64::new(1.0, 0.0) + z * btk
    };
    r.is_finite().then_some(r)
}

/// R(z) of an explicit tableau (A strictly lower triangular) by forward
/// substitution: Y₁ = 1, Yᵢ = 1 + z Σ_{j<i} aᵢⱼYⱼ, R = 1 + z Σ bᵢYᵢ — the
/// operations one step of the method performs on y' = λy from y₀ = 1, so
/// the value is what stepping gives. The pivoted elimination of the
/// general path reorders that sum at large |z| and loses it: at z = −10⁸
/// it gave |R| = 1.0·10³¹ for DOPRI5, whose stability polynomial
/// Σ_{k≤5} zᵏ/k! + z⁶/600 is 1.67·10⁴⁵ there (Hairer–Nørsett–Wanner I,
/// §II.4), and missed DOP853 by 56 orders of magnitude.
fn explicit_stability(a: &[f64], b: &[f64], z: Complex64) -> Option<Complex64> {
    let s = b.len();
    let one = Complex64::new(1.0, 0.0);
    let mut y = vec![one; s];
    for i in 1..s {
        let acc: Complex64 = (0..i).map(|j| y[j] * a[i * s + j]).sum();
        y[i] = one + z * acc;
    }
    let r = one + z * b.iter().zip(&y).map(|(bi, yi)| yi * *bi).sum::<Complex64>();
    r.is_finite().then_some(r)
}

/// The classical tableaus the catalog is built from. Each is built and
/// validated once per process and cloned on later calls (as are the
/// adaptive pairs' tableaus): checking order conditions can cost more than
/// a whole loose-tolerance solve (DOP853's 200 conditions ≈ 80 µs).
pub mod known {
    use super::Tableau;

    /// Forward Euler: one stage, b = (1). Order 1, R(z) = 1 + z.
    pub fn forward_euler() -> Tableau {
        static T: std::sync::OnceLock<Tableau> = std::sync::OnceLock::new();
        T.get_or_init(|| {
            Tableau::new("forward_euler", 1, vec![vec![0.0]], vec![1.0], vec![0.0])
                .expect("forward Euler tableau is valid")
        })
        .clone()
    }

    /// SSP RK2 (Heun): the lecture's two forward-Euler steps averaged,
    /// yₙ₊₁ = ½yₙ + ½ỹ₂, as a tableau. Order 2, R(z) = 1 + z + z²/2.
    pub fn ssp_rk2() -> Tableau {
        static T: std::sync::OnceLock<Tableau> = std::sync::OnceLock::new();
        T.get_or_init(|| {
            Tableau::new(
                "ssp_rk2",
                2,
                vec![vec![0.0, 0.0], vec![1.0, 0.0]],
                vec![0.5, 0.5],
                vec![0.0, 1.0],
            )
            .expect("SSP RK2 tableau is valid")
        })
        .clone()
    }

    /// SSP RK3 (Shu–Osher): the lecture's average form as a tableau,
    /// c = (0, 1, ½), a₂₁ = 1, a₃₁ = a₃₂ = ¼, b = (⅙, ⅙, ⅔). Order 3,
    /// R(z) = 1 + z + z²/2 + z³/6.
    pub fn ssp_rk3() -> Tableau {
        static T: std::sync::OnceLock<Tableau> = std::sync::OnceLock::new();
        T.get_or_init(|| {
            Tableau::new(
                "ssp_rk3",
                3,
                vec![
                    vec![0.0, 0.0, 0.0],
                    vec![1.0, 0.0, 0.0],
                    vec![0.25, 0.25, 0.0],
                ],
                vec![1.0 / 6.0, 1.0 / 6.0, 2.0 / 3.0],
                vec![0.0, 1.0, 0.5],
            )
            .expect("SSP RK3 tableau is valid")
        })
        .clone()
    }

    /// Classic RK4: c = (0, ½, ½, 1), b = (⅙, ⅓, ⅓, ⅙). Order 4,
    /// R(z) = Σ_{k≤4} zᵏ/k!, real-axis boundary ≈ −2.785.
    pub fn rk4() -> Tableau {
        static T: std::sync::OnceLock<Tableau> = std::sync::OnceLock::new();
        T.get_or_init(|| {
            Tableau::new(
                "rk4",
                4,
                vec![
                    vec![0.0, 0.0, 0.0, 0.0],
                    vec![0.5, 0.0, 0.0, 0.0],
                    vec![0.0, 0.5, 0.0, 0.0],
                    vec![0.0, 0.0, 1.0, 0.0],
                ],
                vec![1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0],
                vec![0.0, 0.5, 0.5, 1.0],
            )
            .expect("RK4 tableau is valid")
        })
        .clone()
    }

    /// Butcher's 7-stage method of order 6 (Butcher 1964; Hairer–Nørsett–
    /// Wanner I, §II.5): c = (0, ⅓, ⅔, ⅓, ⅚, ⅙, 1),
    /// b = (13/200, 0, 11/40, 11/40, 4/25, 4/25, 13/200). Seven stages is the
    /// minimum for order 6. R(z) = Σ_{k≤6} zᵏ/k! + (bᵀA⁶𝟙) z⁷, the last
    /// coefficient being the method's own (order 6 fixes only the first
    /// seven).
    pub fn butcher6() -> Tableau {
        static T: std::sync::OnceLock<Tableau> = std::sync::OnceLock::new();
        T.get_or_init(|| {
            Tableau::new(
                "butcher6",
                6,
                vec![
                    vec![0.0; 7],
                    vec![1.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    vec![0.0, 2.0 / 3.0, 0.0, 0.0, 0.0, 0.0, 0.0],
                    vec![1.0 / 12.0, 1.0 / 3.0, -1.0 / 12.0, 0.0, 0.0, 0.0, 0.0],
                    vec![
                        25.0 / 48.0,
                        -55.0 / 24.0,
                        35.0 / 48.0,
                        15.0 / 8.0,
                        0.0,
                        0.0,
                        0.0,
                    ],
                    vec![3.0 / 20.0, -11.0 / 24.0, -1.0 / 8.0, 0.5, 0.1, 0.0, 0.0],
                    vec![
                        -261.0 / 260.0,
                        33.0 / 13.0,
                        43.0 / 156.0,
                        -118.0 / 39.0,
                        32.0 / 195.0,
                        80.0 / 39.0,
                        0.0,
                    ],
                ],
                vec![
                    13.0 / 200.0,
                    0.0,
                    11.0 / 40.0,
                    11.0 / 40.0,
                    4.0 / 25.0,
                    4.0 / 25.0,
                    13.0 / 200.0,
                ],
                vec![
                    0.0,
                    1.0 / 3.0,
                    2.0 / 3.0,
                    1.0 / 3.0,
                    5.0 / 6.0,
                    1.0 / 6.0,
                    1.0,
                ],
            )
            .expect("Butcher's order-6 tableau is valid")
        })
        .clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// γₖ = bᵀA^(k−1)𝟙, the coefficients of an explicit method's stability
    /// polynomial R(z) = 1 + Σₖ γₖzᵏ, by repeated products with A: a second
    /// route to R that shares no code with the forward substitution.
    fn polynomial(t: &Tableau, z: Complex64) -> Complex64 {
        let s = t.stages();
        let mut v = vec![1.0; s];
        let mut r = Complex64::new(1.0, 0.0);
        let mut zk = Complex64::new(1.0, 0.0);
        for _ in 0..s {
            zk *= z;
            let g: f64 = t.b().iter().zip(&v).map(|(b, x)| b * x).sum();
            r += zk * g;
            v = (0..s)
                .map(|i| (0..s).map(|j| t.a(i, j) * v[j]).sum())
                .collect();
        }
        r
    }

    #[test]
    fn explicit_r_at_large_z_is_the_stability_polynomial() {
        // DOPRI5: R(z) = Σ_{k≤5} zᵏ/k! + z⁶/600 (Hairer–Nørsett–Wanner I,
        // §II.4); at z = −10⁸ that is 1.6666665833e45.
        let z = Complex64::new(-1e8, 0.0);
        let x = z.re;
        let exact = 1.0
            + x
            + x * x / 2.0
            + x.powi(3) / 6.0
            + x.powi(4) / 24.0
            + x.powi(5) / 120.0
            + x.powi(6) / 600.0;
        let r = crate::adaptive::dopri5().stability(z).unwrap();
        assert!((r.re / exact - 1.0).abs() < 1e-12, "{r} vs {exact}");
        for t in [
            known::forward_euler(),
            known::ssp_rk2(),
            known::ssp_rk3(),
            known::rk4(),
            known::butcher6(),
            crate::adaptive::bs3(),
            crate::adaptive::dopri5(),
            crate::adaptive::dop853(),
        ] {
            for z in [
                Complex64::new(-1e8, 0.0),
                Complex64::new(-1e4, 3e3),
                Complex64::new(-2.5, 1.0),
                Complex64::new(0.0, 2.0),
            ] {
                let (a, b) = (t.stability(z).unwrap(), polynomial(&t, z));
                assert!(
                    (a - b).norm() <= 1e-9 * b.norm(),
                    "{}: R({z}) = {a}, polynomial {b}",
                    t.id()
                );
            }
        }
    }
}
