//! Cubic Hermite interpolation from endpoint values and derivatives: the
//! dense output of fixed-step methods and of `trbdf2`.

/// y(tₙ + θh) ≈ h₀₀(θ) y₀ + h h₁₀(θ) f₀ + h₀₁(θ) y₁ + h h₁₁(θ) f₁ with the
/// Hermite basis h₀₀ = (1 + 2θ)(1 − θ)², h₁₀ = θ(1 − θ)², h₀₁ = θ²(3 − 2θ),
/// h₁₁ = θ²(θ − 1). Exact for cubics; interpolation error O(h⁴) for smooth
/// y, so it is order 3 between steps.
///
/// ```
/// // y = t³ on [0, 1]: exact.
/// let mut out = [0.0];
/// ode::adaptive::hermite_cubic(0.5, 1.0, &[0.0], &[0.0], &[1.0], &[3.0], &mut out);
/// assert!((out[0] - 0.125).abs() < 1e-15);
/// ```
pub fn hermite_cubic(
    theta: f64,
    h: f64,
    y0: &[f64],
    f0: &[f64],
    y1: &[f64],
    f1: &[f64],
    out: &mut [f64],
) {
    let t = theta;
    let u = 1.0 - t;
    let h00 = (1.0 + 2.0 * t) * u * u;
    let h10 = t * u * u * h;
    let h01 = t * t * (3.0 - 2.0 * t);
    let h11 = t * t * (t - 1.0) * h;
    for i in 0..out.len() {
        out[i] = h00 * y0[i] + h10 * f0[i] + h01 * y1[i] + h11 * f1[i];
    }
}
