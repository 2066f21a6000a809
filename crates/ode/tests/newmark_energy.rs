//! Energy E = ½(v² + ω²x²) over 10⁵ steps of the harmonic oscillator
//! x'' = −x at Ω = ωΔt = 0.05, from (x₀, v₀) = (1, 0.5).
//!
//! Theory: symplectic Euler, central difference and average acceleration
//! keep E within a bounded band with no drift (average acceleration exactly,
//! the others within O(Ω) and O(Ω²) modified-energy bands); γ > ½ Newmark
//! (`newmark_dissipative`) and the backward-Euler-like Newmark(½, 1) damp it
//! monotonically; the constant-acceleration equations multiply E by
//! det A = 1 + Ω²/2 per step on average, and forward Euler on the first-order
//! form by |1 + iΩ|² = 1 + Ω² exactly.

mod newmark_support;

use newmark_support::build;
use ode::mechanical::systems::DampedOscillator;
use ode::mechanical::{FirstOrder, MechStepper, MechanicalSystem, Newmark};
use ode::{ExplicitRk, Stepper};

const N: usize = 100_000;
const H: f64 = 0.05;

fn energies(s: &mut dyn MechStepper<dyn MechanicalSystem>) -> Vec<f64> {
    energies_with(s, 0.0)
}

/// E + c·½Δt²a² along the run (a = −x); c = 0 is the plain energy.
fn energies_with(s: &mut dyn MechStepper<dyn MechanicalSystem>, c: f64) -> Vec<f64> {
    let osc = DampedOscillator::new(1.0, 0.0, 1.0);
    let (mut x, mut v) = ([1.0], [0.5]);
    let e_of = |x: f64, v: f64| osc.energy(x, v) + c * 0.5 * H * H * x * x;
    let mut e = Vec::with_capacity(N + 1);
    e.push(e_of(x[0], v[0]));
    for k in 0..N {
        s.step(&osc, k as f64 * H, H, &mut x, &mut v).unwrap();
        e.push(e_of(x[0], v[0]));
    }
    e
}

/// min and max of E/E₀ over `e`.
fn band(e: &[f64], e0: f64) -> (f64, f64) {
    let lo = e.iter().fold(f64::INFINITY, |m, v| m.min(*v)) / e0;
    let hi = e.iter().fold(0.0f64, |m, v| m.max(*v)) / e0;
    (lo, hi)
}

#[test]
fn symplectic_and_trapezoidal_schemes_keep_energy_bounded() {
    // Band half-widths from theory: symplectic Euler's modified energy
    // H + (Δt/2)xv bounds E/E₀ within 1 ± Δt; central difference's
    // within O(Ω²/4) (generous factor 2 below); average acceleration exact.
    for (id, width) in [
        ("symplectic_euler", H),
        ("central_difference", 0.5 * H * H),
        ("average_acceleration", 1e-10),
    ] {
        let e = energies(build(id, 1).as_mut());
        let (lo, hi) = band(&e, e[0]);
        assert!(
            lo > 1.0 - width && hi < 1.0 + width,
            "{id}: E/E₀ in [{lo}, {hi}]"
        );
        // No drift: the band in the first and last 10 % of the run agree.
        let (a, b) = (band(&e[..N / 10], e[0]), band(&e[N - N / 10..], e[0]));
        assert!(
            (a.0 - b.0).abs() < 1e-3 * width.max(1e-9) + 1e-12
                && (a.1 - b.1).abs() < 1e-3 * width.max(1e-9) + 1e-12,
            "{id}: early band {a:?}, late band {b:?}"
        );
    }
}

/// Hughes' energy method (The Finite Element Method, 1987, §9.3): with the
/// algorithmic energy Ẽ = ½v² + ½ω²x² + ½(β − γ/2)Δt²a², Newmark gives
/// Ẽₙ₊₁ − Ẽₙ = −(γ − ½)·(a non-negative square) ≤ 0 when γ ≥ ½ and
/// 2β ≥ γ. For Newmark(½, 1) β = γ/2 and Ẽ = E; for `newmark_dissipative`
/// E itself may rise, by at most (β − γ/2)Ω²·E (the Ẽ − E gap); measured:
/// it does, in 43 of 10⁵ steps.
#[test]
fn dissipative_schemes_decay_monotonically() {
    let mut nd = build("newmark_dissipative", 1);
    let mut be = Newmark::new(0.5, 1.0, 1).unwrap();
    for (id, beta, gamma, s) in [
        ("newmark_dissipative", 0.3025, 0.6, nd.as_mut()),
        (
            "newmark(½, 1)",
            0.5,
            1.0,
            &mut be as &mut dyn MechStepper<dyn MechanicalSystem>,
        ),
    ] {
        let c = beta - gamma / 2.0;
        let et = energies_with(s, c);
        let ups = et
            .windows(2)
            .filter(|w| w[1] > w[0] * (1.0 + 1e-14))
            .count();
        assert_eq!(
            ups, 0,
            "{id}: algorithmic energy rose in {ups} of {N} steps"
        );
        assert!(et[N] < 0.5 * et[0], "{id}: Ẽ_N/Ẽ₀ = {}", et[N] / et[0]);
        s.reset();
        let e = energies(s);
        for w in e.windows(2) {
            assert!(
                w[1] <= w[0] * (1.0 + c * H * H + 1e-14),
                "{id}: E rose {w:?}"
            );
        }
        if c == 0.0 {
            assert_eq!(e, et);
        }
    }
}

#[test]
fn explicit_first_order_schemes_gain_energy_at_the_theoretical_rate() {
    // Constant acceleration: det A = 1 + Ω²/2, so E_N/E₀ ≈ (1 + Ω²/2)^N up to
    // a bounded eigenvector factor.
    let e = energies(build("constant_acceleration", 1).as_mut());
    let rate = (e[N] / e[0]).ln() / N as f64;
    let theory = (1.0 + 0.5 * H * H).ln();
    assert!(
        (rate / theory - 1.0).abs() < 1e-2,
        "rate {rate} vs {theory}"
    );
    assert!(e.windows(2).filter(|w| w[1] < w[0]).count() < N / 2);

    // γ < ½, β = 0 is explicit and first order; it gains energy too.
    let e = energies(&mut Newmark::new(0.0, 0.4, 1).unwrap());
    assert!(
        e[N] > 10.0 * e[0],
        "newmark(0, 0.4): E_N/E₀ = {}",
        e[N] / e[0]
    );

    // Forward Euler on y = (x, v): E multiplies by exactly 1 + Ω² each step.
    let sys = FirstOrder(DampedOscillator::new(1.0, 0.0, 1.0));
    let mut fe = ExplicitRk::forward_euler(2);
    let mut y = [1.0, 0.5];
    let e0 = 0.5 * (y[0] * y[0] + y[1] * y[1]);
    for k in 0..N {
        fe.step(&sys, k as f64 * H, H, &mut y).unwrap();
    }
    let rate = ((0.5 * (y[0] * y[0] + y[1] * y[1])) / e0).ln() / N as f64;
    assert!(
        (rate / (1.0 + H * H).ln() - 1.0).abs() < 1e-9,
        "forward Euler rate {rate}"
    );
}
