//! Linear stability and accuracy of the mechanical schemes on the model
//! problem x'' = −ω²x − 2ζωx' (slides "Newmark Methods"; the lecture's
//! "Forward Euler: Stability" argument carried over to second order).
//!
//! Every scheme here is linear on this problem, so one step is a linear map
//! of its whole state: (x, v) and the values it carries between steps
//! ([`MechStepper::carried`]; aₙ for the Newmark family and the α-methods).
//! [`amplification`] obtains that (2 + c)×(2 + c) matrix A(Ω, ζ), Ω = ωΔt,
//! generically: it writes each unit vector of (x, v, carried) into the
//! actual stepper ([`MechStepper::set_carried`]), takes one step of the
//! oscillator with ω = 1 and Δt = Ω, and reads the state back as a column.
//! [`newmark_closed_form`] writes Newmark(β, γ)'s 2×2 map from its formulas,
//! as an independent cross-check. From the eigenvalues: the spectral radius
//! ρ = max |λ| of the full matrix (an eigenvalue of a carried component is
//! as real as any other: the state decays like ρⁿ), and from the principal
//! pair λ = ρₚe^{±iθ} (the complex pair nearest the exact e^{(−ζ ± i√(1−ζ²))Ω})
//! the relative period error T̄/T − 1 = Ω√(1 − ζ²)/θ − 1, the numerical
//! damping ratio ξ̄ = −ln ρₚ/θ (Hilber–Hughes–Taylor's definition
//! λ = e^{Ω̄(−ξ̄ ± i)}), and the algorithmic part ξ̄ − ζ/√(1 − ζ²) (the exact
//! solution's own ξ̄).
//!
//! Building the full matrix matters: the analysis used to reset the stepper
//! before each column, i.e. it analysed a 2×2 map that always starts from
//! aₙ = M⁻¹F(xₙ, vₙ). For Newmark that is harmless (aₙ₊₁ = M⁻¹Fₙ₊₁ is a
//! function of the new state, the third eigenvalue is 0), but an α-scheme's
//! aₙ is not, and the 2×2 map reported ρ(Ω = 100) = 0.924 for HHT-α with
//! α = −0.1 where stepping decays at 0.818, and 0.901 instead of 0.5 for
//! α = −⅓ (`tests/mechanical_carried_state.rs`).

use num_complex::Complex64;
use serde::{Serialize, Serializer};

use super::catalog::MechEntry;
use super::systems::DampedOscillator;
use super::{MechStepper, MechanicalSystem};
use crate::OdeError;

/// Largest state (x, v and carried values of one degree of freedom) the
/// analysis handles: 2 + 6 carried values.
pub const MAX_STATE: usize = 8;

/// A small square real matrix, row-major, of dimension ≤ [`MAX_STATE`]
/// (fixed storage, so [`Amplification`] stays `Copy`). Serialises as its
/// `dim` rows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StateMatrix {
    dim: usize,
    m: [[f64; MAX_STATE]; MAX_STATE],
}

impl StateMatrix {
    /// The zero matrix of dimension `dim`. Panics if `dim` > [`MAX_STATE`]
    /// (a programming error: [`amplification`] checks it first).
    #[track_caller]
    pub fn zeros(dim: usize) -> Self {
        assert!(dim <= MAX_STATE, "state dimension {dim} > {MAX_STATE}");
        StateMatrix {
            dim,
            m: [[0.0; MAX_STATE]; MAX_STATE],
        }
    }

    /// From rows (all of length `rows.len()`).
    ///
    /// ```
    /// use ode::mechanical::analysis::StateMatrix;
    /// let m = StateMatrix::from_rows(&[vec![1.0, 2.0], vec![3.0, 4.0]]);
    /// assert_eq!((m.dim(), m.get(1, 0)), (2, 3.0));
    /// ```
    #[track_caller]
    pub fn from_rows(rows: &[Vec<f64>]) -> Self {
        let mut s = Self::zeros(rows.len());
        for (i, r) in rows.iter().enumerate() {
            assert_eq!(r.len(), rows.len(), "square matrix");
            s.m[i][..r.len()].copy_from_slice(r);
        }
        s
    }

    /// Dimension.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Entry (row, column).
    pub fn get(&self, row: usize, col: usize) -> f64 {
        self.m[row][col]
    }

