//! Forward kinematics by Denavit-Hartenberg (§4.2.1, Annex I.1): the fast path used by the
//! planner and the inverse kinematics, and every link frame for drawing and collisions.

use nalgebra::{Matrix3, Vector3};

use crate::{DOF, DhRow, JointVector, Pose, Robot};

/// `A_i` of one DH row at joint angle `q` (rad).
#[inline]
pub fn dh_transform(row: &DhRow, q_rad: f64) -> Pose {
    let (st, ct) = (q_rad + row.theta_offset_rad()).sin_cos();
    let (sa, ca) = (row.sin_alpha, row.cos_alpha);
    Pose::from_parts(
        Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca),
        Vector3::new(row.a_mm() * ct, row.a_mm() * st, row.d_mm()),
    )
}

/// A frame of the DH chain as its axes and origin, advanced one row at a time without a
/// general 3×3 product: with `x y z` the frame's columns, `T·A_i` has columns
/// `u = cθ x + sθ y`, `cα v + sα z`, `cα z − sα v` (`v = cθ y − sθ x`) and origin
/// `p + a u + d z`. About 40 % faster than composing [`dh_transform`]s.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChainFrame {
    pub x: Vector3<f64>,
    pub y: Vector3<f64>,
    pub z: Vector3<f64>,
    pub p: Vector3<f64>,
}

impl ChainFrame {
    #[inline]
    pub fn new(pose: &Pose) -> Self {
        let r = &pose.rotation;
        Self {
            x: r.column(0).into_owned(),
            y: r.column(1).into_owned(),
            z: r.column(2).into_owned(),
            p: pose.position_mm,
        }
    }

    /// `self · A_i` for joint angle `q_rad`.
    #[inline]
    pub fn advance(&mut self, row: &DhRow, q_rad: f64) {
        let (st, ct) = (q_rad + row.theta_offset_rad()).sin_cos();
        let u = self.x * ct + self.y * st;
        let v = self.y * ct - self.x * st;
        self.p += u * row.a_mm() + self.z * row.d_mm();
        let y = v * row.cos_alpha + self.z * row.sin_alpha;
        self.z = self.z * row.cos_alpha - v * row.sin_alpha;
        self.x = u;
        self.y = y;
    }

    #[inline]
    pub fn pose(&self) -> Pose {
        Pose::from_parts(Matrix3::from_columns(&[self.x, self.y, self.z]), self.p)
    }

    /// A point given in this frame, in the frame's parent.
    #[inline]
    pub fn transform_point(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.p + self.x * v.x + self.y * v.y + self.z * v.z
    }
}

impl Robot {
    /// DH frame 6 (the flange) in the robot's base frame: `A1·…·A6`. Allocation-free.
    #[inline]
    pub fn base_from_flange(&self, q: &JointVector) -> Pose {
        self.chain_from(Pose::IDENTITY, q)
    }

    /// `start · A1·…·A6`.
    #[inline]
    fn chain_from(&self, start: Pose, q: &JointVector) -> Pose {
        let mut frame = ChainFrame::new(&start);
        for (joint, &qi) in self.joints.iter().zip(q) {
            frame.advance(&joint.dh, qi);
        }
        frame.pose()
    }

    /// The flange in the world: `base · A1·…·A6`.
    #[inline]
    pub fn flange_pose(&self, q: &JointVector) -> Pose {
        self.chain_from(self.base, q)
    }

    /// The tool centre point in the world: `base · A1·…·A6 · tool`. This is "the pose" of the
    /// robot everywhere in trajeto (fk output, ik targets, planned paths).
    #[inline]
    pub fn tcp_pose(&self, q: &JointVector) -> Pose {
        let flange = self.flange_pose(q);
        if self.tool == Pose::IDENTITY { flange } else { flange.compose(&self.tool) }
    }

