//! Convergence orders and error constants (lecture slide "Forward Euler:
//! Accuracy": O(Δt²) local error × O(1/Δt) steps = O(Δt) global error; a
//! method of order p has global error ≈ C·Δtᵖ).
//!
//! Every method of the catalog runs every problem of
//! [`ode::problems::standard`] that has an exact solution, with fixed steps
//! Δt = (t₁ − t₀)/N, N = 1, 2, 3, … growing by 2^(1/m), m = max(2, p/2)
//! (so the error falls by about 2^(p/m) ≤ 4 per point whatever the order),
//! until the error reaches round-off, the successive slopes have settled,
//! or N·dim reaches the work cap. The error is ‖y_N − y(t₁)‖∞ /
//! max(1, ‖y(t₁)‖∞); the signed error is the component of y_N − y(t₁) that
//! is largest at the finest accurate run, over the same scale.
//!
//! The order is read off the successive-pair slopes
//! sᵢ = log(eᵢ/eᵢ₊₁)/log(Δtᵢ/Δtᵢ₊₁): the fit window is the run of at least
//! [`MIN_POINTS`] consecutive accurate points (error ≤ [`ERROR_CEILING`] and
//! above the round-off floor) whose slopes agree within
//! [`SLOPE_SPREAD`], the finest such run; the fitted order is the
//! least-squares slope over it. A run whose fit is not within ±0.1 of the
//! method's order carries a reason code (`no_fit_reason`) saying why the
//! problem cannot show it.
//!
//! The error constant C of err ≈ C·Δtᵖ is read off the signed errors of
//! the window's finest points, err/Δtᵖ extrapolated linearly to Δt = 0
//! (the next term of the global error is O(Δtᵖ⁺¹)). For a linear problem y' = Ay the theory is
//! known: R(z) = e^z + c z^(p+1) + …, c = γ_(p+1) − 1/(p+1)! with γₖ the
//! Taylor coefficients of the method's R (computed by a Cauchy integral of
//! R on |z| = ½), and N steps accumulate the local error
//! N c (ΔtA)^(p+1) e^(TA) y₀, so C = T c A^(p+1) y(T).

use std::fmt::Write as _;

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::fit::loglog_slope;
use crate::output::{FileEntry, Kind, Writer};
use crate::plot::{Axis, Figure, Page, Series};
use crate::report::{Section, opt};
use crate::sweep::Sweep;
use crate::{Config, SCHEMA_VERSION, StudyError};
use std::sync::Arc;

use crate::problems::ProblemSet;
use ode::problems::Problem;
use ode::{Catalog, DynStepper, integrate_fixed};

/// Errors above this (relative) are not in the asymptotic regime.
pub const ERROR_CEILING: f64 = 0.2;

/// Successive slopes in a fit window differ by at most this.
pub const SLOPE_SPREAD: f64 = 0.2;

/// Minimum number of points for a fitted order (the project rule: ≥ 5 step sizes).
pub const MIN_POINTS: usize = 5;

/// A fit within this of the method's order needs no reason code.
pub const ORDER_TOL: f64 = 0.1;

/// Round-off floor of a run of N steps: errors below it are rounding noise
/// (ε per step accumulating as a random walk, ε√N, with a safety factor 10).
pub fn floor(n: usize) -> f64 {
    (10.0 * f64::EPSILON * (n as f64).sqrt()).max(1e-15)
}

