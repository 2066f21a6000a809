//! The one finite-difference Jacobian (lecture slide "Backward Euler":
//! Newton needs ∂f/∂y to "linearize"), dense, coloured sparse and as
//! products J·v, for any [`StageFunction`].
//!
//! Forward differences: column j of J is (g(z + δⱼeⱼ) − g(z))/δⱼ with
//!
//! δⱼ = √ε · max(|zⱼ|, sⱼ),
//!
//! sⱼ a typical magnitude of component j. The truncation error is
//! O(δⱼ|∂²g|), the rounding error O(ε|g|/δⱼ); scaling δ with the component's
//! own size balances both at ≈ √ε relative. The floor sⱼ matters for
//! components that pass through or sit near zero: with sⱼ = 1, Robertson's
//! y₂ ≈ 10⁻¹³ would be perturbed by 1.5·10⁻⁸, 10⁵ times its size, and
//! ∂f₃/∂y₂ = 6·10⁷y₂ ≈ 6·10⁻⁶ would come out as 3·10⁷δ ≈ 0.45. The adaptive
//! solvers take sⱼ = atolⱼ/rtolⱼ, the size below which the error control
//! stops caring about relative accuracy (as RADAU5 and CVODE scale their
//! increments by the error weights). δ is rounded to a representable
//! increment by recomputing it as (zⱼ + δⱼ) − zⱼ.
//!
//! The base value g(z) must be g evaluated at z itself: a stored stage
//! derivative such as (z − ψ)/c differs from it by the Newton error times
//! 1/c, which a difference quotient divides by δ again (issue 11: this sent
//! Robertson's mass to −7000). The stage solver always evaluates it fresh.
//!
//! Central differences (g(z + δⱼeⱼ) − g(z − δⱼeⱼ))/(2δⱼ) with
//! δⱼ = ε^{1/3}·max(|zⱼ|, sⱼ) cost 2n evaluations and have error
//! O(δ²|∂³g|) + O(ε|g|/δ) ≈ ε^{2/3}: exact up to rounding for quadratic g
//! (chemical kinetics such as Robertson's).
//!
//! A non-finite entry (g returned NaN or ∞ at a perturbed point) is an
//! error naming the entry, never a silent NaN in the iteration matrix.

use super::stage::{OdeStage, StageFunction};
use crate::{OdeError, OdeSystem};

/// Relative increment for nonlinear g: √ε balances truncation and rounding.
pub(crate) const NONLINEAR_STEP: f64 = 1.490_116_119_384_765_6e-8;
/// Relative increment for linear g: a difference quotient of a linear map
/// has no truncation error, so a unit-scale increment leaves only the
/// O(ε|g|/δ) rounding error, ≈ ε instead of √ε.
pub(crate) const LINEAR_STEP: f64 = 1.0;
/// Relative increment of central differences: ε^{1/3}.
pub(crate) const CENTRAL_STEP: f64 = 6.055_454_452_393_343e-6;

/// How a finite-difference Jacobian is formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FdScheme {
    /// Forward differences, n extra evaluations, error ≈ √ε (default).
    #[default]
    Forward,
    /// Central differences, 2n evaluations, error ≈ ε^{2/3}.
    Central,
}

/// The increment δ = rel·max(|zⱼ|, sⱼ), rounded to what z + δ can represent.
#[inline]
pub(crate) fn increment(zj: f64, typical: f64, rel: f64) -> f64 {
    let d = rel * zj.abs().max(typical);
    let d = if d > 0.0 { d } else { rel };
    (zj + d) - zj
}

/// `Err` naming the first non-finite entry of a computed column.
fn check_column(t: f64, col: &[f64], column: usize) -> Result<(), OdeError> {
    if crate::explicit::kernels::all_finite(col) {
        return Ok(());
    }
    let row = col.iter().position(|v| !v.is_finite()).unwrap_or(0);
    Err(OdeError::NonFiniteJacobian {
        t,
        row,
        column,
        value: col[row],
    })
}

