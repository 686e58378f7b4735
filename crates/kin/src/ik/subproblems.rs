//! The Paden–Kahan subproblems (Murray, Li and Sastry, §3.3): the angles that turn given
//! points onto given points about known axes. The closed-form inverse is built from them.

use nalgebra::{Matrix3, Vector3};

/// Below this a length (mm) or a sine counts as zero.
const TINY: f64 = 1e-12;

/// A rotation axis: a unit direction through a point (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Axis {
    pub w: Vector3<f64>,
    pub r: Vector3<f64>,
}

/// At most `N` answers, without allocating.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Few<T: Copy, const N: usize> {
    items: [Option<T>; N],
}

impl<T: Copy, const N: usize> Few<T, N> {
    pub fn new() -> Self {
        Self { items: [None; N] }
    }
    /// Adds `item`; a full set keeps what it has.
    pub fn push(&mut self, item: T) {
        if let Some(slot) = self.items.iter_mut().find(|s| s.is_none()) {
            *slot = Some(item);
        }
    }
    pub fn iter(&self) -> impl Iterator<Item = T> + '_ {
        self.items.iter().flatten().copied()
    }
    pub fn is_empty(&self) -> bool {
        self.items[0].is_none()
    }
}

/// `R(w, θ)·v` by Rodrigues' formula.
pub(crate) fn turn(w: &Vector3<f64>, angle: f64, v: &Vector3<f64>) -> Vector3<f64> {
    let (s, c) = angle.sin_cos();
    let along = w * w.dot(v);
    along + (v - along) * c + w.cross(v) * s
}

/// The rotation matrix `R(w, θ)`.
pub(crate) fn rotation(w: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    let k = w.cross_matrix();
    Matrix3::identity() + k * s + k * k * (1.0 - c)
}

impl Axis {
    /// The point `p` turned by `angle` about the axis.
    pub fn turn_point(&self, angle: f64, p: &Vector3<f64>) -> Vector3<f64> {
        self.r + turn(&self.w, angle, &(p - self.r))
    }

    /// The part of `p − r` normal to the axis.
    fn normal_part(&self, p: &Vector3<f64>) -> Vector3<f64> {
        let u = p - self.r;
        u - self.w * self.w.dot(&u)
    }
}

/// Subproblem 1: the angle that turns `p` onto `q` about `axis` (the best one when they do
/// not lie on one circle about it).
pub(crate) fn turn_onto(axis: &Axis, p: &Vector3<f64>, q: &Vector3<f64>) -> f64 {
    let (u, v) = (axis.normal_part(p), axis.normal_part(q));
    axis.w.dot(&u.cross(&v)).atan2(u.dot(&v))
}

/// The solutions of `a cos x + b sin x = c`; when `a = b = 0` and `c = 0`, `{0, π}` (any angle
/// does: the two stand for its branches). `Err` is how far `c` lies beyond reach.
pub(crate) fn trigonometric(a: f64, b: f64, c: f64, slack: f64) -> Result<Few<f64, 2>, f64> {
    let rho = a.hypot(b);
    let mut out = Few::new();
    if rho <= TINY {
        if c.abs() > slack {
            return Err(c.abs());
        }
        out.push(0.0);
        out.push(std::f64::consts::PI);
        return Ok(out);
    }
    if c.abs() > rho + slack {
        return Err(c.abs() - rho);
    }
    let (phi, spread) = (b.atan2(a), (c / rho).clamp(-1.0, 1.0).acos());
    out.push(phi + spread);
    if spread > 0.0 {
        out.push(phi - spread);
    }
    Ok(out)
}

/// Subproblem 3: the angles θ with `|R(axis, θ)·p − q| = δ`. `Err` is how far δ lies outside
/// the distances the turn can give, mm.
pub(crate) fn turn_to_distance(
    axis: &Axis,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
    delta: f64,
    slack: f64,
) -> Result<Few<f64, 2>, f64> {
    let (u, v) = (axis.normal_part(p), axis.normal_part(q));
    let height = axis.w.dot(&(p - q));
    let in_plane_sq = delta * delta - height * height;
    let (nu, nv) = (u.norm(), v.norm());
    let mut out = Few::new();
    if in_plane_sq < -slack * slack.max(delta) {
        return Err(height.abs() - delta);
    }
    let in_plane = in_plane_sq.max(0.0).sqrt();
    if nu <= TINY || nv <= TINY {
        // p (or q) on the axis: the distance does not depend on θ.
        let fixed = (u - v).norm();
        if (fixed - in_plane).abs() > slack {
            return Err((fixed - in_plane).abs());
        }
        out.push(0.0);
        return Ok(out);
    }
    let (low, high) = ((nu - nv).abs(), nu + nv);
    if in_plane > high + slack {
        return Err(in_plane - high);
    }
    if in_plane < low - slack {
        return Err(low - in_plane);
    }
    let theta0 = axis.w.dot(&u.cross(&v)).atan2(u.dot(&v));
    let spread = ((nu * nu + nv * nv - in_plane * in_plane) / (2.0 * nu * nv)).clamp(-1.0, 1.0).acos();
    out.push(theta0 + spread);
    if spread > 0.0 {
        out.push(theta0 - spread);
    }
    Ok(out)
}

