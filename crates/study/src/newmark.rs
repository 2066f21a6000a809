//! Newmark-family and other second-order schemes on the model oscillator
//! (lecture slides "Newmark Methods" and "A Newmark Method...").
//!
//! Newmark(β, γ):
//! xₙ₊₁ = xₙ + Δt vₙ + Δt²/2 [(1 − 2β)aₙ + 2βaₙ₊₁],
//! vₙ₊₁ = vₙ + Δt [(1 − γ)aₙ + γaₙ₊₁];
//! second order iff γ = ½, unconditionally stable iff 2β ≥ γ ≥ ½, otherwise
//! (γ ≥ ½) stable for Ω = ωΔt < Ω_crit = 1/√(γ/2 − β) (undamped).
//!
//! On x'' = −ω²x − 2ζωx' one step is (xₙ₊₁, vₙ₊₁) = A(Ω, ζ)(xₙ, vₙ). For
//! every scheme of [`ode::mechanical::catalog()`] this study records the
//! spectral radius ρ(A), the relative period error and the algorithmic
//! damping against Ω (from `ode::mechanical::analysis`), the critical Ω
//! from the eigenvalues of A and, independently, by stepping the oscillator
//! hundreds of steps and watching the state grow, and the orders in x and v
//! fitted by least squares on the damped oscillator's exact solution.

use std::fmt::Write as _;

use rayon::prelude::*;
use serde::Serialize;

use crate::fit::{bisect, loglog_slope, logspace};
use crate::plot::{Axis, BLACK_RGB, Figure, Legend, Page, Series, save_page};
use crate::report::{Section, opt};
use crate::{Config, StudyError};
use ode::mechanical::systems::DampedOscillator;
use ode::mechanical::{Amplification, DynMechStepper, MechEntry, analyse, integrate_mechanical};

/// Damping ratios analysed.
pub const ZETAS: [f64; 2] = [0.0, 0.1];

/// Error window of the order fits (as in the convergence study).
pub const WINDOW: (f64, f64) = (1e-10, 1e-3);

/// One scheme's headline numbers (the `newmark.json` contract).
#[derive(Debug, Clone, Serialize)]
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
    /// Theory for the Newmark family: 1/√(γ/2 − β) for γ ≥ ½ > … (`null`
    /// when 2β ≥ γ or outside the family).
    pub critical_omega_dt_theory: Option<f64>,
    /// Critical Ω at ζ = 0.1 from the eigenvalues.
    pub critical_omega_dt_damped: Option<f64>,
    /// Fitted order of the x error on the damped oscillator.
    pub order_x: Option<f64>,
    /// Fitted order of the v error.
    pub order_v: Option<f64>,
    /// The order the scheme claims.
    pub expected_order: u32,
    /// Step sizes of the order study.
    pub dts: Vec<f64>,
    /// |x error| at t₁ per Δt (`null` where the run failed).
    pub errors_x: Vec<Option<f64>>,
    /// |v error| at t₁ per Δt.
    pub errors_v: Vec<Option<f64>>,
}

/// Amplification samples of one scheme at one ζ.
#[derive(Debug, Clone, Serialize)]
pub struct Curve {
    /// Scheme id.
    pub id: String,
    /// ζ.
    pub zeta: f64,
    /// Samples by increasing Ω.
    pub samples: Vec<Amplification>,
}

/// Everything the Newmark study measured.
#[derive(Debug, Clone, Serialize)]
pub struct NewmarkReport {
    /// One entry per scheme.
    pub schemes: Vec<Scheme>,
    /// ρ, period error and damping against Ω (written to `newmark/curves.json`).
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

fn newmark_theory(beta: Option<f64>, gamma: Option<f64>) -> Option<f64> {
    let (b, g) = (beta?, gamma?);
    if g < 0.5 || 2.0 * b >= g {
        return None;
    }
    Some(1.0 / (0.5 * g - b).sqrt())
}

/// Step sizes with the x and v errors at t₁ (`None` where a run failed).
type OrderErrors = (Vec<f64>, Vec<Option<f64>>, Vec<Option<f64>>);

fn order_errors(e: &MechEntry, max_steps: usize) -> Result<OrderErrors, StudyError> {
    let osc = DampedOscillator::new(2.0, 0.1, 1.0);
    let t1 = 10.0;
    // Both x₀ and v₀ non-zero: from v₀ = 0 some schemes super-converge in x
    // (Fox–Goodwin), which would overstate their order.
    let (x0, v0) = (1.0, 0.7);
    let (xe, ve) = osc.exact(t1, x0, v0);
    let mut s = (e.build)(1)?;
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
    Ok((dts, ex, ev))
}

fn fit(dts: &[f64], errs: &[Option<f64>]) -> Option<f64> {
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
            samples: a.samples,
        });
    }
    let mut s = (e.build)(1)?;
    let stepped = stepped_critical(&mut s, opts.steps);
    let (dts, errors_x, errors_v) = order_errors(e, opts.max_steps)?;
    Ok((
        Scheme {
            id: e.id.to_string(),
            beta: e.beta,
            gamma: e.gamma,
            critical_omega_dt: crit[0],
            critical_omega_dt_stepped: stepped,
            critical_omega_dt_theory: newmark_theory(e.beta, e.gamma),
            critical_omega_dt_damped: crit[1],
            order_x: fit(&dts, &errors_x),
            order_v: fit(&dts, &errors_v),
            expected_order: e.order,
            dts,
            errors_x,
            errors_v,
        },
        curves,
    ))
}

