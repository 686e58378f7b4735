//! Forward kinematics (§4.2.1, Annex I.1): the fast path used by the planner and the inverse
//! kinematics, and every link frame for drawing and collisions.

use nalgebra::Vector3;

use crate::geometry::Line;
use crate::{DOF, JointVector, Pose, Robot};

impl Robot {
    /// The flange (the chain's last frame) in the robot's base frame: `A1·…·A6`.
    /// Allocation-free.
    #[inline]
    pub fn base_from_flange(&self, q: &JointVector) -> Pose {
        self.chain.walk(&Pose::IDENTITY, q, |_, _, _| {}).pose()
    }

    /// The flange in the world: `base · A1·…·A6`.
    #[inline]
    pub fn flange_pose(&self, q: &JointVector) -> Pose {
        self.chain.walk(&self.mounting.base, q, |_, _, _| {}).pose()
    }

    /// The tool centre point in the world: `base · A1·…·A6 · tool`. This is "the pose" of the
    /// robot everywhere in trajeto (fk output, ik targets, planned paths).
    #[inline]
    pub fn tcp_pose(&self, q: &JointVector) -> Pose {
        let flange = self.flange_pose(q);
        if self.mounting.tool == Pose::IDENTITY { flange } else { flange.compose(&self.mounting.tool) }
    }

    /// Every link frame in the world: index 0 is the base, index k is frame k (after joint k;
    /// frame 6 is the flange).
    pub fn link_frames(&self, q: &JointVector) -> [Pose; DOF + 1] {
        self.chain.frames(&self.mounting.base, q)
    }

    /// A sphere that holds every position the TCP can take, in the base frame: its centre on
    /// joint 1's axis where that comes closest to joint 2's, its radius the sum of the
    /// distances between consecutive joint axes' points (each fixed in one link), the flange's
    /// and the tool's. Any chain form.
    pub fn reach_sphere(&self) -> (Vector3<f64>, f64) {
        let g = self.chain.zero_geometry();
        let centre = Line::new(g.points[0], g.axes[0]).foot(&g.points[1]);
        let links: f64 = g.points[1..].windows(2).map(|p| (p[1] - p[0]).norm()).sum();
        let radius = (g.points[1] - centre).norm()
            + links
            + (g.frames[DOF].position_mm - g.points[DOF - 1]).norm()
            + self.mounting.tool.position_mm.norm();
        (centre, radius)
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::Vector3;

    use super::*;
    use crate::Mounting;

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
        let r = Robot::builtin("manutec-r3").unwrap().with_mounting(Mounting {
            base: Pose::from_xyz_rpy(100.0, 200.0, 300.0, 0.0, 0.0, 90.0),
            tool: Pose::from_translation(0.0, 0.0, 150.0),
        });
        let p = r.tcp_pose(&[0.0; 6]).position_mm;
        // Flange at (500, 0, 1495) rotated 90° about z, shifted; tool along the flange's +z.
        assert!((p - Vector3::new(100.0, 700.0, 300.0 + 1495.0 + 150.0)).norm() < 1e-9, "{p:?}");
    }
}