    /// Set entry (row, column).
    pub fn set(&mut self, row: usize, col: usize, value: f64) {
        self.m[row][col] = value;
    }

    /// The rows as vectors.
    pub fn rows(&self) -> Vec<Vec<f64>> {
        (0..self.dim)
            .map(|i| self.m[i][..self.dim].to_vec())
            .collect()
    }

    /// The upper-left 2×2 block.
    pub fn block2(&self) -> [[f64; 2]; 2] {
        [[self.m[0][0], self.m[0][1]], [self.m[1][0], self.m[1][1]]]
    }

    /// Eigenvalues, by faer's real Schur (QR) iteration after a diagonal
    /// similarity scaling by powers of 2 that equalises row and column norms
    /// (Parlett–Reinsch balancing: the columns of a stepped matrix at
    /// Ω = 10⁴ differ by Ω² in scale, which costs digits unbalanced).
    /// Errors: [`OdeError::Unsupported`] if the iteration fails or an entry
    /// is not finite.
    pub fn eigenvalues(&self) -> Result<Vec<Complex64>, OdeError> {
        let n = self.dim;
        if self
            .m
            .iter()
            .take(n)
            .flat_map(|r| &r[..n])
            .any(|v| !v.is_finite())
        {
            return Err(eig_error("non-finite matrix entry"));
        }
        let b = self.balanced();
        let mat = faer::Mat::<f64>::from_fn(n, n, |i, j| b.m[i][j]);
        mat.eigenvalues()
            .map_err(|_| eig_error("the QR iteration did not converge"))
    }

    /// D A D⁻¹ with D diagonal (powers of 2, so exact), rows and columns
    /// of comparable norm.
    fn balanced(&self) -> StateMatrix {
        let n = self.dim;
        let mut b = *self;
        for _ in 0..100 {
            let mut done = true;
            for i in 0..n {
                let (mut c, mut r) = (0.0f64, 0.0f64);
                for j in 0..n {
                    if j != i {
                        c += b.m[j][i].abs();
                        r += b.m[i][j].abs();
                    }
                }
                if c == 0.0 || r == 0.0 {
                    continue;
                }
                let mut f = 1.0f64;
                let s = c + r;
                let (mut c2, mut r2) = (c, r);
                while c2 < r2 / 2.0 {
                    f *= 2.0;
                    c2 *= 2.0;
                    r2 /= 2.0;
                }
                while c2 > r2 * 2.0 {
                    f /= 2.0;
                    c2 /= 2.0;
                    r2 *= 2.0;
                }
                if (c2 + r2) < 0.95 * s {
                    done = false;
                    for j in 0..n {
                        b.m[i][j] /= f;
                        b.m[j][i] *= f;
                    }
                }
            }
            if done {
                break;
            }
        }
        b
    }

    /// Coefficients c₀ = 1, c₁, …, c_n of det(λI − A) = Σ cₖ λ^{n−k}
    /// (Faddeev–LeVerrier on the balanced matrix; exact in exact arithmetic
    /// and well-behaved for the n ≤ 8 here).
    #[allow(clippy::needless_range_loop)] // matrix products read as written
    pub fn characteristic_polynomial(&self) -> Vec<f64> {
        let n = self.dim;
        let a = self.balanced();
        let mut c = vec![0.0; n + 1];
        c[0] = 1.0;
        // M₁ = I, cₖ = −tr(A Mₖ)/k, Mₖ₊₁ = A Mₖ + cₖ I.
        let mut mk = [[0.0; MAX_STATE]; MAX_STATE];
        for (i, row) in mk.iter_mut().enumerate().take(n) {
            row[i] = 1.0;
        }
        for k in 1..=n {
            let mut am = [[0.0; MAX_STATE]; MAX_STATE];
            for i in 0..n {
                for j in 0..n {
                    am[i][j] = (0..n).map(|l| a.m[i][l] * mk[l][j]).sum();
                }
            }
            let tr: f64 = (0..n).map(|i| am[i][i]).sum();
            c[k] = -tr / k as f64;
            for i in 0..n {
                for j in 0..n {
                    mk[i][j] = am[i][j] + if i == j { c[k] } else { 0.0 };
                }
            }
        }
        c
    }
}

fn eig_error(reason: &str) -> OdeError {
    OdeError::Unsupported {
        method: "amplification eigenvalues".into(),
        reason: reason.into(),
    }
}

