//! Linear stability of every one-step method (lecture slides "Well-Posed vs.
//! Ill-Posed ODEs", "Forward Euler: Stability", "Backward Euler: Stability").
//!
//! On the model problem y' = λy a one-step method gives yₙ₊₁ = R(z) yₙ with
//! z = λΔt; for a Runge–Kutta method R(z) = 1 + z bᵀ(I − zA)⁻¹𝟙. The
//! stability region is {z : |R(z)| ≤ 1}. This module measures, per method of
//! the catalog:
//!
//! - the real-axis boundary (the first z < 0 where |R(z)| > 1), once from
//!   R(z) and once by *stepping* y' = λy with the method's own `step`;
//! - the imaginary-axis limit (largest y with |R(iy')| ≤ 1 on [0, y]);
//! - A-stability (|R| ≤ 1 on the left half-plane, sampled) and L-stability
//!   (additionally |R(z)| → 0 as |z| → ∞);
//! - |R(−10⁸)| and the limit |R(−∞)|;
//! - which other methods have the same R(z) (so their curves coincide);
//! - a Δt sweep of the per-step growth factor |yₙ₊₁|/|yₙ| for stiff,
//!   oscillatory, growing (λ > 0, ill posed) and zero (λ = 0, mildly ill
//!   posed) λ, stepped and compared with |R(z)|, the exact |e^z| and the
//!   exact largest stable Δt = r/|λ| (r the distance from 0 to the region's
//!   boundary along λ's ray);
//! - the lecture's example: forward Euler on y' = −y with Δt = 0.5 and 3.

mod plots;

use num_complex::Complex64;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::fit::{bisect, logspace};
use crate::output::FileEntry;
use crate::sweep::Sweep as StudySweep;
use crate::{Config, SCHEMA_VERSION, StudyError};
use ode::{Catalog, DynStepper, OdeError, OdeSystem, integrate_fixed};

/// Largest |z| searched for a boundary; beyond it a region counts as
/// unbounded (reported as `null`).
pub const SEARCH_LIMIT: f64 = 1e6;

/// |R| above 1 + this counts as growth (round-off in R is ~1e-15).
pub const GROWTH_TOL: f64 = 1e-12;

/// y' = λy for complex λ as a real system: dimension 1 for real λ, else
/// y = (Re, Im) with y' = [[a, −b], [b, a]] y.
#[derive(Debug, Clone, Copy)]
pub struct Linear {
    /// λ.
    pub lambda: Complex64,
}

impl Linear {
    fn complex(&self) -> bool {
        self.lambda.im != 0.0
    }
}