/// Subproblem 2: the angle pairs `(θ1, θ2)` with `R(a1, θ1)·R(a2, θ2)·p = q`, for two axes
/// through one point `centre`. `Err` is how far `q` is from where the turns can take `p`.
pub(crate) fn turn_twice_onto(
    a1: &Vector3<f64>,
    a2: &Vector3<f64>,
    centre: &Vector3<f64>,
    p: &Vector3<f64>,
    q: &Vector3<f64>,
    slack: f64,
) -> Result<Few<(f64, f64), 2>, f64> {
    let (u, v) = (p - centre, q - centre);
    let cos12 = a1.dot(a2);
    let cross = a1.cross(a2);
    let sin_sq = cross.norm_squared();
    let mut out = Few::new();
    // R(a2)·u keeps its component along a2, and R(a1)ᵀ·v its component along a1.
    let alpha = (cos12 * a2.dot(&u) - a1.dot(&v)) / (cos12 * cos12 - 1.0);
    let beta = (cos12 * a1.dot(&v) - a2.dot(&u)) / (cos12 * cos12 - 1.0);
    let gamma_sq = (u.norm_squared() - alpha * alpha - beta * beta - 2.0 * alpha * beta * cos12) / sin_sq;
    if gamma_sq < -slack * slack.max(1.0) || !gamma_sq.is_finite() {
        return Err((u.norm() - v.norm()).abs().max(gamma_sq.abs().sqrt().min(u.norm())));
    }
    let gamma = gamma_sq.max(0.0).sqrt();
    let first = Axis { w: *a1, r: *centre };
    let second = Axis { w: *a2, r: *centre };
    let branches = [gamma, -gamma];
    for g in &branches[..if gamma > 0.0 { 2 } else { 1 }] {
        let z = centre + a1 * alpha + a2 * beta + cross * *g;
        out.push((turn_onto(&first, &z, q), turn_onto(&second, p, &z)));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axis(w: [f64; 3], r: [f64; 3]) -> Axis {
        Axis { w: Vector3::from(w).normalize(), r: Vector3::from(r) }
    }

    #[test]
    fn subproblem_1_finds_the_turn() {
        let a = axis([1.0, 2.0, -0.5], [3.0, -1.0, 2.0]);
        let p = Vector3::new(10.0, 4.0, -7.0);
        let q = a.turn_point(1.234, &p);
        assert!((turn_onto(&a, &p, &q) - 1.234).abs() < 1e-12);
    }

    #[test]
    fn subproblem_3_finds_both_turns() {
        let a = axis([0.3, -0.4, 1.0], [1.0, 2.0, 3.0]);
        let (p, q) = (Vector3::new(40.0, -20.0, 15.0), Vector3::new(-30.0, 25.0, 60.0));
        let delta = (a.turn_point(0.7, &p) - q).norm();
        let found: Vec<f64> = turn_to_distance(&a, &p, &q, delta, 1e-9).unwrap().iter().collect();
        assert_eq!(found.len(), 2);
        for t in &found {
            assert!(((a.turn_point(*t, &p) - q).norm() - delta).abs() < 1e-9);
        }
        assert!(found.iter().any(|t| (t - 0.7).abs() < 1e-9 || (t - 0.7 - std::f64::consts::TAU).abs() < 1e-9));
        assert!(turn_to_distance(&a, &p, &q, 1e4, 1e-9).is_err());
    }

    #[test]
    fn subproblem_2_finds_both_pairs() {
        let (a1, a2) = (Vector3::new(0.0, 0.0, 1.0), Vector3::new(1.0, 1.0, 0.3).normalize());
        let centre = Vector3::new(5.0, -3.0, 2.0);
        let p = Vector3::new(20.0, 7.0, -4.0);
        let q = Axis { w: a1, r: centre }.turn_point(-0.8, &Axis { w: a2, r: centre }.turn_point(2.1, &p));
        let pairs: Vec<(f64, f64)> = turn_twice_onto(&a1, &a2, &centre, &p, &q, 1e-9).unwrap().iter().collect();
        assert_eq!(pairs.len(), 2);
        for (t1, t2) in &pairs {
            let got = Axis { w: a1, r: centre }.turn_point(*t1, &Axis { w: a2, r: centre }.turn_point(*t2, &p));
            assert!((got - q).norm() < 1e-9);
        }
        assert!(pairs.iter().any(|(t1, t2)| (t1 + 0.8).abs() < 1e-9 && (t2 - 2.1).abs() < 1e-9));
    }

    #[test]
    fn trigonometric_equation() {
        let (a, b) = (2.0, -3.0);
        let c = a * 0.4f64.cos() + b * 0.4f64.sin();
        let found: Vec<f64> = trigonometric(a, b, c, 1e-12).unwrap().iter().collect();
        for x in &found {
            assert!((a * x.cos() + b * x.sin() - c).abs() < 1e-12);
        }
        assert!(found.iter().any(|x| (x - 0.4).abs() < 1e-12));
        assert_eq!(trigonometric(a, b, 10.0, 1e-12).unwrap_err(), 10.0 - 13f64.sqrt());
    }

    #[test]
    fn rotations_agree() {
        let w = Vector3::new(0.2, -0.9, 0.4).normalize();
        let v = Vector3::new(3.0, 1.0, -2.0);
        assert!((rotation(&w, 0.9) * v - turn(&w, 0.9, &v)).norm() < 1e-12);
    }
}
