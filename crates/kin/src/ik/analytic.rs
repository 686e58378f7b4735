//! Closed-form inverse kinematics for arms with a spherical wrist whose DH table has the
//! Manutec R3's pattern (§4.4.1): `α = (−90, 0, 90, −90, 90, ·)`, `a1 = a3 = a4 = a5 = a6 = 0`,
//! `d2 = d3 = d5 = 0`. Up to eight configurations (shoulder × elbow × wrist), and every
//! 2π-equivalent of them that the joint limits allow.

use std::f64::consts::PI;

use nalgebra::Matrix3;

use crate::chain::Convention;
use crate::{DOF, JointVector, KinError, NoClosedForm, Pose, Robot};

/// Which side of joint 1's axis the wrist centre is on, along the arm's own x direction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shoulder {
    /// θ1 points the arm towards the wrist centre.
    Front,
    /// θ1 points away from it; the arm reaches back over itself.
    Back,
}

/// The elbow branch: `Up` is θ3 = asin(s3) (cos θ3 ≥ 0, the forearm folded the way it is at
/// q = 0), `Down` is θ3 = π − asin(s3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Elbow {
    Up,
    Down,
}

/// The wrist branch: `NoFlip` has θ5 ≥ 0, `Flip` has θ5 < 0 (θ4 and θ6 turned by half a turn).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Wrist {
    NoFlip,
    Flip,
}

/// The configuration label of a closed-form solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Configuration {
    pub shoulder: Shoulder,
    pub elbow: Elbow,
    pub wrist: Wrist,
}

/// One closed-form solution: joints (rad) within limits, and its configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalyticSolution {
    pub q: JointVector,
    pub configuration: Configuration,
}

/// The four lengths of the spherical-wrist arm, mm.
#[derive(Debug, Clone, Copy)]
struct WristArm {
    d1: f64,
    a2: f64,
    d4: f64,
    d6: f64,
}

/// Rotation part of `A_i` from the sine and cosine of its DH angle (offset included).
fn dh_rotation_sc(robot: &Robot, i: usize, st: f64, ct: f64) -> Matrix3<f64> {
    let (sa, ca) = robot.chain.rows[i].sin_cos_alpha();
    Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca)
}

impl Robot {
    fn wrist_arm(&self) -> Result<WristArm, KinError> {
        const ALPHA_DEG: [f64; 5] = [-90.0, 0.0, 90.0, -90.0, 90.0];
        let reject = |reason| KinError::NoAnalyticSolution { robot: self.name.clone(), reason };
        if self.chain.convention != Convention::Standard {
            return Err(reject(NoClosedForm::Convention));
        }
        let rows = &self.chain.rows;
        for (i, want) in ALPHA_DEG.iter().enumerate() {
            let got = rows[i].alpha_rad().to_degrees();
            if (got - want).abs() > 1e-9 {
                return Err(reject(NoClosedForm::Twist { joint: i + 1, alpha_deg: got, needed_deg: *want }));
            }
        }
        for i in [0, 2, 3, 4, 5] {
            if rows[i].a_mm() != 0.0 {
                return Err(reject(NoClosedForm::LinkOffset { joint: i + 1, a_mm: rows[i].a_mm() }));
            }
        }
        for i in [1, 2, 4] {
            if rows[i].d_mm() != 0.0 {
                return Err(reject(NoClosedForm::JointOffset { joint: i + 1, d_mm: rows[i].d_mm() }));
            }
        }
        let arm = WristArm { d1: rows[0].d_mm(), a2: rows[1].a_mm(), d4: rows[3].d_mm(), d6: rows[5].d_mm() };
        if arm.a2 == 0.0 || arm.d4 == 0.0 {
            return Err(reject(NoClosedForm::ZeroLink));
        }
        Ok(arm)
    }

