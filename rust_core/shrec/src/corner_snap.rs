//! Truncated corners: a small triangle of three feature vertices where a
//! corner should be one vertex.
//!
//! When the 0D feature of a corner is not found or not selected (on 1, 1, 2.5
//! grids the three faces' unit-grid normals can leave one singular value
//! under the threshold, so the corner cubes come out as 1D), the three edges
//! leaving the corner are selected up to a cube or two from it and the mesh
//! closes the gap with one triangle between their last vertices: a chamfer,
//! whose three vertices each have three sharp edges. The corner is where the
//! three chains meet, so the three vertices are merged into one at the
//! point closest (least squares) to the three chains' last edges, and it
//! becomes a corner vertex. Done only when the merge keeps every edge
//! manifold, turns no triangle over, leaves no new triangle under
//! [`crate::crease_repair::CreaseRepairParams::min_angle_deg`], and the
//! point lies within two of the triangle's longest edges of its centroid.
//!
//! [`place_misplaced_corners`] handles the other outcome of the same cause:
//! one edge vertex where the three chains meet, left a fraction of a cube
//! from the corner on one of them, moves onto their meeting point.

use crate::crease_repair::{is_sharp, sharp_graph, CreaseRepairParams};
use crate::edges::EdgeIndex;
use crate::flip::spoils_triangle;
use crate::mesh::FeatureKind;
use crate::vec3::{dot, sub, triangle_normal as normal, V3 as V};
use nalgebra::{Matrix3, Vector3};
use rustc_hash::FxHashMap as HashMap;

/// Smallest eigenvalue of the least-squares system below which the three
/// chains are too close to parallel to meet at a point.
const MIN_LINE_SPREAD: f64 = 0.1;

/// The point closest, in least squares, to the lines through `points[i]`
/// with directions `dirs[i]`; None when the lines are nearly parallel.
fn closest_to_lines(points: &[V], dirs: &[V]) -> Option<V> {
    let mut m = Matrix3::zeros();
    let mut r = Vector3::zeros();
    for (p, d) in points.iter().zip(dirs) {
        let d = Vector3::from(*d);
        let len = d.norm();
        if len == 0.0 {
            return None;
        }
        let d = d / len;
        let proj = Matrix3::identity() - d * d.transpose();
        m += proj;
        r += proj * Vector3::from(*p);
    }
    let eigen = m.symmetric_eigen();
    if eigen.eigenvalues.min() < MIN_LINE_SPREAD {
        return None;
    }
    m.try_inverse().map(|inv| (inv * r).into())
}

/// What both corner repairs start from: the angle limits and the
/// sharp-edge graph of the mesh as it is.
struct Start {
    cos_sharp: f64,
    cos_min_angle: f64,
    degree: Vec<u32>,
    sharp_edges: Vec<(u32, u32)>,
}

/// [`Start`] for the mesh, or None when the repairs are off.
fn start(triangles: &[[u32; 3]], positions: &[V], params: &CreaseRepairParams) -> Option<Start> {
    if !params.enabled {
        return None;
    }
    let cos_sharp = params.cos_sharp();
    let index = EdgeIndex::new(triangles);
    let (degree, sharp_edges) = sharp_graph(&index, triangles, positions, cos_sharp);
    Some(Start {
        cos_sharp,
        cos_min_angle: params.min_angle_deg.to_radians().cos(),
        degree,
        sharp_edges,
    })
}

/// Merge the vertices of truncated corners (see the module docs) in place;
/// returns how many corners were restored. Triangles are visited in order,
/// so the result does not depend on the number of threads.
pub fn snap_truncated_corners(
    triangles: &mut Vec<[u32; 3]>,
    positions: &mut [V],
    kinds: &mut [FeatureKind],
    params: &CreaseRepairParams,
) -> usize {
    snap(triangles, positions, kinds, params).0
}

