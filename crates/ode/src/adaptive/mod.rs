//! Adaptive time stepping: embedded pairs, error control, dense output, events.