impl Serialize for StateMatrix {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.rows().serialize(s)
    }
}

/// The eigenvalues of a [`StateMatrix`] as (re, im), fixed storage;
/// serialises as its `len` pairs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spectrum {
    len: usize,
    values: [(f64, f64); MAX_STATE],
}

impl Spectrum {
    fn new(ev: &[Complex64]) -> Self {
        let mut values = [(0.0, 0.0); MAX_STATE];
        for (v, e) in values.iter_mut().zip(ev) {
            *v = (e.re, e.im);
        }
        Spectrum {
            len: ev.len().min(MAX_STATE),
            values,
        }
    }

    /// The eigenvalues as (re, im).
    pub fn as_slice(&self) -> &[(f64, f64)] {
        &self.values[..self.len]
    }
}

impl Serialize for Spectrum {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.as_slice().serialize(s)
    }
}

/// One step of a scheme on the model problem at Ω = ωΔt and damping ζ.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Amplification {
    /// Ω = ωΔt.
    pub omega_dt: f64,
    /// Physical damping ratio ζ.
    pub zeta: f64,
    /// The map (x₀, v₀) ↦ (x₁, v₁) of one step from a fresh start (carried
    /// values recomputed from the state, as after [`MechStepper::reset`]),
    /// row-major, ω = 1. For a scheme without memory, or one whose carried
    /// values are a function of the new state (Newmark's aₙ₊₁ = M⁻¹Fₙ₊₁),
    /// its eigenvalues are the scheme's; for an α-scheme they are not, and
    /// everything below comes from [`full`](Self::full).
    pub matrix: [[f64; 2]; 2],
    /// The full amplification matrix over (x, v, carried values):
    /// (x₁, v₁, c₁) = A (x₀, v₀, c₀); equal to `matrix` when the scheme
    /// carries nothing.
    pub full: StateMatrix,
    /// Every eigenvalue of [`full`](Self::full).
    pub all_eigenvalues: Spectrum,
    /// The principal pair (re, im) when there is one (see
    /// [`relative_period_error`](Self::relative_period_error)), otherwise
    /// the two eigenvalues of largest modulus.
    pub eigenvalues: [(f64, f64); 2],
    /// ρ(A) = max |λ| over the full matrix.
    pub spectral_radius: f64,
    /// T̄/T_d − 1 (T_d the exact damped period) from the principal pair:
    /// the complex-conjugate pair nearest the exact e^{(−ζ ± i√(1−ζ²))Ω};
    /// `None` when no eigenvalue is complex (the numerical solution does
    /// not oscillate).
    pub relative_period_error: Option<f64>,
    /// ξ̄ = −ln ρₚ/θ of the principal pair ρₚe^{±iθ}; `None` without one.
    pub damping_ratio: Option<f64>,
    /// ξ̄ − ζ/√(1 − ζ²): damping added (> 0) or removed (< 0) by the scheme.
    pub algorithmic_damping: Option<f64>,
}

impl Amplification {
    /// Eigen-analysis of a given 2×2 amplification matrix (closed forms).
    ///
    /// ```
    /// use ode::mechanical::Amplification;
    /// // The exact flow of x'' = −x over Δt = 0.1 is a rotation by 0.1.
    /// let (s, c) = 0.1f64.sin_cos();
    /// let a = Amplification::from_matrix(0.1, 0.0, [[c, s], [-s, c]]);
    /// assert!((a.spectral_radius - 1.0).abs() < 1e-15);
    /// assert!(a.relative_period_error.unwrap().abs() < 1e-13);
    /// ```
    pub fn from_matrix(omega_dt: f64, zeta: f64, m: [[f64; 2]; 2]) -> Self {
        let tr = m[0][0] + m[1][1];
        let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
        let half = 0.5 * tr;
        let disc = half * half - det;
        let exact_xi = zeta / (1.0 - zeta * zeta).sqrt();
        let full = StateMatrix::from_rows(&[m[0].to_vec(), m[1].to_vec()]);
        if disc < 0.0 {
            let im = (-disc).sqrt();
            let rho = det.max(0.0).sqrt();
            let theta = im.atan2(half);
            let xi = -rho.ln() / theta;
            let ev = [(half, im), (half, -im)];
            Amplification {
                omega_dt,
                zeta,
                matrix: m,
                full,
                all_eigenvalues: Spectrum::new(&ev.map(|(r, i)| Complex64::new(r, i))),
                eigenvalues: ev,
                spectral_radius: rho,
                relative_period_error: Some(omega_dt * (1.0 - zeta * zeta).sqrt() / theta - 1.0),
                damping_ratio: Some(xi),
                algorithmic_damping: Some(xi - exact_xi),
            }
        } else {
            let s = disc.sqrt();
            let (l1, l2) = (half + s, half - s);
            let ev = [(l1, 0.0), (l2, 0.0)];
            Amplification {
                omega_dt,
                zeta,
                matrix: m,
                full,
                all_eigenvalues: Spectrum::new(&ev.map(|(r, i)| Complex64::new(r, i))),
                eigenvalues: ev,
                spectral_radius: l1.abs().max(l2.abs()),
                relative_period_error: None,
                damping_ratio: None,
                algorithmic_damping: None,
            }
        }
    }

