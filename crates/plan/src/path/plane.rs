//! The coordinate planes of the thesis's semicircles (Table 5.1) and their directions.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A coordinate plane: its first and second in-plane axes and its normal axis.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Plane {
    /// First axis x, second y, normal z.
    Xy,
    /// First axis x, second z, normal y.
    Xz,
    /// First axis y, second z, normal x.
    Yz,
}

/// Which way a semicircle bulges, or which way a circle turns: `"+"` or `"-"` in files.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Direction {
    #[serde(rename = "+")]
    Positive,
    #[serde(rename = "-", alias = "−")]
    Negative,
}

impl Direction {
    pub fn sign(self) -> f64 {
        match self {
            Direction::Positive => 1.0,
            Direction::Negative => -1.0,
        }
    }
}

impl Plane {
    /// Indices of (first, second, normal) axes.
    pub fn axes(self) -> (usize, usize, usize) {
        match self {
            Plane::Xy => (0, 1, 2),
            Plane::Xz => (0, 2, 1),
            Plane::Yz => (1, 2, 0),
        }
    }

    /// Unit vector along the axis with this index.
    pub fn unit(axis: usize) -> Vector3<f64> {
        let mut v = Vector3::zeros();
        v[axis] = 1.0;
        v
    }

    /// `v` with its normal component removed.
    pub fn project(self, v: &Vector3<f64>) -> Vector3<f64> {
        let mut p = *v;
        p[self.axes().2] = 0.0;
        p
    }

    pub fn name(self) -> &'static str {
        match self {
            Plane::Xy => "xy",
            Plane::Xz => "xz",
            Plane::Yz => "yz",
        }
    }
}
