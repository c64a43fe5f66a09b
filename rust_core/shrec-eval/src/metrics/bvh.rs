//! A bounding volume hierarchy over triangles for the distance and angle
//! queries of section 12.
//!
//! Why our own and not a crate (parry, kiddo, ...): besides its bounding box,
//! every node stores a box around the unit normals of its triangles (the
//! per-component minimum and maximum, a "normal box"). The angle distance in
//! the extended epsilon-neighbourhood asks, for a point p with normal n, for
//! the triangle within a radius whose normal is closest to n; on a smooth or
//! flat region almost every triangle in the ball is an equally good answer,
//! and the normal box lets the query skip whole subtrees that cannot beat the
//! best normal found so far. No spatial crate offers that pruning, and
//! without it the ball query visits every triangle within two cube sizes of
//! every sample point.
//!
//! Layout: a flat array of nodes in depth-first order (the left child of node
//! i is i + 1), median split on the triangle centroids along the longest axis
//! of their bounding box, at most [`LEAF_SIZE`] triangles per leaf. The tree
//! is balanced, so its depth is below 64 for any u32 triangle count and the
//! traversal stacks are fixed arrays. Construction and queries are
//! deterministic: the same triangles give the same tree and the same answers.

use super::geom::{dot, neg, norm2, point_triangle_dist2, sub, V3};
use rayon::prelude::*;

/// Most triangles in a leaf.
pub const LEAF_SIZE: usize = 4;

/// Traversal stack depth; the balanced tree over at most 2^32 triangles has
/// depth at most 31, and a depth-first traversal keeps at most one pending
/// sibling per level.
const STACK: usize = 64;

/// A triangle stored in the hierarchy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BvhTriangle {
    pub corners: [V3; 3],
    /// Unit normal.
    pub normal: V3,
    /// Index of the triangle in the caller's mesh.
    pub id: u32,
}

/// A node: 56 bytes, its boxes in f32 rounded outward (half the memory of
/// f64 boxes, so more of the tree stays in cache; still conservative bounds
/// for the pruning).
#[derive(Debug, Clone, Copy)]
struct Node {
    lo: [f32; 3],
    hi: [f32; 3],
    /// Per-component bounds of the unit normals below this node.
    nlo: [f32; 3],
    nhi: [f32; 3],
    /// Leaf: first triangle. Interior: index of the right child.
    first: u32,
    /// Leaf: number of triangles (> 0). Interior: 0.
    count: u32,
}

const EMPTY_NODE: Node = Node {
    lo: [f32::INFINITY; 3],
    hi: [f32::NEG_INFINITY; 3],
    nlo: [f32::INFINITY; 3],
    nhi: [f32::NEG_INFINITY; 3],
    first: 0,
    count: 0,
};

/// Largest f32 not above `x` (our own: `f32::next_down` is newer than the
/// workspace's minimum Rust version).
fn f32_down(x: f64) -> f32 {
    let f = x as f32;
    if f64::from(f) <= x || f.is_nan() || f == f32::NEG_INFINITY {
        return f;
    }
    if f == 0.0 {
        return -f32::from_bits(1);
    }
    let b = f.to_bits();
    f32::from_bits(if f > 0.0 { b - 1 } else { b + 1 })
}

/// Smallest f32 not below `x`.
fn f32_up(x: f64) -> f32 {
    -f32_down(-x)
}

#[inline]
fn widen(v: [f32; 3]) -> V3 {
    v.map(f64::from)
}

impl Node {
    fn include(&mut self, other: &Node) {
        for k in 0..3 {
            self.lo[k] = self.lo[k].min(other.lo[k]);
            self.hi[k] = self.hi[k].max(other.hi[k]);
            self.nlo[k] = self.nlo[k].min(other.nlo[k]);
            self.nhi[k] = self.nhi[k].max(other.nhi[k]);
        }
    }

