//! Human-readable output: numbers, poses and matrices laid out in columns.

use nalgebra::{Matrix4, Matrix6};
use trajeto_kin::Pose;

/// `x y z ψ θ φ` of a pose with fixed decimals.
pub fn pose_line(pose: &Pose) -> String {
    let [x, y, z, psi, theta, phi] = pose.to_array();
    format!("x {x:10.3}  y {y:10.3}  z {z:10.3} mm    ψ {psi:9.4}  θ {theta:9.4}  φ {phi:9.4} °")
}

/// Joint values in degrees, 4 decimals.
pub fn joints_line(q_deg: &[f64]) -> String {
    q_deg.iter().map(|v| format!("{v:10.4}")).collect::<Vec<_>>().join(" ")
}

/// A 4×4 homogeneous matrix, one row per line.
pub fn matrix4(m: &Matrix4<f64>) -> String {
    (0..4)
        .map(|r| format!("  [{}]", (0..4).map(|c| format!("{:12.6}", m[(r, c)])).collect::<String>()))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The 6×6 Jacobian with its row labels.
pub fn jacobian(j: &Matrix6<f64>) -> String {
    const ROWS: [&str; 6] = ["vx mm/rad", "vy mm/rad", "vz mm/rad", "wx rad/rad", "wy rad/rad", "wz rad/rad"];
    ROWS.iter()
        .enumerate()
        .map(|(r, label)| {
            format!("  {label:<10} [{}]", (0..6).map(|c| format!("{:11.4}", j[(r, c)])).collect::<String>())
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Rows of a matrix as nested arrays, for JSON.
pub fn rows<const R: usize, const C: usize>(m: &nalgebra::SMatrix<f64, R, C>) -> Vec<[f64; C]> {
    (0..R).map(|r| std::array::from_fn(|c| m[(r, c)])).collect()
}