/// Run the study over a mechanical catalog (parallel over schemes).
pub fn analyze(
    cat: &[MechEntry],
    opts: &Options,
    progress: bool,
) -> Result<NewmarkReport, StudyError> {
    let pb = crate::progress::bar(progress, cat.len(), "newmark");
    let parts = cat
        .par_iter()
        .map(|e| {
            let r = analyze_scheme(e, opts);
            pb.inc(1);
            r
        })
        .collect::<Result<Vec<_>, _>>()?;
    pb.finish_and_clear();
    let mut schemes = Vec::new();
    let mut curves = Vec::new();
    for (s, c) in parts {
        schemes.push(s);
        curves.extend(c);
    }
    Ok(NewmarkReport { schemes, curves })
}

/// Analyse `cfg.mechanical`.
pub fn run(cfg: &Config) -> Result<NewmarkReport, StudyError> {
    analyze(&cfg.mechanical, &Options::new(cfg.quick), cfg.progress)
}

fn curve_figure(
    r: &NewmarkReport,
    zeta: f64,
    title: &str,
    y: Axis,
    f: impl Fn(&Amplification) -> Option<f64>,
) -> Figure {
    let mut fig = Figure::new(
        format!("{title}, ζ = {zeta}"),
        Axis::log("Ω = ωΔt", 1e-2, 1e2),
        y,
    );
    for (i, c) in r.curves.iter().filter(|c| c.zeta == zeta).enumerate() {
        let pts = c
            .samples
            .iter()
            .filter_map(|a| f(a).map(|v| (a.omega_dt, v)))
            .collect();
        let mut s = Series::indexed(i, c.id.clone(), pts);
        // The curves are dense: markers on every 10th sample tell them apart.
        s.marker_every = 10;
        fig.series.push(s);
    }
    fig
}

