//! Edge flips that remove the folds and slivers merging can leave behind.
//!
//! Section 8's tests judge a merge by the triangles around the cube being
//! merged whose other cubes are neither covered nor selected. A quadrilateral
//! whose four cubes all end up mapped (three different selected cubes and a
//! merged neighbour, say) is never judged, and collapses to whatever triangle
//! the map makes of it: three consecutive vertices of a sharp chain (a
//! sliver with an angle near 180 degrees, whose normal is arbitrary), or a
//! triangle lying on the wrong side of a chain edge (a fold). Vertex
//! positions are right in both cases; only the connectivity is wrong, and
//! flipping the shared edge of the bad triangle and its neighbour repairs it
//! without moving a vertex or changing the triangle count.
//!
//! An edge is flipped only when its two triangles are bad (an angle of at
//! least [`FlipParams::cap_angle_deg`] opposite the edge, or normals more
//! than [`FlipParams::fold_angle_deg`] apart), the new edge does not exist
//! yet, and the new pair is strictly better: not folded, facing the way the
//! old pair faced on average, with a larger smallest angle. Real sharp edges
//! (two well-shaped triangles meeting at any dihedral angle below the fold
//! limit) are never touched. Edges are visited in a fixed order, so the
//! result does not depend on the number of threads.

use crate::edges::EdgeIndex;
use crate::vec3::{add, dot, sub, triangle_normal as normal, V3 as V};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// When to flip an edge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FlipParams {
    pub enabled: bool,
    /// A triangle with an angle of at least this (degrees) opposite an edge
    /// is a sliver across that edge.
    pub cap_angle_deg: f64,
    /// Two triangles whose normals are more than this (degrees) apart fold
    /// over their shared edge. Above the 120 degrees of the sharpest benchmark
    /// feature (a 60 degree dihedral). A real edge sharper than 30 degrees
    /// (a knife edge) counts as a fold too, and its two triangles may be
    /// flipped when that gives a better pair facing the same way: for such
    /// parts raise this limit towards 180.
    pub fold_angle_deg: f64,
    /// Sweeps over the candidate edges; each sweep only looks at edges next to
    /// a flip of the previous one.
    pub max_sweeps: usize,
}

impl Default for FlipParams {
    fn default() -> Self {
        Self {
            enabled: true,
            cap_angle_deg: 160.0,
            fold_angle_deg: 150.0,
            max_sweeps: 8,
        }
    }
}

/// Cosine of the angle at `p` in triangle (p, q, r); None when degenerate.
pub(crate) fn cos_at(p: V, q: V, r: V) -> Option<f64> {
    let (u, w) = (sub(q, p), sub(r, p));
    let n = (dot(u, u) * dot(w, w)).sqrt();
    (n > 0.0).then(|| dot(u, w) / n)
}

/// Cosine of the smallest angle of a triangle (1 when degenerate: worst).
pub(crate) fn min_angle_cos(p: V, q: V, r: V) -> f64 {
    // The smallest angle has the largest cosine.
    [cos_at(p, q, r), cos_at(q, r, p), cos_at(r, p, q)]
        .into_iter()
        .map(|c| c.unwrap_or(1.0))
        .fold(-1.0, f64::max)
}

/// Cosine of the angle between two vectors; None when one is zero.
pub(crate) fn cos_between(u: V, w: V) -> Option<f64> {
    let n = (dot(u, u) * dot(w, w)).sqrt();
    (n > 0.0).then(|| dot(u, w) / n)
}

/// True when a triangle whose corners move from `old` to `new` turns over
/// (or degenerates), or gets a smallest angle under the limit whose cosine
/// is `cos_min_angle` and that it did not have: what the mesh repairs refuse.
pub(crate) fn spoils_triangle(old: [V; 3], new: [V; 3], cos_min_angle: f64) -> bool {
    let (before, after) = (
        normal(old[0], old[1], old[2]),
        normal(new[0], new[1], new[2]),
    );
    let turned = cos_between(before, after).is_none_or(|c| c <= 0.0);
    let q_old = min_angle_cos(old[0], old[1], old[2]);
    let q_new = min_angle_cos(new[0], new[1], new[2]);
    turned || (q_new > cos_min_angle && q_new > q_old)
}

/// The vertex of `tri` that is not `a` or `b`.
pub(crate) fn apex(tri: [u32; 3], a: u32, b: u32) -> u32 {
    tri.into_iter()
        .find(|&v| v != a && v != b)
        .expect("a triangle has three distinct vertices")
}

/// Flip bad edges of the oriented triangle mesh in place; returns how many
/// edges were flipped. `positions` are indexed by the triangles' vertex ids.
pub fn flip_bad_edges(triangles: &mut [[u32; 3]], positions: &[V], params: &FlipParams) -> usize {
    if !params.enabled {
        return 0;
    }
    flip_sweeps(triangles, positions, params, true)
}

