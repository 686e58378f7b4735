//! A gamepad as a space mouse: the browser reports the sticks as they are (the Gamepad API's
//! standard layout, each axis −1 … 1) and the server turns them into a Cartesian velocity,
//! so that the deadband and the scale live in one place.

use serde::Deserialize;
use trajeto_control::state::{MAX_ANGULAR_DEG_S, MAX_LINEAR_MM_S, Velocity};
use trajeto_sim::JogFrame;

use crate::error::ConsoleError;

/// Most axes a gamepad reports.
const MAX_AXES: usize = 8;

/// Widest deadband: a wider one leaves no stick travel.
const MAX_DEADBAND: f64 = 0.9;

/// How the sticks become a velocity.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GamepadSettings {
    /// A stick nearer its centre than this counts as centred (worn sticks rest off it):
    /// 0 … 0.9. Default 0.15.
    pub deadband: f64,
    /// A stick at its end asks for this much, mm/s and deg/s: above 0 and at most 500 and 90.
    /// Defaults 100 and 20.
    pub linear_mm_s: f64,
    pub angular_deg_s: f64,
    pub frame: JogFrame,
}

impl Default for GamepadSettings {
    fn default() -> Self {
        Self { deadband: 0.15, linear_mm_s: 100.0, angular_deg_s: 20.0, frame: JogFrame::World }
    }
}

/// One stick axis past the deadband, rescaled so that the output starts at 0 at its edge.
fn shaped(value: f64, deadband: f64) -> f64 {
    let magnitude = (value.abs().min(1.0) - deadband).max(0.0) / (1.0 - deadband);
    magnitude.copysign(value)
}

/// The standard layout's sticks as a velocity: the left stick x and y (up is +y), the right
/// stick z (up is +z) and φ (about z); a fifth and sixth axis, where there are, ψ and θ.
pub fn velocity_from_axes(axes: &[f64], settings: &GamepadSettings) -> Result<Velocity, ConsoleError> {
    let s = settings;
    let bad = |field, value, range| Err(ConsoleError::BadValue { field, value, range });
    if !(0.0..=MAX_DEADBAND).contains(&s.deadband) {
        return bad("the gamepad's deadband", s.deadband, "0 to 0.9");
    }
    if !(s.linear_mm_s > 0.0 && s.linear_mm_s <= MAX_LINEAR_MM_S) {
        return bad("the gamepad's linear scale", s.linear_mm_s, "above 0 and at most 500 mm/s");
    }
    if !(s.angular_deg_s > 0.0 && s.angular_deg_s <= MAX_ANGULAR_DEG_S) {
        return bad("the gamepad's angular scale", s.angular_deg_s, "above 0 and at most 90°/s");
    }
    if axes.len() > MAX_AXES {
        return bad("the gamepad's axes", axes.len() as f64, "at most 8");
    }
    if let Some(&value) = axes.iter().find(|a| !a.is_finite()) {
        return bad("a gamepad axis", value, "a finite number");
    }
    let axis = |i: usize| shaped(axes.get(i).copied().unwrap_or(0.0), s.deadband);
    Ok(Velocity {
        linear_mm_s: [axis(0), -axis(1), -axis(3)].map(|a| a * s.linear_mm_s),
        angular_deg_s: [axis(4), axis(5), axis(2)].map(|a| a * s.angular_deg_s),
        frame: s.frame,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centred_sticks_ask_for_nothing_and_full_sticks_for_the_scale() {
        let settings = GamepadSettings::default();
        let still = velocity_from_axes(&[0.1, -0.14, 0.0, 0.05], &settings).unwrap();
        assert_eq!(still.linear_mm_s, [0.0; 3]);
        assert_eq!(still.angular_deg_s, [0.0; 3]);
        let full = velocity_from_axes(&[1.0, -1.0, -1.0, 1.0], &settings).unwrap();
        assert_eq!(full.linear_mm_s, [100.0, 100.0, -100.0]);
        assert_eq!(full.angular_deg_s, [0.0, 0.0, -20.0]);
        // Past the deadband the output starts at zero, not at the deadband's value.
        let edge = velocity_from_axes(&[0.16], &settings).unwrap();
        assert!(edge.linear_mm_s[0] > 0.0 && edge.linear_mm_s[0] < 2.0, "{edge:?}");
    }

    #[test]
    fn bad_axes_and_settings_are_refused() {
        let settings = GamepadSettings::default();
        assert!(velocity_from_axes(&[f64::NAN], &settings).is_err());
        assert!(velocity_from_axes(&[0.0; 9], &settings).is_err());
        let bad = GamepadSettings { deadband: 1.0, ..settings };
        assert!(velocity_from_axes(&[0.0], &bad).is_err());
        let bad = GamepadSettings { linear_mm_s: f64::INFINITY, ..settings };
        assert!(velocity_from_axes(&[0.0], &bad).is_err());
    }
}
