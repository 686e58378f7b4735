//! Rigid poses and the thesis's roll-pitch-yaw convention (§4.5).
//!
//! `RPY(ψ, θ, φ) = rotz(φ) · roty(θ) · rotx(ψ)`: fixed-axis angles, ψ about X first, then θ
//! about Y, then φ about Z (eq. 4.13; the printed eq. 4.12 has a typo). Users type poses as
//! `x y z ψ θ φ` in mm and degrees.

use nalgebra::{Matrix3, Matrix4, Vector3};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::KinError;

/// Largest coordinate a pose given by a user may have, mm: a kilometre is beyond any cell,
/// and far below where the arithmetic loses its millimetres.
pub const MAX_COORDINATE_MM: f64 = 1e6;

/// Largest departure of a given rotation block from orthonormality (`‖RᵀR − I‖`, entrywise)
/// that is accepted as a rounded rotation.
pub const ROTATION_TOLERANCE: f64 = 1e-6;

/// Why six numbers or a matrix are not a pose.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PoseProblem {
    #[error("a value is not a finite number")]
    NotFinite,
    #[error("a coordinate is {} mm, beyond ±{MAX_COORDINATE_MM} mm", trajeto_io::Short(*.value_mm))]
    TooFar { value_mm: f64 },
    #[error("the rotation block is not orthonormal (RᵀR differs from I by {deviation:.3e})")]
    NotOrthonormal { deviation: f64 },
    #[error("the rotation block is a reflection (determinant {determinant:.6}), not a rotation")]
    Reflection { determinant: f64 },
    #[error("the bottom row is not [0, 0, 0, 1]")]
    BottomRow,
}

/// A placement in space: a rotation and a position in mm.
///
/// The rotation is kept as a plain 3×3 matrix so that the thesis's linear `n, s, a`
/// interpolation (eq. 5.2), whose intermediate matrices are not orthonormal, can still be
/// used as an inverse-kinematics target. Every constructor here except
/// [`Pose::from_parts`] yields a proper rotation.
///
/// In files and JSON a pose is the six numbers `[x, y, z, ψ, θ, φ]` (mm, deg), as users type
/// it; reading one checks that they are finite and within [`MAX_COORDINATE_MM`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Columns are the frame's `n`, `s`, `a` axes in the parent frame.
    pub rotation: Matrix3<f64>,
    /// Origin of the frame in the parent frame, mm.
    pub position_mm: Vector3<f64>,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// The identity placement.
    pub const IDENTITY: Pose = Pose {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        position_mm: Vector3::new(0.0, 0.0, 0.0),
    };

    /// A pose from its rotation and position, taken as given (not re-orthonormalised).
    pub fn from_parts(rotation: Matrix3<f64>, position_mm: Vector3<f64>) -> Self {
        Self { rotation, position_mm }
    }

    /// A pure translation, mm.
    pub fn from_translation(x_mm: f64, y_mm: f64, z_mm: f64) -> Self {
        Self::from_parts(Matrix3::identity(), Vector3::new(x_mm, y_mm, z_mm))
    }

    /// A pose from `x y z` (mm) and `ψ θ φ` (deg), `R = rotz(φ)·roty(θ)·rotx(ψ)`.
    pub fn from_xyz_rpy(x_mm: f64, y_mm: f64, z_mm: f64, psi_deg: f64, theta_deg: f64, phi_deg: f64) -> Self {
        Self::from_parts(
            rpy_matrix(psi_deg.to_radians(), theta_deg.to_radians(), phi_deg.to_radians()),
            Vector3::new(x_mm, y_mm, z_mm),
        )
    }

    /// A pose from the six numbers `[x, y, z, ψ, θ, φ]` (mm, deg).
    pub fn from_array(v: [f64; 6]) -> Self {
        Self::from_xyz_rpy(v[0], v[1], v[2], v[3], v[4], v[5])
    }

    /// A pose from `[x, y, z, ψ, θ, φ]` given by a user: finite, and within
    /// ±[`MAX_COORDINATE_MM`].
    pub fn try_from_array(v: [f64; 6]) -> Result<Self, PoseProblem> {
        if v.iter().any(|x| !x.is_finite()) {
            return Err(PoseProblem::NotFinite);
        }
        if let Some(&value_mm) = v[..3].iter().find(|x| x.abs() > MAX_COORDINATE_MM) {
            return Err(PoseProblem::TooFar { value_mm });
        }
        Ok(Self::from_array(v))
    }

    /// A pose from a homogeneous 4×4 matrix given by a user: its rotation block must be a
    /// rotation (orthonormal within [`ROTATION_TOLERANCE`], determinant +1), its bottom row
    /// `[0, 0, 0, 1]`, its position within ±[`MAX_COORDINATE_MM`].
    pub fn try_from_matrix4(m: &Matrix4<f64>) -> Result<Self, PoseProblem> {
        if m.iter().any(|v| !v.is_finite()) {
            return Err(PoseProblem::NotFinite);
        }
        let bottom = [m[(3, 0)], m[(3, 1)], m[(3, 2)], m[(3, 3)]];
        if bottom.iter().zip([0.0, 0.0, 0.0, 1.0]).any(|(a, b)| (a - b).abs() > ROTATION_TOLERANCE) {
            return Err(PoseProblem::BottomRow);
        }
        let rotation: Matrix3<f64> = m.fixed_view::<3, 3>(0, 0).into_owned();
        let deviation = (rotation.transpose() * rotation - Matrix3::identity()).abs().max();
        if deviation > ROTATION_TOLERANCE {
            return Err(PoseProblem::NotOrthonormal { deviation });
        }
        let determinant = rotation.determinant();
        if determinant < 0.0 {
            return Err(PoseProblem::Reflection { determinant });
        }
        let position: Vector3<f64> = m.fixed_view::<3, 1>(0, 3).into_owned();
        if let Some(&value_mm) = position.iter().find(|x| x.abs() > MAX_COORDINATE_MM) {
            return Err(PoseProblem::TooFar { value_mm });
        }
        Ok(Self::from_parts(rotation, position))
    }

    /// The homogeneous 4×4 matrix `[R p; 0 0 0 1]`.
    pub fn to_matrix4(&self) -> Matrix4<f64> {
        let mut m = Matrix4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotation);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.position_mm);
        m
    }

    /// Position `[x, y, z]`, mm.
    pub fn xyz(&self) -> [f64; 3] {
        [self.position_mm.x, self.position_mm.y, self.position_mm.z]
    }

    /// Orientation `[ψ, θ, φ]`, deg (see [`rpy_from_matrix`]); a negative zero comes out as 0.
    pub fn rpy(&self) -> [f64; 3] {
        rpy_from_matrix(&self.rotation).map(|a| a.to_degrees() + 0.0)
    }

    /// `[x, y, z, ψ, θ, φ]` in mm and deg.
    pub fn to_array(&self) -> [f64; 6] {
        let [x, y, z] = self.xyz();
        let [psi, theta, phi] = self.rpy();
        [x, y, z, psi, theta, phi]
    }

    /// `self · other`: `other` expressed in `self`'s frame, brought to `self`'s parent.
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose::from_parts(self.rotation * other.rotation, self.rotation * other.position_mm + self.position_mm)
    }

    /// The inverse placement, assuming a proper rotation (`Rᵀ`, `−Rᵀp`).
    pub fn inverse(&self) -> Pose {
        let rt = self.rotation.transpose();
        Pose::from_parts(rt, -(rt * self.position_mm))
    }

    /// A point given in this frame, expressed in the parent frame.
    pub fn transform_point(&self, p_mm: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p_mm + self.position_mm
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.rotation.iter().chain(self.position_mm.iter()).all(|v| v.is_finite())
    }
}

