//! Geometry shared by the metrics: f64 vector helpers, the exact
//! point-triangle distance, the classification of a mesh's triangles (which
//! ones the metrics may use at all) and the sample lattice of section 12.
//!
//! Everything is computed in f64 from the f32 positions of [`shrec::Mesh`]:
//! the metrics compare meshes whose differences can be far below f32
//! resolution of the products involved (normals of small triangles).

use rayon::prelude::*;
use shrec::Mesh;

pub use crate::vec3::V3;
pub(crate) use crate::vec3::{add, cross, dot, neg, norm, norm2, scale, sub};

/// Angle in degrees between two unit vectors.
///
/// `2 atan2(|a - b|, |a + b|)` instead of `acos(a . b)`: acos loses half the
/// digits near 0 and 180 degrees, exactly where the benchmark's values live
/// (a perfect reconstruction must report 0, a flipped triangle 180).
#[inline]
pub(crate) fn angle_between_unit_deg(a: V3, b: V3) -> f64 {
    (2.0 * norm(sub(a, b)).atan2(norm(add(a, b)))).to_degrees()
}

/// Squared distance from `p` to the triangle `abc` whose unit normal is `n`.
///
/// The Voronoi-region walk of Ericson, Real-Time Collision Detection 5.1.5:
/// vertex regions, then edge regions, then the face. In the face region the
/// distance is taken from the plane equation, which is exact to rounding for
/// points in the plane (coplanar meshes must give distance 0, not 1e-17).
pub(crate) fn point_triangle_dist2(p: V3, a: V3, b: V3, c: V3, n: V3) -> f64 {
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return norm2(ap);
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return norm2(bp);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return norm2(sub(ap, scale(ab, v)));
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return norm2(cp);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return norm2(sub(ap, scale(ac, w)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return norm2(sub(bp, scale(sub(c, b), w)));
    }
    let h = dot(ap, n);
    h * h
}

/// A triangle is degenerate when its area is below this fraction of the
/// square of its longest edge (a relative tolerance: the benchmark meshes
/// live at very different scales).
pub(crate) const DEGENERATE_REL_AREA: f64 = 1e-12;

/// What the metrics may do with a triangle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TriClass {
    /// An index is not a vertex of the mesh: skipped everywhere.
    OutOfRange,
    /// Two corners are the same vertex: degenerate and invalid, skipped.
    RepeatedIndex,
    /// A corner has a NaN or infinite coordinate: skipped everywhere.
    NonFinite,
    /// Three distinct finite corners but (almost) no area: it takes part in
    /// the connectivity (edges, fans) but has no normal.
    ZeroArea,
    /// A proper triangle with a unit normal.
    Good,
}

impl TriClass {
    /// Takes part in the mesh's connectivity (edges, vertex fans).
    pub(crate) fn well_formed(self) -> bool {
        matches!(self, TriClass::ZeroArea | TriClass::Good)
    }
    pub(crate) fn invalid(self) -> bool {
        matches!(
            self,
            TriClass::OutOfRange | TriClass::RepeatedIndex | TriClass::NonFinite
        )
    }
    pub(crate) fn degenerate(self) -> bool {
        matches!(self, TriClass::RepeatedIndex | TriClass::ZeroArea)
    }
}

/// A mesh converted to f64 with every triangle classified once, so that the
/// validity, degree and distance passes agree on what they skip.
#[derive(Debug)]
pub(crate) struct Prepared<'a> {
    pub mesh: &'a Mesh,
    pub pos: Vec<V3>,
    pub class: Vec<TriClass>,
    /// Unit normal of a `Good` triangle (CCW from outside), zero otherwise.
    pub normal: Vec<V3>,
    /// Area of a `Good` triangle, zero otherwise.
    pub area: Vec<f64>,
    pub non_finite_vertices: usize,
}

