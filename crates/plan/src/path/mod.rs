//! Cartesian paths of one task segment (§5.1.1): where the TCP goes between the segment's
//! start and its target, as a function of a parameter `t ∈ [0, 1]`.
//!
//! A line is sampled evenly along its length, a semicircle evenly along its diameter (as the
//! thesis, whose wrist branches depend on it), and the arcs and circles that go beyond the
//! thesis evenly in angle.

mod arc;
mod plane;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

pub use arc::{Arc, Spacing};
pub use plane::{Direction, Plane};

/// The shape of a segment's path, as written in a task file: `"linear"`,
/// `{ semicircle = { plane = "xy", direction = "+" } }`, `{ arc = { via = [x, y, z] } }` or
/// `{ circle = { centre = [x, y, z], plane = "yz", direction = "-" } }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", deny_unknown_fields)]
pub enum PathKind {
    /// A straight line (eq. 5.1).
    Linear,
    /// Half a circle whose diameter runs from the start to the target within `plane`; the
    /// coordinate normal to the plane varies linearly (eq. 5.5, the thesis's "var. Z").
    Semicircle { plane: Plane, direction: Direction },
    /// The circle through the start, `via_mm` and the target.
    Arc {
        #[serde(rename = "via")]
        via_mm: [f64; 3],
    },
    /// A full turn about `centre_mm` in a plane parallel to `plane` through the start.
    Circle {
        #[serde(rename = "centre")]
        centre_mm: [f64; 3],
        plane: Plane,
        direction: Direction,
    },
}

/// Why a path's geometry cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PathProblem {
    #[error("the semicircle's diameter is zero (the target is the start)")]
    ZeroDiameter,
    #[error("the semicircle's diameter lies off the {} plane (start and target differ only along its normal)", plane.name())]
    DiameterOffPlane { plane: Plane },
    #[error("the start, via point and target are collinear or coincide")]
    Collinear,
    #[error("a full circle ends where it starts, but the target is {gap_mm:.3} mm from the start")]
    CircleNotClosed { gap_mm: f64 },
    #[error("the circle's radius is zero (the start is its centre)")]
    ZeroRadius,
}

/// A path made concrete between two positions.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PositionPath {
    Line { start_mm: Vector3<f64>, end_mm: Vector3<f64> },
    Arc(Arc),
}

impl PositionPath {
    /// Builds the path from `start_mm` to `end_mm`, checking its geometry.
    pub fn new(kind: &PathKind, start_mm: Vector3<f64>, end_mm: Vector3<f64>) -> Result<Self, PathProblem> {
        Ok(match *kind {
            PathKind::Linear => PositionPath::Line { start_mm, end_mm },
            PathKind::Semicircle { plane, direction } => {
                PositionPath::Arc(Arc::semicircle(start_mm, end_mm, plane, direction)?)
            }
            PathKind::Arc { via_mm } => PositionPath::Arc(Arc::through(start_mm, via_mm.into(), end_mm)?),
            PathKind::Circle { centre_mm, plane, direction } => {
                PositionPath::Arc(Arc::full_circle(start_mm, end_mm, centre_mm.into(), plane, direction)?)
            }
        })
    }

    /// Position at `t ∈ [0, 1]`, mm.
    pub fn position_at(&self, t: f64) -> Vector3<f64> {
        match self {
            PositionPath::Line { start_mm, end_mm } => start_mm + (end_mm - start_mm) * t,
            PositionPath::Arc(arc) => arc.position_at(t),
        }
    }

    /// True for arcs and circles, whose deviation budget is larger than a line's.
    pub fn is_curved(&self) -> bool {
        matches!(self, PositionPath::Arc(_))
    }

    /// Distance from `p_mm` to the path, mm.
    ///
    /// A line's is exact. An arc's comes from a scan of the whole arc followed by
    /// golden-section refinement around the best sample; `t_lo..t_hi`, the parameter window
    /// where the point is expected, is scanned more finely, since that is where the nearest
    /// point nearly always lies.
    pub fn distance_mm(&self, p_mm: &Vector3<f64>, t_lo: f64, t_hi: f64) -> f64 {
        match self {
            PositionPath::Line { start_mm, end_mm } => {
                let d = end_mm - start_mm;
                let len2 = d.norm_squared();
                let t = if len2 > 0.0 { ((p_mm - start_mm).dot(&d) / len2).clamp(0.0, 1.0) } else { 0.0 };
                (p_mm - (start_mm + d * t)).norm()
            }
            PositionPath::Arc(_) => {
                let dist = |t: f64| (self.position_at(t) - p_mm).norm();
                const WHOLE: usize = 64;
                const LOCAL: usize = 16;
                let whole = (0..=WHOLE).map(|i| (i as f64 / WHOLE as f64, 1.0 / WHOLE as f64));
                let width = (t_hi - t_lo).max(1e-6);
                let local = (0..=LOCAL)
                    .map(|i| ((t_lo + width * i as f64 / LOCAL as f64).clamp(0.0, 1.0), width / LOCAL as f64));
                let (t0, step) = whole
                    .chain(local)
                    .min_by(|a, b| dist(a.0).total_cmp(&dist(b.0)))
                    .unwrap_or((0.0, 1.0 / WHOLE as f64));
                golden_min(dist, (t0 - step).max(0.0), (t0 + step).min(1.0))
            }
        }
    }
}

/// Minimum of a unimodal `f` on `[a, b]` by golden-section search.
fn golden_min(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    const INV_PHI: f64 = 0.618_033_988_749_894_9;
    let mut c = b - (b - a) * INV_PHI;
    let mut d = a + (b - a) * INV_PHI;
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..40 {
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - (b - a) * INV_PHI;
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + (b - a) * INV_PHI;
            fd = f(d);
        }
    }
    f(a).min(f(b)).min(fc).min(fd)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_distance_is_perpendicular_inside_and_to_the_ends_outside() {
        let path = PositionPath::Line { start_mm: Vector3::zeros(), end_mm: Vector3::new(100.0, 0.0, 0.0) };
        assert!((path.distance_mm(&Vector3::new(50.0, 3.0, 4.0), 0.0, 1.0) - 5.0).abs() < 1e-12);
        assert!((path.distance_mm(&Vector3::new(-3.0, 4.0, 0.0), 0.0, 1.0) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn arc_distance_finds_the_nearest_point() {
        let start = Vector3::new(500.0, 0.0, 1495.0);
        let end = Vector3::new(850.0, 0.0, 1495.0);
        let path =
            PositionPath::new(&PathKind::Semicircle { plane: Plane::Xy, direction: Direction::Positive }, start, end)
                .unwrap();
        // A point 2 mm outside the circle at 60°.
        let c = Vector3::new(675.0, 0.0, 1495.0);
        let a = 120f64.to_radians();
        let p = c + Vector3::new(a.cos(), a.sin(), 0.0) * 177.0;
        let d = path.distance_mm(&p, 0.3, 0.4);
        assert!((d - 2.0).abs() < 1e-6, "{d}");
    }
}
