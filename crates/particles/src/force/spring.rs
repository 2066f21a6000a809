//! Damped springs (slides "Spring Force (no damping)" and "Spring Force
//! (with damping)": F = −kx − k_d ẋ, applied along the spring).
//!
//! The per-spring formulas live here once ([`Law`]); [`Springs`] (a list,
//! each spring with its own k, k_d, L) and [`super::Sheet`] (a cloth grid
//! whose springs share k and k_d and store nothing per spring) both use
//! them.

use serde::{Deserialize, Serialize};

use super::registry::{BuildCtx, ForceEntry, canonical};
use super::{Energy, Force, Power};
use crate::error::ParticleError;
use crate::store::Particles;
use crate::v3::{V3, add, add_pair, add_to, dot, get, norm, scale, sub};

/// One spring between particles `a` and `b`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spring {
    /// First particle.
    pub a: usize,
    /// Second particle.
    pub b: usize,
    /// Stiffness k (N/m), ≥ 0.
    pub k: f64,
    /// Damping k_d (kg/s), ≥ 0.
    #[serde(default)]
    pub kd: f64,
    /// Rest length L (m), ≥ 0.
    pub rest: f64,
}

/// The damped spring law between two particles: with d = x_a − x_b,
/// d̂ = d/|d|: F_a = −k(|d| − L)d̂ − k_d((v_a − v_b)·d̂)d̂ and F_b = −F_a.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Law {
    pub k: f64,
    pub kd: f64,
    pub rest: f64,
}

#[inline]
fn unit(d: V3) -> (V3, f64) {
    let l = norm(d);
    if l > 0.0 {
        (scale(1.0 / l, d), l)
    } else {
        // Coincident ends: no direction; the force is zero there.
        ([0.0; 3], 0.0)
    }
}

impl Law {
    #[inline]
    pub(crate) fn force(&self, x: &[f64], v: &[f64], a: usize, b: usize) -> V3 {
        let (n, l) = unit(sub(get(x, a), get(x, b)));
        let w = sub(get(v, a), get(v, b));
        scale(-self.k * (l - self.rest) - self.kd * dot(w, n), n)
    }
    #[inline]
    pub(crate) fn accumulate(&self, x: &[f64], v: &[f64], f: &mut [f64], a: usize, b: usize) {
        add_pair(f, a, b, self.force(x, v, a, b));
    }
    #[inline]
    pub(crate) fn add_dx(
        &self,
        x: &[f64],
        v: &[f64],
        dx: &[f64],
        out: &mut [f64],
        a: usize,
        b: usize,
    ) {
        let (n, l) = unit(sub(get(x, a), get(x, b)));
        if l == 0.0 {
            return;
        }
        let e = sub(get(dx, a), get(dx, b));
        let w = sub(get(v, a), get(v, b));
        // Elastic: −k[(1 − L/l)(I − n nᵀ) + n nᵀ] e.
        let en = dot(e, n);
        let ep = sub(e, scale(en, n));
        let el = add(scale(1.0 - self.rest / l, ep), scale(en, n));
        // Damping: −k_d/l [(w·n) P e + n (w·P e)], P = I − n nᵀ.
        let dmp = add(scale(dot(w, n), ep), scale(dot(w, ep), n));
        let g = add(scale(-self.k, el), scale(-self.kd / l, dmp));
        add_pair(out, a, b, g);
    }
    #[inline]
    pub(crate) fn add_dv(&self, x: &[f64], dv: &[f64], out: &mut [f64], a: usize, b: usize) {
        if self.kd == 0.0 {
            return;
        }
        let (n, _) = unit(sub(get(x, a), get(x, b)));
        let g = scale(-self.kd * dot(sub(get(dv, a), get(dv, b)), n), n);
        add_pair(out, a, b, g);
    }
    #[inline]
    pub(crate) fn add_dv_diagonal(&self, x: &[f64], out: &mut [f64], a: usize, b: usize) {
        // ∂F_a/∂v_a = ∂F_b/∂v_b = −k_d n nᵀ: diagonal −k_d n_d².
        if self.kd == 0.0 {
            return;
        }
        let (n, _) = unit(sub(get(x, a), get(x, b)));
        let g = [
            -self.kd * n[0] * n[0],
            -self.kd * n[1] * n[1],
            -self.kd * n[2] * n[2],
        ];
        add_to(out, a, g);
        add_to(out, b, g);
    }
    #[inline]
    pub(crate) fn energy(&self, x: &[f64], a: usize, b: usize) -> f64 {
        let l = norm(sub(get(x, a), get(x, b)));
        0.5 * self.k * (l - self.rest) * (l - self.rest)
    }
    /// (dissipated k_d (w·d̂)², fed in by kinematic ends −Σ F_end·v_end).
    #[inline]
    pub(crate) fn power(
        &self,
        p: &Particles,
        x: &[f64],
        v: &[f64],
        a: usize,
        b: usize,
    ) -> (f64, f64) {
        let (n, _) = unit(sub(get(x, a), get(x, b)));
        let (va, vb) = (get(v, a), get(v, b));
        let s = dot(sub(va, vb), n);
        let mut kin = 0.0;
        let (wa, wb) = (p.inv_mass_of(a), p.inv_mass_of(b));
        if wa == 0.0 || wb == 0.0 {
            let fa = self.force(x, v, a, b);
            if wa == 0.0 {
                kin -= dot(fa, va);
            }
            if wb == 0.0 {
                kin += dot(fa, vb);
            }
        }
        (self.kd * s * s, kin)
    }
    /// (|d| − L)/L, if L > 0.
    #[inline]
    pub(crate) fn stretch(&self, x: &[f64], a: usize, b: usize) -> Option<f64> {
        (self.rest > 0.0).then(|| (norm(sub(get(x, a), get(x, b))) - self.rest) / self.rest)
    }
}

