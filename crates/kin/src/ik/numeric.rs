//! The "recursive method" (§4.4.2, Fig. 4.13): from the current joints repeat
//! `Δx = x* − f(θ)`, `Δθ = J⁺ Δx`, `θ ← θ + Δθ` until both errors are within tolerance or the
//! iteration budget is spent.

use nalgebra::{Vector3, Vector6};

use crate::jacobian::{pose_error, rotation_error};
use crate::pinv::{damped_least_squares, greville};
use crate::{DOF, JointVector, KinError, Pose, Robot};

/// Which inverse of the Jacobian makes the step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Inverse {
    /// Greville's minimum-norm pseudoinverse (Annex III), as the thesis does.
    Greville,
    /// SVD damped least squares with damping `lambda` (mm).
    Damped { lambda: f64 },
}

/// What happens when a step would carry a joint past its limit.
///
/// With either holding policy, a joint that sits at a limit and that the step would push
/// further out is taken out of the step: the other joints' step is solved again without it,
/// so they do not count on a motion that cannot happen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LimitPolicy {
    /// Hold the joint at the limit (the thesis's behaviour, §5.1). Use this when every
    /// iteration is a trajectory point ([`IkOptions::record_iterations`]).
    Hold,
    /// First try the same angle a whole turn away (the same pose, for joints with more than
    /// 360° of travel such as the Manutec's 1, 4 and 6); hold the joint only if that is outside
    /// its limits too. For point-to-point solves: between two iterations the joint jumps by
    /// 360°, so this is not for trajectories.
    HoldOrTurn,
    /// Let joints pass their limits (for analysis only).
    Ignore,
}

/// Options of the numeric inverse kinematics.
///
/// The defaults are for a single solve, which should land as close as the arithmetic
/// allows; the planner uses the thesis's looser tolerances ([`IkOptions::thesis`]), since
/// each of its iterations is a trajectory point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IkOptions {
    /// Position tolerance, mm. Default 1e-6 (the thesis's planner: 0.5, §5.1.3).
    pub position_tolerance_mm: f64,
    /// Orientation tolerance, deg. Default 1e-6 (the thesis's planner: 0.1).
    pub orientation_tolerance_deg: f64,
    /// Iteration budget. Default 100.
    pub max_iterations: usize,
    /// Default [`Inverse::Greville`].
    pub inverse: Inverse,
    /// Default [`LimitPolicy::HoldOrTurn`].
    pub limits: LimitPolicy,
    /// Largest change of any joint in one iteration, deg; a larger step is scaled down as a
    /// whole, keeping its direction. Default `Some(35.0)`: near a singularity the full
    /// Newton step is huge and throws the joints against their limits. `None` is the thesis's
    /// unlimited step (needed to land on the thesis's wrist branch when a path starts at the
    /// Manutec's wrist singularity, Table 5.3 sim 10).
    pub max_step_deg: Option<f64>,
    /// Keep the joints after every iteration in [`IkSolution::iterations_q`]. Default false.
    pub record_iterations: bool,
    /// When a solve ends without converging (a joint held at a limit, a wrong basin), try
    /// again up to this many times, keeping the best attempt: first from the seed with steps
    /// of at most [`RESTART_STEP_DEG`], then from the seed moved by 0.1 to 0.4 rad per joint
    /// in fixed sign patterns (clamped into the limits). Default 7, which takes every arm of
    /// `tests/ik_success.rs` from ≤ 99.1 % to ≥ 99.9 % of seeds within 20°. Must be 0 when
    /// iterations are recorded: a restart would make the recorded path jump.
    pub restarts: usize,
}

/// Largest joint step of the first restart, deg.
pub const RESTART_STEP_DEG: f64 = 10.0;

/// Most restarts a solve may make.
pub const MAX_RESTARTS: usize = 64;

/// The sign patterns of the moved seeds (bit i set: joint i moves up).
const RESTART_PATTERNS: [u32; 12] = [
    0b101010, 0b010101, 0b110011, 0b001100, 0b111000, 0b000111, 0b100100, 0b011011, 0b110110, 0b001001, 0b101101,
    0b010010,
];

/// Most iterations one solve may take: a guard against a typo that would run for hours (the
/// task files' `max_iterations` share it).
pub const MAX_ITERATIONS: usize = 100_000;