    /// Eigen-analysis of a full amplification matrix over (x, v, carried),
    /// with `fresh` the 2×2 fresh-start map for [`matrix`](Self::matrix). A
    /// 2×2 `full` uses the closed forms of [`from_matrix`](Self::from_matrix);
    /// larger ones [`StateMatrix::eigenvalues`].
    ///
    /// ```
    /// use ode::mechanical::analysis::{Amplification, StateMatrix};
    /// // A rotation by 0.1 plus a carried value that halves each step.
    /// let (s, c) = 0.1f64.sin_cos();
    /// let m = StateMatrix::from_rows(&[vec![c, s, 0.0], vec![-s, c, 0.0], vec![0.0, 0.0, 0.5]]);
    /// let a = Amplification::from_full(0.1, 0.0, m, [[c, s], [-s, c]]).unwrap();
    /// assert!((a.spectral_radius - 1.0).abs() < 1e-14);
    /// assert!(a.relative_period_error.unwrap().abs() < 1e-12);
    /// ```
    pub fn from_full(
        omega_dt: f64,
        zeta: f64,
        full: StateMatrix,
        fresh: [[f64; 2]; 2],
    ) -> Result<Self, OdeError> {
        if full.dim() == 2 {
            let mut a = Self::from_matrix(omega_dt, zeta, full.block2());
            a.matrix = fresh;
            return Ok(a);
        }
        let ev = full.eigenvalues()?;
        let spectral_radius = ev.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let wd = (1.0 - zeta * zeta).sqrt();
        let exact = Complex64::new(-zeta * omega_dt, wd * omega_dt).exp();
        let principal = ev
            .iter()
            .filter(|l| l.im > 0.0)
            .min_by(|a, b| (**a - exact).norm().total_cmp(&(**b - exact).norm()))
            .copied();
        let (eigenvalues, period, xi) = match principal {
            Some(p) => {
                let (rho, theta) = (p.norm(), p.arg());
                let xi = -rho.ln() / theta;
                (
                    [(p.re, p.im), (p.re, -p.im)],
                    Some(omega_dt * wd / theta - 1.0),
                    Some(xi),
                )
            }
            None => {
                let mut by = ev.clone();
                by.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
                let pick = |k: usize| by.get(k).map_or((0.0, 0.0), |l| (l.re, l.im));
                ([pick(0), pick(1)], None, None)
            }
        };
        let exact_xi = zeta / wd;
        Ok(Amplification {
            omega_dt,
            zeta,
            matrix: fresh,
            full,
            all_eigenvalues: Spectrum::new(&ev),
            eigenvalues,
            spectral_radius,
            relative_period_error: period,
            damping_ratio: xi,
            algorithmic_damping: xi.map(|x| x - exact_xi),
        })
    }
}

