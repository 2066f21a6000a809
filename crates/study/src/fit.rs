//! Small numerical helpers shared by the studies.

/// Least-squares slope of log(y) against log(x) over the pairs with both
/// positive and finite; `None` with fewer than two such pairs.
///
/// ```
/// let x = [0.1, 0.05, 0.025, 0.0125, 0.00625];
/// let y: Vec<f64> = x.iter().map(|h| 3.0 * h * h).collect();
/// assert!((study::fit::loglog_slope(&x, &y).unwrap() - 2.0).abs() < 1e-12);
/// ```
pub fn loglog_slope(x: &[f64], y: &[f64]) -> Option<f64> {
    let (x, y): (Vec<f64>, Vec<f64>) = x
        .iter()
        .zip(y)
        .filter(|(a, b)| a.is_finite() && b.is_finite() && **a > 0.0 && **b > 0.0)
        .unzip();
    // NaN only when all x coincide (or fewer than two pairs): no slope.
    let p = ode::fit::loglog_slope(&x, &y);
    (!p.is_nan()).then_some(p)
}

/// `n` points from `a` to `b` spaced evenly in log.
pub fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    if n < 2 {
        return vec![a];
    }
    let (la, lb) = (a.ln(), b.ln());
    (0..n)
        .map(|k| (la + (lb - la) * k as f64 / (n - 1) as f64).exp())
        .collect()
}

/// Bisect a sign change of the predicate: `good(a)` holds, `good(b)` does
/// not; returns the boundary to within `tol` (relative to |b|).
pub fn bisect(mut a: f64, mut b: f64, tol: f64, mut good: impl FnMut(f64) -> bool) -> f64 {
    for _ in 0..200 {
        if (b - a).abs() <= tol * b.abs().max(1e-300) {
            break;
        }
        let m = 0.5 * (a + b);
        if good(m) {
            a = m;
        } else {
            b = m;
        }
    }
    0.5 * (a + b)
}

/// Indices of the asymptotic fit window: starting from the finest step
/// (the end of `errs`), the contiguous run of successful points whose error
/// lies in `window`, skipping only points below the floor at the very end.
/// Contiguity keeps a coarse point whose error happens to pass through the
/// window (a sign change of the error) out of the fit.
///
/// ```
/// let e = [Some(1.0), Some(1e-4), Some(1.0), Some(1e-3), Some(1e-4), Some(1e-13)];
/// assert_eq!(study::fit::fine_window(&e, (1e-10, 1e-2)), vec![3, 4]);
/// ```
pub fn fine_window(errs: &[Option<f64>], window: (f64, f64)) -> Vec<usize> {
    let mut out = Vec::new();
    let mut started = false;
    for i in (0..errs.len()).rev() {
        match errs[i] {
            Some(e) if e >= window.0 && e <= window.1 => {
                started = true;
                out.push(i);
            }
            Some(e) if !started && e < window.0 => {}
            _ if started => break,
            _ => {}
        }
    }
    out.reverse();
    out
}

/// Indices of the fit window of a convergence sweep (`dts` decreasing):
/// from the first point with error ≤ `ceiling`, the contiguous run of points
/// that keep falling at least at half the expected rate (local slope
/// ≥ p/2) and stay ≥ `floor`. The run ends where the error stops falling —
/// at round-off, or at the tolerance floor of an implicit method's Newton
/// solve — so those points never bend the fit.
///
/// ```
/// let h = [0.4, 0.2, 0.1, 0.05, 0.025, 0.0125];
/// let e = [Some(4e-3), Some(1e-3), Some(2.5e-4), Some(6.25e-5), Some(5e-5), Some(6e-5)];
/// assert_eq!(study::fit::falling_window(&h, &e, 1e-3, 1e-12, 2.0), vec![1, 2, 3]);
/// ```
pub fn falling_window(
    dts: &[f64],
    errs: &[Option<f64>],
    ceiling: f64,
    floor: f64,
    p: f64,
) -> Vec<usize> {
    let Some(start) =
        (0..errs.len()).find(|&i| errs[i].is_some_and(|e| e <= ceiling && e >= floor))
    else {
        return Vec::new();
    };
    let mut out = vec![start];
    for i in start + 1..errs.len() {
        let (Some(e0), Some(e1)) = (errs[i - 1], errs[i]) else {
            break;
        };
        let slope = (e0 / e1).ln() / (dts[i - 1] / dts[i]).ln();
        // NaN slope (zero errors) ends the window too.
        if e1 < floor || slope.is_nan() || slope < 0.5 * p {
            break;
        }
        out.push(i);
    }
    out
}
