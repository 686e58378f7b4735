//! Joint trajectories and their files.