/// The full amplification matrix of `stepper` on x'' = −x − 2ζx' with
/// Δt = Ω (ω = 1): column j is one step from the j-th unit vector of
/// (x, v, carried), written with [`MechStepper::set_carried`] after a
/// reset and read back with [`MechStepper::carried`]. `stepper` must be
/// built for one degree of freedom. Errors: the step's own errors,
/// [`OdeError::Unsupported`] for more than [`MAX_STATE`] state values or a
/// stepper that hands back no carried values after a step.
///
/// ```
/// use ode::mechanical::{MechStepper, Newmark, analysis::full_amplification_matrix};
/// // HHT-α carries aₙ: a 3×3 matrix over (x, v, a).
/// let mut s = Newmark::hht_alpha(-0.1, 1).unwrap();
/// assert_eq!(full_amplification_matrix(&mut s, 1.0, 0.0).unwrap().dim(), 3);
/// ```
pub fn full_amplification_matrix(
    stepper: &mut dyn MechStepper<dyn MechanicalSystem>,
    omega_dt: f64,
    zeta: f64,
) -> Result<StateMatrix, OdeError> {
    let osc = DampedOscillator::new(1.0, zeta, 1.0);
    let c = stepper.carried_len();
    let n = 2 + c;
    if n > MAX_STATE {
        return Err(OdeError::Unsupported {
            method: stepper.id().to_string(),
            reason: format!(
                "{c} carried values; the analysis handles at most {}",
                MAX_STATE - 2
            ),
        });
    }
    let mut m = StateMatrix::zeros(n);
    let mut carried = [0.0; MAX_STATE];
    for col in 0..n {
        let mut x = [if col == 0 { 1.0 } else { 0.0 }];
        let mut v = [if col == 1 { 1.0 } else { 0.0 }];
        for (k, cv) in carried.iter_mut().enumerate().take(c) {
            *cv = if col == 2 + k { 1.0 } else { 0.0 };
        }
        stepper.reset();
        stepper.set_carried(&carried[..c])?;
        stepper.step(&osc, 0.0, omega_dt, &mut x, &mut v)?;
        m.set(0, col, x[0]);
        m.set(1, col, v[0]);
        if c > 0 {
            let back = stepper.carried().ok_or_else(|| OdeError::Unsupported {
                method: stepper.id().to_string(),
                reason: "no carried values after a step".into(),
            })?;
            check_back(back.len(), c)?;
            for (k, b) in back.iter().enumerate() {
                m.set(2 + k, col, *b);
            }
        }
    }
    stepper.reset();
    Ok(m)
}

fn check_back(found: usize, expected: usize) -> Result<(), OdeError> {
    crate::error::check_dim("carried values read back", expected, found)
}

/// The amplification of one step of `stepper` at Ω and ζ: the full matrix
/// ([`full_amplification_matrix`]) and its eigen-analysis, with
/// [`Amplification::matrix`] the fresh-start 2×2 map (one step from
/// (1, 0) and from (0, 1) after a reset).
///
/// ```
/// use ode::mechanical::{Newmark, amplification};
/// let a = amplification(&mut Newmark::average_acceleration(1), 100.0, 0.0).unwrap();
/// assert!((a.spectral_radius - 1.0).abs() < 1e-12); // trapezoidal: |λ| = 1
/// // HHT-α with α = −⅓: the three eigenvalues meet at −½ as Ω → ∞.
/// let a = amplification(&mut Newmark::hht_alpha(-1.0 / 3.0, 1).unwrap(), 100.0, 0.0).unwrap();
/// assert!((a.spectral_radius - 0.537).abs() < 1e-3 && a.full.dim() == 3);
/// ```
#[allow(clippy::needless_range_loop)] // m[row][col] reads as the matrix it is
pub fn amplification(
    stepper: &mut dyn MechStepper<dyn MechanicalSystem>,
    omega_dt: f64,
    zeta: f64,
) -> Result<Amplification, OdeError> {
    let osc = DampedOscillator::new(1.0, zeta, 1.0);
    let mut m = [[0.0; 2]; 2];
    for col in 0..2 {
        let mut x = [if col == 0 { 1.0 } else { 0.0 }];
        let mut v = [if col == 1 { 1.0 } else { 0.0 }];
        stepper.reset();
        stepper.step(&osc, 0.0, omega_dt, &mut x, &mut v)?;
        m[0][col] = x[0];
        m[1][col] = v[0];
    }
    stepper.reset();
    let full = if stepper.carried_len() == 0 {
        StateMatrix::from_rows(&[m[0].to_vec(), m[1].to_vec()])
    } else {
        full_amplification_matrix(stepper, omega_dt, zeta)?
    };
    Amplification::from_full(omega_dt, zeta, full, m)
}

