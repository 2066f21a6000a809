//! Cross-crate integration through the `odelab` facade alone: a particle
//! scene from `odelab::particles` runs under a first-order stepper taken from
//! `odelab::ode::Catalog` and under mechanical schemes from
//! `odelab::ode::mechanical::catalog`, each checked against the discrete
//! solution theory predicts; and the `odelab::study` functions pick up a
//! tableau registered in the catalog.
//!
//! The scene: two particles (m_a = 1, m_b = 2) joined by an undamped spring
//! (k = 100, rest length L = 1), stretched to s₀ = 1.2 along x, both thrown
//! upwards at 3 m/s under gravity g = 9.81 along −y. Internal forces cancel,
//! so the centre of mass follows the parabola y = 3t − ½gt² and the momentum
//! is m(3 − gt) along y and 0 along x; the separation u = s − L obeys
//! u'' = −ω²u with ω² = k/μ, μ = m_a m_b/(m_a + m_b) (slide "Spring Force"),
//! and stays along x because both particles see the same vertical motion.
//! The system is affine there, so each method's iterates are its
//! amplification on u'' = −ω²u (Ω = ωΔt) applied n times to (u₀, 0):
//! - RK4 on y' = λy: uₙ = u₀·Re R(iΩ)ⁿ with R(z) = Σ_{k≤4} zᵏ/k!;
//! - central difference (velocity Verlet): uₙ = u₀ cos nθ, cos θ = 1 − Ω²/2;
//! - average acceleration (the trapezoidal rule, a Cayley rotation):
//!   uₙ = u₀ cos nθ, θ = 2 atan(Ω/2), with the energy conserved exactly.

use num_complex::Complex64;
use odelab::ode::mechanical::{FirstOrder, MechanicalSystem, catalog, integrate_mechanical};
use odelab::ode::{Catalog, OdeSystem, Tableau, integrate_fixed};
use odelab::particles::{Gravity, ParticleSystem, Particles, Simulation, Spring, Springs};
use odelab::study::{convergence, stability, work_precision};

const G: f64 = 9.81;
const MA: f64 = 1.0;
const MB: f64 = 2.0;
const K: f64 = 100.0;
const REST: f64 = 1.0;
const S0: f64 = 1.2;
const VY: f64 = 3.0;
const DT: f64 = 1e-3;
const STEPS: usize = 1000;

type Pair = ParticleSystem<(Gravity, Springs)>;

fn pair() -> Pair {
    let mut p = Particles::new();
    p.push_dynamic(MA, [0.0; 3], [0.0, VY, 0.0]);
    p.push_dynamic(MB, [S0, 0.0, 0.0], [0.0, VY, 0.0]);
    let springs = Springs(vec![Spring {
        a: 0,
        b: 1,
        k: K,
        kd: 0.0,
        rest: REST,
    }]);
    ParticleSystem::new(p, (Gravity::new([0.0, -G, 0.0]), springs))
}

fn omega() -> f64 {
    (K * (MA + MB) / (MA * MB)).sqrt()
}

/// Checks the state after `STEPS` steps against the predicted separation
/// and the exact centre-of-mass motion and momentum.
fn check(label: &str, x: &[f64], v: &[f64], u_predicted: f64, tol: f64) {
    let t = STEPS as f64 * DT;
    let m = MA + MB;
    // Separation along x, and no drift off the x axis.
    let u = x[3] - x[0] - REST;
    assert!(
        (u - u_predicted).abs() < tol,
        "{label}: separation u = {u}, predicted {u_predicted}"
    );
    assert_eq!(
        (x[1], x[2], x[5]),
        (x[4], 0.0, 0.0),
        "{label}: left the x axis"
    );
    // Centre of mass: at rest in x, on the parabola in y (exact for every
    // method here: quadratic in t for RK4, constant acceleration for Newmark).
    let com_x = (MA * x[0] + MB * x[3]) / m;
    let com_y = (MA * x[1] + MB * x[4]) / m;
    let y_exact = VY * t - 0.5 * G * t * t;
    assert!(
        (com_x - MB * S0 / m).abs() < 1e-12,
        "{label}: com x {com_x}"
    );
    assert!(
        (com_y - y_exact).abs() < 1e-12,
        "{label}: com y {com_y} vs {y_exact}"
    );
    let px = MA * v[0] + MB * v[3];
    let py = MA * v[1] + MB * v[4];
    assert!(px.abs() < 1e-12, "{label}: momentum x {px}");
    assert!(
        (py - m * (VY - G * t)).abs() < 1e-12,
        "{label}: momentum y {py}"
    );
}

