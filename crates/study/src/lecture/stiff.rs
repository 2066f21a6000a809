//! Stiff behaviour side by side (slides "Backward Euler vs. Forward Euler"
//! and "Trapezoidal Rule": "B.E. might excessively damp out the solution,
//! whereas F.E. might blow up", "sometimes bad oscillatory behavior if Δt is
//! too big").
//!
//! The problem is a stiff chain of two unit masses, each tied to its wall by
//! a soft spring (k_w = 1 N/m, damper c_w = 0.2 kg/s) and to each other by a
//! stiff, strongly damped spring (k_c = 999.5 N/m, c_c = 44.9 kg/s). Its
//! modes decouple exactly (equal masses, modal damping): the in-phase mode
//! q_s = (x₁ + x₂)/√2 is a slow lightly damped oscillation (ω = 1, ζ = 0.1,
//! λ = −0.1 ± 0.995i) and the anti-phase mode q_f = (x₁ − x₂)/√2 is an
//! overdamped stiff one (λ² + 90λ + 2000 = 0: λ = −40, −50), so the exact
//! solution is a damped cosine plus two decaying exponentials. Every method
//! steps it at ten times forward Euler's stability limit (the limit from
//! the method's own R(z) along the eigenvalues' rays), from x = (1, 0) at
//! rest. In the eigen-coordinates of each mode a Runge–Kutta method
//! multiplies by R(Δtλ) per step exactly, so the per-step factors measured
//! from the trajectory are compared with R and with the exact e^(Δtλ):
//! backward Euler over-damps the slow oscillation (|R| < |e^z|), the
//! trapezoidal rule keeps it but rings in the stiff mode with the sign of
//! R(−∞) = −1, an L-stable method damps both correctly, forward Euler blows
//! up. The lecture's Newmark scheme is implicit in v only: its limit is set
//! by the stiff mode's Ω = ωΔt at that mode's damping.

use num_complex::Complex64;
use serde::{Deserialize, Serialize};

use crate::StudyError;
use ode::mechanical::{MechanicalSystem, systems::DampedOscillator};
use ode::{Catalog, OdeSystem};

/// Wall springs and dampers, coupling spring and damper.
pub const K_W: f64 = 1.0;
/// Wall damper (kg/s).
pub const C_W: f64 = 0.2;
/// Coupling spring (N/m).
pub const K_C: f64 = 999.5;
/// Coupling damper (kg/s).
pub const C_C: f64 = 44.9;
/// Simulated time (s).
pub const T_END: f64 = 20.0;

/// The two-mass chain, as y' = Ay (y = (x₁, x₂, v₁, v₂)) and as a
/// mechanical system.
#[derive(Debug, Clone, Copy, Default)]
pub struct TwoMass;

impl TwoMass {
    fn force(x: &[f64], v: &[f64], f: &mut [f64]) {
        let d = x[0] - x[1];
        let dv = v[0] - v[1];
        f[0] = -K_W * x[0] - C_W * v[0] - K_C * d - C_C * dv;
        f[1] = -K_W * x[1] - C_W * v[1] + K_C * d + C_C * dv;
    }
}

