//! Linear test problems y' = A y with closed-form solutions.

use super::{Invariant, Problem};
use crate::OdeSystem;

/// The lecture's model problem y' = λy for real λ (slide "Well-Posed vs.
/// Ill-Posed ODEs"), y(0) = 1, exact y = e^{λt}; well-posed for λ < 0.
///
/// Named `linear_real` unless renamed with [`named`](Self::named); stiff
/// when λ(t₁ − t₀) < −200 (stability, not accuracy, then limits explicit
/// steps). Default span [0, 1].
///
/// ```
/// use ode::problems::{LinearScalar, Problem};
/// let p = LinearScalar::new(-2.0);
/// let mut y = [0.0];
/// assert!(p.exact(1.0, &mut y));
/// assert!((y[0] - (-2.0f64).exp()).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct LinearScalar {
    /// The eigenvalue λ.
    pub lambda: f64,
    /// End time t₁ (default 1).
    pub t1: f64,
    name: &'static str,
}

impl LinearScalar {
    /// y' = λy on [0, 1], y(0) = 1.
    pub fn new(lambda: f64) -> Self {
        LinearScalar {
            lambda,
            t1: 1.0,
            name: "linear_real",
        }
    }
    /// The same problem under another stable name (for catalog variants).
    pub fn named(mut self, name: &'static str) -> Self {
        self.name = name;
        self
    }
}