/// One method on one problem.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Run {
    /// Method id.
    pub method: String,
    /// Catalog family of the method.
    pub family: String,
    /// Problem name.
    pub problem: String,
    /// Steps N per point.
    pub steps: Vec<usize>,
    /// Step sizes, decreasing.
    pub dts: Vec<f64>,
    /// Errors at t₁, max norm relative (`null` where the run failed).
    pub errors: Vec<Option<f64>>,
    /// The signed error of component `signed_component` (same scale).
    pub signed_errors: Vec<Option<f64>>,
    /// Which component the signed errors follow.
    pub signed_component: usize,
    /// Why runs failed, parallel to `dts` (`null` where they succeeded).
    pub failures: Vec<Option<String>>,
    /// Least-squares slope over the fit window; `null` without a window of
    /// [`MIN_POINTS`] points.
    pub fitted_order: Option<f64>,
    /// The order the method shows on this problem: its classical order, or
    /// on a linear problem the order of R(z) against e^z
    /// ([`linear_order`]), which can be higher.
    pub expected_order: u32,
    /// Indices into `dts` used for the fit.
    pub fit_points: Vec<usize>,
    /// Least-squares slopes over the coarse and the fine half of the fit
    /// points (with at least 6 points).
    pub half_slopes: Option<(f64, f64)>,
    /// A fit window was found: at least [`MIN_POINTS`] consecutive points
    /// whose successive slopes agree within [`SLOPE_SPREAD`].
    pub asymptotic: bool,
    /// `null` when the fit is within ±[`ORDER_TOL`] of the method's order;
    /// otherwise why this problem cannot show the order: `stability_limit`
    /// (the method is unstable until Δt is so small that the error drops
    /// to round-off within fewer than five points), `round_off_floor` (the
    /// error reaches round-off before the leading error term dominates),
    /// `pre_asymptotic` (a straight window whose slope is not yet p: a small
    /// leading error constant, or a solver-tolerance floor), `work_cap` (the
    /// error is still large at the finest affordable Δt).
    pub no_fit_reason: Option<String>,
    /// The reason in words, with the numbers behind it.
    pub no_fit_detail: Option<String>,
    /// Signed error constant C in err ≈ C·Δtᵖ (p the method's order) for
    /// the signed component; `null` where there is no fit within ±0.1.
    pub error_constant: Option<f64>,
    /// C from theory for a linear problem (see the module docs); `null`
    /// where unknown.
    pub error_constant_theory: Option<f64>,
    /// The problem is stiff (order reduction and explicit blow-ups expected).
    pub stiff: bool,
}

/// The whole convergence study (`convergence.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ConvergenceReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Every (method, problem) pair.
    pub runs: Vec<Run>,
    /// Largest relative error allowed in a fit window, and the floor of
    /// the finest run considered.
    pub window: (f64, f64),
    /// Largest N·dim of a sweep.
    pub work_cap: usize,
}

/// Sizes of the sweep.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Cap on N × dimension per run (keeps the sweep bounded and its
    /// results independent of machine speed).
    pub work_cap: usize,
    /// Leave out the stiff problems (tests of the non-stiff orders).
    pub skip_stiff: bool,
}

impl Options {
    /// Full or CI-sized.
    pub fn new(quick: bool) -> Self {
        Options {
            work_cap: if quick { 40_000 } else { 40_000_000 },
            skip_stiff: false,
        }
    }

    /// The cap for a method of order p: `work_cap`/4^(p−1), but at least
    /// min(`work_cap`, 5·10⁵). A first-order method needs about 2^(p)
    /// times more steps than an order-p one for the same error, so the
    /// low orders get the long sweeps (forward Euler on the Kepler orbit
    /// reaches its asymptotic range only past N = 10⁶) and the high orders,
    /// which reach round-off early, are not run past it.
    pub fn cap(&self, order: u32) -> usize {
        let scaled = self.work_cap >> (2 * order.saturating_sub(1)).min(60);
        scaled.max(self.work_cap.min(500_000))
    }
}

/// The problems of the standard set with an exact solution at t₁.
pub fn problems() -> Vec<Box<dyn Problem>> {
    ode::problems::standard()
        .into_iter()
        .filter(|p| {
            let mut y = vec![0.0; p.dim()];
            p.exact(p.t1(), &mut y)
        })
        .collect()
}

