//! Butcher tableaus of the implicit methods, with their stability facts.
//!
//! The order claimed by each tableau is verified against the Runge–Kutta
//! order conditions by [`Tableau::new`].

use crate::stepper::StabilityProperties;
use crate::tableau::Tableau;

const A_AND_L: StabilityProperties = StabilityProperties {
    a_stable: true,
    l_stable: true,
};
const A_ONLY: StabilityProperties = StabilityProperties {
    a_stable: true,
    l_stable: false,
};

/// Backward Euler, yₙ₊₁ = yₙ + Δt f(tₙ₊₁, yₙ₊₁) (slide "Backward Euler"):
/// A = (1), b = (1), c = (1). Order 1; R(z) = 1/(1 − z), A- and L-stable
/// (slide "Backward Euler: Stability": "works for all Δt").
pub fn backward_euler() -> (Tableau, StabilityProperties) {
    let t = Tableau::new("backward_euler", 1, vec![vec![1.0]], vec![1.0], vec![1.0])
        .expect("backward Euler tableau is valid");
    (t, A_AND_L)
}

/// Trapezoidal rule, yₙ₊₁ = yₙ + Δt (f(tₙ, yₙ) + f(tₙ₊₁, yₙ₊₁))/2 (slide
/// "Trapezoidal Rule"): an explicit first stage, A = [[0, 0], [½, ½]],
/// b = [½, ½], c = [0, 1]. Order 2; R(z) = (1 + z/2)/(1 − z/2), A-stable
/// but R(−∞) = −1 ("sometimes bad oscillatory behavior if Δt is too big").
pub fn trapezoidal() -> (Tableau, StabilityProperties) {
    let t = Tableau::new(
        "trapezoidal",
        2,
        vec![vec![0.0, 0.0], vec![0.5, 0.5]],
        vec![0.5, 0.5],
        vec![0.0, 1.0],
    )
    .expect("trapezoidal tableau is valid");
    (t, A_ONLY)
}

/// Implicit midpoint rule, yₙ₊₁ = yₙ + Δt f(tₙ + Δt/2, (yₙ + yₙ₊₁)/2):
/// A = (½), b = (1), c = (½). Order 2 (symplectic); same R(z) as the
/// trapezoidal rule, A-stable, not L-stable.
pub fn implicit_midpoint() -> (Tableau, StabilityProperties) {
    let t = Tableau::new(
        "implicit_midpoint",
        2,
        vec![vec![0.5]],
        vec![1.0],
        vec![0.5],
    )
    .expect("implicit midpoint tableau is valid");
    (t, A_ONLY)
}

/// Alexander's 2-stage SDIRK (R. Alexander, SIAM J. Numer. Anal. 14, 1977),
/// γ = 1 − 1/√2: A = [[γ, 0], [1 − γ, γ]], b = [1 − γ, γ], c = [γ, 1].
/// Order 2, stiffly accurate (b = last row of A), hence L-stable:
/// R(z) = (1 + (1 − 2γ)z)/(1 − γz)², R(∞) = 0.
pub fn sdirk2() -> (Tableau, StabilityProperties) {
    let g = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
    let t = Tableau::new(
        "sdirk2",
        2,
        vec![vec![g, 0.0], vec![1.0 - g, g]],
        vec![1.0 - g, g],
        vec![g, 1.0],
    )
    .expect("sdirk2 tableau is valid");
    (t, A_AND_L)
}

/// The SDIRK diagonal γ of Alexander's 3-stage order-3 method: the root in
/// (1/3, 1/2) of γ³ − 3γ² + 3γ/2 − 1/6 = 0, ≈ 0.43586652150845899942.
pub const SDIRK3_GAMMA: f64 = 0.435_866_521_508_458_999_416_019_451_193_56;

/// Alexander's 3-stage SDIRK of order 3 (Alexander 1977; Hairer & Wanner,
/// *Solving ODEs II*, Sec. IV.6), γ = [`SDIRK3_GAMMA`]:
/// c = (γ, (1 + γ)/2, 1), a₂₁ = (1 − γ)/2,
/// a₃₁ = b₁ = (−6γ² + 16γ − 1)/4, a₃₂ = b₂ = (6γ² − 20γ + 5)/4, b₃ = γ.
/// Stiffly accurate and A-stable, hence L-stable.
pub fn sdirk3() -> (Tableau, StabilityProperties) {
    let g = SDIRK3_GAMMA;
    let b1 = (-6.0 * g * g + 16.0 * g - 1.0) / 4.0;
    let b2 = (6.0 * g * g - 20.0 * g + 5.0) / 4.0;
    let t = Tableau::new(
        "sdirk3",
        3,
        vec![
            vec![g, 0.0, 0.0],
            vec![(1.0 - g) / 2.0, g, 0.0],
            vec![b1, b2, g],
        ],
        vec![b1, b2, g],
        vec![g, (1.0 + g) / 2.0, 1.0],
    )
    .expect("sdirk3 tableau is valid");
    (t, A_AND_L)
}

