//! §6.5: planar obstacles. A box whose smallest side is at most [`PLANAR_RATIO`] of its middle
//! side (a panel: "height and width much larger than its thickness") is tested against the
//! points of the arm by their distance to its plane, `d = (N·V)/|N|` with `N = A × B`, `A` and
//! `B` two edges of its face from the corner `P1`, `V = P1 − Q` (eqs. 6.8–6.12), and there is
//! contact when `T = d − L − safety ≤ 0` (eq. 6.13), `L` being the distance from the point to
//! the surface of the link.
//!
//! Two refinements keep the test honest:
//! - the plane is the panel's mid-plane and `d` is taken less half the thickness, so the
//!   panel has its real thickness on both sides and a point behind it is found too;
//! - the test is limited to the panel's extent. The points of a link are taken in order as a
//!   polyline (one point is a segment of length 0), each segment is clipped to where its
//!   projection on the plane lies within `L + safety` of the panel's rectangle, and only the
//!   nearest point of what remains (0 when it crosses the plane) counts. A link beside the
//!   panel is therefore not flagged by the infinite plane, and a link that pierces the panel
//!   between two of its points is. The test holds the capsule of radius `L` around the
//!   polyline: it never misses a contact of that capsule with the panel.

use nalgebra::Vector3;
use trajeto_kin::Pose;

use super::cover::axes_by_size;
use crate::Shape;

/// A box is planar when its smallest side is at most this fraction of its middle one.
pub const PLANAR_RATIO: f64 = 0.1;

/// A planar box in some frame: its mid-plane, extent and half thickness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Plate {
    /// `P1` on the mid-plane.
    corner: Vector3<f64>,
    /// Unit vectors along `A` and `B`, and the unit normal `N/|N|`.
    along_a: Vector3<f64>,
    along_b: Vector3<f64>,
    normal: Vector3<f64>,
    length_a: f64,
    length_b: f64,
    half_thickness: f64,
}

/// True for a box whose smallest side is at most [`PLANAR_RATIO`] of its middle one.
pub fn is_planar(shape: &Shape) -> bool {
    let Shape::Box { x_mm, y_mm, z_mm } = *shape else { return false };
    let dims = [x_mm, y_mm, z_mm];
    let [_, middle, small] = axes_by_size(dims);
    dims[middle] > 0.0 && dims[small] <= PLANAR_RATIO * dims[middle]
}

impl Plate {
    /// The plate of a planar box placed by `pose`; `None` for anything else.
    pub fn of(shape: &Shape, pose: &Pose) -> Option<Plate> {
        let Shape::Box { x_mm, y_mm, z_mm } = *shape else { return None };
        if !is_planar(shape) {
            return None;
        }
        let dims = [x_mm, y_mm, z_mm];
        let [long, middle, small] = axes_by_size(dims);
        let axis = |i: usize| pose.rotation.column(i).into_owned();
        let p1 = pose.transform_point(&(Vector3::ith(small, dims[small] / 2.0)));
        let a = axis(long) * dims[long];
        let b = axis(middle) * dims[middle];
        let n = a.cross(&b);
        Some(Plate {
            corner: p1,
            along_a: a / dims[long],
            along_b: b / dims[middle],
            normal: n / n.norm(),
            length_a: dims[long],
            length_b: dims[middle],
            half_thickness: dims[small] / 2.0,
        })
    }

    /// Coordinates of `q` along `A`, along `B`, and its signed distance to the mid-plane.
    fn coordinates(&self, q: &Vector3<f64>) -> [f64; 3] {
        let from_p1 = q - self.corner;
        // d = (N·V)/|N| with V = P1 − Q, eq. 6.12.
        [from_p1.dot(&self.along_a), from_p1.dot(&self.along_b), self.normal.dot(&(self.corner - q))]
    }

    /// Eq. 6.13 for the polyline through `points` with surface distance `surface_mm`.
    pub fn touches(&self, points: impl IntoIterator<Item = Vector3<f64>>, surface_mm: f64, safety_mm: f64) -> bool {
        let mut points = points.into_iter();
        let Some(mut previous) = points.next() else { return false };
        let mut single = true;
        for point in points {
            single = false;
            if self.segment_touches(&previous, &point, surface_mm + safety_mm) {
                return true;
            }
            previous = point;
        }
        single && self.segment_touches(&previous, &previous, surface_mm + safety_mm)
    }

