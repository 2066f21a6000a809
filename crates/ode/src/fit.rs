//! Measured orders of accuracy: the least-squares slope of a log-log
//! convergence sweep (lecture slide "Forward Euler: Accuracy": a p-th order
//! method's total error is O(Δtᵖ), a line of slope p against Δt on log-log
//! axes).

/// Least-squares slope p of ln y = p ln x + c over all pairs (x ascending or
/// descending alike): the measured order of a sweep of errors `y` against
/// step sizes `x`.
///
/// p = Σ(ln xᵢ − m_x)(ln yᵢ − m_y) / Σ(ln xᵢ − m_x)², with m the means of the
/// logarithms. A zero, negative or non-finite value, or fewer than two
/// distinct x, make the result NaN, so an order check on it fails rather
/// than passes.
///
/// ```
/// let dt = [0.1, 0.05, 0.025, 0.0125, 0.00625];
/// let err: Vec<f64> = dt.iter().map(|h| 3.0 * h * h).collect();
/// assert!((ode::fit::loglog_slope(&dt, &err) - 2.0).abs() < 1e-12);
/// assert!(ode::fit::loglog_slope(&dt, &[1.0, 0.0, 1.0, 1.0, 1.0]).is_nan());
/// ```
#[track_caller]
pub fn loglog_slope(x: &[f64], y: &[f64]) -> f64 {
    assert_eq!(x.len(), y.len(), "as many values as step sizes");
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let (mx, my) = (lx.iter().sum::<f64>() / n, ly.iter().sum::<f64>() / n);
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}
