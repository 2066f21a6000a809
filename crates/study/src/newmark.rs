//! Newmark-family and other second-order schemes on the model oscillator
//! (lecture slides "Newmark Methods" and "A Newmark Method...").
//!
//! Newmark(β, γ):
//! xₙ₊₁ = xₙ + Δt vₙ + Δt²/2 [(1 − 2β)aₙ + 2βaₙ₊₁],
//! vₙ₊₁ = vₙ + Δt [(1 − γ)aₙ + γaₙ₊₁];
//! second order iff γ = ½, unconditionally stable iff 2β ≥ γ ≥ ½, otherwise
//! (γ ≥ ½) stable for Ω = ωΔt < Ω_crit = 1/√(γ/2 − β) (undamped), and
//! unstable at every Ω > 0 for γ < ½.
//!
//! On x'' = −ω²x − 2ζωx' one step is (xₙ₊₁, vₙ₊₁) = A(Ω, ζ)(xₙ, vₙ). For
//! every scheme of [`ode::mechanical::catalog()`] this study records the
//! spectral radius ρ(A), the relative period error and the algorithmic
//! damping against Ω (from `ode::mechanical::analysis`), the critical Ω
//! from the eigenvalues of A, independently by stepping the oscillator
//! hundreds of steps and watching the state grow, and from theory; and the
//! orders in x and v fitted by least squares on the damped (ζ = 0.1) and
//! the undamped oscillator's exact solution. Two of the lecture's claims
//! get their own experiment: second order iff γ = ½ (a γ sweep of fitted
//! orders), and β = ¼ is the trapezoidal rule (the two stepped side by side
//! on the same oscillator).

use std::fmt::Write as _;

use serde::{Deserialize, Serialize};

use crate::fit::{bisect, loglog_slope, logspace};
use crate::output::{FileEntry, Kind, Writer};
use crate::plot::{Axis, BLACK_RGB, Figure, Legend, Marker, Page, Series};
use crate::report::{Section, opt};
use crate::sweep::Sweep;
use crate::{Config, SCHEMA_VERSION, StudyError};
use ode::mechanical::systems::DampedOscillator;
use ode::mechanical::{
    Amplification, DynMechStepper, MechEntry, MechStepper, Newmark, analyse, integrate_mechanical,
};

/// Damping ratios analysed.
pub const ZETAS: [f64; 2] = [0.0, 0.1];

/// Error window of the order fits (as in the convergence study).
pub const WINDOW: (f64, f64) = (1e-10, 1e-3);

/// The γ values of the "second order iff γ = ½" sweep.
pub const GAMMAS: [f64; 8] = [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0];

/// What stability theory says about a scheme on the undamped oscillator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StabilityTheory {
    /// Stable for Ω ≤ Ω_crit (the number in `critical_omega_dt_theory`).
    Conditional,
    /// Stable for every Ω (`critical_omega_dt_theory` is `null`).
    Unconditional,
    /// Unstable for every Ω > 0 (`critical_omega_dt_theory` is 0).
    Unstable,
    /// No theory known here.
    Unknown,
}

/// One scheme's headline numbers (the `newmark.json` contract).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Scheme {
    /// Scheme id.
    pub id: String,
    /// Newmark β (`null` outside the family).
    pub beta: Option<f64>,
    /// Newmark γ (`null` outside the family).
    pub gamma: Option<f64>,
    /// Critical Ω (undamped) from the eigenvalues of the stepped
    /// amplification matrix; `null` if unconditionally stable, 0 if never stable.
    pub critical_omega_dt: Option<f64>,
    /// Critical Ω (undamped) measured by stepping x'' = −x for many steps.
    pub critical_omega_dt_stepped: Option<f64>,
    /// Critical Ω (undamped) from theory: 1/√(γ/2 − β) for a conditionally
    /// stable Newmark member; 0 for γ < ½ (unstable at every Ω); 2 for
    /// symplectic Euler (tr A = 2 − Ω²) and for the lecture's scheme
    /// (velocity Verlet without damping); for Yoshida-4 the first Ω where
    /// |tr A| = 2 for the product of its seven drift and kick matrices.
    /// `null` when unconditionally stable or unknown: `stability_theory`
    /// says which.
    pub critical_omega_dt_theory: Option<f64>,
    /// `conditional`, `unconditional`, `unstable` or `unknown`.
    pub stability_theory: StabilityTheory,
    /// Critical Ω at ζ = 0.1 from the eigenvalues.
    pub critical_omega_dt_damped: Option<f64>,
    /// Fitted order of the x error on the damped oscillator (ζ = 0.1).
    pub order_x: Option<f64>,
    /// Fitted order of the v error (ζ = 0.1).
    pub order_v: Option<f64>,
    /// Fitted order of the x error on the undamped oscillator (ζ = 0: the
    /// acceleration does not depend on v).
    pub order_x_undamped: Option<f64>,
    /// Fitted order of the v error on the undamped oscillator.
    pub order_v_undamped: Option<f64>,
    /// The order the scheme claims.
    pub expected_order: u32,
    /// Step sizes of the order study.
    pub dts: Vec<f64>,
    /// |x error| at t₁ per Δt (`null` where the run failed), ζ = 0.1.
    pub errors_x: Vec<Option<f64>>,
    /// |v error| at t₁ per Δt, ζ = 0.1.
    pub errors_v: Vec<Option<f64>>,
    /// Step sizes of the undamped order study.
    pub dts_undamped: Vec<f64>,
    /// |x error| at t₁ per Δt, ζ = 0.
    pub errors_x_undamped: Vec<Option<f64>>,
    /// |v error| at t₁ per Δt, ζ = 0.
    pub errors_v_undamped: Vec<Option<f64>>,
    /// ρ∞ = lim ρ(Ω → ∞), measured from the stepped amplification matrix
    /// (extrapolated in Ω⁻²; `null` for explicit schemes, which have none).
    #[serde(default)]
    pub rho_infinity: Option<f64>,
    /// ρ∞ from the scheme's parameters (`null` where unknown).
    #[serde(default)]
    pub rho_infinity_theory: Option<f64>,
    /// ρ(Ω) at Ω = 10⁴ and 10⁶, stepped (the plain values beside the limit).
    #[serde(default)]
    pub rho_at_1e4: Option<f64>,
    /// See `rho_at_1e4`.
    #[serde(default)]
    pub rho_at_1e6: Option<f64>,
    /// Leading small-Ω terms of the period error and the algorithmic
    /// damping, measured and from theory.
    #[serde(default)]
    pub coefficients: Option<Coefficients>,
}

