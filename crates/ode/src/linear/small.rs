//! LU with partial pivoting for small dense matrices, real or complex, in
//! plain loops. faer's blocked LU dispatches through generic recursion,
//! SIMD contexts and a checked permutation on every call: for the 2×2 to
//! 8×8 Newton matrices of the stiff test set a 2×2 solve cost about 800
//! instructions there against about 20 here (callgrind, Van der Pol
//! μ = 1000 with `radau5`: faer's solve and factorization were half of
//! the whole run). Above [`SMALL`] the dense solvers hand over to faer,
//! whose blocking pays from there on.

use num_complex::Complex64;

/// Largest n factored by these loops (faer above).
pub(crate) const SMALL: usize = 16;

/// What the small kernels need of a scalar.
pub(crate) trait Scalar:
    Copy
    + std::ops::Sub<Output = Self>
    + std::ops::Mul<Output = Self>
    + std::ops::Div<Output = Self>
    + std::ops::SubAssign
{
    /// The pivot magnitude (|re| + |im| for complex numbers, as faer).
    fn magnitude(self) -> f64;
    /// Finite and non-zero: usable as a pivot.
    fn usable(self) -> bool;
}

impl Scalar for f64 {
    #[inline(always)]
    fn magnitude(self) -> f64 {
        self.abs()
    }
    #[inline(always)]
    fn usable(self) -> bool {
        self != 0.0 && self.is_finite()
    }
}

impl Scalar for Complex64 {
    #[inline(always)]
    fn magnitude(self) -> f64 {
        self.re.abs() + self.im.abs()
    }
    #[inline(always)]
    fn usable(self) -> bool {
        (self.re != 0.0 || self.im != 0.0) && self.is_finite()
    }
}

/// Factor the column-major n×n `a` in place as PA = LU (unit L below the
/// diagonal, U on and above), row swaps in `piv` (row k was swapped with
/// row piv[k] at step k). `Err(k)` at the first pivot that is zero or not
/// finite.
pub(crate) fn factor<T: Scalar>(a: &mut [T], n: usize, piv: &mut [usize]) -> Result<(), usize> {
    for k in 0..n {
        let mut p = k;
        let mut best = a[k + k * n].magnitude();
        for i in k + 1..n {
            let m = a[i + k * n].magnitude();
            if m > best {
                best = m;
                p = i;
            }
        }
        piv[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k + j * n, p + j * n);
            }
        }
        let d = a[k + k * n];
        if !d.usable() {
            return Err(k);
        }
        for v in &mut a[k * n + k + 1..(k + 1) * n] {
            *v = *v / d;
        }
        let (left, right) = a.split_at_mut((k + 1) * n);
        let lcol = &left[k * n + k + 1..];
        for j in k + 1..n {
            let col = &mut right[(j - k - 1) * n..(j - k) * n];
            let ukj = col[k];
            for (x, l) in col[k + 1..].iter_mut().zip(lcol) {
                *x -= *l * ukj;
            }
        }
    }
    Ok(())
}

/// b ← A⁻¹b with the factors of [`factor`].
pub(crate) fn solve<T: Scalar>(lu: &[T], n: usize, piv: &[usize], b: &mut [T]) {
    for k in 0..n {
        let p = piv[k];
        if p != k {
            b.swap(k, p);
        }
    }
    // Forward: unit lower triangle, column-oriented; slices instead of
    // indices so the inner loops carry no bounds checks.
    for j in 0..n {
        let bj = b[j];
        let col = &lu[j * n + j + 1..(j + 1) * n];
        for (bi, l) in b[j + 1..].iter_mut().zip(col) {
            *bi -= *l * bj;
        }
    }
    // Backward: upper triangle.
    for j in (0..n).rev() {
        let bj = b[j] / lu[j + j * n];
        b[j] = bj;
        let col = &lu[j * n..j * n + j];
        for (bi, u) in b[..j].iter_mut().zip(col) {
            *bi -= *u * bj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_with_pivoting() {
        // [[0, 2, 1], [1, 1, 0], [4, 0, 3]] x = b needs row swaps.
        let a0 = [0.0, 1.0, 4.0, 2.0, 1.0, 0.0, 1.0, 0.0, 3.0];
        let x = [1.0, -2.0, 0.5];
        let mut b = [0.0; 3];
        for i in 0..3 {
            b[i] = (0..3).map(|j| a0[i + 3 * j] * x[j]).sum();
        }
        let mut a = a0;
        let mut piv = [0; 3];
        factor(&mut a, 3, &mut piv).unwrap();
        solve(&a, 3, &piv, &mut b);
        for (u, v) in b.iter().zip(x) {
            assert!((u - v).abs() < 1e-15);
        }
        let mut s = [1.0, 2.0, 2.0, 4.0];
        assert_eq!(factor(&mut s, 2, &mut piv[..2]), Err(1));
    }
}