    /// Every closed-form solution for the TCP `target` (world frame) within the joint limits,
    /// including the 2π-equivalents that joints with more than a full turn of range allow.
    /// At the wrist singularity (θ5 = 0) only θ4 + θ6 is defined: θ4 is then kept at
    /// `wrist_hint` (rad, DH angle) and θ6 takes the rest.
    pub fn ik_analytic(&self, target: &Pose, wrist_hint: f64) -> Result<Vec<AnalyticSolution>, KinError> {
        if !target.is_finite() {
            return Err(KinError::NotAPose { problem: crate::PoseProblem::NotFinite });
        }
        let arm = self.wrist_arm()?;
        let mounting = &self.mounting;
        let flange = mounting.base.inverse().compose(target).compose(&mounting.tool.inverse());
        let r06 = flange.rotation;
        let pw = flange.position_mm - arm.d6 * r06.column(2);
        let rho = (pw.x * pw.x + pw.y * pw.y).sqrt();
        let h = pw.z - arm.d1;
        let reach = (rho * rho + h * h).sqrt();
        let (outer, inner) = (arm.a2 + arm.d4, (arm.a2 - arm.d4).abs());
        if reach > outer + 1e-9 || reach < inner - 1e-9 {
            let distance_mm = if reach > outer { reach - outer } else { inner - reach };
            return Err(KinError::OutOfReach { distance_mm });
        }
        let s3 = ((reach * reach - arm.a2 * arm.a2 - arm.d4 * arm.d4) / (2.0 * arm.a2 * arm.d4)).clamp(-1.0, 1.0);
        // Sines and cosines of θ1…θ3 come from the same geometry as the angles, so R03 needs
        // no trigonometric call: θ1 = atan2(y, x) has (sin, cos) = (y, x)/ρ, and so on.
        let (theta1_front, s1, c1) =
            if rho > 1e-9 { (pw.y.atan2(pw.x), pw.y / rho, pw.x / rho) } else { (0.0, 0.0, 1.0) };
        let c3_up = (1.0 - s3 * s3).max(0.0).sqrt();
        let asin_s3 = s3.asin();
        let offsets: [f64; DOF] = std::array::from_fn(|i| self.chain.rows[i].theta_offset_rad());

        let mut out = Vec::with_capacity(16);
        let mut outside = 0;
        for (shoulder, theta1, (s1, c1), r) in
            [(Shoulder::Front, theta1_front, (s1, c1), rho), (Shoulder::Back, theta1_front + PI, (-s1, -c1), -rho)]
        {
            for (elbow, theta3, c3) in [(Elbow::Up, asin_s3, c3_up), (Elbow::Down, PI - asin_s3, -c3_up)] {
                let (k1, k2) = (arm.a2 + arm.d4 * s3, arm.d4 * c3);
                let (y2, x2) = (k2 * r - k1 * h, k1 * r + k2 * h);
                let theta2 = y2.atan2(x2);
                let n2 = (x2 * x2 + y2 * y2).sqrt();
                let (s2, c2) = if n2 > 0.0 { (y2 / n2, x2 / n2) } else { (0.0, 1.0) };
                let r03 =
                    dh_rotation_sc(self, 0, s1, c1) * dh_rotation_sc(self, 1, s2, c2) * dh_rotation_sc(self, 2, s3, c3);
                let m = r03.transpose() * r06;
                for (wrist, [t4, t5, t6]) in wrist_angles(&m, wrist_hint + offsets[3]) {
                    let dh_angles = [theta1, theta2, theta3, t4, t5, t6];
                    let q: JointVector = std::array::from_fn(|i| wrap(dh_angles[i] - offsets[i]));
                    let configuration = Configuration { shoulder, elbow, wrist };
                    let before = out.len();
                    self.push_equivalents(q, configuration, &mut out);
                    if out.len() == before {
                        outside += 1;
                    }
                }
            }
        }
        if out.is_empty() {
            return Err(KinError::NoSolutionWithinLimits { outside });
        }
        Ok(out)
    }

    /// The closed-form solution nearest `seed` (largest joint difference, then sum of squares).
    pub fn ik_analytic_nearest(&self, target: &Pose, seed: &JointVector) -> Result<AnalyticSolution, KinError> {
        let hint = seed[3] + self.chain.rows[3].theta_offset_rad();
        let solutions = self.ik_analytic(target, hint)?;
        let distance = |s: &AnalyticSolution| {
            let d = s.q.iter().zip(seed).map(|(a, b)| (a - b).abs());
            (d.clone().fold(0.0, f64::max), d.map(|v| v * v).sum::<f64>())
        };
        solutions
            .into_iter()
            .min_by(|a, b| distance(a).partial_cmp(&distance(b)).unwrap_or(std::cmp::Ordering::Equal))
            .ok_or(KinError::NoSolutionWithinLimits { outside: 0 })
    }

    /// Pushes `q` and every variant with joints shifted by ±2π that lies within the limits.
    fn push_equivalents(&self, q: JointVector, configuration: Configuration, out: &mut Vec<AnalyticSolution>) {
        let mut choices = [[0.0f64; 3]; DOF];
        let mut counts = [0usize; DOF];
        for i in 0..DOF {
            for shift in [0.0, 2.0 * PI, -2.0 * PI] {
                let v = q[i] + shift;
                if self.joints[i].within_limits(v) {
                    choices[i][counts[i]] = v;
                    counts[i] += 1;
                }
            }
            if counts[i] == 0 {
                return;
            }
        }
        let total: usize = counts.iter().product();
        for mut n in 0..total {
            let q = std::array::from_fn(|i| {
                let v = choices[i][n % counts[i]];
                n /= counts[i];
                v
            });
            out.push(AnalyticSolution { q, configuration });
        }
    }
}

