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
//!
//! **Rosenbrock methods** kᵢ = h f(y₀ + Σⱼ αᵢⱼkⱼ) + hJ Σⱼ γᵢⱼkⱼ (γᵢᵢ = γ)
//! with the exact J = f′ have the same trees and a different elementary
//! weight (Hairer & Wanner, *Solving ODEs II*, §IV.7, Table 7.1): a vertex
//! with exactly one child is reached through hJ and hf′ together, so its
//! edge carries βᵢⱼ = αᵢⱼ + γᵢⱼ (diagonal included); a vertex with m ≥ 2
//! children is an m-th derivative of f and its edges carry αᵢⱼ
//! ([`rosenbrock_residuals`]). Order 5 is 17 conditions.
//!
//! **W-methods** (J any matrix, not f′: a kept or approximate Jacobian) must
//! match the exact series with f′ and J apart: trees whose vertices are
//! either f-vertices (any number of children, edges αᵢⱼ) or J-vertices
//! (exactly one child, edges γᵢⱼ). A tree of f-vertices only has the
//! condition bᵀΦ = 1/γ(τ); one with a J-vertex, bᵀΦ = 0 (the exact solution
//! has no J term). There are 1, 2, 5, 13, 37 such trees of orders 1..5
//! ([`w_satisfied_order`]); Rodas5P satisfies them only up to order 2.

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
    order_of(&residuals(a, b, max_order as usize), max_order, tol)
}

