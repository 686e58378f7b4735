//! Closed-form inverse kinematics for every arm whose last three axes meet in one point (a
//! spherical wrist), whatever the chain's form: Pieper's decomposition, in the
//! product-of-exponentials form with the Paden–Kahan subproblems.
//!
//! The geometry is read off the chain at q = 0 (joint axes and a point on each, the wrist
//! centre, the flange): the wrist centre's position fixes joints 1–3, the remaining rotation
//! joints 4–6. Joints 1–3 are solved by the case their axes make:
//!
//! - axes 2 and 3 parallel (the ortho-parallel family of most industrial arms: Puma, KUKA,
//!   ABB, Fanuc, Stäubli, the Manutec; offsets of any kind): joint 1 from the wrist centre's
//!   offset along axis 2, then a planar elbow;
//! - axes 1 and 2 parallel: joint 3 from the height along axis 1, then a planar arm;
//! - axes 1 and 2, or 2 and 3, meeting: a distance, then two turns about one point;
//! - otherwise (Pieper's general case): joint 3 from the real roots of an eighth-degree
//!   polynomial in tan(θ3/2), each root polished and checked.
//!
//! Up to four arm solutions times two wrist solutions, and every 2π-equivalent of them that
//! the joint limits allow. Every solution is checked by forward kinematics before it is kept.

use std::f64::consts::PI;

use nalgebra::{DMatrix, Matrix3, Vector3};

use super::subproblems::{Axis, Few, rotation, trigonometric, turn, turn_onto, turn_to_distance, turn_twice_onto};
use crate::chain::Chain;
use crate::geometry::Line;
use crate::jacobian::pose_error;
use crate::{DOF, JointVector, KinError, NoClosedForm, Pose, Robot};

/// Which side of joint 1's axis the wrist centre is on: `Front` when it lies ahead along the
/// arm's reach direction (normal to axes 1 and 2) as at q = 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Shoulder {
    /// The arm points towards the wrist centre.
    Front,
    /// The arm points away from it and reaches back over itself.
    Back,
}

/// The elbow branch: `Up` bends the forearm the way q = 0 does (for the Manutec, cos θ3 ≥ 0),
/// `Down` the other way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Elbow {
    Up,
    Down,
}

/// The wrist branch: `NoFlip` when axis 6 leans from axis 4 the positive way about axis 5
/// (for a wrist straight at q = 0, θ5 ≥ 0), `Flip` the other way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Wrist {
    NoFlip,
    Flip,
}

/// The configuration label of a closed-form solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Configuration {
    pub shoulder: Shoulder,
    pub elbow: Elbow,
    pub wrist: Wrist,
}

/// One closed-form solution: joints (rad) within limits, and its configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AnalyticSolution {
    pub q: JointVector,
    pub configuration: Configuration,
}

/// Two axes closer than this meet, mm.
const MEET_MM: f64 = 1e-6;
/// Two axes whose directions differ by less than this (|u × v|) are parallel.
const PARALLEL: f64 = 1e-9;
/// A solution is kept when forward kinematics puts it this close to the target (times the
/// arm's size, mm; and rad): exact ones come within 1e-12, and a polynomial's near-miss root
/// (a target just beyond a fold of the workspace) stays farther.
const ACCEPT: f64 = 1e-9;
/// At the wrist singularity axes 4 and 6 are aligned to this (|u × v|).
const SINGULAR: f64 = 1e-9;

/// How joints 1–3 are solved.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Arm {
    Parallel23,
    Parallel12,
    /// Axes 1 and 2 meet at this point.
    Meet12(Vector3<f64>),
    /// Axes 2 and 3 meet at this point (at q = 0).
    Meet23(Vector3<f64>),
    Skew,
}

/// What the closed form needs of an arm, read off its chain at q = 0 in the base frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ClosedForm {
    axes: [Axis; DOF],
    /// Where axes 4, 5 and 6 meet, at q = 0.
    wrist: Vector3<f64>,
    /// The same point in the flange frame (where it stays).
    wrist_in_flange: Vector3<f64>,
    /// The flange's rotation at q = 0, transposed.
    zero_flange_t: Matrix3<f64>,
    arm: Arm,
    /// The reach direction at q = 0 (normal to axis 1, the wrist centre ahead of it).
    front: Vector3<f64>,
    /// The elbow's bend is measured from `shoulder_point` (on axis 2) to `elbow_point` (on
    /// axis 3) to the wrist centre; `elbow_up` is its sign at q = 0.
    shoulder_point: Vector3<f64>,
    elbow_point: Vector3<f64>,
    elbow_up: f64,
    /// The angle from axis 4 to axis 6 about axis 5 at q = 0.
    wrist_lean: f64,
    /// The arm's size, mm: tolerances scale with it.
    size_mm: f64,
}

