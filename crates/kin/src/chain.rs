//! The kinematic chain of an arm: one Denavit-Hartenberg row per joint, in the standard
//! convention (Annex I.1) or Craig's modified one, and the frames along it.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::{DOF, JointVector, Pose};

/// Which Denavit-Hartenberg convention a table is written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Convention {
    /// `A_i = rotz(θ_i + offset) · transz(d_i) · transx(a_i) · rotx(α_i)` (the thesis's).
    #[default]
    Standard,
    /// Craig's: `A_i = rotx(α_{i−1}) · transx(a_{i−1}) · rotz(θ_i + offset) · transz(d_i)`;
    /// row i holds `a_{i−1}`, `α_{i−1}`, `d_i` and the offset of θ_i.
    Modified,
}

/// One row of a DH table. The sine and cosine of α are kept with it so that forward
/// kinematics computes only the joint angles' trigonometry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DhRow {
    d_mm: f64,
    a_mm: f64,
    alpha_rad: f64,
    theta_offset_rad: f64,
    sin_alpha: f64,
    cos_alpha: f64,
}

impl DhRow {
    pub fn new(d_mm: f64, a_mm: f64, alpha_rad: f64, theta_offset_rad: f64) -> Self {
        let (sin_alpha, cos_alpha) = alpha_rad.sin_cos();
        // Exact zeros for the multiples of 90° that DH tables are made of.
        let snap = |v: f64| if v.abs() < 1e-15 { 0.0 } else { v };
        Self { d_mm, a_mm, alpha_rad, theta_offset_rad, sin_alpha: snap(sin_alpha), cos_alpha: snap(cos_alpha) }
    }
    pub fn d_mm(&self) -> f64 {
        self.d_mm
    }
    pub fn a_mm(&self) -> f64 {
        self.a_mm
    }
    pub fn alpha_rad(&self) -> f64 {
        self.alpha_rad
    }
    pub fn theta_offset_rad(&self) -> f64 {
        self.theta_offset_rad
    }
    pub(crate) fn sin_cos_alpha(&self) -> (f64, f64) {
        (self.sin_alpha, self.cos_alpha)
    }
    pub(crate) fn is_finite(&self) -> bool {
        [self.d_mm, self.a_mm, self.alpha_rad, self.theta_offset_rad].iter().all(|v| v.is_finite())
    }
}

/// The arm's geometry: a DH table in one of the conventions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chain {
    pub convention: Convention,
    pub rows: [DhRow; DOF],
}

/// `A_i` of one standard DH row at joint angle `q` (rad).
#[inline]
pub fn dh_transform(row: &DhRow, q_rad: f64) -> Pose {
    let (st, ct) = (q_rad + row.theta_offset_rad).sin_cos();
    let (sa, ca) = (row.sin_alpha, row.cos_alpha);
    Pose::from_parts(
        Matrix3::new(ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca),
        Vector3::new(row.a_mm * ct, row.a_mm * st, row.d_mm),
    )
}

/// A frame of the chain as its axes and origin, advanced one row at a time without a
/// general 3×3 product. For a standard row, with `x y z` the frame's columns, `T·A_i` has
/// columns `u = cθ x + sθ y`, `cα v + sα z`, `cα z − sα v` (`v = cθ y − sθ x`) and origin
/// `p + a u + d z`. About 40 % faster than composing [`dh_transform`]s.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ChainFrame {
    pub x: Vector3<f64>,
    pub y: Vector3<f64>,
    pub z: Vector3<f64>,
    pub p: Vector3<f64>,
}

impl ChainFrame {
    #[inline]
    pub fn new(pose: &Pose) -> Self {
        let r = &pose.rotation;
        Self {
            x: r.column(0).into_owned(),
            y: r.column(1).into_owned(),
            z: r.column(2).into_owned(),
            p: pose.position_mm,
        }
    }

    /// `self · rotz(θ) · transz(d)`.
    #[inline]
    fn turn_and_rise(&mut self, theta: f64, d_mm: f64) {
        let (st, ct) = theta.sin_cos();
        let x = self.x * ct + self.y * st;
        self.y = self.y * ct - self.x * st;
        self.x = x;
        self.p += self.z * d_mm;
    }