/// Dense forward differences of g at z into `jac` (column-major) with base
/// value `g0 = g(z)`; `z_work`, `g_work` are scratch. n evaluations of g.
#[allow(clippy::too_many_arguments)]
pub(crate) fn fd_dense<G: StageFunction + ?Sized>(
    g: &G,
    t: f64,
    z: &[f64],
    g0: &[f64],
    typical: &[f64],
    rel: f64,
    jac: &mut [f64],
    z_work: &mut [f64],
    g_work: &mut [f64],
) -> Result<(), OdeError> {
    let n = z.len();
    z_work.copy_from_slice(z);
    for j in 0..n {
        let d = increment(z[j], typical[j], rel);
        z_work[j] = z[j] + d;
        g.eval(z_work, g_work);
        z_work[j] = z[j];
        let col = &mut jac[j * n..(j + 1) * n];
        for ((c, gp), g) in col.iter_mut().zip(g_work.iter()).zip(g0) {
            *c = (gp - g) / d;
        }
        check_column(t, col, j)?;
    }
    Ok(())
}

/// Dense central differences of g at z; 2n evaluations.
#[allow(clippy::too_many_arguments)]
pub(crate) fn fd_dense_central<G: StageFunction + ?Sized>(
    g: &G,
    t: f64,
    z: &[f64],
    typical: &[f64],
    jac: &mut [f64],
    z_work: &mut [f64],
    g_plus: &mut [f64],
    g_minus: &mut [f64],
) -> Result<(), OdeError> {
    let n = z.len();
    z_work.copy_from_slice(z);
    for j in 0..n {
        let d = CENTRAL_STEP * z[j].abs().max(typical[j]);
        let d = if d > 0.0 { d } else { CENTRAL_STEP };
        let (up, down) = (z[j] + d, z[j] - d);
        z_work[j] = up;
        g.eval(z_work, g_plus);
        z_work[j] = down;
        g.eval(z_work, g_minus);
        z_work[j] = z[j];
        let width = up - down;
        let col = &mut jac[j * n..(j + 1) * n];
        for ((c, gp), gm) in col.iter_mut().zip(g_plus.iter()).zip(g_minus.iter()) {
            *c = (gp - gm) / width;
        }
        check_column(t, col, j)?;
    }
    Ok(())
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

/// Scratch and colouring of the sparse differences.
pub(crate) struct SparseFd<'a> {
    pub pattern: &'a [(usize, usize)],
    pub color: &'a [usize],
    pub ncolors: usize,
    pub incr: &'a mut [f64],
}

/// Sparse forward differences on a coloured pattern: one evaluation per
/// colour. `values[k]` ≈ ∂g_{iₖ}/∂z_{jₖ} for pattern entry k.
#[allow(clippy::too_many_arguments)]
pub(crate) fn fd_sparse<G: StageFunction + ?Sized>(
    g: &G,
    t: f64,
    z: &[f64],
    g0: &[f64],
    typical: &[f64],
    rel: f64,
    sp: SparseFd<'_>,
    values: &mut [f64],
    z_work: &mut [f64],
    g_work: &mut [f64],
) -> Result<(), OdeError> {
    for c in 0..sp.ncolors {
        z_work.copy_from_slice(z);
        for j in 0..z.len() {
            if sp.color[j] == c {
                sp.incr[j] = increment(z[j], typical[j], rel);
                z_work[j] = z[j] + sp.incr[j];
            }
        }
        g.eval(z_work, g_work);
        for (k, &(i, j)) in sp.pattern.iter().enumerate() {
            if sp.color[j] == c {
                let v = (g_work[i] - g0[i]) / sp.incr[j];
                if !v.is_finite() {
                    return Err(OdeError::NonFiniteJacobian {
                        t,
                        row: i,
                        column: j,
                        value: v,
                    });
                }
                values[k] = v;
            }
        }
    }
    Ok(())
}

