//! Circular arcs: the thesis's semicircles, arcs through a via point and full circles, with a
//! drift `rise_mm · t` added along the normal.

use std::f64::consts::PI;

use nalgebra::Vector3;

use super::PathProblem;
use super::{Direction, Plane};

/// How the parameter `t` is spread along an arc.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// Even angle steps: `θ(t) = start + sweep·t`.
    Angle,
    /// Even steps along a semicircle's diameter, as the thesis (eq. 5.4 steps the first
    /// coordinate `c` by `(X2 − X1)/m`): `θ(t) = acos(1 − 2t)`. The points crowd in the middle
    /// and the steps are long at the steep ends, where the generator subdivides.
    Diameter,
}

/// `p(t) = centre + radius·(cos(θ(t))·u + sin(θ(t))·w) + rise·t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arc {
    pub spacing: Spacing,
    pub centre_mm: Vector3<f64>,
    pub radius_mm: f64,
    /// In-plane unit vectors: angle 0 along `u`, angle π/2 along `w`.
    pub u: Vector3<f64>,
    pub w: Vector3<f64>,
    pub start_rad: f64,
    pub sweep_rad: f64,
    /// Drift added linearly along the way (the semicircle's varying normal coordinate).
    pub rise_mm: Vector3<f64>,
}

/// Shortest distance (mm) under which two points count as the same.
const SAME_POINT_MM: f64 = 1e-6;

impl Arc {
    pub fn position_at(&self, t: f64) -> Vector3<f64> {
        let a = match self.spacing {
            Spacing::Angle => self.start_rad + self.sweep_rad * t,
            Spacing::Diameter => (1.0 - 2.0 * t).clamp(-1.0, 1.0).acos(),
        };
        self.centre_mm + (self.u * a.cos() + self.w * a.sin()) * self.radius_mm + self.rise_mm * t
    }

    /// Half a circle with the diameter from `start` to `end` projected on `plane`; it bulges
    /// towards `direction` along the plane's second axis, or along its first axis when the
    /// diameter lies along the second. The normal coordinate varies linearly.
    pub fn semicircle(
        start: Vector3<f64>,
        end: Vector3<f64>,
        plane: Plane,
        direction: Direction,
    ) -> Result<Arc, PathProblem> {
        let diameter = plane.project(&(end - start));
        let length = diameter.norm();
        if length < SAME_POINT_MM {
            return Err(if (end - start).norm() < SAME_POINT_MM {
                PathProblem::ZeroDiameter
            } else {
                PathProblem::DiameterOffPlane { plane }
            });
        }
        let (first, second, normal) = plane.axes();
        let u = -diameter / length; // angle 0 is the start: centre − r·(diameter direction)
        let n = Plane::unit(normal);
        let mut w = n.cross(&u);
        let along = if w[second].abs() > 1e-9 { second } else { first };
        if w[along] * direction.sign() < 0.0 {
            w = -w;
        }
        let rise = Plane::unit(normal) * (end - start)[normal];
        Ok(Arc {
            spacing: Spacing::Diameter,
            centre_mm: start + diameter / 2.0,
            radius_mm: length / 2.0,
            u,
            w,
            start_rad: 0.0,
            sweep_rad: PI,
            rise_mm: rise,
        })
    }

    /// The arc from `start` through `via` to `end` (the circumcircle of the three points).
    pub fn through(start: Vector3<f64>, via: Vector3<f64>, end: Vector3<f64>) -> Result<Arc, PathProblem> {
        let (a, b) = (via - start, end - start);
        let normal = a.cross(&b);
        if normal.norm() < SAME_POINT_MM * a.norm().max(b.norm()).max(1.0) {
            return Err(PathProblem::Collinear);
        }
        // Circumcentre of the triangle (start, via, end).
        let centre = start
            + (normal.cross(&a) * b.norm_squared() + b.cross(&normal) * a.norm_squared())
                / (2.0 * normal.norm_squared());
        let radius = (start - centre).norm();
        let u = (start - centre) / radius;
        let w = normal.normalize().cross(&u);
        let angle_of = |p: Vector3<f64>| {
            let d = p - centre;
            d.dot(&w).atan2(d.dot(&u)).rem_euclid(2.0 * PI)
        };
        // With the normal a × b the sweep from start to end passes the via point.
        Ok(Arc {
            spacing: Spacing::Angle,
            centre_mm: centre,
            radius_mm: radius,
            u,
            w,
            start_rad: 0.0,
            sweep_rad: angle_of(end),
            rise_mm: Vector3::zeros(),
        })
    }