impl OdeSystem for Linear {
    fn dim(&self) -> usize {
        if self.complex() { 2 } else { 1 }
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let (a, b) = (self.lambda.re, self.lambda.im);
        if self.complex() {
            d[0] = a * y[0] - b * y[1];
            d[1] = b * y[0] + a * y[1];
        } else {
            d[0] = a * y[0];
        }
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        let (a, b) = (self.lambda.re, self.lambda.im);
        if self.complex() {
            // Column-major [[a, −b], [b, a]].
            j.copy_from_slice(&[a, b, -b, a]);
        } else {
            j[0] = a;
        }
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

/// Stability facts of one method.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MethodStability {
    /// Method id.
    pub id: String,
    /// Catalog family (`Explicit`, `Implicit`, `Adaptive`, …).
    pub family: String,
    /// Classical order.
    pub order: u32,
    /// Implicit method.
    pub implicit: bool,
    /// The method exposes R(z).
    pub has_stability_function: bool,
    /// Real-axis boundary from R(z): the first z < 0 with |R(z)| > 1;
    /// `None` if there is none down to −[`SEARCH_LIMIT`].
    pub real_axis_left: Option<f64>,
    /// The same boundary found by stepping y' = λy with the method.
    pub real_axis_left_stepped: Option<f64>,
    /// Imaginary-axis limit from R(z); `None` if unbounded.
    pub imag_axis_limit: Option<f64>,
    /// Measured: |R| ≤ 1 + [`GROWTH_TOL`] on the sampled left half-plane.
    pub a_stable: bool,
    /// Measured: A-stable and |R(z)| < 1e-4 at |z| = 1e8 in the left half-plane.
    pub l_stable: bool,
    /// lim |R(x)| as x → −∞ along the real axis: 0 for an L-stable method, 1
    /// for the trapezoidal rule and implicit midpoint; `null` where |R|
    /// grows without bound (every explicit method: R is a polynomial) or
    /// there is no R. Estimated by Richardson extrapolation from
    /// x = −10¹² and −2·10¹², which removes the c/x term of a rational R.
    pub r_at_infinity: Option<f64>,
    /// |R(−10⁸)|, evaluated exactly (for an explicit method the stability
    /// polynomial by forward substitution, so 1.7·10⁴⁵ for DOPRI5).
    pub abs_r_at_minus_1e8: Option<f64>,
    /// Other methods of the catalog with the same R(z) (equal to 10⁻¹⁰ at
    /// 24 sample points): their stability curves coincide.
    pub same_r_as: Vec<String>,
    /// What the method's documentation claims (`stability_properties`).
    pub a_stable_claimed: Option<bool>,
    /// What the method's documentation claims.
    pub l_stable_claimed: Option<bool>,
    /// For a linear multistep method (no single R(z)): its fixed-step
    /// formula's facts, from the roots of ρ(ζ) − zσ(ζ) and by stepping.
    #[serde(default)]
    pub multistep: Option<MultistepFacts>,
}

/// Stability of a linear multistep method: its step is a recurrence over
/// k + 1 values, stable on y' = λy when every root ζ of ρ(ζ) − zσ(ζ) lies
/// in the unit disk (simple on the circle).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MultistepFacts {
    /// The fixed-step formula (`bdf5`).
    pub formula: String,
    /// Its order.
    pub order: usize,
    /// A(α) angle (degrees) from the boundary locus
    /// z(θ) = ρ(e^{iθ})/σ(e^{iθ}).
    pub alpha_degrees: f64,
    /// The same angle found by stepping the catalog method on y' = λy along
    /// rays arg λ = π − φ (bisected in φ; a ray counts as unstable where
    /// the per-step growth over the last half of the steps exceeds 1).
    pub alpha_degrees_stepped: Option<f64>,
    /// The root condition holds at z = 0.
    pub zero_stable: bool,
}

/// One formula of the multistep families (`lmm` in `stability.json`):
/// BDF1–7 and NDF1–5, analysed from their characteristic polynomials.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LmmRow {
    /// Family id (`bdf`, `ndf`).
    pub id: String,
    /// Order k.
    pub order: usize,
    /// A(α) (degrees) from the boundary locus.
    pub alpha_degrees: f64,
    /// The published angle (Hairer & Wanner II, Table V.2.1 for BDF;
    /// Shampine & Reichelt 1997, Table 1 for NDF), for comparison.
    pub alpha_degrees_reference: Option<f64>,
    /// Left end of the stable interval of the negative real axis (`None`:
    /// the whole axis down to −10⁸ is stable).
    pub real_axis_left: Option<f64>,
    /// The root condition holds at z = 0 (BDF7 fails it).
    pub zero_stable: bool,
}

/// Published A(α) angles of BDF1–6 (Hairer & Wanner II, Table V.2.1;
/// BDF7 is not zero-stable).
pub const BDF_ALPHA_REFERENCE: [f64; 6] = [90.0, 90.0, 86.03, 73.35, 51.84, 17.84];
/// Published A(α) angles of NDF1–5 (Shampine & Reichelt 1997, Table 1).
pub const NDF_ALPHA_REFERENCE: [f64; 5] = [90.0, 90.0, 80.0, 66.0, 51.0];

