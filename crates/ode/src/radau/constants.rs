//! The constants of the 3-stage Radau IIA method and of its transformed
//! Newton iteration, computed from the tableau and checked at
//! construction (no transcribed digits beyond the closed forms of the
//! eigenvalues, which are checked too).

use crate::OdeError;
use crate::tableau::Tableau;
use num_complex::Complex64;

/// Radau IIA (s = 3) and the data of Hairer & Wanner's transformed
/// simplified Newton iteration (*Solving ODEs II*, §IV.8).
#[derive(Debug, Clone)]
pub(crate) struct RadauConstants {
    /// The Butcher tableau (order 5, stiffly accurate), validated by the
    /// rooted-tree order conditions.
    pub tableau: Tableau,
    /// Nodes c = ((4 − √6)/10, (4 + √6)/10, 1).
    pub c: [f64; 3],
    /// T with T⁻¹A⁻¹T = [[γ̂, 0, 0], [0, α, β], [0, −β, α]], row-major.
    pub t: [[f64; 3]; 3],
    /// T⁻¹, row-major.
    pub ti: [[f64; 3]; 3],
    /// The real eigenvalue γ̂ = 3 + 3^(2/3) − 3^(1/3) of A⁻¹.
    pub gamma: f64,
    /// The complex pair α ± iβ of A⁻¹.
    pub alpha: f64,
    /// Im part β > 0.
    pub beta: f64,
    /// Error-estimate weights: Σ dᵢcᵢ = −1, Σ dᵢcᵢ² = Σ dᵢcᵢ³ = 0.
    pub d: [f64; 3],
}

#[allow(clippy::needless_range_loop)] // the adjugate's index arithmetic
fn inverse3(m: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            // Cofactor of (j, i) over det (the adjugate's (i, j)).
            let (a, b) = ((j + 1) % 3, (j + 2) % 3);
            let (p, q) = ((i + 1) % 3, (i + 2) % 3);
            r[i][j] = (m[a][p] * m[b][q] - m[a][q] * m[b][p]) / det;
        }
    }
    r
}

fn mul3(x: &[[f64; 3]; 3], y: &[[f64; 3]; 3]) -> [[f64; 3]; 3] {
    let mut z = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            z[i][j] = (0..3).map(|k| x[i][k] * y[k][j]).sum();
        }
    }
    z
}