/// A leading term c·Ωᵖ of a small-Ω expansion.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Term {
    /// c.
    pub coefficient: f64,
    /// p.
    pub power: u32,
}

impl From<ode::mechanical::LeadingTerm> for Term {
    fn from(t: ode::mechanical::LeadingTerm) -> Self {
        Term {
            coefficient: t.coefficient,
            power: t.power,
        }
    }
}

/// Small-Ω coefficients of one scheme (`coefficients` in `newmark.json`):
/// T̄/T − 1 ≈ c Ωᵖ and ξ̄ ≈ c Ωᵖ on the undamped oscillator.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Coefficients {
    /// Period error, fitted from the stepped amplification matrix.
    pub period_error: Option<Term>,
    /// Period error from the scheme's parameters.
    pub period_error_theory: Option<Term>,
    /// Algorithmic damping ratio, fitted.
    pub damping_ratio: Option<Term>,
    /// Algorithmic damping ratio from theory.
    pub damping_ratio_theory: Option<Term>,
}

/// One amplification sample (mirrors `ode::mechanical::Amplification`).
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct Sample {
    /// Ω = ωΔt.
    pub omega_dt: f64,
    /// ζ.
    pub zeta: f64,
    /// ρ(A).
    pub spectral_radius: f64,
    /// T̄/T − 1 (`null` for real eigenvalues).
    pub relative_period_error: Option<f64>,
    /// ξ̄ − ζ/√(1 − ζ²) (`null` for real eigenvalues).
    pub algorithmic_damping: Option<f64>,
}

impl From<&Amplification> for Sample {
    fn from(a: &Amplification) -> Self {
        Sample {
            omega_dt: a.omega_dt,
            zeta: a.zeta,
            spectral_radius: a.spectral_radius,
            relative_period_error: a.relative_period_error,
            algorithmic_damping: a.algorithmic_damping,
        }
    }
}

/// Amplification samples of one scheme at one ζ.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Curve {
    /// Scheme id.
    pub id: String,
    /// ζ.
    pub zeta: f64,
    /// Samples by increasing Ω.
    pub samples: Vec<Sample>,
}

/// One γ of the "second order iff γ = ½" sweep.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct GammaPoint {
    /// γ.
    pub gamma: f64,
    /// β = (γ + ½)²/4 (the unconditionally stable member for γ ≥ ½).
    pub beta: f64,
    /// Fitted order in x on the damped oscillator.
    pub order_x: Option<f64>,
    /// Fitted order in v.
    pub order_v: Option<f64>,
    /// Theory: 2 if γ = ½, else 1.
    pub theory: u32,
}

/// Newmark β = ¼, γ = ½ against the trapezoidal rule on the first-order
/// form of the same oscillator.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrapezoidCheck {
    /// The Newmark scheme compared (the catalog entry with β = ¼, γ = ½).
    pub newmark: String,
    /// The first-order method compared.
    pub first_order: String,
    /// Step size and steps.
    pub dt: f64,
    /// Steps.
    pub steps: usize,
    /// max over steps of |x_newmark − x_trapezoidal|.
    pub max_diff_x: f64,
    /// max over steps of |v_newmark − v_trapezoidal|.
    pub max_diff_v: f64,
    /// max over steps of |xₙ₊₁ − xₙ − Δt(vₙ + vₙ₊₁)/2| on the Newmark
    /// trajectory (the lecture's substitution identity).
    pub identity_residual: f64,
}

/// Everything the Newmark study measured (`newmark.json`).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct NewmarkReport {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// One entry per scheme.
    pub schemes: Vec<Scheme>,
    /// Fitted orders against γ.
    pub gamma_sweep: Vec<GammaPoint>,
    /// β = ¼ against the trapezoidal rule (`null` if either is missing).
    pub trapezoid_check: Option<TrapezoidCheck>,
    /// ρ, period error and damping against Ω (plotted; the numbers are in
    /// the figures' JSON, `newmark/spectral_radius.json` and
    /// `newmark/period_and_damping.json`).
    #[serde(skip)]
    pub curves: Vec<Curve>,
}

/// Sizes of the study.
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Ω samples per curve.
    pub omegas: usize,
    /// Steps of the stepped critical-Ω measurement.
    pub steps: usize,
    /// Largest number of steps in the order study.
    pub max_steps: usize,
}

impl Options {
    /// Full or CI-sized.
    pub fn new(quick: bool) -> Self {
        if quick {
            Options {
                omegas: 25,
                steps: 400,
                max_steps: 4000,
            }
        } else {
            Options {
                omegas: 161,
                steps: 4000,
                max_steps: 200_000,
            }
        }
    }
}

/// Growth of ‖(x, v)‖ over half a run on x'' = −x with Δt = Ω, from `steps` steps
/// (state renormalised each step, exact for a linear scheme, with the log
/// norm accumulated). A stable scheme's norm oscillates without growing
/// (A is not normal, so ‖(x, v)‖ is not conserved even when ρ = 1): the
/// growth is measured between the maxima of the log norm over the second
/// and the fourth quarter of the run, which is insensitive to that
/// oscillation.
pub fn stepped_growth(
    s: &mut DynMechStepper,
    omega_dt: f64,
    steps: usize,
) -> Result<f64, ode::OdeError> {
    let osc = DampedOscillator::new(1.0, 0.0, 1.0);
    let (mut x, mut v) = ([1.0], [0.3]);
    s.reset();
    let steps = steps.max(8);
    let mut log_norm = 0.0;
    let (mut q2, mut q4) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for k in 0..steps {
        s.step(&osc, k as f64 * omega_dt, omega_dt, &mut x, &mut v)?;
        let n = (x[0] * x[0] + v[0] * v[0]).sqrt();
        if n == 0.0 {
            return Ok(0.0);
        }
        log_norm += n.ln();
        if (steps / 4..steps / 2).contains(&k) {
            q2 = q2.max(log_norm);
        } else if k >= 3 * steps / 4 {
            q4 = q4.max(log_norm);
        }
        x[0] /= n;
        v[0] /= n;
    }
    Ok((q4 - q2).exp())
}