/// A set of damped springs, each with its own k, k_d and L. With
/// d = x_a − x_b, d̂ = d/|d|:
/// F_a = −k(|d| − L)d̂ − k_d((v_a − v_b)·d̂)d̂ and F_b = −F_a
/// (Hooke's law along the spring plus damping of the stretching rate).
/// Elastic energy ½k(|d| − L)², dissipated power k_d((v_a − v_b)·d̂)².
/// Both Jacobian products are exact, including the damping term's
/// dependence on x; ∂F/∂v is symmetric negative semidefinite, so the
/// lecture's velocity solve is SPD.
///
/// ```
/// use particles::{Force, Particles, Spring, Springs};
/// let mut p = Particles::new();
/// p.push_dynamic(1.0, [0.0; 3], [0.0; 3]);
/// p.push_dynamic(1.0, [2.0, 0.0, 0.0], [0.0; 3]);
/// let s = Springs(vec![Spring { a: 0, b: 1, k: 3.0, kd: 0.0, rest: 1.0 }]);
/// let mut f = [0.0; 6];
/// s.accumulate(&p, 0.0, p.x0(), p.v0(), &mut f);
/// assert_eq!(f[0], 3.0); // stretched by 1: a pulled towards b
/// assert_eq!(s.energy(&p, 0.0, p.x0()).spring, 1.5);
/// ```
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Springs(pub Vec<Spring>);

fn law(s: &Spring) -> Law {
    Law {
        k: s.k,
        kd: s.kd,
        rest: s.rest,
    }
}