/// ρ(Ω, ζ): the spectral radius of the full amplification matrix of one
/// step of `stepper` (built for one degree of freedom) on x'' = −x − 2ζx'
/// with Δt = Ω ([`amplification`]). A step that overflows (an explicit
/// scheme far beyond its stability limit) is reported as ρ = ∞, not as an
/// error.
///
/// ```
/// use ode::mechanical::{Newmark, analysis::spectral_radius};
/// // Generalized-α with ρ∞ = 0.5: every eigenvalue tends to −½.
/// let r = spectral_radius(&mut Newmark::generalized_alpha(0.5, 1).unwrap(), 1e6, 0.0).unwrap();
/// assert!((r - 0.5).abs() < 1e-3);
/// ```
pub fn spectral_radius(
    stepper: &mut dyn MechStepper<dyn MechanicalSystem>,
    omega_dt: f64,
    zeta: f64,
) -> Result<f64, OdeError> {
    match amplification(stepper, omega_dt, zeta) {
        Ok(a) if a.spectral_radius.is_nan() => Ok(f64::INFINITY),
        Ok(a) => Ok(a.spectral_radius),
        Err(OdeError::NonFinite { .. }) => Ok(f64::INFINITY),
        Err(e) => Err(e),
    }
}

/// A of Newmark(β, γ) written out from the scheme's formulas (slide
/// "Newmark Methods") with aₙ = −xₙ − 2ζvₙ and
/// aₙ₊₁ = −[xₙ + Ωvₙ + Ω²(½ − β)aₙ + 2ζ(vₙ + Ω(1 − γ)aₙ)] / (1 + 2ζγΩ + βΩ²).
///
/// ```
/// use ode::mechanical::analysis::newmark_closed_form;
/// // Central difference, undamped: trace 2 − Ω², determinant 1.
/// let a = newmark_closed_form(0.0, 0.5, 1.5, 0.0);
/// assert!((a.matrix[0][0] + a.matrix[1][1] - (2.0 - 2.25)).abs() < 1e-14);
/// ```
#[allow(clippy::needless_range_loop)]
pub fn newmark_closed_form(beta: f64, gamma: f64, omega_dt: f64, zeta: f64) -> Amplification {
    let h = omega_dt;
    let mut m = [[0.0; 2]; 2];
    for col in 0..2 {
        let (x, v) = if col == 0 { (1.0, 0.0) } else { (0.0, 1.0) };
        let a0 = -x - 2.0 * zeta * v;
        let xp = x + h * v + h * h * (0.5 - beta) * a0;
        let vp = v + h * (1.0 - gamma) * a0;
        let a1 = -(xp + 2.0 * zeta * vp) / (1.0 + 2.0 * zeta * gamma * h + beta * h * h);
        m[0][col] = xp + beta * h * h * a1;
        m[1][col] = vp + gamma * h * a1;
    }
    Amplification::from_matrix(omega_dt, zeta, m)
}

/// Settings of the critical-Ω search.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CriticalSearch {
    /// Smallest Ω sampled. Default 1e-3.
    pub omega_min: f64,
    /// Largest Ω sampled. Default 1e3.
    pub omega_max: f64,
    /// Log-spaced samples in [Ω_min, Ω_max] before bisection. Default 600.
    pub samples: usize,
    /// Unstable means ρ > 1 + `rho_tol` (round-off on |λ| = 1). Default 1e-9.
    pub rho_tol: f64,
    /// Bisection stops at this bracket width. Default 1e-12.
    pub omega_tol: f64,
}

impl Default for CriticalSearch {
    fn default() -> Self {
        CriticalSearch {
            omega_min: 1e-3,
            omega_max: 1e3,
            samples: 600,
            rho_tol: 1e-9,
            omega_tol: 1e-12,
        }
    }
}

