//! Vector kernels of the explicit steppers, written for memory traffic:
//! on large states a step is bound by how often each vector streams
//! through the cache, so every linear combination is one pass over its
//! inputs, and the finiteness check rides along with the final update.

/// Elements per block: the output block stays in L1 while each stage
/// derivative is added to it, so every input vector is read exactly once.
const BLOCK: usize = 512;

/// Up to this length the per-block set-up (slicing, `memcpy`, vector loop
/// prologues) costs more than the arithmetic: plain element loops instead.
const SMALL: usize = 32;

/// `out = base + Σⱼ (h·wⱼ) kⱼ` (or `out += Σⱼ (h·wⱼ) kⱼ` when `base` is
/// `None`), where `kⱼ = k[j·n .. (j+1)·n]` and `terms` lists (j, wⱼ).
///
/// The additions happen in the order of `terms` for every element, so the
/// result is bitwise that of adding one term after the other.
pub(crate) fn combine(
    out: &mut [f64],
    base: Option<&[f64]>,
    terms: &[(usize, f64)],
    k: &[f64],
    h: f64,
) {
    let n = out.len();
    if n <= SMALL {
        for (i, o) in out.iter_mut().enumerate() {
            let mut acc = match base {
                Some(b) => b[i],
                None => *o,
            };
            for &(j, w) in terms {
                acc += h * w * k[j * n + i];
            }
            *o = acc;
        }
        return;
    }
    let mut start = 0;
    while start < n {
        let end = (start + BLOCK).min(n);
        let o = &mut out[start..end];
        if let Some(b) = base {
            o.copy_from_slice(&b[start..end]);
        }
        for &(j, w) in terms {
            let hw = h * w;
            let kj = &k[j * n + start..j * n + end];
            for (oi, ki) in o.iter_mut().zip(kj) {
                *oi += hw * ki;
            }
        }
        start = end;
    }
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
pub(crate) fn update_checked(y: &mut [f64], mut f: impl FnMut(usize, &mut [f64])) -> bool {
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
        combine(y, None, terms, k, h);
        return y.iter().all(|v| v.is_finite());
    }
    update_checked(y, |start, blk| {
        for &(j, w) in terms {
            let hw = h * w;
            let kj = &k[j * n + start..j * n + start + blk.len()];
            for (oi, ki) in blk.iter_mut().zip(kj) {
                *oi += hw * ki;
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combine_matches_term_by_term_addition() {
        let n = 1300; // more than two blocks, with a ragged end
        let k: Vec<f64> = (0..3 * n).map(|i| (i as f64 * 0.37).sin()).collect();
        let base: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
        let terms = [(0, 0.25), (2, -1.5)];
        let mut out = vec![f64::NAN; n];
        combine(&mut out, Some(&base), &terms, &k, 0.1);
        let mut acc = base.clone();
        combine(&mut acc, None, &terms, &k, 0.1);
        let mut acc2 = base.clone();
        assert!(accumulate_checked(&mut acc2, &terms, &k, 0.1));
        assert_eq!(acc, acc2);
        acc2[n - 1] = f64::INFINITY;
        assert!(!accumulate_checked(&mut acc2, &[], &k, 0.1));
        for i in 0..n {
            let want = base[i] + 0.1 * 0.25 * k[i] + 0.1 * -1.5 * k[2 * n + i];
            assert_eq!(out[i], want);
            assert_eq!(acc[i], want);
        }
    }

    #[test]
    fn finiteness_is_found_in_every_position() {
        for n in [1, 7, 8, 9, 100] {
            let mut y = vec![1.0; n];
            assert!(all_finite(&y));
            for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                for i in 0..n {
                    y[i] = bad;
                    assert!(!all_finite(&y));
                    let ok = update_checked(&mut y, |_, _| {});
                    assert!(!ok, "n = {n}, i = {i}");
                    y[i] = 1.0;
                }
            }
        }
    }
}
