#![doc = include_str!("../README.md")]

mod body;
mod cell;
mod checker;
pub mod collide;
mod compiled;
pub mod def_file;
mod envelope;
mod envelope_tree;
mod error;
mod object;
mod render;
mod shape;
mod show;

pub use cell::{Cell, CellObject, LegacyCellNames, MAX_CELL_ENTRIES, Role, is_legacy_none};
pub use checker::{Checker, CollisionTest, Contact, ContactRef, PosedBody, ScenePart};
pub use collide::{Engine, ObjectCollision, collide_objects, shape_distance_mm, shapes_collide};
pub use compiled::{CompiledCell, CompiledPart, EnvelopeData, Frame};
pub use def_file::{DefFile, MAX_PARTS, def_files, def_paths, read_def, read_def_from, read_def_str, write_def};
pub use envelope::Envelope;
pub use error::{CellProblem, SceneError};
pub use object::{Object, ObjectKind, Part, Provenance};
pub use render::{Drawing, RenderOptions, View};
pub use shape::{MAX_DIMENSION_MM, MIN_RADIUS_MM, Placement, Shape, ShapeKind};
pub use show::{Dims, EnvironmentData, PartData};
