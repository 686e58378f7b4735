//! Orientation along a segment: slerp (the default) or the thesis's linear stepping of the
//! `n, s, a` vectors (eq. 5.2), whose intermediate matrices are not orthonormal.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// How the orientation goes from the segment's start to its target: `"slerp"` or
/// `"nsa-linear"` in task files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OrientationInterpolation {
    /// Rotation about one fixed axis at constant rate (quaternion slerp).
    #[default]
    Slerp,
    /// `n_i = n_{i−1} + (n_2 − n_1)/m`, likewise `s` and `a` (eq. 5.2; the thesis's sign of
    /// the increment is printed reversed). Kept for compatibility with the thesis's results.
    NsaLinear,
}

/// The pair of orientations of one segment, ready to interpolate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OrientationPath {
    start: Matrix3<f64>,
    end: Matrix3<f64>,
    start_q: UnitQuaternion<f64>,
    end_q: UnitQuaternion<f64>,
    mode: OrientationInterpolation,
}

impl OrientationPath {
    pub fn new(start: Matrix3<f64>, end: Matrix3<f64>, mode: OrientationInterpolation) -> Self {
        let quat = |m: &Matrix3<f64>| UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(m));
        Self { start, end, start_q: quat(&start), end_q: quat(&end), mode }
    }

    /// Orientation at `t ∈ [0, 1]`; exactly the end points at 0 and 1.
    pub fn at(&self, t: f64) -> Matrix3<f64> {
        if t <= 0.0 {
            return self.start;
        }
        if t >= 1.0 {
            return self.end;
        }
        match self.mode {
            OrientationInterpolation::Slerp => {
                *self.start_q.try_slerp(&self.end_q, t, 1e-12).unwrap_or(self.end_q).to_rotation_matrix().matrix()
            }
            OrientationInterpolation::NsaLinear => self.start * (1.0 - t) + self.end * t,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use trajeto_kin::{Pose, rotation_angle};

    #[test]
    fn slerp_turns_at_a_constant_rate() {
        let a = Pose::from_xyz_rpy(0.0, 0.0, 0.0, 0.0, 0.0, 0.0).rotation;
        let b = Pose::from_xyz_rpy(0.0, 0.0, 0.0, 0.0, 89.0, 0.0).rotation;
        let path = OrientationPath::new(a, b, OrientationInterpolation::Slerp);
        let quarter = rotation_angle(&a, &path.at(0.25)).to_degrees();
        assert!((quarter - 89.0 / 4.0).abs() < 1e-9, "{quarter}");
    }

    #[test]
    fn nsa_linear_is_the_thesis_blend() {
        let a = Pose::IDENTITY.rotation;
        let b = Pose::from_xyz_rpy(0.0, 0.0, 0.0, 0.0, 0.0, 90.0).rotation;
        let mid = OrientationPath::new(a, b, OrientationInterpolation::NsaLinear).at(0.5);
        assert!((mid - (a + b) / 2.0).abs().max() < 1e-15);
        assert!((mid.column(0).norm() - 0.5f64.sqrt()).abs() < 1e-12, "not orthonormal, as eq. 5.2 gives");
    }
}