/// y_N − y(t₁) over the scale max(1, ‖y(t₁)‖∞), with `n` fixed steps.
fn error_vector(
    st: &mut DynStepper,
    p: &(dyn Problem + 'static),
    n: usize,
) -> Result<Vec<f64>, String> {
    let (t0, t1) = (p.t0(), p.t1());
    let dt = (t1 - t0) / n as f64;
    let mut y = p.y0();
    let sys: &dyn ode::OdeSystem = p;
    integrate_fixed(st.as_mut(), sys, t0, t1, dt, &mut y, |_, _| {}).map_err(|e| e.to_string())?;
    let mut exact = vec![0.0; p.dim()];
    p.exact(t1, &mut exact);
    let scale = exact.iter().fold(1.0f64, |m, v| m.max(v.abs()));
    let e: Vec<f64> = y.iter().zip(&exact).map(|(a, b)| (a - b) / scale).collect();
    if e.iter().all(|v| v.is_finite()) {
        Ok(e)
    } else {
        Err("non-finite error".into())
    }
}

/// Taylor coefficient γₖ of the method's R(z) at 0, by the trapezoidal
/// rule for the Cauchy integral on |z| = ½ with 64 nodes (exact for
/// polynomials of degree < 64; for a rational R with poles beyond |z| = 1
/// the aliasing error is below 2⁻⁶⁴).
pub fn taylor_coefficient(m: &DynStepper, k: u32) -> Option<f64> {
    let (rho, nodes) = (0.5f64, 64);
    let mut acc = Complex64::new(0.0, 0.0);
    for j in 0..nodes {
        let th = std::f64::consts::TAU * j as f64 / nodes as f64;
        let z = Complex64::from_polar(rho, th);
        acc += m.stability(z)? * Complex64::from_polar(rho.powi(-(k as i32)), -(k as f64) * th);
    }
    Some(acc.re / nodes as f64)
}

/// The order of the method on linear constant-coefficient problems: the
/// largest q ≥ p (its classical order, at most p + 4) with γₖ = 1/k! for
/// every k ≤ q, i.e. R(z) − e^z = O(z^(q+1)). It exceeds p when the
/// tableau satisfies more linear order conditions than nonlinear ones
/// (Rodas5P's R(z) matches e^z to O(z⁷): order 6 on y' = Ay). `None`
/// without R(z).
pub fn linear_order(m: &DynStepper) -> Option<u32> {
    let p = m.order();
    taylor_coefficient(m, p)?;
    let mut q = p;
    while q < p + 4 {
        let k = q + 1;
        let fact: f64 = (1..=k).map(f64::from).product();
        // The Cauchy-integral coefficient is exact to ~ε·2ᵏ absolutely.
        let g = taylor_coefficient(m, k)?;
        if (g - 1.0 / fact).abs() > 1e-7 / fact {
            break;
        }
        q = k;
    }
    Some(q)
}

/// The theory error vector per Δt^q for a linear autonomous problem
/// (q = [`linear_order`]): T c A^(q+1) y(T) over the error scale, with
/// c = γ_(q+1) − 1/(q+1)!.
pub fn theory_constant(m: &DynStepper, p: &(dyn Problem + 'static)) -> Option<Vec<f64>> {
    if !p.is_linear() {
        return None;
    }
    let n = p.dim();
    let order = linear_order(m)?;
    let gamma = taylor_coefficient(m, order + 1)?;
    let fact: f64 = (1..=order + 1).map(f64::from).product();
    let c = gamma - 1.0 / fact;
    let (t0, t1) = (p.t0(), p.t1());
    let mut y = vec![0.0; n];
    if !p.exact(t1, &mut y) {
        return None;
    }
    let scale = y.iter().fold(1.0f64, |a, v| a.max(v.abs()));
    let mut a = vec![0.0; n * n];
    if !p.jacobian(t1, &y, &mut a) {
        return None;
    }
    let mut v = y;
    for _ in 0..=order {
        // A column-major: (Av)ᵢ = Σⱼ a[i + j n] vⱼ.
        v = (0..n)
            .map(|i| (0..n).map(|j| a[i + j * n] * v[j]).sum())
            .collect();
    }
    Some(v.iter().map(|x| (t1 - t0) * c * x / scale).collect())
}

/// Least-squares slope over the indices.
fn slope_over(dts: &[f64], errs: &[Option<f64>], idx: &[usize]) -> Option<f64> {
    let x: Vec<f64> = idx.iter().map(|&i| dts[i]).collect();
    let y: Vec<f64> = idx.iter().filter_map(|&i| errs[i]).collect();
    (x.len() == y.len()).then(|| loglog_slope(&x, &y)).flatten()
}

/// The fit window: the finest run of ≥ [`MIN_POINTS`] consecutive accurate
/// points whose successive slopes agree within [`SLOPE_SPREAD`] (and fall:
/// mean slope ≥ ½), as indices.
pub fn fit_window(dts: &[f64], errs: &[Option<f64>], steps: &[usize]) -> Vec<usize> {
    let ok = |i: usize| {
        errs[i].is_some_and(|e| e.is_finite() && e <= ERROR_CEILING && e >= floor(steps[i]))
    };
    let slope = |i: usize| {
        let (a, b) = (errs[i].unwrap_or(f64::NAN), errs[i + 1].unwrap_or(f64::NAN));
        (a / b).ln() / (dts[i] / dts[i + 1]).ln()
    };
    let n = errs.len();
    let mut best: Vec<usize> = Vec::new();
    // For each end point from the finest down, grow the window to the
    // coarse side while slopes stay within the spread.
    for end in (0..n).rev() {
        if !ok(end) {
            continue;
        }
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut start = end;
        while start > 0 && ok(start - 1) {
            let s = slope(start - 1);
            let (l2, h2) = (lo.min(s), hi.max(s));
            if !s.is_finite() || h2 - l2 > SLOPE_SPREAD {
                break;
            }
            (lo, hi) = (l2, h2);
            start -= 1;
        }
        if end + 1 - start >= MIN_POINTS && 0.5 * (lo + hi) >= 0.5 {
            best = (start..=end).collect();
            break;
        }
    }
    best
}

/// Sweep one method on one problem.
pub fn run_one(
    catalog: &Catalog,
    method: &str,
    p: &(dyn Problem + 'static),
    opts: &Options,
) -> Result<Run, StudyError> {
    let mut st = catalog.build(method, p.dim())?;
    // On a linear problem the order to expect is R(z)'s.
    let order = if p.is_linear() {
        linear_order(&st).unwrap_or(st.order())
    } else {
        st.order()
    };
    let family = catalog
        .entries()
        .iter()
        .find(|e| e.id == method)
        .map_or_else(|| "unknown".into(), |e| format!("{:?}", e.family));
    let span = p.t1() - p.t0();
    let (mut steps, mut dts, mut vecs, mut failures) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut errors: Vec<Option<f64>> = Vec::new();
    let per_octave = (order as f64 / 2.0).max(2.0);
    let (mut k, mut last_n) = (0u32, 0usize);
    loop {
        let n = (2f64.powf(k as f64 / per_octave)).round() as usize;
        k += 1;
        if n == last_n {
            continue;
        }
        last_n = n;
        if n * p.dim() > opts.cap(order) {
            break;
        }
        steps.push(n);
        dts.push(span / n as f64);
        match error_vector(&mut st, p, n) {
            Ok(e) => {
                let norm = e.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                errors.push(Some(norm));
                vecs.push(Some(e));
                failures.push(None);
                if norm < floor(n) {
                    break;
                }
                // Settled: the last five successive slopes agree to 0.02
                // in the accurate range; more points would only cost.
                let m = errors.len();
                if m >= 6 && norm <= 1e-2 {
                    let sl: Vec<f64> = (m - 6..m - 1)
                        .map(|i| {
                            let (a, b) = (
                                errors[i].unwrap_or(f64::NAN),
                                errors[i + 1].unwrap_or(f64::NAN),
                            );
                            (a / b).ln() / (dts[i] / dts[i + 1]).ln()
                        })
                        .collect();
                    let (lo, hi) = sl
                        .iter()
                        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
                            (l.min(*s), h.max(*s))
                        });
                    if hi - lo <= 0.02 && errors[m - 6].is_some_and(|e| e <= ERROR_CEILING) {
                        break;
                    }
                }
                // Stagnated: an accurate error that no longer falls (a
                // round-off or Newton-tolerance plateau) over three steps.
                if m >= 4 && norm <= ERROR_CEILING {
                    let falling = (m - 4..m - 1).any(|i| {
                        let (a, b) = (
                            errors[i].unwrap_or(f64::NAN),
                            errors[i + 1].unwrap_or(f64::NAN),
                        );
                        (a / b).ln() / (dts[i] / dts[i + 1]).ln() >= 0.25 * order as f64
                    });
                    if !falling {
                        break;
                    }
                }
            }
            Err(e) => {
                errors.push(None);
                vecs.push(None);
                failures.push(Some(e));
            }
        }
    }
    let fit_points = fit_window(&dts, &errors, &steps);
    let fitted_order = if fit_points.len() >= MIN_POINTS {
        slope_over(&dts, &errors, &fit_points)
    } else {
        None
    };
    let half_slopes = if fit_points.len() >= 6 {
        let h = fit_points.len() / 2;
        slope_over(&dts, &errors, &fit_points[..h]).zip(slope_over(&dts, &errors, &fit_points[h..]))
    } else {
        None
    };
    // The signed component: largest error at the finest accurate point.
    let finest = (0..errors.len())
        .rev()
        .find(|&i| errors[i].is_some_and(|e| e >= floor(steps[i])));
    let comp = finest
        .and_then(|i| vecs[i].as_ref())
        .map_or(0, |e: &Vec<f64>| {
            (0..e.len())
                .max_by(|&a, &b| e[a].abs().total_cmp(&e[b].abs()))
                .unwrap_or(0)
        });
    let signed_errors: Vec<Option<f64>> =
        vecs.iter().map(|v| v.as_ref().map(|e| e[comp])).collect();
    let pf = order as f64;
    let within = fitted_order.is_some_and(|q| (q - pf).abs() <= ORDER_TOL);
    // C from the finest clean window points, if their signs agree: the global
    // error is C·Δtᵖ + D·Δtᵖ⁺¹ + …, so C(Δt) = err/Δtᵖ is extrapolated
    // to Δt = 0 by a least-squares line through the finest four points (a
    // high-order method leaves the round-off floor soon after the leading
    // term dominates, while C(Δt) still drifts by D·Δt).
    let error_constant = within
        .then(|| {
            // Points well above the round-off floor (100×: a 1 % share of
            // rounding at most), else the window's finest.
            let clean: Vec<usize> = fit_points
                .iter()
                .copied()
                .filter(|&i| errors[i].is_some_and(|e| e >= 100.0 * floor(steps[i])))
                .collect();
            let pool = if clean.len() >= 3 {
                &clean
            } else {
                &fit_points
            };
            let tail = &pool[pool.len().saturating_sub(4)..];
            let pts: Vec<(f64, f64)> = tail
                .iter()
                .filter_map(|&i| signed_errors[i].map(|e| (dts[i], e / dts[i].powf(pf))))
                .collect();
            let pos = pts.iter().all(|c| c.1 > 0.0);
            let neg = pts.iter().all(|c| c.1 < 0.0);
            (pts.len() >= 3 && (pos || neg)).then(|| {
                let m = pts.len() as f64;
                let (sx, sy) = pts.iter().fold((0.0, 0.0), |a, p| (a.0 + p.0, a.1 + p.1));
                let (mx, my) = (sx / m, sy / m);
                let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
                let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
                let slope = if sxx > 0.0 { sxy / sxx } else { 0.0 };
                let c0 = my - slope * mx;
                // An extrapolation that crosses zero is no estimate.
                (c0 * my > 0.0).then_some(c0)
            })
        })
        .flatten()
        .flatten();
    let error_constant_theory = theory_constant(&st, p).map(|v| v[comp]);
    let (no_fit_reason, no_fit_detail) = if within {
        (None, None)
    } else {
        let (r, d) = reason(
            &steps,
            &dts,
            &errors,
            &failures,
            &fit_points,
            fitted_order,
            order,
            opts,
        );
        (Some(r.to_string()), Some(d))
    };
    Ok(Run {
        half_slopes,
        asymptotic: fit_points.len() >= MIN_POINTS,
        method: method.to_string(),
        family,
        problem: p.name().to_string(),
        steps,
        dts,
        errors,
        signed_errors,
        signed_component: comp,
        failures,
        fitted_order,
        expected_order: order,
        fit_points,
        no_fit_reason,
        no_fit_detail,
        error_constant,
        error_constant_theory,
        stiff: p.is_stiff(),
    })
}

/// Why a sweep shows no order within ±0.1 of p (see [`Run::no_fit_reason`]).
#[allow(clippy::too_many_arguments)]
fn reason(
    steps: &[usize],
    dts: &[f64],
    errors: &[Option<f64>],
    failures: &[Option<String>],
    window: &[usize],
    fitted: Option<f64>,
    order: u32,
    opts: &Options,
) -> (&'static str, String) {
    let accurate: Vec<usize> = (0..errors.len())
        .filter(|&i| errors[i].is_some_and(|e| e <= ERROR_CEILING && e >= floor(steps[i])))
        .collect();
    let reached_floor = errors
        .iter()
        .zip(steps)
        .any(|(e, n)| e.is_some_and(|e| e < floor(*n)));
    let blew_up =
        failures.iter().any(Option::is_some) || errors.iter().any(|e| e.is_some_and(|e| e > 1.0));
    if let Some(q) = fitted {
        let last = *window.last().unwrap_or(&0);
        let next_floor = last + 1 < errors.len()
            && errors[last + 1].is_some_and(|e| e < floor(steps[last + 1]) * 10.0);
        let slopes_toward_p = {
            let h = window.len() / 2;
            let a = slope_over(dts, errors, &window[..h.max(2)]);
            let b = slope_over(dts, errors, &window[h.min(window.len() - 2)..]);
            matches!((a, b), (Some(a), Some(b)) if (b - order as f64).abs() < (a - order as f64).abs())
        };
        if (reached_floor || next_floor) && slopes_toward_p {
            return (
                "round_off_floor",
                format!(
                    "slope {q:.2} over the last straight stretch, still moving toward {order} when the \
                     error reaches round-off ({:.1e})",
                    errors[last].unwrap_or(f64::NAN)
                ),
            );
        }
        return (
            "pre_asymptotic",
            format!(
                "straight window of {} points with slope {q:.2} ≠ {order}: the leading error term \
                 does not dominate anywhere above round-off",
                window.len()
            ),
        );
    }
    let last_bad = (0..errors.len())
        .rev()
        .find(|&i| failures[i].is_some() || errors[i].is_some_and(|e| e > 1.0));
    let after = accurate
        .iter()
        .filter(|&&i| last_bad.is_none_or(|b| i > b))
        .count();
    if let Some(b) = last_bad
        && blew_up
        && reached_floor
        && after < MIN_POINTS
    {
        return (
            "stability_limit",
            format!(
                "unstable (failed or error > 1) up to N = {}, then only {after} accurate point(s) \
                 before round-off",
                steps[b]
            ),
        );
    }
    if accurate.len() >= MIN_POINTS {
        let sl: Vec<f64> = accurate
            .windows(2)
            .filter(|w| w[1] == w[0] + 1)
            .filter_map(|w| {
                let (a, b) = (errors[w[0]]?, errors[w[1]]?);
                Some((a / b).ln() / (dts[w[0]] / dts[w[1]]).ln())
            })
            .collect();
        let (lo, hi) = sl
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), s| {
                (l.min(*s), h.max(*s))
            });
        return (
            "pre_asymptotic",
            format!(
                "{} accurate points but no five in a row whose slopes agree within {SLOPE_SPREAD}: \
                 the successive slopes range over [{lo:.2}, {hi:.2}]",
                accurate.len()
            ),
        );
    }
    if reached_floor {
        return (
            "round_off_floor",
            format!(
                "only {} points between the first accurate run and round-off",
                accurate.len()
            ),
        );
    }
    (
        "work_cap",
        format!(
            "the error is still {:.1e} at the finest Δt the work cap N·dim ≤ {:.0e} allows",
            errors
                .iter()
                .rev()
                .flatten()
                .next()
                .copied()
                .unwrap_or(f64::NAN),
            opts.cap(order) as f64
        ),
    )
}