/// The rows of `lmm`: BDF1–7, NDF1–5.
pub fn lmm_rows() -> Vec<LmmRow> {
    use ode::multistep::Lmm;
    let bdf = (1..=7).map(|k| (Lmm::bdf(k), BDF_ALPHA_REFERENCE.get(k - 1).copied()));
    let ndf = (1..=5).map(|k| (Lmm::ndf(k), NDF_ALPHA_REFERENCE.get(k - 1).copied()));
    bdf.chain(ndf)
        .map(|(l, reference)| {
            let a = l.analyse();
            LmmRow {
                id: a.id.to_string(),
                order: a.order,
                alpha_degrees: a.alpha_degrees,
                alpha_degrees_reference: reference,
                real_axis_left: a.real_axis_left,
                zero_stable: a.zero_stable,
            }
        })
        .collect()
}

/// Per-step growth of a multistep `stepper` on y' = λy: the state is not
/// rescaled (the method carries past values the rescaling would not
/// reach), and the growth is measured over the last half of `steps`
/// steps, after the dominant root of the recurrence has taken over from
/// the start-up values. ∞ if the state overflows 10¹⁵⁰, 0 if it decays
/// below 10⁻¹⁵⁰.
pub fn stepped_growth_tail(
    stepper: &mut DynStepper,
    lambda: Complex64,
    dt: f64,
    steps: usize,
) -> Result<f64, OdeError> {
    let sys = Linear { lambda };
    let mut y = vec![0.0; sys.dim()];
    y[0] = 1.0;
    stepper.reset();
    let half = (steps / 2).max(1);
    let mut log_half = 0.0;
    let mut log_end = 0.0;
    for k in 0..steps.max(2) {
        stepper.step(&sys, k as f64 * dt, dt, &mut y)?;
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        if !norm.is_finite() || norm > 1e150 {
            return Ok(f64::INFINITY);
        }
        if norm < 1e-150 {
            return Ok(0.0);
        }
        if k + 1 == half {
            log_half = norm.ln();
        }
        log_end = norm.ln();
    }
    Ok(((log_end - log_half) / (steps.max(2) - half) as f64).exp())
}

/// A(α) by stepping: the largest φ ∈ [0°, 90°] such that the ray
/// arg λ = π − φ is stable at every radius |λΔt| ∈ [10⁻¹, 10⁴] (41
/// log-spaced), bisected to 0.01°; `None` if even the negative real axis
/// is unstable.
pub fn stepped_alpha(catalog: &Catalog, id: &str, steps: usize) -> Result<Option<f64>, StudyError> {
    let radii = logspace(1e-1, 1e4, 41);
    let unstable_at = |phi: f64| -> Result<bool, StudyError> {
        let dir = Complex64::from_polar(1.0, std::f64::consts::PI - phi.to_radians());
        let dim = Linear { lambda: dir }.dim();
        let mut st = catalog.build(id, dim)?;
        for &r in &radii {
            match stepped_growth_tail(&mut st, dir * r, 1.0, steps) {
                Ok(g) if g <= 1.0 + 1e-9 => {}
                _ => return Ok(true),
            }
        }
        Ok(false)
    };
    if unstable_at(0.0)? {
        return Ok(None);
    }
    if !unstable_at(90.0)? {
        return Ok(Some(90.0));
    }
    let (mut lo, mut hi) = (0.0f64, 90.0f64);
    while hi - lo > 0.01 {
        let mid = 0.5 * (lo + hi);
        if unstable_at(mid)? {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(Some(lo))
}

/// One stepped point of a Δt sweep.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SweepPoint {
    /// Step size.
    pub dt: f64,
    /// z = λΔt, real part.
    pub z_re: f64,
    /// z = λΔt, imaginary part.
    pub z_im: f64,
    /// Measured per-step growth |yₙ₊₁|/|yₙ| (geometric mean over the run);
    /// `None` if the run failed.
    pub growth: Option<f64>,
    /// |R(z)| from the stability function.
    pub r_abs: Option<f64>,
    /// |e^z|, the exact per-step growth.
    pub exact: f64,
    /// Why the run failed.
    pub error: Option<String>,
}

/// A Δt sweep of one method on one λ.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Sweep {
    /// Method id.
    pub method: String,
    /// Case id: `stiff`, `oscillatory`, `growing`, `zero`.
    pub case: String,
    /// λ, real part.
    pub lambda_re: f64,
    /// λ, imaginary part.
    pub lambda_im: f64,
    /// Points, by increasing Δt.
    pub points: Vec<SweepPoint>,
    /// Smallest swept Δt at which the method grows although the exact
    /// solution does not (|e^z| ≤ 1); `None` if it never does.
    pub first_unstable_dt: Option<f64>,
    /// The exact largest stable step: r/|λ| with r the distance from 0 to
    /// the boundary of {|R| ≤ 1} along λ's ray (bisected on R to 10⁻¹²).
    /// `None` with `dt_max_kind` = `every_dt` (no boundary up to
    /// |z| = [`SEARCH_LIMIT`]) or `no_r`; 0 with `no_dt` (unstable at every
    /// Δt > 0, as forward Euler on λ = 10i).
    pub dt_max_exact: Option<f64>,
    /// `limit`, `every_dt`, `no_dt` or `no_r` (see `dt_max_exact`); `none`
    /// for λ with Re λ ≥ 0 (the exact solution does not decay either).
    pub dt_max_kind: String,
    /// Largest |growth − |R(z)||/|R(z)| over the points where both exist
    /// (the stepped method against its own R).
    pub max_dev_from_r: Option<f64>,
}

