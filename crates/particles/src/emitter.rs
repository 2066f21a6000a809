//! Procedural particles (homework: "a particle system based either on
//! F = ma or procedural simulation ... smoke, fire, water"): an emitter
//! gives birth to particles at a rate, each living for a lifetime.
//!
//! An emitter owns a pool of ⌈rate·lifetime⌉ + 1 particles, allocated when
//! the scene is built, so a run allocates nothing. Unborn and dead pool
//! particles are inert: inverse mass 0 and no path, so no force moves them,
//! no collider, ball contact or force sees them and nothing draws them.
//! Birth j happens at t_j = start + j/rate in slot j mod pool, with a
//! velocity drawn in a cone about `direction`; the particle dies at
//! t_j + lifetime, before its slot is reused. Only emitter scenes carry the
//! birth-time attribute.

use serde::{Deserialize, Serialize};

use crate::store::Particles;
use crate::v3::{V3, add, cross, norm, scale, set};

/// An emitter as a scene file states it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EmitterSpec {
    /// Nozzle position (m).
    pub position: V3,
    /// Mean direction of emission (normalised on load).
    pub direction: V3,
    /// Half-angle of the emission cone (rad), in [0, π].
    #[serde(default)]
    pub spread: f64,
    /// Mean launch speed (m/s), ≥ 0.
    pub speed: f64,
    /// Launch speeds are uniform in speed·[1 − jitter, 1 + jitter]; in [0, 1].
    #[serde(default)]
    pub speed_jitter: f64,
    /// Births per second, > 0.
    pub rate: f64,
    /// Lifetime of each particle (s), > 0.
    pub lifetime: f64,
    /// Mass of each particle (kg), > 0.
    pub mass: f64,
    /// Radius (m), ≥ 0, for colliders.
    #[serde(default)]
    pub radius: Option<f64>,
    /// Time of the first birth (s), ≥ 0.
    #[serde(default)]
    pub start: f64,
    /// No births after this time (s); `null` = until the end.
    #[serde(default)]
    pub stop: Option<f64>,
    /// Seed of the launch directions and speeds.
    #[serde(default)]
    pub seed: u64,
}

impl EmitterSpec {
    /// Particles in the pool: ⌈rate·lifetime⌉ + 1, so a slot is free again
    /// before it is reused.
    pub fn pool(&self) -> f64 {
        (self.rate * self.lifetime).ceil() + 1.0
    }
}

/// An emitter at run time: its spec, its pool and how many births and
/// deaths it has done.
#[derive(Debug, Clone, PartialEq)]
pub struct Emitter {
    /// The spec.
    pub spec: EmitterSpec,
    /// First particle of the pool.
    pub base: usize,
    /// Particles in the pool.
    pub pool: usize,
    born: u64,
    dead: u64,
    basis: [V3; 3],
}

fn splitmix(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    // Uniform in [0, 1).
    (z >> 11) as f64 / (1u64 << 53) as f64
}

impl Emitter {
    /// Add the pool to `p` (inert particles at the nozzle) and return the
    /// emitter; `spec.direction` must be a unit vector. Call
    /// [`Particles::make_mutable`] once all particles are in (the scene
    /// loader does), so births and deaths allocate nothing.
    pub fn new(spec: EmitterSpec, p: &mut Particles) -> Emitter {
        let base = p.len();
        let pool = spec.pool() as usize;
        for _ in 0..pool {
            let i = p.push_inert(spec.position);
            if let Some(r) = spec.radius {
                p.set_radius(i, r);
            }
            p.set_birth(i, f64::NEG_INFINITY);
        }
        let d = spec.direction;
        // Two unit vectors normal to d.
        let helper = if d[0].abs() < 0.9 {
            [1.0, 0.0, 0.0]
        } else {
            [0.0, 1.0, 0.0]
        };
        let e1 = cross(d, helper);
        let e1 = scale(1.0 / norm(e1), e1);
        let e2 = cross(d, e1);
        Emitter {
            spec,
            base,
            pool,
            born: 0,
            dead: 0,
            basis: [d, e1, e2],
        }
    }

    /// Births so far.
    pub fn born(&self) -> u64 {
        self.born
    }

