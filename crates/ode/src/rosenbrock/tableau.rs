//! Rosenbrock coefficient sets, validated against the Rosenbrock order
//! conditions at construction.
//!
//! A Rosenbrock method (Hairer & Wanner, *Solving ODEs II*, §IV.7) with s
//! stages solves, with J = ∂f/∂y(tₙ, yₙ) and f_t = ∂f/∂t(tₙ, yₙ),
//!
//! kᵢ = h f(tₙ + αᵢh, yₙ + Σⱼ₍ⱼ<ᵢ₎ αᵢⱼkⱼ) + hJ Σⱼ₍ⱼ≤ᵢ₎ γᵢⱼkⱼ + γᵢh²f_t,
//! yₙ₊₁ = yₙ + Σ bᵢkᵢ,
//!
//! with γᵢᵢ = γ, αᵢ = Σⱼαᵢⱼ and γᵢ = Σⱼγᵢⱼ. In the variables uᵢ = Σⱼγᵢⱼkⱼ
//! (Hairer & Wanner's implementation form, used by RODAS and
//! OrdinaryDiffEq.jl) every stage is one solve with the same matrix:
//!
//! (I/(hγ) − J) uᵢ = f(tₙ + αᵢh, yₙ + Σⱼ aᵢⱼuⱼ) + Σⱼ (Cᵢⱼ/h) uⱼ + γᵢh f_t,
//! yₙ₊₁ = yₙ + Σ mᵢuᵢ,
//!
//! with (aᵢⱼ) = αΓ⁻¹, (Cᵢⱼ) = diag(1/γ) − Γ⁻¹ and mᵀ = bᵀΓ⁻¹. A tableau is
//! given in either form and validated in the classical one: the nodes and
//! time coefficients must be the row sums of α and Γ, and the weights must
//! satisfy the Rosenbrock order conditions of the claimed order (rooted
//! trees, [`crate::order_conditions::rosenbrock_residuals`]), the embedded
//! weights those of the embedded order. A mistyped coefficient fails here,
//! before it runs. The W-method order (J not the exact f′, a kept or
//! approximate Jacobian) is computed as well and reported by
//! [`RosenbrockTableau::w_order`].

use num_complex::Complex64;

use crate::OdeError;
use crate::order_conditions::{rosenbrock_satisfied_order, w_satisfied_order};
use crate::stepper::StabilityProperties;
use crate::tableau::TABLEAU_TOL;

/// A validated Rosenbrock method in implementation form, with its
/// classical coefficients, its embedded error weights and its dense output.
#[derive(Debug, Clone, PartialEq)]
pub struct RosenbrockTableau {
    id: String,
    order: u32,
    embedded_order: u32,
    w_order: u32,
    gamma: f64,
    /// aᵢⱼ, row-major s×s, strictly lower.
    a: Vec<f64>,
    /// Cᵢⱼ, row-major s×s, strictly lower.
    c: Vec<f64>,
    /// Weights of yₙ₊₁ = yₙ + Σ mᵢuᵢ.
    m: Vec<f64>,
    /// m − m̂: the error estimate Σ (mᵢ − m̂ᵢ)uᵢ = yₙ₊₁ − ŷₙ₊₁.
    e: Vec<f64>,
    /// Stage times αᵢ.
    nodes: Vec<f64>,
    /// Time-derivative coefficients γᵢ.
    gamma_t: Vec<f64>,
    /// Dense-output rows H: kⱼ = Σᵢ Hⱼᵢuᵢ, y(θ) = (1−θ)y₀ + θ(y₁ +
    /// (1−θ)(k₁ + θ(k₂ + θ(k₃ + …)))); empty for a Hermite interpolant.
    dense: Vec<Vec<f64>>,
    dense_order: u32,
    props: StabilityProperties,
    /// Classical α (row-major, strictly lower), Γ (lower) and b, b̂.
    alpha: Vec<f64>,
    gamma_full: Vec<f64>,
    b: Vec<f64>,
}

