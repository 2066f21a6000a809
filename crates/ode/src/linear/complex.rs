//! Dense LU of a complex matrix through faer, for the complex-shifted
//! systems (σD − J)x = b of Radau IIA's transformed Newton iteration
//! (Hairer & Wanner, *Solving ODEs II*, §IV.8): one complex n×n
//! factorization costs about 4·n³/3 real flops, half of the equivalent real
//! 2n×2n one.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::lu::partial_pivoting::{factor, solve};
use faer::perm::PermRef;
use faer::{MatMut, MatRef, Par};
use num_complex::Complex64;

use super::small::{self, SMALL};
use super::{Scratch, check_len};
use crate::LinearError;

/// Dense complex LU, PA = LU with partial pivoting (plain loops up to
/// n = 12, faer above), storage
/// allocated in [`new`](Self::new); factor and solve do not allocate. A
/// zero or non-finite pivot is [`LinearError::Singular`].
///
/// ```
/// use ode::Complex64;
/// use ode::linear::ComplexDenseLu;
/// // (σI − J) with J = [[0, 1], [−1, 0]] (eigenvalues ±i) and σ = 1 + i.
/// let j = [0.0, -1.0, 1.0, 0.0]; // column-major
/// let mut lu = ComplexDenseLu::new(2);
/// lu.factor_shifted(Complex64::new(1.0, 1.0), None, &j).unwrap();
/// let (mut re, mut im) = ([1.0, 0.0], [0.0, 0.0]);
/// lu.solve_split(&mut re, &mut im).unwrap();
/// // Check (σI − J)x = (1, 0).
/// let x = [Complex64::new(re[0], im[0]), Complex64::new(re[1], im[1])];
/// let s = Complex64::new(1.0, 1.0);
/// let r0 = s * x[0] - x[1];
/// let r1 = x[0] + s * x[1];
/// assert!((r0 - 1.0).norm() < 1e-15 && r1.norm() < 1e-15);
/// ```
#[derive(Debug)]
pub struct ComplexDenseLu {
    n: usize,
    lu: Vec<Complex64>,
    perm: Vec<usize>,
    perm_inv: Vec<usize>,
    work: Vec<Complex64>,
    scratch: Scratch,
    factored: bool,
}

impl ComplexDenseLu {
    /// Storage for n×n complex factorizations.
    pub fn new(n: usize) -> Self {
        let req =
            factor::lu_in_place_scratch::<usize, Complex64>(n, n, Par::Seq, Default::default()).or(
                solve::solve_in_place_scratch::<usize, Complex64>(n, 1, Par::Seq),
            );
        let zero = Complex64::new(0.0, 0.0);
        ComplexDenseLu {
            n,
            lu: vec![zero; n * n],
            perm: vec![0; n],
            perm_inv: vec![0; n],
            work: vec![zero; n],
            scratch: Scratch(MemBuffer::new(req)),
            factored: false,
        }
    }

    /// Size n.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// Factor σD − J for a real column-major n×n `j` and a diagonal D
    /// (`None` for the identity).
    pub fn factor_shifted(
        &mut self,
        sigma: Complex64,
        mass: Option<&[f64]>,
        j: &[f64],
    ) -> Result<(), LinearError> {
        let n = self.n;
        check_len(n * n, j.len())?;
        if let Some(m) = mass {
            check_len(n, m.len())?;
        }
        for (a, &v) in self.lu.iter_mut().zip(j) {
            *a = Complex64::new(-v, 0.0);
        }
        for i in 0..n {
            let d = mass.map_or(1.0, |m| m[i]);
            self.lu[i + i * n] += sigma * d;
        }
        self.factor_stored()
    }

    /// Factor the column-major complex n×n matrix `a`.
    pub fn factor_col_major(&mut self, a: &[Complex64]) -> Result<(), LinearError> {
        check_len(self.n * self.n, a.len())?;
        self.lu.copy_from_slice(a);
        self.factor_stored()
    }

