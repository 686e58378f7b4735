//! §6.4.1: two spheres meet when `d(O1, O2) ≤ r1 + r2 + safety` (eq. 6.8, with the printed
//! inequality turned the right way round). Every other test of the thesis ends here.

use super::cover::Ball;

#[inline]
pub(crate) fn sphere_sphere(a: &Ball, b: &Ball, safety_mm: f64) -> bool {
    let reach = a.radius + b.radius + safety_mm;
    (a.centre - b.centre).norm_squared() <= reach * reach
}
