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
mod number;
mod object;
mod render;
mod shape;
mod show;

pub use cell::{Cell, CellObject, LegacyCellNames, Role, is_legacy_none};
pub use checker::{Checker, CollisionTest, Contact, PosedBody};
pub use collide::{Engine, ObjectCollision, collide_objects, shape_distance_mm, shapes_collide};
pub use compiled::{CompiledCell, CompiledPart, EnvelopeData, Frame};
pub use def_file::{DefFile, def_files, read_def, read_def_str, write_def};
pub use envelope::Envelope;
pub use error::SceneError;
pub use number::Number;
pub use object::{Object, ObjectKind, Part, Provenance};
pub use render::{Drawing, RenderOptions, View};
pub use shape::{Placement, Shape, ShapeKind};
pub use show::{Dims, EnvironmentData, PartData, PoseData};
