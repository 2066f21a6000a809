//! Linear solvers behind one trait: dense LU, sparse direct, conjugate gradients.
