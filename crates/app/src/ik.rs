//! Inverse kinematics by method: the closed form where the robot has one, the thesis's
//! recursive method elsewhere.

use serde::{Deserialize, Serialize};
use trajeto_kin::{AnalyticSolution, IkOptions, JointVector, KinError, Pose, Robot, pose_error};

/// Which inverse kinematics answers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum IkMethod {
    /// The closed form when the robot has one (the solution nearest the seed), else numeric.
    #[default]
    Auto,
    /// The thesis's recursive method from the seed.
    Numeric,
    /// The closed form (spherical wrist only).
    Analytic,
}

/// An answer to one target.
#[derive(Debug, Clone, PartialEq)]
pub enum IkAnswer {
    /// One configuration, with how far it is from the target (0 iterations for the closed
    /// form).
    One { q: JointVector, position_error_mm: f64, orientation_error_deg: f64, iterations: usize },
    /// Every closed-form configuration within the limits.
    All(Vec<AnalyticSolution>),
}

/// The joints that put `robot`'s tool centre point at `target`, from `seed`, by `method`;
/// with `all`, every closed-form configuration. `options` are the numeric method's.
pub fn solve_ik(
    robot: &Robot,
    target: &Pose,
    seed: &JointVector,
    method: IkMethod,
    all: bool,
    options: &IkOptions,
) -> Result<IkAnswer, KinError> {
    if all && method == IkMethod::Numeric {
        return Err(KinError::BadOption {
            option: "every solution",
            problem: "needs the closed form: use the analytic or auto method".into(),
        });
    }
    if method != IkMethod::Numeric {
        match robot.ik_analytic(target, seed[3]) {
            Ok(solutions) if all => return Ok(IkAnswer::All(solutions)),
            Ok(_) => {
                let s = robot.ik_analytic_nearest(target, seed)?;
                let (e_pos, e_rot) = pose_error(&robot.tcp_pose(&s.q), target);
                return Ok(IkAnswer::One {
                    q: s.q,
                    position_error_mm: e_pos,
                    orientation_error_deg: e_rot.to_degrees(),
                    iterations: 0,
                });
            }
            Err(KinError::NoAnalyticSolution { .. }) if method == IkMethod::Auto && !all => {}
            Err(e) => return Err(e),
        }
    }
    let s = robot.ik_numeric(target, seed, options)?.into_result()?;
    Ok(IkAnswer::One {
        q: s.q,
        position_error_mm: s.position_error_mm,
        orientation_error_deg: s.orientation_error_deg,
        iterations: s.iterations,
    })
}
