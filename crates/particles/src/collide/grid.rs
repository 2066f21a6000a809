//! Uniform-grid broadphase: a counting sort of particles by cell, so that
//! building is O(n) and a neighbour query visits the 27 cells around a
//! particle.
//!
//! Cells are numbered linearly, x fastest, over the bounding box of the
//! points. When that box holds at most two cells per point the table is
//! dense: the 3 cells of a row of neighbours are consecutive, so a query
//! reads 9 contiguous runs of the sorted order, and points near each other
//! in space are near each other in memory. A sparser cloud (points spread
//! over a box with many empty cells) is hashed instead (Teschner et al.,
//! "Optimized Spatial Hashing for Collision Detection of Deformable
//! Objects", VMV 2003) into a table of about two buckets per point, with
//! each point's cell key stored to filter other cells out of a bucket. All
//! buffers are sized for at most two buckets per point and kept between
//! builds; after the first build at a given n nothing is allocated.

/// Uniform grid of particle indices.
#[derive(Debug, Clone, Default)]
pub struct HashGrid {
    cell: f64,
    lo: [f64; 3],
    dims: [i64; 3],
    dense: bool,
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

    /// Cell coordinates of point p.
    #[inline]
    fn cell_of(&self, p: [f64; 3]) -> [i64; 3] {
        [0, 1, 2].map(|d| ((p[d] - self.lo[d]) / self.cell).floor() as i64)
    }

    /// Bucket of a cell (dense: its linear index; hashed: its hash).
    #[inline]
    fn bucket_of_cell(&self, c: [i64; 3]) -> usize {
        if self.dense {
            (c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])) as usize
        } else {
            hash(c[0], c[1], c[2]) & self.mask
        }
    }

    /// Bucket index of the cell containing `p`.
    #[inline]
    pub fn bucket(&self, p: [f64; 3]) -> usize {
        self.bucket_of_cell(self.cell_of(p))
    }

    /// `true` if the last build used the dense table.
    pub fn is_dense(&self) -> bool {
        self.dense
    }

    /// Sort the points `x` (flattened, three per point) into cells of edge
    /// `cell` (> 0; for contact detection at least the largest contact
    /// distance).
    pub fn build(&mut self, x: &[f64], cell: f64) {
        let n = x.len() / 3;
        self.cell = cell;
        let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
        for p in x.chunks_exact(3) {
            for d in 0..3 {
                lo[d] = lo[d].min(p[d]);
                hi[d] = hi[d].max(p[d]);
            }
        }
        let table = (2 * n).next_power_of_two().max(16);
        let dims = [0, 1, 2].map(|d| {
            let span = (hi[d] - lo[d]) / cell;
            if span.is_finite() {
                span.floor() as i64 + 1
            } else {
                i64::MAX
            }
        });
        let cells = dims
            .iter()
            .try_fold(1i64, |a, &d| a.checked_mul(d))
            .filter(|&c| c > 0);
        self.dense = n > 0 && cells.is_some_and(|c| c as usize <= table);
        self.lo = if n > 0 { lo } else { [0.0; 3] };
        self.dims = dims;
        let buckets = if self.dense {
            cells.unwrap_or(1) as usize
        } else {
            table
        };
        self.mask = table - 1;
        // Sized once for either table, so a later build that switches
        // between dense and hashed allocates nothing.
        self.start.clear();
        self.start.reserve_exact(table + 1);
        self.start.resize(buckets + 1, 0);
        self.bucket_of.resize(n, 0);
        self.key.resize(n, 0);
        self.sorted.resize(n, 0);
        for i in 0..n {
            let c = self.cell_of([x[3 * i], x[3 * i + 1], x[3 * i + 2]]);
            let b = self.bucket_of_cell(c);
            self.bucket_of[i] = b as u32;
            if !self.dense {
                self.key[i] = pack(c[0], c[1], c[2]);
            }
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

    /// Particles in the order of the sorted buckets (a cache-friendly
    /// visiting order: cell by cell when dense).
    pub fn sorted(&self) -> &[u32] {
        &self.sorted
    }

    /// Call `f(j)` once for every particle j in the 27 cells around `p`.
    /// Dense: 9 runs of 3 consecutive cells. Hashed: hash collisions put
    /// other cells' particles in the same bucket; the stored cell key
    /// filters them, so no pair is seen twice.
    #[inline]
    pub fn for_each_neighbour(&self, p: [f64; 3], mut f: impl FnMut(usize)) {
        let c = self.cell_of(p);
        if self.dense {
            let [nx, ny, nz] = self.dims;
            let (x0, x1) = ((c[0] - 1).max(0), (c[0] + 1).min(nx - 1));
            if x0 > x1 {
                return;
            }
            for iz in (c[2] - 1).max(0)..=(c[2] + 1).min(nz - 1) {
                for iy in (c[1] - 1).max(0)..=(c[1] + 1).min(ny - 1) {
                    let row = nx * (iy + ny * iz);
                    let (a, b) = ((row + x0) as usize, (row + x1) as usize);
                    let items = &self.sorted[self.start[a] as usize..self.start[b + 1] as usize];
                    for &j in items {
                        f(j as usize);
                    }
                }
            }
            return;
        }
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    let (ix, iy, iz) = (c[0] + dx, c[1] + dy, c[2] + dz);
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

    fn check(x: &[f64], cell: f64) -> bool {
        let n = x.len() / 3;
        let mut g = HashGrid::new();
        g.build(x, cell);
        let mut seen = vec![0; n];
        for i in 0..n {
            let b = g.bucket([x[3 * i], x[3 * i + 1], x[3 * i + 2]]);
            assert!(g.bucket_items(b).contains(&(i as u32)));
        }
        for &i in g.sorted() {
            seen[i as usize] += 1;
        }
        assert!(seen.iter().all(|&c| c == 1));
        // Neighbour queries return every point within one cell exactly once,
        // compared with brute force.
        for i in 0..n {
            let p = [x[3 * i], x[3 * i + 1], x[3 * i + 2]];
            let mut got = Vec::new();
            g.for_each_neighbour(p, |j| got.push(j));
            let mut sorted = got.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), got.len(), "no duplicates");
            for j in 0..n {
                let d: f64 = (0..3)
                    .map(|k| (x[3 * j + k] - p[k]).powi(2))
                    .sum::<f64>()
                    .sqrt();
                if d < cell {
                    assert!(got.contains(&j), "{j} within one cell of {i}");
                }
            }
        }
        g.is_dense()
    }

    #[test]
    fn every_point_is_in_its_bucket_once_dense_and_hashed() {
        // A compact cloud (dense table) …
        let x: Vec<f64> = (0..300)
            .map(|k| ((k * 37 % 101) as f64) * 0.13 - 5.0)
            .collect();
        assert!(check(&x, 3.0));
        // … and the same with one point far away (hashed).
        let mut y = x.clone();
        y.extend_from_slice(&[1e6, -1e6, 3e5]);
        assert!(!check(&y, 0.7));
    }
}
