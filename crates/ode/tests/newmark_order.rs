//! Convergence orders of every mechanical scheme in x and in v, as
//! least-squares slopes over 6 step sizes, on x'' = −ω²x − 2ζωx' from
//! (x₀, v₀) = (1, 0.7) (both non-zero: Fox–Goodwin super-converges in x
//! from v₀ = 0), without (ζ = 0) and with (ζ = 0.1) damping, against the
//! exact solution. Theory (slides "Newmark Methods"): 2 iff γ = ½, else 1;
//! symplectic Euler 1; Yoshida 4.

mod newmark_support;

use newmark_support::{build, slope};
use ode::mechanical::{MechanicalSystem, catalog, integrate_mechanical, systems::DampedOscillator};

const T: f64 = 3.0;
const X0: f64 = 1.0;
const V0: f64 = 0.7;

/// (h, |x error|, |v error|) at t = T for each step count.
fn errors(id: &str, zeta: f64, steps: &[usize]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let osc = DampedOscillator::new(2.0, zeta, 1.5);
    let (xe, ve) = osc.exact(T, X0, V0);
    let (mut hs, mut ex, mut ev) = (vec![], vec![], vec![]);
    for &n in steps {
        let h = T / n as f64;
        let mut s = build(id, 1);
        let (mut x, mut v) = ([X0], [V0]);
        let sys: &dyn MechanicalSystem = &osc;
        integrate_mechanical(s.as_mut(), sys, 0.0, T, h, &mut x, &mut v, |_, _, _| {}).unwrap();
        hs.push(h);
        ex.push((x[0] - xe).abs());
        ev.push((v[0] - ve).abs());
    }
    (hs, ex, ev)
}

fn measured(id: &str, zeta: f64) -> (f64, f64) {
    let steps: Vec<usize> = if id == "yoshida4" {
        (0..6).map(|k| 30 << k).collect()
    } else {
        // From 120 steps on: at 60 the damped dissipative scheme's velocity
        // error is still pre-asymptotic (local slope 0.4 between 60 and 120).
        (0..6).map(|k| 120 << k).collect()
    };
    let (h, ex, ev) = errors(id, zeta, &steps);
    (slope(&h, &ex), slope(&h, &ev))
}

#[test]
fn catalog_orders_match_theory_with_and_without_damping() {
    for e in catalog() {
        for zeta in [0.0, 0.1] {
            let (px, pv) = measured(e.id, zeta);
            let expect = if e.id == "lecture_newmark" && zeta == 0.0 {
                2.0
            } else {
                e.order as f64
            };
            assert!(
                (px - expect).abs() < 0.15 && (pv - expect).abs() < 0.15,
                "{} ζ = {zeta}: measured orders x {px:.3}, v {pv:.3}, expected {expect}",
                e.id
            );
        }
    }
}

#[test]
fn general_newmark_order_follows_gamma() {
    use ode::mechanical::Newmark;
    let osc = DampedOscillator::new(2.0, 0.1, 1.0);
    let (xe, ve) = osc.exact(T, X0, V0);
    // γ = ½ with a β of no preset; γ = 0.7 (first order, dissipative).
    for (beta, gamma, expect) in [(0.2, 0.5, 2.0), (0.4, 0.7, 1.0)] {
        let (mut h, mut ex, mut ev) = (vec![], vec![], vec![]);
        for k in 0..6 {
            let dt = T / (60 << k) as f64;
            let mut s = Newmark::new(beta, gamma, 1).unwrap();
            let (mut x, mut v) = ([X0], [V0]);
            integrate_mechanical(&mut s, &osc, 0.0, T, dt, &mut x, &mut v, |_, _, _| {}).unwrap();
            h.push(dt);
            ex.push((x[0] - xe).abs());
            ev.push((v[0] - ve).abs());
        }
        let (px, pv) = (slope(&h, &ex), slope(&h, &ev));
        assert!(
            (px - expect).abs() < 0.15 && (pv - expect).abs() < 0.15,
            "newmark({beta}, {gamma}): x {px:.3}, v {pv:.3}"
        );
    }
}

/// The lecture's scheme, measured (see `LectureNewmark`'s doc): print-free;
/// the numbers asserted are 2 (conservative) and 1 (linear damping).
#[test]
fn lecture_newmark_orders_conservative_and_damped() {
    let (px0, pv0) = measured("lecture_newmark", 0.0);
    let (px1, pv1) = measured("lecture_newmark", 0.1);
    println!("lecture_newmark slopes: ζ=0 x {px0:.4} v {pv0:.4}; ζ=0.1 x {px1:.4} v {pv1:.4}");
    assert!(
        (px0 - 2.0).abs() < 0.1 && (pv0 - 2.0).abs() < 0.1,
        "{px0} {pv0}"
    );
    assert!(
        (px1 - 1.0).abs() < 0.1 && (pv1 - 1.0).abs() < 0.1,
        "{px1} {pv1}"
    );
}

/// Duffing oscillator with cubic damping, F = −x − x³ − 0.1v − 0.05v³:
/// nonlinear in x and in v and without analytic operators, so the implicit
/// schemes run Newton on finite-difference Jacobians. No closed form; the
/// order is the least-squares slope of the self-convergence differences
/// |y_h − y_{h/2}| over 6 halvings (they shrink like h^p for an order-p
/// scheme).
#[test]
fn orders_hold_on_a_nonlinear_problem_with_fd_newton() {
    struct Duffing;
    impl MechanicalSystem for Duffing {
        fn dof(&self) -> usize {
            1
        }
        fn inv_mass(&self) -> &[f64] {
            &[1.0]
        }
        fn force(&self, _t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
            f[0] = -x[0] - x[0].powi(3) - 0.1 * v[0] - 0.05 * v[0].powi(3);
        }
    }
    let sys: &dyn MechanicalSystem = &Duffing;
    for e in catalog() {
        let base = if e.id == "yoshida4" { 20 } else { 80 };
        let run = |n: usize| {
            let mut s = (e.build)(1).unwrap();
            let (mut x, mut v) = ([1.0], [0.7]);
            integrate_mechanical(
                s.as_mut(),
                sys,
                0.0,
                T,
                T / n as f64,
                &mut x,
                &mut v,
                |_, _, _| {},
            )
            .unwrap();
            (x[0], v[0])
        };
        let sols: Vec<(f64, f64)> = (0..7).map(|k| run(base << k)).collect();
        let h: Vec<f64> = (0..6).map(|k| T / (base << k) as f64).collect();
        let dx: Vec<f64> = sols.windows(2).map(|w| (w[0].0 - w[1].0).abs()).collect();
        let dv: Vec<f64> = sols.windows(2).map(|w| (w[0].1 - w[1].1).abs()).collect();
        let (px, pv) = (slope(&h, &dx), slope(&h, &dv));
        let expect = e.order as f64;
        assert!(
            (px - expect).abs() < 0.15 && (pv - expect).abs() < 0.15,
            "{}: self-convergence orders x {px:.3}, v {pv:.3}, expected {expect}",
            e.id
        );
    }
}