#[test]
fn spring_pair_under_a_catalog_stepper_follows_rk4_amplification() {
    let sys = FirstOrder(pair());
    let n = sys.dim();
    assert_eq!(n, 12);
    let mut rk4 = Catalog::standard().build("rk4", n).unwrap();
    let mut y: Vec<f64> = [sys.0.particles().x0(), sys.0.particles().v0()].concat();
    let t1 = STEPS as f64 * DT;
    let tot = integrate_fixed(
        rk4.as_mut(),
        &sys as &dyn OdeSystem,
        0.0,
        t1,
        DT,
        &mut y,
        |_, _| {},
    )
    .unwrap();
    assert_eq!(tot.steps, STEPS as u64);
    // Four right-hand-side evaluations per RK4 step.
    assert_eq!(tot.rhs_evals(), 4 * STEPS as u64);
    let z = Complex64::new(0.0, omega() * DT);
    let r = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
    let predicted = (S0 - REST) * r.powu(STEPS as u32).re;
    // Round-off over 1000 steps on O(1) values.
    let (x, v) = y.split_at(6);
    check("rk4", x, v, predicted, 1e-11);
    // And the discrete solution is the exact one up to RK4's error,
    // ω T·Ω⁴/120 relative (phase error of R(iΩ) against e^{iΩ}).
    let exact = (S0 - REST) * (omega() * t1).cos();
    let bound = (S0 - REST) * omega() * t1 * (omega() * DT).powi(4) / 120.0;
    assert!((predicted - exact).abs() < 2.0 * bound);
}

#[test]
fn spring_pair_under_mechanical_schemes_follows_their_rotation_angles() {
    let om = omega() * DT;
    for (id, theta, tol) in [
        // Explicit: only round-off.
        ("central_difference", (1.0 - 0.5 * om * om).acos(), 1e-11),
        // Implicit: the stage equation is solved to Newton's tolerance.
        ("average_acceleration", 2.0 * (0.5 * om).atan(), 1e-8),
    ] {
        let sys = pair();
        let entry = catalog().into_iter().find(|e| e.id == id).unwrap();
        let mut s = (entry.build)(sys.dof()).unwrap();
        let mut x = sys.particles().x0().to_vec();
        let mut v = sys.particles().v0().to_vec();
        let e0 = sys.invariants(0.0, &x, &v).total;
        let mut worst_energy = 0.0f64;
        let t1 = STEPS as f64 * DT;
        integrate_mechanical(s.as_mut(), &sys, 0.0, t1, DT, &mut x, &mut v, |t, x, v| {
            let e = sys.invariants(t, x, v).total;
            worst_energy = worst_energy.max((e - e0).abs() / e0);
        })
        .unwrap();
        let predicted = (S0 - REST) * (STEPS as f64 * theta).cos();
        check(id, &x, &v, predicted, tol);
        if id == "average_acceleration" {
            // The trapezoidal rule conserves the quadratic energy of a
            // linear system (spring + kinetic + gravity's linear potential).
            assert!(worst_energy < 1e-8, "{id}: energy drift {worst_energy}");
        } else {
            // Central difference conserves a modified energy: E stays in
            // a band of relative width O(Ω²) (here Ω² ≈ 1.5e-4), no drift.
            assert!(worst_energy < om * om, "{id}: energy band {worst_energy}");
        }
    }
}

#[test]
fn the_scene_chooses_its_integrator_by_id_from_either_catalog() {
    // The same scene through particles' Simulation, which looks the id up
    // in the first-order catalog and then in the mechanical one.
    let z = Complex64::new(0.0, omega() * DT);
    let r = 1.0 + z + z * z / 2.0 + z * z * z / 6.0 + z * z * z * z / 24.0;
    let theta = (1.0 - 0.5 * (omega() * DT).powi(2)).acos();
    for (id, predicted) in [
        ("rk4", (S0 - REST) * r.powu(STEPS as u32).re),
        (
            "central_difference",
            (S0 - REST) * (STEPS as f64 * theta).cos(),
        ),
    ] {
        let mut sim = Simulation::new(pair(), id, DT).unwrap();
        for _ in 0..STEPS {
            sim.step().unwrap();
        }
        assert!((sim.t() - STEPS as f64 * DT).abs() < 1e-12);
        check(id, sim.x(), sim.v(), predicted, 1e-11);
    }
}