impl OdeSystem for LinearScalar {
    #[inline]
    fn dim(&self) -> usize {
        1
    }
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64], dydt: &mut [f64]) {
        dydt[0] = self.lambda * y[0];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], jac: &mut [f64]) -> bool {
        jac[0] = self.lambda;
        true
    }
    fn jvp(&self, _t: f64, _y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        out[0] = self.lambda * v[0];
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

impl Problem for LinearScalar {
    fn name(&self) -> &str {
        self.name
    }
    fn y0(&self) -> Vec<f64> {
        vec![1.0]
    }
    fn t1(&self) -> f64 {
        self.t1
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        out[0] = (self.lambda * t).exp();
        true
    }
    fn is_stiff(&self) -> bool {
        self.lambda * self.t1 < -200.0
    }
}

/// y' = λy for complex λ = a + ib, written as the real 2-D system
/// (y₁, y₂) = (Re y, Im y):  y₁' = a y₁ − b y₂,  y₂' = b y₁ + a y₂.
///
/// y(0) = 1, exact y(t) = e^{at}(cos bt, sin bt). A method's amplification
/// on it is R(λΔt), so it probes R off the real axis (slide "Well-Posed
/// vs. Ill-Posed ODEs"). Name `linear_complex`, span [0, 2].
#[derive(Debug, Clone, PartialEq)]
pub struct LinearComplex {
    /// Re λ.
    pub re: f64,
    /// Im λ.
    pub im: f64,
    /// End time t₁ (default 2).
    pub t1: f64,
}

impl LinearComplex {
    /// λ = re + i·im on [0, 2].
    pub fn new(re: f64, im: f64) -> Self {
        LinearComplex { re, im, t1: 2.0 }
    }
}

impl OdeSystem for LinearComplex {
    #[inline]
    fn dim(&self) -> usize {
        2
    }
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = self.re * y[0] - self.im * y[1];
        d[1] = self.im * y[0] + self.re * y[1];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        // Column-major [[a, −b], [b, a]].
        j.copy_from_slice(&[self.re, self.im, -self.im, self.re]);
        true
    }
    fn jvp(&self, t: f64, _y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.rhs(t, v, out);
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

impl Problem for LinearComplex {
    fn name(&self) -> &str {
        "linear_complex"
    }
    fn y0(&self) -> Vec<f64> {
        vec![1.0, 0.0]
    }
    fn t1(&self) -> f64 {
        self.t1
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        let m = (self.re * t).exp();
        out[0] = m * (self.im * t).cos();
        out[1] = m * (self.im * t).sin();
        true
    }
    fn is_stiff(&self) -> bool {
        self.re * self.t1 < -200.0
    }
}

/// Harmonic oscillator x'' = −ω²x as y = (x, v): x' = v, v' = −ω²x.
///
/// y(0) = (1, 0), exact x = cos ωt, v = −ω sin ωt. Eigenvalues ±iω, on the
/// imaginary axis, where forward Euler and SSP RK2 are unstable for every
/// Δt and SSP RK3 and RK4 are stable for |ω|Δt ≤ √3 and 2√2. Invariant:
/// energy E = ½v² + ½ω²x². Name `harmonic_oscillator`, span [0, 4π].
#[derive(Debug, Clone, PartialEq)]
pub struct HarmonicOscillator {
    /// Angular frequency ω.
    pub omega: f64,
}

impl HarmonicOscillator {
    /// Oscillator of angular frequency ω.
    pub fn new(omega: f64) -> Self {
        HarmonicOscillator { omega }
    }
}

impl OdeSystem for HarmonicOscillator {
    #[inline]
    fn dim(&self) -> usize {
        2
    }
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        d[0] = y[1];
        d[1] = -self.omega * self.omega * y[0];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        j.copy_from_slice(&[0.0, -self.omega * self.omega, 1.0, 0.0]);
        true
    }
    fn jvp(&self, t: f64, _y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.rhs(t, v, out);
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

impl Problem for HarmonicOscillator {
    fn name(&self) -> &str {
        "harmonic_oscillator"
    }
    fn y0(&self) -> Vec<f64> {
        vec![1.0, 0.0]
    }
    fn t1(&self) -> f64 {
        4.0 * std::f64::consts::PI
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        out[0] = (self.omega * t).cos();
        out[1] = -self.omega * (self.omega * t).sin();
        true
    }
    fn invariants(&self, _t: f64, y: &[f64]) -> Vec<Invariant> {
        vec![Invariant {
            name: "energy",
            value: 0.5 * y[1] * y[1] + 0.5 * self.omega * self.omega * y[0] * y[0],
        }]
    }
}

/// Damped oscillator x'' + 2ζωx' + ω²x = 0 as y = (x, v).
///
/// y(0) = (1, 0). With σ = ζω and k = v₀ + σx₀ the exact solution is
/// x = e^{−σt}[x₀ C(t) + k S(t)], v = −σx + e^{−σt}[x₀ C'(t) + k C(t)], where
/// for ζ < 1, ω_d = ω√(1 − ζ²): C = cos ω_d t, S = sin(ω_d t)/ω_d; for ζ > 1,
/// ω_d = ω√(ζ² − 1): C = cosh ω_d t, S = sinh(ω_d t)/ω_d; for ζ = 1: C = 1,
/// S = t. Eigenvalues −σ ± iω_d. Name `damped_oscillator`, span [0, 10].
#[derive(Debug, Clone, PartialEq)]
pub struct DampedOscillator {
    /// Undamped angular frequency ω.
    pub omega: f64,
    /// Damping ratio ζ ≥ 0.
    pub zeta: f64,
}

impl DampedOscillator {
    /// Oscillator with frequency ω and damping ratio ζ.
    pub fn new(omega: f64, zeta: f64) -> Self {
        DampedOscillator { omega, zeta }
    }
}

impl OdeSystem for DampedOscillator {
    #[inline]
    fn dim(&self) -> usize {
        2
    }
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let w = self.omega;
        d[0] = y[1];
        d[1] = -w * w * y[0] - 2.0 * self.zeta * w * y[1];
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        let w = self.omega;
        j.copy_from_slice(&[0.0, -w * w, 1.0, -2.0 * self.zeta * w]);
        true
    }
    fn jvp(&self, t: f64, _y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.rhs(t, v, out);
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

impl Problem for DampedOscillator {
    fn name(&self) -> &str {
        "damped_oscillator"
    }
    fn y0(&self) -> Vec<f64> {
        vec![1.0, 0.0]
    }
    fn t1(&self) -> f64 {
        10.0
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        let (x0, v0) = (1.0, 0.0);
        let w = self.omega;
        let sigma = self.zeta * w;
        let k = v0 + sigma * x0;
        let disc = 1.0 - self.zeta * self.zeta;
        // (C, S, C') for the three damping regimes.
        let (c, s, dc) = if disc > 0.0 {
            let wd = w * disc.sqrt();
            let (sn, cs) = (wd * t).sin_cos();
            (cs, sn / wd, -wd * sn)
        } else if disc < 0.0 {
            let wd = w * (-disc).sqrt();
            let (sh, ch) = ((wd * t).sinh(), (wd * t).cosh());
            (ch, sh / wd, wd * sh)
        } else {
            (1.0, t, 0.0)
        };
        let e = (-sigma * t).exp();
        out[0] = e * (x0 * c + k * s);
        out[1] = -sigma * out[0] + e * (x0 * dc + k * c);
        true
    }
}

/// Semi-discrete heat equation u_t = κ u_xx on (0, 1) with u = 0 at both
/// ends, second-order central differences on N interior points x_i =
/// i/(N+1):  y_i' = κ(N+1)²(y_{i−1} − 2y_i + y_{i+1}).
///
/// This is y' = A y with A the 1-D Laplacian stencil, applied matrix-free.
/// With y_i(0) = sin(πx_i) (an eigenvector of A) the exact semi-discrete
/// solution is y_i(t) = e^{μt} sin(πx_i), μ = −4κ(N+1)² sin²(π/(2(N+1))).
/// The eigenvalues of A lie in (−4κ(N+1)², 0), so explicit steps need
/// Δt ≲ 2.8/(4κ(N+1)²): stiff for fine grids. Name `heat_1d`, span [0, 0.1].
///
/// ```
/// use ode::{OdeSystem, problems::Heat1d};
/// let h = Heat1d::with_coefficient(3, 1.0); // y' = tridiag(1, −2, 1) y
/// let mut d = [0.0; 3];
/// h.rhs(0.0, &[1.0, 0.0, 0.0], &mut d);
/// assert_eq!(d, [-2.0, 1.0, 0.0]);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Heat1d {
    n: usize,
    /// The stencil weight κ(N+1)².
    coef: f64,
}

impl Heat1d {
    /// N interior points, κ = 1: stencil weight (N+1)².
    pub fn new(n: usize) -> Self {
        let h = (n + 1) as f64;
        Heat1d { n, coef: h * h }
    }
    /// N points with stencil weight `coef` (1 gives tridiag(1, −2, 1)).
    pub fn with_coefficient(n: usize, coef: f64) -> Self {
        Heat1d { n, coef }
    }
    /// The eigenvalue μ of the initial mode sin(πx_i).
    pub fn mode_eigenvalue(&self) -> f64 {
        let s = (std::f64::consts::PI / (2.0 * (self.n + 1) as f64)).sin();
        -4.0 * self.coef * s * s
    }

    /// The body of [`OdeSystem::rhs_axpy`], inlined into [`StencilAxpy`]'s
    /// `with_simd` so that it is compiled with the dispatched features.
    #[inline(always)]
    fn stencil_axpy(
        &self,
        _t: f64,
        x: &[f64],
        base: &[f64],
        a: f64,
        out: &mut [f64],
        mut dydt: Option<&mut [f64]>,
    ) -> bool {
        let n = self.n;
        let c = self.coef;
        // v − v is the test itself (0 or NaN), not a slip.
        #[allow(clippy::eq_op)]
        let bits = |v: f64| (v - v).to_bits();
        let mut end = |i: usize, f: f64| {
            if let Some(d) = dydt.as_deref_mut() {
                d[i] = f;
            }
            out[i] = base[i] + a * f;
            bits(out[i])
        };
        let mut nonfinite = match n {
            0 => return true,
            1 => return end(0, -2.0 * c * x[0]) == 0,
            _ => end(0, c * (x[1] - 2.0 * x[0])) | end(n - 1, c * (x[n - 2] - 2.0 * x[n - 1])),
        };
        let stencil = x.windows(3).zip(&base[1..n - 1]);
        let inner = &mut out[1..n - 1];
        match dydt {
            Some(d) => {
                for ((w, b), (o, di)) in stencil.zip(inner.iter_mut().zip(&mut d[1..n - 1])) {
                    let f = c * (w[0] - 2.0 * w[1] + w[2]);
                    *di = f;
                    let v = b + a * f;
                    *o = v;
                    nonfinite |= bits(v);
                }
            }
            // Forward Euler and every first stage update from the point
            // the stencil reads: one input stream instead of two (the
            // second load per element cost 14 % at n = 10⁶ in cache), and
            // w[1] is base[i], so the value is the same.
            None if std::ptr::eq(x, base) => {
                for (w, o) in x.windows(3).zip(inner.iter_mut()) {
                    let v = w[1] + a * (c * (w[0] - 2.0 * w[1] + w[2]));
                    *o = v;
                    nonfinite |= bits(v);
                }
            }
            None => {
                for ((w, b), o) in stencil.zip(inner.iter_mut()) {
                    let v = b + a * (c * (w[0] - 2.0 * w[1] + w[2]));
                    *o = v;
                    nonfinite |= bits(v);
                }
            }
        }
        nonfinite == 0
    }
}

/// [`Heat1d`]'s fused update as a `pulp` operation: `with_simd` is
/// compiled with the CPU features `pulp` dispatches to and the pass is
/// inlined into it. A closure is not reliably: one that fits in eight
/// words goes through `pulp`'s register-passing path, where its call shim
/// stayed a baseline function (no AVX instruction in the disassembly, SSE2
/// speed).
struct StencilAxpy<'a> {
    sys: &'a Heat1d,
    t: f64,
    x: &'a [f64],
    base: &'a [f64],
    a: f64,
    out: &'a mut [f64],
    dydt: Option<&'a mut [f64]>,
}

impl pulp::WithSimd for StencilAxpy<'_> {
    type Output = bool;
    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) -> bool {
        let StencilAxpy {
            sys,
            t,
            x,
            base,
            a,
            out,
            dydt,
        } = self;
        sys.stencil_axpy(t, x, base, a, out, dydt)
    }
}

