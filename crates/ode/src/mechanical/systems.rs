//! Reference mechanical systems: the damped oscillator the analysis and the
//! order tests run, and a 2-D mass–spring grid for benchmarks and scaling
//! tests (slide "Back to our problem...": springs and damping, "linear in v").

use super::MechanicalSystem;

/// x'' = −ω²x − 2ζωx' with mass m: F = m(−ω²x − 2ζωv). One degree of
/// freedom; the model problem of the Newmark analysis.
///
/// ```
/// use ode::mechanical::systems::DampedOscillator;
/// let o = DampedOscillator::new(2.0, 0.0, 1.0);
/// let (x, v) = o.exact(std::f64::consts::PI, 1.0, 0.0); // one period
/// assert!((x - 1.0).abs() < 1e-12 && v.abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedOscillator {
    /// Natural angular frequency ω (rad per unit time).
    pub omega: f64,
    /// Damping ratio ζ (0 undamped, < 1 underdamped).
    pub zeta: f64,
    inv_mass: [f64; 1],
}

impl DampedOscillator {
    /// ω, ζ and mass m (> 0).
    pub fn new(omega: f64, zeta: f64, mass: f64) -> Self {
        DampedOscillator {
            omega,
            zeta,
            inv_mass: [1.0 / mass],
        }
    }

    /// The exact state at time t from (x₀, v₀) at 0, for ζ < 1:
    /// x = e^{−ζωt}[x₀ cos ω_d t + (v₀ + ζωx₀)/ω_d sin ω_d t], ω_d = ω√(1 − ζ²).
    pub fn exact(&self, t: f64, x0: f64, v0: f64) -> (f64, f64) {
        let (w, z) = (self.omega, self.zeta);
        let wd = w * (1.0 - z * z).sqrt();
        let e = (-z * w * t).exp();
        let (s, c) = (wd * t).sin_cos();
        let x = e * (x0 * c + (v0 + z * w * x0) / wd * s);
        let v = e * (v0 * c - (w * w * x0 + z * w * v0) / wd * s);
        (x, v)
    }

    /// Total energy ½m v² + ½mω²x².
    pub fn energy(&self, x: f64, v: f64) -> f64 {
        0.5 / self.inv_mass[0] * (v * v + self.omega * self.omega * x * x)
    }
}

impl MechanicalSystem for DampedOscillator {
    fn dof(&self) -> usize {
        1
    }
    fn inv_mass(&self) -> &[f64] {
        &self.inv_mass
    }
    fn force(&self, _t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        let m = 1.0 / self.inv_mass[0];
        f[0] = -m * (self.omega * self.omega * x[0] + 2.0 * self.zeta * self.omega * v[0]);
    }
    fn velocity_dependent(&self) -> bool {
        self.zeta != 0.0
    }
    fn linear_in_v(&self) -> bool {
        true
    }
    fn force_dx(&self, _t: f64, _x: &[f64], _v: &[f64], dx: &[f64], out: &mut [f64]) -> bool {
        out[0] = -self.omega * self.omega * dx[0] / self.inv_mass[0];
        true
    }
    fn force_dv(&self, _t: f64, _x: &[f64], _v: &[f64], dv: &[f64], out: &mut [f64]) -> bool {
        out[0] = -2.0 * self.zeta * self.omega * dv[0] / self.inv_mass[0];
        true
    }
    fn force_dx_diagonal(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.force_dx(t, x, v, &[1.0], out)
    }
    fn force_jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        Some(vec![(0, 0)])
    }
    fn force_dx_values(&self, t: f64, x: &[f64], v: &[f64], values: &mut [f64]) -> bool {
        self.force_dx(t, x, v, &[1.0], values)
    }
    fn force_dv_values(&self, t: f64, x: &[f64], v: &[f64], values: &mut [f64]) -> bool {
        self.force_dv(t, x, v, &[1.0], values)
    }
    fn force_dv_diagonal(&self, t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        self.force_dv(t, x, v, &[1.0], out)
    }
}

/// One spring between degrees-of-freedom pairs (2i, 2i+1) and (2j, 2j+1).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Spring {
    i: usize,
    j: usize,
    rest: f64,
}

