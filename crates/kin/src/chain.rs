//! The kinematic chain of an arm, in one of three forms: a Denavit-Hartenberg table in the
//! standard convention (Annex I.1) or in Craig's modified one, or a general chain of joint
//! origins and axes (URDF's form); and the frames along it.
//!
//! Frame 0 is the robot's base; frame k (1 ≤ k ≤ 5) moves with joint k; frame 6 is the
//! flange. In a DH table frame k is DH frame k. In a general chain frame k is joint k's frame
//! (its origin, turned by the joint's angle), and frame 6 is the flange, `flange` beyond
//! joint 6's frame.

use nalgebra::{Matrix3, Rotation3, Vector3};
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
    pub(crate) fn is_finite(&self) -> bool {
        [self.d_mm, self.a_mm, self.alpha_rad, self.theta_offset_rad].iter().all(|v| v.is_finite())
    }

    /// `transz(d) · transx(a) · rotx(α)`: the part of a standard row after its turn.
    fn standard_tail(&self) -> Pose {
        Pose::from_parts(
            Matrix3::new(1.0, 0.0, 0.0, 0.0, self.cos_alpha, -self.sin_alpha, 0.0, self.sin_alpha, self.cos_alpha),
            Vector3::new(self.a_mm, 0.0, self.d_mm),
        )
    }

    /// `rotx(α) · transx(a)`: the part of a modified row before its turn.
    fn modified_head(&self) -> Pose {
        Pose::from_parts(
            Matrix3::new(1.0, 0.0, 0.0, 0.0, self.cos_alpha, -self.sin_alpha, 0.0, self.sin_alpha, self.cos_alpha),
            Vector3::new(self.a_mm, 0.0, 0.0),
        )
    }
}

/// One joint of a general chain.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralJoint {
    /// The joint's frame at q = 0, in the previous joint's frame (joint 1's: in the base).
    pub origin: Pose,
    /// Unit axis in the joint's frame; a positive angle turns right-handed about it.
    pub axis: Vector3<f64>,
}

/// A chain given as one origin and axis per joint and the flange beyond the last joint, as
/// URDF describes an arm (fixed joints folded in).
///
/// Walking it costs one general frame product per joint: each joint's frame is kept turned
/// so that its z axis is the joint's axis (`steps`), and the turn is undone only where a
/// link frame is asked for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralChain {
    joints: [GeneralJoint; DOF],
    flange: Pose,
    /// `R_k`: a rotation taking z onto joint k's axis.
    turns: [Matrix3<f64>; DOF],
    /// `R_{k−1}ᵀ · origin_k · R_k` (with `R_0 = I`).
    steps: [Pose; DOF],
    /// `R_6ᵀ · flange`.
    last: Pose,
}

impl GeneralChain {
    /// A chain from its joints and its flange (in joint 6's frame); `None` when a value is
    /// not finite or an axis is zero. Axes are normalised.
    pub fn new(joints: [GeneralJoint; DOF], flange: Pose) -> Option<Self> {
        let finite = joints.iter().all(|j| j.origin.is_finite() && j.axis.iter().all(|v| v.is_finite()));
        if !finite || !flange.is_finite() || joints.iter().any(|j| j.axis.norm() < 1e-12) {
            return None;
        }
        Some(Self::build(joints, flange))
    }

    /// [`GeneralChain::new`] without the checks, for joints known to be valid.
    fn build(joints: [GeneralJoint; DOF], flange: Pose) -> Self {
        let joints = joints.map(|j| GeneralJoint { origin: j.origin, axis: j.axis.normalize() });
        let turns = joints.map(|j| turn_from_z(&j.axis));
        let steps = std::array::from_fn(|k| {
            let before = if k == 0 { Matrix3::identity() } else { turns[k - 1].transpose() };
            let o = &joints[k].origin;
            Pose::from_parts(before * o.rotation * turns[k], before * o.position_mm)
        });
        let back = turns[DOF - 1].transpose();
        let last = Pose::from_parts(back * flange.rotation, back * flange.position_mm);
        Self { joints, flange, turns, steps, last }
    }

