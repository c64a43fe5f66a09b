//! The data passed between the SHREC stages: the isosurface vertex computed
//! for each active cube (section 6), the selection of feature cubes
//! (section 7) and the merge map (section 8).
//!
//! Positions here are in unit-grid coordinates (section 10.1): grid vertex
//! (i, j, k) sits at (i, j, k), so cube (i, j, k) spans [i, i+1] x [j, j+1] x
//! [k, k+1] whatever the spacing. [`crate::Grid::grid_to_world`] maps back.
//! Per-cube vectors are indexed by the cube's position in
//! [`crate::scan::CubeScan::active`] (its "active index").

use crate::dual::DualVertices;
use crate::mesh::FeatureKind;

/// A line: a point on it and a unit direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    pub point: [f64; 3],
    pub dir: [f64; 3],
}

/// What section 6 computes for one active cube.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IsoVertex {
    /// `c.isovLoc`, in unit-grid coordinates.
    pub location: [f64; 3],
    /// From the number of large singular values: 1 smooth, 2 edge (1D
    /// feature cube), 3 corner (0D feature cube). A cube without usable
    /// gradients is smooth, located at its centroid.
    pub kind: FeatureKind,
    /// `c.Lsharp` for 1D feature cubes.
    pub sharp_line: Option<Line>,
    /// `c.centroid`: centroid of the crossings on the cube's active edges.
    pub centroid: [f64; 3],
    /// Where the cube's vertex goes when its computed location is not used
    /// (a 1D or 0D location outside every covered cube, section 10): the
    /// centroid moved onto the tangent planes that touch the surface nearest
    /// to it, or the centroid itself where those planes are not one plane.
    pub surface_point: [f64; 3],
    /// Unit normal, in world proportions (unit-grid coordinates times the
    /// spacing), of the tangent plane through `surface_point`: a smooth
    /// cube's fitted plane, or for a 1D or 0D cube the plane of the one face
    /// its fallback lies on; `None` where no single plane holds. Merging
    /// uses it to keep a face vertex off features that do not bound its
    /// face ([`crate::merge::MergeParams::tangent_plane_reach`]).
    pub normal: Option<[f64; 3]>,
}

/// The state of an active cube after selection (section 7).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CubeState {
    Free,
    Selected,
    /// Shares a vertex with a selected cube; `by` is the active index of the
    /// first selected cube that covered it.
    Covered {
        by: u32,
    },
}

/// The outcome of section 7.
#[derive(Debug, Clone, PartialEq)]
pub struct Selection {
    /// Per active cube.
    pub state: Vec<CubeState>,
    /// Active indices of the selected cubes, in the order they were selected
    /// (0D feature cubes first).
    pub order: Vec<u32>,
}

/// The outcome of section 8: per isosurface vertex, the active index of the
/// selected cube whose vertex it merges into (every vertex of a selected cube
/// maps to that cube), or `None` when it keeps its own position.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeMap {
    /// Per dual vertex (see [`crate::dual::DualVertices`]).
    pub vertex_target: Vec<Option<u32>>,
    /// Per active cube: the common target of all its vertices, `None` when
    /// some vertex is unmerged or its vertices went to different cubes.
    pub target: Vec<Option<u32>>,
}

impl MergeMap {
    /// From a map over dual vertices.
    pub fn from_vertices(dual: &DualVertices, vertex_target: Vec<Option<u32>>) -> Self {
        let n = dual.first_vertex.len();
        let target = (0..n)
            .map(|a| {
                let r = dual.vertices_of(a);
                let t = vertex_target[r.start as usize];
                vertex_target[r.start as usize..r.end as usize]
                    .iter()
                    .all(|&x| x == t)
                    .then_some(t)
                    .flatten()
            })
            .collect();
        Self {
            vertex_target,
            target,
        }
    }

    /// From a map over active cubes (every vertex of a cube goes with it).
    pub fn from_cubes(dual: &DualVertices, target: Vec<Option<u32>>) -> Self {
        let vertex_target = dual
            .vertex_cube
            .iter()
            .map(|&a| target[a as usize])
            .collect();
        Self {
            vertex_target,
            target,
        }
    }
}