/// An n×n grid of particles in the plane, unit square at rest, joined by
/// structural (horizontal, vertical) and shear (diagonal) springs with
/// stiffness k and damping c along each spring, under gravity g (−y); the
/// top row is pinned (inverse mass 0). Per spring with d = xᵢ − xⱼ, L = |d|,
/// u = d/L:
///
/// Fᵢ = −k(L − L₀)u − c (u·(vᵢ − vⱼ)) u,  Fⱼ = −Fᵢ.
///
/// Affine in v, with ∂F/∂v = −c Σ uuᵀ blocks: symmetric negative
/// semidefinite, so the lecture's half-step matrix M − (Δt/2)∂F/∂v is SPD
/// (slide "Implicit Solve"). Degrees of freedom: 2n², particle p = (row r,
/// column c) at index p = r·n + c, row 0 at the top.
///
/// ```
/// use ode::mechanical::{MechanicalSystem, systems::SpringGrid};
/// let g = SpringGrid::new(4, 1.0, 100.0, 0.5, 9.81);
/// assert_eq!(g.dof(), 32);
/// let (x, v) = g.rest_state();
/// let mut f = vec![0.0; 32];
/// g.force(0.0, &x, &v, &mut f);
/// // At rest only gravity acts on a free particle: f_y = −m g.
/// assert!((f[2 * 5 + 1] + g.particle_mass() * 9.81).abs() < 1e-12);
/// ```
#[derive(Debug, Clone)]
pub struct SpringGrid {
    n: usize,
    k: f64,
    c: f64,
    g: f64,
    mass: f64,
    inv_mass: Vec<f64>,
    springs: Vec<Spring>,
}

impl SpringGrid {
    /// n×n particles (n ≥ 2) of total mass `total_mass`, spring stiffness
    /// `k`, spring damping `c`, gravity `g`.
    pub fn new(n: usize, total_mass: f64, k: f64, c: f64, g: f64) -> Self {
        let n = n.max(2);
        let mass = total_mass / (n * n) as f64;
        let h = 1.0 / (n - 1) as f64;
        let mut springs = Vec::new();
        let id = |r: usize, c: usize| r * n + c;
        for r in 0..n {
            for col in 0..n {
                if col + 1 < n {
                    springs.push(Spring {
                        i: id(r, col),
                        j: id(r, col + 1),
                        rest: h,
                    });
                }
                if r + 1 < n {
                    springs.push(Spring {
                        i: id(r, col),
                        j: id(r + 1, col),
                        rest: h,
                    });
                    let diag = h * std::f64::consts::SQRT_2;
                    if col + 1 < n {
                        springs.push(Spring {
                            i: id(r, col),
                            j: id(r + 1, col + 1),
                            rest: diag,
                        });
                    }
                    if col > 0 {
                        springs.push(Spring {
                            i: id(r, col),
                            j: id(r + 1, col - 1),
                            rest: diag,
                        });
                    }
                }
            }
        }
        let mut inv_mass = vec![1.0 / mass; 2 * n * n];
        inv_mass[..2 * n].fill(0.0);
        SpringGrid {
            n,
            k,
            c,
            g,
            mass,
            inv_mass,
            springs,
        }
    }

    /// Particles per side.
    pub fn side(&self) -> usize {
        self.n
    }

    /// Mass of one particle.
    pub fn particle_mass(&self) -> f64 {
        self.mass
    }

    /// Number of springs.
    pub fn springs(&self) -> usize {
        self.springs.len()
    }

    /// Positions at rest (row 0 at y = 1, row n−1 at y = 0) and zero velocity.
    pub fn rest_state(&self) -> (Vec<f64>, Vec<f64>) {
        let n = self.n;
        let h = 1.0 / (n - 1) as f64;
        let mut x = vec![0.0; 2 * n * n];
        for r in 0..n {
            for c in 0..n {
                let p = r * n + c;
                x[2 * p] = c as f64 * h;
                x[2 * p + 1] = 1.0 - r as f64 * h;
            }
        }
        (x, vec![0.0; 2 * n * n])
    }