    fn birth_time(&self, j: u64) -> f64 {
        self.spec.start + j as f64 / self.spec.rate
    }

    /// Launch velocity of birth j: uniform on the spherical cap of
    /// half-angle `spread` about the direction, speed jittered.
    fn launch(&self, j: u64) -> V3 {
        let mut s = self.spec.seed ^ j.wrapping_mul(0xD129_0F0F_A5A5_0F0F);
        let (u1, u2, u3) = (splitmix(&mut s), splitmix(&mut s), splitmix(&mut s));
        let cos_max = self.spec.spread.cos();
        let c = 1.0 - u1 * (1.0 - cos_max);
        let sn = (1.0 - c * c).max(0.0).sqrt();
        let phi = 2.0 * std::f64::consts::PI * u2;
        let speed = self.spec.speed * (1.0 + self.spec.speed_jitter * (2.0 * u3 - 1.0));
        let [d, e1, e2] = self.basis;
        scale(
            speed,
            add(
                scale(c, d),
                add(scale(sn * phi.cos(), e1), scale(sn * phi.sin(), e2)),
            ),
        )
    }

    /// Deaths and births up to time t (the end of a step): a particle whose
    /// lifetime is over becomes inert where it is; a birth at t_j ≤ t
    /// starts at the nozzle advanced by its velocity over t − t_j. Returns
    /// the number of births and deaths.
    pub fn update(&mut self, t: f64, p: &mut Particles, x: &mut [f64], v: &mut [f64]) -> usize {
        let mut changed = 0;
        while self.dead < self.born && self.birth_time(self.dead) + self.spec.lifetime <= t {
            let i = self.base + (self.dead % self.pool as u64) as usize;
            p.set_inv_mass(i, 0.0);
            set(v, i, [0.0; 3]);
            self.dead += 1;
            changed += 1;
        }
        let w = 1.0 / self.spec.mass;
        loop {
            let tj = self.birth_time(self.born);
            if tj > t || self.spec.stop.is_some_and(|s| tj > s) {
                break;
            }
            let i = self.base + (self.born % self.pool as u64) as usize;
            let vj = self.launch(self.born);
            p.set_inv_mass(i, w);
            p.set_birth(i, tj);
            set(x, i, add(self.spec.position, scale(t - tj, vj)));
            set(v, i, vj);
            self.born += 1;
            changed += 1;
        }
        changed
    }

    /// `true` if particle i of the pool is alive at time t.
    pub fn alive(&self, p: &Particles, i: usize) -> bool {
        (self.base..self.base + self.pool).contains(&i) && p.inv_mass_of(i) > 0.0
    }

    /// Age of pool particle i at time t (s).
    pub fn age(&self, p: &Particles, i: usize, t: f64) -> f64 {
        p.birth().map_or(0.0, |b| t - b.get(i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::v3::dot;

    fn launch_speed_range(spec: &EmitterSpec) -> (f64, f64) {
        (
            spec.speed * (1.0 - spec.speed_jitter),
            spec.speed * (1.0 + spec.speed_jitter),
        )
    }

    #[test]
    fn launches_stay_in_the_cone_and_the_speed_range() {
        let spec = EmitterSpec {
            position: [0.0; 3],
            direction: [0.0, 1.0, 0.0],
            spread: 0.3,
            speed: 2.0,
            speed_jitter: 0.1,
            rate: 100.0,
            lifetime: 1.0,
            mass: 1.0,
            radius: None,
            start: 0.0,
            stop: None,
            seed: 3,
        };
        let mut p = Particles::new();
        let e = Emitter::new(spec.clone(), &mut p);
        assert_eq!(e.pool, 101);
        let (lo, hi) = launch_speed_range(&spec);
        let mut min_cos: f64 = 1.0;
        for j in 0..2000 {
            let v = e.launch(j);
            let s = norm(v);
            assert!(s >= lo * (1.0 - 1e-12) && s <= hi * (1.0 + 1e-12));
            min_cos = min_cos.min(dot(v, [0.0, 1.0, 0.0]) / s);
        }
        assert!(min_cos >= 0.3f64.cos() - 1e-12);
        // The cone is filled: some launches are near its rim.
        assert!(min_cos < 0.3f64.cos() + 0.01);
    }
}