/// The lecture's forward-Euler example run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct FeRun {
    /// Step size.
    pub dt: f64,
    /// Times tₙ.
    pub t: Vec<f64>,
    /// yₙ.
    pub y: Vec<f64>,
    /// e^{−tₙ}.
    pub exact: Vec<f64>,
}

/// Everything the stability study measured (`stability.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StabilityReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// One entry per catalog method.
    pub methods: Vec<MethodStability>,
    /// Δt sweeps, per method and case (plotted; the growth factors are in
    /// the figures' JSON, `stability/sweeps_<case>.json`, and the exact Δt
    /// limits in the README's table).
    #[serde(skip)]
    pub sweeps: Vec<Sweep>,
    /// The lecture's forward-Euler example (absent if the catalog has no
    /// `forward_euler`).
    pub forward_euler_example: Vec<FeRun>,
    /// The multistep formulas BDF1–7 and NDF1–5 (A(α), real-axis interval,
    /// zero-stability), whether or not the catalog runs them.
    #[serde(default)]
    pub lmm: Vec<LmmRow>,
    /// How boundaries were searched, in words.
    pub method_note: String,
}

/// Sweep resolution.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Ratio between successive |z| in the boundary scans.
    pub scan_ratio: f64,
    /// Points per Δt sweep.
    pub sweep_points: usize,
    /// Steps per stepped growth measurement.
    pub steps: usize,
    /// Steps per ray of the stepped A(α) search of a multistep method.
    pub lmm_steps: usize,
}

impl Options {
    /// Full or CI-sized resolution.
    pub fn new(quick: bool) -> Self {
        if quick {
            Options {
                scan_ratio: 1.1,
                sweep_points: 9,
                steps: 4,
                lmm_steps: 200,
            }
        } else {
            Options {
                scan_ratio: 1.01,
                sweep_points: 49,
                steps: 20,
                lmm_steps: 1000,
            }
        }
    }
}