/// Run every method on every problem of the standard set with an exact
/// solution ([`analyze_problems`] of [`ProblemSet::standard`]).
pub fn analyze(catalog: &Catalog, opts: &Options) -> Result<ConvergenceReport, StudyError> {
    analyze_problems(catalog, &ProblemSet::standard(), opts)
}

/// Run every method on every convergence problem of `set` (its built-in
/// and user problems with an exact solution), in parallel.
pub fn analyze_problems(
    catalog: &Catalog,
    set: &ProblemSet,
    opts: &Options,
) -> Result<ConvergenceReport, StudyError> {
    use rayon::prelude::*;
    let probs = set.convergence();
    let jobs = jobs(catalog, &probs, opts);
    let runs = jobs
        .par_iter()
        .map(|(p, m)| run_one(catalog, m, probs[*p].as_ref(), opts))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(ConvergenceReport {
        schema_version: SCHEMA_VERSION,
        runs,
        window: (ERROR_CEILING, floor(1)),
        work_cap: opts.work_cap,
    })
}

/// (problem index, method id) of every run, problem-major.
fn jobs(catalog: &Catalog, probs: &[Arc<dyn Problem>], opts: &Options) -> Vec<(usize, String)> {
    let mut v = Vec::new();
    for (pi, p) in probs.iter().enumerate() {
        if opts.skip_stiff && p.is_stiff() {
            continue;
        }
        for id in catalog.ids() {
            v.push((pi, id.to_string()));
        }
    }
    v
}

