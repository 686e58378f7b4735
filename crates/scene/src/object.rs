//! Objects: a placed primitive or a placed group of objects (the thesis's COMPOSE), each
//! with its name and where it was defined.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use trajeto_kin::Pose;

use crate::{Envelope, Placement, Shape};

/// Where an object was defined.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Provenance {
    /// The file it was read from: a `.def` file, or the cell file for inline objects.
    pub file: PathBuf,
    /// 1-based line of its keyword (`.def`) or table (cell).
    pub line: usize,
    /// The name its parent COMPOSE (or the caller) gave the `.def` file, as written
    /// (`Cilind_M.Def`); `None` for inline objects. The writer reuses it.
    pub def_name: Option<String>,
}

impl Provenance {
    /// The file's name without its directory, as reports show it.
    pub fn file_name(&self) -> String {
        self.file.file_name().map_or_else(|| self.file.display().to_string(), |n| n.to_string_lossy().into_owned())
    }
}

/// What an object is made of.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ObjectKind {
    Primitive(Shape),
    /// Children placed relative to this object.
    Group(Vec<Object>),
}

/// A primitive or a group, placed relative to its parent.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Object {
    /// The comment before the keyword in a `.def` file ("Cilindro Meio").
    pub name: String,
    /// Relative to the parent (or, for a top-level object, to the frame it is mounted in).
    pub placement: Placement,
    pub kind: ObjectKind,
    pub provenance: Provenance,
}

/// One primitive of an object tree, placed in the frame the tree is mounted in.
#[derive(Debug, Clone, PartialEq)]
pub struct Part<'a> {
    pub object: &'a Object,
    pub shape: Shape,
    /// Names from the top object down to this primitive, joined by `/`.
    pub path: String,
    /// The primitive's frame in the mounting frame (`mount · parent … · own placement`).
    pub pose: Pose,
}

impl Object {
    /// A primitive with no file behind it.
    pub fn primitive(name: impl Into<String>, shape: Shape, placement: Placement) -> Self {
        Self { name: name.into(), placement, kind: ObjectKind::Primitive(shape), provenance: Provenance::default() }
    }

    /// A group with no file behind it.
    pub fn group(name: impl Into<String>, placement: Placement, children: Vec<Object>) -> Self {
        Self { name: name.into(), placement, kind: ObjectKind::Group(children), provenance: Provenance::default() }
    }

    pub fn with_provenance(mut self, file: impl AsRef<Path>, line: usize) -> Self {
        self.provenance.file = file.as_ref().to_path_buf();
        self.provenance.line = line;
        self
    }

    /// Every primitive, depth first in file order, placed in the frame `mount` stands for.
    pub fn parts(&self, mount: &Pose) -> Vec<Part<'_>> {
        let mut out = Vec::new();
        self.collect_parts(mount, "", &mut out);
        out
    }

    fn collect_parts<'a>(&'a self, parent: &Pose, prefix: &str, out: &mut Vec<Part<'a>>) {
        let pose = parent.compose(&self.placement.pose());
        let path = if prefix.is_empty() { self.name.clone() } else { format!("{prefix}/{}", self.name) };
        match &self.kind {
            ObjectKind::Primitive(shape) => out.push(Part { object: self, shape: *shape, path, pose }),
            ObjectKind::Group(children) => {
                for child in children {
                    child.collect_parts(&pose, &path, out);
                }
            }
        }
    }

    /// The envelope in the parent's frame: the primitive's (§6.3) or the children's merged
    /// one by one (§6.3.4). An empty group has a zero-radius envelope at its origin.
    pub fn envelope(&self) -> Envelope {
        let pose = self.placement.pose();
        match &self.kind {
            ObjectKind::Primitive(shape) => shape.envelope().placed(&pose),
            ObjectKind::Group(children) => children
                .iter()
                .map(Object::envelope)
                .reduce(|a, b| a.merge(&b))
                .unwrap_or_else(|| Envelope::new(Default::default(), 0.0))
                .placed(&pose),
        }
    }

    /// Number of primitives in the tree.
    pub fn primitive_count(&self) -> usize {
        match &self.kind {
            ObjectKind::Primitive(_) => 1,
            ObjectKind::Group(children) => children.iter().map(Object::primitive_count).sum(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parts_compose_parent_then_child() {
        let hole = Object::primitive(
            "hole",
            Shape::Cylinder { radius_mm: 15.0, height_mm: 20.0 },
            Placement { xyz_mm: [0.0, 250.0, 500.0], rpy_deg: [0.0, 90.0, 0.0] },
        );
        let panel = Object::group("panel", Placement { xyz_mm: [900.0, -190.0, 600.0], rpy_deg: [0.0; 3] }, vec![hole]);
        let parts = panel.parts(&Pose::IDENTITY);
        assert_eq!(parts.len(), 1);
        assert_eq!(parts[0].path, "panel/hole");
        let p = parts[0].pose.position_mm;
        assert!((p - nalgebra::Vector3::new(900.0, 60.0, 1100.0)).norm() < 1e-9);
        // roty(90°) turns the cylinder's axis to +x.
        assert!((parts[0].pose.rotation.column(2) - nalgebra::Vector3::x()).norm() < 1e-12);
    }

    #[test]
    fn group_envelope_contains_its_children() {
        let a = Object::primitive(
            "a",
            Shape::Sphere { radius_mm: 5.0 },
            Placement::from_array([100.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
        );
        let b = Object::primitive("b", Shape::Box { x_mm: 10.0, y_mm: 20.0, z_mm: 30.0 }, Placement::IDENTITY);
        let g = Object::group("g", Placement::from_array([0.0, 0.0, 50.0, 0.0, 0.0, 90.0]), vec![a.clone(), b.clone()]);
        let env = g.envelope();
        let pose = g.placement.pose();
        assert!(env.contains(&a.envelope().placed(&pose)));
        assert!(env.contains(&b.envelope().placed(&pose)));
    }
}
