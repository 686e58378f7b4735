//! Human-readable output: numbers, poses and matrices laid out in columns, the plan report's
//! table (Annex X) and the collision intervals.

use nalgebra::{Matrix4, Matrix6};
use trajeto_kin::{Pose, PoseData};
use trajeto_plan::{CollisionInterval, PlanReport};
use trajeto_scene::CollisionTest;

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

/// `n thing` or `n things`.
pub fn count(n: usize, thing: &str) -> String {
    if n == 1 { format!("1 {thing}") } else { format!("{n} {thing}s") }
}

/// The exact engine's word beside an interval: a real contact, or the envelopes' margin.
pub fn verdict(interval: &CollisionInterval) -> String {
    match (interval.test, interval.min_distance_mm) {
        (CollisionTest::Limits, _) | (_, None) => String::new(),
        (_, Some(d)) => format!("  ({})", exact_verdict(d, interval.confirmed)),
    }
}

/// What the exact geometry says of a contact the thesis's envelopes report: `confirmed`
/// when the distance is within the safety margin.
pub fn exact_verdict(distance_mm: f64, confirmed: bool) -> String {
    if confirmed {
        format!("exact: contact, {distance_mm:.1} mm")
    } else {
        format!("exact: clear by {distance_mm:.1} mm: the envelopes' margin")
    }
}

/// The Annex X table: desired against reached pose per segment, and the rest.
pub fn report_table(report: &PlanReport) -> String {
    let mut out = String::new();
    out.push_str(
        "seg  points  iters   dev mm  reached?  limited   desired (x y z mm, ψ θ φ °)                    reached\n",
    );
    let pose = |p: &PoseData| {
        format!(
            "{:8.2} {:8.2} {:8.2} {:7.2} {:7.2} {:7.2}",
            p.xyz_mm[0].0, p.xyz_mm[1].0, p.xyz_mm[2].0, p.rpy_deg[0].0, p.rpy_deg[1].0, p.rpy_deg[2].0
        )
    };
    for s in &report.segments {
        let limited = if s.limited_joints.is_empty() {
            "-".to_string()
        } else {
            s.limited_joints.iter().map(|j| format!("J{j}")).collect::<Vec<_>>().join(",")
        };
        out.push_str(&format!(
            "{:3} {:7} {:6} {:8.3}  {:<8}  {:<8}  {}   {}\n",
            s.index,
            s.points,
            s.iterations,
            s.max_path_deviation_mm,
            if s.converged { "yes" } else { "NO" },
            limited,
            pose(&s.target),
            pose(&s.reached),
        ));
        if s.unreached_targets > 0 {
            out.push_str(&format!(
                "      {} out of reach, passed at the best attempt\n",
                count(s.unreached_targets, "intermediate pose")
            ));
        }
        for c in &s.collisions {
            out.push_str(&format!(
                "      collision {} at points {}–{}: {}{}\n",
                c.test,
                c.first,
                c.last,
                c.parts.join(" / "),
                verdict(c)
            ));
        }
    }
    let total_ms: f64 = report.segments.iter().map(|s| s.time_ms).sum();
    out.push_str(&format!("{}, {:.1} ms", count(report.points, "point"), total_ms));
    match (&report.failure, &report.stopped) {
        (None, None) => out.push_str(", complete\n"),
        (_, Some(stop)) => out.push_str(&format!("\nSTOPPED: planning {stop}\n")),
        (Some(f), None) => out.push_str(&format!(
            "\nINCOMPLETE: segment {} stopped at {:.1} % of its path, {:.1} mm short of its target, at the pose \
             ({:.2}, {:.2}, {:.2} mm), best attempt {:.3} mm and {:.3}° away: {}\n",
            f.segment,
            f.path_fraction * 100.0,
            f.remaining_mm,
            f.target.xyz_mm[0].0,
            f.target.xyz_mm[1].0,
            f.target.xyz_mm[2].0,
            f.position_error_mm,
            f.orientation_error_deg,
            f.cause
        )),
    }
    out
}
