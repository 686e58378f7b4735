//! Pseudoinverses of the Jacobian (§4.6.1, Annex III).

use nalgebra::{Const, DefaultAllocator, DimMin, SMatrix, SVector, allocator::Allocator};

/// Relative threshold under which Greville's `c_k` (and `a_1`) count as zero.
pub const GREVILLE_TOLERANCE: f64 = 1e-10;

/// The Moore–Penrose pseudoinverse by Greville's recursive method (Annex III, eqs. III.1–III.4),
/// one column at a time:
///
/// - `A_1⁺ = a_1ᵀ / (a_1ᵀ a_1)`, or `0` if `a_1 = 0`;
/// - `d_k = A_{k−1}⁺ a_k`, `c_k = a_k − A_{k−1} d_k`;
/// - `b_k = (c_kᵀ c_k)⁻¹ c_kᵀ` when `c_k ≠ 0`, else `b_k = (1 + d_kᵀ d_k)⁻¹ d_kᵀ A_{k−1}⁺`
///   (the thesis prints the two cases swapped and `1 −`; this is Greville's form);
/// - `A_k⁺ = [A_{k−1}⁺ − d_k b_k ; b_k]`.
///
/// A column counts as zero when its norm is below [`GREVILLE_TOLERANCE`] times the largest
/// column norm of `A`, which keeps rank decisions independent of the units of the rows.
/// Allocation-free.
pub fn greville<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>) -> SMatrix<f64, C, R> {
    let scale = (0..C).map(|k| a.column(k).norm()).fold(0.0, f64::max);
    let zero = GREVILLE_TOLERANCE * scale;
    // Rows 0..k of `pinv` hold A_k⁺; the rest stay zero, so `pinv * a_k` is `A_{k-1}⁺ a_k`
    // and `a * d` with d's tail zero is `A_{k−1} d`.
    let mut pinv = SMatrix::<f64, C, R>::zeros();
    if scale == 0.0 {
        return pinv;
    }
    let a1 = a.column(0);
    let n1 = a1.norm_squared();
    if n1.sqrt() > zero {
        pinv.row_mut(0).copy_from(&(a1.transpose() / n1));
    }
    for k in 1..C {
        let ak = a.column(k);
        let d: SVector<f64, C> = pinv * ak;
        let c: SVector<f64, R> = ak - a * d;
        let b = if c.norm() > zero {
            c.transpose() / c.norm_squared()
        } else {
            (d.transpose() * pinv) / (1.0 + d.norm_squared())
        };
        for i in 0..k {
            let updated = pinv.row(i) - d[i] * b;
            pinv.row_mut(i).copy_from(&updated);
        }
        pinv.row_mut(k).copy_from(&b);
    }
    pinv
}

/// Convergence threshold of the SVD, relative to the largest entry.
const SVD_EPSILON: f64 = 1e-13;

/// Most sweeps the SVD may take, so that no call runs unbounded inside a control cycle (a
/// 6×6 Jacobian converges in a few dozen).
pub const SVD_MAX_ITERATIONS: usize = 500;