/// Per-step growth of `stepper` on y' = λy with step `dt`, from `steps` steps
/// of the method itself. The state is rescaled to unit norm after each step
/// (exact for a linear problem) so the run measures growth without overflow.
pub fn stepped_growth(
    stepper: &mut DynStepper,
    lambda: Complex64,
    dt: f64,
    steps: usize,
) -> Result<f64, OdeError> {
    if stepper.linear_multistep().is_some() {
        // Rescaling y alone would break the recurrence over past values.
        return stepped_growth_tail(stepper, lambda, dt, steps.max(40));
    }
    let sys = Linear { lambda };
    let mut y = vec![0.0; sys.dim()];
    y[0] = 1.0;
    stepper.reset();
    let mut log_sum = 0.0;
    for k in 0..steps {
        stepper.step(&sys, k as f64 * dt, dt, &mut y)?;
        let norm = y.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm == 0.0 {
            return Ok(0.0);
        }
        log_sum += norm.ln();
        y.iter_mut().for_each(|v| *v /= norm);
    }
    Ok((log_sum / steps as f64).exp())
}

fn scan_grid(ratio: f64) -> Vec<f64> {
    let mut v = vec![1e-2];
    while *v.last().unwrap_or(&1.0) < SEARCH_LIMIT {
        let next = v[v.len() - 1] * ratio;
        v.push(next);
    }
    v
}

/// First |z| along the scan grid where `grows(|z|)`, refined by bisection;
/// `None` if none up to [`SEARCH_LIMIT`]. `Some(0)` if it already grows at
/// the first scan point (as forward Euler on the imaginary axis).
fn first_growth(grid: &[f64], mut grows: impl FnMut(f64) -> bool) -> Option<f64> {
    let mut prev = 0.0;
    for &r in grid {
        if grows(r) {
            if prev == 0.0 {
                return Some(0.0);
            }
            return Some(bisect(prev, r, 1e-12, |m| !grows(m)));
        }
        prev = r;
    }
    None
}

/// |R(z)| for a method, `None` without R or at a pole.
pub fn r_abs(m: &DynStepper, z: Complex64) -> Option<f64> {
    m.stability(z).map(|r| r.norm())
}

/// Distance from 0 to the boundary of {|R| ≤ 1} along the ray through the
/// unit complex number `dir`, by a geometric scan (ratio 1.01) and
/// bisection; `None` if no boundary up to [`SEARCH_LIMIT`].
pub fn ray_boundary(m: &DynStepper, dir: Complex64) -> Option<f64> {
    let grows = |r: f64| r_abs(m, dir * r).is_none_or(|a| a > 1.0 + GROWTH_TOL);
    first_growth(&scan_grid(1.01), grows)
}

/// lim_{x→−∞} |R(x)|: Richardson extrapolation 2R(2x) − R(x) at
/// x = −10¹² (exact for R(x) = R∞ + c/x); `None` if |R| keeps growing.
pub fn r_limit(m: &DynStepper) -> Option<f64> {
    let x = Complex64::new(-1e12, 0.0);
    let (r1, r2) = (m.stability(x)?, m.stability(2.0 * x)?);
    if r1.norm() > 1e3 && r2.norm() > 1.5 * r1.norm() {
        return None;
    }
    let lim = (2.0 * r2 - r1).norm();
    lim.is_finite().then_some(lim)
}

/// Sample points for comparing two stability functions.
fn r_samples() -> Vec<Complex64> {
    let mut v = Vec::new();
    for r in [0.3, 1.1, 2.7, 6.0] {
        for k in 0..6 {
            let th = 0.37 + std::f64::consts::TAU * k as f64 / 6.0;
            v.push(Complex64::from_polar(r, th));
        }
    }
    v
}

/// Do the two methods have the same R(z) (to 10⁻¹⁰ relative at 24 points
/// of |z| ≤ 6)? Distinct rational functions of low degree cannot agree
/// there.
pub fn same_r(a: &DynStepper, b: &DynStepper) -> bool {
    r_samples()
        .iter()
        .all(|&z| match (a.stability(z), b.stability(z)) {
            (Some(x), Some(y)) => (x - y).norm() <= 1e-10 * x.norm().max(1.0),
            _ => false,
        })
}

