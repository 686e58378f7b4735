//! The thesis's refinement of a primitive (§6.4), built once per solid in its own frame.
//!
//! Every level covers the one above it, so that a test that finds the covers apart has
//! proved the solids apart (the refinement never reports "free" for solids that meet):
//! - a **box** is cut along its longest side into `n` cylinders, `n = ⌈middle / smallest⌉`
//!   (at most [`MAX_SLICES`]), laid side by side along its middle side (§6.4.3). Each stands
//!   for a slab `smallest × middle/n × longest`; its radius is half the slab's cross-section
//!   diagonal, `½√(t² + w²)`, so it holds the slab. With `n` chosen so that `w ≤ t` the radius
//!   is at most `t/√2`, close to the thesis's `t/2`;
//! - a **cylinder** (a primitive or a box's slice) of radius `R` and length `h` is cut into
//!   `n = ⌈h / R⌉` balls (at most [`MAX_BALLS`]) spaced `s = h/n` along its axis, each of
//!   radius `√(R² + (s/2)²)`: the ball at the middle of a section of length `s` holds that
//!   section's disc edges (§6.4.4). A disc (h = 0) is one ball of radius `R`.

use nalgebra::Vector3;

use crate::{Envelope, Shape};

/// Slices a box is cut into, at most: a plate far thinner than it is wide gets wider slices.
pub const MAX_SLICES: usize = 64;
/// Balls a cylinder is cut into, at most.
pub const MAX_BALLS: usize = 64;

/// A sphere of the refinement.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Ball {
    pub centre: Vector3<f64>,
    pub radius: f64,
}

/// A cylinder that stands for a cylinder primitive or for a slice of a box: its axis
/// segment, radius, envelope and the balls that cover it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct CoverCylinder {
    pub base: Vector3<f64>,
    pub top: Vector3<f64>,
    pub radius: f64,
    pub envelope: Envelope,
    pub balls: Vec<Ball>,
}

/// A primitive as the thesis's tests see it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Cover {
    Sphere(Ball),
    Cylinder(CoverCylinder),
    Box(Vec<CoverCylinder>),
}

/// `⌈length / unit⌉`, at least 1 and at most `max`; the most when `unit` is 0.
fn pieces(length: f64, unit: f64, max: usize) -> usize {
    if unit <= 0.0 {
        return max;
    }
    // The ratio is finite and non-negative here; the float-to-int cast saturates.
    ((length / unit).ceil() as usize).clamp(1, max)
}

impl CoverCylinder {
    pub fn new(base: Vector3<f64>, top: Vector3<f64>, radius: f64) -> Self {
        let axis = top - base;
        let length = axis.norm();
        let n = pieces(length, radius, MAX_BALLS);
        let step = axis / n as f64;
        let ball_radius = (radius * radius + step.norm_squared() / 4.0).sqrt();
        let balls = (0..n).map(|i| Ball { centre: base + step * (i as f64 + 0.5), radius: ball_radius }).collect();
        let envelope = Envelope::new((base + top) / 2.0, 0.5 * (length * length + 4.0 * radius * radius).sqrt());
        Self { base, top, radius, envelope, balls }
    }
}

impl Cover {
    pub fn of(shape: &Shape) -> Cover {
        match *shape {
            Shape::Sphere { radius_mm } => Cover::Sphere(Ball { centre: Vector3::zeros(), radius: radius_mm }),
            Shape::Cylinder { radius_mm, height_mm } => {
                Cover::Cylinder(CoverCylinder::new(Vector3::zeros(), Vector3::new(0.0, 0.0, height_mm), radius_mm))
            }
            Shape::Box { x_mm, y_mm, z_mm } => Cover::Box(slices([x_mm, y_mm, z_mm])),
        }
    }
}

/// Axes of a box from its longest side to its smallest (ties in x, y, z order).
pub(crate) fn axes_by_size(dims: [f64; 3]) -> [usize; 3] {
    let mut order = [0, 1, 2];
    order.sort_by(|&a, &b| dims[b].total_cmp(&dims[a]));
    order
}

fn slices(dims: [f64; 3]) -> Vec<CoverCylinder> {
    let [long, middle, small] = axes_by_size(dims);
    let unit = |axis: usize| Vector3::ith(axis, 1.0);
    let n = pieces(dims[middle], dims[small], MAX_SLICES);
    let width = dims[middle] / n as f64;
    let radius = 0.5 * (dims[small] * dims[small] + width * width).sqrt();
    (0..n)
        .map(|i| {
            let base = unit(small) * (dims[small] / 2.0) + unit(middle) * (width * (i as f64 + 0.5));
            CoverCylinder::new(base, base + unit(long) * dims[long], radius)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every corner of every slab of the box lies in some slice cylinder.
    #[test]
    fn box_slices_hold_the_box() {
        for dims in
            [[13.0, 500.0, 1000.0], [100.0, 100.0, 100.0], [0.0, 30.0, 40.0], [5.0, 0.0, 0.0], [710.0, 180.0, 160.0]]
        {
            let slices = slices(dims);
            let mut rng = 0x2545F4914F6CDD1Du64;
            for _ in 0..2000 {
                let p = Vector3::from_fn(|i, _| {
                    rng ^= rng << 13;
                    rng ^= rng >> 7;
                    rng ^= rng << 17;
                    dims[i] * (rng % 10_001) as f64 / 10_000.0
                });
                let held = slices.iter().any(|c| {
                    let axis = c.top - c.base;
                    let t = if axis.norm_squared() > 0.0 {
                        ((p - c.base).dot(&axis) / axis.norm_squared()).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    (p - (c.base + axis * t)).norm() <= c.radius + 1e-9
                });
                assert!(held, "{dims:?}: {p:?}");
            }
        }
    }

    /// Every point of a cylinder lies in some ball.
    #[test]
    fn balls_hold_the_cylinder() {
        for (r, h) in [(15.0, 20.0), (5.0, 120.0), (100.0, 0.0), (2.0, 1000.0), (0.0, 10.0)] {
            let c = CoverCylinder::new(Vector3::zeros(), Vector3::new(0.0, 0.0, h), r);
            for i in 0..=40 {
                for k in 0..16 {
                    let a = f64::from(k) * std::f64::consts::TAU / 16.0;
                    let p = Vector3::new(r * a.cos(), r * a.sin(), h * f64::from(i) / 40.0);
                    assert!(c.balls.iter().any(|b| (p - b.centre).norm() <= b.radius + 1e-9), "r={r} h={h} {p:?}");
                }
            }
        }
    }

    #[test]
    fn thin_plates_use_few_wide_slices_and_discs_one_ball() {
        assert_eq!(slices([13.0, 500.0, 1000.0]).len(), 39);
        assert_eq!(slices([0.0, 500.0, 1000.0]).len(), MAX_SLICES);
        assert_eq!(CoverCylinder::new(Vector3::zeros(), Vector3::zeros(), 15.0).balls.len(), 1);
    }
}