/// Forward-difference product J·v ≈ (g(z + εv) − g(z))/ε with
/// ε = √ε_mach·(1 + ‖z‖∞)/‖v‖∞ and the fresh base value `g0 = g(z)`; one
/// evaluation. A non-finite result is left to the caller's residual check.
pub(crate) fn fd_jvp<G: StageFunction + ?Sized>(
    g: &G,
    z: &[f64],
    g0: &[f64],
    v: &[f64],
    out: &mut [f64],
    z_work: &mut [f64],
) {
    let vn = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if vn == 0.0 {
        out.fill(0.0);
        return;
    }
    let zn = z.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let eps = NONLINEAR_STEP * (1.0 + zn) / vn;
    for ((w, zi), vi) in z_work.iter_mut().zip(z).zip(v) {
        *w = zi + eps * vi;
    }
    g.eval(z_work, out);
    for (o, f) in out.iter_mut().zip(g0) {
        *o = (*o - f) / eps;
    }
}

/// ∂f/∂t at (t, y), the time column of the Jacobian of the autonomized
/// system (y, t)' = (f, 1), which Rosenbrock methods need for their order
/// on non-autonomous systems (Hairer & Wanner, *Solving ODEs II*, §IV.7,
/// the non-autonomous form). One evaluation f(t + δ, y) first: if it
/// equals `f0` bit for bit the system does not depend on t here and
/// f_t = 0 exactly (an autonomous system costs one evaluation); otherwise
/// a second one at t − δ gives the central difference
/// (f(t + δ) − f(t − δ))/(2δ), δ = ε^{1/3}·max(|t|, 1), error ≈ ε^{2/3}
/// (a forward difference's √ε left Rodas4 a floor at 3·10⁻¹² on the
/// manufactured Riccati problem, where its order-4 fit then read 3.7).
/// `f0` must be f(t, y) evaluated at exactly this point; `work` is
/// scratch. Returns the evaluations spent (1 or 2). An f that is not
/// finite at t ± δ (from the finite y) is [`OdeError::NonFinite`] naming
/// that time and component, as for any evaluation of f (no step from t can
/// get past it); a finite f whose difference is not finite is
/// [`OdeError::NonFiniteJacobian`] with `column` = n (the time column).
///
/// ```
/// use ode::{OdeSystem, nonlinear::fd_time_derivative};
/// struct Forced;
/// impl OdeSystem for Forced {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) { d[0] = -y[0] + t.sin(); }
/// }
/// let (t, y) = (0.3, [2.0]);
/// let mut f0 = [0.0];
/// Forced.rhs(t, &y, &mut f0);
/// let (mut ft, mut work) = ([0.0], [0.0]);
/// let evals = fd_time_derivative(&Forced, t, &y, &f0, &mut ft, &mut work).unwrap();
/// assert_eq!(evals, 2);
/// assert!((ft[0] - t.cos()).abs() < 1e-9);
/// ```
pub fn fd_time_derivative<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    y: &[f64],
    f0: &[f64],
    out: &mut [f64],
    work: &mut [f64],
) -> Result<u64, OdeError> {
    let d = CENTRAL_STEP * t.abs().max(1.0);
    let (up, down) = (t + d, t - d);
    let non_finite = |tt: f64, v: &[f64]| {
        let index = v.iter().position(|x| !x.is_finite()).unwrap_or(0);
        OdeError::NonFinite {
            t: tt,
            index,
            value: v[index],
        }
    };
    sys.rhs(up, y, out);
    if !crate::explicit::kernels::all_finite(out) {
        return Err(non_finite(up, out));
    }
    let same = out
        .iter()
        .zip(f0)
        .fold(0u64, |acc, (a, b)| acc | (a.to_bits() ^ b.to_bits()))
        == 0;
    let evals = if same {
        out.fill(0.0);
        1
    } else {
        sys.rhs(down, y, work);
        if !crate::explicit::kernels::all_finite(&work[..y.len()]) {
            return Err(non_finite(down, &work[..y.len()]));
        }
        let width = up - down;
        for (o, w) in out.iter_mut().zip(work.iter()) {
            *o = (*o - w) / width;
        }
        2
    };
    if crate::explicit::kernels::all_finite(out) {
        return Ok(evals);
    }
    let row = out.iter().position(|v| !v.is_finite()).unwrap_or(0);
    Err(OdeError::NonFiniteJacobian {
        t,
        row,
        column: y.len(),
        value: out[row],
    })
}