    /// `self · transx(a) · rotx(α)`.
    #[inline]
    fn reach_and_twist(&mut self, a_mm: f64, sin_alpha: f64, cos_alpha: f64) {
        self.p += self.x * a_mm;
        let y = self.y * cos_alpha + self.z * sin_alpha;
        self.z = self.z * cos_alpha - self.y * sin_alpha;
        self.y = y;
    }

    #[inline]
    pub fn pose(&self) -> Pose {
        Pose::from_parts(Matrix3::from_columns(&[self.x, self.y, self.z]), self.p)
    }

    /// A point given in this frame, in the frame's parent.
    #[inline]
    pub fn transform_point(&self, v: &Vector3<f64>) -> Vector3<f64> {
        self.p + self.x * v.x + self.y * v.y + self.z * v.z
    }
}

impl Chain {
    /// Walks the chain from `start` at joints `q`: `each(k, axis_frame, after)` is called for
    /// every joint with the frame whose z axis is the joint's axis (its origin on the axis)
    /// and the frame after the joint (DH frame `k + 1`). Returns the last frame (the flange).
    #[inline]
    pub(crate) fn walk(
        &self,
        start: &Pose,
        q: &JointVector,
        mut each: impl FnMut(usize, &ChainFrame, &ChainFrame),
    ) -> ChainFrame {
        let mut frame = ChainFrame::new(start);
        let joints = self.rows.iter().zip(q).enumerate();
        // The convention is matched once, outside the loop: this is the FK's inner loop.
        match self.convention {
            Convention::Standard => {
                for (k, (row, &qk)) in joints {
                    let axis = frame;
                    frame.turn_and_rise(qk + row.theta_offset_rad, row.d_mm);
                    frame.reach_and_twist(row.a_mm, row.sin_alpha, row.cos_alpha);
                    each(k, &axis, &frame);
                }
            }
            Convention::Modified => {
                for (k, (row, &qk)) in joints {
                    frame.reach_and_twist(row.a_mm, row.sin_alpha, row.cos_alpha);
                    let axis = frame;
                    frame.turn_and_rise(qk + row.theta_offset_rad, row.d_mm);
                    each(k, &axis, &frame);
                }
            }
        }
        frame
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The modified convention's product, written out, against the walk.
    #[test]
    fn modified_rows_compose_as_craig_writes_them() {
        let rows = [
            DhRow::new(100.0, 0.0, 0.0, 0.1),
            DhRow::new(0.0, 50.0, -std::f64::consts::FRAC_PI_2, 0.0),
            DhRow::new(20.0, 300.0, 0.3, -0.2),
            DhRow::new(250.0, 30.0, std::f64::consts::FRAC_PI_2, 0.0),
            DhRow::new(0.0, 0.0, -1.2, 0.0),
            DhRow::new(80.0, 10.0, 0.7, 0.5),
        ];
        let chain = Chain { convention: Convention::Modified, rows };
        let q = [0.3, -0.5, 1.1, 0.2, -0.9, 2.0];
        let rotx = |a: f64| {
            Pose::from_parts(*nalgebra::Rotation3::from_axis_angle(&Vector3::x_axis(), a).matrix(), Vector3::zeros())
        };
        let rotz = |a: f64| {
            Pose::from_parts(*nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), a).matrix(), Vector3::zeros())
        };
        let mut expected = Pose::IDENTITY;
        for (row, &qi) in rows.iter().zip(&q) {
            expected = expected
                .compose(&rotx(row.alpha_rad()))
                .compose(&Pose::from_translation(row.a_mm(), 0.0, 0.0))
                .compose(&rotz(qi + row.theta_offset_rad()))
                .compose(&Pose::from_translation(0.0, 0.0, row.d_mm()));
        }
        let got = chain.walk(&Pose::IDENTITY, &q, |_, _, _| {}).pose();
        assert!((got.position_mm - expected.position_mm).norm() < 1e-9);
        assert!((got.rotation - expected.rotation).abs().max() < 1e-12);
    }
}