    fn segment_touches(&self, p: &Vector3<f64>, q: &Vector3<f64>, reach_mm: f64) -> bool {
        let [pa, pb, pd] = self.coordinates(p);
        let [qa, qb, qd] = self.coordinates(q);
        let (mut t0, mut t1) = (0.0, 1.0);
        let inside = clip(pa, qa, -reach_mm, self.length_a + reach_mm, &mut t0, &mut t1)
            && clip(pb, qb, -reach_mm, self.length_b + reach_mm, &mut t0, &mut t1);
        if !inside {
            return false;
        }
        let (d0, d1) = (pd + (qd - pd) * t0, pd + (qd - pd) * t1);
        let d = if d0 * d1 <= 0.0 { 0.0 } else { d0.abs().min(d1.abs()) };
        d - self.half_thickness - reach_mm <= 0.0
    }
}

/// Narrows `[t0, t1]` to where `a + (b − a)·t` lies in `[low, high]`; false when nothing is left.
fn clip(a: f64, b: f64, low: f64, high: f64, t0: &mut f64, t1: &mut f64) -> bool {
    let delta = b - a;
    if delta.abs() <= f64::EPSILON * (a.abs() + b.abs() + 1.0) {
        return a >= low && a <= high && *t0 <= *t1;
    }
    let (enter, leave) = ((low - a) / delta, (high - a) / delta);
    *t0 = t0.max(enter.min(leave));
    *t1 = t1.min(enter.max(leave));
    *t0 <= *t1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Painel5p's plate: 13 thick along x at x = 900, y −190…310, z 600…1600.
    fn painel5p() -> Plate {
        Plate::of(&Shape::Box { x_mm: 13.0, y_mm: 500.0, z_mm: 1000.0 }, &Pose::from_translation(900.0, -190.0, 600.0))
            .unwrap()
    }

    #[test]
    fn only_thin_boxes_are_planar() {
        assert!(Plate::of(&Shape::Box { x_mm: 13.0, y_mm: 200.0, z_mm: 900.0 }, &Pose::IDENTITY).is_some());
        assert!(Plate::of(&Shape::Box { x_mm: 50.0, y_mm: 200.0, z_mm: 900.0 }, &Pose::IDENTITY).is_none());
        assert!(Plate::of(&Shape::Cylinder { radius_mm: 1.0, height_mm: 0.0 }, &Pose::IDENTITY).is_none());
    }

    #[test]
    fn distance_to_the_face_decides_in_front_of_the_panel() {
        let plate = painel5p();
        let at = |x: f64| [Vector3::new(x, 0.0, 1000.0), Vector3::new(x - 300.0, 0.0, 1000.0)];
        // Face at x = 900: a point 50 in front with L = 40 is 10 away.
        assert!(!plate.touches(at(850.0), 40.0, 0.0));
        assert!(!plate.touches(at(850.0), 40.0, 9.9));
        assert!(plate.touches(at(850.0), 40.0, 10.0));
        // Behind the plate (x > 913) counts as well.
        assert!(plate.touches([Vector3::new(950.0, 0.0, 1000.0)], 40.0, 0.0));
    }

    #[test]
    fn points_beside_the_panel_are_not_flagged_by_the_infinite_plane() {
        let plate = painel5p();
        // In the plane of the panel but 100 beyond its edge at y = 310.
        assert!(!plate.touches([Vector3::new(905.0, 410.0, 1000.0), Vector3::new(905.0, 410.0, 1200.0)], 40.0, 0.0));
        // Within L of the edge.
        assert!(plate.touches([Vector3::new(905.0, 340.0, 1000.0)], 40.0, 0.0));
    }

    #[test]
    fn a_link_piercing_the_panel_between_its_points_is_flagged() {
        let plate = painel5p();
        assert!(plate.touches([Vector3::new(600.0, 0.0, 1000.0), Vector3::new(1200.0, 0.0, 1000.0)], 10.0, 0.0));
        // The same segment passing beside the panel is free.
        assert!(!plate.touches([Vector3::new(600.0, 400.0, 1000.0), Vector3::new(1200.0, 400.0, 1000.0)], 10.0, 0.0));
    }
}