/// The coefficients of [`RosenbrockTableau::from_transformed`].
#[derive(Debug, Clone, PartialEq)]
pub struct TransformedCoefficients {
    /// γ > 0.
    pub gamma: f64,
    /// aᵢⱼ, s rows of length s (strictly lower triangular).
    pub a: Vec<Vec<f64>>,
    /// Cᵢⱼ, s rows of length s (strictly lower triangular).
    pub c: Vec<Vec<f64>>,
    /// Solution weights m.
    pub m: Vec<f64>,
    /// Embedded weights m̂.
    pub m_hat: Vec<f64>,
    /// Stage times αᵢ.
    pub nodes: Vec<f64>,
    /// Time-derivative coefficients γᵢ.
    pub gamma_t: Vec<f64>,
    /// Dense-output rows (each of length s), or empty for cubic Hermite.
    pub dense: Vec<Vec<f64>>,
}

/// Row-major s×s from s rows, checking the shape.
fn flatten(id: &str, what: &str, rows: &[Vec<f64>], s: usize) -> Result<Vec<f64>, OdeError> {
    if rows.len() != s || rows.iter().any(|r| r.len() != s) {
        return Err(OdeError::InvalidTableau {
            id: id.into(),
            reason: format!("{what} must have {s} rows of {s} entries"),
        });
    }
    Ok(rows.iter().flatten().copied().collect())
}

/// Inverse of a lower-triangular row-major s×s matrix by forward
/// substitution, column by column.
fn lower_inverse(l: &[f64], s: usize) -> Vec<f64> {
    let mut inv = vec![0.0; s * s];
    for col in 0..s {
        for i in col..s {
            let mut acc = if i == col { 1.0 } else { 0.0 };
            for k in col..i {
                acc -= l[i * s + k] * inv[k * s + col];
            }
            inv[i * s + col] = acc / l[i * s + i];
        }
    }
    inv
}

/// Row-major product of s×s matrices.
fn mat_mul(x: &[f64], y: &[f64], s: usize) -> Vec<f64> {
    let mut z = vec![0.0; s * s];
    for i in 0..s {
        for k in 0..s {
            let v = x[i * s + k];
            if v != 0.0 {
                for j in 0..s {
                    z[i * s + j] += v * y[k * s + j];
                }
            }
        }
    }
    z
}

/// vᵀM for a row-major s×s M.
fn vec_mat(v: &[f64], m: &[f64], s: usize) -> Vec<f64> {
    (0..s)
        .map(|j| (0..s).map(|i| v[i] * m[i * s + j]).sum())
        .collect()
}

