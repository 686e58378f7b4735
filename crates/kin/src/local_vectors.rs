//! The local-vector model (§4.2.2, eqs. 4.9–4.10): positions of the points of interest
//! O0…O9 along the arm, for drawing the robot and for collision tests.
//!
//! `MT(1) = Rta` (the base rotation; the thesis's viewing matrix `MV` belongs to the
//! renderer), `MT(k+1) = MT(k)·R_k` with `R_k` the rotation about joint k's axis at the zero
//! configuration, `O(0) = base position`, `O(j) = O(parent) + MT(frame)·V_j`. Read this way it
//! is the product-of-exponentials form of the arm, so it agrees with DH whenever the axes and
//! vectors are those of the DH frames at q = 0 (§4.3, tested below on random configurations).

use nalgebra::{Matrix3, Rotation3, Unit, Vector3};

use crate::{DOF, JointVector, Pose, Robot};

impl Robot {
    /// `MT(1)…MT(7)` of eq. 4.9.
    pub fn local_vector_rotations(&self, q: &JointVector) -> [Matrix3<f64>; DOF + 1] {
        let mut mt = [self.mounting.base.rotation; DOF + 1];
        for k in 0..DOF {
            let r = Rotation3::from_axis_angle(&Unit::new_unchecked(self.axes[k]), q[k]);
            mt[k + 1] = mt[k] * r.matrix();
        }
        mt
    }

    /// World positions of every point of interest (eq. 4.10), in [`Robot::points`] order.
    pub fn points_of_interest(&self, q: &JointVector) -> Vec<Vector3<f64>> {
        let mt = self.local_vector_rotations(q);
        let mut out: Vec<Vector3<f64>> = Vec::with_capacity(self.points.len());
        for p in &self.points {
            let origin = p.parent.map_or(self.mounting.base.position_mm, |i| out[i]);
            out.push(origin + mt[p.frame - 1] * p.vector_mm);
        }
        out
    }

    /// Eq. 4.11: `[MT(7) | O(last)]`, the flange as the local-vector model sees it; it must
    /// equal [`Robot::flange_pose`] (a description's points are checked for it when it is
    /// read). `MT(7)` is relative to the flange's rotation at q = 0. Without points of
    /// interest, the base origin stands for `O(last)`.
    pub fn local_vector_flange_pose(&self, q: &JointVector) -> Pose {
        let mt = self.local_vector_rotations(q);
        let points = self.points_of_interest(q);
        let end = points.last().copied().unwrap_or(self.mounting.base.position_mm);
        Pose::from_parts(mt[DOF] * self.zero_flange_rotation(), end)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// Thesis §4.3: both models give the same flange pose, on random configurations within
    /// the limits, for both robots and with a non-trivial base correction.
    #[test]
    fn local_vectors_agree_with_dh_on_random_configurations() {
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        for name in Robot::builtin_names() {
            let robot = Robot::builtin(name).unwrap().with_mounting(crate::Mounting {
                base: Pose::from_xyz_rpy(12.0, -30.0, 5.0, 1.5, -2.0, 3.0),
                tool: Pose::IDENTITY,
            });
            for _ in 0..2000 {
                let joints = robot.joints();
                let q: JointVector = std::array::from_fn(|i| rng.random_range(joints[i].min_rad..=joints[i].max_rad));
                let dh = robot.flange_pose(&q);
                let lv = robot.local_vector_flange_pose(&q);
                assert!((dh.position_mm - lv.position_mm).norm() < 1e-9, "{name} {q:?}");
                assert!((dh.rotation - lv.rotation).abs().max() < 1e-12, "{name} {q:?}");
            }
        }
    }

    #[test]
    fn manutec_points_at_zero() {
        let r = Robot::builtin("manutec-r3").unwrap();
        let p = r.points_of_interest(&[0.0; 6]);
        let expect = [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, 665.0],
            [0.0, 370.0, 665.0],
            [-120.0, 0.0, 665.0],
            [500.0, 0.0, 665.0],
            [500.0, 0.0, 385.0],
            [500.0, 0.0, 785.0],
            [500.0, 0.0, 1395.0],
            [500.0, 0.0, 1445.0],
            [500.0, 0.0, 1495.0],
        ];
        assert_eq!(p.len(), expect.len());
        for (got, want) in p.iter().zip(expect) {
            assert!((got - Vector3::from(want)).norm() < 1e-12, "{got:?} vs {want:?}");
        }
    }
}
