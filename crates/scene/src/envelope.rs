//! Spherical envelopes (§6.3): the bounding sphere every collision test starts with.

use nalgebra::Vector3;
use trajeto_kin::Pose;

/// A sphere that contains a solid or a group of solids.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Envelope {
    pub centre_mm: Vector3<f64>,
    pub radius_mm: f64,
}

impl Envelope {
    pub fn new(centre_mm: Vector3<f64>, radius_mm: f64) -> Self {
        Self { centre_mm, radius_mm }
    }

    /// The same sphere seen from the parent of `pose`.
    #[inline]
    pub fn placed(&self, pose: &Pose) -> Envelope {
        Envelope::new(pose.transform_point(&self.centre_mm), self.radius_mm)
    }

    /// True when the two spheres are within `safety_mm` of touching (eq. 6.8 with the
    /// inequality the right way round: contact when d ≤ r1 + r2 + safety).
    #[inline]
    pub fn meets(&self, other: &Envelope, safety_mm: f64) -> bool {
        let reach = self.radius_mm + other.radius_mm + safety_mm;
        (self.centre_mm - other.centre_mm).norm_squared() <= reach * reach
    }

    /// The sphere that holds both, eqs. 6.5–6.6: `R = (|O1O2| + r1 + r2)/2`,
    /// `O = O1 + (R − r1)·O1O2/|O1O2|`. When one sphere already contains the other the
    /// formula would give a sphere larger than needed (and divides by zero for equal
    /// centres), so the larger one is kept.
    pub fn merge(&self, other: &Envelope) -> Envelope {
        let o1o2 = other.centre_mm - self.centre_mm;
        let d = o1o2.norm();
        if d + other.radius_mm <= self.radius_mm {
            return *self;
        }
        if d + self.radius_mm <= other.radius_mm {
            return *other;
        }
        let r = (d + self.radius_mm + other.radius_mm) / 2.0;
        Envelope::new(self.centre_mm + o1o2 * ((r - self.radius_mm) / d), r)
    }

    /// True when `other` lies inside this sphere (with a little slack for rounding).
    pub fn contains(&self, other: &Envelope) -> bool {
        (other.centre_mm - self.centre_mm).norm() + other.radius_mm <= self.radius_mm * (1.0 + 1e-12) + 1e-9
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn env(x: f64, y: f64, z: f64, r: f64) -> Envelope {
        Envelope::new(Vector3::new(x, y, z), r)
    }

    #[test]
    fn merge_of_disjoint_spheres_follows_eqs_6_5_and_6_6() {
        let m = env(0.0, 0.0, 0.0, 1.0).merge(&env(10.0, 0.0, 0.0, 3.0));
        // R = (10 + 1 + 3)/2 = 7, O = O1 + (7 − 1)·x̂ = (6, 0, 0): spans −1 … 13.
        assert!((m.radius_mm - 7.0).abs() < 1e-12);
        assert!((m.centre_mm - Vector3::new(6.0, 0.0, 0.0)).norm() < 1e-12);
    }

    #[test]
    fn merge_keeps_the_larger_when_one_contains_the_other() {
        let big = env(0.0, 0.0, 0.0, 10.0);
        let small = env(2.0, 1.0, 0.0, 3.0);
        assert_eq!(big.merge(&small), big);
        assert_eq!(small.merge(&big), big);
        assert_eq!(big.merge(&big), big);
    }

    #[test]
    fn merge_contains_both() {
        let a = env(1.0, -2.0, 3.0, 4.0);
        let b = env(-5.0, 7.0, 1.0, 2.0);
        let m = a.merge(&b);
        assert!(m.contains(&a) && m.contains(&b));
    }

    #[test]
    fn touching_spheres_meet_and_safety_enlarges() {
        let a = env(0.0, 0.0, 0.0, 1.0);
        assert!(a.meets(&env(3.0, 0.0, 0.0, 2.0), 0.0));
        assert!(!a.meets(&env(3.5, 0.0, 0.0, 2.0), 0.0));
        assert!(a.meets(&env(3.5, 0.0, 0.0, 2.0), 0.5));
    }
}
