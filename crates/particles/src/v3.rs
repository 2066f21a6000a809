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