impl RosenbrockTableau {
    /// Build from the implementation form and validate (see the module
    /// docs): shapes, finite entries, strictly lower a and C, γ > 0, nodes
    /// and time coefficients equal to the row sums of the classical α and Γ
    /// within [`TABLEAU_TOL`], and the Rosenbrock order conditions up to
    /// `order` (weights m) and `embedded_order` (weights m̂). Errors are
    /// [`OdeError::InvalidTableau`] naming what failed.
    pub fn from_transformed(
        id: impl Into<String>,
        order: u32,
        embedded_order: u32,
        k: TransformedCoefficients,
        dense_order: u32,
        props: StabilityProperties,
    ) -> Result<Self, OdeError> {
        let id = id.into();
        let bad = |reason: String| OdeError::InvalidTableau {
            id: id.clone(),
            reason,
        };
        let s = k.m.len();
        if s == 0 {
            return Err(bad("no stages".into()));
        }
        let a = flatten(&id, "a", &k.a, s)?;
        let c = flatten(&id, "C", &k.c, s)?;
        for (what, v) in [
            ("m̂", &k.m_hat),
            ("nodes", &k.nodes),
            ("time coefficients", &k.gamma_t),
        ] {
            if v.len() != s {
                return Err(bad(format!("{what} has {} entries, expected {s}", v.len())));
            }
        }
        if let Some(r) = k.dense.iter().find(|r| r.len() != s) {
            return Err(bad(format!(
                "a dense-output row has {} entries, expected {s}",
                r.len()
            )));
        }
        let all = a
            .iter()
            .chain(&c)
            .chain(&k.m)
            .chain(&k.m_hat)
            .chain(&k.nodes)
            .chain(&k.gamma_t)
            .chain(k.dense.iter().flatten());
        if !(k.gamma.is_finite() && k.gamma > 0.0) || all.clone().any(|v| !v.is_finite()) {
            return Err(bad(
                "γ must be finite and > 0, every coefficient finite".into()
            ));
        }
        for i in 0..s {
            for j in i..s {
                if a[i * s + j] != 0.0 || c[i * s + j] != 0.0 {
                    return Err(bad(format!(
                        "a and C must be strictly lower triangular (entry {i},{j})"
                    )));
                }
            }
        }
        if order == 0 || embedded_order == 0 {
            return Err(bad("claimed orders must be ≥ 1".into()));
        }
        // Classical form: Γ⁻¹ = diag(1/γ) − C, α = aΓ, bᵀ = mᵀΓ.
        let mut gamma_inv: Vec<f64> = c.iter().map(|v| -v).collect();
        for i in 0..s {
            gamma_inv[i * s + i] = 1.0 / k.gamma;
        }
        let gamma_full = lower_inverse(&gamma_inv, s);
        let alpha = mat_mul(&a, &gamma_full, s);
        let b = vec_mat(&k.m, &gamma_full, s);
        let b_hat = vec_mat(&k.m_hat, &gamma_full, s);
        for i in 0..s {
            let (ra, rg): (f64, f64) = (
                alpha[i * s..(i + 1) * s].iter().sum(),
                gamma_full[i * s..(i + 1) * s].iter().sum(),
            );
            if (ra - k.nodes[i]).abs() > TABLEAU_TOL * (1.0 + ra.abs()) {
                return Err(bad(format!(
                    "node α[{i}] = {} but row {i} of α sums to {ra}",
                    k.nodes[i]
                )));
            }
            if (rg - k.gamma_t[i]).abs() > TABLEAU_TOL * (1.0 + rg.abs()) {
                return Err(bad(format!(
                    "time coefficient γ[{i}] = {} but row {i} of Γ sums to {rg}",
                    k.gamma_t[i]
                )));
            }
        }
        let got = rosenbrock_satisfied_order(&alpha, &gamma_full, &b, order, TABLEAU_TOL);
        if got < order {
            return Err(bad(format!(
                "claims order {order} but satisfies the Rosenbrock order conditions only up to order {got}"
            )));
        }
        let got =
            rosenbrock_satisfied_order(&alpha, &gamma_full, &b_hat, embedded_order, TABLEAU_TOL);
        if got < embedded_order {
            return Err(bad(format!(
                "embedded weights claim order {embedded_order} but satisfy only order {got}"
            )));
        }
        let w_order = w_satisfied_order(&alpha, &gamma_full, &b, order, TABLEAU_TOL);
        let e = k.m.iter().zip(&k.m_hat).map(|(m, h)| m - h).collect();
        Ok(RosenbrockTableau {
            id,
            order,
            embedded_order,
            w_order,
            gamma: k.gamma,
            a,
            c,
            m: k.m,
            e,
            nodes: k.nodes,
            gamma_t: k.gamma_t,
            dense: k.dense,
            dense_order,
            props,
            alpha,
            gamma_full,
            b,
        })
    }

