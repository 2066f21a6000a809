//! Nonlinear solvers for implicit stage equations (Newton, modified Newton,
//! the lecture's one linearize-and-solve variant).