/// Rounded to a micrometre, for messages.
fn micrometres(mm: f64) -> f64 {
    (mm * 1000.0).round() / 1000.0
}

/// The closed form of `chain`, or why it has none.
pub(crate) fn closed_form(chain: &Chain) -> Result<ClosedForm, NoClosedForm> {
    let g = chain.zero_geometry();
    let lines: [Line; DOF] = std::array::from_fn(|k| Line::new(g.points[k], g.axes[k]));
    let parallel = |a: &Line, b: &Line| a.dir.cross(&b.dir).norm() < PARALLEL;
    let middle = |a: &Line, b: &Line| {
        let (p, q) = a.closest_points(b);
        (p + q) / 2.0
    };
    for (first, second) in [(4, 5), (5, 6)] {
        let (a, b) = (&lines[first - 1], &lines[second - 1]);
        let distance_mm = micrometres(a.distance(b));
        if parallel(a, b) {
            return Err(NoClosedForm::AxesParallel { first, second, distance_mm });
        }
        if a.distance(b) > MEET_MM {
            return Err(NoClosedForm::AxesApart { first, second, distance_mm });
        }
    }
    let (c45, c56) = (middle(&lines[3], &lines[4]), middle(&lines[4], &lines[5]));
    if (c45 - c56).norm() > MEET_MM {
        if parallel(&lines[3], &lines[5]) {
            let distance_mm = micrometres(lines[3].distance(&lines[5]));
            return Err(NoClosedForm::AxesParallel { first: 4, second: 6, distance_mm });
        }
        return Err(NoClosedForm::WristNotOnePoint { distance_mm: micrometres((c45 - c56).norm()) });
    }
    let wrist = (c45 + c56) / 2.0;
    let [l1, l2, l3] = [lines[0], lines[1], lines[2]];
    let arm = if parallel(&l2, &l3) {
        if parallel(&l1, &l2) {
            return Err(NoClosedForm::PlanarArm);
        }
        Arm::Parallel23
    } else if parallel(&l1, &l2) {
        Arm::Parallel12
    } else if l1.distance(&l2) <= MEET_MM {
        Arm::Meet12(middle(&l1, &l2))
    } else if l2.distance(&l3) <= MEET_MM {
        Arm::Meet23(middle(&l2, &l3))
    } else {
        Arm::Skew
    };
    let axes = lines.map(|l| Axis { w: l.dir, r: l.point });
    let flange = g.frames[DOF];
    let normal_to_1 = |v: Vector3<f64>| v - l1.dir * l1.dir.dot(&v);
    let mut front = l2.dir.cross(&l1.dir);
    if front.norm() < PARALLEL {
        front = normal_to_1(wrist - l1.point);
    }
    if front.norm() < MEET_MM {
        front = normal_to_1(if l1.dir.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() });
    }
    let front = front.normalize() * if front.dot(&(wrist - l1.point)) < 0.0 { -1.0 } else { 1.0 };
    let (shoulder_point, elbow_point) = if parallel(&l2, &l3) {
        let elbow = l3.foot(&wrist);
        (l2.foot(&elbow), elbow)
    } else {
        l2.closest_points(&l3)
    };
    let size_mm = g.points.windows(2).map(|p| (p[1] - p[0]).norm()).sum::<f64>()
        + (wrist - g.points[0]).norm()
        + flange.position_mm.norm()
        + 1.0;
    let mut form = ClosedForm {
        axes,
        wrist,
        wrist_in_flange: flange.inverse().transform_point(&wrist),
        zero_flange_t: flange.rotation.transpose(),
        arm,
        front,
        shoulder_point,
        elbow_point,
        elbow_up: 1.0,
        wrist_lean: crate::geometry::signed_angle(&lines[4].dir, &lines[3].dir, &lines[5].dir),
        size_mm,
    };
    let at_zero = form.bend(0.0);
    form.elbow_up = if at_zero.abs() > 1e-9 * size_mm * size_mm { at_zero.signum() } else { form.bend(0.1).signum() };
    Ok(form)
}