    /// Build from the classical form (α strictly lower, Γ lower with
    /// diagonal γ, weights b and b̂), transform, and validate as
    /// [`from_transformed`](Self::from_transformed) does. Dense output:
    /// cubic Hermite (order 3).
    #[allow(clippy::too_many_arguments)] // the published tableau's parts
    pub fn from_classical(
        id: impl Into<String>,
        order: u32,
        embedded_order: u32,
        alpha: Vec<Vec<f64>>,
        gamma: Vec<Vec<f64>>,
        b: Vec<f64>,
        b_hat: Vec<f64>,
        props: StabilityProperties,
    ) -> Result<Self, OdeError> {
        let id = id.into();
        let s = b.len();
        let al = flatten(&id, "α", &alpha, s)?;
        let ga = flatten(&id, "Γ", &gamma, s)?;
        let g = ga.first().copied().unwrap_or(f64::NAN);
        let bad = |reason: String| OdeError::InvalidTableau {
            id: id.clone(),
            reason,
        };
        if b_hat.len() != s {
            return Err(bad(format!("b̂ has {} entries, expected {s}", b_hat.len())));
        }
        for i in 0..s {
            if ga[i * s + i] != g || (i + 1..s).any(|j| ga[i * s + j] != 0.0) {
                return Err(bad(
                    "Γ must be lower triangular with a constant diagonal γ".into()
                ));
            }
        }
        if !(g.is_finite() && g > 0.0) {
            return Err(bad("γ must be finite and > 0".into()));
        }
        let gi = lower_inverse(&ga, s);
        let a = mat_mul(&al, &gi, s);
        let mut c: Vec<f64> = gi.iter().map(|v| -v).collect();
        for i in 0..s {
            c[i * s + i] = 0.0;
        }
        // Exact zeros above the diagonal (rounding of the products).
        let rows = |m: &[f64]| -> Vec<Vec<f64>> {
            (0..s)
                .map(|i| {
                    (0..s)
                        .map(|j| if j < i { m[i * s + j] } else { 0.0 })
                        .collect()
                })
                .collect()
        };
        let k = TransformedCoefficients {
            gamma: g,
            a: rows(&a),
            c: rows(&c),
            m: vec_mat(&b, &gi, s),
            m_hat: vec_mat(&b_hat, &gi, s),
            nodes: (0..s)
                .map(|i| al[i * s..(i + 1) * s].iter().sum())
                .collect(),
            gamma_t: (0..s)
                .map(|i| ga[i * s..(i + 1) * s].iter().sum())
                .collect(),
            dense: Vec::new(),
        };
        Self::from_transformed(id, order, embedded_order, k, 3, props)
    }

    /// The id.
    pub fn id(&self) -> &str {
        &self.id
    }
    /// Order p (verified with the exact Jacobian).
    pub fn order(&self) -> u32 {
        self.order
    }
    /// Order of the embedded weights.
    pub fn embedded_order(&self) -> u32 {
        self.embedded_order
    }
    /// The order the method keeps as a W-method, with a J that is not
    /// f′(yₙ) (the W-method conditions of
    /// [`crate::order_conditions::w_satisfied_order`]).
    pub fn w_order(&self) -> u32 {
        self.w_order
    }
    /// Order of the dense output.
    pub fn dense_order(&self) -> u32 {
        self.dense_order
    }
    /// Number of stages s.
    pub fn stages(&self) -> usize {
        self.m.len()
    }
    /// The diagonal γ.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }
    /// aᵢⱼ of the implementation form.
    #[inline]
    pub fn a(&self, i: usize, j: usize) -> f64 {
        self.a[i * self.stages() + j]
    }
    /// Cᵢⱼ of the implementation form.
    #[inline]
    pub fn c(&self, i: usize, j: usize) -> f64 {
        self.c[i * self.stages() + j]
    }
    /// Solution weights m.
    pub fn m(&self) -> &[f64] {
        &self.m
    }
    /// Error weights m − m̂.
    pub fn error_weights(&self) -> &[f64] {
        &self.e
    }
    /// Stage times αᵢ.
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }
    /// Time-derivative coefficients γᵢ.
    pub fn time_coefficients(&self) -> &[f64] {
        &self.gamma_t
    }
    /// Dense-output rows (empty: cubic Hermite).
    pub fn dense_rows(&self) -> &[Vec<f64>] {
        &self.dense
    }
    /// Classical α, row-major.
    pub fn alpha(&self) -> &[f64] {
        &self.alpha
    }
    /// Classical Γ, row-major.
    pub fn gamma_matrix(&self) -> &[f64] {
        &self.gamma_full
    }
    /// Classical weights b.
    pub fn b(&self) -> &[f64] {
        &self.b
    }
    /// Claimed stability properties (checked against R(z) in tests).
    pub fn stability_properties(&self) -> StabilityProperties {
        self.props
    }

    /// R(z) on y' = λy, z = hλ: one step of the implementation form with
    /// J = λ, (1/γ − z)uᵢ = z(1 + Σⱼaᵢⱼuⱼ) + ΣⱼCᵢⱼuⱼ, R = 1 + Σmᵢuᵢ; it
    /// equals the R(z) of the Runge–Kutta tableau (α + Γ, b). `None` at the
    /// pole z = 1/γ. This is the arithmetic a step does, so R(z) and a
    /// stepped y' = λy agree to rounding, also at large |z| (a stiffly
    /// accurate method's R(−10⁸) comes out ≈ 10⁻⁸, not rounding noise).
    #[allow(clippy::needless_range_loop)] // stage recurrence over u[..i]
    pub fn stability(&self, z: Complex64) -> Option<Complex64> {
        let s = self.stages();
        let denom = Complex64::new(1.0 / self.gamma, 0.0) - z;
        if denom.norm() < 1e-300 {
            return None;
        }
        let mut u = [Complex64::new(0.0, 0.0); 32];
        let mut big = vec![];
        let u: &mut [Complex64] = if s <= 32 {
            &mut u[..s]
        } else {
            big.resize(s, Complex64::new(0.0, 0.0));
            &mut big
        };
        let mut r = Complex64::new(1.0, 0.0);
        for i in 0..s {
            let mut arg = Complex64::new(1.0, 0.0);
            let mut cu = Complex64::new(0.0, 0.0);
            for j in 0..i {
                arg += u[j] * self.a(i, j);
                cu += u[j] * self.c(i, j);
            }
            u[i] = (z * arg + cu) / denom;
            r += u[i] * self.m[i];
        }
        r.is_finite().then_some(r)
    }
}