/// Ralston's second-order method (Ralston 1962; Hairer–Nørsett–Wanner I,
/// §II.1): c = (0, ⅔), a₂₁ = ⅔, b = (¼, ¾). Like every 2-stage order-2
/// method, R(z) = 1 + z + z²/2: real-axis boundary −2 (|1 + x + x²/2| = 1 at
/// x = −2) and unstable on the whole imaginary axis
/// (|R(iy)|² = 1 + y⁴/4 > 1).
fn ralston2() -> Tableau {
    Tableau::new(
        "ralston2_facade",
        2,
        vec![vec![0.0, 0.0], vec![2.0 / 3.0, 0.0]],
        vec![0.25, 0.75],
        vec![0.0, 2.0 / 3.0],
    )
    .unwrap()
}

#[test]
fn studies_pick_up_a_registered_tableau() {
    let mut cat = Catalog::standard();
    cat.register_tableau(ralston2()).unwrap();
    let st = stability::analyze(&cat, &stability::Options::new(true)).unwrap();
    let m = st
        .methods
        .iter()
        .find(|m| m.id == "ralston2_facade")
        .expect("registered method in the stability study");
    assert_eq!((m.order, m.implicit, m.a_stable), (2, false, false));
    for b in [m.real_axis_left, m.real_axis_left_stepped] {
        let b = b.unwrap();
        assert!((b + 2.0).abs() < 1e-6, "{m:?}");
    }
    assert_eq!(m.imag_axis_limit, Some(0.0), "{m:?}");
    // Every standard method is still there.
    for id in Catalog::standard().ids() {
        assert!(st.methods.iter().any(|m| m.id == id), "{id} missing");
    }

    let cv = convergence::analyze(&cat, &convergence::Options::new(true)).unwrap();
    let fits: Vec<f64> = cv
        .runs
        .iter()
        .filter(|r| r.method == "ralston2_facade" && !r.stiff && r.asymptotic)
        .map(|r| r.fitted_order.unwrap())
        .collect();
    assert!(
        !fits.is_empty(),
        "no asymptotic fit for the registered method"
    );
    for p in fits {
        assert!((p - 2.0).abs() <= 0.1, "fitted order {p}");
    }
}

/// A user's embedded pair (Heun–Euler 2(1): b = (½, ½), b̂ = (1, 0)),
/// registered in one line, runs in the stability and convergence studies
/// with fixed steps and in the work-precision study with error control,
/// like the built-in pairs: its R(z) = 1 + z + z²/2 gives the real-axis
/// boundary −2, its fitted order is 2, and its adaptive runs reach errors
/// that fall as the tolerance does.
#[test]
fn studies_pick_up_a_registered_embedded_pair() {
    let pair = Tableau::new(
        "heun_euler_facade",
        2,
        vec![vec![0.0, 0.0], vec![1.0, 0.0]],
        vec![0.5, 0.5],
        vec![0.0, 1.0],
    )
    .and_then(|t| t.with_embedded(vec![1.0, 0.0], 1))
    .unwrap();
    let mut cat = Catalog::empty();
    cat.register_tableau(pair).unwrap();
    let info = cat.info("heun_euler_facade").unwrap();
    assert!(info.adaptive && (info.order, info.embedded_order) == (2, Some(1)));
    let st = stability::analyze(&cat, &stability::Options::new(true)).unwrap();
    let m = &st.methods[0];
    assert!((m.real_axis_left.unwrap() + 2.0).abs() < 1e-6, "{m:?}");
    let cv = convergence::analyze(&cat, &convergence::Options::new(true)).unwrap();
    assert!(
        cv.runs
            .iter()
            .filter(|r| !r.stiff && r.asymptotic)
            .all(|r| (r.fitted_order.unwrap() - 2.0).abs() <= 0.1)
    );
    let wp_opts = work_precision::Options::new(true);
    let mut runs = Vec::new();
    for (name, stiff) in work_precision::PROBLEMS {
        if !stiff {
            let p = odelab::ode::problems::by_name(name).unwrap();
            let r = work_precision::reference(name).unwrap();
            runs.push(
                work_precision::run_one(&cat, "heun_euler_facade", p.as_ref(), &r, &wp_opts)
                    .unwrap(),
            );
        }
    }
    let adaptive: Vec<_> = runs
        .iter()
        .filter(|r| r.method == "heun_euler_facade" && r.mode == "adaptive" && !r.stiff)
        .collect();
    assert!(!adaptive.is_empty());
    let mut compared = 0;
    for r in adaptive {
        let errs: Vec<f64> = r.points.iter().filter_map(|p| p.error).collect();
        assert!(!errs.is_empty(), "{}: {:?}", r.problem, r.points);
        if errs.len() >= 2 {
            // Tighter tolerances (later points) give smaller errors.
            assert!(
                errs.last().unwrap() < errs.first().unwrap(),
                "{}: {errs:?}",
                r.problem
            );
            compared += 1;
        }
    }
    assert!(compared > 0, "no problem with two adaptive points");
}