/// Stability facts of one method built from the catalog (`same_r_as` is
/// filled in by [`analyze`], which sees the whole catalog).
pub fn analyze_method(
    catalog: &Catalog,
    id: &str,
    opts: &Options,
) -> Result<MethodStability, StudyError> {
    let m1 = catalog.build(id, 1)?;
    let grid = scan_grid(opts.scan_ratio);
    let has_r = m1.stability(Complex64::new(-0.5, 0.0)).is_some();
    let grows_r = |z: Complex64| match r_abs(&m1, z) {
        Some(a) => a > 1.0 + GROWTH_TOL,
        None => true, // a pole: unbounded growth
    };
    let (real_axis_left, imag_axis_limit) = if has_r {
        (
            first_growth(&grid, |x| grows_r(Complex64::new(-x, 0.0))).map(|x| -x),
            first_growth(&grid, |y| grows_r(Complex64::new(0.0, y))),
        )
    } else {
        (None, None)
    };
    let mut stepper = catalog.build(id, 1)?;
    let real_axis_left_stepped = first_growth(&grid, |x| {
        match stepped_growth(&mut stepper, Complex64::new(-1.0, 0.0), x, opts.steps) {
            Ok(g) => g > 1.0 + GROWTH_TOL,
            Err(_) => true,
        }
    })
    .map(|x| -x);

    // A-stability: sample the closed left half-plane on a polar grid.
    let (a_stable, l_stable) = if has_r {
        let radii = logspace(1e-3, 1e8, 111);
        let a = radii.iter().all(|&r| {
            (0..=32).all(|k| {
                let th = std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * k as f64 / 32.0;
                !grows_r(Complex64::from_polar(r, th))
            })
        });
        let far = (0..=8).all(|k| {
            let th = std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * (k as f64 + 0.5) / 9.0;
            r_abs(&m1, Complex64::from_polar(1e8, th)).is_some_and(|v| v < 1e-4)
        });
        (a, a && far)
    } else {
        (false, false)
    };
    let multistep = match m1.linear_multistep() {
        Some(l) => {
            let a = l.analyse();
            Some(MultistepFacts {
                formula: format!("{}{}", a.id, a.order),
                order: a.order,
                alpha_degrees: a.alpha_degrees,
                alpha_degrees_stepped: stepped_alpha(catalog, id, opts.lmm_steps)?,
                zero_stable: a.zero_stable,
            })
        }
        None => None,
    };
    // A multistep formula: A-stable when its sector is the half-plane;
    // L-stable when, besides, every root vanishes as z → −∞.
    let (a_stable, l_stable, real_axis_left, imag_axis_limit) = match m1.linear_multistep() {
        Some(l) => {
            let grows = |z: Complex64| l.spectral_radius(z) > 1.0 + GROWTH_TOL;
            let a = multistep
                .as_ref()
                .is_some_and(|f| f.zero_stable && f.alpha_degrees >= 90.0 - 1e-9);
            let far = l.spectral_radius(Complex64::new(-1e8, 0.0)) < 1e-4;
            (
                a,
                a && far,
                l.real_axis_left(),
                first_growth(&grid, |y| grows(Complex64::new(0.0, y))),
            )
        }
        None => (a_stable, l_stable, real_axis_left, imag_axis_limit),
    };
    let claimed = m1.stability_properties();
    let family = catalog
        .entries()
        .iter()
        .find(|e| e.id == id)
        .map_or_else(|| "unknown".into(), |e| format!("{:?}", e.family));
    Ok(MethodStability {
        id: id.to_string(),
        family,
        order: m1.order(),
        implicit: m1.is_implicit(),
        has_stability_function: has_r,
        real_axis_left,
        real_axis_left_stepped,
        imag_axis_limit,
        a_stable,
        l_stable,
        r_at_infinity: if has_r { r_limit(&m1) } else { None },
        abs_r_at_minus_1e8: r_abs(&m1, Complex64::new(-1e8, 0.0)),
        same_r_as: Vec::new(),
        a_stable_claimed: claimed.map(|c| c.a_stable),
        l_stable_claimed: claimed.map(|c| c.l_stable),
        multistep,
    })
}

