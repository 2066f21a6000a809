//! Per-particle attributes stored as runs of equal values ("model no more
//! than a scene needs"): a lattice of identical particles keeps one mass and
//! one radius, not one per particle, and a scene mixing a few individual
//! particles with a large block pays per run, not per particle.

use std::ops::Range;

/// One attribute of every particle, as runs of equal values; it switches to
/// one value per particle when runs would cost more than that (more runs
/// than half the particles).
///
/// ```
/// use particles::column::Column;
/// let mut c = Column::new();
/// for _ in 0..1000 { c.push(0.5); }
/// c.push(2.0);
/// assert_eq!((c.len(), c.get(999), c.get(1000), c.runs()), (1001, 0.5, 2.0, 2));
/// assert!(c.heap_bytes() < 64); // two runs, not 1001 values
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Column<T> {
    len: usize,
    repr: Repr<T>,
}

#[derive(Debug, Clone, PartialEq)]
enum Repr<T> {
    /// Run k covers `starts[k]..starts[k + 1]` (the last one to `len`).
    Runs {
        starts: Vec<u32>,
        values: Vec<T>,
    },
    Dense(Vec<T>),
}

impl<T: Copy + PartialEq> Default for Column<T> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Copy + PartialEq> Column<T> {
    /// No particles.
    pub fn new() -> Self {
        Column {
            len: 0,
            repr: Repr::Runs {
                starts: Vec::new(),
                values: Vec::new(),
            },
        }
    }

    /// `n` particles with the same value.
    pub fn uniform(n: usize, value: T) -> Self {
        let mut c = Self::new();
        c.push_n(value, n);
        c
    }

    /// Number of particles.
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` if empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of runs (the number of particles once stored densely).
    pub fn runs(&self) -> usize {
        match &self.repr {
            Repr::Runs { values, .. } => values.len(),
            Repr::Dense(v) => v.len(),
        }
    }

    /// Heap memory held (bytes of capacity).
    pub fn heap_bytes(&self) -> usize {
        match &self.repr {
            Repr::Runs { starts, values } => {
                starts.capacity() * 4 + values.capacity() * std::mem::size_of::<T>()
            }
            Repr::Dense(v) => v.capacity() * std::mem::size_of::<T>(),
        }
    }

    /// Append one particle's value.
    pub fn push(&mut self, value: T) {
        self.push_n(value, 1);
    }

    /// Append `n` particles with the same value.
    pub fn push_n(&mut self, value: T, n: usize) {
        if n == 0 {
            return;
        }
        match &mut self.repr {
            Repr::Runs { starts, values } => {
                if values.last() != Some(&value) {
                    starts.push(self.len as u32);
                    values.push(value);
                }
            }
            Repr::Dense(v) => v.extend(std::iter::repeat_n(value, n)),
        }
        self.len += n;
        self.densify_if_cheaper();
    }

    fn densify_if_cheaper(&mut self) {
        if let Repr::Runs { values, .. } = &self.repr
            && values.len() > 8 + self.len / 2
        {
            let dense = (0..self.len).map(|i| self.get(i)).collect();
            self.repr = Repr::Dense(dense);
        }
    }

    /// Store one value per particle from now on (so that [`Column::set`]
    /// never allocates: attributes that change during a run, like an
    /// emitter's inverse masses).
    pub fn make_dense(&mut self) {
        if let Repr::Runs { .. } = self.repr {
            let dense = (0..self.len).map(|i| self.get(i)).collect();
            self.repr = Repr::Dense(dense);
        }
    }

    /// Value of particle `i`.
    #[inline]
    #[track_caller]
    pub fn get(&self, i: usize) -> T {
        assert!(i < self.len, "particle {i} of {}", self.len);
        match &self.repr {
            Repr::Dense(v) => v[i],
            Repr::Runs { starts, values } => {
                if values.len() == 1 {
                    return values[0];
                }
                let k = starts.partition_point(|&s| s as usize <= i) - 1;
                values[k]
            }
        }
    }

    /// Set the value of particle `i`. Setting the last particle keeps runs;
    /// setting an earlier one to a new value stores the column densely.
    pub fn set(&mut self, i: usize, value: T) {
        if self.get(i) == value {
            return;
        }
        if i + 1 == self.len
            && let Repr::Runs { starts, values } = &mut self.repr
        {
            // Remove particle i from its run, then append it anew.
            if *starts.last().unwrap() as usize == i {
                starts.pop();
                values.pop();
            }
            self.len -= 1;
            self.push(value);
            return;
        }
        if let Repr::Runs { .. } = self.repr {
            let dense = (0..self.len).map(|j| self.get(j)).collect();
            self.repr = Repr::Dense(dense);
        }
        if let Repr::Dense(v) = &mut self.repr {
            v[i] = value;
        }
    }

    /// Call `f(range, value)` for each run of equal values, in order (one
    /// particle per call once stored densely).
    #[inline]
    pub fn for_each_run(&self, mut f: impl FnMut(Range<usize>, T)) {
        match &self.repr {
            Repr::Runs { starts, values } => {
                for k in 0..values.len() {
                    let end = starts.get(k + 1).map_or(self.len, |&s| s as usize);
                    f(starts[k] as usize..end, values[k]);
                }
            }
            Repr::Dense(v) => {
                for (i, &x) in v.iter().enumerate() {
                    f(i..i + 1, x);
                }
            }
        }
    }

    /// Every value in particle order.
    pub fn iter(&self) -> impl Iterator<Item = T> + '_ {
        (0..self.len).map(move |i| self.get(i))
    }

    /// The values as one slice, if stored densely.
    pub fn as_dense(&self) -> Option<&[T]> {
        match &self.repr {
            Repr::Dense(v) => Some(v),
            Repr::Runs { .. } => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_and_dense_agree_with_a_plain_vector() {
        let mut c = Column::new();
        let mut plain = Vec::new();
        let mut s: u64 = 7;
        for k in 0..500 {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1);
            // Long runs first, then alternating values (forces dense).
            let v = if k < 300 {
                (k / 100) as f64
            } else {
                (s >> 60) as f64
            };
            c.push(v);
            plain.push(v);
            if k % 7 == 0 {
                c.set(k, v + 1.0);
                plain[k] = v + 1.0;
            }
        }
        for (i, p) in plain.iter().enumerate() {
            assert_eq!(c.get(i), *p);
        }
        let mut seen = Vec::new();
        c.for_each_run(|r, v| seen.extend(r.map(|_| v)));
        assert_eq!(seen, plain);
        c.set(3, -1.0);
        assert_eq!(c.get(3), -1.0);
    }
}