/// Growth between the quarters above which a stepped run counts as
/// unstable: the state must double. A bounded oscillation's sampled maxima
/// differ by far less; a true instability with ρ = 1 + ε passes it once
/// ε·steps/2 > ln 2.
pub const STEPPED_GROWTH: f64 = 2.0;

/// Critical Ω by stepping: the first Ω where the stepped growth exceeds
/// [`STEPPED_GROWTH`] (log scan from 10⁻², bisection).
pub fn stepped_critical(s: &mut DynMechStepper, steps: usize) -> Option<f64> {
    let mut unstable = |om: f64| stepped_growth(s, om, steps).map_or(true, |g| g > STEPPED_GROWTH);
    let grid = logspace(1e-2, 1e3, 500);
    if unstable(grid[0]) {
        return Some(0.0);
    }
    let mut prev = grid[0];
    for &om in &grid[1..] {
        if unstable(om) {
            return Some(bisect(prev, om, 1e-10, |m| !unstable(m)));
        }
        prev = om;
    }
    None
}

/// Newmark's undamped stability theory for (β, γ).
pub fn newmark_theory(beta: f64, gamma: f64) -> (StabilityTheory, Option<f64>) {
    if gamma < 0.5 {
        (StabilityTheory::Unstable, Some(0.0))
    } else if 2.0 * beta >= gamma {
        (StabilityTheory::Unconditional, None)
    } else {
        (
            StabilityTheory::Conditional,
            Some(1.0 / (0.5 * gamma - beta).sqrt()),
        )
    }
}

/// 2×2 product.
fn mul(a: [[f64; 2]; 2], b: [[f64; 2]; 2]) -> [[f64; 2]; 2] {
    let mut c = [[0.0; 2]; 2];
    for i in 0..2 {
        for j in 0..2 {
            c[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j];
        }
    }
    c
}

/// Critical Ω of Yoshida's composition from its formula: with ω = 1 a
/// drift is D(c) = [[1, cΩ], [0, 1]] and a kick K(d) = [[1, 0], [−dΩ, 1]];
/// one step is D(c₄)K(d₃)D(c₃)K(d₂)D(c₂)K(d₁)D(c₁) with c₁ = c₄ = w₁/2,
/// c₂ = c₃ = (w₀ + w₁)/2, d₁ = d₃ = w₁, d₂ = w₀, w₁ = 1/(2 − 2^(1/3)),
/// w₀ = 1 − 2w₁ (Yoshida 1990). det = 1, so it is stable while |tr| ≤ 2.
pub fn yoshida_critical() -> Option<f64> {
    let w1 = 1.0 / (2.0 - 2f64.cbrt());
    let w0 = 1.0 - 2.0 * w1;
    let c = [0.5 * w1, 0.5 * (w0 + w1), 0.5 * (w0 + w1), 0.5 * w1];
    let d = [w1, w0, w1];
    let trace = |om: f64| {
        let drift = |c: f64| [[1.0, c * om], [0.0, 1.0]];
        let kick = |d: f64| [[1.0, 0.0], [-d * om, 1.0]];
        let mut m = drift(c[0]);
        for k in 0..3 {
            m = mul(kick(d[k]), m);
            m = mul(drift(c[k + 1]), m);
        }
        m[0][0] + m[1][1]
    };
    let mut prev = 1e-3;
    for &om in &logspace(1e-3, 1e2, 20_000)[1..] {
        if trace(om).abs() > 2.0 {
            return Some(bisect(prev, om, 1e-14, |m| trace(m).abs() <= 2.0));
        }
        prev = om;
    }
    None
}

/// The stability theory of a catalog scheme: from (β, γ) for the Newmark
/// family; for the three other schemes the issue and lecture name, from
/// their amplification matrices on x'' = −x (see
/// [`Scheme::critical_omega_dt_theory`]).
pub fn theory(e: &MechEntry) -> (StabilityTheory, Option<f64>) {
    if let (Some(b), Some(g)) = (e.beta, e.gamma) {
        return newmark_theory(b, g);
    }
    // The α-schemes within the parameter ranges their constructors accept
    // (HHT α ∈ [−⅓, 0], WBZ α ≤ 0, generalized-α ρ∞ ∈ [0, 1]) are
    // unconditionally stable on the undamped oscillator (Hilber, Hughes &
    // Taylor 1977; Wood, Bossak & Zienkiewicz 1980; Chung & Hulbert 1993).
    if e.alpha.is_some() {
        return (StabilityTheory::Unconditional, None);
    }
    match e.id {
        // v₁ = v₀ − Ωx₀, x₁ = x₀ + Ωv₁: tr A = 2 − Ω², det A = 1.
        "symplectic_euler" => (StabilityTheory::Conditional, Some(2.0)),
        // Without damping steps 1, 3, 4 are kick–drift–kick: Newmark(0, ½).
        "lecture_newmark" => (StabilityTheory::Conditional, Some(2.0)),
        "yoshida4" => match yoshida_critical() {
            Some(om) => (StabilityTheory::Conditional, Some(om)),
            None => (StabilityTheory::Unconditional, None),
        },
        _ => (StabilityTheory::Unknown, None),
    }
}

/// Step sizes with the x and v errors at t₁ (`None` where a run failed).
type OrderErrors = (Vec<f64>, Vec<Option<f64>>, Vec<Option<f64>>);