    fn include_triangle(&mut self, t: &BvhTriangle) {
        for k in 0..3 {
            for c in &t.corners {
                self.lo[k] = self.lo[k].min(f32_down(c[k]));
                self.hi[k] = self.hi[k].max(f32_up(c[k]));
            }
            self.nlo[k] = self.nlo[k].min(f32_down(t.normal[k]));
            self.nhi[k] = self.nhi[k].max(f32_up(t.normal[k]));
        }
    }

    #[inline]
    fn dist2(&self, p: V3) -> f64 {
        aabb_dist2(p, widen(self.lo), widen(self.hi))
    }

    #[inline]
    fn chord2_bounds(&self, n: V3) -> (f64, f64) {
        chord2_bounds(n, widen(self.nlo), widen(self.nhi))
    }
}

/// Number of nodes of the tree over `n` triangles: the median split makes
/// it a function of `n` alone, so every subtree's slot in the flat array is
/// known before it is built and subtrees can be built in parallel.
fn node_count(n: usize) -> usize {
    if n <= LEAF_SIZE {
        1
    } else {
        1 + node_count(n / 2) + node_count(n - n / 2)
    }
}

/// Subtrees with fewer triangles are built sequentially.
const PARALLEL_BUILD: usize = 1 << 13;

/// Builds the subtree over `items` into `nodes` (exactly its slots; its root
/// is `nodes[0]`, global index `base`) and `out` (its triangles, in leaf
/// order, global index `tri_base`).
#[allow(clippy::too_many_arguments)]
fn build_subtree(
    nodes: &mut [Node],
    out: &mut [BvhTriangle],
    items: &mut [u32],
    centroids: &[V3],
    src: &[BvhTriangle],
    base: u32,
    tri_base: u32,
) {
    if items.len() <= LEAF_SIZE {
        let mut node = EMPTY_NODE;
        for (o, &i) in out.iter_mut().zip(items.iter()) {
            *o = src[i as usize];
            node.include_triangle(o);
        }
        node.first = tri_base;
        node.count = items.len() as u32;
        nodes[0] = node;
        return;
    }
    let mut clo = [f64::INFINITY; 3];
    let mut chi = [f64::NEG_INFINITY; 3];
    for &i in items.iter() {
        let c = centroids[i as usize];
        for k in 0..3 {
            clo[k] = clo[k].min(c[k]);
            chi[k] = chi[k].max(c[k]);
        }
    }
    let ext = [chi[0] - clo[0], chi[1] - clo[1], chi[2] - clo[2]];
    let axis = if ext[0] >= ext[1] && ext[0] >= ext[2] {
        0
    } else if ext[1] >= ext[2] {
        1
    } else {
        2
    };
    let mid = items.len() / 2;
    // Ties broken by index: the split is then a function of the input alone.
    items.select_nth_unstable_by(mid, |&a, &b| {
        centroids[a as usize][axis]
            .total_cmp(&centroids[b as usize][axis])
            .then(a.cmp(&b))
    });
    let left_nodes = node_count(mid);
    let (root, children) = nodes.split_at_mut(1);
    let (ln, rn) = children.split_at_mut(left_nodes);
    let (lo, ro) = out.split_at_mut(mid);
    let (li, ri) = items.split_at_mut(mid);
    let right_base = base + 1 + left_nodes as u32;
    let right_tri = tri_base + mid as u32;
    let mut left = || build_subtree(ln, lo, li, centroids, src, base + 1, tri_base);
    let mut right = || build_subtree(rn, ro, ri, centroids, src, right_base, right_tri);
    if mid >= PARALLEL_BUILD {
        rayon::join(left, right);
    } else {
        left();
        right();
    }
    let mut node = ln[0];
    node.include(&rn[0]);
    node.first = right_base;
    node.count = 0;
    root[0] = node;
}

/// The hierarchy.
#[derive(Debug, Clone, Default)]
pub struct Bvh {
    nodes: Vec<Node>,
    triangles: Vec<BvhTriangle>,
    /// Per triangle: centroid and (slightly inflated) circumscribing radius
    /// about it, for a cheap lower bound of the point-triangle distance.
    discs: Vec<[f64; 4]>,
}