/// [`snap_truncated_corners`] then [`place_misplaced_corners`]: (corners
/// snapped, corners placed). When no triangle was a candidate for snapping
/// the mesh is untouched, and the placement reuses the sharp-edge graph
/// the snapping built instead of building it again.
///
/// `graph`, when given, is the mesh's sharp-edge graph at this cos_sharp
/// (what the sharp-graph repair started from when it changed nothing).
pub(crate) fn snap_and_place_corners(
    triangles: &mut Vec<[u32; 3]>,
    positions: &mut [V],
    kinds: &mut [FeatureKind],
    params: &CreaseRepairParams,
    graph: Option<crate::crease_repair::SharpGraph>,
) -> (usize, usize) {
    let begin = match graph {
        Some((degree, sharp_edges)) if params.enabled => Some(Start {
            cos_sharp: params.cos_sharp(),
            cos_min_angle: params.min_angle_deg.to_radians().cos(),
            degree,
            sharp_edges,
        }),
        _ => start(triangles, positions, params),
    };
    let (snapped, unchanged) = snap_from(triangles, positions, kinds, begin);
    let start = unchanged.or_else(|| start(triangles, positions, params));
    let placed = start.map_or(0, |s| place(triangles, positions, kinds, s));
    (snapped, placed)
}

/// The snapping, and its start when no triangle was a candidate.
fn snap(
    triangles: &mut Vec<[u32; 3]>,
    positions: &mut [V],
    kinds: &mut [FeatureKind],
    params: &CreaseRepairParams,
) -> (usize, Option<Start>) {
    let begin = start(triangles, positions, params);
    snap_from(triangles, positions, kinds, begin)
}

/// [`snap`] from the mesh's start (None when the repairs are off).
fn snap_from(
    triangles: &mut Vec<[u32; 3]>,
    positions: &mut [V],
    kinds: &mut [FeatureKind],
    begin: Option<Start>,
) -> (usize, Option<Start>) {
    let Some(begin) = begin else {
        return (0, None);
    };
    let Start {
        cos_sharp,
        cos_min_angle,
        ref degree,
        ref sharp_edges,
    } = begin;
    // Candidates: triangles of three feature vertices with three sharp
    // edges each (try_snap checks the rest on the mesh as it is then).
    let candidates: Vec<[u32; 3]> = triangles
        .iter()
        .copied()
        .filter(|t| {
            (0..3).all(|k| {
                let (x, y) = (t[k], t[(k + 1) % 3]);
                kinds[x as usize] != FeatureKind::Smooth
                    && degree[x as usize] == 3
                    && sharp_edges.binary_search(&(x.min(y), x.max(y))).is_ok()
            })
        })
        .collect();
    if candidates.is_empty() {
        return (0, Some(begin));
    }
    let mut snapped = 0;
    for c in candidates {
        let Some(t) = triangles.iter().position(|&t| t == c) else {
            continue;
        };
        if let Some(new) = try_snap(triangles, positions, kinds, t, cos_sharp, cos_min_angle) {
            *triangles = new;
            snapped += 1;
        }
    }
    (snapped, None)
}