/// An arm solution: joints 1–3 and their labels.
type ArmSolution = ([f64; 3], Shoulder, Elbow);

impl ClosedForm {
    /// The elbow's bend at joint 3's angle: positive when the forearm turns about axis 3 the
    /// right-handed way from the upper arm.
    fn bend(&self, q3: f64) -> f64 {
        let forearm = turn(&self.axes[2].w, q3, &(self.wrist - self.elbow_point));
        self.axes[2].w.dot(&(self.elbow_point - self.shoulder_point).cross(&forearm))
    }

    fn labels(&self, q: [f64; 3], wrist_centre: &Vector3<f64>) -> ArmSolution {
        let a1 = &self.axes[0];
        let ahead = turn(&a1.w, q[0], &self.front).dot(&(wrist_centre - a1.r));
        let shoulder = if ahead >= 0.0 { Shoulder::Front } else { Shoulder::Back };
        let elbow = if self.bend(q[2]) * self.elbow_up >= 0.0 { Elbow::Up } else { Elbow::Down };
        (q, shoulder, elbow)
    }

    /// Where joints 1–3 put the wrist centre.
    fn wrist_centre(&self, q: &[f64; 3]) -> Vector3<f64> {
        let [a1, a2, a3] = [&self.axes[0], &self.axes[1], &self.axes[2]];
        a1.turn_point(q[0], &a2.turn_point(q[1], &a3.turn_point(q[2], &self.wrist)))
    }

    /// Joints 1–3 that put the wrist centre at `pw` (base frame). `Err` is how far it lies
    /// beyond reach, mm.
    fn arm_solutions(&self, pw: &Vector3<f64>) -> Result<Few<ArmSolution, 8>, f64> {
        let slack = 1e-9 * self.size_mm;
        let [a1, a2, a3] = [self.axes[0], self.axes[1], self.axes[2]];
        let c = self.wrist;
        let mut found: Few<[f64; 3], 8> = Few::new();
        let mut miss = f64::INFINITY;
        let mut note = |r: Result<(), f64>| {
            if let Err(m) = r {
                miss = miss.min(m);
            }
        };
        match self.arm {
            Arm::Parallel23 => {
                // Turning by −q1 must bring the wrist centre to its own offset along axis 2.
                let w = pw - a1.r;
                let along = a1.w * a1.w.dot(&w);
                let (a, b) = (a2.w.dot(&(w - along)), -a2.w.dot(&a1.w.cross(&w)));
                let rhs = a2.w.dot(&(c - a2.r)) - a2.w.dot(&(a1.r - a2.r)) - a2.w.dot(&along);
                for q1 in trigonometric(a, b, rhs, slack)?.iter() {
                    let p = a1.turn_point(-q1, pw);
                    let level = a2.r + a2.w * a2.w.dot(&(c - a2.r));
                    let reach = Line::new(a2.r, a2.w).distance_to(&p);
                    note(turn_to_distance(&a3, &c, &level, reach, slack).map(|q3s| {
                        for q3 in q3s.iter() {
                            found.push([q1, turn_onto(&a2, &a3.turn_point(q3, &c), &p), q3]);
                        }
                    }));
                }
            }
            Arm::Parallel12 => {
                // The height along axis 1 depends on joint 3 alone.
                let x = c - a3.r;
                let along = a3.w * a3.w.dot(&x);
                let (a, b) = (a1.w.dot(&(x - along)), a1.w.dot(&a3.w.cross(&x)));
                let rhs = a1.w.dot(&(pw - a1.r)) - a1.w.dot(&(a3.r - a1.r)) - a1.w.dot(&along);
                let reach = Line::new(a1.r, a1.w).distance_to(pw);
                for q3 in trigonometric(a, b, rhs, slack)?.iter() {
                    let v = a3.turn_point(q3, &c);
                    let level = a1.r + a1.w * a1.w.dot(&(v - a1.r));
                    note(turn_to_distance(&a2, &v, &level, reach, slack).map(|q2s| {
                        for q2 in q2s.iter() {
                            found.push([turn_onto(&a1, &a2.turn_point(q2, &v), pw), q2, q3]);
                        }
                    }));
                }
            }
            Arm::Meet12(o) => {
                for q3 in turn_to_distance(&a3, &c, &o, (pw - o).norm(), slack)?.iter() {
                    let v = a3.turn_point(q3, &c);
                    note(turn_twice_onto(&a1.w, &a2.w, &o, &v, pw, slack).map(|pairs| {
                        for (q1, q2) in pairs.iter() {
                            found.push([q1, q2, q3]);
                        }
                    }));
                }
            }
            Arm::Meet23(o) => {
                for q1 in turn_to_distance(&a1, &o, pw, (c - o).norm(), slack)?.iter() {
                    let p = a1.turn_point(-q1, pw);
                    note(turn_twice_onto(&a2.w, &a3.w, &o, &c, &p, slack).map(|pairs| {
                        for (q2, q3) in pairs.iter() {
                            found.push([q1, q2, q3]);
                        }
                    }));
                }
            }
            Arm::Skew => {
                for q in self.skew_solutions(pw).iter() {
                    found.push(q);
                }
            }
        }
        let mut out: Few<ArmSolution, 8> = Few::new();
        for q in found.iter() {
            let centre = self.wrist_centre(&q);
            // Two roots polished onto one solution count once.
            let known = out.iter().any(|(p, _, _)| p.iter().zip(&q).all(|(a, b)| wrap(a - b).abs() < 1e-7));
            if (centre - pw).norm() <= ACCEPT * self.size_mm && !known {
                out.push(self.labels(q, pw));
            }
        }
        if out.is_empty() {
            let bound = if miss.is_finite() { miss } else { self.reach_excess(pw) };
            return Err(bound.max(0.0));
        }
        Ok(out)
    }

