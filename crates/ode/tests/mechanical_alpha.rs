//! The α-methods (HHT-α, WBZ-α, Chung–Hulbert generalized-α) measured
//! against their theory (issue 16):
//! - ρ∞, the spectral radius at Ω → ∞, measured from the stepped full
//!   amplification matrix, against the closed forms (1 + α)/(1 − α) and the
//!   ρ∞ parameter, to 10⁻⁶; the plain spectral radius at Ω = 10⁶ by stepping
//!   approaches it at the rate a coalescing root allows;
//! - order 2 in x and v, fitted by least squares over 6 step sizes, ±0.1,
//!   undamped and at ζ = 0.1;
//! - the leading coefficients of the period error and the algorithmic
//!   damping ratio at small Ω, measured, against their series expansions;
//! - bad parameters are typed errors.

use ode::OdeError;
use ode::fit::loglog_slope;
use ode::mechanical::{
    AlphaParams, DynMechStepper, MechCatalog, MechEntry, MechStepper, MechanicalSystem, Newmark,
    amplification, integrate_mechanical, properties, rho_infinity, small_omega_fit,
    systems::DampedOscillator,
};

fn boxed(s: Newmark) -> DynMechStepper {
    Box::new(s)
}

/// Every α-scheme setting the tests sweep, with ρ∞ from its closed form
/// written here (not read from the library).
fn settings() -> Vec<(String, DynMechStepper, f64)> {
    let mut v = Vec::new();
    for a in [-0.1f64, -0.2, -1.0 / 3.0] {
        let rho = (1.0 + a) / (1.0 - a);
        v.push((
            format!("hht {a}"),
            boxed(Newmark::hht_alpha(a, 1).unwrap()),
            rho,
        ));
    }
    for a in [-0.1f64, -0.5, -1.0] {
        let rho = (1.0 + a) / (1.0 - a);
        v.push((
            format!("wbz {a}"),
            boxed(Newmark::wbz_alpha(a, 1).unwrap()),
            rho,
        ));
    }
    for r in [0.0, 0.5, 0.8, 1.0] {
        v.push((
            format!("generalized {r}"),
            boxed(Newmark::generalized_alpha(r, 1).unwrap()),
            r,
        ));
    }
    v
}

#[test]
fn rho_infinity_matches_closed_forms_to_1e_6() {
    for (name, mut s, expect) in settings() {
        let r = rho_infinity(s.as_mut()).unwrap().unwrap();
        assert!(
            (r - expect).abs() < 1e-6,
            "{name}: measured ρ∞ {r} vs closed form {expect}"
        );
    }
}

/// The spectral radius at a large but finite Ω, from the stepped matrix,
/// tends to ρ∞: an m-fold root at Ω → ∞ splits like Ω^(−2/m), so from 10⁴
/// to 10⁶ the distance shrinks by (10²)^(2/3) ≈ 21.5 for a triple root
/// (measured 21.6 for ρ∞ = 0; asserted ≥ 15), more for simpler roots;
/// ρ(10⁶) is within 2·10⁻⁴ of ρ∞ for every setting.
#[test]
fn spectral_radius_at_1e6_approaches_rho_infinity() {
    for (name, mut s, expect) in settings() {
        let r4 = amplification(s.as_mut(), 1e4, 0.0).unwrap().spectral_radius;
        let r6 = amplification(s.as_mut(), 1e6, 0.0).unwrap().spectral_radius;
        let (d4, d6) = ((r4 - expect).abs(), (r6 - expect).abs());
        assert!(d6 < 2e-4, "{name}: ρ(1e6) = {r6} vs ρ∞ {expect}");
        assert!(
            d6 <= d4 / 15.0 || d6 < 1e-9,
            "{name}: |ρ − ρ∞| {d4:e} at 1e4, {d6:e} at 1e6"
        );
    }
}

/// Order in x and v over 6 step sizes against the closed-form damped
/// oscillator.
fn orders(s: &mut dyn MechStepper<dyn MechanicalSystem>, zeta: f64) -> (f64, f64) {
    const T: f64 = 3.0;
    let osc = DampedOscillator::new(2.0, zeta, 1.5);
    let (xe, ve) = osc.exact(T, 1.0, 0.7);
    let (mut h, mut ex, mut ev) = (vec![], vec![], vec![]);
    for k in 0..6 {
        let dt = T / (120 << k) as f64;
        s.reset();
        let (mut x, mut v) = ([1.0], [0.7]);
        integrate_mechanical(s, &osc, 0.0, T, dt, &mut x, &mut v, |_, _, _| {}).unwrap();
        h.push(dt);
        ex.push((x[0] - xe).abs());
        ev.push((v[0] - ve).abs());
    }
    (loglog_slope(&h, &ex), loglog_slope(&h, &ev))
}

#[test]
fn every_alpha_scheme_is_second_order_in_x_and_v() {
    for (name, mut s, _) in settings() {
        for zeta in [0.0, 0.1] {
            let (px, pv) = orders(s.as_mut(), zeta);
            assert!(
                (px - 2.0).abs() < 0.1 && (pv - 2.0).abs() < 0.1,
                "{name} ζ = {zeta}: orders x {px:.3}, v {pv:.3}"
            );
        }
    }
}