impl OdeSystem for Heat1d {
    #[inline]
    fn dim(&self) -> usize {
        self.n
    }
    #[inline]
    fn rhs(&self, _t: f64, y: &[f64], d: &mut [f64]) {
        let n = self.n;
        let c = self.coef;
        if n == 1 {
            d[0] = -2.0 * c * y[0];
            return;
        }
        if n == 0 {
            return;
        }
        d[0] = c * (y[1] - 2.0 * y[0]);
        // Windows keep the interior loop free of bounds checks.
        for (di, w) in d[1..n - 1].iter_mut().zip(y.windows(3)) {
            *di = c * (w[0] - 2.0 * w[1] + w[2]);
        }
        d[n - 1] = c * (y[n - 2] - 2.0 * y[n - 1]);
    }
    /// The stencil and the stage update in one loop: fᵢ is computed with
    /// the expression of `rhs`, so the result is bitwise the default's.
    /// Finiteness is tested on each value as it is written: v − v is +0
    /// (no bit set) for a finite v and NaN otherwise, so the OR of those
    /// bits over the pass is zero iff every value is finite. A subtract
    /// and an OR per element, where |v| ≤ MAX costs a mask, a compare and
    /// an OR (measured 12.2 → 11.4 ms for 20 steps at n = 10⁶).
    ///
    /// From 64 values on, the pass runs under `pulp`'s run-time dispatch,
    /// compiled for the widest vectors the CPU has (AVX2 here, four
    /// doubles an instruction) instead of the SSE2 baseline. At n = 10⁶
    /// the states sit in L3: an SSE2 pass is bound by arithmetic, where
    /// the finiteness test cost 1.36× the unchecked loop; an AVX2 pass is
    /// closer to the cache's bandwidth, and the test cost 0.99–1.13× the
    /// unchecked AVX2 loop over three bench runs. Rust contracts no a·b + c
    /// into an FMA and reorders no sum at any width, so the bits are the
    /// baseline's (tested against the two-pass default).
    fn rhs_axpy(
        &self,
        t: f64,
        x: &[f64],
        base: &[f64],
        a: f64,
        out: &mut [f64],
        dydt: Option<&mut [f64]>,
    ) -> bool {
        // A short pass would spend more on the dispatch than it saves.
        if self.n < 64 {
            return self.stencil_axpy(t, x, base, a, out, dydt);
        }
        pulp::Arch::new().dispatch(StencilAxpy {
            sys: self,
            t,
            x,
            base,
            a,
            out,
            dydt,
        })
    }
    fn jacobian(&self, _t: f64, _y: &[f64], j: &mut [f64]) -> bool {
        let n = self.n;
        j.fill(0.0);
        for i in 0..n {
            j[i + i * n] = -2.0 * self.coef;
            if i > 0 {
                j[i + (i - 1) * n] = self.coef;
                j[i - 1 + i * n] = self.coef;
            }
        }
        true
    }
    fn jvp(&self, t: f64, _y: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.rhs(t, v, out);
        true
    }
    fn jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        let n = self.n;
        let mut p = Vec::with_capacity(3 * n);
        for i in 0..n {
            if i > 0 {
                p.push((i, i - 1));
            }
            p.push((i, i));
            if i + 1 < n {
                p.push((i, i + 1));
            }
        }
        Some(p)
    }
    fn jacobian_sparse_values(&self, _t: f64, _y: &[f64], values: &mut [f64]) -> bool {
        let n = self.n;
        let mut k = 0;
        for i in 0..n {
            if i > 0 {
                values[k] = self.coef;
                k += 1;
            }
            values[k] = -2.0 * self.coef;
            k += 1;
            if i + 1 < n {
                values[k] = self.coef;
                k += 1;
            }
        }
        true
    }
    fn is_linear(&self) -> bool {
        true
    }
}

impl Problem for Heat1d {
    fn name(&self) -> &str {
        "heat_1d"
    }
    fn y0(&self) -> Vec<f64> {
        let h = 1.0 / (self.n + 1) as f64;
        (1..=self.n)
            .map(|i| (std::f64::consts::PI * i as f64 * h).sin())
            .collect()
    }
    fn t1(&self) -> f64 {
        0.1
    }
    fn exact(&self, t: f64, out: &mut [f64]) -> bool {
        let e = (self.mode_eigenvalue() * t).exp();
        let h = 1.0 / (self.n + 1) as f64;
        for (i, o) in out.iter_mut().enumerate() {
            *o = e * (std::f64::consts::PI * (i + 1) as f64 * h).sin();
        }
        true
    }
    fn is_stiff(&self) -> bool {
        4.0 * self.coef * self.t1() > 200.0
    }
}
