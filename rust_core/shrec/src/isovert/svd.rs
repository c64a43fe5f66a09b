//! The least-squares system of the gradient planes and its truncated SVD
//! (section 6.1).
//!
//! The planes give M p = b (one row g_v per plane); A = M^T M and
//! b' = M^T b. A is symmetric positive semi-definite, so its singular value
//! decomposition is its eigendecomposition: U = V = the eigenvectors and
//! sigma_i = the eigenvalues. We compute it in closed form on A itself
//! ([`super::eigen3`]) rather than with `Matrix3::svd`, whose 3 x 3 path
//! goes through the eigendecomposition of A^T A = A^2 and would square the
//! condition number once more (section 6.1 already notes that A squares the
//! condition number of M).
//!
//! The system is set up relative to a local origin (the cube centre) so that
//! the right-hand side stays small wherever the cube sits in the grid.

use super::eigen3::symmetric_eigen3;
use crate::gradient::GradientPlane;
use nalgebra::{Matrix3, Vector3};

/// Gradients shorter than this (in unit-grid terms) are skipped when
/// normalizing; [`crate::volume::Gradients::get`] already drops world
/// gradients of magnitude <= 0.001, this only guards the division.
const MIN_NORMALIZABLE_GRADIENT: f64 = 1e-12;

/// The truncated SVD of A for one cube.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneSvd {
    origin: Vector3<f64>,
    a: Matrix3<f64>,
    b: Vector3<f64>,
    /// Columns: the singular vectors, in decreasing order of singular value.
    v: Matrix3<f64>,
    sigma: [f64; 3],
    num_large: usize,
}

impl PlaneSvd {
    /// Build A p = b' from `planes` around `origin` and decompose it.
    ///
    /// With `normalize`, each plane's row is divided by its gradient's length
    /// first: the plane is unchanged, but every plane then has the same
    /// weight in the least-squares fit, so the classification depends on the
    /// normal directions only, not on gradient magnitudes (which vary with
    /// the direction under anisotropic spacing, section 10.1).
    ///
    /// A singular value is large when sigma_i / sigma_1 > `threshold` (the
    /// algorithm notes: ratios <= epsilon count as zero). Returns `None` when
    /// there is no usable plane (the cube is then smooth at its centroid).
    pub fn new(
        planes: &[GradientPlane],
        origin: [f64; 3],
        normalize: bool,
        threshold: f64,
    ) -> Option<Self> {
        let o = Vector3::from(origin);
        let mut a = Matrix3::zeros();
        let mut b = Vector3::zeros();
        for p in planes {
            let mut g = Vector3::from(p.gradient);
            // g . x = g . v - (s_v - sigma), written for y = x - origin.
            let mut rhs = g.dot(&(Vector3::from(p.position) - o)) - p.offset;
            if normalize {
                let n = g.norm();
                if n.is_nan() || n <= MIN_NORMALIZABLE_GRADIENT {
                    continue;
                }
                g /= n;
                rhs /= n;
            }
            a += g * g.transpose();
            b += g * rhs;
        }
        if !(a.iter().all(|x| x.is_finite()) && b.iter().all(|x| x.is_finite())) {
            return None;
        }
        let (values, vectors) = symmetric_eigen3(&a)?;
        let mut order = [0usize, 1, 2];
        order.sort_by(|&i, &j| values[j].total_cmp(&values[i]));
        // Rounding can leave tiny negative eigenvalues of a PSD matrix.
        let sigma = order.map(|i| values[i].max(0.0));
        // (max above also maps NaN to zero.)
        if sigma[0] <= 0.0 {
            return None;
        }
        let v = Matrix3::from_columns(&order.map(|i| vectors.column(i).into_owned()));
        let num_large = 1 + sigma[1..]
            .iter()
            .filter(|&&s| s / sigma[0] > threshold)
            .count();
        Some(Self {
            origin: o,
            a,
            b,
            v,
            sigma,
            num_large,
        })
    }

    /// The number of large singular values: 3 corner (0D feature), 2 edge
    /// (1D feature), 1 smooth.
    pub fn num_large(&self) -> usize {
        self.num_large
    }

    /// Unit singular vector of the largest singular value: for a smooth cube,
    /// the normal the fitted plane has.
    pub fn principal_direction(&self) -> [f64; 3] {
        self.v.column(0).into_owned().normalize().into()
    }

    /// sigma_1 >= sigma_2 >= sigma_3.
    pub fn singular_values(&self) -> [f64; 3] {
        self.sigma
    }

    /// Equation 2: phi(q) = q + V Sigma^+ U^T (b' - A q), the point of
    /// {p : A' p = b'} closest to q, where Sigma^+ inverts only the large
    /// singular values. With three large values it is the solution of
    /// A p = b' whatever q is.
    pub fn phi(&self, q: [f64; 3]) -> [f64; 3] {
        let y = Vector3::from(q) - self.origin;
        let r = self.b - self.a * y;
        let mut step = Vector3::zeros();
        for i in 0..self.num_large {
            let vi = self.v.column(i);
            step += vi * (vi.dot(&r) / self.sigma[i]);
        }
        (Vector3::from(q) + step).into()
    }