/// The sweep's problems and its (problem index, method) jobs.
pub struct Shared {
    problems: Vec<Arc<dyn Problem>>,
    jobs: Vec<(usize, String)>,
}

/// The convergence study as a sweep over (problem, method).
pub struct ConvergenceStudy;

impl Sweep for ConvergenceStudy {
    const ID: &'static str = "convergence";
    type Shared = Shared;
    type Unit = Run;
    type Report = ConvergenceReport;

    fn prepare(cfg: &Config) -> Result<Self::Shared, StudyError> {
        let problems = cfg.problems.convergence();
        let jobs = jobs(&cfg.catalog, &problems, &Options::new(cfg.quick));
        Ok(Shared { problems, jobs })
    }
    fn keys(_cfg: &Config, s: &Self::Shared) -> Vec<String> {
        s.jobs
            .iter()
            .map(|(p, m)| format!("{}/{m}", s.problems[*p].name()))
            .collect()
    }
    fn run_unit(
        cfg: &Config,
        s: &Self::Shared,
        index: usize,
        _out: &std::path::Path,
    ) -> Result<(Run, Vec<FileEntry>), StudyError> {
        let (p, m) = &s.jobs[index];
        Ok((
            run_one(
                &cfg.catalog,
                m,
                s.problems[*p].as_ref(),
                &Options::new(cfg.quick),
            )?,
            Vec::new(),
        ))
    }
    fn assemble(
        cfg: &Config,
        _: &Self::Shared,
        runs: Vec<Run>,
    ) -> Result<ConvergenceReport, StudyError> {
        let opts = Options::new(cfg.quick);
        Ok(ConvergenceReport {
            schema_version: SCHEMA_VERSION,
            runs,
            window: (ERROR_CEILING, floor(1)),
            work_cap: opts.work_cap,
        })
    }
    fn write(
        cfg: &Config,
        r: &ConvergenceReport,
        w: &mut Writer,
    ) -> Result<Vec<Section>, StudyError> {
        write(r, cfg, w)
    }
}

