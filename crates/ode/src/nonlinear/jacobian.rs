//! Finite-difference Jacobians for systems without an analytic one
//! (lecture slide "Backward Euler": Newton needs ∂f/∂y to "linearize").
//!
//! Forward differences with scaled increments: column j of J is
//! (f(t, y + δⱼeⱼ) − f(t, y))/δⱼ with δⱼ = √ε·max(|yⱼ|, 1), ε the machine
//! epsilon. The truncation error is O(δⱼ|∂²f|), the rounding error
//! O(ε|f|/δⱼ); scaling δ with |yⱼ| balances both at ≈ √ε relative for
//! components of any magnitude. (δ is rounded to a representable increment
//! by recomputing it as (yⱼ + δⱼ) − yⱼ.)
//!
//! Central differences (f(y + δⱼeⱼ) − f(y − δⱼeⱼ))/(2δⱼ) with
//! δⱼ = ε^{1/3}·max(|yⱼ|, 1) cost 2n evaluations and have error
//! O(δ²|∂³f|) + O(ε|f|/δ) ≈ ε^{2/3}: exact up to rounding for quadratic f
//! (chemical kinetics such as Robertson's), where a forward difference
//! returns δ·∂²f/2 even for an entry that is exactly zero.

use crate::OdeSystem;

/// Relative increment for nonlinear f: √ε balances truncation and rounding.
pub(crate) const NONLINEAR_STEP: f64 = 1.490_116_119_384_765_6e-8;
/// Relative increment for linear f: a difference quotient of a linear map
/// has no truncation error, so a unit-scale increment leaves only the
/// O(ε|f|/δ) rounding error, ≈ ε instead of √ε.
pub(crate) const LINEAR_STEP: f64 = 1.0;

/// Relative increment of central differences: ε^{1/3}.
pub(crate) const CENTRAL_STEP: f64 = 6.055_454_452_393_343e-6;

/// How a finite-difference Jacobian is formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FdScheme {
    /// Forward differences, n extra rhs evaluations, error ≈ √ε (default).
    #[default]
    Forward,
    /// Central differences, 2n rhs evaluations, error ≈ ε^{2/3}.
    Central,
}

/// Dense central-difference Jacobian, column-major; `y_work`, `f_plus`,
/// `f_minus` are scratch of length n. Costs 2n rhs evaluations.
///
/// ```
/// use ode::{OdeSystem, nonlinear::fd_jacobian_central};
/// /// y' = 3·10⁷ y² (a stiff quadratic rate): central differences are exact.
/// struct Rate;
/// impl OdeSystem for Rate {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = 3e7 * y[0] * y[0]; }
/// }
/// let (mut j, mut w, mut fp, mut fm) = ([0.0], [0.0], [0.0], [0.0]);
/// fd_jacobian_central(&Rate, 0.0, &[0.0], &mut j, &mut w, &mut fp, &mut fm);
/// assert_eq!(j[0], 0.0); // a forward difference would give 3e7·√ε ≈ 0.45
/// ```
pub fn fd_jacobian_central<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    y: &[f64],
    jac: &mut [f64],
    y_work: &mut [f64],
    f_plus: &mut [f64],
    f_minus: &mut [f64],
) {
    let n = y.len();
    y_work.copy_from_slice(y);
    for j in 0..n {
        let d = CENTRAL_STEP * y[j].abs().max(1.0);
        let (up, down) = (y[j] + d, y[j] - d);
        y_work[j] = up;
        sys.rhs(t, y_work, f_plus);
        y_work[j] = down;
        sys.rhs(t, y_work, f_minus);
        y_work[j] = y[j];
        let width = up - down;
        let col = &mut jac[j * n..(j + 1) * n];
        for ((c, fp), fm) in col.iter_mut().zip(f_plus.iter()).zip(f_minus.iter()) {
            *c = (fp - fm) / width;
        }
    }
}

/// The increment δⱼ = rel·max(|yⱼ|, 1), rounded to what y + δ can represent.
fn increment(yj: f64, rel: f64) -> f64 {
    let d = rel * yj.abs().max(1.0);
    // The increment actually applied, so the quotient divides by it exactly.
    (yj + d) - yj
}

/// Dense forward-difference Jacobian, column-major `jac[i + j n] ≈ ∂fᵢ/∂yⱼ`.
///
/// `f0` must hold f(t, y); `y_work` and `f_work` are scratch of length n.
/// Costs n right-hand-side evaluations; allocation free.
///
/// ```
/// use ode::{OdeSystem, nonlinear::fd_jacobian};
/// struct Sq;
/// impl OdeSystem for Sq {
///     fn dim(&self) -> usize { 2 }
///     fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) { d[0] = y[0] * y[1]; d[1] = y[0] * y[0]; }
/// }
/// let y = [2.0, 3.0];
/// let mut f0 = [0.0; 2];
/// Sq.rhs(0.0, &y, &mut f0);
/// let (mut jac, mut yw, mut fw) = ([0.0; 4], [0.0; 2], [0.0; 2]);
/// fd_jacobian(&Sq, 0.0, &y, &f0, &mut jac, &mut yw, &mut fw);
/// let exact = [3.0, 4.0, 2.0, 0.0]; // [[y1, y0], [2y0, 0]] column-major
/// for (a, e) in jac.iter().zip(exact) { assert!((a - e).abs() < 1e-6 * (1.0 + e.abs())); }
/// ```
pub fn fd_jacobian<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    y: &[f64],
    f0: &[f64],
    jac: &mut [f64],
    y_work: &mut [f64],
    f_work: &mut [f64],
) {
    fd_jacobian_rel(sys, t, y, f0, jac, y_work, f_work, NONLINEAR_STEP);
}