/// Steinebach's Rodas5P (G. Steinebach, *Construction of Rosenbrock–Wanner
/// method Rodas5P and numerical benchmarks within the Julia Differential
/// Equations package*, BIT Numer. Math. 63 (2023) 27), 8 stages, γ ≈
/// 0.2119, in implementation form with the digits of OrdinaryDiffEq.jl's
/// `Rodas5PTableau`: order 5 (the 17 Rosenbrock conditions hold to
/// rounding), stiffly accurate (y₁ is the last stage's argument plus u₈),
/// L-stable; the embedded solution ŷ = y₁ − u₈ has order 4; dense output of
/// order 4 from the stages (Steinebach's H, a degree-5 polynomial in θ). As
/// a W-method (J not f′) it has order 2 only.
pub fn rodas5p() -> RosenbrockTableau {
    static T: std::sync::OnceLock<RosenbrockTableau> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let row6 = [
            -7.502846399306121,
            2.561846144803919,
            -11.627539656261098,
            -0.18268767659942256,
            0.030198172008377946,
        ];
        let mut a = vec![vec![0.0; 8]; 8];
        a[1][0] = 3.0;
        a[2][..2].copy_from_slice(&[2.849394379747939, 0.45842242204463923]);
        a[3][..3].copy_from_slice(&[-6.954028509809101, 2.489845061869568, -10.358996098473584]);
        a[4][..4].copy_from_slice(&[
            2.8029986275628964,
            0.5072464736228206,
            -0.3988312541770524,
            -0.04721187230404641,
        ]);
        a[5][..5].copy_from_slice(&row6);
        a[6][..5].copy_from_slice(&row6);
        a[6][5] = 1.0;
        a[7][..5].copy_from_slice(&row6);
        a[7][5] = 1.0;
        a[7][6] = 1.0;
        let cr: [&[f64]; 8] = [
            &[],
            &[-14.155112264123755],
            &[-17.97296035885952, -2.859693295451294],
            &[147.12150275711716, -1.41221402718213, 71.68940251302358],
            &[
                165.43517024871676,
                -0.4592823456491126,
                42.90938336958603,
                -5.961986721573306,
            ],
            &[
                24.854864614690072,
                -3.0009227002832186,
                47.4931110020768,
                5.5814197821558125,
                -0.6610691825249471,
            ],
            &[
                30.91273214028599,
                -3.1208243349937974,
                77.79954646070892,
                34.28646028294783,
                -19.097331116725623,
                -28.087943162872662,
            ],
            &[
                37.80277123390563,
                -3.2571969029072276,
                112.26918849496327,
                66.9347231244047,
                -40.06618937091002,
                -54.66780262877968,
                -9.48861652309627,
            ],
        ];
        let c: Vec<Vec<f64>> = cr
            .iter()
            .map(|r| {
                let mut v = r.to_vec();
                v.resize(8, 0.0);
                v
            })
            .collect();
        // y₁ = ŷ + u₈ with ŷ = y₀ + Σ a₈ⱼuⱼ, the last stage's argument.
        let mut m = a[7].clone();
        m[7] = 1.0;
        let m_hat = a[7].clone();
        let k = TransformedCoefficients {
            gamma: 0.21193756319429014,
            a,
            c,
            m,
            m_hat,
            nodes: vec![
                0.0,
                0.6358126895828704,
                0.4095798393397535,
                0.9769306725060716,
                0.4288403609558664,
                1.0,
                1.0,
                1.0,
            ],
            gamma_t: vec![
                0.21193756319429014,
                -0.42387512638858027,
                -0.3384627126235924,
                1.8046452872882734,
                2.325825639765069,
                0.0,
                0.0,
                0.0,
            ],
            dense: vec![
                vec![
                    25.948786856663858,
                    -2.5579724845846235,
                    10.433815404888879,
                    -2.3679251022685204,
                    0.524948541321073,
                    1.1241088310450404,
                    0.4272876194431874,
                    -0.17202221070155493,
                ],
                vec![
                    -9.91568850695171,
                    -0.9689944594115154,
                    3.0438037242978453,
                    -24.495224566215796,
                    20.176138334709044,
                    15.98066361424651,
                    -6.789040303419874,
                    -6.710236069923372,
                ],
                vec![
                    11.419903575922262,
                    2.8879645146136994,
                    72.92137995996029,
                    80.12511834622643,
                    -52.072871366152654,
                    -59.78993625266729,
                    -0.15582684282751913,
                    4.883087185713722,
                ],
            ],
        };
        RosenbrockTableau::from_transformed(
            "rodas5p",
            5,
            4,
            k,
            4,
            StabilityProperties {
                a_stable: true,
                l_stable: true,
            },
        )
        .expect("Rodas5P coefficients satisfy the order-5 Rosenbrock conditions")
    })
    .clone()
}

