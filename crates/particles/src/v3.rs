//! Three-vector helpers on `[f64; 3]` (positions are stored flat, three
//! numbers per particle, so plain arrays are the natural unit).

/// A 3-vector.
pub type V3 = [f64; 3];

#[inline]
pub(crate) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
#[inline]
pub(crate) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
#[inline]
pub(crate) fn scale(s: f64, a: V3) -> V3 {
    [s * a[0], s * a[1], s * a[2]]
}
#[inline]
pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
#[inline]
pub(crate) fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
#[inline]
pub(crate) fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}
#[inline]
pub(crate) fn get(x: &[f64], i: usize) -> V3 {
    [x[3 * i], x[3 * i + 1], x[3 * i + 2]]
}
#[inline]
pub(crate) fn set(x: &mut [f64], i: usize, a: V3) {
    x[3 * i] = a[0];
    x[3 * i + 1] = a[1];
    x[3 * i + 2] = a[2];
}
#[inline]
pub(crate) fn add_to(x: &mut [f64], i: usize, a: V3) {
    x[3 * i] += a[0];
    x[3 * i + 1] += a[1];
    x[3 * i + 2] += a[2];
}
/// Add `a` at particle i and −a at j: a pair force, equal and opposite.
#[inline]
pub(crate) fn add_pair(x: &mut [f64], i: usize, j: usize, a: V3) {
    add_to(x, i, a);
    add_to(x, j, scale(-1.0, a));
}

/// A 3×3 matrix, rows first.
pub type M3 = [[f64; 3]; 3];

/// The identity matrix.
pub(crate) const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// A·b.
#[inline]
pub(crate) fn mul(a: &M3, b: V3) -> V3 {
    [dot(a[0], b), dot(a[1], b), dot(a[2], b)]
}

/// Aᵀ·b.
#[inline]
pub(crate) fn mul_t(a: &M3, b: V3) -> V3 {
    [
        a[0][0] * b[0] + a[1][0] * b[1] + a[2][0] * b[2],
        a[0][1] * b[0] + a[1][1] * b[1] + a[2][1] * b[2],
        a[0][2] * b[0] + a[1][2] * b[1] + a[2][2] * b[2],
    ]
}

/// Rotation by the angle |θ| about θ/|θ| (Rodrigues' formula
/// R = I + sin|θ| K + (1 − cos|θ|) K², K the cross-product matrix of the
/// unit axis).
pub(crate) fn rotation(theta: V3) -> M3 {
    let a = norm(theta);
    if a == 0.0 {
        return IDENTITY;
    }
    let k = scale(1.0 / a, theta);
    let (s, c) = a.sin_cos();
    let kk = [[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]];
    let mut r = IDENTITY;
    for (i, row) in r.iter_mut().enumerate() {
        for (j, e) in row.iter_mut().enumerate() {
            let k2: f64 = (0..3).map(|l| kk[i][l] * kk[l][j]).sum();
            *e += s * kk[i][j] + (1.0 - c) * k2;
        }
    }
    r
}

/// Largest absolute coordinate.
#[inline]
pub(crate) fn max_abs(a: V3) -> f64 {
    a[0].abs().max(a[1].abs()).max(a[2].abs())
}