    pub fn joints(&self) -> &[GeneralJoint; DOF] {
        &self.joints
    }

    /// The flange in joint 6's frame.
    pub fn flange(&self) -> &Pose {
        &self.flange
    }
}

/// A rotation taking +z onto the unit vector `u` (the shortest one; a half turn about x for −z).
fn turn_from_z(u: &Vector3<f64>) -> Matrix3<f64> {
    Rotation3::rotation_between(&Vector3::z(), u)
        .map_or_else(|| Matrix3::new(1.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0), |r| *r.matrix())
}

/// The arm's geometry.
// A general chain is larger than a DH table; both are kept inline, since a robot holds one
// chain and the FK inner loop should not follow a pointer to it.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Chain {
    /// A DH table in one of the conventions.
    Dh { convention: Convention, rows: [DhRow; DOF] },
    /// Joint origins and axes.
    General(GeneralChain),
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
/// general 3×3 product where the form allows it. For a standard row, with `x y z` the frame's
/// columns, `T·A_i` has columns `u = cθ x + sθ y`, `cα v + sα z`, `cα z − sα v`
/// (`v = cθ y − sθ x`) and origin `p + a u + d z`. About 40 % faster than composing
/// [`dh_transform`]s.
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

    /// `self · other`.
    #[inline]
    fn then(&self, other: &Pose) -> Self {
        let (r, t) = (&other.rotation, &other.position_mm);
        let column = |c: usize| self.x * r[(0, c)] + self.y * r[(1, c)] + self.z * r[(2, c)];
        Self { x: column(0), y: column(1), z: column(2), p: self.transform_point(t) }
    }

    /// `self · rotation`.
    #[inline]
    fn rotated(&self, rotation: &Matrix3<f64>) -> Self {
        self.then(&Pose::from_parts(*rotation, Vector3::zeros()))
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

/// The joint axes and the flange at q = 0, in the base frame: what the closed-form inverse,
/// the DH conversion and the generated body are derived from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ZeroGeometry {
    /// Unit axis of each joint.
    pub axes: [Vector3<f64>; DOF],
    /// A point on each joint's axis: the origin of the frame it turns.
    pub points: [Vector3<f64>; DOF],
    /// Frames 0…6 (base, links, flange).
    pub frames: [Pose; DOF + 1],
}

impl Chain {
    /// Walks the chain from `start` at joints `q`: `each(k, axis_frame, after)` is called for
    /// every joint with the frame whose z axis is the joint's axis (its origin on the axis)
    /// and frame `k + 1` (the link frame after the joint; the flange after joint 6).
    /// Returns the flange.
    #[inline]
    pub(crate) fn walk(
        &self,
        start: &Pose,
        q: &JointVector,
        mut each: impl FnMut(usize, &ChainFrame, &ChainFrame),
    ) -> ChainFrame {
        let mut frame = ChainFrame::new(start);
        // The form is matched once, outside the loop: this is the FK's inner loop.
        match self {
            Chain::Dh { convention: Convention::Standard, rows } => {
                for (k, (row, &qk)) in rows.iter().zip(q).enumerate() {
                    let axis = frame;
                    frame.turn_and_rise(qk + row.theta_offset_rad, row.d_mm);
                    frame.reach_and_twist(row.a_mm, row.sin_alpha, row.cos_alpha);
                    each(k, &axis, &frame);
                }
                frame
            }
            Chain::Dh { convention: Convention::Modified, rows } => {
                for (k, (row, &qk)) in rows.iter().zip(q).enumerate() {
                    frame.reach_and_twist(row.a_mm, row.sin_alpha, row.cos_alpha);
                    let axis = frame;
                    frame.turn_and_rise(qk + row.theta_offset_rad, row.d_mm);
                    each(k, &axis, &frame);
                }
                frame
            }
            Chain::General(g) => {
                let mut link = frame;
                for (k, (step, &qk)) in g.steps.iter().zip(q).enumerate() {
                    frame = frame.then(step);
                    let axis = frame;
                    frame.turn_and_rise(qk, 0.0);
                    link = if k + 1 < DOF { frame.rotated(&g.turns[k].transpose()) } else { frame.then(&g.last) };
                    each(k, &axis, &link);
                }
                link
            }
        }
    }