    /// Direction of the line {p : A' p = b'} when there are exactly two large
    /// singular values: the singular vector of the dropped (smallest)
    /// singular value. This is what the paper's recipe gives: the projector
    /// onto the solution line's direction, I - V Sigma^+ Sigma V^T, equals
    /// v3 v3^T, so applied to the axis vector w with the largest image it
    /// yields +-v3 (up to length). The sign is fixed so that the largest
    /// component is positive, which keeps the output independent of the
    /// eigensolver's sign choice. Unit length.
    pub fn line_direction(&self) -> [f64; 3] {
        let d: [f64; 3] = self.v.column(2).into_owned().normalize().into();
        let mut big = 0;
        for i in 1..3 {
            if d[i].abs() > d[big].abs() {
                big = i;
            }
        }
        if d[big] < 0.0 {
            d.map(|x| -x)
        } else {
            d
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plane n . x = d (n need not be unit) as a gradient plane at a
    /// vertex `at` lying anywhere (the plane is what matters).
    fn plane(n: [f64; 3], d: f64, at: [f64; 3]) -> GradientPlane {
        // value(x) = n . (x - at) + offset must vanish where n . x = d.
        let offset = n[0] * at[0] + n[1] * at[1] + n[2] * at[2] - d;
        GradientPlane {
            vertex: 0,
            position: at,
            gradient: n,
            offset,
        }
    }

    fn close(a: [f64; 3], b: [f64; 3]) -> bool {
        (0..3).all(|i| (a[i] - b[i]).abs() < 1e-9)
    }

    #[test]
    fn one_normal_is_smooth_and_projects_the_point() {
        let planes = [
            plane([0.0, 0.0, 2.0], 0.6, [0.0, 0.0, 0.0]),
            plane([0.0, 0.0, 1.0], 0.3, [1.0, 1.0, 1.0]),
        ];
        let s = PlaneSvd::new(&planes, [0.5; 3], true, 0.1).unwrap();
        assert_eq!(s.num_large(), 1);
        assert!(close(s.phi([0.2, 0.7, 0.9]), [0.2, 0.7, 0.3]));
        // Parallel planes at different heights: least squares takes the mean.
        let planes = [
            plane([0.0, 1.0, 0.0], 0.2, [0.0, 0.0, 0.0]),
            plane([0.0, 1.0, 0.0], 0.4, [0.0, 1.0, 0.0]),
        ];
        let s = PlaneSvd::new(&planes, [0.5; 3], true, 0.1).unwrap();
        assert_eq!(s.num_large(), 1);
        assert!(close(s.phi([0.1, 0.9, 0.4]), [0.1, 0.3, 0.4]));
    }

    #[test]
    fn two_normals_are_an_edge_along_their_cross_product() {
        let planes = [
            plane([1.0, 0.0, 0.0], 0.3, [0.0, 0.0, 0.0]),
            plane([1.0, 0.0, 0.0], 0.3, [0.0, 1.0, 0.0]),
            plane([0.0, 1.0, 0.0], 0.6, [1.0, 1.0, 1.0]),
        ];
        let s = PlaneSvd::new(&planes, [0.5; 3], true, 0.1).unwrap();
        assert_eq!(s.num_large(), 2);
        assert!(close(s.phi([0.5, 0.5, 0.8]), [0.3, 0.6, 0.8]));
        assert!(close(s.line_direction(), [0.0, 0.0, 1.0]));
    }

    #[test]
    fn three_normals_are_a_corner_at_the_intersection() {
        let planes = [
            plane([1.0, 0.0, 0.0], 0.3, [0.0, 0.0, 0.0]),
            plane([0.0, 1.0, 0.0], 0.6, [0.0, 0.0, 0.0]),
            plane([0.0, 0.0, 1.0], 0.2, [0.0, 0.0, 0.0]),
        ];
        let s = PlaneSvd::new(&planes, [0.5; 3], true, 0.1).unwrap();
        assert_eq!(s.num_large(), 3);
        assert!(close(s.phi([0.9, 0.9, 0.9]), [0.3, 0.6, 0.2]));
        assert!(close(s.phi([0.0, 0.0, 0.0]), [0.3, 0.6, 0.2]));
    }

    #[test]
    fn nearly_parallel_normals_count_as_one() {
        let t = 2f64.to_radians();
        let planes = [
            plane([0.0, 0.0, 1.0], 0.5, [0.0; 3]),
            plane([t.sin(), 0.0, t.cos()], 0.5, [0.0; 3]),
        ];
        let s = PlaneSvd::new(&planes, [0.5; 3], true, 0.1).unwrap();
        assert_eq!(s.num_large(), 1);
        // 60 degrees apart: clearly two directions.
        let t = 60f64.to_radians();
        let planes = [
            plane([0.0, 0.0, 1.0], 0.5, [0.0; 3]),
            plane([t.sin(), 0.0, t.cos()], 0.5, [0.0; 3]),
        ];
        assert_eq!(
            PlaneSvd::new(&planes, [0.5; 3], true, 0.1)
                .unwrap()
                .num_large(),
            2
        );
    }

    #[test]
    fn no_planes_give_nothing() {
        assert!(PlaneSvd::new(&[], [0.5; 3], true, 0.1).is_none());
    }
}