/// The mesh with the truncated corner at triangle `t` merged, and the
/// merged vertex moved and marked as a corner; None when `t` is not one or
/// the merge is refused.
fn try_snap(
    triangles: &[[u32; 3]],
    positions: &mut [V],
    kinds: &mut [FeatureKind],
    t: usize,
    cos_sharp: f64,
    cos_min_angle: f64,
) -> Option<Vec<[u32; 3]>> {
    let tri = triangles[t];
    if tri
        .iter()
        .any(|&v| kinds[v as usize] == FeatureKind::Smooth)
    {
        return None;
    }
    let p = |v: u32| positions[v as usize];
    let tn = |t: [u32; 3]| normal(p(t[0]), p(t[1]), p(t[2]));
    // Triangles around each of the three vertices.
    let around = |v: u32| -> Vec<usize> {
        triangles
            .iter()
            .enumerate()
            .filter(|(_, t)| t.contains(&v))
            .map(|(i, _)| i)
            .collect()
    };
    let stars: Vec<Vec<usize>> = tri.iter().map(|&v| around(v)).collect();
    // Sharp neighbours of vertex k of the triangle.
    let sharp_neighbours = |k: usize| -> Option<Vec<u32>> {
        let v = tri[k];
        let mut edges: HashMap<u32, Vec<usize>> = HashMap::default();
        for &i in &stars[k] {
            for &o in &triangles[i] {
                if o != v {
                    edges.entry(o).or_default().push(i);
                }
            }
        }
        let mut out = Vec::new();
        let mut keys: Vec<u32> = edges.keys().copied().collect();
        keys.sort_unstable();
        for o in keys {
            let ts = &edges[&o];
            if ts.len() != 2 {
                return None;
            }
            if is_sharp(tn(triangles[ts[0]]), tn(triangles[ts[1]]), cos_sharp) {
                out.push(o);
            }
        }
        Some(out)
    };
    let mut outward = Vec::with_capacity(3);
    for k in 0..3 {
        let nb = sharp_neighbours(k)?;
        let others = [tri[(k + 1) % 3], tri[(k + 2) % 3]];
        if nb.len() != 3 || !others.iter().all(|o| nb.contains(o)) {
            return None;
        }
        let out = nb.into_iter().find(|o| !tri.contains(o))?;
        outward.push(out);
    }
    let corner = closest_to_lines(
        &tri.map(p),
        &[0, 1, 2].map(|k| sub(p(tri[k]), p(outward[k]))),
    )?;
    let centroid = [0, 1, 2].map(|i| (p(tri[0])[i] + p(tri[1])[i] + p(tri[2])[i]) / 3.0);
    let longest = (0..3)
        .map(|k| {
            let d = sub(p(tri[k]), p(tri[(k + 1) % 3]));
            dot(d, d).sqrt()
        })
        .fold(0.0, f64::max);
    let off = sub(corner, centroid);
    if dot(off, off).sqrt() > 2.0 * longest {
        return None;
    }
    // Merge b and c into a at the corner.
    let a = tri[0];
    let rename = |v: u32| if tri.contains(&v) { a } else { v };
    let pos_after = |v: u32| if v == a { corner } else { p(v) };
    let mut touched: Vec<usize> = stars.iter().flatten().copied().collect();
    touched.sort_unstable();
    touched.dedup();
    let mut out = Vec::with_capacity(triangles.len());
    let mut changed = Vec::new();
    for (i, &old) in triangles.iter().enumerate() {
        if touched.binary_search(&i).is_err() {
            out.push(old);
            continue;
        }
        let new = old.map(rename);
        if new[0] == new[1] || new[1] == new[2] || new[0] == new[2] {
            continue;
        }
        if spoils_triangle(old.map(p), new.map(pos_after), cos_min_angle) {
            return None;
        }
        changed.push(new);
        out.push(new);
    }
    // Every edge at the merged vertex: one triangle each way. Only changed
    // triangles hold it (the others never held a, b or c), and every other
    // edge keeps its triangles (a vanishing triangle has two of a, b, c).
    let mut directed: HashMap<(u32, u32), u32> = HashMap::default();
    for t in &changed {
        for k in 0..3 {
            let e = (t[k], t[(k + 1) % 3]);
            if e.0 == a || e.1 == a {
                *directed.entry(e).or_default() += 1;
            }
        }
    }
    for (&(x, y), &n) in &directed {
        if n != 1 || directed.get(&(y, x)) != Some(&1) {
            return None;
        }
    }
    positions[a as usize] = corner;
    kinds[a as usize] = FeatureKind::Corner;
    Some(out)
}

/// A vertex moved onto its corner lies at most this fraction of its
/// shortest sharp edge from where it was: farther, the three chains are not
/// one corner's.
const MAX_CORNER_MOVE: f64 = 0.5;

