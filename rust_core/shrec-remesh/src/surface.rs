//! The input mesh checked and prepared for distance and winding queries.

use crate::error::{Error, Result};
use crate::geometry::{Triangle, P3};
use crate::winding::WindingTree;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use shrec::Mesh;

/// What the input mesh looks like, reported with every remesh.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SurfaceStats {
    pub vertices: usize,
    pub triangles: usize,
    /// Triangles with no area (collinear or repeated corners): kept for the
    /// distance, where they act as segments, and irrelevant to the sign.
    pub degenerate_triangles: usize,
    /// Edges with one triangle: holes and open borders.
    pub boundary_edges: usize,
    /// Edges with three or more triangles.
    pub non_manifold_edges: usize,
}

impl SurfaceStats {
    /// Every edge has exactly two triangles.
    pub fn is_closed(&self) -> bool {
        self.boundary_edges == 0 && self.non_manifold_edges == 0
    }
}

/// A validated triangle mesh in f64 with its winding-number hierarchy.
#[derive(Debug, Clone)]
pub struct Surface {
    pub(crate) triangles: Vec<Triangle>,
    pub(crate) tree: WindingTree,
    pub(crate) lo: P3,
    pub(crate) hi: P3,
    pub stats: SurfaceStats,
}

impl Surface {
    /// Check `mesh` (finite coordinates, indices in range, at least one
    /// triangle with an area) and prepare it.
    pub fn new(mesh: &Mesh) -> Result<Self> {
        if mesh.triangles.is_empty() {
            return Err(Error::NoTriangles);
        }
        if let Some((index, value)) = mesh
            .positions
            .iter()
            .enumerate()
            .find_map(|(i, p)| p.iter().find(|x| !x.is_finite()).map(|&x| (i, x)))
        {
            return Err(Error::NonFiniteVertex { index, value });
        }
        let n = mesh.positions.len();
        if let Some((triangle, vertex)) = mesh
            .triangles
            .iter()
            .enumerate()
            .find_map(|(t, tri)| tri.iter().find(|&&v| v as usize >= n).map(|&v| (t, v)))
        {
            return Err(Error::IndexOutOfRange {
                triangle,
                vertex,
                vertices: n,
            });
        }
        let at = |v: u32| mesh.positions[v as usize].map(f64::from);
        let triangles: Vec<Triangle> = mesh
            .triangles
            .par_iter()
            .map(|t| Triangle::new(at(t[0]), at(t[1]), at(t[2])))
            .collect();
        let degenerate = triangles.iter().filter(|t| !t.has_area()).count();
        if degenerate == triangles.len() {
            return Err(Error::NoArea);
        }
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for t in &mesh.triangles {
            for &v in t {
                let p = at(v);
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
        }
        let (boundary_edges, non_manifold_edges) = edge_counts(&mesh.triangles);
        let tree = WindingTree::new(&triangles);
        Ok(Self {
            stats: SurfaceStats {
                vertices: n,
                triangles: triangles.len(),
                degenerate_triangles: degenerate,
                boundary_edges,
                non_manifold_edges,
            },
            triangles,
            tree,
            lo,
            hi,
        })
    }

    /// Bounding box of the vertices the triangles use.
    pub fn bounds(&self) -> (P3, P3) {
        (self.lo, self.hi)
    }

    /// The generalized winding number at `p` (see the winding module: Jacobson et al. 2013, evaluated as in Barill et al. 2018).
    pub fn winding_number(&self, p: P3) -> f64 {
        self.tree.winding_number(p)
    }
}

/// Edges with one triangle and edges with three or more, over the triangles
/// whose three indices differ (a triangle with a repeated index has no
/// proper edges).
fn edge_counts(triangles: &[[u32; 3]]) -> (usize, usize) {
    let mut edges: Vec<u64> = triangles
        .par_iter()
        .filter(|t| t[0] != t[1] && t[1] != t[2] && t[2] != t[0])
        .flat_map_iter(|t| {
            [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])]
                .map(|(a, b)| (u64::from(a.min(b)) << 32) | u64::from(a.max(b)))
        })
        .collect();
    edges.par_sort_unstable();
    let (mut boundary, mut non_manifold) = (0, 0);
    for run in edges.chunk_by(|a, b| a == b) {
        match run.len() {
            1 => boundary += 1,
            2 => {}
            _ => non_manifold += 1,
        }
    }
    (boundary, non_manifold)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Mesh {
        Mesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
            feature_kind: None,
        }
    }

    #[test]
    fn closed_open_and_non_manifold_edges_are_counted() {
        let s = Surface::new(&tetra()).unwrap();
        assert!(s.stats.is_closed());
        let mut open = tetra();
        open.triangles.pop();
        let s = Surface::new(&open).unwrap();
        assert_eq!((s.stats.boundary_edges, s.stats.non_manifold_edges), (3, 0));
        let mut fin = tetra();
        fin.positions.push([1.0, 1.0, -1.0]);
        fin.triangles.push([0, 1, 4]);
        let s = Surface::new(&fin).unwrap();
        assert_eq!((s.stats.boundary_edges, s.stats.non_manifold_edges), (2, 1));
    }

    #[test]
    fn bad_meshes_are_refused_with_their_reason() {
        let empty = Mesh::default();
        assert_eq!(
            Surface::new(&empty).unwrap_err().to_string(),
            "the input mesh has no triangles"
        );
        let mut nan = tetra();
        nan.positions[2][1] = f32::NAN;
        assert_eq!(
            Surface::new(&nan).unwrap_err().to_string(),
            "vertex 2 of the input mesh has a non-finite coordinate NaN"
        );
        let mut out = tetra();
        out.triangles[3][2] = 9;
        assert_eq!(
            Surface::new(&out).unwrap_err().to_string(),
            "triangle 3 of the input mesh refers to vertex 9, but the mesh has 4 vertices"
        );
        let mut flat = tetra();
        flat.triangles = vec![[0, 0, 1], [1, 2, 2]];
        assert_eq!(
            Surface::new(&flat).unwrap_err().to_string(),
            "every triangle of the input mesh has zero area: there is no surface to rebuild"
        );
    }
}