    /// Frames 0…6 (base, links, flange) at `q`, the base placed at `start`.
    pub(crate) fn frames(&self, start: &Pose, q: &JointVector) -> [Pose; DOF + 1] {
        let mut frames = [*start; DOF + 1];
        self.walk(start, q, |k, _, after| frames[k + 1] = after.pose());
        frames
    }

    /// The DH convention, for a DH table.
    pub fn convention(&self) -> Option<Convention> {
        match self {
            Chain::Dh { convention, .. } => Some(*convention),
            Chain::General(_) => None,
        }
    }

    /// The rows, for a DH table.
    pub fn dh_rows(&self) -> Option<&[DhRow; DOF]> {
        match self {
            Chain::Dh { rows, .. } => Some(rows),
            Chain::General(_) => None,
        }
    }

    /// What the form is called in messages and `robot show`.
    pub fn form_name(&self) -> &'static str {
        match self {
            Chain::Dh { convention: Convention::Standard, .. } => "standard DH",
            Chain::Dh { convention: Convention::Modified, .. } => "modified DH",
            Chain::General(_) => "general chain",
        }
    }

    /// The same arm as a general chain (a URDF's form), with the same joint angles. A
    /// standard row becomes the joint `tail(i−1) · rotz(offset_i)` (the flange is row 6's
    /// tail), a modified row the joint `rotx(α) · transx(a) · transz(d) · rotz(offset)`.
    pub fn to_general(&self) -> GeneralChain {
        let joint = |origin| GeneralJoint { origin, axis: Vector3::z() };
        let turn = |offset: f64| {
            Pose::from_parts(*Rotation3::from_axis_angle(&Vector3::z_axis(), offset).matrix(), Vector3::zeros())
        };
        let (joints, flange) = match self {
            Chain::General(g) => return *g,
            Chain::Dh { convention: Convention::Standard, rows } => (
                std::array::from_fn(|k| {
                    let before = if k == 0 { Pose::IDENTITY } else { rows[k - 1].standard_tail() };
                    joint(before.compose(&turn(rows[k].theta_offset_rad)))
                }),
                rows[DOF - 1].standard_tail(),
            ),
            Chain::Dh { convention: Convention::Modified, rows } => (
                std::array::from_fn(|k| {
                    let rise = Pose::from_translation(0.0, 0.0, rows[k].d_mm);
                    joint(rows[k].modified_head().compose(&rise).compose(&turn(rows[k].theta_offset_rad)))
                }),
                Pose::IDENTITY,
            ),
        };
        GeneralChain::build(joints, flange)
    }

    /// Axes, points on them and frames at q = 0 in the base frame.
    pub(crate) fn zero_geometry(&self) -> ZeroGeometry {
        let mut geometry = ZeroGeometry {
            axes: [Vector3::z(); DOF],
            points: [Vector3::zeros(); DOF],
            frames: [Pose::IDENTITY; DOF + 1],
        };
        self.walk(&Pose::IDENTITY, &[0.0; DOF], |k, axis, after| {
            geometry.axes[k] = axis.z;
            geometry.points[k] = axis.p;
            geometry.frames[k + 1] = after.pose();
        });
        geometry
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rows() -> [DhRow; DOF] {
        [
            DhRow::new(100.0, 0.0, 0.0, 0.1),
            DhRow::new(0.0, 50.0, -std::f64::consts::FRAC_PI_2, 0.0),
            DhRow::new(20.0, 300.0, 0.3, -0.2),
            DhRow::new(250.0, 30.0, std::f64::consts::FRAC_PI_2, 0.0),
            DhRow::new(0.0, 0.0, -1.2, 0.0),
            DhRow::new(80.0, 10.0, 0.7, 0.5),
        ]
    }

    const Q: JointVector = [0.3, -0.5, 1.1, 0.2, -0.9, 2.0];

    fn rotation(axis: &nalgebra::Unit<Vector3<f64>>, a: f64) -> Pose {
        Pose::from_parts(*Rotation3::from_axis_angle(axis, a).matrix(), Vector3::zeros())
    }

    fn close(a: &Pose, b: &Pose) -> bool {
        (a.position_mm - b.position_mm).norm() < 1e-9 && (a.rotation - b.rotation).abs().max() < 1e-12
    }

    /// The modified convention's product, written out, against the walk.
    #[test]
    fn modified_rows_compose_as_craig_writes_them() {
        let rows = rows();
        let chain = Chain::Dh { convention: Convention::Modified, rows };
        let mut expected = Pose::IDENTITY;
        for (row, &qi) in rows.iter().zip(&Q) {
            expected = expected
                .compose(&rotation(&Vector3::x_axis(), row.alpha_rad()))
                .compose(&Pose::from_translation(row.a_mm(), 0.0, 0.0))
                .compose(&rotation(&Vector3::z_axis(), qi + row.theta_offset_rad()))
                .compose(&Pose::from_translation(0.0, 0.0, row.d_mm()));
        }
        let got = chain.walk(&Pose::IDENTITY, &Q, |_, _, _| {}).pose();
        assert!(close(&got, &expected));
    }

    /// A general chain is URDF's product: per joint `origin · rot(axis, q)`, then the flange;
    /// its link frames are those products.
    #[test]
    fn general_chain_composes_as_urdf_writes_it() {
        let joints: [GeneralJoint; DOF] = std::array::from_fn(|k| GeneralJoint {
            origin: Pose::from_xyz_rpy(10.0 * k as f64, -30.0, 50.0, 20.0 * k as f64, -35.0, 100.0 - 7.0 * k as f64),
            axis: Vector3::new(0.3 - 0.2 * k as f64, 1.0, -0.5 + 0.4 * k as f64),
        });
        let flange = Pose::from_xyz_rpy(5.0, 6.0, 70.0, 0.0, 90.0, 10.0);
        let chain = Chain::General(GeneralChain::new(joints, flange).unwrap());
        let mut expected = Pose::IDENTITY;
        let mut links = Vec::new();
        for (j, &qi) in joints.iter().zip(&Q) {
            expected = expected.compose(&j.origin).compose(&rotation(&nalgebra::Unit::new_normalize(j.axis), qi));
            links.push(expected);
        }
        let expected = expected.compose(&flange);
        let mut got_links = Vec::new();
        let got = chain.walk(&Pose::IDENTITY, &Q, |_, _, after| got_links.push(after.pose())).pose();
        assert!(close(&got, &expected));
        for k in 0..DOF - 1 {
            assert!(close(&got_links[k], &links[k]), "link {}", k + 1);
        }
        assert!(close(&got_links[DOF - 1], &expected), "frame 6 is the flange");
    }

    /// A DH table as a general chain is the same arm.
    #[test]
    fn dh_tables_as_general_chains_keep_their_flange() {
        for convention in [Convention::Standard, Convention::Modified] {
            let dh = Chain::Dh { convention, rows: rows() };
            let general = Chain::General(dh.to_general());
            let a = dh.walk(&Pose::IDENTITY, &Q, |_, _, _| {}).pose();
            let b = general.walk(&Pose::IDENTITY, &Q, |_, _, _| {}).pose();
            assert!(close(&a, &b), "{convention:?}");
        }
    }
}
