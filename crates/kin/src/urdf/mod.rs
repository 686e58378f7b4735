//! URDF, read and written: any 6R arm from its maker's or ROS-Industrial's description, and
//! any robot of trajeto's as a URDF that other tools can show.
//!
//! **Reading.** The chain runs from the root link to the tip. The tip is the leaf link
//! reached through the most movable joints, `tool0` when several tie (ROS-Industrial's name
//! for the flange); a given tip (`--tip LINK`, `tip = "…"`) overrides the rule. Joint origins
//! (`xyz`, `rpy`) and axes are used as written, metres and radians becoming mm and degrees;
//! fixed joints fold into the next joint's origin (or into the flange, after the last joint).
//! Limits come from `<limit lower upper>`, speeds from its `velocity` (else
//! [`crate::DEFAULT_SPEED_DEG_S`]); accelerations are the default. The chain must have six
//! revolute joints: a prismatic joint, a continuous one without limits, a mimic joint or a
//! seventh joint is refused, naming the joint. When a DH table describes the chain exactly it
//! becomes one (standard first, then modified), otherwise it stays a general chain.
//!
//! Box, cylinder, sphere and capsule collision geometry becomes the body, each solid moving
//! with the frame of the chain link it hangs from. Meshes are skipped with a note
//! ([`crate::Robot::notes`]); when a moving link is left without geometry, the whole body is
//! generated from the links instead.
//!
//! **Writing** ([`to_urdf`]): links `base_link` (the robot's base frame), `link_1` …
//! `link_6` and `tool0` (the flange), one revolute joint per joint with its limits and speed,
//! and the body as both collision and visual geometry. The mounting (base and tool) belongs
//! to the cell and is not written.

mod read;
mod write;

use std::path::Path;

pub use read::description_from_urdf;
pub(crate) use read::robot_from_urdf;
pub use write::to_urdf;

/// True for a path that names a URDF (`.urdf`, any case).
pub fn is_urdf_path(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("urdf"))
}

/// Metres to millimetres, keeping the decimal digits as written (0.089159 m is 89.159 mm,
/// not 89.15899999999999).
fn mm_from_m(m: f64) -> f64 {
    shift_decimal(m, 3)
}

/// Millimetres to metres, likewise.
fn m_from_mm(mm: f64) -> f64 {
    shift_decimal(mm, -3)
}

/// `v · 10^places`, computed on the shortest decimal that reads back as `v`.
fn shift_decimal(v: f64, places: i32) -> f64 {
    let text = format!("{v:e}");
    let shifted = text
        .split_once('e')
        .and_then(|(mantissa, exponent)| Some(format!("{mantissa}e{}", exponent.parse::<i32>().ok()? + places)));
    shifted.and_then(|s| s.parse().ok()).unwrap_or(v * 10f64.powi(places))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_changes_keep_the_written_digits() {
        assert_eq!(mm_from_m(0.089159), 89.159);
        assert_eq!(mm_from_m(-0.1197), -119.7);
        assert_eq!(m_from_mm(431.8), 0.4318);
        assert_eq!(mm_from_m(0.0), 0.0);
        assert!(mm_from_m(f64::NAN).is_nan());
    }
}
