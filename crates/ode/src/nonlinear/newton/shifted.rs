//! Complex-shifted matrices σD − J on the core's stored Jacobian, for
//! families whose Newton iteration decouples into complex systems: Radau
//! IIA's transformed simplified Newton (Hairer & Wanner, *Solving ODEs II*,
//! §IV.8) solves one real system with W = D − cJ (the core's
//! [`Newton::factor`]) and one complex system (σD − J)(u + iv) = r + is per
//! iteration, instead of one 3n×3n system.
//!
//! Storage follows J's store: a dense J gives a complex dense LU
//! ([`ComplexDenseLu`], ≈ 4n³/3 real flops); a sparse J the real 2n×2n form
//!
//! [[aD − J, −bD], [bD, aD − J]] [u; v] = [r; s],  σ = a + ib,
//!
//! through sparse LU on J's pattern doubled (symbolic analysis once, at the
//! first factorization). Matrix-free CG has no SPD complex counterpart and
//! is refused. The solver is allocated at the first factorization, like the
//! sparse store; after that nothing allocates.

use num_complex::Complex64;

use super::{Newton, Store};
use crate::linear::{ComplexDenseLu, LinearOperator, LinearSolver, SparseLu};
use crate::nonlinear::StageFunction;
use crate::{OdeError, StepStats};

/// The factorization of σD − J (one per Newton: its size does not matter).
#[derive(Debug)]
#[allow(clippy::large_enum_variant)]
pub(super) enum ShiftSolver {
    Dense(ComplexDenseLu),
    /// The real 2n×2n form; `rhs` stacks [r; s].
    Sparse {
        lu: SparseLu,
        rhs: Vec<f64>,
    },
}

/// The real 2n×2n form of σD − J over a sparse J, values in the order of
/// [`real_form_pattern`].
struct RealForm<'a> {
    n: usize,
    pattern: &'a [(usize, usize)],
    values: &'a [f64],
    mass: Option<&'a [f64]>,
    sigma: Complex64,
}

/// The pattern of [[aD − J, −bD], [bD, aD − J]]: J twice, then the two
/// diagonals of aD, then −bD and bD.
fn real_form_pattern(n: usize, pattern: &[(usize, usize)]) -> Vec<(usize, usize)> {
    let mut p = Vec::with_capacity(2 * pattern.len() + 4 * n);
    p.extend_from_slice(pattern);
    p.extend(pattern.iter().map(|&(i, j)| (i + n, j + n)));
    p.extend((0..n).map(|i| (i, i)));
    p.extend((0..n).map(|i| (i + n, i + n)));
    p.extend((0..n).map(|i| (i, i + n)));
    p.extend((0..n).map(|i| (i + n, i)));
    p
}

impl RealForm<'_> {
    fn d(&self, i: usize) -> f64 {
        self.mass.map_or(1.0, |m| m[i])
    }
}

impl LinearOperator for RealForm<'_> {
    fn dim(&self) -> usize {
        2 * self.n
    }
    fn apply(&self, x: &[f64], y: &mut [f64]) {
        let n = self.n;
        let (a, b) = (self.sigma.re, self.sigma.im);
        for i in 0..n {
            let d = self.d(i);
            y[i] = a * d * x[i] - b * d * x[i + n];
            y[i + n] = b * d * x[i] + a * d * x[i + n];
        }
        for (&(i, j), v) in self.pattern.iter().zip(self.values) {
            y[i] -= v * x[j];
            y[i + n] -= v * x[j + n];
        }
    }
    fn sparse_values(&self, w: &mut [f64]) -> bool {
        let (n, m) = (self.n, self.values.len());
        let (a, b) = (self.sigma.re, self.sigma.im);
        for (k, v) in self.values.iter().enumerate() {
            w[k] = -v;
            w[k + m] = -v;
        }
        for i in 0..n {
            let d = self.d(i);
            w[2 * m + i] = a * d;
            w[2 * m + n + i] = a * d;
            w[2 * m + 2 * n + i] = -b * d;
            w[2 * m + 3 * n + i] = b * d;
        }
        true
    }
}

/// The operator argument of a direct solve, which uses its factorization
/// and ignores the operator.
struct Factored;