/// Errors of `s` on x'' = −4x − 4ζx' from (1, 0.7) at t = 10 over Δt = 10/N,
/// N = 16·2^(k/2).
fn order_errors(s: &mut DynMechStepper, zeta: f64, max_steps: usize) -> OrderErrors {
    let osc = DampedOscillator::new(2.0, zeta, 1.0);
    let t1 = 10.0;
    // Both x₀ and v₀ non-zero: from v₀ = 0 some schemes super-converge in x
    // (Fox–Goodwin), which would overstate their order.
    let (x0, v0) = (1.0, 0.7);
    let (xe, ve) = osc.exact(t1, x0, v0);
    let (mut dts, mut ex, mut ev) = (Vec::new(), Vec::new(), Vec::new());
    let mut k = 0;
    loop {
        let n = (16.0 * 2f64.powf(k as f64 / 2.0)).round() as usize;
        if n > max_steps {
            break;
        }
        let dt = t1 / n as f64;
        let (mut x, mut v) = ([x0], [v0]);
        let r = integrate_mechanical(s.as_mut(), &osc, 0.0, t1, dt, &mut x, &mut v, |_, _, _| {});
        dts.push(dt);
        let ok = r.is_ok() && x[0].is_finite() && v[0].is_finite();
        let (dx, dv) = ((x[0] - xe).abs(), (v[0] - ve).abs());
        ex.push(ok.then_some(dx));
        ev.push(ok.then_some(dv));
        if ok && dx.max(dv) < 0.1 * WINDOW.0 {
            break;
        }
        k += 1;
    }
    (dts, ex, ev)
}

/// Least-squares order over the fine window of `errs`.
pub fn fit(dts: &[f64], errs: &[Option<f64>]) -> Option<f64> {
    let idx = crate::fit::fine_window(errs, WINDOW);
    if idx.len() < 5 {
        return None;
    }
    let x: Vec<f64> = idx.iter().map(|&i| dts[i]).collect();
    let y: Vec<f64> = idx.iter().filter_map(|&i| errs[i]).collect();
    loglog_slope(&x, &y)
}

/// Analyse one scheme.
pub fn analyze_scheme(e: &MechEntry, opts: &Options) -> Result<(Scheme, Vec<Curve>), StudyError> {
    let omegas = logspace(1e-2, 1e2, opts.omegas);
    let mut curves = Vec::new();
    let mut crit = [None; 2];
    for (k, &z) in ZETAS.iter().enumerate() {
        let a = analyse(e, z, &omegas)?;
        crit[k] = a.critical_omega;
        curves.push(Curve {
            id: e.id.to_string(),
            zeta: z,
            samples: a.samples.iter().map(Sample::from).collect(),
        });
    }
    let mut s = (e.build)(1)?;
    let stepped = stepped_critical(&mut s, opts.steps);
    let (dts, errors_x, errors_v) = order_errors(&mut s, 0.1, opts.max_steps);
    let (dts_u, ex_u, ev_u) = order_errors(&mut s, 0.0, opts.max_steps);
    let (kind, th) = theory(e);
    let props = ode::mechanical::properties(e)?;
    Ok((
        Scheme {
            id: e.id.to_string(),
            beta: e.beta,
            gamma: e.gamma,
            critical_omega_dt: crit[0],
            critical_omega_dt_stepped: stepped,
            critical_omega_dt_theory: th,
            stability_theory: kind,
            critical_omega_dt_damped: crit[1],
            order_x: fit(&dts, &errors_x),
            order_v: fit(&dts, &errors_v),
            order_x_undamped: fit(&dts_u, &ex_u),
            order_v_undamped: fit(&dts_u, &ev_u),
            expected_order: e.order,
            dts,
            errors_x,
            errors_v,
            dts_undamped: dts_u,
            errors_x_undamped: ex_u,
            errors_v_undamped: ev_u,
            rho_infinity: props.rho_infinity,
            rho_infinity_theory: props.rho_infinity_theory,
            rho_at_1e4: props.rho_at_1e4,
            rho_at_1e6: props.rho_at_1e6,
            coefficients: Some(Coefficients {
                period_error: props.period_error.map(Term::from),
                period_error_theory: props.period_error_theory.map(Term::from),
                damping_ratio: props.damping_ratio.map(Term::from),
                damping_ratio_theory: props.damping_ratio_theory.map(Term::from),
            }),
        },
        curves,
    ))
}

/// ρ(Ω) of generalized-α for ρ∞ ∈ {0, 0.5, 0.8, 1}, stepped from the
/// full amplification matrix (x, v and the carried acceleration), with
/// each ρ∞ dashed.
fn alpha_page() -> Result<Page, StudyError> {
    use ode::mechanical::{Newmark, spectral_radius};
    let omegas = logspace(1e-2, 1e4, 121);
    let mut f = Figure::new(
        "ρ(Ω), undamped: generalized-α by ρ∞, average acceleration, HHT-α",
        Axis::log("Ω = ωΔt", 1e-2, 1e4),
        Axis::lin("ρ(A)", 0.0, 1.1),
    );
    for (i, r) in [0.0, 0.5, 0.8, 1.0].into_iter().enumerate() {
        let mut st: DynMechStepper = Box::new(Newmark::generalized_alpha(r, 1)?);
        let mut pts = Vec::new();
        for &om in &omegas {
            let rho = spectral_radius(st.as_mut(), om, 0.0)?;
            if rho.is_finite() {
                pts.push((om, rho));
            }
        }
        f.series.push(Series::indexed(i, format!("ρ∞ = {r}"), pts));
        // The theory level in the curve's colour, dashed.
        let mut th =
            Series::indexed(i, format!("ρ∞ = {r} (theory)"), vec![(1e2, r), (1e4, r)]).dashed();
        th.marker = Marker::None;
        f.series.push(th);
    }
    // Beside them: average acceleration (Newmark ¼, ½: ρ = 1 at every Ω)
    // and HHT-α at both ends of its range.
    let others: [(&str, DynMechStepper); 3] = [
        (
            "average_acceleration",
            Box::new(Newmark::new(0.25, 0.5, 1)?),
        ),
        ("hht_alpha α = −0.1", Box::new(Newmark::hht_alpha(-0.1, 1)?)),
        (
            "hht_alpha α = −⅓",
            Box::new(Newmark::hht_alpha(-1.0 / 3.0, 1)?),
        ),
    ];
    for (k, (label, mut st)) in others.into_iter().enumerate() {
        let mut pts = Vec::new();
        for &om in &omegas {
            let rho = spectral_radius(st.as_mut(), om, 0.0)?;
            if rho.is_finite() {
                pts.push((om, rho));
            }
        }
        let mut ser = Series::indexed(4 + k, label, pts);
        ser.marker_every = 6;
        f.series.push(ser);
    }
    Ok(Page::grid(vec![f], 1, (980, 560)))
}

