//! The shipped scenes as course material: one quantitative check of each
//! against the lecture's formula (slides "Gravity", "Collision Response",
//! "Friction", "Magnetism").
//!
//! - bouncing ball: apex heights c_R^(2k)(h₀ − r) + r (the centre of a ball
//!   of radius r dropped from h₀ loses the factor c_R² of its height above
//!   the contact point per bounce);
//! - a block on a rough incline just below and just above tan θ = μ_s:
//!   at rest below, sliding with a = g(sin θ − μ_k cos θ) above;
//! - a block sliding to a stop on a rough floor: distance v₀²/(2μ_k g);
//! - two balls colliding obliquely: momentum before and after, and the
//!   restitution measured along the contact normal,
//!   c_R = −(v_b − v_a)·N/((u_b − u_a)·N);
//! - the two-body monopole force against μq₁q₂/(4πr²) with the μ and the
//!   softening ε of `magnets.json`.
//!
//! A check that fails is kept and reported as failing with its numbers;
//! where the failure is a known defect of the particle code rather than of
//! the formula, `known_issue` says so.

use serde::{Deserialize, Serialize};

use crate::StudyError;
use particles::{Force, Magnets, Particles, Scene};

/// One row of a check: a measured value against the formula.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CheckRow {
    /// What the row is (e.g. "bounce 3").
    pub label: String,
    /// Measured.
    pub measured: f64,
    /// From the formula.
    pub expected: f64,
    /// |measured − expected|, absolute or relative as the check says.
    pub error: f64,
    /// The tolerance of this row (same kind as `error`); `null` for a row
    /// shown for comparison only.
    pub tolerance: Option<f64>,
    /// Within the tolerance.
    pub passed: bool,
}

/// A scene checked against a closed form.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Check {
    /// Stable id (`bouncing_ball_apex`, …).
    pub id: String,
    /// Title.
    pub title: String,
    /// The formula, in words.
    pub formula: String,
    /// Integrator and Δt.
    pub integrator: String,
    /// Step size (s).
    pub dt: f64,
    /// Rows.
    pub rows: Vec<CheckRow>,
    /// Tolerance of `error`, with its kind (`relative` or `absolute [unit]`).
    pub tolerance: f64,
    /// What `error` and `tolerance` measure.
    pub tolerance_kind: String,
    /// Every row passed.
    pub passed: bool,
    /// Why a failing check fails when the cause is a known defect of the
    /// particle code (the formula is right; the check will pass once it is
    /// fixed).
    pub known_issue: Option<String>,
    /// (label, points) of a figure of the run.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
}

fn perr(name: &str) -> impl Fn(particles::ParticleError) -> StudyError + '_ {
    move |e| StudyError::Scene(format!("{name}: {e}"))
}

fn finish(mut c: Check) -> Check {
    c.passed = c.rows.iter().all(|r| r.passed);
    // Figures need no more than ~400 points per series.
    for (_, pts) in &mut c.series {
        let every = pts.len().div_ceil(400).max(1);
        if every > 1 {
            let last = pts.last().copied();
            *pts = pts.iter().step_by(every).copied().collect();
            if let (Some(l), Some(p)) = (last, pts.last())
                && *p != l
            {
                pts.push(l);
            }
        }
    }
    c
}

fn row(
    label: impl Into<String>,
    measured: f64,
    expected: f64,
    tol: f64,
    relative: bool,
) -> CheckRow {
    let error = if relative {
        (measured - expected).abs() / expected.abs().max(1e-300)
    } else {
        (measured - expected).abs()
    };
    CheckRow {
        label: label.into(),
        measured,
        expected,
        error,
        tolerance: Some(tol),
        passed: error <= tol,
    }
}