impl OdeSystem for TwoMass {
    fn dim(&self) -> usize {
        4
    }
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[2];
        d[1] = y[3];
        let mut f = [0.0; 2];
        Self::force(&y[..2], &y[2..], &mut f);
        d[2] = f[0];
        d[3] = f[1];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        let (a, b) = (-K_W - K_C, K_C);
        let (c, e) = (-C_W - C_C, C_C);
        // Column-major 4 × 4: columns x₁, x₂, v₁, v₂.
        j.copy_from_slice(&[
            0.0, 0.0, a, b, // ∂/∂x₁
            0.0, 0.0, b, a, // ∂/∂x₂
            1.0, 0.0, c, e, // ∂/∂v₁
            0.0, 1.0, e, c, // ∂/∂v₂
        ]);
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

impl MechanicalSystem for TwoMass {
    fn dof(&self) -> usize {
        2
    }
    fn inv_mass(&self) -> &[f64] {
        &[1.0, 1.0]
    }
    fn force(&self, _t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        Self::force(x, v, f)
    }
    fn linear_in_v(&self) -> bool {
        true
    }
    fn force_dv(&self, _t: f64, _x: &[f64], _v: &[f64], dv: &[f64], out: &mut [f64]) -> bool {
        let d = dv[0] - dv[1];
        out[0] = -C_W * dv[0] - C_C * d;
        out[1] = -C_W * dv[1] + C_C * d;
        true
    }
    fn force_dx(&self, _t: f64, _x: &[f64], _v: &[f64], dx: &[f64], out: &mut [f64]) -> bool {
        let d = dx[0] - dx[1];
        out[0] = -K_W * dx[0] - K_C * d;
        out[1] = -K_W * dx[1] + K_C * d;
        true
    }
}

/// (ω, ζ) of the slow and the fast mode.
pub fn modes() -> [(f64, f64); 2] {
    let (ks, cs) = (K_W, C_W);
    let (kf, cf) = (K_W + 2.0 * K_C, C_W + 2.0 * C_C);
    [
        (ks.sqrt(), cs / (2.0 * ks.sqrt())),
        (kf.sqrt(), cf / (2.0 * kf.sqrt())),
    ]
}

/// Eigenvalues of a mode's block [[0, 1], [−ω², −2ζω]].
fn block_eigs(omega: f64, zeta: f64) -> [Complex64; 2] {
    let disc = Complex64::new(zeta * zeta - 1.0, 0.0).sqrt() * omega;
    [-zeta * omega + disc, -zeta * omega - disc]
}

/// The exact state (x₁, x₂, v₁, v₂) at t from x = (1, 0), v = 0.
pub fn exact(t: f64) -> [f64; 4] {
    let q0 = std::f64::consts::FRAC_1_SQRT_2;
    let [(ws, zs), (wf, zf)] = modes();
    let (qs, vs) = DampedOscillator::new(ws, zs, 1.0).exact(t, q0, 0.0);
    // Overdamped: q = a e^(λ₁t) + b e^(λ₂t), a + b = q₀, λ₁a + λ₂b = 0.
    let [l1, l2] = block_eigs(wf, zf).map(|l| l.re);
    let b = -l1 * q0 / (l2 - l1);
    let a = q0 - b;
    let qf = a * (l1 * t).exp() + b * (l2 * t).exp();
    let vf = a * l1 * (l1 * t).exp() + b * l2 * (l2 * t).exp();
    let s = std::f64::consts::FRAC_1_SQRT_2;
    [s * (qs + qf), s * (qs - qf), s * (vs + vf), s * (vs - vf)]
}

/// Per-step factors of one method in one eigen-coordinate.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Factor {
    /// Eigenvalue λ (re, im).
    pub lambda: (f64, f64),
    /// z = λΔt (re, im).
    pub z: (f64, f64),
    /// Measured w_(n+1)/w_n from the trajectory (median over the steps;
    /// re, im); `null` if the run failed.
    pub measured: Option<(f64, f64)>,
    /// R(z) (re, im); `null` for a method without R.
    pub r: Option<(f64, f64)>,
    /// e^z (re, im).
    pub exact: (f64, f64),
}

/// One method's run.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StiffRun {
    /// Method id.
    pub method: String,
    /// What the lecture says it does (the reason it is in the comparison).
    pub role: String,
    /// (t, x₁, x₁ − x₂) per step, up to a failure or |x| > 10⁶ (empty in
    /// `lecture.json`; plotted in `lecture/stiff.json`).
    pub trajectory: Vec<(f64, f64, f64)>,
    /// Per-step factors: the slow mode's eigenvalue, then the two fast ones
    /// (first-order methods).
    pub factors: Vec<Factor>,
    /// Spectral radius of the scheme's amplification matrix per mode
    /// (slow, fast), for a mechanical scheme.
    pub mode_spectral_radius: Option<(f64, f64)>,
    /// Largest |x₁ − x₁,exact| over the run; `null` if it failed.
    pub max_error: Option<f64>,
    /// Why it stopped early.
    pub failure: Option<String>,
}