impl IkOptions {
    /// Checks every field: positive finite tolerances, 1 … [`MAX_ITERATIONS`] iterations, a
    /// positive step cap and a non-negative finite damping.
    pub fn validate(&self) -> Result<(), KinError> {
        let bad = |option, problem: &str| Err(KinError::BadOption { option, problem: problem.to_string() });
        if !(self.position_tolerance_mm.is_finite() && self.position_tolerance_mm > 0.0) {
            return bad("position tolerance", "must be a positive number of mm");
        }
        if !(self.orientation_tolerance_deg.is_finite() && self.orientation_tolerance_deg > 0.0) {
            return bad("orientation tolerance", "must be a positive number of degrees");
        }
        if !(1..=MAX_ITERATIONS).contains(&self.max_iterations) {
            return bad("max iterations", &format!("must be from 1 to {MAX_ITERATIONS}"));
        }
        if self.max_step_deg.is_some_and(|s| s.is_nan() || s <= 0.0) {
            return bad("max step", "must be a positive number of degrees (or none)");
        }
        if let Inverse::Damped { lambda } = self.inverse
            && !(lambda.is_finite() && lambda >= 0.0)
        {
            return bad("damping", "must be a non-negative number of mm");
        }
        if self.restarts > MAX_RESTARTS {
            return bad("restarts", &format!("must be from 0 to {MAX_RESTARTS}"));
        }
        if self.restarts > 0 && self.record_iterations {
            return bad("restarts", "must be 0 when iterations are recorded (the recorded path would jump)");
        }
        Ok(())
    }
}

impl IkOptions {
    /// The thesis's tolerances (0.5 mm, 0.1°, §5.1.3), the rest default.
    pub fn thesis() -> Self {
        Self { position_tolerance_mm: 0.5, orientation_tolerance_deg: 0.1, ..Self::default() }
    }

    /// The options of restart `r` (0-based) and its starting joints, from the first solve's
    /// `seed`.
    fn restart(&self, robot: &Robot, seed: &JointVector, r: usize) -> (IkOptions, JointVector) {
        if r == 0 {
            let step = self.max_step_deg.map_or(RESTART_STEP_DEG, |s| s.min(RESTART_STEP_DEG));
            return (IkOptions { max_step_deg: Some(step), ..*self }, *seed);
        }
        let moved = (r - 1) as f64 / self.restarts.saturating_sub(1).max(1) as f64;
        let amplitude = 0.1 + 0.3 * moved;
        let pattern = RESTART_PATTERNS[(r - 1) % RESTART_PATTERNS.len()];
        let mut start: JointVector =
            std::array::from_fn(|i| seed[i] + if pattern >> i & 1 == 1 { amplitude } else { -amplitude });
        robot.clamp_to_limits(&mut start);
        (*self, start)
    }
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            position_tolerance_mm: 1e-6,
            orientation_tolerance_deg: 1e-6,
            max_iterations: 100,
            inverse: Inverse::Greville,
            limits: LimitPolicy::HoldOrTurn,
            max_step_deg: Some(35.0),
            record_iterations: false,
            restarts: 7,
        }
    }
}

/// The outcome of a numeric solve. Not converging is a status, not an error: the best
/// attempt and its distance from the target are kept (see [`IkSolution::into_result`]).
#[derive(Debug, Clone, PartialEq)]
pub struct IkSolution {
    /// Final joints, rad.
    pub q: JointVector,
    pub converged: bool,
    /// Iterations run, over every attempt (0 when the start already was within tolerance).
    pub iterations: usize,
    pub position_error_mm: f64,
    pub orientation_error_deg: f64,
    /// Joints that were held at a limit during the solve.
    pub limited: [bool; DOF],
    /// Joints after each iteration, when requested.
    pub iterations_q: Vec<JointVector>,
}

impl IkSolution {
    /// The solution if it converged, else [`KinError::Unreachable`] with the distances.
    pub fn into_result(self) -> Result<IkSolution, KinError> {
        if self.converged {
            Ok(self)
        } else {
            Err(KinError::Unreachable {
                iterations: self.iterations,
                position_error_mm: self.position_error_mm,
                orientation_error_deg: self.orientation_error_deg,
            })
        }
    }
}