/// The point found must lie on all three chain lines to within this
/// fraction of the shortest sharp edge: three lines meeting at a point, not
/// a chain crossed by a third one.
const MAX_LINE_MISS: f64 = 0.25;

/// Misplaced corners: an edge vertex at which three sharp chains meet,
/// placed on one of the three edges a fraction of a cube from the corner
/// (when selection took a 1D cube beside a corner whose own cube stayed
/// 1D). The triangles between it and the other two chains then lie across a
/// face at an angle (TwoCubes at 1,1,2.5 spacing: 18 degrees over a face).
/// The vertex moves to the least-squares meeting point of the three chains'
/// next edges and becomes a corner vertex, when each neighbour along a chain
/// continues it (two sharp edges), the point lies on the three lines and
/// near the vertex ([`MAX_LINE_MISS`], [`MAX_CORNER_MOVE`]), and no triangle
/// around it turns over or gets a new angle under
/// [`CreaseRepairParams::min_angle_deg`]. Vertices are visited in id order.
/// Returns how many moved.
pub fn place_misplaced_corners(
    triangles: &[[u32; 3]],
    positions: &mut [V],
    kinds: &mut [FeatureKind],
    params: &CreaseRepairParams,
) -> usize {
    start(triangles, positions, params).map_or(0, |s| place(triangles, positions, kinds, s))
}