/// Hairer & Wanner's Rodas4 (*Solving ODEs II*, §VI.4, and their code
/// RODAS, coefficient set METH = 1; the digits of OrdinaryDiffEq.jl's
/// `Rodas4Tableau`), 6 stages, γ = ¼: order 4 (the 8 Rosenbrock conditions
/// hold to rounding), stiffly accurate, L-stable; the embedded solution
/// ŷ = y₁ − u₆ has order 3; dense output of order 3 from the stages (two
/// rows). As a W-method it has order 1.
pub fn rodas4() -> RosenbrockTableau {
    static T: std::sync::OnceLock<RosenbrockTableau> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let row5 = [
            1.221224509226641,
            6.019134481288629,
            12.53708332932087,
            -0.687886036105895,
        ];
        let mut a = vec![vec![0.0; 6]; 6];
        a[1][0] = 1.544;
        a[2][..2].copy_from_slice(&[0.9466785280815826, 0.2557011698983284]);
        a[3][..3].copy_from_slice(&[3.314825187068521, 2.896124015972201, 0.9986419139977817]);
        a[4][..4].copy_from_slice(&row5);
        a[5][..4].copy_from_slice(&row5);
        a[5][4] = 1.0;
        let cr: [&[f64]; 6] = [
            &[],
            &[-5.6688],
            &[-2.430093356833875, -0.2063599157091915],
            &[-0.1073529058151375, -9.594562251023355, -20.47028614809616],
            &[
                7.496443313967647,
                -10.24680431464352,
                -33.99990352819905,
                11.7089089320616,
            ],
            &[
                8.083246795921522,
                -7.981132988064893,
                -31.52159432874371,
                16.31930543123136,
                -6.058818238834054,
            ],
        ];
        let c = cr
            .iter()
            .map(|r| {
                let mut v = r.to_vec();
                v.resize(6, 0.0);
                v
            })
            .collect();
        let mut m = a[5].clone();
        m[5] = 1.0;
        let m_hat = a[5].clone();
        let k = TransformedCoefficients {
            gamma: 0.25,
            a,
            c,
            m,
            m_hat,
            nodes: vec![0.0, 0.386, 0.21, 0.63, 1.0, 1.0],
            gamma_t: vec![0.25, -0.1043, 0.1035, -0.0362, 0.0, 0.0],
            dense: vec![
                vec![
                    10.12623508344586,
                    -7.487995877610167,
                    -34.80091861555747,
                    -7.992771707568823,
                    1.025137723295662,
                    0.0,
                ],
                vec![
                    -0.6762803392801253,
                    6.087714651680015,
                    16.43084320892478,
                    24.76722511418386,
                    -6.594389125716872,
                    0.0,
                ],
            ],
        };
        RosenbrockTableau::from_transformed(
            "rodas4",
            4,
            3,
            k,
            3,
            StabilityProperties {
                a_stable: true,
                l_stable: true,
            },
        )
        .expect("Rodas4 coefficients satisfy the order-4 Rosenbrock conditions")
    })
    .clone()
}