/// The answer of [`Bvh::best_normal_within`].
///
/// Normals are compared by the squared chord `|n - m|^2 = 2 - 2 n . m`,
/// which orders them like the angle (smaller is closer) but, unlike the dot
/// product, keeps full relative precision for nearly parallel normals: a dot
/// product cannot tell 1e-8 radians from 0 (it rounds to 1), so maximizing
/// it would let a neighbour's almost equal normal win over an identical one
/// and a mesh compared with itself would not score exactly 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NormalMatch {
    /// Smallest `|n - m|^2` over the unit normals m of the triangles in the
    /// ball (the oriented match: largest `n . m`).
    pub oriented_chord2: f64,
    /// The normal m achieving it.
    pub oriented_normal: V3,
    /// Smallest `min(|n - m|^2, |n + m|^2)` (the unoriented match: largest
    /// `|n . m|`).
    pub unoriented_chord2: f64,
    /// The normal achieving it, negated if needed so that `n . m >= 0`.
    pub unoriented_normal: V3,
    /// Indices into [`Bvh::triangles`] of the two best triangles.
    pub oriented_index: usize,
    pub unoriented_index: usize,
}

#[inline]
fn aabb_dist2(p: V3, lo: V3, hi: V3) -> f64 {
    let mut d2 = 0.0;
    for k in 0..3 {
        let d = (lo[k] - p[k]).max(0.0).max(p[k] - hi[k]);
        d2 += d * d;
    }
    d2
}

#[inline]
fn box_box_dist2(alo: V3, ahi: V3, blo: V3, bhi: V3) -> f64 {
    let mut d2 = 0.0;
    for k in 0..3 {
        let d = (blo[k] - ahi[k]).max(0.0).max(alo[k] - bhi[k]);
        d2 += d * d;
    }
    d2
}

/// Squared distance from `p` to triangle `t` if it can be below `best`,
/// `f64::INFINITY` otherwise. Two lower bounds reject most candidates before
/// the exact Voronoi-region walk: the distance to the plane (one dot
/// product), then the plane distance combined with the in-plane distance to
/// the disc around the centroid that contains the triangle.
#[inline]
fn dist2_below(p: V3, t: &BvhTriangle, disc: &[f64; 4], best: f64) -> f64 {
    let [a, b, c] = t.corners;
    let h = dot(sub(p, a), t.normal);
    let h2 = h * h;
    if h2 >= best {
        return f64::INFINITY;
    }
    let in_plane2 = norm2(sub(p, [disc[0], disc[1], disc[2]])) - h2;
    let e = (in_plane2.max(0.0).sqrt() - disc[3]).max(0.0);
    if h2 + e * e >= best {
        return f64::INFINITY;
    }
    point_triangle_dist2(p, a, b, c, t.normal)
}

/// Squared chord between `n` and `m`, summed in the order of
/// [`chord2_bounds`].
#[inline]
fn chord2(n: V3, m: V3) -> f64 {
    let d = [n[0] - m[0], n[1] - m[1], n[2] - m[2]];
    d[0] * d[0] + d[1] * d[1] + d[2] * d[2]
}

/// Lower bounds of `|n - m|^2` and `min(|n - m|^2, |n + m|^2)` over the
/// normals m in the normal box: the squared distances from `n` and `-n` to
/// the box. Each term is the distance to an interval computed from the same
/// differences as [`chord2`] would use, and rounding is monotone, so the
/// bound never exceeds a computed chord of a normal inside the box and
/// pruning with `>=` never loses the exact minimum.
#[inline]
fn chord2_bounds(n: V3, nlo: V3, nhi: V3) -> (f64, f64) {
    let mut plus = 0.0;
    let mut minus = 0.0;
    for k in 0..3 {
        let d = (nlo[k] - n[k]).max(n[k] - nhi[k]).max(0.0);
        plus += d * d;
        // Distance from -n: |(-n) - m| = |n + m|.
        let e = (nlo[k] + n[k]).max(-n[k] - nhi[k]).max(0.0);
        minus += e * e;
    }
    (plus, plus.min(minus))
}

