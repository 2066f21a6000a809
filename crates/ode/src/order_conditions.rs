//! Runge–Kutta order conditions over rooted trees (Butcher's theory).
//!
//! A method has order p iff for every rooted tree τ with |τ| ≤ p nodes
//!
//! bᵀ Φ(τ) = 1/γ(τ),
//!
//! where Φ(•) = 𝟙, Φ([τ₁,…,τₘ]) = ∏ₖ (A Φ(τₖ)) (componentwise product) and
//! γ(τ) = |τ| ∏ₖ γ(τₖ). There are 1, 1, 2, 4, 9, 20, 48, 115 trees of orders
//! 1..8, so checking order 8 means 200 conditions. Checking them at
//! construction catches a mistyped coefficient before any run.

/// One rooted tree, stored by the indices of its children in the tree list.
#[derive(Debug, Clone)]
struct Tree {
    order: usize,
    children: Vec<usize>,
    gamma: f64,
}

/// All rooted trees with at most `max_order` nodes, in order of size. Each
/// tree is a non-decreasing multiset of earlier trees (its subtrees), which
/// makes every tree appear exactly once.
fn trees_up_to(max_order: usize) -> Vec<Tree> {
    let mut trees = vec![Tree {
        order: 1,
        children: vec![],
        gamma: 1.0,
    }];
    for n in 2..=max_order {
        let existing = trees.len();
        let mut out = Vec::new();
        // Children multisets with orders summing to n - 1, indices non-decreasing.
        fn rec(
            trees: &[Tree],
            limit: usize,
            start: usize,
            left: usize,
            cur: &mut Vec<usize>,
            out: &mut Vec<Vec<usize>>,
        ) {
            if left == 0 {
                out.push(cur.clone());
                return;
            }
            for i in start..limit {
                if trees[i].order <= left {
                    cur.push(i);
                    rec(trees, limit, i, left - trees[i].order, cur, out);
                    cur.pop();
                }
            }
        }
        rec(&trees, existing, 0, n - 1, &mut Vec::new(), &mut out);
        for children in out {
            let gamma = n as f64 * children.iter().map(|&c| trees[c].gamma).product::<f64>();
            trees.push(Tree {
                order: n,
                children,
                gamma,
            });
        }
    }
    trees
}

/// Number of rooted trees with exactly `n` nodes (1, 1, 2, 4, 9, 20, 48, 115, …).
pub fn tree_count(n: usize) -> usize {
    trees_up_to(n).iter().filter(|t| t.order == n).count()
}

/// One order condition's outcome.
#[derive(Debug, Clone, PartialEq)]
pub struct ConditionResidual {
    /// Tree size (the order this condition belongs to).
    pub order: usize,
    /// bᵀΦ(τ) − 1/γ(τ).
    pub residual: f64,
    /// Scale the residual is judged against (Σ|bᵢ Φᵢ(τ)|, at least 1).
    pub scale: f64,
}

/// Residuals of all order conditions up to `max_order` for a row-major s×s
/// matrix `a` and weights `b`.
pub fn residuals(a: &[f64], b: &[f64], max_order: usize) -> Vec<ConditionResidual> {
    let s = b.len();
    let trees = trees_up_to(max_order);
    let mut phi: Vec<Vec<f64>> = Vec::with_capacity(trees.len());
    let mut out = Vec::with_capacity(trees.len());
    for t in &trees {
        let mut v = vec![1.0; s];
        for &c in &t.children {
            for (i, vi) in v.iter_mut().enumerate() {
                let aphi: f64 = (0..s).map(|j| a[i * s + j] * phi[c][j]).sum();
                *vi *= aphi;
            }
        }
        let bphi: f64 = b.iter().zip(&v).map(|(bi, vi)| bi * vi).sum();
        let scale = b
            .iter()
            .zip(&v)
            .map(|(bi, vi)| (bi * vi).abs())
            .sum::<f64>()
            .max(1.0);
        out.push(ConditionResidual {
            order: t.order,
            residual: bphi - 1.0 / t.gamma,
            scale,
        });
        phi.push(v);
    }
    out
}

/// The largest p ≤ `max_order` such that every order condition of order ≤ p
/// holds within `tol` (relative to its scale).
pub fn satisfied_order(a: &[f64], b: &[f64], max_order: u32, tol: f64) -> u32 {
    let res = residuals(a, b, max_order as usize);
    let mut p = 0;
    for order in 1..=max_order as usize {
        if res
            .iter()
            .filter(|r| r.order == order)
            .all(|r| r.residual.abs() <= tol * r.scale)
        {
            p = order as u32;
        } else {
            break;
        }
    }
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_counts_match_oeis_a000081() {
        // Published sequence A000081: 1, 1, 2, 4, 9, 20, 48, 115, 286.
        let want = [1, 1, 2, 4, 9, 20, 48, 115, 286];
        for (n, w) in want.iter().enumerate() {
            assert_eq!(tree_count(n + 1), *w, "trees of order {}", n + 1);
        }
    }

    #[test]
    fn gamma_of_small_trees() {
        // γ: • 1; [•] 2; [•,•] 3; [[•]] 6.
        let t = trees_up_to(3);
        let g: Vec<f64> = t.iter().map(|t| t.gamma).collect();
        assert_eq!(g, vec![1.0, 2.0, 3.0, 6.0]);
    }
}