impl Robot {
    /// Numeric inverse kinematics of the TCP from `seed` (rad) towards `target` (world frame).
    ///
    /// The step works in the world frame with the TCP as reference point: `Δx = [p* − p; ω]`
    /// with `ω` the rotation vector from the current to the target orientation, so a
    /// minimum-norm inverse is independent of how the world is rotated. Errors only for
    /// non-finite input.
    pub fn ik_numeric(&self, target: &Pose, seed: &JointVector, options: &IkOptions) -> Result<IkSolution, KinError> {
        options.validate()?;
        if !target.is_finite() {
            return Err(KinError::NotAPose { problem: crate::PoseProblem::NotFinite });
        }
        if let Some(i) = seed.iter().position(|v| !v.is_finite()) {
            return Err(KinError::JointNotFinite { joint: i + 1, value: seed[i] });
        }
        let mut best = self.ik_attempt(target, seed, options);
        let mut iterations = best.iterations;
        for r in 0..options.restarts {
            if best.converged {
                break;
            }
            let (again, start) = options.restart(self, seed, r);
            let next = self.ik_attempt(target, &start, &again);
            iterations += next.iterations;
            let worse = |s: &IkSolution| s.position_error_mm + s.orientation_error_deg;
            if next.converged || worse(&next) < worse(&best) {
                best = next;
            }
        }
        best.iterations = iterations;
        Ok(best)
    }

    /// One solve of [`Robot::ik_numeric`], from `seed`, with valid input.
    fn ik_attempt(&self, target: &Pose, seed: &JointVector, options: &IkOptions) -> IkSolution {
        let tol_rot = options.orientation_tolerance_deg.to_radians();
        let max_step = options.max_step_deg.map(f64::to_radians);
        let mut q = *seed;
        let mut limited = [false; DOF];
        let mut iterations_q = Vec::new();
        let mut pose = self.tcp_pose(&q);
        let (mut e_pos, mut e_rot) = pose_error(&pose, target);
        let mut iterations = 0;
        while (e_pos > options.position_tolerance_mm || e_rot > tol_rot) && iterations < options.max_iterations {
            let dx = twist_error(&pose, target, e_rot);
            let mut j = self.jacobian(&q);
            let mut dq = step(&j, &dx, options.inverse);
            if options.limits != LimitPolicy::Ignore {
                // Joints held at a limit that the step pushes further out: drop their columns
                // and solve again for the others, until no more joints drop out.
                for _ in 0..DOF {
                    let mut dropped = false;
                    for (i, joint) in self.joints().iter().enumerate() {
                        let at_max = q[i] >= joint.max_rad && dq[i] > 0.0;
                        let at_min = q[i] <= joint.min_rad && dq[i] < 0.0;
                        let turns =
                            options.limits == LimitPolicy::HoldOrTurn && whole_turn_into(joint, q[i] + dq[i]).is_some();
                        if (at_max || at_min) && !turns && j.column(i).iter().any(|&v| v != 0.0) {
                            j.column_mut(i).fill(0.0);
                            limited[i] = true;
                            dropped = true;
                        }
                    }
                    if !dropped {
                        break;
                    }
                    dq = step(&j, &dx, options.inverse);
                }
            }
            if let Some(limit) = max_step {
                let largest = dq.amax();
                if largest > limit {
                    dq *= limit / largest;
                }
            }
            for (qi, d) in q.iter_mut().zip(dq.iter()) {
                *qi += d;
            }
            if options.limits == LimitPolicy::HoldOrTurn {
                for (qi, joint) in q.iter_mut().zip(self.joints()) {
                    if !joint.within_limits(*qi) {
                        *qi = whole_turn_into(joint, *qi).unwrap_or(*qi);
                    }
                }
            }
            if options.limits != LimitPolicy::Ignore {
                for (l, c) in limited.iter_mut().zip(self.clamp_to_limits(&mut q)) {
                    *l |= c;
                }
            }
            iterations += 1;
            if options.record_iterations {
                iterations_q.push(q);
            }
            pose = self.tcp_pose(&q);
            (e_pos, e_rot) = pose_error(&pose, target);
        }
        IkSolution {
            q,
            converged: e_pos <= options.position_tolerance_mm && e_rot <= tol_rot,
            iterations,
            position_error_mm: e_pos,
            orientation_error_deg: e_rot.to_degrees(),
            limited,
            iterations_q,
        }
    }
}

/// `J⁺ Δx` with the chosen inverse.
fn step(j: &nalgebra::Matrix6<f64>, dx: &Vector6<f64>, inverse: Inverse) -> Vector6<f64> {
    let pinv = match inverse {
        Inverse::Greville => greville(j),
        // An SVD that does not converge within its bound falls back to Greville's method.
        Inverse::Damped { lambda } => damped_least_squares(j, lambda).unwrap_or_else(|| greville(j)),
    };
    pinv * dx
}

/// `q_rad` moved by a whole turn into the joint's limits, if one turn does it.
fn whole_turn_into(joint: &crate::Joint, q_rad: f64) -> Option<f64> {
    let tau = std::f64::consts::TAU;
    [q_rad - tau, q_rad + tau].into_iter().find(|&v| joint.within_limits(v))
}

