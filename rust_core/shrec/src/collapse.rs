//! Section 10 after merging: final vertex positions, the collapse of the
//! full-resolution quadrilaterals through the merge map, and the feature kind
//! of each output vertex.

use crate::dual::DualVertices;
use crate::features::{CubeState, IsoVertex, MergeMap, Selection};
use crate::grid::Grid;
use crate::isovert::distance_outside;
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
/// vertex uses its computed location when it is selected, smooth, located in
/// a covered cube, or located in an inactive cube at most `reach_outside`
/// outside its own ([`crate::isovert::DEFAULT_UNMERGED_REACH_OUTSIDE`]), and
/// otherwise [`IsoVertex::surface_point`] (the notes
/// take the centroid of its crossings, which near a sharp edge lies inside the
/// solid; see [`crate::isovert::recompute`]).
pub fn unmerged_positions(
    grid: &Grid,
    dual: &DualVertices,
    scan_active: &[usize],
    isov: &[IsoVertex],
    selection: &Selection,
    own_centroids: &[[f64; 3]],
    reach_outside: f64,
) -> Vec<[f64; 3]> {
    // A feature location is used where it lies: in a covered cube, or in an
    // inactive one just beside its own cube.
    let usable_at = |own: usize, p: [f64; 3]| -> bool {
        let Some(c) = cube_containing(grid, p) else {
            return false;
        };
        match scan_active.binary_search(&grid.cube_index(c[0], c[1], c[2])) {
            Ok(a) => matches!(selection.state[a], CubeState::Covered { .. }),
            Err(_) => {
                let o = grid.cube_coords(own).map(|x| x as f64);
                reach_outside >= 0.0 && distance_outside(o, p) <= reach_outside
            }
        }
    };
    use rayon::prelude::*;
    (0..dual.num_vertices())
        .into_par_iter()
        .map(|v| {
            let a = dual.vertex_cube[v] as usize;
            let several = dual.vertices_of(a).len() > 1;
            if several {
                return own_centroids[v];
            }
            let iv = &isov[a];
            let keep = selection.state[a] == CubeState::Selected
                || iv.kind == FeatureKind::Smooth
                || usable_at(scan_active[a], iv.location);
            if keep {
                iv.location
            } else {
                iv.surface_point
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

/// Remove pairs of triangles on the same three vertices with opposite
/// orientations, which the collapse makes when two quadrilaterals on either
/// side of a merged region map to the same three selected cubes: a fin of no
/// area that folds back on itself (normals 180 degrees apart) and puts four
/// triangles on each of its edges. Without the pair, the triangles around it
/// meet edge to edge again. Returns how many triangles were removed.
pub fn remove_opposite_pairs(triangles: &mut Vec<[u32; 3]>) -> usize {
    use rayon::prelude::*;
    // Rotate each triangle to start at its smallest vertex: two triangles on
    // the same vertices then agree in the first slot, and their orientation
    // tells from the order of the other two. Sorting (vertex set, backward,
    // index) puts each set's forward triangles, then its backward ones, in
    // index order; the k-th forward pairs with the k-th backward.
    let mut keyed: Vec<([u32; 3], bool, u32)> = triangles
        .par_iter()
        .enumerate()
        .map(|(i, &t)| {
            let k = (0..3).min_by_key(|&i| t[i]).unwrap_or(0);
            let r = [t[k], t[(k + 1) % 3], t[(k + 2) % 3]];
            if r[1] < r[2] {
                (r, false, i as u32)
            } else {
                ([r[0], r[2], r[1]], true, i as u32)
            }
        })
        .collect();
    keyed.par_sort_unstable();
    let mut dead = vec![false; triangles.len()];
    for group in keyed.chunk_by(|x, y| x.0 == y.0) {
        let split = group.partition_point(|x| !x.1);
        let (forward, backward) = group.split_at(split);
        for (a, b) in forward.iter().zip(backward) {
            dead[a.2 as usize] = true;
            dead[b.2 as usize] = true;
        }
    }
    remove_marked(triangles, &dead)
}

/// Removes the triangles whose flag in `dead` is set; returns how many.
pub fn remove_marked(triangles: &mut Vec<[u32; 3]>, dead: &[bool]) -> usize {
    let removed = dead.iter().filter(|&&d| d).count();
    let mut i = 0;
    triangles.retain(|_| {
        i += 1;
        !dead[i - 1]
    });
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_unused_edge_location_counts_only_just_beside_its_cube_in_an_empty_cube() {
        // Cubes 5 x 3 x 3; three active, free, 1D cubes of one vertex each.
        let grid = Grid::new([6, 4, 4], [1.0; 3], [0.0; 3]).unwrap();
        let cubes = [[1, 1, 1], [3, 1, 1], [1, 1, 2]];
        let active: Vec<usize> = cubes
            .iter()
            .map(|c| grid.cube_index(c[0], c[1], c[2]))
            .collect();
        let dual = DualVertices {
            flipped: vec![false; 3],
            first_vertex: vec![0, 1, 2],
            vertex_cube: vec![0, 1, 2],
            // (Not read: no table entry is looked up here.)
            table_index: vec![0; 3],
        };
        let vertex = |location: [f64; 3], surface_point: [f64; 3]| IsoVertex {
            location,
            kind: FeatureKind::Edge,
            sharp_line: None,
            centroid: [0.0; 3],
            surface_point,
            normal: None,
        };
        let isov = [
            // 0.1 outside, in the inactive cube (2, 1, 1): kept.
            vertex([2.1, 1.5, 1.5], [1.5, 1.5, 1.4]),
            // 0.4 outside, in the inactive cube (4, 1, 1): too far.
            vertex([4.4, 1.5, 1.5], [3.5, 1.5, 1.4]),
            // 0.1 outside, but in the active cube (1, 1, 1).
            vertex([1.5, 1.5, 1.9], [1.5, 1.5, 2.4]),
        ];
        let selection = Selection {
            state: vec![CubeState::Free; 3],
            order: Vec::new(),
        };
        let centroids = [[9.0; 3]; 3];
        let p = unmerged_positions(&grid, &dual, &active, &isov, &selection, &centroids, 0.25);
        assert_eq!(p, vec![[2.1, 1.5, 1.5], [3.5, 1.5, 1.4], [1.5, 1.5, 2.4]]);
        // Negative: feature locations only in covered cubes.
        let p = unmerged_positions(&grid, &dual, &active, &isov, &selection, &centroids, -1.0);
        assert_eq!(p, vec![[1.5, 1.5, 1.4], [3.5, 1.5, 1.4], [1.5, 1.5, 2.4]]);
    }

    #[test]
    fn opposite_twins_go_and_everything_else_stays() {
        let mut t = vec![[0, 1, 2], [3, 4, 5], [2, 1, 0], [1, 2, 0], [4, 5, 3]];
        // [0,1,2] and [1,2,0] are the same triangle; one of them pairs with
        // its reverse [2,1,0], the other stays. [3,4,5] and [4,5,3] agree.
        assert_eq!(remove_opposite_pairs(&mut t), 2);
        assert_eq!(t, vec![[3, 4, 5], [1, 2, 0], [4, 5, 3]]);
    }
}