/// Write figures, `newmark.json` and the README section.
pub fn write(r: &NewmarkReport, cfg: &Config) -> Result<Section, StudyError> {
    let dir = cfg.out.join("newmark");
    std::fs::create_dir_all(&dir)?;
    std::fs::write(
        cfg.out.join("newmark.json"),
        serde_json::to_string_pretty(r)?,
    )?;
    let mut rho = Vec::new();
    let mut pd = Vec::new();
    for z in ZETAS {
        let mut f = curve_figure(
            r,
            z,
            "spectral radius ρ(A)",
            Axis::lin("ρ(A)", 0.0, 1.6),
            |a| Some(a.spectral_radius),
        );
        f.series
            .push(Series::line("ρ = 1", BLACK_RGB, vec![(1e-2, 1.0), (1e2, 1.0)]).dashed());
        f.legend = Legend::LowerRight;
        rho.push(f);
        let mut p = curve_figure(
            r,
            z,
            "relative period error |T̄/T − 1|",
            Axis::log("|T̄/T − 1|", 1e-8, 10.0),
            |a| a.relative_period_error.map(f64::abs),
        );
        p.legend = Legend::UpperLeft;
        pd.push(p);
        let mut d = curve_figure(
            r,
            z,
            "algorithmic damping ξ̄ − ζ/√(1−ζ²)",
            Axis::lin("ξ̄ − ζ/√(1−ζ²)", -0.3, 0.6),
            |a| a.algorithmic_damping,
        );
        d.legend = Legend::UpperLeft;
        pd.push(d);
    }
    save_page(&Page::grid(rho, 2, (760, 560)), &dir, "spectral_radius")?;
    save_page(&Page::grid(pd, 2, (760, 560)), &dir, "period_and_damping")?;

    let mut ord = Vec::new();
    for (which, label) in [(0, "x"), (1, "v")] {
        let errs = |s: &Scheme| {
            if which == 0 {
                s.errors_x.clone()
            } else {
                s.errors_v.clone()
            }
        };
        let all = r
            .schemes
            .iter()
            .flat_map(|s| errs(s).into_iter().flatten())
            .filter(|e| *e < 1e3);
        let mut fig = Figure::new(
            format!("error in {label} at t = 10, damped oscillator ω = 2, ζ = 0.1"),
            Axis::log_fit("Δt", r.schemes.iter().flat_map(|s| s.dts.clone())),
            Axis::log_fit(format!("|{label} − {label}_exact|"), all.chain([1e-12])),
        );
        for (i, s) in r.schemes.iter().enumerate() {
            let fitted = if which == 0 { s.order_x } else { s.order_v };
            let mut ser = Series::indexed(i, format!("{}: {}", s.id, opt(fitted, 2)), vec![]);
            for (h, e) in s.dts.iter().zip(errs(s)) {
                match e {
                    Some(e) => ser.points.push((*h, e)),
                    None => ser.failed.push(*h),
                }
            }
            fig.series.push(ser);
        }
        fig.legend = Legend::LowerRight;
        ord.push(fig);
    }
    save_page(&Page::grid(ord, 2, (760, 620)), &dir, "orders")?;

    let mut b = String::new();
    let _ = writeln!(
        b,
        "**What was run.** Every scheme of the mechanical catalog on the model oscillator \
         x'' = −ω²x − 2ζωx' (slide *Spring Force (with damping)*). Newmark's equations \
         (slide *Newmark Methods*):\n\n\
         xⁿ⁺¹ = xⁿ + Δt vⁿ + Δt²/2 [(1 − 2β)aⁿ + 2βaⁿ⁺¹],  vⁿ⁺¹ = vⁿ + Δt [(1 − γ)aⁿ + γaⁿ⁺¹];\n\n\
         second order iff γ = ½, the trapezoidal rule for β = ¼, the constant-acceleration \
         equations for β = γ = 0. Linear stability theory: unconditionally stable iff \
         2β ≥ γ ≥ ½, otherwise stable for Ω = ωΔt < 1/√(γ/2 − β). One step on the oscillator \
         is a 2×2 amplification matrix A(Ω, ζ); its eigenvalues ρe^(±iθ) give the spectral \
         radius ρ, the period error T̄/T − 1 = Ω√(1 − ζ²)/θ − 1 and the numerical damping \
         ξ̄ = −ln ρ/θ. The critical Ω is computed from the eigenvalues of A and measured \
         independently by stepping x'' = −x {} steps and detecting growth of ‖(x, v)‖ \
         (the maximum of ‖(x, v)‖ over the last quarter of the run more than twice that over the second quarter; a stable scheme's norm oscillates but does not grow). Orders come from least squares over \
         the errors in [{:e}, {:e}] at t = 10 on ω = 2, ζ = 0.1 against the exact solution.\n",
        Options::new(cfg.quick).steps,
        WINDOW.0,
        WINDOW.1
    );
    let _ = writeln!(
        b,
        "| scheme | β | γ | critical Ω theory | from A | by stepping | at ζ = 0.1 | order x | order v | claimed |\n\
         |---|---|---|---|---|---|---|---|---|---|"
    );
    for s in &r.schemes {
        let _ = writeln!(
            b,
            "| `{}` | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            s.id,
            opt(s.beta, 4),
            opt(s.gamma, 4),
            opt(s.critical_omega_dt_theory, 6),
            opt(s.critical_omega_dt, 6),
            opt(s.critical_omega_dt_stepped, 6),
            opt(s.critical_omega_dt_damped, 6),
            opt(s.order_x, 2),
            opt(s.order_v, 2),
            s.expected_order
        );
    }
    let _ = writeln!(
        b,
        "\n\"—\" in a critical-Ω column: no instability up to Ω = 10³ (unconditionally stable); \
         0: unstable at every Ω (the constant-acceleration equations on an undamped spring). \
         Stepping cannot see an instability slower than its detection threshold: the \
         constant-acceleration equations have det A = 1 + Ω²/2, so the norm grows by \
         (1 + Ω²/2)^(N/4) between the second and the last quarter of N steps, which exceeds 2 \
         only for Ω > √(8 ln 2 / N) ≈ {:.4} at N = {}: that, not a stability limit, is their \
         stepped value. \
         Theory for the presets: central difference 2, linear acceleration √12 ≈ 3.4641, \
         Fox–Goodwin √6 ≈ 2.4495, symplectic Euler 2.\n\n\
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
         ![orders](newmark/orders.png)\n\n\
         **Take away:** x and v converge at the claimed order; the lecture's half-step scheme is \
         first order once the force depends on v (here the damping term), as its catalog entry \
         states.",
        (8.0 * std::f64::consts::LN_2 / Options::new(cfg.quick).steps as f64).sqrt(),
        Options::new(cfg.quick).steps
    );
    Ok(Section {
        title: "Newmark and other second-order schemes".into(),
        body: b,
    })
}