/// `[p* − p; ω]` with `ω` along the small-rotation error vector and as long as the angle.
fn twist_error(current: &Pose, target: &Pose, angle: f64) -> Vector6<f64> {
    let dp = target.position_mm - current.position_mm;
    let delta = rotation_error(&current.rotation, &target.rotation);
    let n = delta.norm();
    let omega = if n > 1e-12 {
        delta * (angle / n)
    } else if angle > 1.0 {
        half_turn_axis(&(target.rotation * current.rotation.transpose())) * angle
    } else {
        delta
    };
    Vector6::new(dp.x, dp.y, dp.z, omega.x, omega.y, omega.z)
}

/// Axis of a rotation by π: the column of `(R + I)/2` with the largest norm.
fn half_turn_axis(r: &nalgebra::Matrix3<f64>) -> Vector3<f64> {
    let s = (r + nalgebra::Matrix3::identity()) / 2.0;
    let k = (0..3).max_by(|&a, &b| s.column(a).norm().total_cmp(&s.column(b).norm())).unwrap_or(0);
    s.column(k).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn reaches_a_target_from_a_nearby_seed() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let goal = [0.3, 0.2, 0.4, 0.5, -0.6, 0.7];
        let target = robot.tcp_pose(&goal);
        let seed = goal.map(|v| v + 0.2);
        let sol = robot.ik_numeric(&target, &seed, &IkOptions::default()).unwrap();
        assert!(sol.converged, "{sol:?}");
        assert!(sol.position_error_mm <= 1e-6 && sol.orientation_error_deg <= 1e-6);
    }

    #[test]
    fn records_every_iteration() {
        let robot = Robot::builtin("kraft").unwrap();
        let goal = robot.home().map(|v| v + 0.1);
        let target = robot.tcp_pose(&goal);
        let options = IkOptions { record_iterations: true, restarts: 0, ..IkOptions::default() };
        let sol = robot.ik_numeric(&target, &robot.home(), &options).unwrap();
        assert!(sol.converged);
        assert_eq!(sol.iterations_q.len(), sol.iterations);
        assert_eq!(sol.iterations_q.last(), Some(&sol.q));
    }

    #[test]
    fn unreachable_pose_reports_the_distance() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let target = Pose::from_xyz_rpy(5000.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        let sol = robot.ik_numeric(&target, &[0.0; 6], &IkOptions::default()).unwrap();
        assert!(!sol.converged);
        let e = sol.into_result().unwrap_err();
        let KinError::Unreachable { position_error_mm, .. } = e else { panic!("{e:?}") };
        assert!(position_error_mm > 3000.0);
    }

    #[test]
    fn held_joints_stay_in_limits() {
        let robot = Robot::builtin("kraft").unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..100 {
            let target = Pose::from_xyz_rpy(
                rng.random_range(-900.0..900.0),
                rng.random_range(-900.0..900.0),
                rng.random_range(-500.0..1200.0),
                0.0,
                0.0,
                0.0,
            );
            let sol = robot.ik_numeric(&target, &robot.home(), &IkOptions::default()).unwrap();
            assert!(robot.check_limits(&sol.q).is_ok());
        }
    }

    #[test]
    fn nan_target_is_an_error() {
        let robot = Robot::builtin("kraft").unwrap();
        let target = Pose::from_xyz_rpy(f64::NAN, 0.0, 0.0, 0.0, 0.0, 0.0);
        assert!(robot.ik_numeric(&target, &robot.home(), &IkOptions::default()).is_err());
    }

    #[test]
    fn options_are_validated() {
        let robot = Robot::builtin("kraft").unwrap();
        let target = robot.tcp_pose(&robot.home());
        for options in [
            IkOptions { max_iterations: 1_000_000_000, ..IkOptions::default() },
            IkOptions { position_tolerance_mm: -1.0, ..IkOptions::default() },
            IkOptions { max_step_deg: Some(f64::NAN), ..IkOptions::default() },
            IkOptions { inverse: Inverse::Damped { lambda: f64::INFINITY }, ..IkOptions::default() },
            IkOptions { record_iterations: true, ..IkOptions::default() },
            IkOptions { restarts: MAX_RESTARTS + 1, ..IkOptions::default() },
        ] {
            let e = robot.ik_numeric(&target, &robot.home(), &options).unwrap_err();
            assert!(matches!(e, KinError::BadOption { .. }), "{e:?}");
        }
    }
}
