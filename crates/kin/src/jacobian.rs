//! The geometric Jacobian of the arm at the tool centre point (§4.6, Annex II).
//!
//! Rows are `vx vy vz` (mm/rad) then `wx wy wz` (rad/rad); columns are the joints.

use nalgebra::{Matrix3, Matrix6, Vector3};

use crate::chain::{Chain, Convention, dh_transform};
use crate::{DOF, JointVector, Pose, Robot};

impl Robot {
    /// The Jacobian in the world frame (the base frame of the cell): column i is
    /// `[z_i × (p_tcp − o_i); z_i]` with `z_i` joint i's axis and `o_i` a point on it.
    /// Allocation-free.
    pub fn jacobian(&self, q: &JointVector) -> Matrix6<f64> {
        let mut axes = [(Vector3::zeros(), Vector3::zeros()); DOF];
        let flange = self.chain.walk(&self.mounting.base, q, |k, axis, _| axes[k] = (axis.z, axis.p));
        let tcp = flange.transform_point(&self.mounting.tool.position_mm);
        let mut j = Matrix6::zeros();
        for (k, (z, o)) in axes.iter().enumerate() {
            j.fixed_view_mut::<3, 1>(0, k).copy_from(&z.cross(&(tcp - o)));
            j.fixed_view_mut::<3, 1>(3, k).copy_from(z);
        }
        j
    }

    /// The Jacobian in the tool frame. For a standard DH chain by Paul's method (Annex II,
    /// eq. II.20): with `U_i = A_i·…·A_6·tool`, column i is
    /// `[p_x n_y − p_y n_x, p_x s_y − p_y s_x, p_x a_y − p_y a_x, n_z, s_z, a_z]` of `U_i`;
    /// for other chains, the world Jacobian turned into the tool frame.
    pub fn jacobian_tool(&self, q: &JointVector) -> Matrix6<f64> {
        let Chain::Dh { convention: Convention::Standard, rows } = &self.chain else {
            return twist_to_frame(&self.tcp_pose(q).rotation) * self.jacobian(q);
        };
        let mut u = self.mounting.tool;
        let mut j = Matrix6::zeros();
        for k in (0..DOF).rev() {
            u = dh_transform(&rows[k], q[k]).compose(&u);
            let (r, p) = (&u.rotation, &u.position_mm);
            for c in 0..3 {
                // c = 0, 1, 2 picks n, s, a.
                j[(c, k)] = p.x * r[(1, c)] - p.y * r[(0, c)];
                j[(c + 3, k)] = r[(2, c)];
            }
        }
        j
    }
}

/// `[Rᵀ 0; 0 Rᵀ]`: turns a world-frame twist into the frame whose rotation is `R`.
pub fn twist_to_frame(rotation: &Matrix3<f64>) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    let rt = rotation.transpose();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&rt);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&rt);
    m
}

/// Small-rotation error vector from `current` to `target`, in the parent frame:
/// `½ (n × n* + s × s* + a × a*)` (Luh–Walker–Paul). Its norm is sin of the rotation angle
/// for proper rotations; it also works for the thesis's non-orthonormal interpolated targets.
pub fn rotation_error(current: &Matrix3<f64>, target: &Matrix3<f64>) -> Vector3<f64> {
    0.5 * (0..3).fold(Vector3::zeros(), |acc, c| acc + current.column(c).cross(&target.column(c)))
}

/// Angle (rad) between two orientations: `atan2(|δ|, (tr(RᵀR*) − 1)/2)`, exact for proper
/// rotations over the whole range 0…π.
pub fn rotation_angle(current: &Matrix3<f64>, target: &Matrix3<f64>) -> f64 {
    let delta = rotation_error(current, target);
    let cos = ((current.transpose() * target).trace() - 1.0) / 2.0;
    delta.norm().atan2(cos)
}