    /// A full turn about `centre` (projected into the plane through the start) in a plane
    /// parallel to `plane`. Positive turns counter-clockwise seen from the positive normal
    /// axis (z for xy, y for xz, x for yz). The target position must be the start.
    pub fn full_circle(
        start: Vector3<f64>,
        end: Vector3<f64>,
        centre: Vector3<f64>,
        plane: Plane,
        direction: Direction,
    ) -> Result<Arc, PathProblem> {
        if (end - start).norm() > 1e-3 {
            return Err(PathProblem::CircleNotClosed { gap_mm: (end - start).norm() });
        }
        let (_, _, normal) = plane.axes();
        let mut c = centre;
        c[normal] = start[normal];
        let radius = (start - c).norm();
        if radius < SAME_POINT_MM {
            return Err(PathProblem::ZeroRadius);
        }
        let u = (start - c) / radius;
        let w = Plane::unit(normal).cross(&u) * direction.sign();
        Ok(Arc {
            spacing: Spacing::Angle,
            centre_mm: c,
            radius_mm: radius,
            u,
            w,
            start_rad: 0.0,
            sweep_rad: 2.0 * PI,
            rise_mm: Vector3::zeros(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> Vector3<f64> {
        Vector3::new(x, y, z)
    }

    /// Table 5.2 sim 2: x 500 → 850 in the xy plane, bulging to +y, ends at (850, 0, 1495).
    #[test]
    fn semicircle_xy_bulges_along_plus_y() {
        let arc =
            Arc::semicircle(v(500.0, 0.0, 1495.0), v(850.0, 0.0, 1495.0), Plane::Xy, Direction::Positive).unwrap();
        assert!((arc.position_at(0.0) - v(500.0, 0.0, 1495.0)).norm() < 1e-9);
        assert!((arc.position_at(0.5) - v(675.0, 175.0, 1495.0)).norm() < 1e-9);
        assert!((arc.position_at(1.0) - v(850.0, 0.0, 1495.0)).norm() < 1e-9);
        // Even steps along x, y from the circle (eq. 5.4): at t = 0.1, x = 535.
        let p = arc.position_at(0.1);
        assert!((p.x - 535.0).abs() < 1e-9 && (p.y - (175f64.powi(2) - 140f64.powi(2)).sqrt()).abs() < 1e-9, "{p:?}");
    }

    /// Table 5.2 sim 5: the normal coordinate (z) varies linearly from 1495 to 1200.
    #[test]
    fn semicircle_varies_the_normal_coordinate_linearly() {
        let arc =
            Arc::semicircle(v(500.0, 0.0, 1495.0), v(850.0, 0.0, 1200.0), Plane::Xy, Direction::Positive).unwrap();
        let mid = arc.position_at(0.5);
        assert!((mid - v(675.0, 175.0, 1347.5)).norm() < 1e-9, "{mid:?}");
    }

    /// §8.1.2: circle of centre (850, 0, 1400), radius 200, in yz: + from y = −200 to +200
    /// (over the top), then − back (under the bottom).
    #[test]
    fn chapter_8_circle_as_two_semicircles() {
        let up =
            Arc::semicircle(v(850.0, -200.0, 1400.0), v(850.0, 200.0, 1400.0), Plane::Yz, Direction::Positive).unwrap();
        assert!((up.position_at(0.5) - v(850.0, 0.0, 1600.0)).norm() < 1e-9);
        let down =
            Arc::semicircle(v(850.0, 200.0, 1400.0), v(850.0, -200.0, 1400.0), Plane::Yz, Direction::Negative).unwrap();
        assert!((down.position_at(0.5) - v(850.0, 0.0, 1200.0)).norm() < 1e-9);
    }

    /// A diameter along the second axis bulges along the first.
    #[test]
    fn diameter_along_the_second_axis_bulges_along_the_first() {
        let arc = Arc::semicircle(v(0.0, 0.0, 0.0), v(0.0, 100.0, 0.0), Plane::Xy, Direction::Negative).unwrap();
        assert!((arc.position_at(0.5) - v(-50.0, 50.0, 0.0)).norm() < 1e-9);
    }

    #[test]
    fn degenerate_semicircles_are_refused_with_the_reason() {
        let zero = Arc::semicircle(v(1.0, 2.0, 3.0), v(1.0, 2.0, 3.0), Plane::Xy, Direction::Positive).unwrap_err();
        assert!(zero.to_string().contains("zero"), "{zero}");
        let off = Arc::semicircle(v(1.0, 2.0, 3.0), v(1.0, 2.0, 50.0), Plane::Xy, Direction::Positive).unwrap_err();
        assert!(off.to_string().contains("off the xy plane"), "{off}");
    }

    #[test]
    fn arc_through_a_via_point_passes_it() {
        let (s, m, e) = (v(0.0, 0.0, 0.0), v(50.0, 50.0, 10.0), v(100.0, 0.0, 0.0));
        let arc = Arc::through(s, m, e).unwrap();
        assert!((arc.position_at(1.0) - e).norm() < 1e-9);
        let hits_via = (0..=1000).any(|i| (arc.position_at(i as f64 / 1000.0) - m).norm() < 0.5);
        assert!(hits_via);
        assert!(Arc::through(s, v(50.0, 0.0, 0.0), e).is_err());
    }

    #[test]
    fn full_circle_returns_to_the_start() {
        let s = v(850.0, -200.0, 1400.0);
        let c = Arc::full_circle(s, s, v(850.0, 0.0, 1400.0), Plane::Yz, Direction::Positive).unwrap();
        assert!((c.position_at(1.0) - s).norm() < 1e-9);
        // Counter-clockwise about +x: from −y towards −z.
        assert!((c.position_at(0.25) - v(850.0, 0.0, 1200.0)).norm() < 1e-9);
        assert!(
            Arc::full_circle(s, v(850.0, 0.0, 1400.0), v(850.0, 0.0, 1400.0), Plane::Yz, Direction::Positive).is_err()
        );
    }
}
