//! Vector kernels of the explicit steppers, written for memory traffic:
//! on large states a step is bound by how often each vector streams
//! through the cache, so every linear combination is one fused pass over
//! its inputs, and the finiteness check rides along with the final update.

/// Elements per block of the final update: the block is tested for
/// finiteness while it is still in L1.
const BLOCK: usize = 1024;

/// Up to this length slicing and vector-loop set-up cost more than the
/// arithmetic: plain element loops instead.
pub(crate) const SMALL: usize = 32;

/// Terms fused into one pass; longer combinations take several passes of
/// up to this many terms (the output stays the running sum).
const FUSE: usize = 4;

/// `out[i] = (base[i] or out[i]) + Σⱼ wⱼ ksⱼ[i]`, the sum taken term after
/// term; `N` is a compile-time constant so the inner sum unrolls and the
/// element loop vectorises.
fn fused<const N: usize>(out: &mut [f64], base: Option<&[f64]>, ks: [&[f64]; N], ws: [f64; N]) {
    let n = out.len();
    // Re-slicing to the common length lets the compiler drop bounds checks.
    let ks = ks.map(|k| &k[..n]);
    match base {
        Some(b) => {
            let b = &b[..n];
            for i in 0..n {
                let mut acc = b[i];
                for j in 0..N {
                    acc += ws[j] * ks[j][i];
                }
                out[i] = acc;
            }
        }
        None => {
            for o in out.iter_mut().enumerate() {
                let (i, o) = o;
                let mut acc = *o;
                for j in 0..N {
                    acc += ws[j] * ks[j][i];
                }
                *o = acc;
            }
        }
    }
}

/// `out = base + Σⱼ (h·wⱼ) kⱼ` (or `out += Σⱼ (h·wⱼ) kⱼ` when `base` is
/// `None`), where `kⱼ = k[j·len + start ..][..out.len()]`, `len` the state
/// dimension and `terms` lists (j, wⱼ). `start` offsets into every kⱼ so a
/// block of the state can be updated on its own.
///
/// The additions happen in the order of `terms` for every element, with
/// the products (h·wⱼ)·kⱼ, so the result is bitwise that of adding one
/// term after the other.
#[inline]
pub(crate) fn combine_at(
    out: &mut [f64],
    base: Option<&[f64]>,
    terms: &[(usize, f64)],
    k: &[f64],
    len: usize,
    start: usize,
    h: f64,
) {
    let m = out.len();
    if m <= SMALL {
        return combine_small(out, base, terms, &k[start..], len, h);
    }
    combine_large(out, base, terms, k, len, start, h)
}

/// [`combine_at`] for short slices: element loops, no set-up.
#[inline(always)]
fn combine_small(
    out: &mut [f64],
    base: Option<&[f64]>,
    terms: &[(usize, f64)],
    k: &[f64],
    len: usize,
    h: f64,
) {
    for (i, o) in out.iter_mut().enumerate() {
        let mut acc = match base {
            Some(b) => b[i],
            None => *o,
        };
        for &(j, w) in terms {
            acc += h * w * k[j * len + i];
        }
        *o = acc;
    }
}

/// [`combine_at`] for long slices: groups of up to [`FUSE`] terms, each one
/// vectorised pass.
#[inline(never)]
fn combine_large(
    out: &mut [f64],
    base: Option<&[f64]>,
    terms: &[(usize, f64)],
    k: &[f64],
    len: usize,
    start: usize,
    h: f64,
) {
    let m = out.len();
    let kj = |j: usize| &k[j * len + start..j * len + start + m];
    let mut base = base;
    if terms.is_empty() {
        if let Some(b) = base {
            out.copy_from_slice(b);
        }
        return;
    }
    for group in terms.chunks(FUSE) {
        match *group {
            [(a, wa)] => fused(out, base, [kj(a)], [h * wa]),
            [(a, wa), (b, wb)] => fused(out, base, [kj(a), kj(b)], [h * wa, h * wb]),
            [(a, wa), (b, wb), (c, wc)] => {
                fused(out, base, [kj(a), kj(b), kj(c)], [h * wa, h * wb, h * wc])
            }
            [(a, wa), (b, wb), (c, wc), (d, wd)] => fused(
                out,
                base,
                [kj(a), kj(b), kj(c), kj(d)],
                [h * wa, h * wb, h * wc, h * wd],
            ),
            _ => unreachable!("chunks of at most FUSE = 4 terms"),
        }
        // Later groups add to the running sum in `out`.
        base = None;
    }
}

/// [`combine_at`] over a whole state.
#[inline]
pub(crate) fn combine(
    out: &mut [f64],
    base: Option<&[f64]>,
    terms: &[(usize, f64)],
    k: &[f64],
    h: f64,
) {
    let n = out.len();
    combine_at(out, base, terms, k, n, 0, h)
}

/// A zeroed workspace of `len` values. glibc's `calloc` (what `vec![0.0;
/// len]` calls) skips the thread cache and costs several times a `malloc`,
/// which shows in the fixed cost of a small solve; small blocks are
/// therefore allocated and filled, while large ones keep `calloc`, whose
/// fresh pages are zero for free.
#[inline]
pub(crate) fn zeroed(len: usize) -> Vec<f64> {
    if len * std::mem::size_of::<f64>() <= 32 * 1024 {
        let mut v = Vec::with_capacity(len);
        v.resize(len, 0.0);
        v
    } else {
        vec![0.0; len]
    }
}