/// Damped least-squares inverse by SVD: `V · diag(σ / (σ² + λ²)) · Uᵀ`. With `λ = 0` it is the
/// Moore–Penrose pseudoinverse (singular values below 1e-12·σ_max dropped); with `λ > 0` it
/// trades accuracy for bounded joint steps near singularities. `λ` has the units of the
/// matrix entries (mm for a Jacobian's translation rows). `None` when the SVD does not
/// converge within [`SVD_MAX_ITERATIONS`].
pub fn damped_least_squares<const R: usize, const C: usize>(
    a: &SMatrix<f64, R, C>,
    lambda: f64,
) -> Option<SMatrix<f64, C, R>>
where
    Const<R>: DimMin<Const<C>>,
    DefaultAllocator: Allocator<<Const<R> as DimMin<Const<C>>>::Output>
        + Allocator<Const<R>, <Const<R> as DimMin<Const<C>>>::Output>
        + Allocator<<Const<R> as DimMin<Const<C>>>::Output, Const<C>>
        + Allocator<<<Const<R> as DimMin<Const<C>>>::Output as nalgebra::DimSub<nalgebra::U1>>::Output>,
    <Const<R> as DimMin<Const<C>>>::Output: nalgebra::DimSub<nalgebra::U1>,
{
    // nalgebra's default convergence threshold (5·ε, absolute) can stop the iteration on
    // rank-deficient matrices with U·Σ·Vᵀ far from A (dimforge/nalgebra#1172); a threshold
    // scaled to the entries converges correctly (regression test below).
    let eps = SVD_EPSILON * a.abs().max().max(1.0);
    let svd = nalgebra::SVD::try_new(*a, true, true, eps, SVD_MAX_ITERATIONS)?;
    let (u, v_t) = (svd.u?, svd.v_t?);
    let sigma = svd.singular_values;
    let cutoff = 1e-12 * sigma.max();
    let mut out = SMatrix::<f64, C, R>::zeros();
    for (i, &s) in sigma.iter().enumerate() {
        let w = if lambda > 0.0 {
            s / (s * s + lambda * lambda)
        } else if s > cutoff {
            1.0 / s
        } else {
            0.0
        };
        if w != 0.0 {
            out += v_t.row(i).transpose() * u.column(i).transpose() * w;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix6, SMatrix};
    use proptest::prelude::*;

    /// The four Moore–Penrose conditions, to a tolerance relative to the sizes involved.
    fn assert_moore_penrose<const R: usize, const C: usize>(a: &SMatrix<f64, R, C>, p: &SMatrix<f64, C, R>) {
        let scale = a.abs().max().max(1.0) * p.abs().max().max(1.0);
        let tol = 1e-8 * scale * scale;
        assert!((a * p * a - a).abs().max() <= tol * a.abs().max().max(1.0), "A A+ A = A");
        assert!((p * a * p - p).abs().max() <= tol * p.abs().max().max(1.0), "A+ A A+ = A+");
        assert!(((a * p).transpose() - a * p).abs().max() <= tol, "(A A+)ᵀ = A A+");
        assert!(((p * a).transpose() - p * a).abs().max() <= tol, "(A+ A)ᵀ = A+ A");
    }

    fn matrix_of_rank(entries: &[f64], rank: usize) -> Matrix6<f64> {
        // A = L·R with L 6×rank and R rank×6 from the entries: rank at most `rank`.
        let l = SMatrix::<f64, 6, 6>::from_fn(|i, j| if j < rank { entries[i * 6 + j] } else { 0.0 });
        let r = SMatrix::<f64, 6, 6>::from_fn(|i, j| if i < rank { entries[36 + i * 6 + j] } else { 0.0 });
        l * r
    }

    proptest! {
        #![proptest_config(trajeto_io::fuzz::seeded(256))]

        #[test]
        fn greville_satisfies_moore_penrose(entries in proptest::collection::vec(-10.0f64..10.0, 72), rank in 0usize..=6) {
            let a = matrix_of_rank(&entries, rank);
            assert_moore_penrose(&a, &greville(&a));
        }

        #[test]
        fn greville_handles_rectangular_matrices(entries in proptest::collection::vec(-5.0f64..5.0, 12)) {
            let tall = SMatrix::<f64, 4, 3>::from_fn(|i, j| entries[i * 3 + j]);
            assert_moore_penrose(&tall, &greville(&tall));
            let wide = tall.transpose();
            assert_moore_penrose(&wide, &greville(&wide));
        }

        #[test]
        fn greville_agrees_with_svd(entries in proptest::collection::vec(-10.0f64..10.0, 72), rank in 1usize..=6) {
            let a = matrix_of_rank(&entries, rank);
            // The two methods decide the rank with different thresholds, so they agree only
            // where the rank is clear: the smallest non-zero singular value well above zero.
            let sigma = a.singular_values();
            let mut sorted: Vec<f64> = sigma.iter().copied().collect();
            sorted.sort_by(|x, y| y.total_cmp(x));
            prop_assume!(sorted[rank - 1] > 1e-3 * sorted[0]);
            let (g, s) = (greville(&a), damped_least_squares(&a, 0.0).unwrap());
            prop_assert!((g - s).abs().max() < 1e-5 * s.abs().max().max(1.0));
        }

        #[test]
        fn svd_inverse_satisfies_moore_penrose(entries in proptest::collection::vec(-10.0f64..10.0, 72), rank in 0usize..=6) {
            let a = matrix_of_rank(&entries, rank);
            let p = damped_least_squares(&a, 0.0).unwrap();
            prop_assume!(p.abs().max() < 1e6);
            assert_moore_penrose(&a, &p);
        }
    }

    #[test]
    fn invertible_matrix_gives_the_inverse() {
        let a = Matrix6::from_fn(|i, j| if i == j { 2.0 + i as f64 } else { 0.1 * (i + 2 * j) as f64 });
        let p = greville(&a);
        assert!((p * a - Matrix6::identity()).abs().max() < 1e-12);
    }

    /// The Manutec at q = 0 is at a wrist singularity (joints 4 and 6 coaxial).
    #[test]
    fn manutec_jacobian_at_zero_is_singular_and_still_inverted() {
        let robot = crate::Robot::builtin("manutec-r3").unwrap();
        let j = robot.jacobian(&[0.0; 6]);
        assert_eq!(j.rank(1e-9), 5);
        assert_moore_penrose(&j, &greville(&j));
        assert_moore_penrose(&j, &damped_least_squares(&j, 0.0).unwrap());
    }

    /// nalgebra#1172: with its default threshold this rank-2 matrix decomposes with
    /// ‖U·Σ·Vᵀ − A‖ = 0.23, and the pseudoinverse built from it is wrong.
    #[test]
    fn svd_threshold_regression_nalgebra_1172() {
        let l = [
            [-3.335435461334305, -6.359099755887537],
            [-8.097656634940899, -7.3374804660303035],
            [0.0, 1.1903279010349213],
            [0.0, 4.648803413351156],
            [-2.7451926667846753, 0.0],
            [3.0033954793318367, -6.780136632746971],
        ];
        let r = [
            [3.9100580824539453, 3.030322346570457, -9.579755111892757, -8.3233007594745, -3.3576815682112, 0.0],
            [0.8237308714069035, -3.825810863840294, 5.050625284965568, 2.6007436371640957, 0.0, -6.346379656147507],
        ];
        let a = Matrix6::from_fn(|i, j| l[i][0] * r[0][j] + l[i][1] * r[1][j]);
        let p = damped_least_squares(&a, 0.0).unwrap();
        assert_moore_penrose(&a, &p);
        assert!((p - greville(&a)).abs().max() < 1e-9);
    }

    #[test]
    fn zero_matrix_has_zero_pseudoinverse() {
        assert_eq!(greville(&Matrix6::<f64>::zeros()), Matrix6::zeros());
    }

    #[test]
    fn damping_bounds_the_inverse() {
        let robot = crate::Robot::builtin("manutec-r3").unwrap();
        let j = robot.jacobian(&[0.0, 0.0, 0.0, 0.0, 1e-7, 0.0]);
        let damped = damped_least_squares(&j, 1.0).unwrap();
        assert!(damped.abs().max() < 10.0);
    }
}