/// The sweeps of [`flip_bad_edges`]; with `judge_ahead`, the first one's
/// edges judged in parallel up front (the same flips, as a test checks).
fn flip_sweeps(
    triangles: &mut [[u32; 3]],
    positions: &[V],
    params: &FlipParams,
    judge_ahead: bool,
) -> usize {
    let cos_cap = params.cap_angle_deg.to_radians().cos();
    let cos_fold = params.fold_angle_deg.to_radians().cos();
    let mut index = EdgeIndex::new(triangles);
    // What the first sweep decides for an edge depends only on its two
    // triangles, their apexes and whether the apexes are joined. Until a
    // flip touches one of those four vertices that is as it was before the
    // sweep, so the edges are looked at against the mesh as it came, in
    // parallel, and the sweep judges only those that may be due and those
    // some flip came near. "May be due" is the first test of [`judge`]
    // (a sliver or a fold) without the rest, which needs the index.
    // Per candidate (an edge of two triangles, in key order): whether it
    // may be due, and the apexes of its triangles (`u32::MAX` when they are
    // not a consistently oriented pair).
    let ahead: Vec<((u32, u32), bool, [u32; 2])> = index
        .initial_edges_par()
        .expect("a fresh index")
        .filter(|(_, sides)| sides.len() == 2)
        .map(|((a, c), sides)| {
            let (s, u) = (sides[0], sides[1]);
            if s.forward == u.forward {
                return ((a, c), !judge_ahead, [u32::MAX; 2]);
            }
            // t1 holds a -> c (a < c: the forward side).
            let (t1, t2) = if s.forward {
                (s.triangle, u.triangle)
            } else {
                (u.triangle, s.triangle)
            };
            let b = apex(triangles[t1 as usize], a, c);
            let d = apex(triangles[t2 as usize], a, c);
            let may = !judge_ahead || bad_pair(positions, [a, b, c, d], cos_cap, cos_fold);
            ((a, c), may, [b, d])
        })
        .collect();
    let mut candidates: Vec<(u32, u32)> = ahead.iter().map(|&(e, _, _)| e).collect();
    let mut touched_vertex = vec![false; positions.len()];
    let mut flips = 0;
    for sweep in 0..params.max_sweeps {
        let mut touched: Vec<(u32, u32)> = Vec::new();
        for (i, &(a, c)) in candidates.iter().enumerate() {
            let first = ahead.get(i).filter(|_| sweep == 0);
            if first
                .is_some_and(|&(_, may, apexes)| !may && untouched([a, c], apexes, &touched_vertex))
            {
                continue;
            }
            let Some((t1, t2, b, d)) =
                judge(&index, triangles, positions, (a, c), cos_cap, cos_fold)
            else {
                continue;
            };
            touched.extend(index.flip(triangles, (t1, t2), [a, b, c, d]));
            for v in [a, b, c, d] {
                touched_vertex[v as usize] = true;
            }
            flips += 1;
        }
        if touched.is_empty() {
            break;
        }
        touched.sort_unstable();
        touched.dedup();
        candidates = touched;
    }
    flips
}

/// True when no flip has touched the ends of an edge or the apexes of its
/// two triangles (`u32::MAX`: it had none). A flip rewrites two triangles
/// and touches all four of their vertices, so such an edge keeps its
/// triangles (or its lack of a pair) and whether its apexes are joined (a
/// flip joins and parts only vertices it touches).
fn untouched(ends: [u32; 2], apexes: [u32; 2], touched: &[bool]) -> bool {
    ends.iter()
        .chain(apexes.iter().filter(|&&v| v != u32::MAX))
        .all(|&v| !touched[v as usize])
}

/// True when triangles (a, c, b) and (c, a, d) are bad: a sliver across
/// a-c (an angle opposite it of at least the cap angle) or a fold over it.
fn bad_pair(positions: &[V], [a, b, c, d]: [u32; 4], cos_cap: f64, cos_fold: f64) -> bool {
    let p = |v: u32| positions[v as usize];
    let (pa, pb, pc, pd) = (p(a), p(b), p(c), p(d));
    let cap = cos_at(pb, pa, pc).is_some_and(|x| x <= cos_cap)
        || cos_at(pd, pa, pc).is_some_and(|x| x <= cos_cap);
    cap || cos_between(normal(pa, pc, pb), normal(pc, pa, pd)).is_some_and(|x| x < cos_fold)
}