impl<'a> Prepared<'a> {
    pub(crate) fn new(mesh: &'a Mesh) -> Self {
        let pos: Vec<V3> = mesh
            .positions
            .par_iter()
            .map(|p| [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])])
            .collect();
        let finite = |v: &V3| v.iter().all(|c| c.is_finite());
        let non_finite_vertices = pos.par_iter().filter(|v| !finite(v)).count();
        let nv = pos.len();
        let per_tri: Vec<(TriClass, V3, f64)> = mesh
            .triangles
            .par_iter()
            .map(|t| {
                if t.iter().any(|&i| i as usize >= nv) {
                    return (TriClass::OutOfRange, [0.0; 3], 0.0);
                }
                if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                    return (TriClass::RepeatedIndex, [0.0; 3], 0.0);
                }
                let [a, b, c] = t.map(|i| pos[i as usize]);
                if !(finite(&a) && finite(&b) && finite(&c)) {
                    return (TriClass::NonFinite, [0.0; 3], 0.0);
                }
                let cr = cross(sub(b, a), sub(c, a));
                let twice_area = norm(cr);
                let longest2 = norm2(sub(b, a)).max(norm2(sub(c, b))).max(norm2(sub(a, c)));
                // `<=` so that three coincident corners (0 <= 0) are degenerate;
                // the finiteness test guards against overflow to infinity.
                if twice_area <= 2.0 * DEGENERATE_REL_AREA * longest2 || !twice_area.is_finite() {
                    return (TriClass::ZeroArea, [0.0; 3], 0.0);
                }
                (
                    TriClass::Good,
                    scale(cr, 1.0 / twice_area),
                    0.5 * twice_area,
                )
            })
            .collect();
        let mut class = Vec::with_capacity(per_tri.len());
        let mut normal = Vec::with_capacity(per_tri.len());
        let mut area = Vec::with_capacity(per_tri.len());
        for (c, n, a) in per_tri {
            class.push(c);
            normal.push(n);
            area.push(a);
        }
        Prepared {
            mesh,
            pos,
            class,
            normal,
            area,
            non_finite_vertices,
        }
    }

    pub(crate) fn num_triangles(&self) -> usize {
        self.class.len()
    }

    /// Corners of triangle `t`; only for well-formed triangles.
    #[inline]
    pub(crate) fn corners(&self, t: usize) -> [V3; 3] {
        self.mesh.triangles[t].map(|i| self.pos[i as usize])
    }

    /// Vertices used by at least one well-formed triangle: the surface's
    /// vertices (unreferenced or non-finite vertices are not on it).
    pub(crate) fn referenced_vertices(&self) -> Vec<bool> {
        let mut used = vec![false; self.pos.len()];
        for (t, c) in self.class.iter().enumerate() {
            if c.well_formed() {
                for &i in &self.mesh.triangles[t] {
                    used[i as usize] = true;
                }
            }
        }
        used
    }

    /// Bounding box of the referenced vertices, `None` if there are none.
    pub(crate) fn bbox(&self) -> Option<(V3, V3)> {
        let used = self.referenced_vertices();
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut any = false;
        for (v, &u) in self.pos.iter().zip(&used) {
            if u {
                any = true;
                for k in 0..3 {
                    lo[k] = lo[k].min(v[k]);
                    hi[k] = hi[k].max(v[k]);
                }
            }
        }
        any.then_some((lo, hi))
    }
}

/// Lattice order m never below this: m = 3 gives the centroid alone.
pub(crate) const MIN_LATTICE_ORDER: usize = 3;
/// Lattice order cap: at most (12-1)(12-2)/2 = 55 samples per triangle.
pub(crate) const MAX_LATTICE_ORDER: usize = 12;
/// Lattice steps per half epsilon along the longest edge.
pub(crate) const LATTICE_STEPS_PER_HALF_EPS: f64 = 3.0;

/// Order m of the barycentric sample lattice of a triangle (section 12 takes
/// a lim sup over the smooth points of the surface; we approximate it by the
/// strictly interior lattice points i + j + k = m, i, j, k >= 1, which avoid
/// the triangle's edges, where the normal is not defined).
pub(crate) fn lattice_order(longest_edge: f64, eps_world: f64) -> usize {
    if !(eps_world.is_finite() && eps_world > 0.0 && longest_edge.is_finite()) {
        return MAX_LATTICE_ORDER;
    }
    let m = (LATTICE_STEPS_PER_HALF_EPS * longest_edge / (0.5 * eps_world)).ceil();
    if m >= MAX_LATTICE_ORDER as f64 {
        MAX_LATTICE_ORDER
    } else {
        (m as usize).max(MIN_LATTICE_ORDER)
    }
}