    /// How far `pw` is outside the sphere about joint 1's axis point that holds every wrist
    /// centre position, mm (0 inside it).
    fn reach_excess(&self, pw: &Vector3<f64>) -> f64 {
        let [a1, a2, a3] = [&self.axes[0], &self.axes[1], &self.axes[2]];
        let radius = (a2.r - a1.r).norm() + (a3.r - a2.r).norm() + (self.wrist - a3.r).norm();
        ((pw - a1.r).norm() - radius).max(0.0)
    }

    /// Pieper's general case: joints 2 and 3 must bring the wrist centre to the height along
    /// axis 1 and the distance from axis 1's point that `pw` has. Both conditions are linear in
    /// (cos θ2, sin θ2) with coefficients that are first harmonics of θ3; eliminating θ2 leaves
    /// `N_c² + N_s² − Δ² = 0`, an eighth-degree polynomial in `t = tan(θ3/2)`.
    fn skew_solutions(&self, pw: &Vector3<f64>) -> Few<[f64; 3], 8> {
        let [a1, a2, a3] = [self.axes[0], self.axes[1], self.axes[2]];
        let m = a2.r - a1.r;
        let (height, distance_sq) = (a1.w.dot(&(pw - a1.r)), (pw - a1.r).norm_squared());
        // x(θ3) = wrist centre − axis 2's point = x0 + xc cos θ3 + xs sin θ3.
        let y = self.wrist - a3.r;
        let y_along = a3.w * a3.w.dot(&y);
        let (x0, xc, xs) = (a3.r - a2.r + y_along, y - y_along, a3.w.cross(&y));
        let linear = |k: Vector3<f64>| Harmonic([k.dot(&x0), k.dot(&xc), k.dot(&xs)]);
        let x_sq = Harmonic([x0.norm_squared() + xc.norm_squared(), 2.0 * x0.dot(&xc), 2.0 * x0.dot(&xs)]);
        let (w12, m2) = (a1.w.dot(&a2.w), m.dot(&a2.w));
        let along2 = linear(a2.w);
        let coefficients = Coefficients {
            a1: linear(a1.w - a2.w * w12),
            b1: linear(a1.w.cross(&a2.w)),
            e1: Harmonic::constant(height - a1.w.dot(&m)).minus(&along2.scaled(w12)),
            a2: linear((m - a2.w * m2) * 2.0),
            b2: linear(m.cross(&a2.w) * 2.0),
            e2: Harmonic::constant(distance_sq - m.norm_squared()).minus(&x_sq).minus(&along2.scaled(2.0 * m2)),
        };
        let mut out = Few::new();
        for q3 in coefficients.roots() {
            let (n_c, n_s, delta) = coefficients.eliminated(q3);
            if delta.abs() <= 1e-300 {
                continue;
            }
            let q2 = (n_s * delta.signum()).atan2(n_c * delta.signum());
            let u = a2.turn_point(q2, &a3.turn_point(q3, &self.wrist));
            out.push(self.polished([turn_onto(&a1, &u, pw), q2, q3], pw));
        }
        out
    }

