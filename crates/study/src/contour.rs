//! Contour paths of a level set {(x, y) : level(x, y) ≤ 0} on a chart
//! window, by marching squares.
//!
//! The grid is padded by one ring of nodes that count as outside and sit
//! on the window's edge, so every contour closes: a region cut by the
//! window is closed along the window border. Segments are oriented with
//! the set on their left (counter-clockwise around a region, clockwise
//! around a hole), the saddle cells are split by the value at the cell
//! centre, and segments are chained through the grid edge they share into
//! closed loops. Each loop gets its nesting depth (how many other loops
//! contain it), so a painter can fill depth 0, 2, … with the region's
//! colour and depth 1, 3, … with the background: holes and islands inside
//! holes come out right without a fill rule.
//!
//! ```
//! // The unit disc on [−2, 2]²: one loop of area ≈ π, depth 0.
//! let r = study::contour::region((-2.0, 2.0), (-2.0, 2.0), 100, |x, y| x * x + y * y - 1.0);
//! assert_eq!(r.loops.len(), 1);
//! let area = study::contour::signed_area(&r.loops[0].1);
//! assert!((area - std::f64::consts::PI).abs() < 0.01, "{area}");
//! ```

use std::collections::HashMap;

/// The traced level set.
#[derive(Debug, Clone, Default)]
pub struct RegionPaths {
    /// Closed loops (last point not repeated) with their nesting depth.
    pub loops: Vec<(usize, Vec<(f64, f64)>)>,
    /// The contour lines themselves, without the pieces that run along the
    /// window border.
    pub outline: Vec<Vec<(f64, f64)>>,
}

/// Shoelace area of a closed polygon (positive counter-clockwise).
pub fn signed_area(p: &[(f64, f64)]) -> f64 {
    let n = p.len();
    (0..n)
        .map(|i| {
            let (a, b) = (p[i], p[(i + 1) % n]);
            a.0 * b.1 - b.0 * a.1
        })
        .sum::<f64>()
        * 0.5
}