/// [`fd_jacobian`] with a chosen relative increment.
#[allow(clippy::too_many_arguments)]
pub(crate) fn fd_jacobian_rel<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    y: &[f64],
    f0: &[f64],
    jac: &mut [f64],
    y_work: &mut [f64],
    f_work: &mut [f64],
    rel: f64,
) {
    let n = y.len();
    y_work.copy_from_slice(y);
    for j in 0..n {
        let d = increment(y[j], rel);
        y_work[j] = y[j] + d;
        sys.rhs(t, y_work, f_work);
        y_work[j] = y[j];
        let col = &mut jac[j * n..(j + 1) * n];
        for ((c, fp), f) in col.iter_mut().zip(f_work.iter()).zip(f0) {
            *c = (fp - f) / d;
        }
    }
}

/// Greedy column colouring of a sparsity pattern: columns with the same
/// colour share no row, so one difference quotient perturbs all of them at
/// once (Curtis–Powell–Reid). Returns (colour of each column, number of colours).
pub(crate) fn color_columns(n: usize, pattern: &[(usize, usize)]) -> (Vec<usize>, usize) {
    let mut rows_of: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut cols_of: Vec<Vec<usize>> = vec![Vec::new(); n];
    for &(i, j) in pattern {
        rows_of[j].push(i);
        cols_of[i].push(j);
    }
    let mut color = vec![usize::MAX; n];
    let mut used = vec![usize::MAX; n + 1];
    let mut ncolors = 0;
    for j in 0..n {
        for &i in &rows_of[j] {
            for &k in &cols_of[i] {
                if color[k] != usize::MAX {
                    used[color[k]] = j;
                }
            }
        }
        let c = (0..).find(|&c| used[c] != j).expect("a free colour exists");
        color[j] = c;
        ncolors = ncolors.max(c + 1);
    }
    (color, ncolors)
}

/// Sparse forward-difference Jacobian on a coloured pattern: one rhs
/// evaluation per colour. `values[k]` ≈ ∂f_{iₖ}/∂y_{jₖ} for pattern entry k.
#[allow(clippy::too_many_arguments)]
pub(crate) fn fd_jacobian_sparse<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    y: &[f64],
    f0: &[f64],
    pattern: &[(usize, usize)],
    coloring: (&[usize], usize),
    values: &mut [f64],
    y_work: &mut [f64],
    f_work: &mut [f64],
    incr: &mut [f64],
    rel: f64,
) {
    let (color, ncolors) = coloring;
    for c in 0..ncolors {
        y_work.copy_from_slice(y);
        for j in 0..y.len() {
            if color[j] == c {
                incr[j] = increment(y[j], rel);
                y_work[j] = y[j] + incr[j];
            }
        }
        sys.rhs(t, y_work, f_work);
        for (k, &(i, j)) in pattern.iter().enumerate() {
            if color[j] == c {
                values[k] = (f_work[i] - f0[i]) / incr[j];
            }
        }
    }
}

/// Forward-difference Jacobian-vector product J·v ≈ (f(t, y + εv) − f(t, y))/ε
/// with ε = √ε_mach·(1 + ‖y‖∞)/‖v‖∞; one rhs evaluation.
pub(crate) fn fd_jvp<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    y: &[f64],
    f0: &[f64],
    v: &[f64],
    out: &mut [f64],
    y_work: &mut [f64],
) {
    let vn = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if vn == 0.0 {
        out.fill(0.0);
        return;
    }
    let yn = y.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let eps = f64::EPSILON.sqrt() * (1.0 + yn) / vn;
    for ((w, yi), vi) in y_work.iter_mut().zip(y).zip(v) {
        *w = yi + eps * vi;
    }
    sys.rhs(t, y_work, out);
    for (o, f) in out.iter_mut().zip(f0) {
        *o = (*o - f) / eps;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coloring_separates_columns_sharing_a_row() {
        // Tridiagonal 5×5 needs exactly 3 colours.
        let mut p = Vec::new();
        for i in 0..5usize {
            for j in i.saturating_sub(1)..(i + 2).min(5) {
                p.push((i, j));
            }
        }
        let (c, nc) = color_columns(5, &p);
        assert_eq!(nc, 3);
        for &(i, j) in &p {
            for &(i2, j2) in &p {
                if i == i2 && j != j2 {
                    assert_ne!(c[j], c[j2]);
                }
            }
        }
    }
}
