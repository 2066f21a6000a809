//! The fused stage update (`OdeSystem::rhs_axpy`) and the out-of-place
//! step (`Stepper::step_into`) change memory traffic, never results: a
//! system that fuses f with the update (the 1-D Laplacian `Heat1d`) gives
//! the same bits as the same system behind a wrapper that only has `rhs`
//! (the default two-pass hook), and `step_into` gives the bits of `step`,
//! for every explicit method of the catalog, small and large states,
//! through the entry point and stepper by stepper.

use ode::problems::{Heat1d, Problem};
use ode::{Catalog, ExplicitRk, Ivp, OdeSystem, Output, Scheme, SolveOptions, Stepper};

/// `Heat1d` with only `rhs`: the default `rhs_axpy` runs.
struct TwoPass(Heat1d);
impl OdeSystem for TwoPass {
    fn dim(&self) -> usize {
        self.0.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], d: &mut [f64]) {
        self.0.rhs(t, y, d)
    }
}

/// Heun (a chain tableau with two stages) and the explicit midpoint rule.
fn extra_tableaus() -> Vec<ode::Tableau> {
    vec![
        ode::Tableau::new(
            "heun",
            2,
            vec![vec![0.0, 0.0], vec![1.0, 0.0]],
            vec![0.5, 0.5],
            vec![0.0, 1.0],
        )
        .unwrap(),
        ode::Tableau::new(
            "midpoint",
            2,
            vec![vec![0.0, 0.0], vec![0.5, 0.0]],
            vec![0.0, 1.0],
            vec![0.0, 0.5],
        )
        .unwrap(),
    ]
}

#[test]
fn fused_hook_gives_the_bits_of_the_two_pass_path() {
    let mut cat = Catalog::standard();
    for t in extra_tableaus() {
        cat.register_tableau(t).unwrap();
    }
    let explicit: Vec<String> = cat
        .entries()
        .iter()
        .filter(|e| !e.info.implicit)
        .map(|e| e.id.clone())
        .collect();
    assert!(explicit.len() >= 9, "{explicit:?}");
    for n in [3, 40, 1000] {
        let fused = Heat1d::with_coefficient(n, 1.0);
        let plain = TwoPass(Heat1d::with_coefficient(n, 1.0));
        let y0 = fused.y0();
        let opts = SolveOptions {
            output: Output::Final,
            ..Default::default()
        };
        for id in &explicit {
            let a = cat
                .solve(
                    &Ivp::new(&fused, (0.0, 2.0), &y0),
                    id,
                    Scheme::fixed(0.1),
                    &opts,
                )
                .unwrap();
            let b = cat
                .solve(
                    &Ivp::new(&plain, (0.0, 2.0), &y0),
                    id,
                    Scheme::fixed(0.1),
                    &opts,
                )
                .unwrap();
            assert_eq!(a.y_end, b.y_end, "{id}, n = {n}");
            assert_eq!(a.stats, b.stats, "{id}, n = {n}");
            // And the step did something: the slowest mode decays.
            assert!(a.y_end[n / 2] < y0[n / 2], "{id}");
        }
    }
}

#[test]
fn step_into_gives_the_bits_of_step() {
    let cat = Catalog::standard();
    for n in [2, 40, 1000] {
        let sys = Heat1d::with_coefficient(n, 1.0);
        let y0 = sys.y0();
        for e in cat.entries() {
            let (mut a, mut b) = (cat.build(&e.id, n).unwrap(), cat.build(&e.id, n).unwrap());
            let sys: &dyn OdeSystem = &sys;
            let mut y = y0.clone();
            let mut y_new = vec![f64::NAN; n];
            let mut z = y0.clone();
            for k in 0..3 {
                let t = 0.1 * k as f64;
                let sa = a.step(sys, t, 0.1, &mut y).unwrap();
                let sb = b.step_into(sys, t, 0.1, &z, &mut y_new).unwrap();
                std::mem::swap(&mut z, &mut y_new);
                assert_eq!(sa, sb, "{} n = {n}", e.id);
            }
            assert_eq!(y, z, "{} n = {n}", e.id);
        }
    }
    // A tableau stepper used directly, not through the catalog.
    let sys = Heat1d::with_coefficient(500, 1.0);
    let mut rk = ExplicitRk::forward_euler(500);
    let y0 = sys.y0();
    let mut y = y0.clone();
    let mut out = vec![0.0; 500];
    rk.step(&sys, 0.0, 0.2, &mut y).unwrap();
    rk.step_into(&sys, 0.0, 0.2, &y0, &mut out).unwrap();
    assert_eq!(y, out);
}