    /// Joints 1–3 refined by Newton's method on the wrist centre's position, to the last
    /// digits a polynomial root leaves uncertain.
    fn polished(&self, mut q: [f64; 3], pw: &Vector3<f64>) -> [f64; 3] {
        // Quadratic convergence from a simple root; near a double root (an arm close to its
        // elbow singularity) each step halves the error, hence the budget.
        for _ in 0..40 {
            let centre = self.wrist_centre(&q);
            let error = pw - centre;
            if error.norm() <= 1e-13 * self.size_mm {
                break;
            }
            // Column k: axis k (moved by the joints before it) × (centre − a point on it).
            let placed: [Axis; 3] = std::array::from_fn(|k| {
                (0..k).rev().fold(self.axes[k], |axis, earlier| {
                    let by = &self.axes[earlier];
                    Axis { w: turn(&by.w, q[earlier], &axis.w), r: by.turn_point(q[earlier], &axis.r) }
                })
            });
            let jacobian = Matrix3::from_columns(&placed.map(|a| a.w.cross(&(centre - a.r))));
            let Some(step) = jacobian.lu().solve(&error) else { break };
            q = std::array::from_fn(|k| q[k] + step[k]);
        }
        q
    }

    /// Joints 4–6 that make the rotation `w` (= R4·R5·R6); at the wrist singularity joint 4
    /// stays at `hint` and joint 6 takes the rest, and the twin half a turn away is the flip.
    fn wrist_solutions(&self, w: &Matrix3<f64>, hint: f64) -> Few<(Wrist, [f64; 3]), 2> {
        let [a4, a5, a6] = [self.axes[3].w, self.axes[4].w, self.axes[5].w];
        let mut out = Few::new();
        let Ok(pairs) = turn_twice_onto(&a4, &a5, &Vector3::zeros(), &a6, &(w * a6), 1e-9) else { return out };
        let side = if a6.x.abs() < 0.9 { Vector3::x() } else { Vector3::y() };
        let probe = a6.cross(&side).normalize();
        // (R4·R5)ᵀ·w·probe, turned back about axis 4 then 5 rather than built as matrices.
        let sixth = |q4: f64, q5: f64| {
            let rest_probe = turn(&a5, -q5, &turn(&a4, -q4, &(w * probe)));
            turn_onto(&Axis { w: a6, r: Vector3::zeros() }, &probe, &rest_probe)
        };
        let label = |q5: f64| if (self.wrist_lean + q5).sin() >= 0.0 { Wrist::NoFlip } else { Wrist::Flip };
        for (q4, q5) in pairs.iter() {
            let leaned = turn(&a5, q5, &a6);
            if a4.cross(&leaned).norm() < SINGULAR {
                let same_way = a4.dot(&leaned).signum();
                let q6 = sixth(hint, q5);
                out.push((Wrist::NoFlip, [hint, q5, q6]));
                out.push((Wrist::Flip, [hint + PI, q5, q6 - same_way * PI]));
                return out;
            }
            out.push((label(q5), [q4, q5, sixth(q4, q5)]));
        }
        out
    }
}

/// `f0 + fc cos x + fs sin x`.
#[derive(Debug, Clone, Copy)]
struct Harmonic([f64; 3]);

impl Harmonic {
    fn constant(v: f64) -> Self {
        Self([v, 0.0, 0.0])
    }
    fn at(&self, x: f64) -> f64 {
        let (s, c) = x.sin_cos();
        self.0[0] + self.0[1] * c + self.0[2] * s
    }
    fn scaled(&self, k: f64) -> Self {
        Self(self.0.map(|v| v * k))
    }
    fn minus(&self, other: &Self) -> Self {
        Self(std::array::from_fn(|i| self.0[i] - other.0[i]))
    }
    /// The numerator in `t = tan(x/2)` (the value is it over `1 + t²`), lowest power first.
    fn half_angle(&self) -> [f64; 3] {
        let [f0, fc, fs] = self.0;
        [f0 + fc, 2.0 * fs, f0 - fc]
    }
}

