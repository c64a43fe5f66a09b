//! Eigendecomposition of a symmetric 3 x 3 matrix in closed form, for the
//! least-squares system of every active cube (section 6.1).
//!
//! Every active cube solves one or more of these systems, so the iterative
//! QR of a general solver is a large part of locating the vertices. The
//! roots of the characteristic polynomial come from the trigonometric
//! formula. The eigenvector of the root farthest from the other two comes
//! from cross products of the rows of A - lambda I, which is well
//! conditioned because that root is isolated. The other two come from the
//! 2 x 2 problem in the plane orthogonal to it, solved by one Jacobi
//! rotation. That plane is well determined even when the two roots are close
//! or equal (two faces of a right-angled edge give two equal roots), where
//! cross products alone would give vectors of no meaning.

use nalgebra::{Matrix3, Vector3};

/// Eigenvalues and unit eigenvectors (the matching columns) of the
/// symmetric matrix `a`, in no particular order; `None` when an entry is
/// not finite. Only the upper triangle of `a` is read.
pub fn symmetric_eigen3(a: &Matrix3<f64>) -> Option<([f64; 3], Matrix3<f64>)> {
    if !a.iter().all(|x| x.is_finite()) {
        return None;
    }
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if scale == 0.0 {
        return Some(([0.0; 3], Matrix3::identity()));
    }
    // Entries at most 1 in magnitude: no overflow in the cubes below.
    let m = Matrix3::from_fn(|i, j| {
        let (r, c) = if i <= j { (i, j) } else { (j, i) };
        a[(r, c)] / scale
    });
    let q = m.trace() / 3.0;
    let b = m - Matrix3::identity() * q;
    let off = m[(0, 1)].powi(2) + m[(0, 2)].powi(2) + m[(1, 2)].powi(2);
    let p2 = (b[(0, 0)].powi(2) + b[(1, 1)].powi(2) + b[(2, 2)].powi(2) + 2.0 * off) / 6.0;
    if p2 == 0.0 {
        // A multiple of the identity.
        return Some(([q * scale; 3], Matrix3::identity()));
    }
    let p = p2.sqrt();
    // The roots of det(B / p - beta I) = beta^3 - 3 beta - 2 r are
    // beta = 2 cos(phi + 2 pi k / 3) with cos(3 phi) = r.
    let r = ((b / p).determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let third = 2.0 * std::f64::consts::PI / 3.0;
    let largest = 2.0 * phi.cos();
    let smallest = 2.0 * (phi + third).cos();
    // With r >= 0 the largest root lies farther from the middle one than
    // the smallest does; otherwise the smallest is the isolated one.
    let isolated = q + p * if r >= 0.0 { largest } else { smallest };
    let v = null_vector(&(m - Matrix3::identity() * isolated));
    let (u, w) = complement(&v);
    // The 2 x 2 problem on the orthonormal pair (u, w).
    let (mu, mw) = (m * u, m * w);
    let (m00, m01, m11) = (u.dot(&mu), u.dot(&mw), w.dot(&mw));
    let (l0, l1, e0, e1) = if m01 == 0.0 {
        (m00, m11, u, w)
    } else {
        let tau = (m11 - m00) / (2.0 * m01);
        let t = tau.signum() / (tau.abs() + (1.0 + tau * tau).sqrt());
        let c = 1.0 / (1.0 + t * t).sqrt();
        let s = t * c;
        (m00 - t * m01, m11 + t * m01, u * c - w * s, u * s + w * c)
    };
    let values = [isolated * scale, l0 * scale, l1 * scale];
    Some((values, Matrix3::from_columns(&[v, e0, e1])))
}

/// A unit vector of the null space of `m`, a matrix of rank 2 up to
/// rounding: the longest of the cross products of its rows.
fn null_vector(m: &Matrix3<f64>) -> Vector3<f64> {
    let rows = [
        m.row(0).transpose(),
        m.row(1).transpose(),
        m.row(2).transpose(),
    ];
    let crosses = [
        rows[0].cross(&rows[1]),
        rows[0].cross(&rows[2]),
        rows[1].cross(&rows[2]),
    ];
    let best = crosses
        .iter()
        .copied()
        .max_by(|x, y| x.norm_squared().total_cmp(&y.norm_squared()))
        .unwrap_or_else(Vector3::zeros);
    let n = best.norm();
    if n > 0.0 && n.is_finite() {
        best / n
    } else {
        // Rank below 2: every direction of the null space is an
        // eigenvector; any one will do.
        Vector3::x()
    }
}

/// An orthonormal pair spanning the plane orthogonal to unit vector `v`.
fn complement(v: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let u = if v.x.abs() > v.y.abs() {
        Vector3::new(-v.z, 0.0, v.x) / (v.x * v.x + v.z * v.z).sqrt()
    } else {
        Vector3::new(0.0, v.z, -v.y) / (v.y * v.y + v.z * v.z).sqrt()
    };
    (u, v.cross(&u))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A x = lambda x for every pair, the vectors orthonormal, and the
    /// values those of nalgebra's iterative solver.
    fn check(a: Matrix3<f64>) {
        let (values, vectors) = symmetric_eigen3(&a).expect("finite");
        let size = a.norm().max(f64::MIN_POSITIVE);
        for (i, &value) in values.iter().enumerate() {
            let x = vectors.column(i).into_owned();
            let residual = (a * x - x * value).norm() / size;
            assert!(residual < 1e-12, "{a}: residual {residual} for {i}");
        }
        let gram = vectors.transpose() * vectors - Matrix3::identity();
        assert!(gram.norm() < 1e-12, "{a}: not orthonormal");
        let mut ours = values;
        ours.sort_by(f64::total_cmp);
        let mut theirs: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
        theirs.sort_by(f64::total_cmp);
        for (x, y) in ours.iter().zip(&theirs) {
            assert!((x - y).abs() <= 1e-13 * size, "{a}");
        }
    }

    fn sum_of_outer(normals: &[[f64; 3]]) -> Matrix3<f64> {
        normals.iter().fold(Matrix3::zeros(), |m, n| {
            let g = Vector3::from(*n);
            m + g * g.transpose()
        })
    }

    #[test]
    fn planes_of_faces_edges_and_corners() {
        // One face, a right-angled edge (two equal roots), a 60-degree edge,
        // a corner, and a face with a slightly tilted plane.
        check(sum_of_outer(&[[0.0, 0.0, 1.0]; 5]));
        check(sum_of_outer(&[
            [1.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ]));
        let t = 60f64.to_radians();
        check(sum_of_outer(&[
            [0.0, 0.0, 1.0],
            [t.sin(), 0.0, t.cos()],
            [t.sin(), 0.0, t.cos()],
        ]));
        check(sum_of_outer(&[
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ]));
        let e = 1e-3;
        check(sum_of_outer(&[
            [0.0, 0.0, 1.0],
            [0.0, e, 1.0],
            [e, 0.0, 1.0],
        ]));
    }

    #[test]
    fn degenerate_matrices() {
        check(Matrix3::zeros());
        check(Matrix3::identity() * 3.0);
        check(Matrix3::new(2.0, 0.0, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 0.0));
        assert!(symmetric_eigen3(&(Matrix3::identity() * f64::NAN)).is_none());
        assert!(symmetric_eigen3(&(Matrix3::identity() * f64::INFINITY)).is_none());
    }

    #[test]
    fn random_symmetric_matrices() {
        let mut next = crate::test_meshes::uniform(7);
        for _ in 0..2000 {
            // Rank 1 to 3 sums of random unit normals, as the planes give,
            // and full random matrices.
            let k = 1 + (next() * 6.0) as usize;
            let normals: Vec<[f64; 3]> = (0..k)
                .map(|_| {
                    let n = Vector3::new(next() - 0.5, next() - 0.5, next() - 0.5);
                    (n / n.norm()).into()
                })
                .collect();
            check(sum_of_outer(&normals));
            let r = Matrix3::from_fn(|_, _| next() - 0.5);
            check(r + r.transpose());
        }
    }
}
