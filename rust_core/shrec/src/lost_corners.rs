//! Corners whose own vertex loses every triangle in section 10's collapse.
//!
//! Where the solid near a corner is thinner than a cube (a tip finer than
//! the grid, or a wedge whose two sides pass through one cube), the cube
//! that holds the corner's location can be one whose isosurface vertices
//! lie on a small patch of that thin part alone: a closed component around
//! one grid vertex, or a cap between two vertices of the chains. Merging
//! maps the patch into the corner, its quadrilaterals collapse (leaving at
//! most a fin, which [`crate::collapse::remove_opposite_pairs`] removes),
//! and the corner vertex keeps no triangle. The faces that meet at the
//! corner then meet at unmerged vertices of the cubes around it instead,
//! held at the centroids of their crossings, inside the solid, because the
//! corner claims them (section 8) although no quadrilateral joins them to
//! it.
//!
//! Those vertices are the corner: they are mapped to it as if merged, and
//! the quadrilaterals are collapsed and triangulated again. Kept only when
//! the corner has triangles again, every edge of the mesh still has
//! exactly one triangle each way and no vertex gains a second fan (where
//! the wedge's sides are thinner than a cube, the corner can join two
//! sheets that touch only there); otherwise the nearest of them alone is
//! tried, then the nearest vertex the cubes around were merged into (on
//! 1, 1, 2.5 grids all of them can belong to the chains leading to the
//! corner), then nothing.

use crate::collapse::remove_opposite_pairs;
use crate::dual::{triangulate, DualVertices};
use crate::features::{IsoVertex, MergeMap, Selection};
use crate::grid::Grid;
use crate::mesh::FeatureKind;
use crate::pockets::singular_vertices;
use crate::scan::CubeScan;
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

/// Triangles of the quadrilaterals `quads` (dual vertex ids) collapsed
/// through `vertex_map` (section 10).
pub fn collapse_quads(
    quads: &[[u32; 4]],
    vertex_map: &[u32],
    positions: &[[f64; 3]],
    reverse: bool,
) -> Vec<[u32; 3]> {
    let polys: Vec<[u32; 4]> = quads
        .iter()
        .map(|q| q.map(|v| vertex_map[v as usize]))
        .collect();
    triangulate(&polys, positions, reverse)
}

/// Whether every directed edge appears once and its reverse once.
fn edges_manifold(triangles: &[[u32; 3]]) -> bool {
    let mut directed: HashSet<(u32, u32)> =
        HashSet::with_capacity_and_hasher(triangles.len() * 3, Default::default());
    for t in triangles {
        for k in 0..3 {
            if !directed.insert((t[k], t[(k + 1) % 3])) {
                return false;
            }
        }
    }
    directed.iter().all(|&(a, b)| directed.contains(&(b, a)))
}

/// The vertices that may stand in for a lost corner in active cube `s`,
/// nearest to its location first: the unmerged vertices with triangles in
/// the cubes sharing a grid vertex with `s`, and the (merged) vertices those
/// cubes' other vertices map to, not corners themselves.
struct Candidates {
    unmerged: Vec<u32>,
    mapped: Vec<u32>,
}

#[allow(clippy::too_many_arguments)]
fn candidates(
    grid: &Grid,
    scan: &CubeScan,
    dv: &DualVertices,
    map: &MergeMap,
    vertex_map: &[u32],
    kinds: &[FeatureKind],
    used: &HashSet<u32>,
    positions: &[[f64; 3]],
    s: usize,
) -> Candidates {
    let rep = dv.first_vertex[s];
    let at = positions[rep as usize];
    let mut unmerged: Vec<(f64, u32)> = Vec::new();
    let mut mapped: Vec<(f64, u32)> = Vec::new();
    let distance = |v: u32| -> f64 {
        let p = positions[v as usize];
        (0..3).map(|k| (p[k] - at[k]).powi(2)).sum()
    };
    for (a, _) in scan.active_around(grid, grid.cube_coords(scan.active[s])) {
        for v in dv.vertices_of(a) {
            let m = vertex_map[v as usize];
            if !used.contains(&m) || m == rep {
                continue;
            }
            if map.vertex_target[v as usize].is_none() {
                unmerged.push((distance(m), m));
            } else if kinds[m as usize] != FeatureKind::Corner {
                mapped.push((distance(m), m));
            }
        }
    }
    let order = |mut l: Vec<(f64, u32)>| -> Vec<u32> {
        l.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        l.dedup_by_key(|x| x.1);
        l.into_iter().map(|(_, v)| v).collect()
    };
    Candidates {
        unmerged: order(unmerged),
        mapped: order(mapped),
    }
}