/// The two conditions of Pieper's general case: `a1 c2 + b1 s2 = e1`, `a2 c2 + b2 s2 = e2`.
#[derive(Debug, Clone, Copy)]
struct Coefficients {
    a1: Harmonic,
    b1: Harmonic,
    e1: Harmonic,
    a2: Harmonic,
    b2: Harmonic,
    e2: Harmonic,
}

impl Coefficients {
    /// `(N_c, N_s, Δ)` at θ3: `cos θ2 = N_c/Δ`, `sin θ2 = N_s/Δ`.
    fn eliminated(&self, q3: f64) -> (f64, f64, f64) {
        let [a1, b1, e1, a2, b2, e2] = [self.a1, self.b1, self.e1, self.a2, self.b2, self.e2].map(|h| h.at(q3));
        (e1 * b2 - e2 * b1, a1 * e2 - a2 * e1, a1 * b2 - a2 * b1)
    }

    fn residual(&self, q3: f64) -> f64 {
        let (n_c, n_s, delta) = self.eliminated(q3);
        n_c * n_c + n_s * n_s - delta * delta
    }

    /// The real roots θ3 of the residual: the polynomial's real roots (and θ3 = π, where
    /// `t` is infinite), each polished by Newton's method on the residual itself.
    fn roots(&self) -> Vec<f64> {
        let product = |p: [f64; 3], q: [f64; 3]| -> [f64; 5] {
            let mut r = [0.0; 5];
            for (i, a) in p.iter().enumerate() {
                for (j, b) in q.iter().enumerate() {
                    r[i + j] += a * b;
                }
            }
            r
        };
        let difference = |p: [f64; 5], q: [f64; 5]| -> [f64; 5] { std::array::from_fn(|i| p[i] - q[i]) };
        let [a1, b1, e1, a2, b2, e2] = [self.a1, self.b1, self.e1, self.a2, self.b2, self.e2].map(|h| h.half_angle());
        let n_c = difference(product(e1, b2), product(e2, b1));
        let n_s = difference(product(a1, e2), product(a2, e1));
        let delta = difference(product(a1, b2), product(a2, b1));
        let mut poly = [0.0f64; 9];
        for (i, j) in (0..5).flat_map(|i| (0..5).map(move |j| (i, j))) {
            poly[i + j] += n_c[i] * n_c[j] + n_s[i] * n_s[j] - delta[i] * delta[j];
        }
        let mut candidates: Vec<f64> = real_roots(&poly).into_iter().map(|t| 2.0 * t.atan()).collect();
        candidates.push(PI);
        let mut roots: Vec<f64> = Vec::with_capacity(candidates.len());
        for mut q3 in candidates {
            for _ in 0..20 {
                let h = 1e-7;
                let (f, slope) = (self.residual(q3), (self.residual(q3 + h) - self.residual(q3 - h)) / (2.0 * h));
                if slope == 0.0 || !slope.is_finite() {
                    break;
                }
                let step = f / slope;
                q3 -= step.clamp(-0.1, 0.1);
                if step.abs() < 1e-15 {
                    break;
                }
            }
            if !roots.iter().any(|r| (wrap(r - q3)).abs() < 1e-9) {
                roots.push(q3);
            }
        }
        roots
    }
}

/// The real (or nearly real) roots of `Σ c_i tⁱ`, by the eigenvalues of its companion
/// matrix.
fn real_roots(coefficients: &[f64; 9]) -> Vec<f64> {
    let scale = coefficients.iter().fold(0.0f64, |m, c| m.max(c.abs()));
    let Some(degree) = coefficients.iter().rposition(|c| c.abs() > 1e-12 * scale) else { return Vec::new() };
    if degree == 0 {
        return Vec::new();
    }
    let lead = coefficients[degree];
    let companion = DMatrix::from_fn(degree, degree, |r, c| {
        if r == 0 {
            -coefficients[degree - 1 - c] / lead
        } else if r == c + 1 {
            1.0
        } else {
            0.0
        }
    });
    companion.complex_eigenvalues().iter().filter(|z| z.im.abs() <= 1e-3 * (1.0 + z.re.abs())).map(|z| z.re).collect()
}

