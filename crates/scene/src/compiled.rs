//! The compiled cell: the thesis's `.obs` (Annex VIII.3.2), here JSON. Every primitive
//! placed in the world with its envelope, role, name and provenance, ready for a viewer.

use serde::{Deserialize, Serialize};
use trajeto_kin::{Number, PoseData, triple};

use crate::collide::plane::is_planar;
use crate::show::Dims;
use crate::{Cell, Role, ShapeKind};

/// A compiled cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompiledCell {
    pub robot: Option<String>,
    /// World from robot base.
    pub base: PoseData,
    /// Flange to tool centre point.
    pub tcp: PoseData,
    pub parts: Vec<CompiledPart>,
}

/// The frame a compiled part's pose is given in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Frame {
    World,
    /// The robot's flange (DH frame 6): the tool moves with it.
    Flange,
}

/// One primitive of a compiled cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompiledPart {
    pub role: Role,
    /// Names from the top object down, joined by `/`.
    pub name: String,
    pub kind: ShapeKind,
    pub dims_mm: Dims,
    pub frame: Frame,
    /// The primitive's origin and orientation in `frame`.
    pub pose: PoseData,
    /// The spherical envelope (§6.3) in `frame`.
    pub envelope: EnvelopeData,
    /// True when the collision tests treat it as a plane (§6.5).
    pub planar: bool,
    pub file: String,
    pub line: usize,
}

/// A bounding sphere.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EnvelopeData {
    pub centre_mm: [Number; 3],
    pub radius_mm: Number,
}

impl Cell {
    /// Places every primitive (the tool's in the flange frame).
    pub fn compile(&self) -> CompiledCell {
        let mut parts = Vec::new();
        for o in &self.objects {
            let frame = if o.role == Role::Tool { Frame::Flange } else { Frame::World };
            for part in o.object.parts(&o.mount) {
                let envelope = part.shape.envelope().placed(&part.pose);
                let c = envelope.centre_mm;
                parts.push(CompiledPart {
                    role: o.role,
                    name: part.path.clone(),
                    kind: part.shape.kind(),
                    dims_mm: Dims::from(&part.shape),
                    frame,
                    pose: PoseData::from(&part.pose),
                    envelope: EnvelopeData {
                        centre_mm: triple([c.x, c.y, c.z]),
                        radius_mm: Number(envelope.radius_mm),
                    },
                    planar: is_planar(&part.shape),
                    file: part.object.provenance.file_name(),
                    line: part.object.provenance.line,
                });
            }
        }
        CompiledCell {
            robot: self.robot.clone(),
            base: PoseData::from(&self.mounting.base),
            tcp: PoseData::from(&self.mounting.tool),
            parts,
        }
    }
}
