//! Global convergence orders of the explicit methods, fitted by least
//! squares over ≥ 5 step sizes in the asymptotic range, on the autonomous
//! y' = −y and on the non-autonomous manufactured problem
//! y' = −y² + g(t), y = 1 + ½ sin 2t. A method that evaluates f at wrong
//! stage times keeps its order on the first and loses it on the second.

mod common;

use common::{explicit_methods, fitted_order};
use ode::problems::{LinearScalar, Problem, RiccatiManufactured};
use ode::{Method, OdeError, OdeSystem, StepStats, Stepper, integrate_fixed};

/// Max-norm error at t₁ after stepping with `n` equal steps.
fn global_error(
    stepper: &mut dyn Stepper<dyn OdeSystem>,
    p: &(dyn Problem + 'static),
    n: usize,
) -> f64 {
    let (t0, t1) = (p.t0(), p.t1());
    let mut y = p.y0();
    let dt = (t1 - t0) / n as f64;
    let totals = integrate_fixed(stepper, p as &dyn OdeSystem, t0, t1, dt, &mut y, |_, _| {})
        .expect("smooth problem, stable step");
    assert_eq!(totals.steps, n as u64);
    let mut exact = vec![0.0; y.len()];
    assert!(p.exact(t1, &mut exact));
    y.iter()
        .zip(&exact)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

/// Order fitted over the step counts round(n₀·rᵏ), k < sizes.
fn order_on(
    stepper: &mut dyn Stepper<dyn OdeSystem>,
    p: &(dyn Problem + 'static),
    (n0, r, sizes): Schedule,
) -> (f64, Vec<f64>) {
    let ns: Vec<usize> = (0..sizes)
        .map(|k| (n0 as f64 * r.powi(k as i32)).round() as usize)
        .collect();
    let dts: Vec<f64> = ns.iter().map(|&n| (p.t1() - p.t0()) / n as f64).collect();
    let errs: Vec<f64> = ns.iter().map(|&n| global_error(stepper, p, n)).collect();
    (fitted_order(&dts, &errs), errs)
}

/// Step counts (coarsest n₀ on a unit span, ratio r, number of sizes).
type Schedule = (usize, f64, u32);

/// Step counts per order such that the errors are in the asymptotic range
/// (consecutive ratios ≈ rᵖ already at the coarsest size) and above
/// round-off (> 10⁻¹³) at the finest. `span` scales n₀ to the problem's span
/// so both problems see the same step sizes. Order 6 needs a narrower window
/// on the Riccati problem (its error ratios reach 2⁶ only below Δt ≈ 1/16),
/// hence the ratio √2 there.
fn schedule(order: u32, span: f64) -> Schedule {
    let s = span.round() as usize;
    match order {
        1 => (100 * s, 2.0, 6),
        2 => (20 * s, 2.0, 6),
        3 => (10 * s, 2.0, 6),
        4 => (10 * s, 2.0, 5),
        _ if s == 1 => (6, 2f64.sqrt(), 6),
        _ => (16 * s, 2f64.sqrt(), 6),
    }
}

#[test]
fn fitted_orders_match_theory_on_both_problems() {
    let problems: [Box<dyn Problem>; 2] = [
        Box::new(LinearScalar::new(-1.0)),
        Box::new(RiccatiManufactured),
    ];
    let mut methods = explicit_methods(1);
    common::assert_contract_ids_present(&methods);
    for (label, m) in methods.iter_mut() {
        let p_theory = m.order();
        for p in &problems {
            let sched = schedule(p_theory, p.t1() - p.t0());
            let (fit, errs) = order_on(m.as_mut(), p.as_ref(), sched);
            let errs: Vec<String> = errs.iter().map(|e| format!("{e:.2e}")).collect();
            eprintln!(
                "{label:>16} on {:>20}: order {fit:.4}  errors {errs:?}",
                p.name()
            );
            assert!(
                (fit - p_theory as f64).abs() <= 0.1,
                "{label} on {}: fitted order {fit}, theory {p_theory}",
                p.name()
            );
        }
    }
}

/// SSP RK2/RK3 in the lecture's form but with every stage evaluated at the
/// start of the step (the classic slip of writing f(tⁿ, ·) for every
/// forward-Euler sub-step).
struct WrongTimes {
    stages: usize,
    f: Vec<f64>,
    y1: Vec<f64>,
    y2: Vec<f64>,
}

impl Method for WrongTimes {
    fn id(&self) -> &str {
        if self.stages == 2 {
            "ssp_rk2_wrong_times"
        } else {
            "ssp_rk3_wrong_times"
        }
    }
    fn order(&self) -> u32 {
        self.stages as u32
    }
    fn is_implicit(&self) -> bool {
        false
    }
}

// Index loops mirror the lecture formulas term by term.
#[allow(clippy::needless_range_loop)]
impl Stepper<dyn OdeSystem> for WrongTimes {
    fn step(
        &mut self,
        sys: &dyn OdeSystem,
        t: f64,
        dt: f64,
        y: &mut [f64],
    ) -> Result<StepStats, OdeError> {
        let euler = |sys: &dyn OdeSystem, from: &[f64], f: &mut [f64], out: &mut [f64]| {
            sys.rhs(t, from, f);
            for i in 0..from.len() {
                out[i] = from[i] + dt * f[i];
            }
        };
        euler(sys, y, &mut self.f, &mut self.y1);
        euler(sys, &self.y1, &mut self.f, &mut self.y2);
        if self.stages == 2 {
            for i in 0..y.len() {
                y[i] = 0.5 * y[i] + 0.5 * self.y2[i];
            }
        } else {
            for i in 0..y.len() {
                self.y1[i] = 0.75 * y[i] + 0.25 * self.y2[i];
            }
            euler(sys, &self.y1, &mut self.f, &mut self.y2);
            for i in 0..y.len() {
                y[i] = y[i] / 3.0 + 2.0 / 3.0 * self.y2[i];
            }
        }
        Ok(StepStats::default())
    }
}

#[test]
fn wrong_stage_times_pass_the_autonomous_test_and_fail_the_other() {
    for stages in [2, 3] {
        let mut m = WrongTimes {
            stages,
            f: vec![0.0],
            y1: vec![0.0],
            y2: vec![0.0],
        };
        let (auto, _) = order_on(
            &mut m,
            &LinearScalar::new(-1.0),
            schedule(stages as u32, 1.0),
        );
        let (nonauto, _) = order_on(&mut m, &RiccatiManufactured, schedule(1, 3.0));
        eprintln!("wrong-time SSP RK{stages}: y' = −y order {auto:.3}, Riccati order {nonauto:.3}");
        assert!((auto - stages as f64).abs() <= 0.1, "autonomous: {auto}");
        // With c = (0, 0[, 0]) the condition Σ bᵢcᵢ = ½ fails: order 1.
        assert!((nonauto - 1.0).abs() <= 0.1, "non-autonomous: {nonauto}");
    }
}