/// `true` if dt is finite and > 0, as [`crate::error::check_dt`] accepts.
/// dt − dt is 0 exactly when dt is finite (NaN for ±∞ and NaN): two float
/// compares per step instead of `is_finite`'s bit classification, which
/// LLVM keeps even when written as dt < ∞.
#[inline(always)]
#[allow(clippy::eq_op)] // dt − dt is the finiteness test, not a mistake.
pub(crate) fn dt_ok(dt: f64) -> bool {
    dt > 0.0 && dt - dt == 0.0
}

/// `true` if every entry is finite. v·0 is 0 for finite v and NaN
/// otherwise; summing in eight independent lanes lets the loop vectorise
/// (a single running sum would be a serial chain of dependent adds).
pub(crate) fn all_finite(y: &[f64]) -> bool {
    let mut lanes = [0.0f64; 8];
    let chunks = y.chunks_exact(8);
    let rest = chunks.remainder();
    for c in chunks {
        for (l, v) in lanes.iter_mut().zip(c) {
            *l += v * 0.0;
        }
    }
    for (l, v) in lanes.iter_mut().zip(rest) {
        *l += v * 0.0;
    }
    lanes.iter().sum::<f64>() == 0.0
}

/// Runs `f(offset, block)` over consecutive blocks of `y` and tests each
/// block for finiteness while it is still in L1, so the check costs no
/// extra pass over memory. Returns `true` if every entry ended finite.
#[inline]
pub(crate) fn update_checked(y: &mut [f64], mut f: impl FnMut(usize, &mut [f64])) -> bool {
    // A short state is one block in L1 anyway: no blocking, no lane set-up.
    if y.len() <= SMALL {
        f(0, y);
        return y.iter().all(|v| v.is_finite());
    }
    let mut ok = true;
    for (b, blk) in y.chunks_mut(BLOCK).enumerate() {
        f(b * BLOCK, blk);
        ok &= all_finite(blk);
    }
    ok
}

/// `y += Σⱼ (h·wⱼ) kⱼ` in place, then the finiteness check of the result,
/// in one pass (see [`combine`], [`update_checked`]).
pub(crate) fn accumulate_checked(y: &mut [f64], terms: &[(usize, f64)], k: &[f64], h: f64) -> bool {
    let n = y.len();
    if n <= SMALL {
        combine_at(y, None, terms, k, n, 0, h);
        return y.iter().all(|v| v.is_finite());
    }
    update_checked(y, |start, blk| combine_at(blk, None, terms, k, n, start, h))
}

/// `out = base + Σⱼ (h·wⱼ) kⱼ`, then the finiteness check of the result,
/// in one pass: the out-of-place [`accumulate_checked`], bitwise
/// [`combine`].
pub(crate) fn combine_checked(
    out: &mut [f64],
    base: &[f64],
    terms: &[(usize, f64)],
    k: &[f64],
    h: f64,
) -> bool {
    let n = out.len();
    if n <= SMALL {
        combine_at(out, Some(base), terms, k, n, 0, h);
        return out.iter().all(|v| v.is_finite());
    }
    update_checked(out, |start, blk| {
        let b = &base[start..start + blk.len()];
        combine_at(blk, Some(b), terms, k, n, start, h)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combine_matches_term_by_term_addition() {
        // Small (element loops) and large (fused, blocked, ragged end).
        for n in [3, 2600] {
            combine_case(n);
        }
    }

    fn combine_case(n: usize) {
        let k: Vec<f64> = (0..7 * n).map(|i| (i as f64 * 0.37).sin()).collect();
        let base: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
        let all = [
            (0, 0.25),
            (2, -1.5),
            (1, 0.5),
            (6, 2.0),
            (3, -0.125),
            (5, 1.0 / 3.0),
        ];
        for len in 0..=all.len() {
            let terms = &all[..len];
            let mut out = vec![f64::NAN; n];
            combine(&mut out, Some(&base), terms, &k, 0.1);
            let mut acc = base.clone();
            combine(&mut acc, None, terms, &k, 0.1);
            let mut acc2 = base.clone();
            assert!(accumulate_checked(&mut acc2, terms, &k, 0.1));
            let mut out2 = vec![f64::NAN; n];
            assert!(combine_checked(&mut out2, &base, terms, &k, 0.1));
            assert_eq!(out2, out);
            for i in 0..n {
                let mut want = base[i];
                for &(j, w) in terms {
                    want += 0.1 * w * k[j * n + i];
                }
                assert_eq!(out[i], want, "{len} terms, i = {i}");
                assert_eq!(acc[i], want);
                assert_eq!(acc2[i], want);
            }
            acc2[n - 1] = f64::INFINITY;
            assert!(!accumulate_checked(&mut acc2, terms, &k, 0.1));
            // A non-finite base entry in the last block shows in the result.
            let mut bad = base.clone();
            bad[n - 1] = f64::NAN;
            assert!(!combine_checked(&mut out2, &bad, terms, &k, 0.1));
        }
    }

    #[test]
    fn dt_ok_is_check_dt() {
        let cases = [
            1.0,
            1e-310,
            f64::MAX,
            0.0,
            -0.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ];
        for dt in cases {
            assert_eq!(dt_ok(dt), crate::error::check_dt(dt).is_ok(), "dt = {dt}");
        }
    }

    #[test]
    fn finiteness_is_found_in_every_position() {
        for n in [1, 7, 8, 9, 100, 2049] {
            let mut y = vec![1.0; n];
            assert!(all_finite(&y));
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for i in [0, n / 2, n - 1] {
                    y[i] = bad;
                    assert!(!all_finite(&y));
                    assert!(!update_checked(&mut y, |_, _| {}), "n = {n}, i = {i}");
                    y[i] = 1.0;
                }
            }
        }
    }
}
