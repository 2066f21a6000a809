//! No heap allocation inside `step` for dense problems after construction
//! (and a warm-up step): counted by a counting global allocator, per thread
//! so parallel tests in this binary do not disturb each other.

mod counting_alloc;
mod implicit_common;

use counting_alloc::allocations_in;
use implicit_common::{CosSquare, Oscillator, Robertson, VanDerPol};
use ode::implicit::{Dirk, ImplicitConfig};
use ode::linear::CgParams;
use ode::nonlinear::{FdScheme, LinearChoice, NewtonMode, NewtonParams};
use ode::{Catalog, OdeSystem, Stepper};

#[global_allocator]
static GLOBAL: counting_alloc::Counting = counting_alloc::Counting;

/// Steps `s` once (warm-up), then counts allocations over `steps` more.
fn count<S: OdeSystem + ?Sized>(
    s: &mut dyn Stepper<S>,
    sys: &S,
    y: &mut [f64],
    dt: f64,
    steps: usize,
) -> u64 {
    s.step(sys, 0.0, dt, y).unwrap();
    allocations_in(|| {
        for n in 1..=steps {
            s.step(sys, n as f64 * dt, dt, y).unwrap();
        }
    })
}

#[test]
fn the_counter_sees_allocations() {
    let a = allocations_in(|| {
        std::hint::black_box(vec![1u8; 16]);
    });
    assert_eq!(a, 1);
    // Constructing a stepper allocates its workspace (so counting works
    // across the crate boundary too).
    let a = allocations_in(|| {
        std::hint::black_box(Dirk::sdirk3(8));
    });
    assert!(a > 0);
}

#[test]
fn dense_steps_do_not_allocate_for_every_method_and_newton_mode() {
    let vdp = VanDerPol { mu: 1000.0 };
    for id in ode::implicit::IDS {
        for mode in [
            NewtonMode::Modified,
            NewtonMode::Full,
            NewtonMode::Linearized,
        ] {
            for fd in [FdScheme::Forward, FdScheme::Central] {
                let cfg = ImplicitConfig {
                    newton: NewtonParams {
                        mode,
                        fd,
                        ..NewtonParams::default()
                    },
                };
                // Analytic Jacobian.
                let mut s = Dirk::by_id(id, 2, cfg).unwrap();
                let mut y = [2.0, 0.0];
                let a = count::<VanDerPol>(&mut s, &vdp, &mut y, 1e-3, 50);
                assert_eq!(a, 0, "{id} {mode:?} on Van der Pol");
                let mut s = Dirk::by_id(id, 3, cfg).unwrap();
                let mut y = [1.0, 0.0, 0.0];
                let a = count::<Robertson>(&mut s, &Robertson, &mut y, 1e-3, 50);
                assert_eq!(a, 0, "{id} {mode:?} on Robertson");
                // Finite-difference Jacobian (CosSquare has none), non-autonomous.
                let mut s = Dirk::by_id(id, 1, cfg).unwrap();
                let mut y = [0.5];
                let a = count::<CosSquare>(&mut s, &CosSquare, &mut y, 1e-2, 50);
                assert_eq!(a, 0, "{id} {mode:?} {fd:?} on y' = y² cos t");
            }
        }
    }
}

#[test]
fn catalog_steppers_over_dyn_systems_do_not_allocate() {
    let cat = Catalog::standard();
    let osc = Oscillator { re: -0.5, im: 4.0 };
    for id in ode::implicit::IDS {
        let mut s = cat.build(id, 2).unwrap();
        let sys: &dyn OdeSystem = &osc;
        let mut y = [1.0, 0.0];
        let a = count::<dyn OdeSystem>(s.as_mut(), sys, &mut y, 0.05, 50);
        assert_eq!(a, 0, "{id} via the catalog (linear fast path)");
        let vdp = VanDerPol { mu: 10.0 };
        let sys: &dyn OdeSystem = &vdp;
        let mut s = cat.build(id, 2).unwrap();
        let mut y = [2.0, 0.0];
        let a = count::<dyn OdeSystem>(s.as_mut(), sys, &mut y, 0.01, 50);
        assert_eq!(a, 0, "{id} via the catalog (Newton)");
    }
}

#[test]
fn matrix_free_cg_steps_do_not_allocate_after_the_first() {
    // CG over an SPD-iteration-matrix problem (y' = −y·diag, no pattern, so
    // J·v by finite differences): set-up happens in the first step only.
    struct Diag;
    impl OdeSystem for Diag {
        fn dim(&self) -> usize {
            4
        }
        fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
            for (i, (di, yi)) in d.iter_mut().zip(y).enumerate() {
                *di = -(1.0 + i as f64) * yi - yi.powi(3);
            }
        }
    }
    let cfg = ImplicitConfig {
        newton: NewtonParams {
            linear: LinearChoice::Cg(CgParams::default()),
            ..NewtonParams::default()
        },
    };
    for id in ode::implicit::IDS {
        let mut s = Dirk::by_id(id, 4, cfg).unwrap();
        let mut y = [1.0, 0.5, -0.5, 0.25];
        let a = count::<Diag>(&mut s, &Diag, &mut y, 0.05, 50);
        assert_eq!(a, 0, "{id} with CG");
    }
}