/// Position (mm) and orientation (rad) distance between two poses.
pub fn pose_error(current: &Pose, target: &Pose) -> (f64, f64) {
    ((target.position_mm - current.position_mm).norm(), rotation_angle(&current.rotation, &target.rotation))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_q(robot: &Robot, rng: &mut ChaCha8Rng) -> JointVector {
        std::array::from_fn(|i| rng.random_range(robot.joints()[i].min_rad..=robot.joints()[i].max_rad))
    }

    /// The robots the tests below run on: the built-in ones, the Manutec's table read in
    /// Craig's convention (a different arm, but a valid one), the random modified-DH arm and
    /// two general chains from URDF (a KUKA, and the random arm with unaligned axes).
    fn robots_under_test() -> Vec<Robot> {
        let mut robots: Vec<Robot> = Robot::builtin_names().map(|n| Robot::builtin(n).unwrap()).collect();
        let mut craig = Robot::builtin("manutec-r3").unwrap();
        let rows = *craig.chain().dh_rows().unwrap();
        craig.chain = Chain::Dh { convention: Convention::Modified, rows };
        craig.refresh_caches();
        craig.name = "manutec-r3 read as modified DH".into();
        robots.push(craig);
        for file in ["random-mdh.toml", "urdf/kr16_2.urdf", "urdf/random-6r.urdf"] {
            robots.push(Robot::load(&format!("../../examples/robots/{file}")).unwrap());
        }
        robots
    }

    /// Central differences of the TCP pose against the Jacobian's columns.
    #[test]
    fn jacobian_matches_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for robot in robots_under_test() {
            let name = robot.name().to_string();
            let robot = robot.with_mounting(crate::Mounting {
                tool: Pose::from_xyz_rpy(10.0, 20.0, 150.0, 5.0, 10.0, 15.0),
                base: Pose::from_xyz_rpy(0.0, 0.0, 100.0, 0.0, 0.0, 30.0),
            });
            for _ in 0..200 {
                let q = random_q(&robot, &mut rng);
                let j = robot.jacobian(&q);
                let h = 1e-6;
                for k in 0..DOF {
                    let (mut qp, mut qm) = (q, q);
                    qp[k] += h;
                    qm[k] -= h;
                    let (tp, tm) = (robot.tcp_pose(&qp), robot.tcp_pose(&qm));
                    let v = (tp.position_mm - tm.position_mm) / (2.0 * h);
                    let w = rotation_error(&tm.rotation, &tp.rotation) / (2.0 * h);
                    for r in 0..3 {
                        assert!((j[(r, k)] - v[r]).abs() < 1e-4, "{name} v[{r}] col {k}");
                        assert!((j[(r + 3, k)] - w[r]).abs() < 1e-7, "{name} w[{r}] col {k}");
                    }
                }
            }
        }
    }

    #[test]
    fn paul_tool_frame_jacobian_is_the_world_one_rotated() {
        let mut rng = ChaCha8Rng::seed_from_u64(8);
        for robot in robots_under_test() {
            let name = robot.name().to_string();
            let robot = robot.with_mounting(crate::Mounting {
                tool: Pose::from_xyz_rpy(0.0, 30.0, 120.0, 0.0, 20.0, 0.0),
                base: Pose::IDENTITY,
            });
            for _ in 0..200 {
                let q = random_q(&robot, &mut rng);
                let world = robot.jacobian(&q);
                let tool = robot.jacobian_tool(&q);
                let expected = twist_to_frame(&robot.tcp_pose(&q).rotation) * world;
                assert!((tool - expected).abs().max() < 1e-9, "{name}");
            }
        }
    }

    #[test]
    fn rotation_angle_covers_half_turns() {
        let a = Pose::IDENTITY.rotation;
        for deg in [0.0, 1e-3, 45.0, 120.0, 179.9, 180.0] {
            let b = Pose::from_xyz_rpy(0.0, 0.0, 0.0, 0.0, 0.0, deg).rotation;
            assert!((rotation_angle(&a, &b).to_degrees() - deg).abs() < 1e-6, "{deg}");
        }
    }
}