/// ESDIRK4(3)6L\[2\]SA of Kennedy & Carpenter (*Additive Runge–Kutta schemes
/// for convection–diffusion–reaction equations*, Appl. Numer. Math. 44
/// (2003) 139–181), the implicit half of their ARK4(3)6L\[2\]SA pair (SUNDIALS
/// `ARK436L2SA_DIRK_6_3_4`, the implicit part of Julia's `KenCarp4`): six
/// stages, an explicit first stage, γ = ¼ on the rest of the diagonal,
/// stiffly accurate (b = last row of A). Order 4 with an embedded order-3
/// b̂; L-stable, the embedding A-stable. Both orders are verified against
/// the order conditions here.
pub fn esdirk436() -> (Tableau, StabilityProperties) {
    let g = 0.25;
    let b = vec![
        82889.0 / 524892.0,
        0.0,
        15625.0 / 83664.0,
        69875.0 / 102672.0,
        -2260.0 / 8211.0,
        g,
    ];
    let b_hat = vec![
        4586570599.0 / 29645900160.0,
        0.0,
        178811875.0 / 945068544.0,
        814220225.0 / 1159782912.0,
        -3700637.0 / 11593932.0,
        61727.0 / 225920.0,
    ];
    let a = vec![
        vec![0.0; 6],
        vec![g, g, 0.0, 0.0, 0.0, 0.0],
        vec![8611.0 / 62500.0, -1743.0 / 31250.0, g, 0.0, 0.0, 0.0],
        vec![
            5012029.0 / 34652500.0,
            -654441.0 / 2922500.0,
            174375.0 / 388108.0,
            g,
            0.0,
            0.0,
        ],
        vec![
            15267082809.0 / 155376265600.0,
            -71443401.0 / 120774400.0,
            730878875.0 / 902184768.0,
            2285395.0 / 8070912.0,
            g,
            0.0,
        ],
        b.clone(),
    ];
    let c = vec![0.0, 0.5, 83.0 / 250.0, 31.0 / 50.0, 17.0 / 20.0, 1.0];
    let t = Tableau::new("esdirk", 4, a, b, c)
        .and_then(|t| t.with_embedded(b_hat, 3))
        .expect("published ESDIRK4(3)6L[2]SA coefficients satisfy their order conditions");
    (t, A_AND_L)
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_complex::Complex64;

    #[test]
    fn sdirk3_gamma_is_the_l_stability_root() {
        let g = SDIRK3_GAMMA;
        assert!((g.powi(3) - 3.0 * g * g + 1.5 * g - 1.0 / 6.0).abs() < 1e-15);
    }

    #[test]
    fn l_stable_tableaus_vanish_at_infinity_and_trapezoid_tends_to_minus_one() {
        let far = Complex64::new(-1e12, 0.0);
        for (t, p) in [backward_euler(), sdirk2(), sdirk3(), esdirk436()] {
            assert!(p.l_stable);
            assert!(t.stability(far).unwrap().norm() < 1e-6, "{}", t.id());
        }
        // ESDIRK: R(z) = O(1/z), the rate of an L-stable method whose R has
        // numerator degree one below its denominator's.
        let (t, _) = esdirk436();
        let r3 = t.stability(Complex64::new(-1e3, 0.0)).unwrap().norm();
        let r5 = t.stability(Complex64::new(-1e5, 0.0)).unwrap().norm();
        assert!(r5 < 1e-3 && (r3 / r5 - 100.0).abs() < 5.0, "{r3:e} {r5:e}");
        // Moderate |z|: z bᵀ(I − zA)⁻¹𝟙 cancels against 1 in floating point.
        let z = Complex64::new(-1e6, 0.0);
        let r = trapezoidal().0.stability(z).unwrap();
        let exact = (1.0 + z / 2.0) / (1.0 - z / 2.0);
        assert!((r - exact).norm() < 1e-8 && (r.re + 1.0).abs() < 1e-5);
    }

    #[test]
    fn sdirk2_r_matches_the_closed_form() {
        let g = 1.0 - std::f64::consts::FRAC_1_SQRT_2;
        let (t, _) = sdirk2();
        for z in [Complex64::new(-3.0, 1.0), Complex64::new(0.5, -2.0)] {
            let exact = (1.0 + (1.0 - 2.0 * g) * z) / ((1.0 - g * z) * (1.0 - g * z));
            assert!((t.stability(z).unwrap() - exact).norm() < 1e-13);
        }
    }
}