/// Apex heights of the shipped bouncing ball against c_R^(2k)(h₀ − r) + r.
pub fn bouncing_ball(scene_dir: &std::path::Path) -> Result<Check, StudyError> {
    let path = scene_dir.join("bouncing_ball.json");
    let name = path.display().to_string();
    let scene = Scene::load(&path).map_err(perr(&name))?;
    let spec = &scene.spec;
    let h0 = spec.particles[0].position.map_or(1.0, |p| p[1]);
    let r = spec.particles[0].radius.unwrap_or(0.0);
    let c_r = spec.colliders[0].restitution;
    let mut sim = scene.simulation().map_err(perr(&name))?;
    let steps = (spec.t_end / spec.dt).round() as usize;
    let mut traj = vec![(0.0, sim.x()[1])];
    let mut apexes = Vec::new();
    let (mut rising, mut top) = (false, f64::NEG_INFINITY);
    for _ in 0..steps {
        sim.step().map_err(perr(&name))?;
        let (y, vy) = (sim.x()[1], sim.v()[1]);
        traj.push((sim.t(), y));
        if vy > 0.0 {
            rising = true;
            top = top.max(y);
        } else if rising {
            apexes.push(top.max(y));
            rising = false;
            top = f64::NEG_INFINITY;
        }
    }
    // The contact is resolved after the step that crossed the floor: the
    // ball has penetrated by up to vₖΔt (vₖ its impact speed) and is moved
    // back to the surface, which raises the next apex by that much; the
    // excess decays by c_R² per later bounce. So the apex k may exceed the
    // formula by at most Σ_{j≤k} c_R^(2(k−j)) v_j Δt — the O(Δt) bound of
    // the lecture's "move it to the surface" response — and never fall short
    // of it by more than rounding.
    let g = crate::scenes::gravity_norm(&spec.forces);
    let formula = |k: i32| c_r.powi(2 * k) * (h0 - r) + r;
    let mut rows = Vec::new();
    let mut bound = 0.0;
    for (k, &a) in apexes.iter().enumerate().take(6) {
        let k1 = k as i32 + 1;
        let v_impact = (2.0 * g * (formula(k1 - 1) - r)).sqrt();
        bound = c_r * c_r * bound + v_impact * spec.dt;
        let e = formula(k1);
        let mut rw = row(format!("apex {k1} − r [m]"), a - r, e - r, bound, false);
        // The projection only ever raises the ball.
        rw.passed = rw.passed && a - e >= -1e-9;
        rows.push(rw);
    }
    let tol = bound;
    Ok(finish(Check {
        id: "bouncing_ball_apex".into(),
        title: "Bouncing ball: apex heights".into(),
        formula: format!(
            "apex k = c_R^(2k)(h₀ − r) + r with c_R = {c_r}, h₀ = {h0} m, r = {r} m (compared: \
             height of the centre above its resting height r; the radius matters: c_R^(2k)h₀ \
             alone, as the scene file's description has it, is off by (1 − c_R^(2k))r)"
        ),
        integrator: spec.integrator.clone(),
        dt: spec.dt,
        rows,
        tolerance: tol,
        tolerance_kind: "absolute [m]: per bounce Σ c_R^(2(k−j)) v_j Δt, the penetration the \
                         response projects away (the last row's bound shown)"
            .into(),
        passed: false,
        known_issue: None,
        series: vec![("centre height y(t)".into(), traj)],
    }))
}

/// A scene of one particle from JSON (the checks' small experiments).
fn scene(json: &str, what: &str) -> Result<Scene, StudyError> {
    Scene::from_json(json).map_err(|e| StudyError::Scene(format!("{what}: {e}")))
}

/// A block (a particle of radius 0.05) released at rest on a plane
/// inclined at `theta` with friction μ_s, μ_k and restitution `c_r`; its
/// displacement down the slope after `t_end`.
/// Distance down the slope at the end, its time series, integrator, Δt.
type InclineRun = (f64, Vec<(f64, f64)>, String, f64);

fn incline_run(
    theta: f64,
    mu_s: f64,
    mu_k: f64,
    c_r: f64,
    t_end: f64,
) -> Result<InclineRun, StudyError> {
    let (s, c) = theta.sin_cos();
    let r = 0.05;
    let json = format!(
        r#"{{ "name": "incline", "integrator": "lecture_newmark", "dt": 0.001, "t_end": {t_end},
            "particles": [ {{ "position": [{px}, {py}, 0.0], "mass": 1.0, "radius": {r} }} ],
            "forces": {{ "gravity": [0.0, -9.81, 0.0] }},
            "colliders": [ {{ "shape": {{ "plane": {{ "point": [0, 0, 0], "normal": [{nx}, {ny}, 0] }} }},
                             "restitution": {c_r}, "static_friction": {mu_s}, "kinetic_friction": {mu_k} }} ] }}"#,
        px = -s * r,
        py = c * r,
        nx = -s,
        ny = c,
    );
    let sc = scene(&json, "incline")?;
    let x0 = [
        sc.spec.particles[0].position.unwrap_or([0.0; 3])[0],
        sc.spec.particles[0].position.unwrap_or([0.0; 3])[1],
    ];
    let mut sim = sc.simulation().map_err(perr("incline"))?;
    let steps = (t_end / sc.spec.dt).round() as usize;
    // Down the slope: −(cos θ, sin θ).
    let down = |x: &[f64]| -((x[0] - x0[0]) * c + (x[1] - x0[1]) * s);
    let mut traj = vec![(0.0, 0.0)];
    for _ in 0..steps {
        sim.step().map_err(perr("incline"))?;
        traj.push((sim.t(), down(sim.x())));
    }
    Ok((down(sim.x()), traj, sc.spec.integrator.clone(), sc.spec.dt))
}