    /// Highest angular frequency bound √(λ_max(K)/m) by Gershgorin on the
    /// rest-state stiffness: each particle has at most 8 springs, each adding
    /// at most 2k to a row sum, so ω_max ≤ √(16k/m).
    pub fn omega_max_bound(&self) -> f64 {
        (16.0 * self.k / self.mass).sqrt()
    }

    /// Kinetic plus spring energy (gravity excluded).
    pub fn energy(&self, x: &[f64], v: &[f64]) -> f64 {
        let mut e = 0.0;
        for (i, vi) in v.iter().enumerate() {
            if self.inv_mass[i] != 0.0 {
                e += 0.5 * self.mass * vi * vi;
            }
        }
        for s in &self.springs {
            let (d, l) = geometry(x, s);
            let _ = d;
            e += 0.5 * self.k * (l - s.rest).powi(2);
        }
        e
    }
}

/// d = xᵢ − xⱼ and L = |d|.
fn geometry(x: &[f64], s: &Spring) -> ([f64; 2], f64) {
    let d = [x[2 * s.i] - x[2 * s.j], x[2 * s.i + 1] - x[2 * s.j + 1]];
    // Not hypot: no overflow risk at grid scales, and sqrt is several times faster.
    (d, (d[0] * d[0] + d[1] * d[1]).sqrt())
}

fn pair(y: &[f64], s: &Spring) -> [f64; 2] {
    [y[2 * s.i] - y[2 * s.j], y[2 * s.i + 1] - y[2 * s.j + 1]]
}

/// The blocks G, −G, −G, G of one spring (∂Fᵢ/∂xᵢ = G, ∂Fᵢ/∂xⱼ = −G, ...).
fn write_blocks(out: &mut [f64], g: [[f64; 2]; 2]) {
    for (blk, sign) in [1.0, -1.0, -1.0, 1.0].into_iter().enumerate() {
        for a in 0..2 {
            for b in 0..2 {
                out[4 * blk + 2 * a + b] = sign * g[a][b];
            }
        }
    }
}

fn scatter(out: &mut [f64], s: &Spring, f: [f64; 2]) {
    out[2 * s.i] += f[0];
    out[2 * s.i + 1] += f[1];
    out[2 * s.j] -= f[0];
    out[2 * s.j + 1] -= f[1];
}

