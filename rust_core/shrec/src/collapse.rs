//! Section 10 after merging: final vertex positions, the collapse of the
//! full-resolution quadrilaterals through the merge map, and the feature kind
//! of each output vertex.

use crate::dual::DualVertices;
use crate::features::{CubeState, IsoVertex, MergeMap, Selection};
use crate::grid::Grid;
use crate::mesh::FeatureKind;

/// True when unit-grid point `p` lies in cube `c` (closed on every side).
#[inline]
pub fn in_cube(p: [f64; 3], c: [usize; 3]) -> bool {
    (0..3).all(|t| p[t] >= c[t] as f64 && p[t] <= c[t] as f64 + 1.0)
}

/// The cube of the unit grid containing `p`, if inside the grid.
#[inline]
pub fn cube_containing(grid: &Grid, p: [f64; 3]) -> Option<[usize; 3]> {
    let cd = grid.cube_dims();
    let mut c = [0usize; 3];
    for t in 0..3 {
        if !(p[t] >= 0.0 && p[t] <= cd[t] as f64) {
            return None;
        }
        c[t] = (p[t].floor() as usize).min(cd[t] - 1);
    }
    Some(c)
}

/// Unit-grid position of every dual vertex as if nothing were merged
/// (algorithm notes, "Final vertex positions"): a cube with several vertices
/// puts each at the centroid of its own edge crossings; a cube with one
/// vertex uses its computed location when it is selected, smooth, or located
/// in a covered cube, and the centroid of its crossings otherwise.
pub fn unmerged_positions(
    grid: &Grid,
    dual: &DualVertices,
    scan_active: &[usize],
    isov: &[IsoVertex],
    selection: &Selection,
    own_centroids: &[[f64; 3]],
) -> Vec<[f64; 3]> {
    let covered_at = |p: [f64; 3]| -> bool {
        let Some(c) = cube_containing(grid, p) else {
            return false;
        };
        let id = grid.cube_index(c[0], c[1], c[2]);
        match scan_active.binary_search(&id) {
            Ok(a) => matches!(selection.state[a], CubeState::Covered { .. }),
            Err(_) => false,
        }
    };
    (0..dual.num_vertices())
        .map(|v| {
            let a = dual.vertex_cube[v] as usize;
            let several = dual
                .first_vertex
                .get(a + 1)
                .copied()
                .unwrap_or(dual.num_vertices() as u32)
                - dual.first_vertex[a]
                > 1;
            if several {
                return own_centroids[v];
            }
            let iv = &isov[a];
            let keep = selection.state[a] == CubeState::Selected
                || iv.kind == FeatureKind::Smooth
                || covered_at(iv.location);
            if keep {
                iv.location
            } else {
                iv.centroid
            }
        })
        .collect()
}

/// The collapse map M of section 10 on dual vertices: a vertex merged with
/// selected cube s (or one of s's own) maps to s's first vertex, any other
/// vertex to itself. Returns the map, the final unit-grid positions
/// indexed by dual vertex (meaningful for vertices that map to themselves),
/// and the feature kind of each.
pub fn collapse(
    dual: &DualVertices,
    isov: &[IsoVertex],
    merge: &MergeMap,
    unmerged: &[[f64; 3]],
) -> (Vec<u32>, Vec<[f64; 3]>, Vec<FeatureKind>) {
    let n = dual.num_vertices();
    let mut map = Vec::with_capacity(n);
    let mut positions = unmerged.to_vec();
    let mut kinds = vec![FeatureKind::Smooth; n];
    for v in 0..n {
        match merge.vertex_target[v] {
            Some(s) => {
                let rep = dual.first_vertex[s as usize];
                map.push(rep);
                positions[rep as usize] = isov[s as usize].location;
                kinds[rep as usize] = isov[s as usize].kind;
            }
            None => map.push(v as u32),
        }
    }
    (map, positions, kinds)
}