/// The four λ cases of the sweeps: (id, λ, Δt range).
pub fn cases() -> Vec<(&'static str, Complex64, f64, f64)> {
    vec![
        ("stiff", Complex64::new(-1000.0, 0.0), 1e-5, 1.0),
        ("oscillatory", Complex64::new(0.0, 10.0), 1e-3, 10.0),
        ("growing", Complex64::new(1.0, 0.0), 1e-2, 100.0),
        ("zero", Complex64::new(0.0, 0.0), 1e-2, 100.0),
    ]
}

/// Δt sweep of one method on one case.
pub fn sweep(
    catalog: &Catalog,
    id: &str,
    case: (&str, Complex64, f64, f64),
    opts: &Options,
) -> Result<Sweep, StudyError> {
    let (name, lambda, a, b) = case;
    let dim = Linear { lambda }.dim();
    let mut st = catalog.build(id, dim)?;
    let probe = catalog.build(id, 1)?;
    let mut first_unstable_dt = None;
    let mut max_dev: Option<f64> = None;
    let points = logspace(a, b, opts.sweep_points)
        .into_iter()
        .map(|dt| {
            let z = lambda * dt;
            let exact = z.re.exp();
            let (growth, error) = match stepped_growth(&mut st, lambda, dt, opts.steps) {
                Ok(g) => (Some(g), None),
                Err(e) => (None, Some(e.to_string())),
            };
            let bad = growth.is_none_or(|g| g > 1.0 + GROWTH_TOL);
            if exact <= 1.0 && bad && first_unstable_dt.is_none() {
                first_unstable_dt = Some(dt);
            }
            let r = r_abs(&probe, z);
            if let (Some(g), Some(r)) = (growth, r)
                && r > 0.0
                && g.is_finite()
            {
                let d = (g - r).abs() / r;
                max_dev = Some(max_dev.map_or(d, |m: f64| m.max(d)));
            }
            SweepPoint {
                dt,
                z_re: z.re,
                z_im: z.im,
                growth,
                r_abs: r,
                exact,
                error,
            }
        })
        .collect();
    let has_r = probe.stability(Complex64::new(-0.5, 0.0)).is_some();
    let (dt_max_exact, kind) = if lambda.re > 0.0 || lambda.norm() == 0.0 {
        (None, "none")
    } else if !has_r {
        (None, "no_r")
    } else {
        match ray_boundary(&probe, lambda / lambda.norm()) {
            None => (None, "every_dt"),
            Some(0.0) => (Some(0.0), "no_dt"),
            Some(r) => (Some(r / lambda.norm()), "limit"),
        }
    };
    Ok(Sweep {
        method: id.to_string(),
        case: name.to_string(),
        lambda_re: lambda.re,
        lambda_im: lambda.im,
        points,
        first_unstable_dt,
        dt_max_exact,
        dt_max_kind: kind.into(),
        max_dev_from_r: max_dev,
    })
}

/// The lecture's example (slide "Example"): forward Euler on y' = −y,
/// y⁰ = 1, t ∈ [0, 12], with Δt = 0.5 (stable, |1 − 0.5| < 1) and Δt = 3
/// (unstable, |1 − 3| = 2).
pub fn forward_euler_example(catalog: &Catalog) -> Result<Vec<FeRun>, StudyError> {
    if !catalog.ids().any(|i| i == "forward_euler") {
        return Ok(Vec::new());
    }
    let sys = Linear {
        lambda: Complex64::new(-1.0, 0.0),
    };
    [0.5, 3.0]
        .into_iter()
        .map(|dt| {
            let mut st = catalog.build("forward_euler", 1)?;
            let mut y = [1.0];
            let (mut t, mut v) = (Vec::new(), Vec::new());
            integrate_fixed(st.as_mut(), &sys, 0.0, 12.0, dt, &mut y, |ti, yi| {
                t.push(ti);
                v.push(yi[0]);
            })?;
            let exact = t.iter().map(|ti: &f64| (-ti).exp()).collect();
            Ok(FeRun { dt, t, y: v, exact })
        })
        .collect()
}