impl Force for Springs {
    fn accumulate(&self, _p: &Particles, _t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        for s in &self.0 {
            law(s).accumulate(x, v, f, s.a, s.b);
        }
    }
    fn add_dx(
        &self,
        _p: &Particles,
        _t: f64,
        x: &[f64],
        v: &[f64],
        dx: &[f64],
        out: &mut [f64],
    ) -> bool {
        for s in &self.0 {
            law(s).add_dx(x, v, dx, out, s.a, s.b);
        }
        true
    }
    fn add_dv(
        &self,
        _p: &Particles,
        _t: f64,
        x: &[f64],
        _v: &[f64],
        dv: &[f64],
        out: &mut [f64],
    ) -> bool {
        for s in &self.0 {
            law(s).add_dv(x, dv, out, s.a, s.b);
        }
        true
    }
    fn add_dv_diagonal(
        &self,
        _p: &Particles,
        _t: f64,
        x: &[f64],
        _v: &[f64],
        out: &mut [f64],
    ) -> bool {
        for s in &self.0 {
            law(s).add_dv_diagonal(x, out, s.a, s.b);
        }
        true
    }
    fn velocity_dependent(&self) -> bool {
        self.0.iter().any(|s| s.kd != 0.0)
    }
    fn linear_in_v(&self) -> bool {
        true
    }
    fn energy(&self, _p: &Particles, _t: f64, x: &[f64]) -> Energy {
        Energy {
            potential: 0.0,
            spring: self.0.iter().map(|s| law(s).energy(x, s.a, s.b)).sum(),
        }
    }
    fn power(&self, p: &Particles, _t: f64, x: &[f64], v: &[f64]) -> Power {
        let (mut damping, mut kinematic) = (0.0, 0.0);
        for s in &self.0 {
            let (d, k) = law(s).power(p, x, v, s.a, s.b);
            damping += d;
            kinematic += k;
        }
        Power {
            damping,
            kinematic,
            ..Power::default()
        }
    }
    fn for_each_link(&self, each: &mut dyn FnMut(usize, usize)) {
        for s in &self.0 {
            each(s.a, s.b);
        }
    }
    fn max_stretch(&self, x: &[f64]) -> Option<f64> {
        self.0
            .iter()
            .filter_map(|s| law(s).stretch(x, s.a, s.b))
            .reduce(f64::max)
    }
}

/// Check a spring's ends and coefficients: ends exist and differ,
/// k, k_d, L ≥ 0 and, for the lighter dynamic end of mass m,
/// Δt²k/m ≤ 10⁴ and Δt k_d/m ≤ 10⁶ ([`crate::validate`]).
pub(crate) fn check_spring(
    s: &Spring,
    p: &Particles,
    dt: f64,
    at: &str,
) -> Result<(), ParticleError> {
    use crate::validate::{MAX_DAMPING_RATIO, MAX_STIFFNESS_RATIO, bad, check};
    let n = p.len();
    for (end, idx) in [("a", s.a), ("b", s.b)] {
        if idx >= n {
            return Err(ParticleError::MissingParticle {
                field: format!("{at}.{end}"),
                index: idx,
                count: n,
            });
        }
    }
    if s.a == s.b {
        return Err(bad(format!("{at}.b"), s.b, "a particle other than `a`"));
    }
    check(s.k >= 0.0, || format!("{at}.k"), s.k, ">= 0")?;
    check(s.kd >= 0.0, || format!("{at}.kd"), s.kd, ">= 0")?;
    check(s.rest >= 0.0, || format!("{at}.rest"), s.rest, ">= 0")?;
    let w = p.inv_mass_of(s.a).max(p.inv_mass_of(s.b));
    check(
        dt * dt * s.k * w <= MAX_STIFFNESS_RATIO,
        || format!("{at}.k"),
        s.k,
        "<= 1e4 m/dt^2 (dt^2 k/m <= 1e4 for the lighter end)",
    )?;
    check(
        dt * s.kd * w <= MAX_DAMPING_RATIO,
        || format!("{at}.kd"),
        s.kd,
        "<= 1e6 m/dt (dt kd/m <= 1e6 for the lighter end)",
    )
}

fn build(v: &serde_json::Value, ctx: &BuildCtx) -> Result<Box<dyn Force + Send>, ParticleError> {
    let springs: Vec<Spring> = ctx.parse(v)?;
    for (k, s) in springs.iter().enumerate() {
        check_spring(s, ctx.particles, ctx.dt, &format!("{}[{k}]", ctx.at))?;
    }
    Ok(Box::new(Springs(springs)))
}

/// `"springs": [{ "a", "b", "k", "kd", "rest" }]`.
pub(crate) const ENTRY: ForceEntry = ForceEntry {
    key: "springs",
    summary: "damped springs between particles by index, each with its own k, kd, rest",
    build,
    canonical: canonical::<Vec<Spring>>,
};
