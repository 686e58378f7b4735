//! "Dados do meio ambiente" (Annex VIII.3.3): each part's pose relative to its file and to
//! the world, as the CLI prints it.
//!
//! ```json
//! {"parts":[{"name":"Cilindro Meio","path":"Painel5p/Cilindros Horizontais/Cilindro Meio",
//!   "kind":"cylinder","file":"CILIND_M.DEF",
//!   "local":{"xyz_mm":[0,250,500],"rpy_deg":[0,90,0]},
//!   "world":{"xyz_mm":[900,60,1100],"rpy_deg":[0,90,0]},
//!   "dims_mm":{"radius":15,"height":20}}]}
//! ```
//! A part's `xyz_mm` is its origin: a sphere's centre, a cylinder's base centre, a box's
//! corner. Angles are `[ψ, θ, φ]`.

use serde::{Deserialize, Serialize};
use trajeto_kin::{Number, Pose, PoseData};

use crate::{Cell, Object, Role, Shape, ShapeKind};

/// Every primitive of an object or cell, with both poses.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnvironmentData {
    pub parts: Vec<PartData>,
}

/// One primitive.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PartData {
    /// The primitive's own name (the comment before its keyword).
    pub name: String,
    /// Names from the top object down to it, joined by `/` (`Painel31/Painel_Vertical`): what
    /// tells apart parts of the same name in different objects.
    pub path: String,
    pub kind: ShapeKind,
    /// The file it was defined in, without its directory.
    pub file: String,
    /// As written in its file: relative to its parent.
    pub local: PoseData,
    /// In the world (for a tool: with the flange where the caller put it).
    pub world: PoseData,
    pub dims_mm: Dims,
}

/// A primitive's dimensions by name: `{"x","y","z"}`, `{"radius","height"}` or `{"radius"}`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Dims {
    Box { x: Number, y: Number, z: Number },
    Cylinder { radius: Number, height: Number },
    Sphere { radius: Number },
}

impl From<&Shape> for Dims {
    fn from(shape: &Shape) -> Self {
        match *shape {
            Shape::Sphere { radius_mm } => Dims::Sphere { radius: Number(radius_mm) },
            Shape::Cylinder { radius_mm, height_mm } => {
                Dims::Cylinder { radius: Number(radius_mm), height: Number(height_mm) }
            }
            Shape::Box { x_mm, y_mm, z_mm } => Dims::Box { x: Number(x_mm), y: Number(y_mm), z: Number(z_mm) },
        }
    }
}

impl EnvironmentData {
    /// The parts of `object` with its frame at `mount` (identity: the file's own pose).
    pub fn of_object(object: &Object, mount: &Pose) -> Self {
        let mut data = Self { parts: Vec::new() };
        data.push_object(object, mount);
        data
    }

    /// The parts of every object of the cell, in role order; the tool's with the flange at
    /// `flange` (e.g. `robot.flange_pose(&robot.home())`).
    pub fn of_cell(cell: &Cell, flange: &Pose) -> Self {
        let mut data = Self { parts: Vec::new() };
        for o in &cell.objects {
            let frame = if o.role == Role::Tool { flange.compose(&o.mount) } else { o.mount };
            data.push_object(&o.object, &frame);
        }
        data
    }

    fn push_object(&mut self, object: &Object, mount: &Pose) {
        self.parts.extend(object.parts(mount).into_iter().map(|part| PartData {
            name: part.object.name.clone(),
            path: part.path.clone(),
            kind: part.shape.kind(),
            file: part.object.provenance.file_name(),
            local: PoseData::from_array(part.object.placement.to_array()),
            world: PoseData::from(&part.pose),
            dims_mm: Dims::from(&part.shape),
        }));
    }
}
