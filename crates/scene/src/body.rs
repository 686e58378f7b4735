//! The solids that move with the arm: the robot's body parts (the `[[body]]` tables of its
//! description) and the tool's primitives, each in the DH frame it moves with, with the
//! points the planar test (§6.5) measures from.

use nalgebra::Vector3;
use trajeto_kin::{DOF, Pose, Robot};

use crate::collide::Solid;
use crate::collide::cover::axes_by_size;
use crate::{CellObject, Shape};

/// One solid moving with a DH frame.
#[derive(Debug, Clone)]
pub(crate) struct MovingSolid {
    /// The link name for a robot part (`base`, `link1`, …), the part's path for the tool.
    pub name: String,
    /// DH frame: 0 is the base, `k` moves with joint `k`; the tool is on frame 6.
    pub frame: usize,
    /// The solid's frame in the DH frame.
    pub local: Pose,
    pub shape: Shape,
    pub solid: Solid,
    /// Points along the solid, in its own frame, taken in order as a polyline.
    pub probes_mm: Vec<Vector3<f64>>,
    /// `L` of eq. 6.13: the distance from the polyline to the solid's surface.
    pub surface_mm: f64,
}

/// The points and surface distance of a solid when its description gives none: its axis
/// and the radius of the capsule around it that holds the solid (a sphere's centre and
/// radius; a cylinder's axis and radius; the long axis through a box's middle and half the
/// diagonal of its cross-section).
pub(crate) fn default_probes(shape: &Shape) -> (Vec<Vector3<f64>>, f64) {
    match *shape {
        Shape::Sphere { radius_mm } => (vec![Vector3::zeros()], radius_mm),
        Shape::Cylinder { radius_mm, height_mm } => {
            (vec![Vector3::zeros(), Vector3::new(0.0, 0.0, height_mm)], radius_mm)
        }
        Shape::Box { x_mm, y_mm, z_mm } => {
            let dims = [x_mm, y_mm, z_mm];
            let [long, middle, small] = axes_by_size(dims);
            let centre = Vector3::new(x_mm, y_mm, z_mm) / 2.0;
            let half_axis = Vector3::ith(long, dims[long] / 2.0);
            (vec![centre - half_axis, centre + half_axis], 0.5 * dims[middle].hypot(dims[small]))
        }
    }
}

/// The robot's body parts, in description order.
pub(crate) fn robot_solids(robot: &Robot) -> Vec<MovingSolid> {
    robot
        .body()
        .iter()
        .map(|part| {
            let shape = Shape::from(part.shape);
            let (probes_mm, surface_mm) = if part.probe_points_mm.is_empty() {
                default_probes(&shape)
            } else {
                (part.probe_points_mm.clone(), part.surface_mm)
            };
            MovingSolid {
                name: part.link.clone(),
                frame: part.frame.min(DOF),
                local: part.pose,
                shape,
                solid: Solid::new(&shape),
                probes_mm,
                surface_mm,
            }
        })
        .collect()
}

/// The tool's primitives, on the flange with the tool's mount.
pub(crate) fn tool_solids(tool: &CellObject) -> Vec<MovingSolid> {
    tool.object
        .parts(&tool.mount)
        .into_iter()
        .map(|part| {
            let (probes_mm, surface_mm) = default_probes(&part.shape);
            MovingSolid {
                name: part.path,
                frame: DOF,
                local: part.pose,
                shape: part.shape,
                solid: Solid::new(&part.shape),
                probes_mm,
                surface_mm,
            }
        })
        .collect()
}
