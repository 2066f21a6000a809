//! Linear stability of BDF1–7 and NDF1–5, against the literature and
//! against the recurrences themselves.
//!
//! Literature (Hairer & Wanner, *Solving ODEs II*, §V.2, Table 2.3; Shampine
//! & Reichelt, *The MATLAB ODE Suite*, Table 1): A(α) of BDF1–6 is 90°, 90°,
//! 86.03°, 73.35°, 51.84°, 17.84°; of NDF1–5 90°, 90°, 80°, 66°, 51°
//! (published truncated to the degree: the same table gives BDF5 as 51°).
//! BDF1–6 are zero-stable, BDF7 is not.

use num_complex::Complex64;
use ode::multistep::Lmm;

#[test]
fn bdf_angles_match_hairer_wanner() {
    let want = [90.0, 90.0, 86.03, 73.35, 51.84, 17.84];
    for (k, w) in (1..=6).zip(want) {
        let a = Lmm::bdf(k).alpha_degrees();
        assert!((a - w).abs() < 0.01, "BDF{k}: α = {a:.4}°, published {w}°");
    }
}

#[test]
fn ndf_angles_match_shampine_reichelt() {
    let want = [90.0, 90.0, 80.0, 66.0, 51.0];
    for (k, w) in (1..=5).zip(want) {
        let a = Lmm::ndf(k).alpha_degrees();
        assert!(
            a >= w - 1e-9 && a < w + 1.0,
            "NDF{k}: α = {a:.3}°, published {w}° (truncated)"
        );
    }
}

#[test]
fn zero_stability_ends_at_bdf7() {
    for k in 1..=6 {
        assert!(Lmm::bdf(k).zero_stable(), "BDF{k}");
    }
    assert!(
        !Lmm::bdf(7).zero_stable(),
        "BDF7 must violate the root condition"
    );
    for k in 1..=5 {
        assert!(Lmm::ndf(k).zero_stable(), "NDF{k}");
    }
}

#[test]
fn the_whole_negative_real_axis_is_stable() {
    for k in 1..=6 {
        assert_eq!(Lmm::bdf(k).real_axis_left(), None, "BDF{k}");
    }
    for k in 1..=5 {
        assert_eq!(Lmm::ndf(k).real_axis_left(), None, "NDF{k}");
    }
}

/// Run the recurrence Σ aᵢ y_{n+1−i} = z y_{n+1} from random start values
/// and measure its growth per step; it must match the largest root of
/// ρ(ζ) − zσ(ζ) (an independent computation: no roots involved).
fn stepped_growth(m: &Lmm, z: Complex64, steps: usize) -> f64 {
    let a = m.coefficients();
    let s = a.len() - 1;
    let mut hist: Vec<Complex64> = (0..s)
        .map(|i| Complex64::new(1.0 + 0.3 * i as f64, 0.7 - 0.2 * i as f64))
        .collect();
    let mut log_growth = 0.0;
    for _ in 0..steps {
        // (a₀ − z) y_{n+1} = −Σ_{i≥1} aᵢ y_{n+1−i}; hist[0] is y_n.
        let rhs: Complex64 = (1..=s).map(|i| -a[i] * hist[i - 1]).sum();
        let next = rhs / (a[0] - z);
        hist.rotate_right(1);
        hist[0] = next;
        // Renormalize to keep the numbers finite, keeping the log.
        let norm = hist.iter().map(|v| v.norm()).fold(0.0, f64::max);
        log_growth += norm.ln();
        for v in hist.iter_mut() {
            *v /= norm;
        }
    }
    (log_growth / steps as f64).exp()
}

#[test]
fn spectral_radius_matches_the_stepped_recurrence() {
    let zs = [
        Complex64::new(-1.0, 0.0),
        Complex64::new(-10.0, 5.0),
        Complex64::new(0.5, 0.0),
        Complex64::new(-0.3, 2.0),
        Complex64::new(2.0, 1.0),
    ];
    for m in (1..=6).map(Lmm::bdf).chain((1..=5).map(Lmm::ndf)) {
        for &z in &zs {
            let r = m.spectral_radius(z);
            let g = stepped_growth(&m, z, 4000);
            assert!(
                (g / r - 1.0).abs() < 2e-3,
                "{}{} at z = {z}: roots {r}, stepped {g}",
                m.id(),
                m.order
            );
        }
    }
}

#[test]
fn the_locus_is_where_a_root_sits_on_the_unit_circle() {
    for m in (1..=6).map(Lmm::bdf).chain((1..=5).map(Lmm::ndf)) {
        for i in 1..40 {
            let th = std::f64::consts::PI * i as f64 / 40.0;
            let z = m.locus(th);
            // ζ = e^{iθ} is a root of ρ(ζ) − zσ(ζ) by construction; the
            // largest root is then at least 1.
            let has = m
                .roots(z)
                .iter()
                .any(|r| (r - Complex64::from_polar(1.0, th)).norm() < 1e-7);
            assert!(has, "{}{} θ = {th}", m.id(), m.order);
        }
    }
}

/// The catalog's `bdf` and `ndf` expose their fixed-step formula, so a
/// study that finds no R(z) can fall back to the locus: the formula's
/// order is the method's order and its largest root at z = 0 is the
/// principal root 1 (consistency).
#[test]
fn catalog_multistep_methods_expose_their_formula() {
    let cat = ode::Catalog::standard();
    for id in ["bdf", "ndf"] {
        let m = cat.build(id, 3).expect("in the catalog");
        assert!(m.stability(Complex64::new(-1.0, 0.0)).is_none());
        let lmm = m.linear_multistep().expect("a multistep formula");
        assert_eq!(lmm.order as u32, m.order(), "{id}");
        let r0 = lmm.spectral_radius(Complex64::new(0.0, 0.0));
        assert!((r0 - 1.0).abs() < 1e-9, "{id}: ρ(0) = {r0}");
    }
}