/// Dense forward-difference Jacobian of a system, column-major
/// `jac[i + j n] ≈ ∂fᵢ/∂yⱼ`, with increments √ε·max(|yⱼ|, sⱼ).
///
/// `f0` must be f(t, y) evaluated at exactly this (t, y) (not a value
/// recovered from a stage equation); `typical` gives sⱼ (pass
/// `atolⱼ/rtolⱼ` of the error control, or the components' typical sizes);
/// `y_work`, `f_work` are scratch. n evaluations, allocation free. Errors:
/// [`OdeError::NonFiniteJacobian`] naming the first entry that is not
/// finite.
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
/// fd_jacobian(&Sq, 0.0, &y, &f0, &[1.0, 1.0], &mut jac, &mut yw, &mut fw).unwrap();
/// let exact = [3.0, 4.0, 2.0, 0.0]; // [[y1, y0], [2y0, 0]] column-major
/// for (a, e) in jac.iter().zip(exact) { assert!((a - e).abs() < 1e-6 * (1.0 + e.abs())); }
/// ```
#[allow(clippy::too_many_arguments)]
pub fn fd_jacobian<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    y: &[f64],
    f0: &[f64],
    typical: &[f64],
    jac: &mut [f64],
    y_work: &mut [f64],
    f_work: &mut [f64],
) -> Result<(), OdeError> {
    let g = OdeStage { sys, t };
    fd_dense(&g, t, y, f0, typical, NONLINEAR_STEP, jac, y_work, f_work)
}

/// Dense central-difference Jacobian of a system, column-major, increments
/// ε^{1/3}·max(|yⱼ|, sⱼ); `y_work`, `f_plus`, `f_minus` are scratch. Costs
/// 2n evaluations; errors as [`fd_jacobian`].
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
/// fd_jacobian_central(&Rate, 0.0, &[0.0], &[1.0], &mut j, &mut w, &mut fp, &mut fm).unwrap();
/// assert_eq!(j[0], 0.0); // a forward difference would give 3e7·√ε ≈ 0.45
/// ```
#[allow(clippy::too_many_arguments)]
pub fn fd_jacobian_central<S: OdeSystem + ?Sized>(
    sys: &S,
    t: f64,
    y: &[f64],
    typical: &[f64],
    jac: &mut [f64],
    y_work: &mut [f64],
    f_plus: &mut [f64],
    f_minus: &mut [f64],
) -> Result<(), OdeError> {
    let g = OdeStage { sys, t };
    fd_dense_central(&g, t, y, typical, jac, y_work, f_plus, f_minus)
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

    #[test]
    fn increments_follow_the_component_not_a_unit_floor() {
        // Robertson's y₂ ≈ 1e-13 with atol/rtol = 1e-4: δ ≈ √ε·1e-4, not √ε.
        let d = increment(1e-13, 1e-4, NONLINEAR_STEP);
        assert!((d / (NONLINEAR_STEP * 1e-4) - 1.0).abs() < 1e-6, "{d:e}");
        // Large components: relative to themselves.
        let d = increment(1e6, 1e-4, NONLINEAR_STEP);
        assert!((d / (NONLINEAR_STEP * 1e6) - 1.0).abs() < 1e-6, "{d:e}");
    }
}