/// A null vector of the rank-2 complex 3×3 matrix M: the cross product of
/// its two rows with the largest cross product (bilinear, no conjugation,
/// so M·v = 0 in exact arithmetic).
fn null_vector(m: &[[Complex64; 3]; 3]) -> [Complex64; 3] {
    let cross = |a: &[Complex64; 3], b: &[Complex64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let norm = |v: &[Complex64; 3]| v.iter().map(|x| x.norm_sqr()).sum::<f64>();
    let candidates = [
        cross(&m[0], &m[1]),
        cross(&m[0], &m[2]),
        cross(&m[1], &m[2]),
    ];
    let mut best = candidates[0];
    for c in &candidates[1..] {
        if norm(c) > norm(&best) {
            best = *c;
        }
    }
    best
}

impl RadauConstants {
    /// Build and check everything; an error here is a bug in this file.
    pub fn new() -> Result<Self, OdeError> {
        let s6 = 6f64.sqrt();
        let a = [
            [
                (88.0 - 7.0 * s6) / 360.0,
                (296.0 - 169.0 * s6) / 1800.0,
                (-2.0 + 3.0 * s6) / 225.0,
            ],
            [
                (296.0 + 169.0 * s6) / 1800.0,
                (88.0 + 7.0 * s6) / 360.0,
                (-2.0 - 3.0 * s6) / 225.0,
            ],
            [(16.0 - s6) / 36.0, (16.0 + s6) / 36.0, 1.0 / 9.0],
        ];
        let c = [(4.0 - s6) / 10.0, (4.0 + s6) / 10.0, 1.0];
        let tableau = Tableau::new(
            "radau5",
            5,
            a.iter().map(|r| r.to_vec()).collect(),
            a[2].to_vec(),
            c.to_vec(),
        )?;
        let bad = |reason: String| OdeError::InvalidTableau {
            id: "radau5".into(),
            reason,
        };
        let ainv = inverse3(&a);
        let cbrt3 = 3f64.cbrt();
        let gamma = 3.0 + cbrt3 * cbrt3 - cbrt3;
        let alpha = 3.0 + 0.5 * (cbrt3 - cbrt3 * cbrt3);
        let beta = 0.5 * (3f64.powf(5.0 / 6.0) + 3f64.powf(7.0 / 6.0));
        let shifted = |mu: Complex64| {
            let mut m = [[Complex64::new(0.0, 0.0); 3]; 3];
            for i in 0..3 {
                for j in 0..3 {
                    m[i][j] = Complex64::new(ainv[i][j], 0.0);
                }
                m[i][i] -= mu;
            }
            m
        };
        let v = null_vector(&shifted(Complex64::new(gamma, 0.0)));
        let w = null_vector(&shifted(Complex64::new(alpha, beta)));
        // Normalise both to a last component of 1 (as Hairer's and SciPy's
        // T have it: the third row of T is (1, 1, 0)).
        let (v3, w3) = (v[2], w[2]);
        let v: Vec<f64> = v.iter().map(|x| (x / v3).re).collect();
        let w: Vec<Complex64> = w.iter().map(|x| x / w3).collect();
        let t = [
            [v[0], w[0].re, w[0].im],
            [v[1], w[1].re, w[1].im],
            [v[2], w[2].re, w[2].im],
        ];
        let ti = inverse3(&t);
        let lambda = mul3(&ti, &mul3(&ainv, &t));
        let want = [[gamma, 0.0, 0.0], [0.0, alpha, beta], [0.0, -beta, alpha]];
        for i in 0..3 {
            for j in 0..3 {
                if (lambda[i][j] - want[i][j]).abs() > 1e-12 * gamma {
                    return Err(bad(format!(
                        "T⁻¹A⁻¹T[{i}][{j}] = {} but the eigenvalue block has {}",
                        lambda[i][j], want[i][j]
                    )));
                }
            }
        }
        // d solves Σ dᵢcᵢᵏ = (−1, 0, 0) for k = 1, 2, 3: the embedded
        // formula γ̂⁻¹(h f₀ + Σ dᵢzᵢ) vanishes on cubic polynomials.
        let vand = [
            [c[0], c[1], c[2]],
            [c[0] * c[0], c[1] * c[1], c[2] * c[2]],
            [c[0].powi(3), c[1].powi(3), c[2].powi(3)],
        ];
        let vi = inverse3(&vand);
        let d = [-vi[0][0], -vi[1][0], -vi[2][0]];
        Ok(RadauConstants {
            tableau,
            c,
            t,
            ti,
            gamma,
            alpha,
            beta,
            d,
        })
    }

    /// Lagrange basis on the nodes {0, c₁, c₂, c₃} at θ for the three
    /// collocation nodes (the node 0 carries y₀, which u − y₀ does not
    /// need): the collocation polynomial is u(θ) = y₀ + Σᵢ zᵢ Lᵢ(θ).
    #[inline]
    pub fn lagrange(&self, theta: f64) -> [f64; 3] {
        let c = &self.c;
        let mut l = [0.0; 3];
        for i in 0..3 {
            let mut v = theta / c[i];
            for j in 0..3 {
                if j != i {
                    v *= (theta - c[j]) / (c[i] - c[j]);
                }
            }
            l[i] = v;
        }
        l
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transformation_matches_the_published_one() {
        let k = RadauConstants::new().unwrap();
        // Hairer's RADAU5 and SciPy's radau.py (which differ from each other
        // only in the scaling of the eigenvectors) agree with these on the
        // eigenvalues: γ̂ = 1/0.2748888295956773 (RADAU5's U1 before
        // inversion is (6 + 81^(1/3) − 9^(1/3))/30).
        let u1 = (6.0 + 81f64.cbrt() - 9f64.cbrt()) / 30.0;
        assert!((k.gamma - 1.0 / u1).abs() < 1e-13, "{}", k.gamma);
        // SciPy's T has the same first column up to scale, with T₃₁ = 1:
        // (0.09443876248897524, 0.25021312296533332, 1).
        assert!((k.t[0][0] - 0.094_438_762_488_975_24).abs() < 1e-13);
        assert!((k.t[1][0] - 0.250_213_122_965_333_3).abs() < 1e-13);
        // The error weights of the literature: −(13 + 7√6)/3,
        // (−13 + 7√6)/3, −1/3.
        let s6 = 6f64.sqrt();
        let want = [
            -(13.0 + 7.0 * s6) / 3.0,
            (-13.0 + 7.0 * s6) / 3.0,
            -1.0 / 3.0,
        ];
        for (d, w) in k.d.iter().zip(want) {
            assert!((d - w).abs() < 1e-12, "{:?}", k.d);
        }
    }

    #[test]
    fn lagrange_basis_interpolates_the_nodes() {
        let k = RadauConstants::new().unwrap();
        for i in 0..3 {
            let l = k.lagrange(k.c[i]);
            for (j, v) in l.iter().enumerate() {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 1e-13);
            }
        }
        assert_eq!(k.lagrange(0.0), [0.0, 0.0, 0.0]);
    }
}