/// What the collapse becomes once lost corners are reattached.
#[derive(Debug, Clone, PartialEq)]
pub struct Reattached {
    pub corners: usize,
    pub triangles: Vec<[u32; 3]>,
    /// Fins removed from the new triangles.
    pub removed_fins: usize,
}

/// Reattach every selected corner whose vertex has no triangle in
/// `triangles` (see the module docs): updates `vertex_map` and returns the
/// new triangles, or None when no corner was lost or none could be
/// reattached. Corners are taken in selection order, so the result does not
/// depend on the number of threads.
#[allow(clippy::too_many_arguments)]
pub fn reattach_lost_corners(
    grid: &Grid,
    scan: &CubeScan,
    dv: &DualVertices,
    isov: &[IsoVertex],
    selection: &Selection,
    map: &MergeMap,
    quads: &[[u32; 4]],
    vertex_map: &mut [u32],
    triangles: &[[u32; 3]],
    positions: &[[f64; 3]],
    kinds: &[FeatureKind],
    reverse: bool,
) -> Option<Reattached> {
    let mut current: Option<Reattached> = None;
    // Which vertices have triangles: built once, and again only after a
    // reattachment changed the triangles.
    let used_by = |tris: &[[u32; 3]]| -> HashSet<u32> { tris.iter().flatten().copied().collect() };
    let mut used_cache: Option<HashSet<u32>> = None;
    let mut singular = singular_vertices(triangles).len();
    for &s in &selection.order {
        let s = s as usize;
        if isov[s].kind != FeatureKind::Corner {
            continue;
        }
        let tris = current.as_ref().map_or(triangles, |r| &r.triangles);
        let used = used_cache.get_or_insert_with(|| used_by(tris));
        let rep = dv.first_vertex[s];
        if used.contains(&rep) {
            continue;
        }
        let found = candidates(grid, scan, dv, map, vertex_map, kinds, used, positions, s);
        // All unmerged ones first (the faces meet at one point, and one left
        // out would lie on a chain through it), then the nearest alone, then
        // the nearest vertex of a chain leading to the corner.
        let mut tries: Vec<&[u32]> = Vec::new();
        if !found.unmerged.is_empty() {
            tries.push(&found.unmerged);
            if found.unmerged.len() > 1 {
                tries.push(&found.unmerged[..1]);
            }
        }
        if !found.mapped.is_empty() {
            tries.push(&found.mapped[..1]);
        }
        for group in tries {
            let trial: HashMap<u32, u32> = group.iter().map(|&v| (v, rep)).collect();
            let new_map: Vec<u32> = vertex_map
                .iter()
                .map(|&m| trial.get(&m).copied().unwrap_or(m))
                .collect();
            let mut new_tris = collapse_quads(quads, &new_map, positions, reverse);
            let fins = remove_opposite_pairs(&mut new_tris) / 2;
            let attached = new_tris.iter().any(|t| t.contains(&rep));
            if !(attached && edges_manifold(&new_tris)) {
                continue;
            }
            let new_singular = singular_vertices(&new_tris).len();
            if new_singular <= singular {
                singular = new_singular;
                vertex_map.copy_from_slice(&new_map);
                let corners = current.as_ref().map_or(0, |r| r.corners) + 1;
                current = Some(Reattached {
                    corners,
                    triangles: new_tris,
                    removed_fins: fins,
                });
                used_cache = None;
                break;
            }
        }
    }
    current
}