impl Bvh {
    /// Builds the hierarchy (in parallel for large inputs; the tree is the
    /// same for any thread count). Triangles must have finite corners and
    /// unit normals (the caller skips degenerate ones).
    pub fn build(triangles: Vec<BvhTriangle>) -> Bvh {
        let n = triangles.len();
        if n == 0 {
            return Bvh::default();
        }
        let centroids: Vec<V3> = triangles
            .par_iter()
            .map(|t| {
                let [a, b, c] = t.corners;
                [
                    (a[0] + b[0] + c[0]) / 3.0,
                    (a[1] + b[1] + c[1]) / 3.0,
                    (a[2] + b[2] + c[2]) / 3.0,
                ]
            })
            .collect();
        let mut order: Vec<u32> = (0..n as u32).collect();
        let mut nodes = vec![EMPTY_NODE; node_count(n)];
        let mut out = triangles.clone();
        build_subtree(
            &mut nodes, &mut out, &mut order, &centroids, &triangles, 0, 0,
        );
        let discs = out
            .par_iter()
            .map(|t| {
                let [a, b, c] = t.corners;
                let m = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
                let r2 = norm2(sub(a, m)).max(norm2(sub(b, m))).max(norm2(sub(c, m)));
                // Inflated so that rounding never makes the bound exceed a
                // computed distance by more than noise.
                [m[0], m[1], m[2], r2.sqrt() * (1.0 + 1e-12)]
            })
            .collect();
        Bvh {
            nodes,
            triangles: out,
            discs,
        }
    }

    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// The stored triangles, in leaf order; [`Bvh::nearest`] returns indices
    /// into this slice.
    pub fn triangles(&self) -> &[BvhTriangle] {
        &self.triangles
    }

    /// Closest triangle to `p`: `(squared distance, index into triangles())`,
    /// `None` for an empty hierarchy. Exact point-triangle distances; nodes
    /// farther than the best distance so far are pruned, nearer child first.
    pub fn nearest(&self, p: V3) -> Option<(f64, usize)> {
        self.nearest_hinted(p, None)
    }

