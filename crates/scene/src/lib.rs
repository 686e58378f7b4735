//! Cells, objects and collisions.