/// Just below and just above tan θ = μ_s, with c_R = 0 and c_R = 0.5.
pub fn incline() -> Result<Check, StudyError> {
    let (mu_s, mu_k, g, t) = (0.5f64, 0.4f64, 9.81, 1.0);
    let crit = mu_s.atan();
    let delta = 2f64.to_radians();
    let mut rows = Vec::new();
    let mut series = Vec::new();
    let (mut integrator, mut dt) = (String::new(), 0.0);
    let abs_tol: f64 = 1e-3;
    for c_r in [0.0, 0.5] {
        for (label, theta) in [("below", crit - delta), ("above", crit + delta)] {
            let (d, traj, id, h) = incline_run(theta, mu_s, mu_k, c_r, t)?;
            (integrator, dt) = (id, h);
            let expected = if label == "below" {
                0.0
            } else {
                0.5 * g * (theta.sin() - mu_k * theta.cos()) * t * t
            };
            rows.push(row(
                format!(
                    "θ = {:.2}° ({label} atan μ_s = {:.2}°), c_R = {c_r}: distance down the slope after {t} s [m]",
                    theta.to_degrees(),
                    crit.to_degrees()
                ),
                d,
                expected,
                abs_tol.max(0.02 * expected.abs()),
                false,
            ));
            series.push((format!("θ = {:.1}°, c_R = {c_r}", theta.to_degrees()), traj));
        }
    }
    let mut c = finish(Check {
        id: "incline_static_friction".into(),
        title: "Block on a rough incline around tan θ = μ_s".into(),
        formula: format!(
            "at rest for tan θ ≤ μ_s = {mu_s}; above, s(t) = ½ g (sin θ − μ_k cos θ) t² with \
             μ_k = {mu_k}, g = {g} m/s² (tolerance: 1 mm or 2 % of s)"
        ),
        integrator,
        dt,
        rows,
        tolerance: abs_tol,
        tolerance_kind: "absolute [m] (or 2 % of the expected distance)".into(),
        passed: false,
        known_issue: None,
        series,
    });
    let failing_with_bounce = c
        .rows
        .iter()
        .any(|r| !r.passed && r.label.contains("c_R = 0.5"));
    let failing_without = c
        .rows
        .iter()
        .any(|r| !r.passed && r.label.contains("c_R = 0:"));
    if failing_with_bounce && !failing_without {
        c.known_issue = Some(
            "fails only with restitution > 0: static friction with c_R > 0 is broken in the \
             particle code on main (resting contact jitters, so the block hops instead of \
             resting); the closed form holds for c_R = 0 and will be re-checked after the \
             particles fix"
                .into(),
        );
    }
    Ok(c)
}

