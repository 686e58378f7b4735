//! Trajeto: Cartesian task planning, joint interpolation and filters, timing and trajectory
//! files (thesis §5, §8, Annexes VIII.1, X, XI).

pub mod trajectory;
