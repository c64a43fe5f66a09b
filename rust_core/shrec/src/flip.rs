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

use crate::vec3::{add, dot, sub, triangle_normal as normal, V3 as V};
use rustc_hash::FxHashMap as HashMap;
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

/// The triangle holding each directed edge, and how many triangles hold
/// each undirected edge (keyed by (smaller, larger) vertex id).
pub(crate) struct EdgeIndex {
    pub half: HashMap<(u32, u32), u32>,
    pub count: HashMap<(u32, u32), u32>,
}

impl EdgeIndex {
    pub fn new(triangles: &[[u32; 3]]) -> Self {
        let mut half = HashMap::with_capacity_and_hasher(triangles.len() * 3, Default::default());
        let mut count: HashMap<(u32, u32), u32> =
            HashMap::with_capacity_and_hasher(triangles.len() * 3 / 2 + 1, Default::default());
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                half.insert((a, b), t as u32);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        Self { half, count }
    }

    /// Replace triangles `t1` = (a, c, b) and `t2` = (c, a, d) by (b, a, d)
    /// and (d, c, b); returns the four outer edges, undirected.
    pub fn flip(
        &mut self,
        triangles: &mut [[u32; 3]],
        (t1, t2): (u32, u32),
        [a, b, c, d]: [u32; 4],
    ) -> [(u32, u32); 4] {
        let new1 = [b, a, d];
        let new2 = [d, c, b];
        triangles[t1 as usize] = new1;
        triangles[t2 as usize] = new2;
        self.half.remove(&(a, c));
        self.half.remove(&(c, a));
        for (t, tri) in [(t1, new1), (t2, new2)] {
            for k in 0..3 {
                self.half.insert((tri[k], tri[(k + 1) % 3]), t);
            }
        }
        self.count.remove(&(a.min(c), a.max(c)));
        self.count.insert((b.min(d), b.max(d)), 2);
        [(a, b), (b, c), (c, d), (d, a)].map(|(x, y)| (x.min(y), x.max(y)))
    }
}

/// Flip bad edges of the oriented triangle mesh in place; returns how many
/// edges were flipped. `positions` are indexed by the triangles' vertex ids.
pub fn flip_bad_edges(triangles: &mut [[u32; 3]], positions: &[V], params: &FlipParams) -> usize {
    if !params.enabled {
        return 0;
    }
    let cos_cap = params.cap_angle_deg.to_radians().cos();
    let cos_fold = params.fold_angle_deg.to_radians().cos();
    let mut index = EdgeIndex::new(triangles);
    let p = |v: u32| positions[v as usize];
    let mut candidates: Vec<(u32, u32)> = index
        .count
        .iter()
        .filter(|&(_, &n)| n == 2)
        .map(|(&e, _)| e)
        .collect();
    candidates.sort_unstable();
    let mut flips = 0;
    for _ in 0..params.max_sweeps {
        let mut touched: Vec<(u32, u32)> = Vec::new();
        for &(a, c) in &candidates {
            // t1 holds a -> c, t2 holds c -> a: a consistently oriented
            // manifold edge. Anything else is left alone.
            let (Some(&t1), Some(&t2)) = (index.half.get(&(a, c)), index.half.get(&(c, a))) else {
                continue;
            };
            if index.count.get(&(a, c)) != Some(&2) {
                continue;
            }
            let (tri1, tri2) = (triangles[t1 as usize], triangles[t2 as usize]);
            let b = apex(tri1, a, c);
            let d = apex(tri2, a, c);
            if b == d || index.count.contains_key(&(b.min(d), b.max(d))) {
                continue;
            }
            let (pa, pb, pc, pd) = (p(a), p(b), p(c), p(d));
            let n1 = normal(pa, pc, pb);
            let n2 = normal(pc, pa, pd);
            let cap = cos_at(pb, pa, pc).is_some_and(|x| x <= cos_cap)
                || cos_at(pd, pa, pc).is_some_and(|x| x <= cos_cap);
            let fold = cos_between(n1, n2).is_some_and(|x| x < cos_fold);
            if !(cap || fold) {
                continue;
            }
            // New pair: (b, a, d) and (d, c, b).
            let m1 = normal(pb, pa, pd);
            let m2 = normal(pd, pc, pb);
            let old_sum = add(n1, n2);
            let faces_on = |m: V| cos_between(m, old_sum).is_some_and(|x| x > 0.0);
            let new_fold = cos_between(m1, m2).is_none_or(|x| x < cos_fold);
            if new_fold || !faces_on(m1) || !faces_on(m2) {
                continue;
            }
            let old_quality = min_angle_cos(pa, pc, pb).max(min_angle_cos(pc, pa, pd));
            let new_quality = min_angle_cos(pb, pa, pd).max(min_angle_cos(pd, pc, pb));
            // Smaller cosine of the smallest angle = larger smallest angle;
            // a fold is worse than any angle, so it is always replaced.
            if !(fold || new_quality < old_quality) {
                continue;
            }
            touched.extend(index.flip(triangles, (t1, t2), [a, b, c, d]));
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
}
