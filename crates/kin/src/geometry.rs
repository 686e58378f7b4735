//! Lines and segments in space: what the DH conversion, the closed-form analysis and the
//! generated body measure joint axes and links with.

use nalgebra::Vector3;

/// Below this, two unit directions count as parallel (|u × v|) or a length as zero, mm.
pub(crate) const PARALLEL: f64 = 1e-12;

/// An infinite line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Line {
    pub point: Vector3<f64>,
    /// Unit.
    pub dir: Vector3<f64>,
}

impl Line {
    pub fn new(point: Vector3<f64>, dir: Vector3<f64>) -> Self {
        Self { point, dir }
    }

    /// The point of the line closest to `p`.
    pub fn foot(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.point + self.dir * (p - self.point).dot(&self.dir)
    }

    pub fn distance_to(&self, p: &Vector3<f64>) -> f64 {
        (p - self.foot(p)).norm()
    }

    pub fn is_parallel(&self, other: &Line) -> bool {
        self.dir.cross(&other.dir).norm() < PARALLEL
    }

    /// The closest points of two lines (on `self`, on `other`); for parallel lines, `self`'s
    /// own point and its foot on `other`.
    pub fn closest_points(&self, other: &Line) -> (Vector3<f64>, Vector3<f64>) {
        let w = self.point - other.point;
        let b = self.dir.dot(&other.dir);
        let denominator = 1.0 - b * b;
        if self.is_parallel(other) || denominator <= 0.0 {
            return (self.point, other.foot(&self.point));
        }
        let (d, e) = (self.dir.dot(&w), other.dir.dot(&w));
        let s = (b * e - d) / denominator;
        let t = (e - b * d) / denominator;
        (self.point + self.dir * s, other.point + other.dir * t)
    }

    /// The distance between the lines.
    pub fn distance(&self, other: &Line) -> f64 {
        let (a, b) = self.closest_points(other);
        (a - b).norm()
    }
}

/// The angle that turns `a` onto `b` about the unit `axis` (both projected on the plane
/// normal to it), in (−π, π].
pub(crate) fn signed_angle(axis: &Vector3<f64>, a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let (a, b) = (a - axis * axis.dot(a), b - axis * axis.dot(b));
    axis.dot(&a.cross(&b)).atan2(a.dot(&b))
}

/// The distance between segments `p0–p1` and `q0–q1` (either may be a point).
pub(crate) fn segment_distance(p0: &Vector3<f64>, p1: &Vector3<f64>, q0: &Vector3<f64>, q1: &Vector3<f64>) -> f64 {
    let (d1, d2, r) = (p1 - p0, q1 - q0, p0 - q0);
    let (a, e, f) = (d1.norm_squared(), d2.norm_squared(), d2.dot(&r));
    let tiny = 1e-18;
    let (s, t) = if a <= tiny && e <= tiny {
        (0.0, 0.0)
    } else if a <= tiny {
        (0.0, (f / e).clamp(0.0, 1.0))
    } else {
        let c = d1.dot(&r);
        if e <= tiny {
            ((-c / a).clamp(0.0, 1.0), 0.0)
        } else {
            let b = d1.dot(&d2);
            let denominator = a * e - b * b;
            let s = if denominator > tiny { ((b * f - c * e) / denominator).clamp(0.0, 1.0) } else { 0.0 };
            let t = (b * s + f) / e;
            if t < 0.0 {
                ((-c / a).clamp(0.0, 1.0), 0.0)
            } else if t > 1.0 {
                (((b - c) / a).clamp(0.0, 1.0), 1.0)
            } else {
                (s, t)
            }
        }
    };
    ((p0 + d1 * s) - (q0 + d2 * t)).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skew_lines_meet_at_their_common_normal() {
        let a = Line::new(Vector3::new(0.0, 0.0, 0.0), Vector3::x());
        let b = Line::new(Vector3::new(3.0, 5.0, 2.0), Vector3::z());
        let (p, q) = a.closest_points(&b);
        assert!((p - Vector3::new(3.0, 0.0, 0.0)).norm() < 1e-12);
        assert!((q - Vector3::new(3.0, 5.0, 0.0)).norm() < 1e-12);
        assert!((a.distance(&b) - 5.0).abs() < 1e-12);
        let c = Line::new(Vector3::new(0.0, 2.0, 7.0), -Vector3::x());
        assert!((a.distance(&c) - 53f64.sqrt()).abs() < 1e-12, "parallel lines");
    }

    #[test]
    fn segments_and_points() {
        let o = Vector3::zeros();
        let x = Vector3::new(10.0, 0.0, 0.0);
        assert!(
            (segment_distance(&o, &x, &Vector3::new(5.0, 3.0, 0.0), &Vector3::new(5.0, 9.0, 0.0)) - 3.0).abs() < 1e-12
        );
        assert!(
            (segment_distance(&o, &x, &Vector3::new(13.0, 4.0, 0.0), &Vector3::new(13.0, 4.0, 0.0)) - 5.0).abs()
                < 1e-12
        );
        assert!((segment_distance(&o, &o, &x, &x) - 10.0).abs() < 1e-12);
        assert!(segment_distance(&o, &x, &Vector3::new(5.0, -1.0, 0.0), &Vector3::new(5.0, 1.0, 0.0)) < 1e-12);
    }

    #[test]
    fn angles_are_signed_about_the_axis() {
        let a = signed_angle(&Vector3::z(), &Vector3::x(), &Vector3::y());
        assert!((a - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        let b = signed_angle(&Vector3::z(), &Vector3::new(1.0, 0.0, 5.0), &Vector3::new(0.0, -2.0, -1.0));
        assert!((b + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    }
}