    /// Every DH frame in the world: index 0 is the base, index k is frame k (after joint k).
    pub fn link_frames(&self, q: &JointVector) -> [Pose; DOF + 1] {
        let mut frames = [self.base; DOF + 1];
        let mut frame = ChainFrame::new(&self.base);
        for (k, (joint, &qi)) in self.joints.iter().zip(q).enumerate() {
            frame.advance(&joint.dh, qi);
            frames[k + 1] = frame.pose();
        }
        frames
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn q_deg(v: [f64; 6]) -> JointVector {
        v.map(f64::to_radians)
    }

    /// Joints (deg), position (mm) and rotation rows of one check pose.
    type CheckPose = ([f64; 6], [f64; 3], [[f64; 3]; 3]);

    /// Thesis Table 4.5: the eight check poses of the Manutec.
    #[test]
    fn table_4_5_poses() {
        let r = Robot::builtin("manutec-r3").unwrap();
        #[rustfmt::skip]
        let cases: [CheckPose; 8] = [
            ([0.0, 90.0, 90.0, 0.0, 0.0, 0.0], [0.0, 0.0, -665.0], [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]),
            ([0.0, 0.0, 90.0, 0.0, 0.0, 0.0], [1330.0, 0.0, 665.0], [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),
            ([0.0, 90.0, 0.0, 0.0, 0.0, 0.0], [830.0, 0.0, 165.0], [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),
            ([0.0, -90.0, -90.0, 0.0, 0.0, 0.0], [0.0, 0.0, 335.0], [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]),
            ([0.0, -180.0, 90.0, 0.0, 0.0, 0.0], [-1330.0, 0.0, 665.0], [[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),
            ([0.0, -180.0, -90.0, 0.0, 0.0, 0.0], [330.0, 0.0, 665.0], [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]),
            ([0.0, -180.0, 0.0, 0.0, 0.0, 0.0], [-500.0, 0.0, -165.0], [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, -1.0]]),
            ([0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [500.0, 0.0, 1495.0], [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
        ];
        for (q, p, rows) in cases {
            let t = r.tcp_pose(&q_deg(q));
            let lv = r.local_vector_flange_pose(&q_deg(q));
            for (pose, model) in [(t, "DH"), (lv, "local vectors")] {
                assert!((pose.position_mm - Vector3::from(p)).norm() < 1e-9, "{model} {q:?}: {:?}", pose.position_mm);
                for (i, row) in rows.iter().enumerate() {
                    for (j, &v) in row.iter().enumerate() {
                        assert!((pose.rotation[(i, j)] - v).abs() < 1e-12, "{model} {q:?} R[{i}][{j}]");
                    }
                }
            }
        }
    }

    #[test]
    fn kraft_flange_at_zero_matches_its_dh_table() {
        let r = Robot::builtin("kraft").unwrap();
        let p = r.flange_pose(&[0.0; 6]).position_mm;
        assert!((p - Vector3::new(929.13, -48.06, 400.49)).norm() < 1e-9, "{p:?}");
    }

    #[test]
    fn link_frames_end_at_the_flange() {
        let r = Robot::builtin("kraft").unwrap();
        let q = q_deg([10.0, 40.0, -60.0, 20.0, -30.0, 45.0]);
        let frames = r.link_frames(&q);
        let f = r.flange_pose(&q);
        assert!((frames[6].position_mm - f.position_mm).norm() < 1e-12);
        assert!((frames[6].rotation - f.rotation).abs().max() < 1e-14);
    }

    #[test]
    fn base_and_tool_are_applied_on_either_side() {
        let mut r = Robot::builtin("manutec-r3").unwrap();
        r.base = Pose::from_xyz_rpy(100.0, 200.0, 300.0, 0.0, 0.0, 90.0);
        r.tool = Pose::from_translation(0.0, 0.0, 150.0);
        let p = r.tcp_pose(&[0.0; 6]).position_mm;
        // Flange at (500, 0, 1495) rotated 90° about z, shifted; tool along the flange's +z.
        assert!((p - Vector3::new(100.0, 700.0, 300.0 + 1495.0 + 150.0)).norm() < 1e-9, "{p:?}");
    }
}
