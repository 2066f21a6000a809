//! Test problems with exact or reference solutions.