impl Serialize for Pose {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        self.to_array().serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for Pose {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let v = <[f64; 6]>::deserialize(deserializer)?;
        Pose::try_from_array(v).map_err(|p| serde::de::Error::custom(format!("not a pose [x, y, z, ψ, θ, φ]: {p}")))
    }
}

impl From<PoseProblem> for KinError {
    fn from(problem: PoseProblem) -> Self {
        KinError::NotAPose { problem }
    }
}

/// `rotz(φ)·roty(θ)·rotx(ψ)`, angles in radians (eq. 4.13).
pub fn rpy_matrix(psi: f64, theta: f64, phi: f64) -> Matrix3<f64> {
    let (sp, cp) = psi.sin_cos();
    let (st, ct) = theta.sin_cos();
    let (sf, cf) = phi.sin_cos();
    Matrix3::new(
        cf * ct,
        cf * st * sp - sf * cp,
        cf * st * cp + sf * sp,
        sf * ct,
        sf * st * sp + cf * cp,
        sf * st * cp - cf * sp,
        -st,
        ct * sp,
        ct * cp,
    )
}

/// Roll-pitch-yaw angles `[ψ, θ, φ]` (radians) of a rotation matrix, such that
/// [`rpy_matrix`] rebuilds it.
///
/// θ lies in [−90°, 90°]. At the gimbal lock θ = ±90° (the thesis's case 1, `m31 = ∓1`) only
/// ψ − φ (θ = +90°) or ψ + φ (θ = −90°) is defined; φ is then set to 0 and ψ carries the
/// whole rotation, so the matrix is still rebuilt exactly. Near the lock the ordinary formulas
/// are kept as long as `cos θ` is representable, which keeps the result continuous.
pub fn rpy_from_matrix(m: &Matrix3<f64>) -> [f64; 3] {
    let cos_theta = m[(0, 0)].hypot(m[(1, 0)]);
    let theta = (-m[(2, 0)]).atan2(cos_theta);
    if cos_theta > 1e-12 {
        let psi = m[(2, 1)].atan2(m[(2, 2)]);
        let phi = m[(1, 0)].atan2(m[(0, 0)]);
        [psi, theta, phi]
    } else if m[(2, 0)] < 0.0 {
        // θ = +90°: m12 = sin(ψ − φ), m22 = cos(ψ − φ).
        [m[(0, 1)].atan2(m[(1, 1)]), std::f64::consts::FRAC_PI_2, 0.0]
    } else {
        // θ = −90°: m12 = −sin(ψ + φ), m22 = cos(ψ + φ).
        [(-m[(0, 1)]).atan2(m[(1, 1)]), -std::f64::consts::FRAC_PI_2, 0.0]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>, tol: f64) -> bool {
        (a - b).abs().max() <= tol
    }

    #[test]
    fn rpy_matches_the_printed_matrix_of_eq_4_13() {
        let (psi, theta, phi) = (10f64.to_radians(), 20f64.to_radians(), 30f64.to_radians());
        let expected = *nalgebra::Rotation3::from_euler_angles(psi, theta, phi).matrix(); // same fixed-axis order
        assert!(close(&rpy_matrix(psi, theta, phi), &expected, 1e-15));
    }

    #[test]
    fn gimbal_lock_rebuilds_the_matrix() {
        for theta_deg in [90.0, -90.0] {
            for (psi, phi) in [(30.0, 0.0), (0.0, 40.0), (25.0, -70.0), (179.0, 179.0)] {
                let r = Pose::from_xyz_rpy(0.0, 0.0, 0.0, psi, theta_deg, phi).rotation;
                let [a, b, c] = rpy_from_matrix(&r);
                assert!((b.to_degrees() - theta_deg).abs() < 1e-9);
                assert!(close(&rpy_matrix(a, b, c), &r, 1e-12), "ψ={psi} θ={theta_deg} φ={phi}");
            }
        }
    }

    #[test]
    fn identity_has_zero_angles() {
        assert_eq!(Pose::IDENTITY.rpy(), [0.0, 0.0, 0.0]);
    }

    #[test]
    fn compose_then_inverse_is_identity() {
        let a = Pose::from_xyz_rpy(10.0, -20.0, 30.0, 5.0, -40.0, 120.0);
        let i = a.compose(&a.inverse());
        assert!(close(&i.rotation, &Matrix3::identity(), 1e-14));
        assert!(i.position_mm.norm() < 1e-12);
    }

    #[test]
    fn user_matrices_must_be_poses() {
        let good = Pose::from_xyz_rpy(100.0, 200.0, 300.0, 10.0, 20.0, 30.0).to_matrix4();
        assert!(Pose::try_from_matrix4(&good).is_ok());
        let mut scaled = good;
        scaled.fixed_view_mut::<3, 3>(0, 0).scale_mut(2.0);
        assert!(matches!(Pose::try_from_matrix4(&scaled), Err(PoseProblem::NotOrthonormal { .. })));
        let ones = Matrix4::from_element(1.0);
        assert!(matches!(Pose::try_from_matrix4(&ones), Err(PoseProblem::BottomRow)));
        let mut reflected = good;
        reflected.fixed_view_mut::<3, 1>(0, 0).neg_mut();
        assert!(matches!(Pose::try_from_matrix4(&reflected), Err(PoseProblem::Reflection { .. })));
        let mut bottom = good;
        bottom.row_mut(3).fill(5.0);
        assert!(matches!(Pose::try_from_matrix4(&bottom), Err(PoseProblem::BottomRow)));
        assert!(matches!(Pose::try_from_array([0.0, -1e308, 0.0, 0.0, 0.0, 0.0]), Err(PoseProblem::TooFar { .. })));
    }

    #[test]
    fn serde_is_the_six_numbers() {
        let pose = Pose::from_xyz_rpy(1.0, 2.0, 3.0, 0.0, 90.0, 0.0);
        let json = serde_json::to_string(&pose).unwrap();
        assert_eq!(json, "[1.0,2.0,3.0,0.0,90.0,0.0]");
        let back: Pose = serde_json::from_str(&json).unwrap();
        assert!((back.rotation - pose.rotation).abs().max() < 1e-15);
        assert!(serde_json::from_str::<Pose>("[1e9,0,0,0,0,0]").is_err());
    }

    proptest! {
        #![proptest_config(trajeto_io::fuzz::seeded(256))]

        #[test]
        fn rpy_round_trip_rebuilds_the_matrix(psi in -180.0f64..180.0, theta in -90.0f64..=90.0, phi in -180.0f64..180.0) {
            let r = Pose::from_xyz_rpy(0.0, 0.0, 0.0, psi, theta, phi).rotation;
            let [a, b, c] = rpy_from_matrix(&r);
            prop_assert!(close(&rpy_matrix(a, b, c), &r, 1e-12));
        }
    }
}