/// Forward Euler in place on a large state is a copy and one fused pass:
/// the bits of the two-pass path (f, then y += Δt f) for the fused and the
/// default hook, and a state that overflows is an error naming the time,
/// whichever path (`step`, `step_into`) and hook ran.
#[test]
fn forward_euler_in_place_is_the_two_pass_step_and_reports_overflow() {
    for n in [33, 1000] {
        let fused = Heat1d::with_coefficient(n, 1.0);
        let plain = TwoPass(Heat1d::with_coefficient(n, 1.0));
        let y0 = fused.y0();
        // The two-pass step written out: f into k, then y + Δt·k.
        let mut want = y0.clone();
        let mut k = vec![0.0; n];
        for s in 0..3 {
            fused.rhs(0.1 * s as f64, &want, &mut k);
            for (w, ki) in want.iter_mut().zip(&k) {
                *w += 0.1 * ki;
            }
        }
        let systems: [&dyn OdeSystem; 2] = [&fused, &plain];
        for sys in systems {
            let mut fe = ExplicitRk::forward_euler(n);
            let mut y = y0.clone();
            for s in 0..3 {
                fe.step(sys, 0.1 * s as f64, 0.1, &mut y).unwrap();
            }
            assert_eq!(y, want, "n = {n}");
            // f is not stored on this path.
            assert!(fe.stage_derivative(0).is_empty());
            // Overflow in one component, at either end and inside.
            for bad in [0, n / 2, n - 1] {
                let mut y = y0.clone();
                y[bad] = f64::MAX;
                let e = fe.step(sys, 0.5, 100.0, &mut y).unwrap_err();
                assert!(
                    matches!(e, ode::OdeError::NonFinite { t, .. } if t == 100.5),
                    "{e:?}"
                );
                let mut y = y0.clone();
                y[bad] = f64::MAX;
                let mut out = vec![0.0; n];
                let e = fe.step_into(sys, 0.5, 100.0, &y, &mut out).unwrap_err();
                assert!(matches!(e, ode::OdeError::NonFinite { .. }), "{e:?}");
            }
        }
    }
}

/// The hook's finiteness answer is the truth about `out`, for the fused
/// stencil and the default, with and without the derivative, at every
/// position of a bad entry.
#[test]
fn rhs_axpy_reports_whether_out_is_finite() {
    for n in [1, 2, 3, 40, 3000] {
        let fused = Heat1d::with_coefficient(n, 1.0);
        let plain = TwoPass(Heat1d::with_coefficient(n, 1.0));
        let systems: [&dyn OdeSystem; 2] = [&fused, &plain];
        let y0 = fused.y0();
        for sys in systems {
            for with_f in [false, true] {
                let mut out = vec![0.0; n];
                let mut f = vec![0.0; n];
                let d = with_f.then_some(&mut f[..]);
                assert!(sys.rhs_axpy(0.0, &y0, &y0, 0.1, &mut out, d));
                for bad in [0, n / 2, n - 1] {
                    for v in [f64::NAN, f64::INFINITY, f64::MAX] {
                        let mut x = y0.clone();
                        x[bad] = v;
                        let d = with_f.then_some(&mut f[..]);
                        let ok = sys.rhs_axpy(0.0, &x, &x, 1.0, &mut out, d);
                        assert_eq!(ok, out.iter().all(|o| o.is_finite()), "n = {n}, {v}");
                        assert!(!ok, "n = {n}, bad = {bad}, {v}");
                        // The base as a separate copy (a later stage's
                        // update): the other loop, the same bits.
                        let base = x.clone();
                        let mut apart = vec![0.0; n];
                        let d = with_f.then_some(&mut f[..]);
                        let ok_apart = sys.rhs_axpy(0.0, &x, &base, 1.0, &mut apart, d);
                        assert_eq!(ok_apart, ok, "n = {n}, bad = {bad}, {v}");
                        let bits = |w: &[f64]| w.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                        assert_eq!(bits(&apart), bits(&out), "n = {n}, bad = {bad}, {v}");
                    }
                }
            }
        }
    }
}