impl MechanicalSystem for SpringGrid {
    fn dof(&self) -> usize {
        2 * self.n * self.n
    }
    fn inv_mass(&self) -> &[f64] {
        &self.inv_mass
    }
    fn force(&self, _t: f64, x: &[f64], v: &[f64], f: &mut [f64]) {
        for p in 0..self.n * self.n {
            f[2 * p] = 0.0;
            f[2 * p + 1] = -self.mass * self.g;
        }
        for s in &self.springs {
            let (d, l) = geometry(x, s);
            let u = [d[0] / l, d[1] / l];
            let dv = pair(v, s);
            let mag = -self.k * (l - s.rest) - self.c * (u[0] * dv[0] + u[1] * dv[1]);
            scatter(f, s, [mag * u[0], mag * u[1]]);
        }
    }
    fn linear_in_v(&self) -> bool {
        true
    }
    fn velocity_dependent(&self) -> bool {
        self.c != 0.0
    }
    fn force_dv(&self, _t: f64, x: &[f64], _v: &[f64], dv: &[f64], out: &mut [f64]) -> bool {
        out.fill(0.0);
        for s in &self.springs {
            let (d, l) = geometry(x, s);
            let u = [d[0] / l, d[1] / l];
            let w = pair(dv, s);
            let mag = -self.c * (u[0] * w[0] + u[1] * w[1]);
            scatter(out, s, [mag * u[0], mag * u[1]]);
        }
        true
    }
    fn force_dv_diagonal(&self, _t: f64, x: &[f64], _v: &[f64], out: &mut [f64]) -> bool {
        out.fill(0.0);
        for s in &self.springs {
            let (d, l) = geometry(x, s);
            let u = [d[0] / l, d[1] / l];
            for (k, uk) in u.iter().enumerate() {
                out[2 * s.i + k] -= self.c * uk * uk;
                out[2 * s.j + k] -= self.c * uk * uk;
            }
        }
        true
    }
    fn force_dx(&self, _t: f64, x: &[f64], v: &[f64], dx: &[f64], out: &mut [f64]) -> bool {
        out.fill(0.0);
        for s in &self.springs {
            let (d, l) = geometry(x, s);
            let u = [d[0] / l, d[1] / l];
            let dd = pair(dx, s);
            let dv = pair(v, s);
            let ud = u[0] * dd[0] + u[1] * dd[1];
            let uv = u[0] * dv[0] + u[1] * dv[1];
            // P δd with P = I − uuᵀ, the derivative of u along δd times L.
            let pd = [dd[0] - ud * u[0], dd[1] - ud * u[1]];
            let vpd = dv[0] * pd[0] + dv[1] * pd[1];
            let a = 1.0 - s.rest / l;
            let mut g = [0.0; 2];
            for k in 0..2 {
                // Spring: −k[(1 − L₀/L) P + uuᵀ] δd.
                g[k] = -self.k * (a * pd[k] + ud * u[k]);
                // Damper: −c[(u·Δv) P δd + u (Δv·P δd)]/L.
                g[k] -= self.c * (uv * pd[k] + u[k] * vpd) / l;
            }
            scatter(out, s, g);
        }
        true
    }
    /// Per spring the four 2×2 blocks (i,i), (i,j), (j,i), (j,j), 16
    /// entries in that order, row-major within a block.
    fn force_jacobian_pattern(&self) -> Option<Vec<(usize, usize)>> {
        let mut p = Vec::with_capacity(16 * self.springs.len());
        for s in &self.springs {
            for (bi, bj) in [(s.i, s.i), (s.i, s.j), (s.j, s.i), (s.j, s.j)] {
                for a in 0..2 {
                    for b in 0..2 {
                        p.push((2 * bi + a, 2 * bj + b));
                    }
                }
            }
        }
        Some(p)
    }
    fn force_dx_values(&self, _t: f64, x: &[f64], v: &[f64], values: &mut [f64]) -> bool {
        for (s, out) in self.springs.iter().zip(values.chunks_exact_mut(16)) {
            let (d, l) = geometry(x, s);
            let u = [d[0] / l, d[1] / l];
            let dv = pair(v, s);
            let uv = u[0] * dv[0] + u[1] * dv[1];
            let pv = [dv[0] - uv * u[0], dv[1] - uv * u[1]];
            let r = 1.0 - s.rest / l;
            let mut g = [[0.0; 2]; 2];
            for a in 0..2 {
                for b in 0..2 {
                    let p = if a == b { 1.0 } else { 0.0 } - u[a] * u[b];
                    g[a][b] =
                        -self.k * (r * p + u[a] * u[b]) - self.c * (uv * p + u[a] * pv[b]) / l;
                }
            }
            write_blocks(out, g);
        }
        true
    }
    fn force_dv_values(&self, _t: f64, x: &[f64], _v: &[f64], values: &mut [f64]) -> bool {
        for (s, out) in self.springs.iter().zip(values.chunks_exact_mut(16)) {
            let (d, l) = geometry(x, s);
            let u = [d[0] / l, d[1] / l];
            let g = [
                [-self.c * u[0] * u[0], -self.c * u[0] * u[1]],
                [-self.c * u[1] * u[0], -self.c * u[1] * u[1]],
            ];
            write_blocks(out, g);
        }
        true
    }
    fn force_dx_diagonal(&self, _t: f64, x: &[f64], v: &[f64], out: &mut [f64]) -> bool {
        out.fill(0.0);
        for s in &self.springs {
            let (d, l) = geometry(x, s);
            let u = [d[0] / l, d[1] / l];
            let dv = pair(v, s);
            let uv = u[0] * dv[0] + u[1] * dv[1];
            let a = 1.0 - s.rest / l;
            for k in 0..2 {
                let p = 1.0 - u[k] * u[k];
                let spring = -self.k * (a * p + u[k] * u[k]);
                let damper = -self.c * (uv * p + u[k] * (dv[k] - uv * u[k])) / l;
                out[2 * s.i + k] += spring + damper;
                out[2 * s.j + k] += spring + damper;
            }
        }
        true
    }
}