/// Lang & Verwer's ROS3P (J. Lang, J. Verwer, *ROS3P — an accurate
/// third-order Rosenbrock solver designed for parabolic problems*, BIT 41
/// (2001) 731–738), 3 stages: γ = ½ + √3/6, α₂₁ = α₃₁ = 1, γ₂₁ = −1,
/// γ₃₁ = −γ, γ₃₂ = −(½ + √3/3), b = (⅔, 0, ⅓), embedded b̂ = (⅓, ⅓, ⅓)
/// of order 2. Order 3, A-stable with R(∞) = 1 − bᵀ(α + Γ)⁻¹𝟙 = 1 − √3
/// ≈ −0.732 (not L-stable: stiff transients decay only by that factor per
/// step); designed so that it keeps order 3 on parabolic problems with
/// time-dependent boundary data, where many Rosenbrock methods lose order.
/// Dense output: cubic Hermite on (yₙ, fₙ, yₙ₊₁, fₙ₊₁). As a W-method it
/// has order 1.
///
/// Not in the catalog (`rodas4` is the low-order member, see
/// [`crate::rosenbrock`] for the measured reason: on the Oregonator its
/// error estimate misses the error it makes); build it with
/// [`super::Rosenbrock::new`] and register it to run it in the studies.
pub fn ros3p() -> RosenbrockTableau {
    static T: std::sync::OnceLock<RosenbrockTableau> = std::sync::OnceLock::new();
    T.get_or_init(|| {
        let s3 = 3f64.sqrt();
        let g = 0.5 + s3 / 6.0;
        RosenbrockTableau::from_classical(
            "ros3p",
            3,
            2,
            vec![
                vec![0.0, 0.0, 0.0],
                vec![1.0, 0.0, 0.0],
                vec![1.0, 0.0, 0.0],
            ],
            vec![
                vec![g, 0.0, 0.0],
                vec![-1.0, g, 0.0],
                vec![-g, -(0.5 + s3 / 3.0), g],
            ],
            vec![2.0 / 3.0, 0.0, 1.0 / 3.0],
            vec![1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0],
            StabilityProperties {
                a_stable: true,
                l_stable: false,
            },
        )
        .expect("ROS3P coefficients satisfy the order-3 Rosenbrock conditions")
    })
    .clone()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_perturbed_coefficient_is_rejected() {
        let good = rodas5p();
        let s = good.stages();
        // Rebuild Rodas5P's input from the validated tableau, then perturb
        // one entry of a, of C and of m by 10⁻⁸ in turn.
        let rows = |f: &dyn Fn(usize, usize) -> f64| -> Vec<Vec<f64>> {
            (0..s).map(|i| (0..s).map(|j| f(i, j)).collect()).collect()
        };
        let base = TransformedCoefficients {
            gamma: good.gamma(),
            a: rows(&|i, j| good.a(i, j)),
            c: rows(&|i, j| good.c(i, j)),
            m: good.m().to_vec(),
            m_hat: good
                .m()
                .iter()
                .zip(good.error_weights())
                .map(|(m, e)| m - e)
                .collect(),
            nodes: good.nodes().to_vec(),
            gamma_t: good.time_coefficients().to_vec(),
            dense: good.dense_rows().to_vec(),
        };
        let props = good.stability_properties();
        assert!(RosenbrockTableau::from_transformed("copy", 5, 4, base.clone(), 4, props).is_ok());
        // A stage coefficient: the stage time no longer matches row 3 of α.
        let mut k = base.clone();
        k.a[3][1] += 1e-8;
        let e = RosenbrockTableau::from_transformed("bad_a", 5, 4, k, 4, props).unwrap_err();
        assert!(e.to_string().contains("node"), "{e}");
        // The same entry with its node moved along: consistent, but the
        // order conditions fail.
        let mut k = base.clone();
        k.a[3][1] += 1e-8;
        let g = {
            let mut gi: Vec<f64> = (0..s * s).map(|q| -good.c(q / s, q % s)).collect();
            for i in 0..s {
                gi[i * s + i] = 1.0 / good.gamma();
            }
            lower_inverse(&gi, s)
        };
        let row3: f64 = (0..s)
            .map(|j| (0..s).map(|q| k.a[3][q] * g[q * s + j]).sum::<f64>())
            .sum();
        k.nodes[3] = row3;
        let e = RosenbrockTableau::from_transformed("bad_a2", 5, 4, k, 4, props).unwrap_err();
        assert!(e.to_string().contains("order conditions"), "{e}");
        let mut k = base.clone();
        k.c[5][2] *= 1.0 + 1e-9;
        assert!(RosenbrockTableau::from_transformed("bad_c", 5, 4, k, 4, props).is_err());
        let mut k = base.clone();
        k.m[4] += 1e-9;
        let e = RosenbrockTableau::from_transformed("bad_m", 5, 4, k, 4, props).unwrap_err();
        assert!(e.to_string().contains("order conditions"), "{e}");
        let mut k = base.clone();
        k.nodes[2] += 1e-6;
        let e = RosenbrockTableau::from_transformed("bad_node", 5, 4, k, 4, props).unwrap_err();
        assert!(e.to_string().contains("node"), "{e}");
        let mut k = base;
        k.gamma_t[3] += 1e-6;
        assert!(RosenbrockTableau::from_transformed("bad_gt", 5, 4, k, 4, props).is_err());
        // Claiming order 6 fails: the 20 conditions of order 6 do not hold.
        let k = TransformedCoefficients {
            gamma: good.gamma(),
            a: rows(&|i, j| good.a(i, j)),
            c: rows(&|i, j| good.c(i, j)),
            m: good.m().to_vec(),
            m_hat: good.m().to_vec(),
            nodes: good.nodes().to_vec(),
            gamma_t: good.time_coefficients().to_vec(),
            dense: vec![],
        };
        assert!(RosenbrockTableau::from_transformed("six", 6, 4, k, 4, props).is_err());
    }

    #[test]
    fn classical_and_transformed_forms_agree() {
        // ROS3P built from (α, Γ, b) transforms back to the same classical
        // coefficients, and its implementation-form values are the ones
        // worked out by hand from a = αΓ⁻¹, C = diag(1/γ) − Γ⁻¹:
        // a₂₁ = a₃₁ = 1/γ, a₃₂ = 0, C₂₁ = −1/γ².
        let t = ros3p();
        let g = t.gamma();
        assert!((t.a(1, 0) - 1.0 / g).abs() < 1e-14);
        assert!((t.a(2, 0) - 1.0 / g).abs() < 1e-14);
        assert!(t.a(2, 1).abs() < 1e-14);
        assert!((t.c(1, 0) + 1.0 / (g * g)).abs() < 1e-13);
        assert!((t.b()[0] - 2.0 / 3.0).abs() < 1e-14 && t.b()[1].abs() < 1e-14);
        assert_eq!((t.order(), t.embedded_order(), t.w_order()), (3, 2, 1));
        let r = rodas5p();
        assert_eq!((r.order(), r.embedded_order(), r.w_order()), (5, 4, 2));
        let r = rodas4();
        assert_eq!((r.order(), r.embedded_order(), r.w_order()), (4, 3, 1));
    }
}