/// One unit of the study: a method's facts and its four sweeps.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct MethodUnit {
    /// Facts.
    pub stability: MethodStability,
    /// Sweeps, one per case.
    pub sweeps: Vec<Sweep>,
}

/// Facts and sweeps of one method.
pub fn method_unit(catalog: &Catalog, id: &str, opts: &Options) -> Result<MethodUnit, StudyError> {
    let stability = analyze_method(catalog, id, opts)?;
    let sweeps = cases()
        .into_iter()
        .map(|c| sweep(catalog, id, c, opts))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(MethodUnit { stability, sweeps })
}

/// Put the units together: coincident stability functions, the lecture's
/// example, the method note.
pub fn assemble(
    catalog: &Catalog,
    opts: &Options,
    units: Vec<MethodUnit>,
) -> Result<StabilityReport, StudyError> {
    let built: Vec<(String, DynStepper)> = catalog
        .ids()
        .map(|id| Ok((id.to_string(), catalog.build(id, 1)?)))
        .collect::<Result<_, StudyError>>()?;
    let mut methods = Vec::new();
    let mut sweeps = Vec::new();
    for u in units {
        let mut m = u.stability;
        if m.has_stability_function
            && let Some((_, me)) = built.iter().find(|(i, _)| *i == m.id)
        {
            m.same_r_as = built
                .iter()
                .filter(|(i, o)| *i != m.id && same_r(me, o))
                .map(|(i, _)| i.clone())
                .collect();
        }
        methods.push(m);
        sweeps.extend(u.sweeps);
    }
    Ok(StabilityReport {
        schema_version: SCHEMA_VERSION,
        methods,
        sweeps,
        forward_euler_example: forward_euler_example(catalog)?,
        lmm: lmm_rows(),
        method_note: format!(
            "Boundaries: scan |z| geometrically from 1e-2 by a ratio of {} up to {SEARCH_LIMIT:e}, \
             bisect the first growth |R| > 1 + {GROWTH_TOL:e} to 1e-12 relative. Stepped: the same \
             search where the growth factor is measured by {} steps of y' = λy.",
            opts.scan_ratio, opts.steps
        ),
    })
}

/// The whole study on a catalog, without sharding (tests and library use).
pub fn analyze(catalog: &Catalog, opts: &Options) -> Result<StabilityReport, StudyError> {
    let units = catalog
        .ids()
        .collect::<Vec<_>>()
        .par_iter()
        .map(|id| method_unit(catalog, id, opts))
        .collect::<Result<Vec<_>, _>>()?;
    assemble(catalog, opts, units)
}

/// The stability study as a sweep over methods.
pub struct StabilityStudy;

impl StudySweep for StabilityStudy {
    const ID: &'static str = "stability";
    type Shared = Vec<String>;
    type Unit = MethodUnit;
    type Report = StabilityReport;

    fn prepare(cfg: &Config) -> Result<Vec<String>, StudyError> {
        Ok(cfg.catalog.ids().map(String::from).collect())
    }
    fn keys(_cfg: &Config, ids: &Vec<String>) -> Vec<String> {
        ids.clone()
    }
    fn run_unit(
        cfg: &Config,
        ids: &Vec<String>,
        index: usize,
        _out: &std::path::Path,
    ) -> Result<(MethodUnit, Vec<FileEntry>), StudyError> {
        let u = method_unit(&cfg.catalog, &ids[index], &Options::new(cfg.quick))?;
        Ok((u, Vec::new()))
    }
    fn assemble(
        cfg: &Config,
        _ids: &Vec<String>,
        units: Vec<MethodUnit>,
    ) -> Result<StabilityReport, StudyError> {
        assemble(&cfg.catalog, &Options::new(cfg.quick), units)
    }
    fn write(
        cfg: &Config,
        r: &StabilityReport,
        w: &mut crate::output::Writer,
    ) -> Result<Vec<crate::report::Section>, StudyError> {
        plots::write(r, cfg, w)
    }
}
