//! Planning and trajectory files.