/// [`place_misplaced_corners`] from the sharp-edge graph of the mesh as it is.
fn place(
    triangles: &[[u32; 3]],
    positions: &mut [V],
    kinds: &mut [FeatureKind],
    start: Start,
) -> usize {
    let Start {
        cos_min_angle,
        degree,
        sharp_edges,
        ..
    } = start;
    let mut sharp_of: Vec<Vec<u32>> = vec![Vec::new(); positions.len()];
    for &(x, y) in &sharp_edges {
        sharp_of[x as usize].push(y);
        sharp_of[y as usize].push(x);
    }
    // The triangles around each vertex, built the first time a candidate
    // needs them (most meshes have none).
    let mut star: Option<(Vec<u32>, Vec<u32>)> = None;
    let mut moved = 0;
    for v in 0..positions.len() {
        if kinds[v] != FeatureKind::Edge || degree[v] != 3 || sharp_of[v].len() != 3 {
            continue;
        }
        let mut points = Vec::with_capacity(3);
        let mut dirs = Vec::with_capacity(3);
        for &n in &sharp_of[v] {
            let n = n as usize;
            if degree[n] != 2 || sharp_of[n].len() != 2 {
                break;
            }
            let next = sharp_of[n].iter().copied().find(|&m| m as usize != v);
            let Some(m) = next else { break };
            points.push(positions[n]);
            dirs.push(sub(positions[n], positions[m as usize]));
        }
        if points.len() != 3 {
            continue;
        }
        let Some(corner) = closest_to_lines(&points, &dirs) else {
            continue;
        };
        let shortest = sharp_of[v]
            .iter()
            .map(|&n| {
                let d = sub(positions[n as usize], positions[v]);
                dot(d, d).sqrt()
            })
            .fold(f64::INFINITY, f64::min);
        let moved_by = sub(corner, positions[v]);
        if dot(moved_by, moved_by).sqrt() > MAX_CORNER_MOVE * shortest {
            continue;
        }
        let misses = points.iter().zip(&dirs).any(|(p, d)| {
            let w = sub(corner, *p);
            let dd = dot(*d, *d);
            let along = dot(w, *d) / dd;
            let r = [0, 1, 2].map(|t| w[t] - along * d[t]);
            dot(r, r).sqrt() > MAX_LINE_MISS * shortest
        });
        if misses {
            continue;
        }
        let old = |u: u32| positions[u as usize];
        let new = |u: u32| if u as usize == v { corner } else { old(u) };
        let (start, list) = star.get_or_insert_with(|| crate::pockets::vertex_stars(triangles));
        // v has sharp edges, so it is a corner of some triangle and has a list.
        let around = &list[start[v] as usize..start[v + 1] as usize];
        let acceptable = around.iter().all(|&t| {
            let tri = triangles[t as usize];
            !spoils_triangle(tri.map(old), tri.map(new), cos_min_angle)
        });
        if acceptable {
            positions[v] = corner;
            kinds[v] = FeatureKind::Corner;
            moved += 1;
        }
    }
    moved
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_meshes::{canonical, cube};
    use crate::vec3::cross;

    /// The cube with corner 7 at (1, 1, 1) cut off by a triangle between
    /// three edge vertices `h` from it on the three cube edges.
    fn truncated_cube(h: f64) -> (Vec<V>, Vec<FeatureKind>, Vec<[u32; 3]>, [u32; 3]) {
        let (mut pos, mut kinds, tris) = cube();
        // The chamfer vertex on the cube edge from corner 7 to corner k.
        let mut on_edge: HashMap<u32, u32> = HashMap::default();
        for k in [3u32, 5, 6] {
            let d = sub(pos[k as usize], pos[7]);
            on_edge.insert(k, pos.len() as u32);
            pos.push([0, 1, 2].map(|i| pos[7][i] + h * d[i]));
            kinds.push(FeatureKind::Edge);
        }
        let mut out = Vec::new();
        for t in tris {
            let Some(at) = t.iter().position(|&v| v == 7) else {
                out.push(t);
                continue;
            };
            // (centre, k, 7) or (centre, 7, k): 7 goes to the vertex on its
            // edge to k, and the face's gap is closed once, at (centre, k, 7).
            let mut new = t;
            let k = if at == 2 { t[1] } else { t[2] };
            new[at] = on_edge[&k];
            out.push(new);
            if at == 2 {
                // The next triangle of the fan is (centre, 7, k2): find k2.
                let centre = t[0];
                let k2 = [3u32, 5, 6]
                    .into_iter()
                    .find(|&k2| {
                        k2 != k
                            && pos[k2 as usize]
                                .iter()
                                .zip(&pos[centre as usize])
                                .any(|(a, b)| a == b && *a == 1.0)
                    })
                    .unwrap();
                out.push([centre, on_edge[&k], on_edge[&k2]]);
            }
        }
        let mut chamfer = [on_edge[&3], on_edge[&5], on_edge[&6]];
        let n = cross(
            sub(pos[chamfer[1] as usize], pos[chamfer[0] as usize]),
            sub(pos[chamfer[2] as usize], pos[chamfer[0] as usize]),
        );
        if dot(n, [1.0, 1.0, 1.0]) < 0.0 {
            chamfer.swap(1, 2);
        }
        out.push(chamfer);
        (pos, kinds, out, chamfer)
    }

    #[test]
    fn a_truncated_corner_becomes_one_corner_vertex() {
        let (clean_pos, _, clean) = cube();
        let (mut pos, mut kinds, mut tris, chamfer) = truncated_cube(0.2);
        assert_eq!(tris.len(), clean.len() + 4);
        let params = CreaseRepairParams::default();
        assert_eq!(
            snap_truncated_corners(&mut tris, &mut pos, &mut kinds, &params),
            1
        );
        // The first chamfer vertex survives, at the corner, as a corner.
        let kept = chamfer[0];
        assert_eq!(kinds[kept as usize], FeatureKind::Corner);
        for i in 0..3 {
            assert!((pos[kept as usize][i] - clean_pos[7][i]).abs() < 1e-12);
        }
        let renamed: Vec<[u32; 3]> = clean
            .iter()
            .map(|t| t.map(|v| if v == 7 { kept } else { v }))
            .collect();
        assert_eq!(canonical(&tris), canonical(&renamed));
    }

    /// Runs the snap and checks that it changed nothing.
    fn assert_untouched(mut pos: Vec<V>, mut kinds: Vec<FeatureKind>, mut tris: Vec<[u32; 3]>) {
        let before = (pos.clone(), kinds.clone(), tris.clone());
        let params = CreaseRepairParams::default();
        assert_eq!(
            snap_truncated_corners(&mut tris, &mut pos, &mut kinds, &params),
            0
        );
        assert_eq!((pos, kinds, tris), before);
    }

    #[test]
    fn a_clean_cube_has_no_truncated_corner() {
        let (pos, kinds, tris) = cube();
        assert_untouched(pos, kinds, tris);
    }

    #[test]
    fn a_smooth_chamfer_is_left_alone() {
        // The same cut, but with face vertices: a bevel the surface really has.
        let (pos, mut kinds, tris, chamfer) = truncated_cube(0.2);
        for v in chamfer {
            kinds[v as usize] = FeatureKind::Smooth;
        }
        assert_untouched(pos, kinds, tris);
    }

    /// A 4 x 4 grid cube whose corner at the origin is an edge vertex moved
    /// `h` along the cube edge on the x axis.
    fn cube_with_corner_moved(h: f64) -> (Vec<V>, Vec<FeatureKind>, Vec<[u32; 3]>, usize) {
        let (mut pos, mut kinds, tris) = crate::test_meshes::grid_cube(4, || true);
        let origin = pos.iter().position(|p| *p == [0.0; 3]).unwrap();
        pos[origin] = [h, 0.0, 0.0];
        kinds[origin] = FeatureKind::Edge;
        (pos, kinds, tris, origin)
    }

    #[test]
    fn an_edge_vertex_where_three_chains_meet_moves_onto_the_corner() {
        let (mut pos, mut kinds, tris, v) = cube_with_corner_moved(0.05);
        let n =
            place_misplaced_corners(&tris, &mut pos, &mut kinds, &CreaseRepairParams::default());
        assert_eq!(n, 1);
        assert!(pos[v].iter().all(|x| x.abs() < 1e-12), "{:?}", pos[v]);
        assert_eq!(kinds[v], FeatureKind::Corner);
        // Nothing else moved.
        let (clean, _, _) = crate::test_meshes::grid_cube(4, || true);
        assert!((0..pos.len())
            .filter(|&u| u != v)
            .all(|u| pos[u] == clean[u]));
    }

    #[test]
    fn a_vertex_far_from_the_meeting_point_or_not_an_edge_vertex_stays() {
        // 0.15 along a cube edge of 0.25: more than half the remaining edge.
        let (mut pos, mut kinds, tris, v) = cube_with_corner_moved(0.15);
        let before = pos.clone();
        let p = CreaseRepairParams::default();
        assert_eq!(place_misplaced_corners(&tris, &mut pos, &mut kinds, &p), 0);
        assert_eq!(pos, before);
        assert_eq!(kinds[v], FeatureKind::Edge);
        // A smooth vertex with three sharp edges is a repair's business, not
        // a corner.
        let (mut pos, mut kinds, tris, v) = cube_with_corner_moved(0.05);
        kinds[v] = FeatureKind::Smooth;
        assert_eq!(place_misplaced_corners(&tris, &mut pos, &mut kinds, &p), 0);
        // Switched off.
        let (mut pos, mut kinds, tris, _) = cube_with_corner_moved(0.05);
        let off = CreaseRepairParams {
            enabled: false,
            ..CreaseRepairParams::default()
        };
        assert_eq!(
            place_misplaced_corners(&tris, &mut pos, &mut kinds, &off),
            0
        );
    }

    #[test]
    fn the_closest_point_to_three_axes_is_the_origin() {
        let p = closest_to_lines(
            &[[2.0, 0.0, 0.0], [0.0, 3.0, 0.0], [0.0, 0.0, -1.0]],
            &[[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        )
        .unwrap();
        assert!(p.iter().all(|x| x.abs() < 1e-12));
        // Parallel lines meet nowhere.
        assert!(closest_to_lines(
            &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
            &[[0.0, 0.0, 1.0], [0.0, 0.0, 1.0], [0.0, 0.0, 1.0]],
        )
        .is_none());
    }
}