/// A block sliding to a stop: distance v₀²/(2μ_k g).
pub fn sliding_stop() -> Result<Check, StudyError> {
    let (v0, mu_s, mu_k, g) = (2.0f64, 0.4f64, 0.3f64, 9.81f64);
    let r = 0.05;
    let json = format!(
        r#"{{ "name": "slide", "integrator": "lecture_newmark", "dt": 0.001, "t_end": 1.5,
            "particles": [ {{ "position": [0.0, {r}, 0.0], "velocity": [{v0}, 0.0, 0.0], "mass": 1.0, "radius": {r} }} ],
            "forces": {{ "gravity": [0.0, -{g}, 0.0] }},
            "colliders": [ {{ "shape": {{ "plane": {{ "point": [0, 0, 0], "normal": [0, 1, 0] }} }},
                             "restitution": 0.0, "static_friction": {mu_s}, "kinetic_friction": {mu_k} }} ] }}"#
    );
    let sc = scene(&json, "sliding stop")?;
    let mut sim = sc.simulation().map_err(perr("sliding stop"))?;
    let steps = (sc.spec.t_end / sc.spec.dt).round() as usize;
    let mut traj = vec![(0.0, 0.0)];
    let mut t_stop = None;
    for _ in 0..steps {
        sim.step().map_err(perr("sliding stop"))?;
        traj.push((sim.t(), sim.x()[0]));
        if t_stop.is_none() && sim.v()[0].abs() < 1e-12 {
            t_stop = Some(sim.t());
        }
    }
    let d = sim.x()[0];
    let expected = v0 * v0 / (2.0 * mu_k * g);
    let mut rows = vec![row("stopping distance [m]", d, expected, 0.01, true)];
    let t_exact = v0 / (mu_k * g);
    rows.push(match t_stop {
        Some(t) => row("stopping time [s]", t, t_exact, 0.01, true),
        None => CheckRow {
            passed: false,
            ..row(
                "did not stop within the run [s]",
                sc.spec.t_end,
                t_exact,
                0.01,
                true,
            )
        },
    });
    Ok(finish(Check {
        id: "sliding_stop".into(),
        title: "Block sliding to a stop on a rough floor".into(),
        formula: format!(
            "distance v₀²/(2μ_k g), time v₀/(μ_k g) with v₀ = {v0} m/s, μ_k = {mu_k}, μ_s = {mu_s}, \
             g = {g} m/s²"
        ),
        integrator: sc.spec.integrator.clone(),
        dt: sc.spec.dt,
        rows,
        tolerance: 0.01,
        tolerance_kind: "relative".into(),
        passed: false,
        known_issue: None,
        series: vec![("x(t) [m]".into(), traj)],
    }))
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Two balls colliding obliquely: momentum and the restitution along N.
pub fn two_balls() -> Result<Check, StudyError> {
    let (ma, mb, c_r) = (1.0, 3.0, 0.9);
    let json = format!(
        r#"{{ "name": "two_balls", "integrator": "symplectic_euler", "dt": 0.001, "t_end": 1.0,
            "particles": [
              {{ "position": [-0.5, 0.06, 0.0], "velocity": [2.0, 0.0, 0.0], "mass": {ma}, "radius": 0.1 }},
              {{ "position": [0.5, -0.06, 0.0], "velocity": [-1.0, 0.0, 0.0], "mass": {mb}, "radius": 0.1 }} ],
            "ball_contacts": {{ "restitution": {c_r} }} }}"#
    );
    let sc = scene(&json, "two balls")?;
    let mut sim = sc.simulation().map_err(perr("two balls"))?;
    let get = |x: &[f64], i: usize| [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
    let (ua, ub) = (get(sim.v(), 0), get(sim.v(), 1));
    let mom = |a: [f64; 3], b: [f64; 3]| {
        [
            ma * a[0] + mb * b[0],
            ma * a[1] + mb * b[1],
            ma * a[2] + mb * b[2],
        ]
    };
    let p0 = mom(ua, ub);
    let mut normal = None;
    let mut traj = vec![];
    let steps = (sc.spec.t_end / sc.spec.dt).round() as usize;
    for _ in 0..steps {
        sim.step().map_err(perr("two balls"))?;
        let (va, xa, xb) = (get(sim.v(), 0), get(sim.x(), 0), get(sim.x(), 1));
        traj.push((xa[0], xa[1]));
        if normal.is_none() && va != ua {
            let d = [xa[0] - xb[0], xa[1] - xb[1], xa[2] - xb[2]];
            let l = dot(d, d).sqrt();
            normal = Some([d[0] / l, d[1] / l, d[2] / l]);
        }
    }
    let (va, vb) = (get(sim.v(), 0), get(sim.v(), 1));
    let p1 = mom(va, vb);
    let n = normal.ok_or_else(|| StudyError::Scene("two balls: they never collided".into()))?;
    let rel_n = |a: [f64; 3], b: [f64; 3]| dot([b[0] - a[0], b[1] - a[1], b[2] - a[2]], n);
    let measured_cr = -rel_n(va, vb) / rel_n(ua, ub);
    // The lecture's v_a along N from the 1-D formulas.
    let (uan, ubn) = (dot(ua, n), dot(ub, n));
    let van = (ma * uan + mb * ubn - mb * c_r * (uan - ubn)) / (ma + mb);
    let tangential = |v: [f64; 3], u: [f64; 3]| {
        let dv = [v[0] - u[0], v[1] - u[1], v[2] - u[2]];
        let along = dot(dv, n);
        (dot(dv, dv) - along * along).max(0.0).sqrt()
    };
    let pscale = dot(p0, p0).sqrt().max(1.0);
    let dp = ((p1[0] - p0[0]).powi(2) + (p1[1] - p0[1]).powi(2) + (p1[2] - p0[2]).powi(2)).sqrt();
    let tol = 1e-12;
    let rows = vec![
        row(
            "|momentum after − before| / |momentum|",
            dp / pscale,
            0.0,
            tol,
            false,
        ),
        row(
            "restitution −(v_b − v_a)·N / (u_b − u_a)·N",
            measured_cr,
            c_r,
            tol,
            true,
        ),
        row(
            "v_a·N against (m_a u_a + m_b u_b − m_b c_R(u_a − u_b))/(m_a + m_b)",
            dot(va, n),
            van,
            tol,
            true,
        ),
        row(
            "tangential velocity change of ball a (m/s)",
            tangential(va, ua),
            0.0,
            tol,
            false,
        ),
    ];
    Ok(finish(Check {
        id: "two_ball_collision".into(),
        title: "Two balls colliding obliquely".into(),
        formula: format!(
            "momentum m_a u_a + m_b u_b = m_a v_a + m_b v_b, c_R = −(v_b − v_a)·N/((u_b − u_a)·N) \
             along the contact normal N; m_a = {ma} kg, m_b = {mb} kg, c_R = {c_r}, offset impact \
             (|N_y| = {:.3})",
            n[1].abs()
        ),
        integrator: sc.spec.integrator.clone(),
        dt: sc.spec.dt,
        rows,
        tolerance: tol,
        tolerance_kind: "relative (absolute for the zero rows)".into(),
        passed: false,
        known_issue: None,
        series: vec![("ball a path (x, y)".into(), traj)],
    }))
}