impl Robot {
    /// Every closed-form solution for the TCP `target` (world frame) within the joint limits,
    /// including the 2π-equivalents that joints with more than a full turn of range allow.
    /// At the wrist singularity (axes 4 and 6 aligned) only their combined turn is defined:
    /// joint 4 is then kept at `wrist_hint` (rad) and joint 6 takes the rest.
    pub fn ik_analytic(&self, target: &Pose, wrist_hint: f64) -> Result<Vec<AnalyticSolution>, KinError> {
        if !target.is_finite() {
            return Err(KinError::NotAPose { problem: crate::PoseProblem::NotFinite });
        }
        let form = self
            .closed_form
            .as_ref()
            .map_err(|reason| KinError::NoAnalyticSolution { robot: self.name.clone(), reason: reason.clone() })?;
        let mounting = &self.mounting;
        let flange = mounting.base.inverse().compose(target).compose(&mounting.tool.inverse());
        let pw = flange.transform_point(&form.wrist_in_flange);
        let arms = form.arm_solutions(&pw).map_err(|distance_mm| KinError::OutOfReach { distance_mm })?;
        let mut out = Vec::with_capacity(16);
        let mut outside = 0;
        let rank = |s: &ArmSolution| (s.1 == Shoulder::Back, s.2 == Elbow::Down);
        let mut ordered: Vec<ArmSolution> = arms.iter().collect();
        ordered.sort_by_key(rank);
        for (q123, shoulder, elbow) in ordered {
            let r123 = (0..3).fold(Matrix3::<f64>::identity(), |r, k| r * rotation(&form.axes[k].w, q123[k]));
            let w = r123.transpose() * flange.rotation * form.zero_flange_t;
            let wrists = form.wrist_solutions(&w, wrist_hint);
            // No flip first, then flip.
            let ordered_wrists = [false, true]
                .into_iter()
                .flat_map(|flip| wrists.iter().filter(move |(wrist, _)| (*wrist == Wrist::Flip) == flip));
            for (wrist, q456) in ordered_wrists {
                let q: JointVector = std::array::from_fn(|i| wrap(if i < 3 { q123[i] } else { q456[i - 3] }));
                let (e_pos, e_rot) = pose_error(&self.tcp_pose(&q), target);
                if e_pos > ACCEPT * form.size_mm || e_rot > ACCEPT {
                    continue;
                }
                let before = out.len();
                self.push_equivalents(q, Configuration { shoulder, elbow, wrist }, &mut out);
                if out.len() == before {
                    outside += 1;
                }
            }
        }
        if out.is_empty() {
            return Err(KinError::NoSolutionWithinLimits { outside });
        }
        Ok(out)
    }

    /// The closed-form solution nearest `seed` (largest joint difference, then sum of squares).
    pub fn ik_analytic_nearest(&self, target: &Pose, seed: &JointVector) -> Result<AnalyticSolution, KinError> {
        let solutions = self.ik_analytic(target, seed[3])?;
        let distance = |s: &AnalyticSolution| {
            let d = s.q.iter().zip(seed).map(|(a, b)| (a - b).abs());
            (d.clone().fold(0.0, f64::max), d.map(|v| v * v).sum::<f64>())
        };
        solutions
            .into_iter()
            .min_by(|a, b| distance(a).partial_cmp(&distance(b)).unwrap_or(std::cmp::Ordering::Equal))
            .ok_or(KinError::NoSolutionWithinLimits { outside: 0 })
    }

    /// Pushes `q` and every variant with joints shifted by ±2π that lies within the limits.
    fn push_equivalents(&self, q: JointVector, configuration: Configuration, out: &mut Vec<AnalyticSolution>) {
        let mut choices = [[0.0f64; 3]; DOF];
        let mut counts = [0usize; DOF];
        for i in 0..DOF {
            for shift in [0.0, 2.0 * PI, -2.0 * PI] {
                let v = q[i] + shift;
                if self.joints[i].within_limits(v) {
                    choices[i][counts[i]] = v;
                    counts[i] += 1;
                }
            }
            if counts[i] == 0 {
                return;
            }
        }
        let total: usize = counts.iter().product();
        for mut n in 0..total {
            let q = std::array::from_fn(|i| {
                let v = choices[i][n % counts[i]];
                n /= counts[i];
                v
            });
            out.push(AnalyticSolution { q, configuration });
        }
    }
}