/// The convergence figure of one problem and one family, as the report
/// draws it: error at t₁ against Δt on log-log axes, one series per run
/// labelled with its fitted order and expected order p (failed runs as
/// crosses), and beside each fit window a dotted line of the theoretical
/// slope p. Public so that runs of a user's own problem or method
/// ([`run_one`], [`analyze_problems`]) can be drawn the same way
/// ([`crate::plot::save_page`] writes it).
pub fn figure(problem: &str, family: &str, runs: &[&Run]) -> Figure {
    let all_dt = runs.iter().flat_map(|r| r.dts.iter().copied());
    let all_err = runs
        .iter()
        .flat_map(|r| r.errors.iter().flatten().copied())
        .filter(|e| *e < 1e3 && *e > 1e-17)
        .chain([1e-13]);
    let mut fig = Figure::new(
        format!("{problem}: {} methods", family.to_lowercase()),
        Axis::log_fit("Δt", all_dt),
        Axis::log_fit("error at t₁ (max norm, relative)", all_err),
    );
    for (i, r) in runs.iter().enumerate() {
        let label = format!(
            "{}: {} (p = {})",
            r.method,
            opt(r.fitted_order, 2),
            r.expected_order
        );
        let mut s = Series::method(i, false, label);
        for (dt, e) in r.dts.iter().zip(&r.errors) {
            match e {
                Some(e) => s.points.push((*dt, *e)),
                None => s.fail(*dt),
            }
        }
        let color = s.color;
        fig.series.push(s);
        // Theoretical slope p, anchored at the finest point of the fit window.
        if let Some(&last) = r.fit_points.last()
            && let Some(e_last) = r.errors[last]
        {
            let first = r.fit_points[0];
            let p = r.expected_order as f64;
            let line = [first, last]
                .iter()
                // A factor 4 below the data, so it runs beside the curve.
                .map(|&j| (r.dts[j], 0.25 * e_last * (r.dts[j] / r.dts[last]).powf(p)))
                .collect();
            fig.series.push(Series::line("", color, line).dotted());
        }
    }
    fig.notes
        .push("dotted: slope of the theoretical order p beside the fit window".into());
    fig
}