/// The flip of edge `(a, c)` when it is due: its triangles `t1` (holding
/// a -> c) and `t2` and their apexes `b` and `d`, when the edge is a
/// consistently oriented manifold edge whose triangles are bad and whose
/// flipped pair is better (see the module documentation).
fn judge(
    index: &EdgeIndex,
    triangles: &[[u32; 3]],
    positions: &[V],
    (a, c): (u32, u32),
    cos_cap: f64,
    cos_fold: f64,
) -> Option<(u32, u32, u32, u32)> {
    let p = |v: u32| positions[v as usize];
    // t1 holds a -> c, t2 holds c -> a: a consistently oriented manifold
    // edge. Anything else is left alone.
    let (Some(t1), Some(t2)) = (index.half(a, c), index.half(c, a)) else {
        return None;
    };
    if index.count(a, c) != 2 {
        return None;
    }
    let (tri1, tri2) = (triangles[t1 as usize], triangles[t2 as usize]);
    let b = apex(tri1, a, c);
    let d = apex(tri2, a, c);
    if b == d || index.count(b, d) > 0 {
        return None;
    }
    if !bad_pair(positions, [a, b, c, d], cos_cap, cos_fold) {
        return None;
    }
    let (pa, pb, pc, pd) = (p(a), p(b), p(c), p(d));
    let n1 = normal(pa, pc, pb);
    let n2 = normal(pc, pa, pd);
    let fold = cos_between(n1, n2).is_some_and(|x| x < cos_fold);
    // New pair: (b, a, d) and (d, c, b).
    let m1 = normal(pb, pa, pd);
    let m2 = normal(pd, pc, pb);
    let old_sum = add(n1, n2);
    let faces_on = |m: V| cos_between(m, old_sum).is_some_and(|x| x > 0.0);
    let new_fold = cos_between(m1, m2).is_none_or(|x| x < cos_fold);
    if new_fold || !faces_on(m1) || !faces_on(m2) {
        return None;
    }
    let old_quality = min_angle_cos(pa, pc, pb).max(min_angle_cos(pc, pa, pd));
    let new_quality = min_angle_cos(pb, pa, pd).max(min_angle_cos(pd, pc, pb));
    // Smaller cosine of the smallest angle = larger smallest angle; a fold
    // is worse than any angle, so it is always replaced.
    (fold || new_quality < old_quality).then_some((t1, t2, b, d))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four triangles of a square fan whose centre vertex has been pulled
    /// onto one side; the pair across the long diagonal is a sliver.
    #[test]
    fn sliver_across_a_chain_is_flipped() {
        // a, b, c nearly collinear (b in the middle of a-c), d and e off the
        // line on either side.
        let pos = vec![
            [0.0, 0.0, 0.0],  // a
            [1.0, 0.01, 0.0], // b
            [2.0, 0.0, 0.0],  // c
            [1.0, -1.0, 0.0], // d
            [1.0, 1.0, 0.0],  // e
        ];
        // Sliver (a, c, b) above edge a-c, its neighbour (c, a, d) below;
        // (a, b, e) and (b, c, e) close the top.
        let mut tris = vec![[0, 2, 1], [2, 0, 3], [0, 1, 4], [1, 2, 4]];
        let n = flip_bad_edges(&mut tris, &pos, &FlipParams::default());
        assert_eq!(n, 1);
        assert!(tris.contains(&[1, 0, 3]) && tris.contains(&[3, 2, 1]));
    }

    #[test]
    fn fold_over_an_edge_is_flipped() {
        // b lies below edge a-c, but triangle (a, c, b) is on the mesh's
        // upper side of the edge: it faces down while its neighbour (c, a, d)
        // faces up. The flip gives two upward triangles.
        let pos = vec![
            [0.0, 0.0, 0.0],  // a
            [1.0, -0.3, 0.0], // b
            [2.0, 0.0, 0.0],  // c
            [1.0, -1.0, 0.0], // d
        ];
        let mut tris = vec![[0, 2, 1], [2, 0, 3]];
        assert_eq!(flip_bad_edges(&mut tris, &pos, &FlipParams::default()), 1);
        assert_eq!(tris, vec![[1, 0, 3], [3, 2, 1]]);
        let up = |t: [u32; 3]| {
            let p = |i: u32| pos[i as usize];
            normal(p(t[0]), p(t[1]), p(t[2]))[2] > 0.0
        };
        assert!(tris.iter().all(|&t| up(t)));
        // Switched off, nothing changes.
        let mut off = vec![[0, 2, 1], [2, 0, 3]];
        let params = FlipParams {
            enabled: false,
            ..FlipParams::default()
        };
        assert_eq!(flip_bad_edges(&mut off, &pos, &params), 0);
    }

    #[test]
    fn real_sharp_edge_is_kept() {
        // Two well-shaped triangles meeting at a right dihedral angle.
        let pos = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.5, 1.0, 0.0],
            [0.5, 0.0, 1.0],
        ];
        let mut tris = vec![[0, 1, 2], [1, 0, 3]];
        let before = tris.clone();
        assert_eq!(flip_bad_edges(&mut tris, &pos, &FlipParams::default()), 0);
        assert_eq!(tris, before);
    }

    #[test]
    fn existing_edge_blocks_the_flip() {
        let pos = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.01, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, -1.0, 0.0],
            [5.0, 5.0, 5.0],
        ];
        // The flip would create b-d, which another triangle already has.
        let mut tris = vec![[0, 2, 1], [2, 0, 3], [1, 3, 4]];
        let before = tris.clone();
        assert_eq!(flip_bad_edges(&mut tris, &pos, &FlipParams::default()), 0);
        assert_eq!(tris, before);
    }

    #[test]
    fn judging_ahead_flips_as_judging_in_order() {
        // Height fields of a 24 x 24 grid of squares, each split along a
        // pseudo-random diagonal, with rough heights and points pulled
        // towards their neighbours: slivers and folds side by side, so
        // that flips change what later edges see.
        let n = 25u32;
        for seed in 0..6u64 {
            let hash = |i: u64| {
                (i.wrapping_add(seed * 0x51_7cc1)
                    .wrapping_mul(0x9e37_79b9_7f4a_7c15)
                    >> 40) as f64
                    / (1u64 << 24) as f64
            };
            let pos: Vec<V> = (0..n * n)
                .map(|v| {
                    let (i, j) = (f64::from(v % n), f64::from(v / n));
                    // Towards the middle of a square's diagonal: an angle
                    // near 180 degrees in the triangles beside it.
                    let pull = if hash(3 * u64::from(v)) < 0.3 {
                        0.46
                    } else {
                        0.0
                    };
                    let rough = [0.0, 0.02, 0.05, 0.1, 0.2, 30.0][seed as usize];
                    [
                        i - pull,
                        j + pull + 0.02 * hash(3 * u64::from(v) + 1),
                        rough * (hash(3 * u64::from(v) + 2) - 0.5),
                    ]
                })
                .collect();
            let mut tris = Vec::new();
            for j in 0..n - 1 {
                for i in 0..n - 1 {
                    let (a, b, c, d) = (
                        j * n + i,
                        j * n + i + 1,
                        (j + 1) * n + i + 1,
                        (j + 1) * n + i,
                    );
                    if hash(u64::from(a) + 7_000) < 0.5 {
                        tris.extend([[a, b, c], [a, c, d]]);
                    } else {
                        tris.extend([[a, b, d], [b, c, d]]);
                    }
                }
            }
            let params = FlipParams::default();
            let mut ahead = tris.clone();
            let flips = flip_bad_edges(&mut ahead, &pos, &params);
            let mut in_order = tris.clone();
            assert_eq!(
                flips,
                flip_sweeps(&mut in_order, &pos, &params, false),
                "seed {seed}"
            );
            assert_eq!(ahead, in_order, "seed {seed}");
            assert!(flips > 50, "seed {seed}: only {flips} flips");
        }
    }

    /// Flips keep a closed manifold mesh closed and manifold (every edge
    /// on two triangles, one each way, every vertex one fan), which lets the
    /// extraction skip its last pocket removal when only flips changed the
    /// mesh: the new edge of a flip never exists yet, so no edge gets a third
    /// triangle and no vertex a second fan.
    #[test]
    fn flips_keep_a_closed_mesh_manifold() {
        let mut unit = crate::test_meshes::uniform(0x853c_49e6_748f_ea9bu64);
        let mut flipped = 0;
        for round in 0..4 {
            let (mut pos, kinds, mut tris) = crate::test_meshes::grid_cube(8, || unit() < 0.5);
            // Drag face vertices around so that slivers and folds appear.
            let reach = [0.02, 0.05, 0.1, 0.2][round];
            for (p, k) in pos.iter_mut().zip(&kinds) {
                if *k == crate::mesh::FeatureKind::Smooth {
                    for x in p.iter_mut() {
                        *x += reach * (2.0 * unit() - 1.0);
                    }
                }
            }
            assert!(crate::pockets::Topology::new(&tris).is_manifold());
            flipped += flip_bad_edges(&mut tris, &pos, &FlipParams::default());
            assert!(
                crate::pockets::Topology::new(&tris).is_manifold(),
                "round {round}"
            );
            assert!(
                crate::test_meshes::closed_and_oriented(&tris),
                "round {round}"
            );
        }
        assert!(flipped > 10, "only {flipped} flips: the test needs more");
    }
}
