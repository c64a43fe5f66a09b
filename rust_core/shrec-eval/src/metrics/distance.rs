//! Hausdorff and RMS distances between two meshes (benchmark "Metrics").
//!
//! Both are measured on the sample points of section 12's angle distance
//! (the strictly interior barycentric lattice of every non-degenerate
//! triangle) plus the mesh vertices, with exact point-to-triangle distances
//! through the [`super::bvh`] hierarchy.

use super::angle::{bvh_of, directed, Pass};
use super::geom::Prepared;
use super::DEFAULT_EPS;
use shrec::Mesh;

/// `(Hausdorff, RMS)` in world units between `p` and `q`: the Hausdorff
/// distance is the larger of the two directed maxima over samples and
/// vertices; the RMS is the area-weighted root mean square of the distances
/// from P's samples to Q. The sample density is that of the benchmark's
/// angle distance: eps = 0.01 of the longest side of Q's bounding box (of
/// P's if Q is empty). NaN when either mesh has no non-degenerate triangle.
pub fn distances(p: &Mesh, q: &Mesh) -> (f64, f64) {
    let pp = Prepared::new(p);
    let qq = Prepared::new(q);
    let side = super::longest_side(qq.bbox().or_else(|| pp.bbox()));
    distances_prepared(&pp, &qq, DEFAULT_EPS * side)
}

/// [`distances`] with an explicit sample-lattice epsilon in world units.
pub fn distances_with_eps(p: &Mesh, q: &Mesh, eps_world: f64) -> (f64, f64) {
    distances_prepared(&Prepared::new(p), &Prepared::new(q), eps_world)
}

fn distances_prepared(pp: &Prepared, qq: &Prepared, eps_world: f64) -> (f64, f64) {
    let (bp, bq) = rayon::join(|| bvh_of(pp), || bvh_of(qq));
    let pq = directed(pp, &bq, eps_world, Pass::Distances);
    let qp = directed(qq, &bp, eps_world, Pass::Distances);
    let hausdorff = if pq.max_dist.is_nan() || qp.max_dist.is_nan() {
        f64::NAN
    } else {
        pq.max_dist.max(qp.max_dist)
    };
    (hausdorff, pq.rms)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(z: f32) -> Mesh {
        Mesh {
            positions: vec![[0.0, 0.0, z], [1.0, 0.0, z], [1.0, 1.0, z], [0.0, 1.0, z]],
            triangles: vec![[0, 1, 2], [0, 2, 3]],
            feature_kind: None,
        }
    }

    #[test]
    fn offset_squares() {
        let (h, rms) = distances(&square(0.0), &square(0.25));
        assert_eq!(h, 0.25);
        assert_eq!(rms, 0.25);
        let (h, rms) = distances(&square(0.0), &square(0.0));
        assert_eq!((h, rms), (0.0, 0.0));
    }

    #[test]
    fn hausdorff_sees_the_vertices() {
        // Q is P shrunk to its lower-left quarter: P's far corner (1, 1) is
        // at distance sqrt(0.5) from Q.
        let mut q = square(0.0);
        for p in &mut q.positions {
            p[0] *= 0.5;
            p[1] *= 0.5;
        }
        let (h, _) = distances(&square(0.0), &q);
        assert!((h - 0.5f64.sqrt()).abs() < 1e-12);
        let (h, rms) = distances(&square(0.0), &Mesh::default());
        assert!(h.is_nan() && rms.is_nan());
    }
}