    /// [`Bvh::nearest`] starting from the distance to triangle `hint` (an
    /// index into [`Bvh::triangles`], e.g. the answer for a nearby point):
    /// with a good hint, most of the tree is pruned at once. The distance
    /// returned is the same with or without the hint.
    pub fn nearest_hinted(&self, p: V3, hint: Option<usize>) -> Option<(f64, usize)> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best = f64::INFINITY;
        let mut best_index = usize::MAX;
        if let Some(h) = hint.filter(|&h| h < self.triangles.len()) {
            let t = &self.triangles[h];
            let [a, b, c] = t.corners;
            best = point_triangle_dist2(p, a, b, c, t.normal);
            best_index = h;
        }
        let mut stack = [(0u32, 0.0f64); STACK];
        let mut top = 1;
        stack[0] = (0, self.nodes[0].dist2(p));
        while top > 0 {
            top -= 1;
            let (ni, nd2) = stack[top];
            if nd2 >= best {
                continue;
            }
            let node = &self.nodes[ni as usize];
            if node.count > 0 {
                let first = node.first as usize;
                for i in first..first + node.count as usize {
                    let d2 = dist2_below(p, &self.triangles[i], &self.discs[i], best);
                    if d2 < best {
                        best = d2;
                        best_index = i;
                    }
                }
                continue;
            }
            let l = ni + 1;
            let r = node.first;
            let dl = self.nodes[l as usize].dist2(p);
            let dr = self.nodes[r as usize].dist2(p);
            // Push the farther child first so the nearer one is popped next.
            let (near, dn, far, df) = if dl <= dr {
                (l, dl, r, dr)
            } else {
                (r, dr, l, dl)
            };
            if df < best {
                stack[top] = (far, df);
                top += 1;
            }
            if dn < best {
                stack[top] = (near, dn);
                top += 1;
            }
        }
        (best_index != usize::MAX).then_some((best, best_index))
    }

    /// [`Bvh::nearest`] for a packet of nearby points in one traversal: the
    /// descent from the root, which dominates a single query even with a
    /// good hint, is shared. `best[j]` holds `(squared distance, index)` of
    /// the best candidate known for `points[j]` (e.g. from a hint, or
    /// `(f64::INFINITY, usize::MAX)`) and receives the answer; the distances
    /// are those of the single-point query. A node is skipped when the box
    /// of the packet is farther from it than every point's best, and at a
    /// leaf each point is tested only if the leaf's box can improve it.
    /// Extra entries of the longer slice are ignored.
    pub fn nearest_packet(&self, points: &[V3], best: &mut [(f64, usize)]) {
        let len = points.len().min(best.len());
        let (points, best) = (&points[..len], &mut best[..len]);
        if self.nodes.is_empty() || points.is_empty() {
            return;
        }
        let mut glo = [f64::INFINITY; 3];
        let mut ghi = [f64::NEG_INFINITY; 3];
        for q in points {
            for k in 0..3 {
                glo[k] = glo[k].min(q[k]);
                ghi[k] = ghi[k].max(q[k]);
            }
        }
        let packet_dist2 = |nd: &Node| box_box_dist2(glo, ghi, widen(nd.lo), widen(nd.hi));
        let worst = |best: &[(f64, usize)]| best.iter().fold(0.0f64, |m, b| m.max(b.0));
        let mut bound = worst(best);
        let mut stack = [(0u32, 0.0f64); STACK];
        let mut top = 1;
        stack[0] = (0, packet_dist2(&self.nodes[0]));
        while top > 0 {
            top -= 1;
            let (ni, nd2) = stack[top];
            if nd2 >= bound {
                continue;
            }
            let node = &self.nodes[ni as usize];
            if node.count > 0 {
                let first = node.first as usize;
                for (q, b) in points.iter().zip(best.iter_mut()) {
                    if node.dist2(*q) >= b.0 {
                        continue;
                    }
                    for i in first..first + node.count as usize {
                        let d2 = dist2_below(*q, &self.triangles[i], &self.discs[i], b.0);
                        if d2 < b.0 {
                            *b = (d2, i);
                        }
                    }
                }
                bound = worst(best);
                continue;
            }
            let l = ni + 1;
            let r = node.first;
            let dl = packet_dist2(&self.nodes[l as usize]);
            let dr = packet_dist2(&self.nodes[r as usize]);
            let (near, dn, far, df) = if dl <= dr {
                (l, dl, r, dr)
            } else {
                (r, dr, l, dl)
            };
            if df < bound {
                stack[top] = (far, df);
                top += 1;
            }
            if dn < bound {
                stack[top] = (near, dn);
                top += 1;
            }
        }
    }

    /// Squared distance from `p` to triangle `i` of [`Bvh::triangles`].
    pub fn triangle_dist2(&self, p: V3, i: usize) -> f64 {
        let t = &self.triangles[i];
        let [a, b, c] = t.corners;
        point_triangle_dist2(p, a, b, c, t.normal)
    }

    /// Among the triangles at distance at most `sqrt(r2)` from `p`, the
    /// normals closest to the unit vector `n`, oriented (largest `n . m`)
    /// and unoriented (largest `|n . m|`), found in one traversal. Nodes
    /// farther than the radius are pruned, and so are nodes whose normal box
    /// cannot hold a normal closer than the best ones found so far.
    ///
    /// `seeds` (indices into [`Bvh::triangles`], typically the answer of
    /// [`Bvh::nearest`] and the best triangles of a nearby point) start the
    /// search with good candidates; seeds out of the ball are ignored. The
    /// query may stop as soon as both best squared chords are at most
    /// `stop = (oriented, unoriented)`: the caller takes a maximum over
    /// sample points of these minimum angles and does not need the exact
    /// value of a sample that cannot raise it. Pass
    /// `(f64::NEG_INFINITY, f64::NEG_INFINITY)` for the exact answer. `None`
    /// when no triangle is within the radius.
    pub fn best_normal_within(
        &self,
        p: V3,
        r2: f64,
        n: V3,
        seeds: &[usize],
        stop: (f64, f64),
    ) -> Option<NormalMatch> {
        if self.nodes.is_empty() {
            return None;
        }
        let mut best = NormalMatch {
            oriented_chord2: f64::INFINITY,
            oriented_normal: [0.0; 3],
            unoriented_chord2: f64::INFINITY,
            unoriented_normal: [0.0; 3],
            oriented_index: usize::MAX,
            unoriented_index: usize::MAX,
        };
        let mut found = false;
        let done = |b: &NormalMatch| b.oriented_chord2 <= stop.0 && b.unoriented_chord2 <= stop.1;
        for &s in seeds {
            if s < self.triangles.len() && self.consider(s, p, r2, n, &mut best) {
                found = true;
            }
        }
        if found && done(&best) {
            return Some(best);
        }
        let mut stack = [0u32; STACK];
        let mut top = 0;
        if self.nodes[0].dist2(p) <= r2 {
            stack[0] = 0;
            top = 1;
        }
        'traversal: while top > 0 {
            top -= 1;
            let ni = stack[top];
            let node = &self.nodes[ni as usize];
            // Re-test the normal bound: the best may have improved since
            // this node was pushed.
            let (lb_o, lb_u) = node.chord2_bounds(n);
            if lb_o >= best.oriented_chord2 && lb_u >= best.unoriented_chord2 {
                continue;
            }
            if node.count > 0 {
                let first = node.first as usize;
                for i in first..first + node.count as usize {
                    if self.consider(i, p, r2, n, &mut best) {
                        found = true;
                        if done(&best) {
                            break 'traversal;
                        }
                    }
                }
                continue;
            }
            let l = ni + 1;
            let r = node.first;
            let (nl, nr) = (&self.nodes[l as usize], &self.nodes[r as usize]);
            let inside_l = nl.dist2(p) <= r2;
            let inside_r = nr.dist2(p) <= r2;
            // Visit the child with the more promising normals first, so the
            // best improves fast and prunes the other one.
            let promise = |nd: &Node| {
                let (o, u) = nd.chord2_bounds(n);
                o + u
            };
            let (first_child, second_child, inside_first, inside_second) =
                if promise(nl) <= promise(nr) {
                    (l, r, inside_l, inside_r)
                } else {
                    (r, l, inside_r, inside_l)
                };
            if inside_second {
                stack[top] = second_child;
                top += 1;
            }
            if inside_first {
                stack[top] = first_child;
                top += 1;
            }
        }
        found.then_some(best)
    }

    /// Updates `best` with triangle `i` if it is within the ball and its
    /// normal is better; tells whether it was.
    #[inline]
    fn consider(&self, i: usize, p: V3, r2: f64, n: V3, best: &mut NormalMatch) -> bool {
        let t = &self.triangles[i];
        let plus = chord2(n, t.normal);
        let minus = chord2(neg(n), t.normal);
        let better_o = plus < best.oriented_chord2;
        let better_u = plus.min(minus) < best.unoriented_chord2;
        // The normal test first: it is far cheaper than the distance.
        if !(better_o || better_u) {
            return false;
        }
        let [a, b, c] = t.corners;
        if point_triangle_dist2(p, a, b, c, t.normal) > r2 {
            return false;
        }
        if better_o {
            best.oriented_chord2 = plus;
            best.oriented_normal = t.normal;
            best.oriented_index = i;
        }
        if better_u {
            if plus <= minus {
                best.unoriented_chord2 = plus;
                best.unoriented_normal = t.normal;
            } else {
                best.unoriented_chord2 = minus;
                best.unoriented_normal = neg(t.normal);
            }
            best.unoriented_index = i;
        }
        true
    }
}