/// The α-schemes' table: ρ∞ measured against theory, ρ at Ω = 10⁴ and
/// 10⁶, and the small-Ω coefficients of the period error and damping.
fn alpha_section(r: &NewmarkReport, b: &mut String) {
    let rows: Vec<&Scheme> = r
        .schemes
        .iter()
        .filter(|s| s.rho_infinity.is_some() || s.rho_infinity_theory.is_some())
        .collect();
    if rows.is_empty() {
        return;
    }
    let term = |t: Option<Term>| {
        t.map_or("—".into(), |t| {
            if t.power == 0 && t.coefficient == 0.0 {
                "0".to_string()
            } else {
                format!("{:.5e} Ω^{}", t.coefficient, t.power)
            }
        })
    };
    let _ = writeln!(
        b,
        "### Numerical dissipation: ρ∞ and the α-schemes\n\n\
         Implicit schemes that damp the unresolved high frequencies while keeping second order: \
         HHT-α (Hilber, Hughes & Taylor 1977) evaluates the force at (1 + α)Fₙ₊₁ − αFₙ, WBZ-α \
         (Wood, Bossak & Zienkiewicz 1980) the inertia at (1 − α)aₙ₊₁ + αaₙ, generalized-α \
         (Chung & Hulbert 1993) both, with α_m, α_f, β, γ set from the wanted ρ∞. Their step \
         carries aₙ, so the amplification matrix is 3×3 (stepped on unit vectors of (x, v, a)). \
         ρ∞ is measured as the limit of the stepped matrix's spectral radius (its \
         characteristic polynomial extrapolated in Ω⁻²): the plain ρ(10⁴) is still 2·10⁻³ \
         away for generalized-α, whose three roots coalesce at Ω → ∞ and separate like \
         Ω^(−2/3).\n\n\
         | scheme | ρ∞ measured | ρ∞ theory | ρ(10⁴) | ρ(10⁶) | period error measured | theory | damping ξ̄ measured | theory |\n\
         |---|---|---|---|---|---|---|---|---|"
    );
    for s in rows {
        let c = s.coefficients;
        let _ = writeln!(
            b,
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} |",
            s.id,
            opt(s.rho_infinity, 8),
            opt(s.rho_infinity_theory, 8),
            opt(s.rho_at_1e4, 6),
            opt(s.rho_at_1e6, 6),
            term(c.and_then(|c| c.period_error)),
            term(c.and_then(|c| c.period_error_theory)),
            term(c.and_then(|c| c.damping_ratio)),
            term(c.and_then(|c| c.damping_ratio_theory)),
        );
    }
    let _ = writeln!(
        b,
        "\n![generalized-α ρ(Ω)](newmark/generalized_alpha_rho.png)\n\n\
         **Take away:** ρ∞ is the one knob: ρ∞ = 1 is the trapezoidal rule (no dissipation), \
         ρ∞ = 0 annihilates the highest frequencies in one step (asymptotic annihilation), and \
         between them generalized-α keeps ρ close to 1 up to Ω ≈ 1. At ρ∞ = 0.5 its α_m is 0 \
         and it *is* HHT-α with α = −⅓ (the two curves coincide); at ρ∞ = 0.8 it damps the \
         low frequencies less than HHT-α with α = −0.1 (ρ∞ = 9/11) while damping the high ones \
         about as much — the trade-off Chung and Hulbert optimised. Average acceleration is \
         generalized-α at ρ∞ = 1.\n"
    );
}

/// Fitted orders of Newmark(β = (γ + ½)²/4, γ) on the damped oscillator.
pub fn gamma_point(gamma: f64, opts: &Options) -> Result<GammaPoint, StudyError> {
    let beta = (gamma + 0.5).powi(2) / 4.0;
    let mut s: DynMechStepper = Box::new(Newmark::new(beta, gamma, 1)?);
    let (dts, ex, ev) = order_errors(&mut s, 0.1, opts.max_steps);
    Ok(GammaPoint {
        gamma,
        beta,
        order_x: fit(&dts, &ex),
        order_v: fit(&dts, &ev),
        theory: if gamma == 0.5 { 2 } else { 1 },
    })
}

/// x'' = −ω²x − 2ζωx' as y' = [[0, 1], [−ω², −2ζω]] y with its constant
/// Jacobian, so an implicit first-order method solves each step exactly.
#[derive(Debug, Clone, Copy)]
struct Oscillator1 {
    omega: f64,
    zeta: f64,
}