/// Even–odd point-in-polygon test.
pub fn contains(poly: &[(f64, f64)], q: (f64, f64)) -> bool {
    let n = poly.len();
    let mut inside = false;
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.1 > q.1) != (b.1 > q.1) {
            let x = a.0 + (q.1 - a.1) * (b.0 - a.0) / (b.1 - a.1);
            if q.0 < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Ramer–Douglas–Peucker: drop the points of a polyline that lie within
/// `tol` of the chord of their neighbours (the straight runs along the
/// window border and the sub-pixel wiggles of the grid), keeping the ends.
pub fn simplify(p: &[(f64, f64)], tol: f64) -> Vec<(f64, f64)> {
    if p.len() < 3 {
        return p.to_vec();
    }
    let mut keep = vec![false; p.len()];
    keep[0] = true;
    keep[p.len() - 1] = true;
    let mut stack = vec![(0usize, p.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        let (pa, pb) = (p[a], p[b]);
        let (dx, dy) = (pb.0 - pa.0, pb.1 - pa.1);
        let len = (dx * dx + dy * dy).sqrt();
        let mut best = (0.0, a);
        for (i, q) in p.iter().enumerate().take(b).skip(a + 1) {
            let d = if len > 0.0 {
                ((q.0 - pa.0) * dy - (q.1 - pa.1) * dx).abs() / len
            } else {
                ((q.0 - pa.0).powi(2) + (q.1 - pa.1).powi(2)).sqrt()
            };
            if d > best.0 {
                best = (d, i);
            }
        }
        if best.0 > tol {
            keep[best.1] = true;
            stack.push((a, best.1));
            stack.push((best.1, b));
        }
    }
    p.iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(q, _)| *q)
        .collect()
}

/// Edge key: (vertical?, i, j) in padded grid indices.
type Edge = (bool, usize, usize);

/// Trace {level ≤ 0} on an n × n grid over the window `x` × `y`. NaN and
/// infinite values (poles) count as outside.
pub fn region(
    x: (f64, f64),
    y: (f64, f64),
    n: usize,
    level: impl Fn(f64, f64) -> f64,
) -> RegionPaths {
    let n = n.max(2);
    let (hx, hy) = ((x.1 - x.0) / n as f64, (y.1 - y.0) / n as f64);
    // Padded indices 0..=n+2; real node i ↔ padded i + 1.
    let m = n + 3;
    let coord = |i: usize, j: usize| {
        let ci = (i as f64 - 1.0).clamp(0.0, n as f64);
        let cj = (j as f64 - 1.0).clamp(0.0, n as f64);
        (x.0 + ci * hx, y.0 + cj * hy)
    };
    let pad = |i: usize, j: usize| i == 0 || j == 0 || i == m - 1 || j == m - 1;
    let vals: Vec<f64> = (0..m * m)
        .map(|k| {
            let (i, j) = (k % m, k / m);
            if pad(i, j) {
                f64::INFINITY
            } else {
                let (a, b) = coord(i, j);
                let v = level(a, b);
                if v.is_nan() { f64::INFINITY } else { v }
            }
        })
        .collect();
    let val = |i: usize, j: usize| vals[j * m + i];
    let inside = |i: usize, j: usize| val(i, j) <= 0.0;
    // The crossing on an edge, and whether it is an artefact of the padding.
    let point = |e: Edge| -> ((f64, f64), bool) {
        let (vert, i, j) = e;
        let (p, q) = if vert {
            ((i, j), (i, j + 1))
        } else {
            ((i, j), (i + 1, j))
        };
        let (a, b) = (val(p.0, p.1), val(q.0, q.1));
        let (pp, qp) = (coord(p.0, p.1), coord(q.0, q.1));
        if pad(p.0, p.1) || pad(q.0, q.1) {
            let real = if pad(p.0, p.1) { qp } else { pp };
            return (real, true);
        }
        let t = if a.is_finite() && b.is_finite() && a != b {
            (a / (a - b)).clamp(0.0, 1.0)
        } else {
            0.5
        };
        ((pp.0 + t * (qp.0 - pp.0), pp.1 + t * (qp.1 - pp.1)), false)
    };
    let mut next: HashMap<Edge, Edge> = HashMap::new();
    for j in 0..m - 1 {
        for i in 0..m - 1 {
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            let edges: [Edge; 4] = [
                (false, i, j),
                (true, i + 1, j),
                (false, i, j + 1),
                (true, i, j),
            ];
            let ins: Vec<bool> = corners.iter().map(|c| inside(c.0, c.1)).collect();
            let in_out: Vec<usize> = (0..4).filter(|&k| ins[k] && !ins[(k + 1) % 4]).collect();
            if in_out.is_empty() {
                continue;
            }
            let out_in = |k: usize| !ins[k] && ins[(k + 1) % 4];
            let centre: f64 = corners.iter().map(|c| val(c.0, c.1)).sum::<f64>() / 4.0;
            let forward = in_out.len() == 1 || centre <= 0.0;
            for &k in &in_out {
                let partner = (1..4)
                    .map(|d| {
                        if forward {
                            (k + d) % 4
                        } else {
                            (k + 4 - d) % 4
                        }
                    })
                    .find(|&q| out_in(q));
                if let Some(q) = partner {
                    next.insert(edges[k], edges[q]);
                }
            }
        }
    }
    // Chain segments into loops.
    let mut starts: Vec<Edge> = next.keys().copied().collect();
    starts.sort_unstable();
    let mut used: HashMap<Edge, bool> = HashMap::new();
    let mut raw: Vec<Vec<((f64, f64), bool)>> = Vec::new();
    for s in starts {
        if used.contains_key(&s) {
            continue;
        }
        let mut lp = Vec::new();
        let mut e = s;
        loop {
            used.insert(e, true);
            lp.push(point(e));
            match next.get(&e) {
                Some(&nx) if nx != s && !used.contains_key(&nx) => e = nx,
                _ => break,
            }
        }
        if lp.len() >= 3 {
            raw.push(lp);
        }
    }
    let polys: Vec<Vec<(f64, f64)>> = raw
        .iter()
        .map(|l| l.iter().map(|(p, _)| *p).collect())
        .collect();
    let loops: Vec<(usize, Vec<(f64, f64)>)> = polys
        .iter()
        .enumerate()
        .map(|(a, p)| {
            let probe = p[0];
            let depth = polys
                .iter()
                .enumerate()
                .filter(|(b, q)| *b != a && contains(q, probe))
                .count();
            (depth, p.clone())
        })
        .collect();
    let mut outline = Vec::new();
    for l in &raw {
        // Rotate so the loop starts at a padding point (if it has one), then
        // split at padding points: what is left is the true contour.
        let start = l.iter().position(|(_, pad)| *pad).unwrap_or(0);
        let mut cur = Vec::new();
        for k in 0..=l.len() {
            let (p, is_pad) = l[(start + k) % l.len()];
            if is_pad {
                if cur.len() > 1 {
                    outline.push(std::mem::take(&mut cur));
                }
                cur.clear();
            } else {
                cur.push(p);
            }
        }
        if cur.len() > 1 {
            outline.push(cur);
        }
    }
    // Simplify to a thousandth of the window (well under a pixel): a closed
    // loop is split at its first point so both halves keep their ends.
    let tol = 1e-3 * (x.1 - x.0).abs().max((y.1 - y.0).abs());
    let loops = loops
        .into_iter()
        .map(|(d, p): (usize, Vec<(f64, f64)>)| {
            let mut closed = p.clone();
            closed.push(p[0]);
            let mut s = simplify(&closed, tol);
            s.pop();
            (d, if s.len() >= 3 { s } else { p })
        })
        .collect();
    let outline = outline.iter().map(|p| simplify(p, tol)).collect();
    RegionPaths { loops, outline }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_ring_is_a_loop_with_a_hole_and_areas_match() {
        // 1 ≤ r ≤ 2 on [−3, 3]²: outer loop (area 4π, ccw, depth 0) and a
        // hole (area −π, cw, depth 1).
        let r = region((-3.0, 3.0), (-3.0, 3.0), 200, |x, y| {
            let r = (x * x + y * y).sqrt();
            (r - 1.0) * (r - 2.0)
        });
        assert_eq!(r.loops.len(), 2);
        let mut areas: Vec<(usize, f64)> =
            r.loops.iter().map(|(d, p)| (*d, signed_area(p))).collect();
        areas.sort_by_key(|a| a.0);
        // Inscribed polygons on a 0.03 grid, simplified to 0.006: a few
        // tenths of a percent short of the true areas.
        let pi = std::f64::consts::PI;
        assert!((areas[0].1 - 4.0 * pi).abs() < 0.04, "{areas:?}");
        assert!((areas[1].1 + pi).abs() < 0.04, "{areas:?}");
        assert_eq!(r.outline.len(), 2);
    }

    #[test]
    fn a_half_plane_closes_along_the_window() {
        // x ≤ 0 on [−1, 1]²: a 2 × 1 rectangle closed along the border; the
        // outline is only the line x = 0.
        let r = region((-1.0, 1.0), (-1.0, 1.0), 40, |x, _| x);
        assert_eq!(r.loops.len(), 1);
        assert!((signed_area(&r.loops[0].1) - 2.0).abs() < 1e-9);
        assert_eq!(r.outline.len(), 1);
        assert!(r.outline[0].iter().all(|p| p.0.abs() < 1e-12));
    }
}
