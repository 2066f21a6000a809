//! Uniform-grid broadphase with spatial hashing (Teschner et al., "Optimized
//! Spatial Hashing for Collision Detection of Deformable Objects", VMV 2003):
//! a counting sort of particles by hashed cell, so building is O(n) and a
//! neighbour query visits the 27 cells around a particle. All buffers are
//! kept between builds; after the first build at a given n nothing is
//! allocated.

/// Hashed uniform grid of particle indices.
#[derive(Debug, Clone, Default)]
pub struct HashGrid {
    cell: f64,
    mask: usize,
    bucket_of: Vec<u32>,
    key: Vec<u64>,
    start: Vec<u32>,
    sorted: Vec<u32>,
}

/// The cell's coordinates packed in 21 bits each: equal keys for distinct
/// cells need coordinates 2²¹ cells apart, never neighbours.
#[inline]
fn pack(ix: i64, iy: i64, iz: i64) -> u64 {
    const M: u64 = (1 << 21) - 1;
    ((ix as u64 & M) << 42) | ((iy as u64 & M) << 21) | (iz as u64 & M)
}

#[inline]
fn hash(ix: i64, iy: i64, iz: i64) -> usize {
    // Large primes of Teschner et al.; wrapping keeps negative cells valid.
    ((ix.wrapping_mul(73_856_093)) ^ (iy.wrapping_mul(19_349_663)) ^ (iz.wrapping_mul(83_492_791)))
        as usize
}

impl HashGrid {
    /// An empty grid.
    pub fn new() -> Self {
        Self::default()
    }

    /// Cell index of coordinate `c`.
    #[inline]
    fn ci(&self, c: f64) -> i64 {
        (c / self.cell).floor() as i64
    }

    /// Bucket index of the cell containing `p`.
    #[inline]
    pub fn bucket(&self, p: [f64; 3]) -> usize {
        hash(self.ci(p[0]), self.ci(p[1]), self.ci(p[2])) & self.mask
    }

    /// Sort the points `x` (flattened, three per point) into cells of edge
    /// `cell` (> 0; for contact detection at least the largest contact
    /// distance).
    pub fn build(&mut self, x: &[f64], cell: f64) {
        let n = x.len() / 3;
        self.cell = cell;
        let buckets = (2 * n).next_power_of_two().max(16);
        self.mask = buckets - 1;
        self.bucket_of.resize(n, 0);
        self.key.resize(n, 0);
        self.sorted.resize(n, 0);
        self.start.clear();
        self.start.resize(buckets + 1, 0);
        for i in 0..n {
            let (cx, cy, cz) = (
                self.ci(x[3 * i]),
                self.ci(x[3 * i + 1]),
                self.ci(x[3 * i + 2]),
            );
            let b = hash(cx, cy, cz) & self.mask;
            self.bucket_of[i] = b as u32;
            self.key[i] = pack(cx, cy, cz);
            self.start[b + 1] += 1;
        }
        for b in 0..buckets {
            self.start[b + 1] += self.start[b];
        }
        // Fill each bucket from its end: afterwards start[b + 1] is the
        // begin of bucket b, so one rotation gives begin/end pairs.
        for i in (0..n).rev() {
            let b = self.bucket_of[i] as usize;
            self.start[b + 1] -= 1;
            self.sorted[self.start[b + 1] as usize] = i as u32;
        }
        self.start.rotate_left(1);
        self.start[buckets] = n as u32;
    }

    /// Particle indices in bucket `b`.
    #[inline]
    pub fn bucket_items(&self, b: usize) -> &[u32] {
        &self.sorted[self.start[b] as usize..self.start[b + 1] as usize]
    }

    /// Particles in storage order of the sorted buckets (a cache-friendly
    /// visiting order).
    pub fn sorted(&self) -> &[u32] {
        &self.sorted
    }

    /// Call `f(j)` once for every particle j in the 27 cells around `p`.
    /// Hash collisions put other cells' particles in the same bucket; the
    /// stored cell key filters them, so no pair is seen twice.
    #[inline]
    pub fn for_each_neighbour(&self, p: [f64; 3], mut f: impl FnMut(usize)) {
        let (cx, cy, cz) = (self.ci(p[0]), self.ci(p[1]), self.ci(p[2]));
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let (ix, iy, iz) = (cx + dx, cy + dy, cz + dz);
                    let key = pack(ix, iy, iz);
                    for &j in self.bucket_items(hash(ix, iy, iz) & self.mask) {
                        if self.key[j as usize] == key {
                            f(j as usize);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_point_is_in_its_bucket_once() {
        let x: Vec<f64> = (0..300)
            .map(|k| ((k * 37 % 101) as f64) * 0.13 - 5.0)
            .collect();
        let mut g = HashGrid::new();
        g.build(&x, 0.7);
        let mut seen = vec![0; 100];
        for i in 0..100 {
            let b = g.bucket([x[3 * i], x[3 * i + 1], x[3 * i + 2]]);
            assert!(g.bucket_items(b).contains(&(i as u32)));
        }
        for &i in g.sorted() {
            seen[i as usize] += 1;
        }
        assert!(seen.iter().all(|&c| c == 1));
        // Neighbour queries return every point within one cell exactly once,
        // compared with brute force.
        for i in 0..100 {
            let p = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
            let mut got = Vec::new();
            g.for_each_neighbour(p, |j| got.push(j));
            let mut sorted = got.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), got.len(), "no duplicates");
            for j in 0..100 {
                let d: f64 = (0..3)
                    .map(|k| (x[3 * j + k] - p[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                if d < 0.7 {
                    assert!(got.contains(&j), "{j} within one cell of {i}");
                }
            }
        }
    }
}
