//! Issue 16: the amplification analysis must see every value a scheme
//! carries between steps. For every scheme of the mechanical catalog and
//! Ω = ωΔt ∈ {0.1, 1, 10, 100}, the decay (or growth) rate of a long run on
//! x'' = −x (ζ = 0 and ζ = 0.1) — an independent measurement that knows
//! nothing of matrices or eigenvalues — must equal the spectral radius the
//! analysis reports.
//!
//! The run is a power iteration on the stepper itself: after each step the
//! whole state (x, v and the carried values, read with `carried` and written
//! back with `set_carried`) is divided by its norm, and the logarithms of
//! the norms are accumulated. The rate is exp of the difference of the mean
//! log-norm over two consecutive windows of N steps, divided by N: the
//! bounded oscillation of the norm along a complex pair averages out, so the
//! estimate converges like 1/N² rather than 1/N (N = 6000: within 10⁻⁵,
//! relative, of the eigenvalues; the error this test exists for, issue 16's
//! 0.924 for 0.818, is 10⁴ times larger).

use ode::mechanical::{
    MechCatalog, MechStepper, MechanicalSystem, amplification, systems::DampedOscillator,
};

/// Growth rate per step of a long run from a generic start.
fn stepped_rate(s: &mut dyn MechStepper<dyn MechanicalSystem>, om: f64, zeta: f64) -> f64 {
    let osc = DampedOscillator::new(1.0, zeta, 1.0);
    let c = s.carried_len();
    let (mut x, mut v) = ([1.0], [0.37]);
    let mut carried = vec![-0.61; c];
    s.reset();
    s.set_carried(&carried).unwrap();
    const N: usize = 6000;
    let mut log_norm = 0.0;
    let (mut w1, mut w2) = (0.0, 0.0);
    for k in 0..2 * N + N {
        s.step(&osc, k as f64 * om, om, &mut x, &mut v).unwrap();
        carried.copy_from_slice(s.carried().expect("carried values after a step"));
        let norm = (x[0] * x[0] + v[0] * v[0] + carried.iter().map(|a| a * a).sum::<f64>()).sqrt();
        log_norm += norm.ln();
        x[0] /= norm;
        v[0] /= norm;
        carried.iter_mut().for_each(|a| *a /= norm);
        s.set_carried(&carried).unwrap();
        // The first N steps let the dominant eigenvalues take over.
        if (N..2 * N).contains(&k) {
            w1 += log_norm;
        } else if k >= 2 * N {
            w2 += log_norm;
        }
    }
    ((w2 - w1) / (N * N) as f64).exp()
}

#[test]
fn stepped_decay_rate_equals_the_reported_spectral_radius_for_every_scheme() {
    let cat = MechCatalog::standard();
    let mut checked = 0;
    let mut worst = 0.0f64;
    for e in &cat {
        for zeta in [0.0, 0.1] {
            for om in [0.1, 1.0, 10.0, 100.0] {
                let mut s = (e.build)(1).unwrap();
                let a = amplification(s.as_mut(), om, zeta).unwrap();
                assert_eq!(a.full.dim(), 2 + s.carried_len(), "{}", e.id);
                let rate = stepped_rate(s.as_mut(), om, zeta);
                let rho = a.spectral_radius;
                let rel = (rate - rho).abs() / rho.max(1.0);
                worst = worst.max(rel);
                assert!(
                    rel <= 1e-5,
                    "{} Ω = {om}, ζ = {zeta}: stepped rate {rate} vs analysed ρ {rho}",
                    e.id
                );
                checked += 1;
            }
        }
    }
    assert!(checked >= 4 * 2 * 12);
    println!("{checked} cases, worst relative difference {worst:e}");
}

/// The 2×2 map of a fresh start (what the analysis used to build) is the
/// wrong matrix for a scheme whose carried acceleration is not M⁻¹F of the
/// state: this is the error the test above catches.
#[test]
fn the_fresh_start_map_misses_hht_alpha_memory_and_the_full_matrix_does_not() {
    for (alpha, rho_inf) in [(-0.1f64, 0.9 / 1.1), (-1.0 / 3.0, 0.5)] {
        let mut s: Box<dyn MechStepper<dyn MechanicalSystem>> =
            Box::new(ode::mechanical::Newmark::hht_alpha(alpha, 1).unwrap());
        let a = amplification(s.as_mut(), 100.0, 0.0).unwrap();
        let m = a.matrix;
        let (tr, det) = (m[0][0] + m[1][1], m[0][0] * m[1][1] - m[0][1] * m[1][0]);
        let disc = tr * tr / 4.0 - det;
        let fresh_rho = if disc < 0.0 {
            det.sqrt()
        } else {
            (tr / 2.0).abs() + disc.sqrt()
        };
        let rate = stepped_rate(s.as_mut(), 100.0, 0.0);
        assert!((rate - a.spectral_radius).abs() < 1e-6, "α = {alpha}");
        // At Ω = 100 the full ρ is within a few per cent of ρ∞; the
        // fresh-start map is off by far more.
        assert!(
            (a.spectral_radius - rho_inf).abs() < 0.04,
            "α = {alpha}: {}",
            a.spectral_radius
        );
        assert!(
            (fresh_rho - rate).abs() > 0.05,
            "α = {alpha}: fresh-start ρ {fresh_rho} vs stepped {rate}"
        );
    }
}