impl LinearOperator for Factored {
    fn dim(&self) -> usize {
        0
    }
    fn apply(&self, _x: &[f64], _y: &mut [f64]) {}
}

impl Newton {
    /// Factor σD − J for a complex σ, J the last linearization
    /// ([`linearize`](Self::linearize)) and D from `g` (the identity for
    /// first-order systems). Dense stores factor it as a complex matrix,
    /// sparse ones as its real 2n×2n form; the first call allocates the
    /// solver. Errors: [`OdeError::Unsupported`] for matrix-free CG or
    /// before any linearization, [`OdeError::Linear`] for a singular
    /// matrix.
    pub fn factor_shifted<G: StageFunction + ?Sized>(
        &mut self,
        g: &G,
        sigma: Complex64,
        t: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        self.sigma_factored = None;
        let n = self.n;
        let mass = g.mass();
        let unsupported = |reason: &str| OdeError::Unsupported {
            method: "newton(complex shift)".into(),
            reason: reason.into(),
        };
        match &self.store {
            Store::Dense(j) => {
                if !matches!(self.shift, Some(ShiftSolver::Dense(_))) {
                    self.shift = Some(ShiftSolver::Dense(ComplexDenseLu::new(n)));
                }
                let Some(ShiftSolver::Dense(lu)) = &mut self.shift else {
                    unreachable!("set above")
                };
                lu.factor_shifted(sigma, mass, j)
                    .map_err(|e| OdeError::linear(t, e))?;
            }
            Store::Sparse {
                pattern, values, ..
            } => {
                if !matches!(self.shift, Some(ShiftSolver::Sparse { .. })) {
                    let lu = SparseLu::new(2 * n, &real_form_pattern(n, pattern))
                        .map_err(|e| OdeError::linear(t, e))?;
                    self.shift = Some(ShiftSolver::Sparse {
                        lu,
                        rhs: vec![0.0; 2 * n],
                    });
                }
                let Some(ShiftSolver::Sparse { lu, .. }) = &mut self.shift else {
                    unreachable!("set above")
                };
                let op = RealForm {
                    n,
                    pattern,
                    values,
                    mass,
                    sigma,
                };
                lu.factor(&op).map_err(|e| OdeError::linear(t, e))?;
            }
            Store::MatrixFree => {
                return Err(unsupported(
                    "a complex-shifted system is not SPD: use dense or sparse LU",
                ));
            }
            Store::Pending => return Err(unsupported("no Jacobian has been evaluated yet")),
        }
        stats.factorizations += 1;
        self.sigma_factored = Some(sigma);
        Ok(())
    }

    /// `true` if σD − J is factored for exactly this σ and the current J.
    pub fn is_shift_factored_for(&self, sigma: Complex64) -> bool {
        self.sigma_factored == Some(sigma)
    }

    /// Overwrite (`re` + i `im`) with (σD − J)⁻¹(`re` + i `im`), σ as last
    /// passed to [`factor_shifted`](Self::factor_shifted).
    pub fn solve_shifted(
        &mut self,
        re: &mut [f64],
        im: &mut [f64],
        t: f64,
        stats: &mut StepStats,
    ) -> Result<(), OdeError> {
        let n = self.n;
        let not_factored = || {
            OdeError::linear(
                t,
                crate::LinearError::Singular {
                    pivot: 0,
                    magnitude: 0.0,
                },
            )
        };
        if self.sigma_factored.is_none() {
            return Err(not_factored());
        }
        match &mut self.shift {
            Some(ShiftSolver::Dense(lu)) => {
                lu.solve_split(re, im).map_err(|e| OdeError::linear(t, e))?
            }
            Some(ShiftSolver::Sparse { lu, rhs }) => {
                crate::error::check_dim("re", n, re.len())?;
                crate::error::check_dim("im", n, im.len())?;
                rhs[..n].copy_from_slice(re);
                rhs[n..].copy_from_slice(im);
                lu.solve_in_place(&Factored, rhs)
                    .map_err(|e| OdeError::linear(t, e))?;
                re.copy_from_slice(&rhs[..n]);
                im.copy_from_slice(&rhs[n..]);
            }
            None => return Err(not_factored()),
        }
        stats.linear_solves += 1;
        Ok(())
    }

