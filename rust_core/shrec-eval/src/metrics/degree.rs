//! The degree test of SHREC paper section 13.3 (after MergeSharp [1]): the
//! 1-skeleton of sharp mesh edges and the number of its vertices whose
//! degree is not 2.
//!
//! Dihedral angle of an edge with exactly two non-degenerate faces: 180
//! degrees minus the angle between the two face normals, so a flat edge has
//! 180 and a cube edge 90, convex or concave alike. Sharp: dihedral below the
//! threshold (140 degrees in the paper).
//!
//! Edges with one face (boundary), more than two faces (non-manifold) or a
//! degenerate face have no dihedral angle; we count them as sharp on
//! purpose, so that such defects show up as degree errors instead of
//! silently vanishing from the test.

use super::geom::{angle_between_unit_deg, Prepared, TriClass};
use super::topology::EdgeTable;
use serde::{Deserialize, Serialize};
use shrec::Mesh;
use std::collections::BTreeMap;

/// The paper's sharp-edge threshold (section 13.3), degrees.
pub const SHARP_DIHEDRAL_DEG: f64 = 140.0;

/// Result of the degree test.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DegreeStats {
    /// Edges of the sharp 1-skeleton.
    pub sharp_edges: usize,
    /// Of those, edges that are sharp because they are boundary,
    /// non-manifold or next to a degenerate face (not by their angle).
    pub defect_edges: usize,
    /// N: vertices of the skeleton (degree >= 1) with degree other than 2.
    pub vertices_degree_not_2: usize,
    /// Vertices of degree exactly 3 (the corners of TwoCubes).
    pub vertices_degree_3: usize,
    /// Degree -> number of vertices with it, over the skeleton's vertices.
    pub histogram: BTreeMap<usize, usize>,
}

/// Degree test of `mesh` with threshold `sharp_dihedral_deg` (140 in the
/// paper). Invalid triangles are skipped.
pub fn degree_test(mesh: &Mesh, sharp_dihedral_deg: f64) -> DegreeStats {
    let prep = Prepared::new(mesh);
    let edges = EdgeTable::new(&prep);
    degree_prepared(&prep, &edges, sharp_dihedral_deg)
}

/// Dihedral angle in degrees of the edge shared by two non-degenerate faces
/// with these unit normals.
pub fn dihedral_deg(n1: [f64; 3], n2: [f64; 3]) -> f64 {
    180.0 - angle_between_unit_deg(n1, n2)
}

pub(crate) fn degree_prepared(
    prep: &Prepared,
    table: &EdgeTable,
    sharp_dihedral_deg: f64,
) -> DegreeStats {
    let mut stats = DegreeStats::default();
    let mut degree = vec![0u32; prep.pos.len()];
    for e in 0..table.edges.len() {
        let f = table.faces(e);
        let sharp = if f.len() == 2
            && prep.class[f[0].tri as usize] == TriClass::Good
            && prep.class[f[1].tri as usize] == TriClass::Good
        {
            let n1 = prep.normal[f[0].tri as usize];
            let n2 = prep.normal[f[1].tri as usize];
            dihedral_deg(n1, n2) < sharp_dihedral_deg
        } else {
            stats.defect_edges += 1;
            true
        };
        if sharp {
            stats.sharp_edges += 1;
            let (a, b) = table.vertices(e);
            degree[a as usize] += 1;
            degree[b as usize] += 1;
        }
    }
    for &d in &degree {
        if d == 0 {
            continue;
        }
        *stats.histogram.entry(d as usize).or_insert(0) += 1;
        stats.vertices_degree_not_2 += usize::from(d != 2);
        stats.vertices_degree_3 += usize::from(d == 3);
    }
    stats
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dihedral_of_flat_and_right_angles() {
        assert_eq!(dihedral_deg([0.0, 0.0, 1.0], [0.0, 0.0, 1.0]), 180.0);
        assert!((dihedral_deg([0.0, 0.0, 1.0], [1.0, 0.0, 0.0]) - 90.0).abs() < 1e-12);
    }

    #[test]
    fn tetrahedron_skeleton() {
        // Regular-ish tetrahedron: every edge is sharp (dihedral ~ 70 or 90
        // or 55 degrees), every vertex has degree 3.
        let mesh = Mesh {
            positions: vec![
                [0.0, 0.0, 0.0],
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
            feature_kind: None,
        };
        let s = degree_test(&mesh, SHARP_DIHEDRAL_DEG);
        assert_eq!(s.sharp_edges, 6);
        assert_eq!(s.defect_edges, 0);
        assert_eq!(s.vertices_degree_not_2, 4);
        assert_eq!(s.vertices_degree_3, 4);
        assert_eq!(s.histogram, BTreeMap::from([(3, 4)]));
        // A single open triangle: its three boundary edges are sharp, a
        // cycle of degree-2 vertices.
        let tri = Mesh {
            triangles: vec![[0, 1, 2]],
            ..mesh
        };
        let s = degree_test(&tri, SHARP_DIHEDRAL_DEG);
        assert_eq!(
            (s.sharp_edges, s.defect_edges, s.vertices_degree_not_2),
            (3, 3, 0)
        );
    }
}