/// The comparison.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct StiffComparison {
    /// Forward Euler's Δt limit from its R(z) along the eigenvalues.
    pub dt_limit: f64,
    /// The Δt used: 10 × `dt_limit`.
    pub dt: f64,
    /// Eigenvalues (re, im): slow pair (one of), fast two.
    pub eigenvalues: Vec<(f64, f64)>,
    /// (t, x₁, x₁ − x₂) of the exact solution, finely sampled (empty in
    /// `lecture.json`; plotted in `lecture/stiff.json`).
    pub exact: Vec<(f64, f64, f64)>,
    /// One run per method.
    pub runs: Vec<StiffRun>,
}

fn c2(z: Complex64) -> (f64, f64) {
    (z.re, z.im)
}

/// Eigen-coordinates of the modal state: [slow (complex), fast λ₁, fast λ₂].
fn eigen_coords(y: &[f64]) -> [Complex64; 3] {
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let (qs, qf) = (s * (y[0] + y[1]), s * (y[0] - y[1]));
    let (vs, vf) = (s * (y[2] + y[3]), s * (y[2] - y[3]));
    let [(ws, zs), (wf, zf)] = modes();
    let [m1, m2] = block_eigs(ws, zs);
    let [l1, l2] = block_eigs(wf, zf);
    // (q, q') = w₁(1, μ₁) + w₂(1, μ₂) ⇒ w₁ = (q' − μ₂q)/(μ₁ − μ₂).
    let w = |q: f64, v: f64, a: Complex64, b: Complex64| (v - b * q) / (a - b);
    [w(qs, vs, m1, m2), w(qf, vf, l1, l2), w(qf, vf, l2, l1)]
}

fn median_ratio(r: &mut [Complex64]) -> Option<(f64, f64)> {
    if r.is_empty() {
        return None;
    }
    r.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    Some(c2(r[r.len() / 2]))
}