impl ode::OdeSystem for Oscillator1 {
    fn dim(&self) -> usize {
        2
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -self.omega * self.omega * y[0] - 2.0 * self.zeta * self.omega * y[1];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        // Column-major.
        j.copy_from_slice(&[
            0.0,
            -self.omega * self.omega,
            1.0,
            -2.0 * self.zeta * self.omega,
        ]);
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

/// The lecture's "Trapezoidal Rule when β = ¼": the catalog's Newmark
/// entry with β = ¼, γ = ½ and the first-order `trapezoidal` stepped on
/// the same oscillator (ω = 2, ζ = 0.1, Δt = 0.05, 400 steps); `None` if
/// the catalogs lack either.
pub fn trapezoid_check(cfg: &Config) -> Result<Option<TrapezoidCheck>, StudyError> {
    let Some(e) = cfg
        .mechanical
        .iter()
        .find(|e| e.beta == Some(0.25) && e.gamma == Some(0.5))
    else {
        return Ok(None);
    };
    if !cfg.catalog.ids().any(|i| i == "trapezoidal") {
        return Ok(None);
    }
    let (omega, zeta, dt, steps) = (2.0, 0.1, 0.05, 400);
    let osc = DampedOscillator::new(omega, zeta, 1.0);
    let first = Oscillator1 { omega, zeta };
    let mut nm = (e.build)(1)?;
    let mut tr = cfg.catalog.build("trapezoidal", 2)?;
    let (mut x, mut v) = ([1.0], [0.7]);
    let mut y = [1.0, 0.7];
    let (mut dx, mut dv, mut id) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..steps {
        let t = k as f64 * dt;
        let (x0, v0) = (x[0], v[0]);
        MechStepper::step(
            nm.as_mut(),
            &osc as &dyn ode::mechanical::MechanicalSystem,
            t,
            dt,
            &mut x,
            &mut v,
        )?;
        tr.step(&first, t, dt, &mut y)?;
        dx = dx.max((x[0] - y[0]).abs());
        dv = dv.max((v[0] - y[1]).abs());
        id = id.max((x[0] - x0 - 0.5 * dt * (v0 + v[0])).abs());
    }
    Ok(Some(TrapezoidCheck {
        newmark: e.id.to_string(),
        first_order: "trapezoidal".into(),
        dt,
        steps,
        max_diff_x: dx,
        max_diff_v: dv,
        identity_residual: id,
    }))
}

/// One unit of the study.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Unit {
    /// A scheme's analysis and its curves.
    Scheme(Box<(Scheme, Vec<Curve>)>),
    /// One γ of the sweep.
    Gamma(GammaPoint),
    /// The β = ¼ check.
    Trapezoid(Option<TrapezoidCheck>),
}

/// Run the study over a mechanical catalog (parallel over schemes), for
/// tests and library use.
pub fn analyze(cfg: &Config) -> Result<NewmarkReport, StudyError> {
    use rayon::prelude::*;
    let n = keys(cfg).len();
    let units = (0..n)
        .into_par_iter()
        .map(|i| unit(cfg, i))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(assemble(units))
}

fn keys(cfg: &Config) -> Vec<String> {
    let mut k: Vec<String> = cfg
        .mechanical
        .iter()
        .map(|e| format!("scheme/{}", e.id))
        .collect();
    k.extend(GAMMAS.iter().map(|g| format!("gamma/{g}")));
    k.push("trapezoid".into());
    k
}

fn unit(cfg: &Config, i: usize) -> Result<Unit, StudyError> {
    let opts = Options::new(cfg.quick);
    let m = cfg.mechanical.len();
    if i < m {
        Ok(Unit::Scheme(Box::new(analyze_scheme(
            &cfg.mechanical[i],
            &opts,
        )?)))
    } else if i < m + GAMMAS.len() {
        Ok(Unit::Gamma(gamma_point(GAMMAS[i - m], &opts)?))
    } else {
        Ok(Unit::Trapezoid(trapezoid_check(cfg)?))
    }
}

fn assemble(units: Vec<Unit>) -> NewmarkReport {
    let mut r = NewmarkReport {
        schema_version: SCHEMA_VERSION,
        schemes: Vec::new(),
        gamma_sweep: Vec::new(),
        trapezoid_check: None,
        curves: Vec::new(),
    };
    for u in units {
        match u {
            Unit::Scheme(b) => {
                let (s, c) = *b;
                r.schemes.push(s);
                r.curves.extend(c);
            }
            Unit::Gamma(g) => r.gamma_sweep.push(g),
            Unit::Trapezoid(t) => r.trapezoid_check = t,
        }
    }
    r
}

/// The Newmark study as a sweep.
pub struct NewmarkStudy;

impl Sweep for NewmarkStudy {
    const ID: &'static str = "newmark";
    type Shared = ();
    type Unit = Unit;
    type Report = NewmarkReport;

