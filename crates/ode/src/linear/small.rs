//! LU with partial pivoting for small dense matrices, real
//! ([`super::DenseLu`]) or complex ([`super::ComplexDenseLu`]), in plain
//! loops. faer's blocked LU dispatches through generic recursion, SIMD
//! contexts and a checked permutation on every call: for the 2×2 to 8×8
//! Newton matrices of the stiff test set a 2×2 solve cost about 800
//! instructions there against about 20 here (callgrind, Van der Pol
//! μ = 1000 with `radau5`: faer's solve and factorization were half of the
//! whole run; Robertson with `bdf`: 60 % of a step). Above [`SMALL`] the
//! dense solvers hand over to faer, whose blocking pays from there on.

use num_complex::Complex64;

/// Largest n factored by these loops (faer above).
pub(crate) const SMALL: usize = 12;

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
    /// Exactly zero (a column or entry elimination can skip).
    fn is_zero(self) -> bool;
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
    #[inline(always)]
    fn is_zero(self) -> bool {
        self == 0.0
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
    #[inline(always)]
    fn is_zero(self) -> bool {
        self.re == 0.0 && self.im == 0.0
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
            if ukj.is_zero() {
                continue;
            }
            for (x, l) in col[k + 1..].iter_mut().zip(lcol) {
                *x -= *l * ukj;
            }
        }
    }
    Ok(())
}

/// b ← A⁻¹b with the factors of [`factor`]. Sizes up to 8 get loops the
/// compiler unrolls completely (a 3×3 solve in run-time-size loops spent
/// about 300 instructions in loop set-up).
#[inline]
pub(crate) fn solve<T: Scalar>(lu: &[T], n: usize, piv: &[usize], b: &mut [T]) {
    match n {
        1 => solve_fixed::<T, 1>(lu, piv, b),
        2 => solve_fixed::<T, 2>(lu, piv, b),
        3 => solve_fixed::<T, 3>(lu, piv, b),
        4 => solve_fixed::<T, 4>(lu, piv, b),
        5 => solve_fixed::<T, 5>(lu, piv, b),
        6 => solve_fixed::<T, 6>(lu, piv, b),
        7 => solve_fixed::<T, 7>(lu, piv, b),
        8 => solve_fixed::<T, 8>(lu, piv, b),
        n => solve_general(lu, n, piv, b),
    }
}

/// Pb, then L y = Pb (unit lower) and U x = y, by columns of the
/// column-major factors, for a compile-time size.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // row swaps in pivot order
fn solve_fixed<T: Scalar, const N: usize>(lu: &[T], piv: &[usize], b: &mut [T]) {
    let lu = &lu[..N * N];
    let b: &mut [T; N] = (&mut b[..N]).try_into().expect("n values");
    for k in 0..N {
        b.swap(k, piv[k].min(N - 1));
    }
    for j in 0..N {
        let bj = b[j];
        for i in j + 1..N {
            b[i] -= lu[i + j * N] * bj;
        }
    }
    for j in (0..N).rev() {
        b[j] = b[j] / lu[j + j * N];
        let bj = b[j];
        for i in 0..j {
            b[i] -= lu[i + j * N] * bj;
        }
    }
}

/// [`solve_fixed`] for a run-time size; slices instead of indices so the
/// inner loops carry no bounds checks.
fn solve_general<T: Scalar>(lu: &[T], n: usize, piv: &[usize], b: &mut [T]) {
    for (k, &p) in piv[..n].iter().enumerate() {
        b.swap(k, p);
    }
    for j in 0..n {
        let bj = b[j];
        if bj.is_zero() {
            continue;
        }
        let col = &lu[j * n + j + 1..(j + 1) * n];
        for (bi, l) in b[j + 1..n].iter_mut().zip(col) {
            *bi -= *l * bj;
        }
    }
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

    /// Every size of the fixed and run-time kernels, real and complex:
    /// b = A x built by a matrix product, solved back to x.
    #[test]
    fn every_size_real_and_complex() {
        for n in 1..=SMALL + 2 {
            // Non-symmetric, pivoting needed (small diagonal).
            let entry = |i: usize, j: usize| {
                if i == j {
                    0.1
                } else {
                    (((i * 7 + j * 3) % 11) as f64 - 5.0) / 3.0
                }
            };
            let x: Vec<f64> = (0..n).map(|i| 1.0 + i as f64 * 0.5).collect();
            let mut a: Vec<f64> = (0..n * n).map(|k| entry(k % n, k / n)).collect();
            let mut b: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| entry(i, j) * x[j]).sum())
                .collect();
            let mut piv = vec![0; n];
            factor(&mut a, n, &mut piv).unwrap();
            solve(&a, n, &piv, &mut b);
            for (u, v) in b.iter().zip(&x) {
                assert!((u - v).abs() < 1e-10 * v.abs(), "n = {n}: {u} vs {v}");
            }
            let ce = |i, j| Complex64::new(entry(i, j), 0.3 * entry(j, i));
            let mut a: Vec<Complex64> = (0..n * n).map(|k| ce(k % n, k / n)).collect();
            let xc: Vec<Complex64> = x.iter().map(|&v| Complex64::new(v, -v)).collect();
            let mut b: Vec<Complex64> = (0..n)
                .map(|i| (0..n).map(|j| ce(i, j) * xc[j]).sum())
                .collect();
            factor(&mut a, n, &mut piv).unwrap();
            solve(&a, n, &piv, &mut b);
            for (u, v) in b.iter().zip(&xc) {
                assert!((u - v).norm() < 1e-10 * v.norm(), "complex n = {n}");
            }
        }
    }
}