/// Calls `f` on every strictly interior lattice point of order `m`.
///
/// Written as a + (j/m)(b - a) + (k/m)(c - a) rather than a weighted sum of
/// the corners: a coordinate shared by the three corners (an axis-aligned
/// face) is then reproduced exactly, so samples of coplanar meshes lie
/// exactly in their plane.
pub(crate) fn for_each_sample(corners: [V3; 3], m: usize, mut f: impl FnMut(V3)) {
    let [a, b, c] = corners;
    let (ab, ac) = (sub(b, a), sub(c, a));
    let inv = 1.0 / m as f64;
    for i in 1..m.saturating_sub(1) {
        for j in 1..(m - i) {
            let k = m - i - j; // >= 1 by the bound on j
            let (wj, wk) = (j as f64 * inv, k as f64 * inv);
            f([
                a[0] + wj * ab[0] + wk * ac[0],
                a[1] + wj * ab[1] + wk * ac[1],
                a[2] + wj * ab[2] + wk * ac[2],
            ]);
        }
    }
}

/// Longest edge length of a triangle.
pub(crate) fn longest_edge(corners: [V3; 3]) -> f64 {
    let [a, b, c] = corners;
    norm2(sub(b, a))
        .max(norm2(sub(c, b)))
        .max(norm2(sub(a, c)))
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    const A: V3 = [0.0, 0.0, 0.0];
    const B: V3 = [1.0, 0.0, 0.0];
    const C: V3 = [0.0, 1.0, 0.0];
    const N: V3 = [0.0, 0.0, 1.0];

    #[test]
    fn point_triangle_distance_regions() {
        // Face region: distance from the plane.
        assert_eq!(point_triangle_dist2([0.25, 0.25, 2.0], A, B, C, N), 4.0);
        assert_eq!(point_triangle_dist2([0.25, 0.25, 0.0], A, B, C, N), 0.0);
        // Vertex regions.
        assert_eq!(point_triangle_dist2([-1.0, -1.0, 0.0], A, B, C, N), 2.0);
        assert_eq!(point_triangle_dist2([2.0, 0.0, 0.0], A, B, C, N), 1.0);
        assert_eq!(point_triangle_dist2([0.0, 3.0, 0.0], A, B, C, N), 4.0);
        // Edge regions: AB, AC, BC.
        assert_eq!(point_triangle_dist2([0.5, -2.0, 0.0], A, B, C, N), 4.0);
        assert_eq!(point_triangle_dist2([-3.0, 0.5, 1.0], A, B, C, N), 10.0);
        let d2 = point_triangle_dist2([1.0, 1.0, 0.0], A, B, C, N);
        assert!((d2 - 0.5).abs() < 1e-15);
    }

    #[test]
    fn angles_are_exact_at_the_ends() {
        assert_eq!(angle_between_unit_deg(N, N), 0.0);
        assert_eq!(angle_between_unit_deg(N, neg(N)), 180.0);
        assert!((angle_between_unit_deg(N, B) - 90.0).abs() < 1e-12);
    }

    #[test]
    fn lattice() {
        // A triangle small against epsilon is sampled at its centroid only.
        assert_eq!(lattice_order(0.01, 1.0), 3);
        let mut pts = Vec::new();
        for_each_sample([A, B, C], 3, |p| pts.push(p));
        assert_eq!(pts.len(), 1);
        assert!((pts[0][0] - 1.0 / 3.0).abs() < 1e-15);
        // A large one gets the capped lattice: 55 strictly interior points.
        assert_eq!(lattice_order(10.0, 0.01), MAX_LATTICE_ORDER);
        let mut count = 0;
        for_each_sample([A, B, C], MAX_LATTICE_ORDER, |p| {
            assert!(p[0] > 0.0 && p[1] > 0.0 && p[0] + p[1] < 1.0);
            count += 1;
        });
        assert_eq!(count, 55);
        assert_eq!(lattice_order(1.0, 0.0), MAX_LATTICE_ORDER);
        assert_eq!(lattice_order(1.0, f64::NAN), MAX_LATTICE_ORDER);
    }
}