    /// A family that iterated on the core's matrices itself (Radau IIA)
    /// reports the largest contraction rate its converged solve showed:
    /// above [`NewtonParams::refresh_rate`](super::NewtonParams::refresh_rate)
    /// the kept J is marked stale, the rule [`solve_stage`](Self::solve_stage)
    /// applies to its own solves.
    pub fn note_rate(&mut self, rate: f64) {
        if rate.is_nan() || rate > self.params.refresh_rate {
            self.jac_stale = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::OdeSystem;
    use crate::nonlinear::{LinearChoice, NewtonParams, OdeStage};

    /// y' = Ay with a fixed non-symmetric A and its sparsity pattern.
    struct Lin;
    const A: [[f64; 3]; 3] = [[-2.0, 1.0, 0.0], [0.5, -3.0, 2.0], [0.0, 1.0, -1.0]];
    impl OdeSystem for Lin {
        fn dim(&self) -> usize {
            3
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            for (i, di) in d.iter_mut().enumerate() {
                *di = (0..3).map(|j| A[i][j] * y[j]).sum();
            }
        }
        fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
            let mut p = Vec::new();
            for (i, row) in A.iter().enumerate() {
                for (j, v) in row.iter().enumerate() {
                    if *v != 0.0 {
                        p.push((i, j));
                    }
                }
            }
            Some(p)
        }
    }

    #[test]
    fn dense_and_sparse_shifts_solve_the_same_system() {
        let sigma = Complex64::new(1.3, -0.8);
        let y = [1.0, 2.0, 3.0];
        let mut out = Vec::new();
        for linear in [LinearChoice::DenseLu, LinearChoice::SparseLu] {
            let p = NewtonParams {
                linear,
                ..NewtonParams::default()
            };
            let mut nw = Newton::new(3, p).unwrap();
            let mut st = StepStats::default();
            let g = OdeStage { sys: &Lin, t: 0.0 };
            nw.linearize(&g, &y, None, 0.0, &mut st).unwrap();
            nw.factor_shifted(&g, sigma, 0.0, &mut st).unwrap();
            assert!(nw.is_shift_factored_for(sigma));
            let (mut re, mut im) = ([1.0, 0.0, -1.0], [0.5, 0.5, 0.0]);
            nw.solve_shifted(&mut re, &mut im, 0.0, &mut st).unwrap();
            // Residual of (σI − A)x = b, A by finite differences (exact for
            // a linear f up to rounding).
            for i in 0..3 {
                let x: Vec<Complex64> = (0..3).map(|k| Complex64::new(re[k], im[k])).collect();
                let ax: Complex64 = (0..3).map(|k| x[k] * A[i][k]).sum();
                let b = [
                    Complex64::new(1.0, 0.5),
                    Complex64::new(0.0, 0.5),
                    Complex64::new(-1.0, 0.0),
                ];
                assert!(
                    (sigma * x[i] - ax - b[i]).norm() < 1e-7,
                    "{linear:?} row {i}"
                );
            }
            out.push((re, im));
            // A new J invalidates the shifted factorization.
            nw.linearize(&g, &y, None, 0.0, &mut st).unwrap();
            assert!(!nw.is_shift_factored_for(sigma));
        }
        for k in 0..3 {
            assert!((out[0].0[k] - out[1].0[k]).abs() < 1e-12);
            assert!((out[0].1[k] - out[1].1[k]).abs() < 1e-12);
        }
    }

    #[test]
    fn cg_store_refuses_a_complex_shift() {
        let p = NewtonParams {
            linear: LinearChoice::Cg(crate::linear::CgParams::default()),
            ..NewtonParams::default()
        };
        struct Scalar;
        impl OdeSystem for Scalar {
            fn dim(&self) -> usize {
                1
            }
            fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
                d[0] = -y[0];
            }
        }
        let mut nw = Newton::new(1, p).unwrap();
        let mut st = StepStats::default();
        let g = OdeStage {
            sys: &Scalar,
            t: 0.0,
        };
        nw.linearize(&g, &[1.0], None, 0.0, &mut st).unwrap();
        assert!(matches!(
            nw.factor_shifted(&g, Complex64::new(1.0, 1.0), 0.0, &mut st),
            Err(OdeError::Unsupported { .. })
        ));
    }
}