/// Run the comparison: forward Euler, backward Euler, the trapezoidal rule
/// (the lecture's methods), the first L-stable method of the catalog of
/// order ≥ 2, and the lecture's Newmark scheme — those of them the
/// catalogs contain.
pub fn compare(
    cat: &Catalog,
    mech: &[ode::mechanical::MechEntry],
) -> Result<StiffComparison, StudyError> {
    let [(ws, zs), (wf, zf)] = modes();
    let slow = block_eigs(ws, zs)[0];
    let fast = block_eigs(wf, zf);
    let eig = [slow, fast[0], fast[1]];
    // Forward Euler's limit from R: the full catalog's, whatever the filter.
    let fe = Catalog::standard().build("forward_euler", 1)?;
    let dt_limit = eig
        .iter()
        .filter_map(|l| crate::stability::ray_boundary(&fe, l / l.norm()).map(|r| r / l.norm()))
        .fold(f64::INFINITY, f64::min);
    let dt = 10.0 * dt_limit;
    let steps = (T_END / dt).round() as usize;
    let l_stable = cat.ids().find(|id| {
        cat.build(id, 1).is_ok_and(|m| {
            m.is_implicit()
                && m.order() >= 2
                && m.stability(Complex64::new(-1e8, 0.0))
                    .is_some_and(|r| r.norm() < 1e-6)
        })
    });
    let mut runs = Vec::new();
    let wanted: Vec<(String, String)> = [
        ("forward_euler", "explicit: blows up beyond its limit"),
        ("backward_euler", "L-stable, first order: over-damps"),
        (
            "trapezoidal",
            "A-stable, R(−∞) = −1: rings in the stiff mode",
        ),
    ]
    .iter()
    .map(|(a, b)| (a.to_string(), b.to_string()))
    .chain(l_stable.map(|id| {
        (
            id.to_string(),
            "L-stable, order ≥ 2: damps the stiff mode".into(),
        )
    }))
    .collect();
    for (id, role) in wanted {
        if !cat.ids().any(|i| i == id) {
            continue;
        }
        let mut st = cat.build(&id, 4)?;
        let m1 = cat.build(&id, 1)?;
        let mut y = [1.0, 0.0, 0.0, 0.0];
        let mut traj = vec![(0.0, y[0], y[0] - y[1])];
        let mut ratios: [Vec<Complex64>; 3] = Default::default();
        let mut failure = None;
        let mut max_err = 0.0f64;
        for k in 0..steps {
            let t = k as f64 * dt;
            let before = eigen_coords(&y);
            if let Err(e) = st.step(&TwoMass, t, dt, &mut y) {
                failure = Some(e.to_string());
                break;
            }
            if y.iter().any(|v| v.abs() > 1e6) {
                failure = Some(format!("|x| > 10⁶ at t = {:.1}", t + dt));
                break;
            }
            let after = eigen_coords(&y);
            // A coordinate that has decayed to rounding level (10⁻⁹ of the
            // state) no longer measures the method, only noise.
            let size = y.iter().fold(0.0f64, |m, v| m.max(v.abs())).max(1e-300);
            for i in 0..3 {
                if before[i].norm() > 1e-9 * size && after[i].norm() > 1e-9 * size {
                    ratios[i].push(after[i] / before[i]);
                }
            }
            let ex = exact(t + dt);
            max_err = max_err.max((y[0] - ex[0]).abs());
            traj.push((t + dt, y[0], y[0] - y[1]));
        }
        let factors = (0..3)
            .map(|i| Factor {
                lambda: c2(eig[i]),
                z: c2(eig[i] * dt),
                measured: if failure.is_some() && ratios[i].is_empty() {
                    None
                } else {
                    median_ratio(&mut ratios[i])
                },
                r: m1.stability(eig[i] * dt).map(c2),
                exact: c2((eig[i] * dt).exp()),
            })
            .collect();
        runs.push(StiffRun {
            method: id,
            role,
            trajectory: traj,
            factors,
            mode_spectral_radius: None,
            max_error: failure.is_none().then_some(max_err),
            failure,
        });
    }
    if let Some(e) = mech.iter().find(|e| e.id == "lecture_newmark") {
        let mut st = (e.build)(2)?;
        let (mut x, mut v) = ([1.0, 0.0], [0.0, 0.0]);
        let mut traj = vec![(0.0, 1.0, 1.0)];
        let mut failure = None;
        let mut max_err = 0.0f64;
        for k in 0..steps {
            let t = k as f64 * dt;
            if let Err(err) = st.step(&TwoMass as &dyn MechanicalSystem, t, dt, &mut x, &mut v) {
                failure = Some(err.to_string());
                break;
            }
            if x.iter().chain(&v).any(|q| q.abs() > 1e6) {
                failure = Some(format!("|x| > 10⁶ at t = {:.1}", t + dt));
                break;
            }
            max_err = max_err.max((x[0] - exact(t + dt)[0]).abs());
            traj.push((t + dt, x[0], x[0] - x[1]));
        }
        let mut probe = (e.build)(1)?;
        let rho = |w: f64, z: f64, p: &mut ode::mechanical::DynMechStepper| {
            ode::mechanical::amplification(p.as_mut(), w * dt, z).map(|a| a.spectral_radius)
        };
        let rs = rho(ws, zs, &mut probe)?;
        let rf = rho(wf, zf, &mut probe)?;
        runs.push(StiffRun {
            method: e.id.to_string(),
            role: "the lecture's scheme: implicit in v, explicit in x".into(),
            trajectory: traj,
            factors: Vec::new(),
            mode_spectral_radius: Some((rs, rf)),
            max_error: failure.is_none().then_some(max_err),
            failure,
        });
    }
    let fine = (0..=400)
        .map(|k| {
            let t = T_END * k as f64 / 400.0;
            let e = exact(t);
            (t, e[0], e[0] - e[1])
        })
        .collect();
    Ok(StiffComparison {
        dt_limit,
        dt,
        eigenvalues: eig.iter().map(|l| c2(*l)).collect(),
        exact: fine,
        runs,
    })
}
