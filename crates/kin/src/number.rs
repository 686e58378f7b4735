//! Numbers and poses as reports print them.

use serde::{Deserialize, Serialize, Serializer};

use crate::Pose;

/// A length (mm) or angle (deg) in a report: rounded to a millionth, and written as an
/// integer when whole, so that `15.0` prints as `15` and `1099.9999999999998` as `1100`.
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd, Default, Deserialize)]
#[serde(transparent)]
pub struct Number(pub f64);

impl Number {
    pub fn rounded(self) -> f64 {
        let v = (self.0 * 1e6).round() / 1e6;
        if v == 0.0 { 0.0 } else { v }
    }
}

impl Serialize for Number {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let v = self.rounded();
        // Whole numbers below 2^53 are exact as integers.
        if v.fract() == 0.0 && v.abs() < 9.0e15 {
            serializer.serialize_i64(v as i64)
        } else {
            serializer.serialize_f64(v)
        }
    }
}

/// Three numbers: a position or a set of angles.
pub fn triple(v: [f64; 3]) -> [Number; 3] {
    v.map(Number)
}

/// A position and roll-pitch-yaw angles, as reports print them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PoseData {
    pub xyz_mm: [Number; 3],
    /// `[ψ, θ, φ]`.
    pub rpy_deg: [Number; 3],
}

impl From<&Pose> for PoseData {
    fn from(pose: &Pose) -> Self {
        Self { xyz_mm: triple(pose.xyz()), rpy_deg: triple(pose.rpy()) }
    }
}

impl PoseData {
    /// From `[x, y, z, ψ, θ, φ]` (mm, deg), as written.
    pub fn from_array(v: [f64; 6]) -> Self {
        Self { xyz_mm: triple([v[0], v[1], v[2]]), rpy_deg: triple([v[3], v[4], v[5]]) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_numbers_print_as_integers() {
        let json = serde_json::to_string(&[Number(15.0), Number(1099.9999999999998), Number(-0.0000001), Number(0.25)])
            .unwrap();
        assert_eq!(json, "[15,1100,0,0.25]");
        let back: Vec<Number> = serde_json::from_str(&json).unwrap();
        assert_eq!(back[0], Number(15.0));
    }
}