    fn factor_stored(&mut self) -> Result<(), LinearError> {
        self.factored = false;
        let n = self.n;
        if n <= SMALL {
            return match small::factor(&mut self.lu, n, &mut self.perm) {
                Ok(()) => {
                    self.factored = true;
                    Ok(())
                }
                Err(k) => Err(LinearError::Singular {
                    pivot: k,
                    magnitude: self.lu[k + k * n].norm(),
                }),
            };
        }
        factor::lu_in_place(
            MatMut::from_column_major_slice_mut(&mut self.lu, n, n),
            &mut self.perm,
            &mut self.perm_inv,
            Par::Seq,
            MemStack::new(&mut self.scratch.0),
            Default::default(),
        );
        for k in 0..n {
            let u = self.lu[k + k * n];
            // As for the real LU: faer does not stop at a zero pivot.
            if u.norm() == 0.0 || !u.is_finite() {
                return Err(LinearError::Singular {
                    pivot: k,
                    magnitude: u.norm(),
                });
            }
        }
        self.factored = true;
        Ok(())
    }

    /// Overwrite (`re` + i `im`) with A⁻¹(`re` + i `im`), A as last factored.
    pub fn solve_split(&mut self, re: &mut [f64], im: &mut [f64]) -> Result<(), LinearError> {
        let n = self.n;
        check_len(n, re.len())?;
        check_len(n, im.len())?;
        if !self.factored {
            return Err(LinearError::Singular {
                pivot: 0,
                magnitude: 0.0,
            });
        }
        for ((w, r), i) in self.work.iter_mut().zip(re.iter()).zip(im.iter()) {
            *w = Complex64::new(*r, *i);
        }
        if n <= SMALL {
            small::solve(&self.lu, n, &self.perm, &mut self.work);
            for ((w, r), i) in self.work.iter().zip(re.iter_mut()).zip(im.iter_mut()) {
                *r = w.re;
                *i = w.im;
            }
            return Ok(());
        }
        let perm = PermRef::new_checked(&self.perm, &self.perm_inv, n);
        let lu = MatRef::from_column_major_slice(&self.lu, n, n);
        solve::solve_in_place(
            lu,
            lu,
            perm,
            MatMut::from_column_major_slice_mut(&mut self.work, n, 1),
            Par::Seq,
            MemStack::new(&mut self.scratch.0),
        );
        for ((w, r), i) in self.work.iter().zip(re.iter_mut()).zip(im.iter_mut()) {
            *r = w.re;
            *i = w.im;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_real_2n_form() {
        // (σI − J)x = b with σ = a + ib is [[aI − J, −bI], [bI, aI − J]]
        // [Re x; Im x] = [Re b; Im b]: solve the real form by the real LU
        // and compare.
        let n = 3;
        let j = [
            -2.0, 1.0, 0.5, //
            0.3, -4.0, 1.0, //
            0.0, 2.0, -1.0,
        ];
        let (a, b) = (0.7, 1.9);
        let mut lu = ComplexDenseLu::new(n);
        lu.factor_shifted(Complex64::new(a, b), None, &j).unwrap();
        let (mut re, mut im) = ([1.0, -2.0, 0.5], [0.25, 0.0, -1.0]);
        let rhs: Vec<f64> = re.iter().chain(im.iter()).copied().collect();
        lu.solve_split(&mut re, &mut im).unwrap();
        let m = 2 * n;
        let mut big = vec![0.0; m * m];
        for c in 0..n {
            for r in 0..n {
                let v = -j[r + c * n] + if r == c { a } else { 0.0 };
                big[r + c * m] = v;
                big[(r + n) + (c + n) * m] = v;
            }
            big[c + (c + n) * m] = -b;
            big[(c + n) + c * m] = b;
        }
        let mut real = crate::linear::DenseLu::new(m);
        real.factor_col_major(&big).unwrap();
        let mut x = rhs.clone();
        real.solve_vec(&mut x).unwrap();
        for i in 0..n {
            assert!((x[i] - re[i]).abs() < 1e-14, "{x:?} {re:?}");
            assert!((x[i + n] - im[i]).abs() < 1e-14, "{x:?} {im:?}");
        }
    }

    #[test]
    fn singular_shift_is_an_error() {
        // σ = 2 is an eigenvalue of J = diag(2, 3).
        let j = [2.0, 0.0, 0.0, 3.0];
        let mut lu = ComplexDenseLu::new(2);
        assert!(matches!(
            lu.factor_shifted(Complex64::new(2.0, 0.0), None, &j),
            Err(LinearError::Singular { .. })
        ));
        let (mut re, mut im) = ([1.0, 1.0], [0.0, 0.0]);
        assert!(lu.solve_split(&mut re, &mut im).is_err());
    }
}
