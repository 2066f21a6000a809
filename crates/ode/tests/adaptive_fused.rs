//! The fused small-system path of the built-in pairs (stages, candidate and
//! error norm in one pass, used for n ≤ 6) against their path for any n
//! (used for n > 6): a system of m identical copies of a problem has, per copy,
//! the same stages and the same RMS error norm up to the rounding of the
//! sum over components, so both paths must take the same steps and reach
//! the same state. A wrong coefficient, FSAL reuse or norm on either path
//! would change the step count or the state far beyond 1e-12.

use ode::OdeSystem;
use ode::adaptive::{EmbeddedRk, Event, Tolerances};
use ode::problems::{Kepler, Lorenz, Problem, VanDerPol};
use ode::solve::{Ivp, Output, Solution, SolveOptions, solve_adaptive};

/// m independent copies of `p`, stacked.
struct Copies<'a> {
    p: &'a dyn Problem,
    m: usize,
}

impl OdeSystem for Copies<'_> {
    fn dim(&self) -> usize {
        self.m * self.p.dim()
    }
    fn rhs(&self, t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.p.dim();
        for (yc, dc) in y.chunks(n).zip(dy.chunks_mut(n)) {
            self.p.rhs(t, yc, dc);
        }
    }
}

fn run(make: fn(usize) -> EmbeddedRk, sys: &dyn OdeSystem, y0: &[f64], t1: f64) -> Solution {
    let n = y0.len();
    let mut m = make(n);
    let tol = Tolerances::new(1e-7, 1e-9, n).unwrap();
    let times: Vec<f64> = (0..=8).map(|k| t1 * k as f64 / 8.0).collect();
    // An event that never fires keeps the dense output and scanner in play.
    let opts = SolveOptions {
        output: Output::Times(times),
        events: vec![Event::new(|_t, y: &[f64]| y[0] + 1e3)],
        ..Default::default()
    };
    solve_adaptive(&mut m, &Ivp::new(sys, (0.0, t1), y0), &tol, &opts).unwrap()
}

#[test]
fn fused_and_generic_paths_take_the_same_steps() {
    let kepler = Kepler::new(0.5);
    let lorenz = Lorenz::standard();
    let vdp = VanDerPol::new(1.0);
    let cases: [(&dyn Problem, f64); 3] = [(&kepler, 6.0), (&lorenz, 2.0), (&vdp, 8.0)];
    for make in [EmbeddedRk::bs3, EmbeddedRk::dopri5, EmbeddedRk::dop853] {
        for (p, t1) in cases {
            let n = p.dim();
            let y0 = p.y0();
            let small = run(make, &Copies { p, m: 1 }, &y0, t1);
            // 4 copies: n = 8, 12 or 16, all past the fused n ≤ 6.
            let m = 4;
            let y0m: Vec<f64> = y0.iter().copied().cycle().take(m * n).collect();
            let big = run(make, &Copies { p, m }, &y0m, t1);
            assert!(m * n > 6, "the copies run the generic path");
            let (a, b) = (&small.stats, &big.stats);
            assert_eq!(
                (a.accepted, a.rejected),
                (b.accepted, b.rejected),
                "{}: step counts",
                p.name()
            );
            assert_eq!(a.work.rhs_evals, b.work.rhs_evals, "{}", p.name());
            for (i, ys) in small.y.chunks(n).enumerate() {
                let yb = &big.y[i * m * n..(i + 1) * m * n];
                for c in 0..m {
                    for (u, v) in ys.iter().zip(&yb[c * n..(c + 1) * n]) {
                        assert!(
                            (u - v).abs() <= 1e-12 * u.abs().max(1.0),
                            "{} output {i} copy {c}: {u} vs {v}",
                            p.name()
                        );
                    }
                }
            }
        }
    }
}

/// The built-in pairs' compile-time-coefficient kernels against the
/// tableau-driven path any user pair runs (the same published tableau
/// through `EmbeddedRk::new`, which knows nothing built in): the same
/// products summed in the same order, so the same bits, step for step, at
/// every dimension (fused n ≤ 6 and wide n > 6).
/// A built-in pair's constructor.
type Builder = fn(usize) -> EmbeddedRk;

#[test]
fn builtin_kernels_give_the_bits_of_the_tableau_path() {
    let kepler = Kepler::new(0.5);
    let lorenz = Lorenz::standard();
    let cases: [(Builder, ode::Tableau); 2] = [
        (EmbeddedRk::bs3, ode::adaptive::bs3()),
        (EmbeddedRk::dopri5, ode::adaptive::dopri5()),
    ];
    // Dimensions through every shape of the norms' lanes: fused (4), wide
    // (12), a whole 32-component block and a ragged one (40), and one that
    // ends off a multiple of 4 lanes (13 copies of Lorenz: 39 = 32 + 7);
    // per-component tolerances take the norms' other path.
    let dims: [(&dyn Problem, usize, bool); 6] = [
        (&kepler, 1, false),
        (&kepler, 3, false),
        (&kepler, 10, false),
        (&kepler, 10, true),
        (&lorenz, 13, false),
        (&lorenz, 13, true),
    ];
    for (make, tableau) in cases {
        for (p, m, per_component) in dims {
            let n = p.dim() * m;
            let sys = Copies { p, m };
            let y0: Vec<f64> = p.y0().iter().copied().cycle().take(n).collect();
            let tol = if per_component {
                let rtol: Vec<f64> = (0..n).map(|i| 1e-8 * (1.0 + (i % 7) as f64)).collect();
                let atol: Vec<f64> = (0..n).map(|i| 1e-10 * (1.0 + (i % 5) as f64)).collect();
                Tolerances::new(
                    ode::adaptive::Tol::PerComponent(rtol),
                    ode::adaptive::Tol::PerComponent(atol),
                    n,
                )
                .unwrap()
            } else {
                Tolerances::new(1e-8, 1e-10, n).unwrap()
            };
            let opts = SolveOptions {
                output: Output::Steps,
                h0: Some(1e-2),
                ..Default::default()
            };
            let problem = ode::Ivp::new(&sys as &dyn OdeSystem, (0.0, 6.0), &y0);
            let a = solve_adaptive(&mut make(n), &problem, &tol, &opts).unwrap();
            let mut user = EmbeddedRk::new(tableau.clone(), n).unwrap();
            let b = solve_adaptive(&mut user, &problem, &tol, &opts).unwrap();
            assert_eq!(a.t, b.t, "{} {} n = {n}", tableau.id(), p.name());
            assert_eq!(a.y, b.y, "{} {} n = {n}", tableau.id(), p.name());
            assert_eq!(a.stats, b.stats);
        }
    }
}