/// Families present among runs, in order of appearance.
fn families(runs: &[&Run]) -> Vec<String> {
    let mut f: Vec<String> = Vec::new();
    for r in runs {
        if !f.contains(&r.family) {
            f.push(r.family.clone());
        }
    }
    f
}

/// Write figures, `convergence.json` and the README section.
pub fn write(
    r: &ConvergenceReport,
    cfg: &Config,
    w: &mut Writer,
) -> Result<Vec<Section>, StudyError> {
    w.json("convergence.json", Kind::Report, r)?;
    let mut problems: Vec<&str> = Vec::new();
    for run in &r.runs {
        if !problems.contains(&run.problem.as_str()) {
            problems.push(&run.problem);
        }
    }
    let mut b = String::new();
    let _ = writeln!(
        b,
        "**What was run.** Every method on every problem of the standard set that has an exact \
         solution, with fixed steps Δt = (t₁ − t₀)/N, N = 1, 2, 3, … growing by 2^(1/m), \
         m = max(2, p/2) (so the error falls by about 2^(p/m) ≤ 4 per point whatever the order), \
         until the error reaches round-off, the successive slopes settle (five in a row within \
         0.02) or stop falling, or N·dim reaches the work cap {:.0e}/4^(p−1) (at least 5·10⁵). A method of order p has global error ≈ C·Δtᵖ (slide \
         *Forward Euler: Accuracy*: O(Δt²) per step × O(1/Δt) steps), a straight line of slope p \
         on log-log axes. The order is estimated from the successive-pair slopes \
         log(eᵢ/eᵢ₊₁)/log(Δtᵢ/Δtᵢ₊₁): the fit window is the finest run of at least {MIN_POINTS} \
         consecutive points with error ≤ {ERROR_CEILING} and above the round-off floor 10ε√N whose \
         slopes agree within {SLOPE_SPREAD}; the fitted order is the least-squares slope over it. \
         Every fit within ±{ORDER_TOL} of the method's order is reported plain; every other run \
         carries a reason code (`no_fit_reason` in `convergence.json`): **stability_limit** — \
         unstable until Δt is so small that the error falls to round-off within fewer than five \
         points; **round_off_floor** — the error reaches round-off before the leading term \
         dominates (the slope is still moving toward p); **pre_asymptotic** — a straight stretch \
         whose slope is not p; **work_cap** — still inaccurate at the finest affordable Δt.\n\n\
         The error constant C (`error_constant`, signed: the error of the component largest at \
         the finest accurate run) is read off the window's finest three points as error/Δtᵖ. For \
         the linear problems y' = Ay it is compared with theory (`error_constant_theory`): with \
         R(z) = e^z + c z^(p+1) + … (c = γ_(p+1) − 1/(p+1)!, γₖ the Taylor coefficients of the \
         method's R, by a Cauchy integral on |z| = ½), N steps accumulate C = T c A^(p+1) y(T).\n",
        r.work_cap as f64
    );
    let mut summary = (0usize, 0usize);
    if let Some(note) = crate::problems::user_note(&cfg.problems, &problems, "its exact solution") {
        let _ = writeln!(b, "{note}");
    }
    for prob in &problems {
        let runs: Vec<&Run> = r.runs.iter().filter(|x| x.problem == *prob).collect();
        let panels: Vec<Figure> = families(&runs)
            .iter()
            .map(|f| {
                let mine: Vec<&Run> = runs.iter().copied().filter(|x| &x.family == f).collect();
                figure(prob, f, &mine)
            })
            .collect();
        let cols = panels.len().min(3);
        w.page(&Page::grid(panels, cols, (820, 560)), "convergence", prob)?;
        let stiff = runs.first().is_some_and(|x| x.stiff);
        let _ = writeln!(
            b,
            "### {prob}{}\n\n![{prob}](convergence/{prob}.png)\n",
            if stiff { " (stiff)" } else { "" }
        );
        let _ = writeln!(
            b,
            "| method | p | fitted | points in fit | C (measured) | C (theory) | reason | failed runs |\n|---|---|---|---|---|---|---|---|"
        );
        for x in &runs {
            summary.1 += 1;
            if x.no_fit_reason.is_none() {
                summary.0 += 1;
            }
            let _ = writeln!(
                b,
                "| `{}` | {} | {} | {} | {} | {} | {} | {} |",
                x.method,
                x.expected_order,
                opt(x.fitted_order, 3),
                x.fit_points.len(),
                x.error_constant.map_or("—".into(), |c| format!("{c:.4e}")),
                x.error_constant_theory
                    .map_or("—".into(), |c| format!("{c:.4e}")),
                match (&x.no_fit_reason, &x.no_fit_detail) {
                    (Some(r), Some(d)) => format!("**{r}**: {d}"),
                    _ => "—".into(),
                },
                x.failures.iter().filter(|f| f.is_some()).count()
            );
        }
        b.push('\n');
    }
    let _ = writeln!(
        b,
        "**Take away:** {} of {} runs show their method's order within ±{ORDER_TOL}; every other \
         run names the reason above. On smooth non-stiff problems each curve is a straight line \
         whose slope is the method's order, so halving Δt divides the error by 2ᵖ, and on the \
         linear problems the measured C matches T c A^(p+1) y(T) from the method's R(z). The \
         curves flatten at the round-off floor; high-order methods reach it within a few points \
         (DOPRI5's principal error constant is small, so its error falls faster than Δt⁵ down to \
         round-off on some problems); on the stiff heat equation explicit methods are unstable \
         (error off-scale) until Δt is inside their stability interval.",
        summary.0, summary.1
    );
    Ok(vec![Section {
        title: "Convergence".into(),
        body: b,
    }])
}