#[cfg(test)]
mod tests {
    use super::super::geom::{cross, norm, scale, sub};
    use super::*;

    /// A deterministic pseudo-random triangle soup (a tiny LCG, so the test
    /// needs no extra crate).
    fn soup(n: usize, seed: u64) -> Vec<BvhTriangle> {
        let mut s = seed;
        let mut next = move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64) / ((1u64 << 53) as f64)
        };
        (0..n)
            .map(|i| {
                let base = [next() * 10.0, next() * 10.0, next() * 10.0];
                let a = base;
                let b = [base[0] + next(), base[1] + next(), base[2] + next()];
                let c = [base[0] + next(), base[1] - next(), base[2] + next()];
                let cr = cross(sub(b, a), sub(c, a));
                BvhTriangle {
                    corners: [a, b, c],
                    normal: scale(cr, 1.0 / norm(cr)),
                    id: i as u32,
                }
            })
            .collect()
    }

    #[test]
    fn queries_match_brute_force() {
        let tris = soup(500, 7);
        let bvh = Bvh::build(tris.clone());
        assert_eq!(bvh.len(), 500);
        let queries = soup(200, 99);
        for q in &queries {
            let p = q.corners[1];
            let n = q.normal;
            let brute = tris
                .iter()
                .map(|t| {
                    let [a, b, c] = t.corners;
                    point_triangle_dist2(p, a, b, c, t.normal)
                })
                .fold(f64::INFINITY, f64::min);
            let (d2, idx) = bvh.nearest(p).unwrap();
            assert_eq!(d2, brute);
            let r2 = (d2.sqrt() + 1.5).powi(2);
            let within: Vec<&BvhTriangle> = tris
                .iter()
                .filter(|t| {
                    let [a, b, c] = t.corners;
                    point_triangle_dist2(p, a, b, c, t.normal) <= r2
                })
                .collect();
            let bo = within
                .iter()
                .map(|t| chord2(n, t.normal))
                .fold(f64::INFINITY, f64::min);
            let bu = within
                .iter()
                .map(|t| chord2(n, t.normal).min(chord2(neg(n), t.normal)))
                .fold(f64::INFINITY, f64::min);
            let exact = (f64::NEG_INFINITY, f64::NEG_INFINITY);
            let (hd2, _) = bvh.nearest_hinted(p, Some((idx * 7) % 500)).unwrap();
            assert_eq!(hd2, d2);
            for seeds in [&[][..], &[idx], &[idx, 3, 499, 100_000]] {
                let m = bvh.best_normal_within(p, r2, n, seeds, exact).unwrap();
                assert_eq!(m.oriented_chord2, bo);
                assert_eq!(m.unoriented_chord2, bu);
                assert_eq!(chord2(n, m.oriented_normal), bo);
                assert_eq!(chord2(n, m.unoriented_normal), bu);
                assert!(dot(n, m.unoriented_normal) >= 0.0);
            }
        }
    }

    #[test]
    fn packets_match_single_queries() {
        let bvh = Bvh::build(soup(700, 11));
        let queries = soup(64, 5);
        let points: Vec<V3> = queries.iter().map(|t| t.corners[2]).collect();
        for chunk in points.chunks(8) {
            let mut best = vec![(f64::INFINITY, usize::MAX); chunk.len()];
            // A poor hint for some points must not change the answer.
            best[0] = (bvh.triangle_dist2(chunk[0], 0), 0);
            bvh.nearest_packet(chunk, &mut best);
            for (q, b) in chunk.iter().zip(&best) {
                let (d2, _) = bvh.nearest(*q).unwrap();
                assert_eq!(b.0, d2);
                assert_eq!(bvh.triangle_dist2(*q, b.1), d2);
            }
        }
        Bvh::default().nearest_packet(&points[..1], &mut [(f64::INFINITY, usize::MAX)]);
    }

    #[test]
    fn empty_and_out_of_reach() {
        let empty = Bvh::build(Vec::new());
        assert!(empty.is_empty());
        assert!(empty.nearest([0.0; 3]).is_none());
        let inf = (f64::NEG_INFINITY, f64::NEG_INFINITY);
        assert!(empty
            .best_normal_within([0.0; 3], 1.0, [0.0, 0.0, 1.0], &[0], inf)
            .is_none());
        let bvh = Bvh::build(soup(10, 3));
        assert!(bvh
            .best_normal_within([100.0; 3], 1.0, [0.0, 0.0, 1.0], &[0, 1], inf)
            .is_none());
    }
}