/// θ4, θ5, θ6 (DH angles) of `R36 = R03ᵀ R06` for both wrist branches. With
/// `α4 = −90°, α5 = 90°`: third column `(c4 s5, s4 s5, c5)`, third row `(−s5 c6, s5 s6, c5)`.
fn wrist_angles(m: &Matrix3<f64>, theta4_hint: f64) -> [(Wrist, [f64; 3]); 2] {
    let s5 = (m[(0, 2)] * m[(0, 2)] + m[(1, 2)] * m[(1, 2)]).sqrt();
    let c5 = m[(2, 2)];
    let (t4, t5, t6) = if s5 > 1e-10 {
        (m[(1, 2)].atan2(m[(0, 2)]), s5.atan2(c5), m[(2, 1)].atan2(-m[(2, 0)]))
    } else if c5 > 0.0 {
        // R36 = rotz(θ4 + θ6).
        let sum = m[(1, 0)].atan2(m[(0, 0)]);
        (theta4_hint, 0.0, sum - theta4_hint)
    } else {
        // θ5 = π: θ4 − θ6 = atan2(−m21, −m11).
        let diff = (-m[(1, 0)]).atan2(-m[(0, 0)]);
        (theta4_hint, PI, theta4_hint - diff)
    };
    [(Wrist::NoFlip, [t4, t5, t6]), (Wrist::Flip, [t4 + PI, -t5, t6 + PI])]
}

/// Wraps an angle into (−π, π].
fn wrap(a: f64) -> f64 {
    // The angles here come from atan2/asin plus at most a few half turns: a loop of whole
    // turns is exact where `rem_euclid` (an fmod call) costs ~10 ns each.
    if !a.is_finite() {
        return a;
    }
    let mut w = a;
    if w.abs() > 8.0 * PI {
        w = (w + PI).rem_euclid(2.0 * PI) - PI;
    }
    while w > PI {
        w -= 2.0 * PI;
    }
    while w <= -PI {
        w += 2.0 * PI;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jacobian::pose_error;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_q(robot: &Robot, rng: &mut ChaCha8Rng) -> JointVector {
        std::array::from_fn(|i| rng.random_range(robot.joints()[i].min_rad..=robot.joints()[i].max_rad))
    }

    #[test]
    fn every_solution_reaches_the_pose_and_one_is_the_original() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..2000 {
            let q = random_q(&robot, &mut rng);
            let target = robot.tcp_pose(&q);
            let solutions = robot.ik_analytic(&target, q[3]).unwrap();
            for s in &solutions {
                let (ep, eo) = pose_error(&robot.tcp_pose(&s.q), &target);
                assert!(ep < 1e-6 && eo < 1e-8, "{q:?} -> {s:?}: {ep} mm {eo} rad");
                assert!(robot.check_limits(&s.q).is_ok());
            }
            let nearest = robot.ik_analytic_nearest(&target, &q).unwrap();
            let d = nearest.q.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(d < 1e-6, "{q:?} nearest {nearest:?}");
        }
    }

    #[test]
    fn a_general_pose_has_eight_configurations() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let target = Pose::from_xyz_rpy(600.0, 200.0, 900.0, 10.0, 30.0, 40.0);
        let mut robot_free = robot.clone();
        for i in 0..DOF {
            robot_free.set_joint_limits(i, -PI, PI).unwrap();
        }
        let solutions = robot_free.ik_analytic(&target, 0.0).unwrap();
        let labels: std::collections::HashSet<_> = solutions.iter().map(|s| s.configuration).collect();
        assert_eq!(labels.len(), 8);
    }

    #[test]
    fn wrist_singularity_keeps_the_hint() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let target = robot.tcp_pose(&[0.0; 6]);
        let s = robot.ik_analytic_nearest(&target, &[0.0; 6]).unwrap();
        assert!(s.q.iter().all(|v| v.abs() < 1e-9), "{s:?}");
    }

    #[test]
    fn out_of_reach_says_how_far() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let e = robot.ik_analytic(&Pose::from_xyz_rpy(3000.0, 0.0, 665.0, 0.0, 90.0, 0.0), 0.0).unwrap_err();
        let KinError::OutOfReach { distance_mm } = e else { panic!("{e:?}") };
        assert!((distance_mm - (3000.0 - 100.0 - 1230.0)).abs() < 1e-6, "{distance_mm}");
    }

    #[test]
    fn kraft_is_refused_with_the_reason() {
        let robot = Robot::builtin("kraft").unwrap();
        let e = robot.ik_analytic(&robot.tcp_pose(&robot.home()), 0.0).unwrap_err().to_string();
        assert!(e.contains("kraft") && e.contains("numeric"), "{e}");
    }

    #[test]
    fn wrap_keeps_angles_in_half_open_range() {
        for a in [-3.0 * PI, -PI, 0.0, PI, 3.0 * PI, 7.0] {
            let w = wrap(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(((w - a) / (2.0 * PI)).fract().abs() < 1e-12 || ((w - a) / (2.0 * PI)).fract().abs() > 1.0 - 1e-12);
        }
    }
}
