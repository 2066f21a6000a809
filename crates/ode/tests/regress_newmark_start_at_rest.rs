//! Regression: a body at rest with no force yet (x = v = 0, F(0) = 0) and
//! a force that switches on. The implicit solve's tolerance used to be
//! sized from the predicted state and the guess aₙ = 0, all zero, so it
//! demanded |δu| ≤ atol = 1e-150 and every implicit mechanical scheme
//! returned `NewtonNotConverged` with a residual of 1e-17 on the first step
//! (found while building the α-schemes' amplification matrices, whose unit
//! columns start exactly like this).
//!
//! Problem: x'' = −x + t (a ramp load), x(0) = v(0) = 0, exact
//! x = t − sin t, v = 1 − cos t. With damping: the same ramp on
//! x'' = −x − 0.2x' + t, checked against a fine-step run of the same
//! scheme (second-order schemes agree to O(Δt²)).

use ode::mechanical::{MechCatalog, MechanicalSystem, integrate_mechanical};

struct Ramp {
    c: f64,
}

impl MechanicalSystem for Ramp {
    fn dof(&self) -> usize {
        1
    }
    fn inv_mass(&self) -> &[f64] {
        &[1.0]
    }
    fn force(&self, t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        f[0] = -x[0] - self.c * v[0] + t;
    }
    fn velocity_dependent(&self) -> bool {
        self.c != 0.0
    }
}

#[test]
fn every_scheme_starts_from_rest_under_a_switching_force() {
    const T: f64 = 1.0;
    let cat = MechCatalog::standard();
    for e in &cat {
        for c in [0.0, 0.2] {
            let sys = Ramp { c };
            let run = |dt: f64| {
                let mut s = (e.build)(1).unwrap();
                let (mut x, mut v) = ([0.0], [0.0]);
                integrate_mechanical(s.as_mut(), &sys, 0.0, T, dt, &mut x, &mut v, |_, _, _| {})
                    .unwrap_or_else(|err| panic!("{} c = {c}: {err}", e.id));
                (x[0], v[0])
            };
            let (x, v) = run(1e-3);
            let (xr, vr) = if c == 0.0 {
                (T - T.sin(), 1.0 - T.cos())
            } else {
                run(1e-4)
            };
            // First-order schemes: error ~ Δt = 1e-3 times O(1).
            assert!(
                (x - xr).abs() < 2e-3 && (v - vr).abs() < 2e-3,
                "{} c = {c}: ({x}, {v}) vs ({xr}, {vr})",
                e.id
            );
            assert!(x > 0.1 && v > 0.3, "{}: the ramp moved it", e.id);
        }
    }
}