    fn prepare(_cfg: &Config) -> Result<(), StudyError> {
        Ok(())
    }
    fn keys(cfg: &Config, _: &()) -> Vec<String> {
        keys(cfg)
    }
    fn run_unit(
        cfg: &Config,
        _: &(),
        index: usize,
        _out: &std::path::Path,
    ) -> Result<(Unit, Vec<FileEntry>), StudyError> {
        Ok((unit(cfg, index)?, Vec::new()))
    }
    fn assemble(_cfg: &Config, _: &(), units: Vec<Unit>) -> Result<NewmarkReport, StudyError> {
        Ok(assemble(units))
    }
    fn write(cfg: &Config, r: &NewmarkReport, w: &mut Writer) -> Result<Vec<Section>, StudyError> {
        write(r, cfg, w)
    }
}

fn curve_figure(
    r: &NewmarkReport,
    zeta: f64,
    title: &str,
    y: Axis,
    f: impl Fn(&Sample) -> Option<f64>,
) -> Figure {
    let mut fig = Figure::new(
        format!("{title}, ζ = {zeta}"),
        Axis::log("Ω = ωΔt", 1e-2, 1e2),
        y,
    );
    for (i, c) in r.curves.iter().filter(|c| c.zeta == zeta).enumerate() {
        let mut s = Series::method(i, false, c.id.clone());
        for a in &c.samples {
            match f(a) {
                Some(v) => s.points.push((a.omega_dt, v)),
                None => s.gap(),
            }
        }
        // The curves are dense: markers on every 10th sample tell them apart.
        s.marker_every = 10;
        fig.series.push(s);
    }
    fig
}

fn order_figure(r: &NewmarkReport, which: usize, damped: bool) -> Figure {
    let label = if which == 0 { "x" } else { "v" };
    let errs = |s: &Scheme| -> (Vec<f64>, Vec<Option<f64>>) {
        match (which, damped) {
            (0, true) => (s.dts.clone(), s.errors_x.clone()),
            (_, true) => (s.dts.clone(), s.errors_v.clone()),
            (0, false) => (s.dts_undamped.clone(), s.errors_x_undamped.clone()),
            _ => (s.dts_undamped.clone(), s.errors_v_undamped.clone()),
        }
    };
    let all: Vec<f64> = r
        .schemes
        .iter()
        .flat_map(|s| errs(s).1.into_iter().flatten())
        .filter(|e| *e < 1e3 && *e > 0.0)
        .collect();
    let mut fig = Figure::new(
        format!(
            "error in {label} at t = 10, ω = 2, {}",
            if damped { "ζ = 0.1" } else { "undamped" }
        ),
        Axis::log_fit("Δt", r.schemes.iter().flat_map(|s| errs(s).0)),
        Axis::log_fit(
            format!("|{label} − {label}_exact|"),
            all.into_iter().chain([1e-12]),
        ),
    );
    for (i, s) in r.schemes.iter().enumerate() {
        let fitted = match (which, damped) {
            (0, true) => s.order_x,
            (_, true) => s.order_v,
            (0, false) => s.order_x_undamped,
            _ => s.order_v_undamped,
        };
        let mut ser = Series::method(i, false, format!("{}: {}", s.id, opt(fitted, 2)));
        let (h, e) = errs(s);
        for (h, e) in h.iter().zip(e) {
            match e {
                Some(e) if e > 0.0 => ser.points.push((*h, e)),
                Some(_) => ser.gap(),
                None => ser.fail(*h),
            }
        }
        fig.series.push(ser);
    }
    fig
}

/// Write figures, `newmark.json`, `newmark/curves.json` and the README section.
pub fn write(r: &NewmarkReport, cfg: &Config, w: &mut Writer) -> Result<Vec<Section>, StudyError> {
    w.json("newmark.json", Kind::Report, r)?;
    let mut rho = Vec::new();
    let mut pd = Vec::new();
    for z in ZETAS {
        let mut f = curve_figure(
            r,
            z,
            "spectral radius ρ(A)",
            // Log scale: unstable branches grow like Ω² and dissipative ones
            // fall to ρ∞, both visible beside the ρ = 1 of the others.
            Axis::log("ρ(A)", 0.5, 1e2),
            |a| Some(a.spectral_radius).filter(|v| *v > 0.0),
        );
        f.series
            .push(Series::line("ρ = 1", BLACK_RGB, vec![(1e-2, 1.0), (1e2, 1.0)]).dashed());
        rho.push(f);
        pd.push(curve_figure(
            r,
            z,
            "relative period error |T̄/T − 1|",
            Axis::log("|T̄/T − 1|", 1e-8, 10.0),
            |a| a.relative_period_error.map(f64::abs).filter(|v| *v > 0.0),
        ));
        pd.push(curve_figure(
            r,
            z,
            "algorithmic damping ξ̄ − ζ/√(1−ζ²)",
            Axis::lin("ξ̄ − ζ/√(1−ζ²)", -0.3, 0.6),
            |a| a.algorithmic_damping,
        ));
    }
    w.page(
        &Page::grid(rho, 2, (860, 560)),
        "newmark",
        "spectral_radius",
    )?;
    w.page(
        &Page::grid(pd, 2, (860, 560)),
        "newmark",
        "period_and_damping",
    )?;
    w.page(&alpha_page()?, "newmark", "generalized_alpha_rho")?;
    let ord = vec![
        order_figure(r, 0, true),
        order_figure(r, 1, true),
        order_figure(r, 0, false),
        order_figure(r, 1, false),
    ];
    w.page(&Page::grid(ord, 2, (860, 620)), "newmark", "orders")?;

    // γ sweep: fitted orders against γ, theory as a step.
    let mut g = Figure::new(
        "Newmark(β = (γ + ½)²/4, γ): fitted order against γ, ζ = 0.1",
        Axis::lin("γ", 0.25, 1.05),
        Axis::lin("fitted order", 0.0, 2.5),
    );
    let theory_pts: Vec<(f64, f64)> = r
        .gamma_sweep
        .iter()
        .map(|p| (p.gamma, p.theory as f64))
        .collect();
    let mut th = Series::line("theory: 2 iff γ = ½, else 1", BLACK_RGB, theory_pts).dashed();
    th.marker = Marker::Ring;
    g.series.push(th);
    let mut sx = Series::indexed(0, "order in x", vec![]).markers_only();
    let mut sv = Series::indexed(1, "order in v", vec![]).markers_only();
    for p in &r.gamma_sweep {
        if let Some(o) = p.order_x {
            sx.points.push((p.gamma, o));
        }
        if let Some(o) = p.order_v {
            sv.points.push((p.gamma, o));
        }
    }
    g.series.extend([sx, sv]);
    g.legend = Legend::Outside;
    w.page(
        &Page::grid(vec![g], 1, (1000, 520)),
        "newmark",
        "gamma_sweep",
    )?;

    let mut b = String::new();
    let _ = writeln!(
        b,
        "**What was run.** Every scheme of the mechanical catalog on the model oscillator \
         x'' = −ω²x − 2ζωx' (slide *Spring Force (with damping)*). Newmark's equations \
         (slide *Newmark Methods*):\n\n\
         xⁿ⁺¹ = xⁿ + Δt vⁿ + Δt²/2 [(1 − 2β)aⁿ + 2βaⁿ⁺¹],  vⁿ⁺¹ = vⁿ + Δt [(1 − γ)aⁿ + γaⁿ⁺¹];\n\n\
         second order iff γ = ½, the trapezoidal rule for β = ¼, the constant-acceleration \
         equations for β = γ = 0. Linear stability theory: unconditionally stable iff \
         2β ≥ γ ≥ ½, stable for Ω = ωΔt < 1/√(γ/2 − β) if γ ≥ ½ and 2β < γ, unstable at every \
         Ω > 0 if γ < ½. One step on the oscillator is a 2×2 amplification matrix A(Ω, ζ); its \
         eigenvalues ρe^(±iθ) give the spectral radius ρ, the period error \
         T̄/T − 1 = Ω√(1 − ζ²)/θ − 1 and the numerical damping ξ̄ = −ln ρ/θ. The critical Ω is \
         computed three ways: from the eigenvalues of A, by stepping x'' = −x {} steps and \
         detecting growth of ‖(x, v)‖ (the maximum over the last quarter of the run more than \
         twice that over the second quarter), and from theory (the formula above; for symplectic \
         Euler tr A = 2 − Ω² gives 2; the lecture's scheme is velocity Verlet without damping, 2; \
         Yoshida-4 from the trace of its seven drift and kick matrices). Orders come from least \
         squares over the errors in [{:e}, {:e}] at t = 10 on ω = 2 against the exact solution, \
         with damping (ζ = 0.1: `order_x`, `order_v`) and without (`order_x_undamped`, \
         `order_v_undamped`).\n",
        Options::new(cfg.quick).steps,
        WINDOW.0,
        WINDOW.1
    );
    let _ = writeln!(
        b,
        "| scheme | β | γ | stability theory | critical Ω theory | from A | by stepping | at ζ = 0.1 | order x | order v | order x (ζ = 0) | order v (ζ = 0) | claimed |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    let crit = |v: Option<f64>| match v {
        Some(0.0) => "0 (unstable)".to_string(),
        Some(x) => format!("{x:.6}"),
        None => "∞ (stable)".into(),
    };
    for s in &r.schemes {
        let th = match s.stability_theory {
            StabilityTheory::Conditional => {
                format!("{:.6}", s.critical_omega_dt_theory.unwrap_or(f64::NAN))
            }
            StabilityTheory::Unconditional => "∞ (unconditional)".into(),
            StabilityTheory::Unstable => "0 (unstable at every Ω)".into(),
            StabilityTheory::Unknown => "unknown".into(),
        };
        let _ = writeln!(
            b,
            "| `{}` | {} | {} | {:?} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            s.id,
            opt(s.beta, 4),
            opt(s.gamma, 4),
            s.stability_theory,
            th,
            crit(s.critical_omega_dt),
            crit(s.critical_omega_dt_stepped),
            crit(s.critical_omega_dt_damped),
            opt(s.order_x, 2),
            opt(s.order_v, 2),
            opt(s.order_x_undamped, 2),
            opt(s.order_v_undamped, 2),
            s.expected_order
        );
    }
    let _ = writeln!(
        b,
        "\nIn the measured columns \"∞ (stable)\" means no instability up to Ω = 10³ and \"0 \
         (unstable)\" unstable at the smallest Ω sampled; in the order columns \"—\" means fewer \
         than five errors in the fit window (the constant-acceleration equations grow on the \
         undamped spring, so their errors never get that small). Stepping cannot see an instability \
         slower than its detection threshold: the constant-acceleration equations have \
         det A = 1 + Ω²/2, so the norm grows by (1 + Ω²/2)^(N/4) between the second and the last \
         quarter of N steps, which exceeds 2 only for Ω > √(8 ln 2 / N) ≈ {:.4} at N = {}: that, \
         not a stability limit, is their stepped value. The lecture's scheme (`lecture_newmark`) \
         is second order without damping — the acceleration does not depend on v, and steps \
         1, 3, 4 are velocity Verlet — and first order with damping, because step 1 evaluates \
         the damping force at (xₙ, vₙ₊½).\n\n\
         ![spectral radius](newmark/spectral_radius.png)\n\n\
         **Take away:** the explicit γ = ½ members keep ρ = 1 (no damping) until their critical Ω and then \
         leave the unit circle abruptly (the constant-acceleration equations, γ = 0, have ρ > 1 at \
         every Ω on the undamped spring); the average-acceleration (trapezoidal) scheme keeps \
         ρ = 1 for every Ω, and γ > ½ pulls ρ below 1 at large Ω — damping of the unresolved \
         high frequencies bought with first-order accuracy.\n\n\
         ![period error and damping](newmark/period_and_damping.png)\n\n\
         **Take away:** the period error grows like Ω² for second-order schemes (Ω⁴ for \
         Fox–Goodwin's and Yoshida's), so resolving a vibration to 1 % needs roughly Ω < 0.3; \
         with γ = ½ the undamped algorithmic damping is zero, and with damping present the \
         schemes reproduce the physical ξ to O(Ω²).\n\n\
         ![orders](newmark/orders.png)\n",
        (8.0 * std::f64::consts::LN_2 / Options::new(cfg.quick).steps as f64).sqrt(),
        Options::new(cfg.quick).steps
    );
    alpha_section(r, &mut b);
    let _ = writeln!(
        b,
        "### Second order if and only if γ = ½\n\n![gamma sweep](newmark/gamma_sweep.png)\n\n\
         Newmark(β, γ) with β = (γ + ½)²/4 (the unconditionally stable member for each γ ≥ ½) on \
         the damped oscillator, orders fitted as above:\n\n| γ | β | order x | order v | theory |\n|---|---|---|---|---|"
    );
    for p in &r.gamma_sweep {
        let _ = writeln!(
            b,
            "| {} | {:.4} | {} | {} | {} |",
            p.gamma,
            p.beta,
            opt(p.order_x, 3),
            opt(p.order_v, 3),
            p.theory
        );
    }
    if let Some(t) = &r.trapezoid_check {
        let _ = writeln!(
            b,
            "\n### β = ¼ is the trapezoidal rule\n\n`{}` (β = ¼, γ = ½) and the first-order `{}` \
             applied to y = (x, v), y' = (v, −ω²x − 2ζωv), stepped side by side on ω = 2, ζ = 0.1 \
             from (1, 0.7), Δt = {}, {} steps: the largest difference over the run is {:.1e} in x \
             and {:.1e} in v (round-off: on a linear problem they are the same method). The \
             lecture's substitution x^(n+1) = x^n + Δt (v^n + v^(n+1))/2 holds on the Newmark \
             trajectory to {:.1e}.",
            t.newmark,
            t.first_order,
            t.dt,
            t.steps,
            t.max_diff_x,
            t.max_diff_v,
            t.identity_residual
        );
    }
    Ok(vec![Section {
        title: "Newmark and other second-order schemes".into(),
        body: b,
    }])
}