/// Wraps an angle into (−π, π].
fn wrap(a: f64) -> f64 {
    // The angles here come from atan2/asin plus at most a few half turns: a loop of whole
    // turns is exact where `rem_euclid` (an fmod call) costs ~10 ns each.
    if !a.is_finite() {
        return a;
    }
    let mut w = a;
    if w.abs() > 8.0 * PI {
        w = (w + PI).rem_euclid(2.0 * PI) - PI;
    }
    while w > PI {
        w -= 2.0 * PI;
    }
    while w <= -PI {
        w += 2.0 * PI;
    }
    w
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_q(robot: &Robot, rng: &mut ChaCha8Rng) -> JointVector {
        std::array::from_fn(|i| rng.random_range(robot.joints()[i].min_rad..=robot.joints()[i].max_rad))
    }

    #[test]
    fn every_solution_reaches_the_pose_and_one_is_the_original() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..2000 {
            let q = random_q(&robot, &mut rng);
            let target = robot.tcp_pose(&q);
            let solutions = robot.ik_analytic(&target, q[3]).unwrap();
            for s in &solutions {
                let (ep, eo) = pose_error(&robot.tcp_pose(&s.q), &target);
                assert!(ep < 1e-6 && eo < 1e-8, "{q:?} -> {s:?}: {ep} mm {eo} rad");
                assert!(robot.check_limits(&s.q).is_ok());
            }
            let nearest = robot.ik_analytic_nearest(&target, &q).unwrap();
            let d = nearest.q.iter().zip(&q).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            assert!(d < 1e-6, "{q:?} nearest {nearest:?}");
        }
    }

    #[test]
    fn a_general_pose_has_eight_configurations() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let target = Pose::from_xyz_rpy(600.0, 200.0, 900.0, 10.0, 30.0, 40.0);
        let mut robot_free = robot.clone();
        for i in 0..DOF {
            robot_free.set_joint_limits(i, -PI, PI).unwrap();
        }
        let solutions = robot_free.ik_analytic(&target, 0.0).unwrap();
        let labels: std::collections::HashSet<_> = solutions.iter().map(|s| s.configuration).collect();
        assert_eq!(labels.len(), 8);
    }

    #[test]
    fn wrist_singularity_keeps_the_hint() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let target = robot.tcp_pose(&[0.0; 6]);
        let s = robot.ik_analytic_nearest(&target, &[0.0; 6]).unwrap();
        assert!(s.q.iter().all(|v| v.abs() < 1e-9), "{s:?}");
    }

    #[test]
    fn out_of_reach_says_how_far() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let e = robot.ik_analytic(&Pose::from_xyz_rpy(3000.0, 0.0, 665.0, 0.0, 90.0, 0.0), 0.0).unwrap_err();
        let KinError::OutOfReach { distance_mm } = e else { panic!("{e:?}") };
        assert!((distance_mm - (3000.0 - 100.0 - 1230.0)).abs() < 1e-6, "{distance_mm}");
    }

    #[test]
    fn kraft_is_refused_with_the_reason() {
        let robot = Robot::builtin("kraft").unwrap();
        let e = robot.ik_analytic(&robot.tcp_pose(&robot.home()), 0.0).unwrap_err().to_string();
        assert!(e.contains("kraft") && e.contains("numeric"), "{e}");
        assert!(e.contains("axes 4 and 5 are 132.16 mm apart"), "{e}");
    }

    #[test]
    fn wrap_keeps_angles_in_half_open_range() {
        for a in [-3.0 * PI, -PI, 0.0, PI, 3.0 * PI, 7.0] {
            let w = wrap(a);
            assert!(w > -PI && w <= PI, "{a} -> {w}");
            assert!(((w - a) / (2.0 * PI)).fract().abs() < 1e-12 || ((w - a) / (2.0 * PI)).fract().abs() > 1.0 - 1e-12);
        }
    }
}