/// A custom α-weighting with γ ≠ ½ − αm + αf is first order, as the
/// library's `order()` says: the order condition is measured, not assumed.
#[test]
fn the_order_condition_is_sharp() {
    let p = AlphaParams::new(-0.1, 0.2, 0.3, 0.85).unwrap();
    assert_eq!(p.order(), 1);
    let mut s: DynMechStepper = Box::new(Newmark::with_params(p, 1, Default::default()).unwrap());
    let (px, pv) = orders(s.as_mut(), 0.0);
    assert!(
        (px - 1.0).abs() < 0.1 && (pv - 1.0).abs() < 0.1,
        "{px} {pv}"
    );
}

/// Measured leading terms of the period error and the algorithmic damping
/// against the series expansions, for every catalog scheme that has theory
/// and every α-setting above.
#[test]
fn small_omega_coefficients_match_theory() {
    let close = |m: f64, t: f64| (m - t).abs() <= 1e-3 * t.abs() + 1e-9;
    let mut checked = 0;
    for e in &MechCatalog::standard() {
        let p = properties(e).unwrap();
        if let Some(t) = p.period_error_theory {
            let m = p
                .period_error
                .unwrap_or_else(|| panic!("{}: no period fit", e.id));
            assert_eq!(m.power, t.power, "{}", e.id);
            assert!(
                close(m.coefficient, t.coefficient),
                "{}: {m:?} vs {t:?}",
                e.id
            );
            checked += 1;
        }
        if let Some(t) = p.damping_ratio_theory {
            let m = p
                .damping_ratio
                .unwrap_or_else(|| panic!("{}: no damping fit", e.id));
            assert_eq!(m.power, t.power, "{}", e.id);
            assert!(
                close(m.coefficient, t.coefficient),
                "{}: {m:?} vs {t:?}",
                e.id
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked}");
    // The same for settings outside the catalog, with theory written here:
    // Chung–Hulbert's generalized-α, T̄/T − 1 ≈ c₂Ω², ξ̄ ≈ c₃Ω³.
    for r in [0.0f64, 0.5, 1.0] {
        let mut s = Newmark::generalized_alpha(r, 1).unwrap();
        let f = small_omega_fit(&mut s).unwrap();
        let c2 = (11.0 * r.powi(4) + 8.0 * r.powi(3) - 6.0 * r * r + 8.0 * r + 11.0)
            / (24.0 * (1.0 + r).powi(4));
        let p = f.period_error.unwrap();
        assert!(
            p.power == 2 && close(p.coefficient, c2),
            "ρ∞ {r}: {p:?} vs {c2}"
        );
        let d = f.damping_ratio.unwrap();
        if r == 1.0 {
            assert!(d.is_zero(), "ρ∞ = 1 is non-dissipative: {d:?}");
        } else {
            let c3 = (1.0 - r).powi(3) / (2.0 * (1.0 + r).powi(3));
            assert!(
                d.power == 3 && close(d.coefficient, c3),
                "ρ∞ {r}: {d:?} vs {c3}"
            );
        }
    }
}

#[test]
fn bad_parameters_are_typed_errors() {
    let bad = |r: Result<AlphaParams, OdeError>, field: &str| match r {
        Err(OdeError::InvalidOption { name, .. }) => assert_eq!(name, field),
        other => panic!("{field}: {other:?}"),
    };
    for r in [-0.1, 1.1, f64::NAN, f64::INFINITY, -f64::INFINITY] {
        bad(AlphaParams::generalized(r), "rho_infinity");
        assert!(Newmark::generalized_alpha(r, 1).is_err());
    }
    for a in [0.1, -0.34, f64::NAN] {
        bad(AlphaParams::hht(a), "hht alpha");
        assert!(Newmark::hht_alpha(a, 1).is_err());
    }
    for a in [0.1, -1.1, f64::NAN] {
        bad(AlphaParams::wbz(a), "wbz alpha");
        assert!(Newmark::wbz_alpha(a, 1).is_err());
    }
    bad(AlphaParams::new(1.0, 0.0, 0.25, 0.5), "alpha_m");
    bad(AlphaParams::new(0.0, 1.5, 0.25, 0.5), "alpha_f");
    bad(AlphaParams::new(f64::NAN, 0.0, 0.25, 0.5), "alpha_m");
    bad(AlphaParams::new(0.0, 0.0, -0.25, 0.5), "beta");
    bad(AlphaParams::new(0.0, 0.0, 0.25, f64::INFINITY), "gamma");
    // The ends of the ranges are valid.
    for r in [0.0, 1.0] {
        assert!(AlphaParams::generalized(r).is_ok());
    }
    assert!(AlphaParams::hht(-1.0 / 3.0).is_ok() && AlphaParams::wbz(-1.0).is_ok());
    // Wrong carried length is an error, not a panic.
    let mut s: DynMechStepper = Box::new(Newmark::generalized_alpha(0.5, 2).unwrap());
    assert!(matches!(
        s.set_carried(&[1.0]),
        Err(OdeError::DimensionMismatch { .. })
    ));
}

/// A scheme registered by a user is analysed like a built-in one.
#[test]
fn a_registered_alpha_scheme_gets_its_theory_and_measurement() {
    let p = AlphaParams::generalized(0.3).unwrap();
    let mut cat = MechCatalog::empty();
    cat.register(MechEntry::alpha("ga_0_3", p, move |n| {
        Ok(Box::new(Newmark::with_params(p, n, Default::default())?))
    }));
    let props = properties(cat.get("ga_0_3").unwrap()).unwrap();
    assert_eq!(props.rho_infinity_theory, Some(0.3));
    assert!((props.rho_infinity.unwrap() - 0.3).abs() < 1e-6);
}