/// The largest p ≤ `max_order` up to which every residual of `res` is
/// within `tol` of its scale.
fn order_of(res: &[ConditionResidual], max_order: u32, tol: f64) -> u32 {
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

/// x ↦ M x for a row-major s×s matrix.
fn mat_vec(m: &[f64], x: &[f64]) -> Vec<f64> {
    let s = x.len();
    (0..s)
        .map(|i| (0..s).map(|j| m[i * s + j] * x[j]).sum())
        .collect()
}

/// The residual of one condition bᵀΦ − target.
fn condition(order: usize, b: &[f64], phi: &[f64], target: f64) -> ConditionResidual {
    let bphi: f64 = b.iter().zip(phi).map(|(bi, vi)| bi * vi).sum();
    let scale = b
        .iter()
        .zip(phi)
        .map(|(bi, vi)| (bi * vi).abs())
        .sum::<f64>()
        .max(1.0);
    ConditionResidual {
        order,
        residual: bphi - target,
        scale,
    }
}

/// Residuals of the Rosenbrock order conditions (exact Jacobian) up to
/// `max_order`, for row-major s×s `alpha` (strictly lower) and `gamma`
/// (lower, diagonal γ) and weights `b` of kᵢ = h f(y₀ + Σαᵢⱼkⱼ) +
/// hJ Σγᵢⱼkⱼ, yₙ₊₁ = y₀ + Σbᵢkᵢ: a one-child vertex weighs its edge by
/// α + Γ, a vertex of m ≥ 2 children by α (see the module docs).
///
/// ```
/// use ode::order_conditions::rosenbrock_residuals;
/// // Linearly implicit Euler (α = 0, γ = 1, b = 1): order 1; the order-2
/// // condition Σbᵢβᵢⱼ = 1/2 reads 1 − 1/2.
/// let r = rosenbrock_residuals(&[0.0], &[1.0], &[1.0], 2);
/// assert!(r[0].residual.abs() < 1e-15);
/// assert!((r[1].residual - 0.5).abs() < 1e-15);
/// ```
pub fn rosenbrock_residuals(
    alpha: &[f64],
    gamma: &[f64],
    b: &[f64],
    max_order: usize,
) -> Vec<ConditionResidual> {
    let s = b.len();
    let beta: Vec<f64> = alpha.iter().zip(gamma).map(|(a, g)| a + g).collect();
    let trees = trees_up_to(max_order);
    let mut phi: Vec<Vec<f64>> = Vec::with_capacity(trees.len());
    let mut out = Vec::with_capacity(trees.len());
    for t in &trees {
        let v = match t.children.as_slice() {
            [] => vec![1.0; s],
            [only] => mat_vec(&beta, &phi[*only]),
            many => {
                let mut v = vec![1.0; s];
                for &c in many {
                    for (vi, ai) in v.iter_mut().zip(mat_vec(alpha, &phi[c])) {
                        *vi *= ai;
                    }
                }
                v
            }
        };
        out.push(condition(t.order, b, &v, 1.0 / t.gamma));
        phi.push(v);
    }
    out
}

/// The largest p ≤ `max_order` for which the Rosenbrock order conditions
/// ([`rosenbrock_residuals`]) hold within `tol`.
pub fn rosenbrock_satisfied_order(
    alpha: &[f64],
    gamma: &[f64],
    b: &[f64],
    max_order: u32,
    tol: f64,
) -> u32 {
    order_of(
        &rosenbrock_residuals(alpha, gamma, b, max_order as usize),
        max_order,
        tol,
    )
}

/// A W-tree: an f-vertex (derivative of f, edges α) or a J-vertex (the
/// matrix J, one child, edge γ), with its children.
#[derive(Debug, Clone)]
struct WTree {
    order: usize,
    jac: bool,
    children: Vec<usize>,
    /// γ(τ) if every vertex is an f-vertex, else `None` (target 0).
    gamma: Option<f64>,
}

/// All W-trees with at most `max_order` vertices, in order of size.
fn w_trees_up_to(max_order: usize) -> Vec<WTree> {
    let mut trees = vec![WTree {
        order: 1,
        jac: false,
        children: vec![],
        gamma: Some(1.0),
    }];
    for n in 2..=max_order {
        let existing = trees.len();
        let mut sets = Vec::new();
        fn rec(
            trees: &[WTree],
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
        rec(&trees, existing, 0, n - 1, &mut Vec::new(), &mut sets);
        for children in sets {
            let gamma = children
                .iter()
                .map(|&c| trees[c].gamma)
                .product::<Option<f64>>()
                .map(|g| n as f64 * g);
            trees.push(WTree {
                order: n,
                jac: false,
                children,
                gamma,
            });
        }
        for c in 0..existing {
            if trees[c].order == n - 1 {
                trees.push(WTree {
                    order: n,
                    jac: true,
                    children: vec![c],
                    gamma: None,
                });
            }
        }
    }
    trees
}

/// Residuals of the W-method order conditions (J arbitrary) up to
/// `max_order` for the coefficients of [`rosenbrock_residuals`].
pub fn w_residuals(
    alpha: &[f64],
    gamma: &[f64],
    b: &[f64],
    max_order: usize,
) -> Vec<ConditionResidual> {
    let s = b.len();
    let trees = w_trees_up_to(max_order);
    let mut phi: Vec<Vec<f64>> = Vec::with_capacity(trees.len());
    let mut out = Vec::with_capacity(trees.len());
    for t in &trees {
        let v = if t.jac {
            mat_vec(gamma, &phi[t.children[0]])
        } else {
            let mut v = vec![1.0; s];
            for &c in &t.children {
                for (vi, ai) in v.iter_mut().zip(mat_vec(alpha, &phi[c])) {
                    *vi *= ai;
                }
            }
            v
        };
        out.push(condition(t.order, b, &v, t.gamma.map_or(0.0, |g| 1.0 / g)));
        phi.push(v);
    }
    out
}

/// The largest p ≤ `max_order` for which the W-method order conditions
/// hold within `tol`: the order a Rosenbrock method keeps with a Jacobian
/// that is not f′ at the step's start.
pub fn w_satisfied_order(alpha: &[f64], gamma: &[f64], b: &[f64], max_order: u32, tol: f64) -> u32 {
    order_of(
        &w_residuals(alpha, gamma, b, max_order as usize),
        max_order,
        tol,
    )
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
    fn w_tree_counts() {
        // f-vertices with any children, J-vertices with one child, counted
        // by hand: aₙ = #(multisets of W-trees of total size n − 1) + aₙ₋₁,
        // e.g. a₄ = (1 + 2 + 5) + 5 = 13 and a₅ = (1 + 2 + 3 + 5 + 13) + 13.
        let t = w_trees_up_to(5);
        let count = |n| t.iter().filter(|x| x.order == n).count();
        assert_eq!([1, 2, 3, 4, 5].map(count), [1, 2, 5, 13, 37]);
        // Pure f-trees among them are the ordinary rooted trees.
        let pure = |n| {
            t.iter()
                .filter(|x| x.order == n && x.gamma.is_some())
                .count()
        };
        assert_eq!([1, 2, 3, 4, 5].map(pure), [1, 1, 2, 4, 9]);
    }

    #[test]
    fn linearly_implicit_euler_and_the_rosenbrock_trees() {
        // The Rosenbrock conditions at γ: order 2 reads Σbβ = 1/2, so the
        // one-stage method kᵢ = h f + γhJk with b = 1 has order 2 iff γ = ½.
        for (g, want) in [(0.5, 2), (1.0, 1)] {
            assert_eq!(
                rosenbrock_satisfied_order(&[0.0], &[g], &[1.0], 3, 1e-14),
                want
            );
        }
        // As a W-method it is order 1 whatever γ (the J-tree [•]_J needs γ = 0).
        assert_eq!(w_satisfied_order(&[0.0], &[0.5], &[1.0], 3, 1e-14), 1);
    }

    #[test]
    fn gamma_of_small_trees() {
        // γ: • 1; [•] 2; [•,•] 3; [[•]] 6.
        let t = trees_up_to(3);
        let g: Vec<f64> = t.iter().map(|t| t.gamma).collect();
        assert_eq!(g, vec![1.0, 2.0, 3.0, 6.0]);
    }
}