/// The two-body monopole force against μq₁q₂/(4πr²), with the μ and ε of
/// the shipped `magnets.json`.
pub fn monopole(scene_dir: &std::path::Path) -> Result<Check, StudyError> {
    let path = scene_dir.join("magnets.json");
    let name = path.display().to_string();
    let sc = Scene::load(&path).map_err(perr(&name))?;
    let spec: particles::force::MagnetSpec = sc
        .spec
        .forces
        .get("magnets")
        .cloned()
        .ok_or_else(|| StudyError::Scene(format!("{name}: no magnets")))
        .and_then(|v| {
            serde_json::from_value(v)
                .map_err(|e| StudyError::Scene(format!("{name}: magnets: {e}")))
        })?;
    let (mu, eps) = (spec.mu, spec.softening);
    let (q1, q2) = (1.0, -2.0);
    let mut rows = Vec::new();
    let mut series = Vec::new();
    let mut bare = Vec::new();
    for r in [0.05, 0.1, 0.2, 0.5, 1.0, 2.0] {
        let mut p = Particles::new();
        let a = p.push_dynamic(1.0, [0.0; 3], [0.0; 3]);
        let b = p.push_dynamic(1.0, [r, 0.0, 0.0], [0.0; 3]);
        p.set_charge(a, q1);
        p.set_charge(b, q2);
        let m = Magnets::new(&p, mu, eps);
        let mut f = [0.0; 6];
        m.accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
        // Unlike charges attract: the force on a points towards b (+x).
        let measured = f[0];
        let softened =
            -mu * q1 * q2 / (4.0 * std::f64::consts::PI) * r / (r * r + eps * eps).powf(1.5);
        let lecture = -mu * q1 * q2 / (4.0 * std::f64::consts::PI * r * r);
        rows.push(row(
            format!("r = {r} m: F_x on q₁ (N), against the softened formula"),
            measured,
            softened,
            1e-12,
            true,
        ));
        rows.push(CheckRow {
            label: format!(
                "r = {r} m: against the lecture's μq₁q₂/(4πr²) (ε²/r² effect, not checked)"
            ),
            measured,
            expected: lecture,
            error: (measured - lecture).abs() / lecture.abs(),
            tolerance: None,
            passed: true,
        });
        series.push((r, measured));
        bare.push((r, lecture));
    }
    Ok(finish(Check {
        id: "monopole_force".into(),
        title: "Two-body monopole force".into(),
        formula: format!(
            "|f| = μq₁q₂/(4πr²) (lecture), with the scene's μ = {mu} and softening ε = {eps} m: \
             F = μq₁q₂/(4π) · r/(r² + ε²)^(3/2); q₁ = {q1}, q₂ = {q2} (unlike: attract)"
        ),
        integrator: "—".into(),
        dt: 0.0,
        rows,
        tolerance: 1e-12,
        tolerance_kind: "relative".into(),
        passed: false,
        known_issue: None,
        series: vec![
            ("measured F_x".into(), series),
            ("μq₁q₂/(4πr²)".into(), bare),
        ],
    }))
}