/// The critical Ω: the first Ω where ρ(A(Ω, ζ)) exceeds 1, by a log-spaced
/// scan and bisection on the stepped amplification matrix. `None` when
/// ρ ≤ 1 + tol at every sample up to Ω_max (unconditionally stable as far as
/// sampled); `Some(0.0)` when already unstable at Ω_min (no stable range,
/// e.g. the constant-acceleration equations).
///
/// ```
/// use ode::mechanical::{Newmark, critical_omega, analysis::CriticalSearch};
/// let c = critical_omega(&mut Newmark::central_difference(1), 0.0, CriticalSearch::default());
/// assert!((c.unwrap().unwrap() - 2.0).abs() < 1e-9);
/// ```
pub fn critical_omega(
    stepper: &mut dyn MechStepper<dyn MechanicalSystem>,
    zeta: f64,
    search: CriticalSearch,
) -> Result<Option<f64>, OdeError> {
    if !(search.omega_min > 0.0 && search.omega_max > search.omega_min && search.samples >= 2) {
        return Err(OdeError::InvalidOption {
            name: "critical search range",
            value: format!("[{}, {}]", search.omega_min, search.omega_max),
            allowed: "0 < omega_min < omega_max and samples ≥ 2",
        });
    }
    let unstable = |s: &mut dyn MechStepper<dyn MechanicalSystem>, om: f64| {
        // A blown-up step (NaN) at huge Ω counts as unstable, not as an error.
        match amplification(s, om, zeta) {
            Ok(a) => Ok(a.spectral_radius.is_nan() || a.spectral_radius > 1.0 + search.rho_tol),
            Err(OdeError::NonFinite { .. }) => Ok(true),
            Err(e) => Err(e),
        }
    };
    if unstable(stepper, search.omega_min)? {
        return Ok(Some(0.0));
    }
    let ratio = (search.omega_max / search.omega_min).powf(1.0 / (search.samples - 1) as f64);
    let mut lo = search.omega_min;
    for k in 1..search.samples {
        let hi = search.omega_min * ratio.powi(k as i32);
        if unstable(stepper, hi)? {
            let mut hi = hi;
            while hi - lo > search.omega_tol * hi.max(1.0) {
                let mid = 0.5 * (lo + hi);
                if unstable(stepper, mid)? {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            return Ok(Some(0.5 * (lo + hi)));
        }
        lo = hi;
    }
    Ok(None)
}

/// A scheme's analysis: amplification at each sampled Ω and its critical Ω.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SchemeAnalysis {
    /// Method id.
    pub id: String,
    /// Order the method claims.
    pub order: u32,
    /// Newmark β, where the scheme has one.
    pub beta: Option<f64>,
    /// Newmark γ, where the scheme has one.
    pub gamma: Option<f64>,
    /// Physical damping ratio ζ of the model problem.
    pub zeta: f64,
    /// See [`critical_omega`].
    pub critical_omega: Option<f64>,
    /// A(Ω, ζ) at each requested Ω.
    pub samples: Vec<Amplification>,
}

/// Analyse one catalog scheme at damping ζ over the given Ω values.
///
/// ```
/// use ode::mechanical::{analyse, catalog};
/// let e = catalog().into_iter().find(|e| e.id == "fox_goodwin").unwrap();
/// let a = analyse(&e, 0.0, &[0.1, 1.0]).unwrap();
/// assert!((a.critical_omega.unwrap() - 6f64.sqrt()).abs() < 1e-9);
/// // Fox–Goodwin's period error is fourth order: tiny at Ω = 0.1.
/// assert!(a.samples[0].relative_period_error.unwrap().abs() < 1e-6);
/// ```
pub fn analyse(entry: &MechEntry, zeta: f64, omegas: &[f64]) -> Result<SchemeAnalysis, OdeError> {
    let mut s = (entry.build)(1)?;
    let samples = omegas
        .iter()
        .map(|&om| amplification(s.as_mut(), om, zeta))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(SchemeAnalysis {
        id: entry.id.to_string(),
        order: entry.order,
        beta: entry.beta,
        gamma: entry.gamma,
        zeta,
        critical_omega: critical_omega(s.as_mut(), zeta, CriticalSearch::default())?,
        samples,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constant_acceleration_determinant_and_real_eigenvalues() {
        // β = γ = 0, undamped: det A = 1 + Ω²/2 > 1 for every Ω > 0.
        for om in [0.01, 0.5, 1.5] {
            let a = newmark_closed_form(0.0, 0.0, om, 0.0);
            let m = a.matrix;
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            assert!((det - (1.0 + 0.5 * om * om)).abs() < 1e-14);
            assert!(a.spectral_radius > 1.0);
        }
        // A real-eigenvalue matrix has no period and no damping ratio.
        let a = Amplification::from_matrix(1.0, 0.0, [[0.5, 0.0], [0.0, -0.9]]);
        assert!((a.spectral_radius - 0.9).abs() < 1e-15);
        assert!(a.relative_period_error.is_none() && a.damping_ratio.is_none());
    }
}
