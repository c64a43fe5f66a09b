//! Generalized winding numbers (Jacobson et al. 2013) evaluated quickly
//! through a bounding volume hierarchy (Barill et al. 2018, first order).
//!
//! The winding number of a closed, outward-facing mesh is 1 inside and 0
//! outside. For a mesh with holes, self-intersections or non-manifold edges
//! it is still defined everywhere off the surface and varies smoothly across
//! the holes, so "inside" as `|w| >= 1/2` caps a hole with the surface where
//! the winding number crosses one half instead of leaking to infinity. The
//! absolute value makes a consistently inside-out mesh come out the same as
//! the outward one.
//!
//! Far from a cluster of triangles its solid angle is its dipole term: the
//! sum of the clusters' area vectors seen from the query point. A cluster is
//! far when the point is more than [`FAR_FIELD_RATIO`] times the cluster's
//! radius from its centre; nearer clusters are opened down to exact solid
//! angles of single triangles. Only the sign of `|w| - 1/2` is used, and the
//! first-order error at that ratio is a few percent, far from deciding it.

use crate::geometry::{add_scaled, dot, norm, sub, Triangle, P3};

/// A cluster is approximated by its dipole when the query point is farther
/// than this many cluster radii from the cluster's centre (Barill et al.'s
/// beta).
pub(crate) const FAR_FIELD_RATIO: f64 = 2.0;

/// At most this many triangles in a leaf.
const LEAF_SIZE: usize = 8;

#[derive(Debug, Clone, Copy)]
struct Node {
    /// Area-weighted centroid of the triangles below.
    center: P3,
    /// Largest distance from `center` to a corner of a triangle below.
    radius: f64,
    /// Sum of the area vectors (half the cross products) below.
    dipole: P3,
    /// Leaf: the triangles `first..first + count` of the tree's order.
    /// Inner node: `count == 0` and the children at `first` and `first + 1`.
    first: u32,
    count: u32,
}

/// The hierarchy over a mesh's triangles.
#[derive(Debug, Clone)]
pub(crate) struct WindingTree {
    nodes: Vec<Node>,
    /// The triangles in the order of the leaves.
    triangles: Vec<Triangle>,
}

impl WindingTree {
    /// Build over `triangles` (degenerate ones included: they subtend no
    /// solid angle and carry no area, so they change nothing). Sequential and
    /// deterministic: splits at the median centroid along the cluster's
    /// longest axis, ties broken by the triangle's index.
    pub(crate) fn new(triangles: &[Triangle]) -> Self {
        let centroids: Vec<P3> = triangles.iter().map(|t| t.centre).collect();
        let mut order: Vec<u32> = (0..triangles.len() as u32).collect();
        let mut nodes = Vec::with_capacity(2 * triangles.len() / LEAF_SIZE + 1);
        nodes.push(placeholder());
        // (node, range of `order`) still to be filled.
        let mut todo = vec![(0usize, 0usize, triangles.len())];
        while let Some((node, lo, hi)) = todo.pop() {
            let ids = &mut order[lo..hi];
            if hi - lo <= LEAF_SIZE {
                nodes[node] = cluster(triangles, ids, lo as u32, (hi - lo) as u32);
                continue;
            }
            let axis = longest_axis(ids.iter().map(|&i| centroids[i as usize]));
            let mid = (hi - lo) / 2;
            ids.select_nth_unstable_by(mid, |&x, &y| {
                centroids[x as usize][axis]
                    .total_cmp(&centroids[y as usize][axis])
                    .then(x.cmp(&y))
            });
            let mut inner = cluster(triangles, ids, nodes.len() as u32, 0);
            inner.count = 0;
            nodes[node] = inner;
            let left = nodes.len();
            nodes.push(placeholder());
            nodes.push(placeholder());
            todo.push((left, lo, lo + mid));
            todo.push((left + 1, lo + mid, hi));
        }
        let triangles = order.iter().map(|&i| triangles[i as usize]).collect();
        Self { nodes, triangles }
    }

    /// The generalized winding number at `p`.
    pub fn winding_number(&self, p: P3) -> f64 {
        if self.triangles.is_empty() {
            return 0.0;
        }
        let mut omega = 0.0;
        let mut stack = [0u32; 64];
        let mut top = 1;
        while top > 0 {
            top -= 1;
            let n = &self.nodes[stack[top] as usize];
            let d = sub(n.center, p);
            let dist = norm(d);
            if dist > FAR_FIELD_RATIO * n.radius {
                omega += dot(n.dipole, d) / (dist * dist * dist);
            } else if n.count > 0 {
                let (a, b) = (n.first as usize, (n.first + n.count) as usize);
                omega += self.triangles[a..b]
                    .iter()
                    .map(|t| t.solid_angle(p))
                    .sum::<f64>();
            } else if top + 2 <= stack.len() {
                stack[top] = n.first;
                stack[top + 1] = n.first + 1;
                top += 2;
            } else {
                // Deeper than any median split of 2^63 triangles: unreachable,
                // but summing the leaves exactly stays correct if it were not.
                omega += self.exact_below(stack[top] as usize, p);
            }
        }
        omega / (4.0 * std::f64::consts::PI)
    }

    fn exact_below(&self, node: usize, p: P3) -> f64 {
        let n = &self.nodes[node];
        if n.count > 0 {
            let (a, b) = (n.first as usize, (n.first + n.count) as usize);
            return self.triangles[a..b].iter().map(|t| t.solid_angle(p)).sum();
        }
        self.exact_below(n.first as usize, p) + self.exact_below(n.first as usize + 1, p)
    }

    /// Whether `p` is inside: `|w| >= 1/2`.
    pub fn is_inside(&self, p: P3) -> bool {
        self.winding_number(p).abs() >= 0.5
    }
}

fn placeholder() -> Node {
    Node {
        center: [0.0; 3],
        radius: 0.0,
        dipole: [0.0; 3],
        first: 0,
        count: 0,
    }
}

fn longest_axis(points: impl Iterator<Item = P3>) -> usize {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    if ext[0] >= ext[1] && ext[0] >= ext[2] {
        0
    } else if ext[1] >= ext[2] {
        1
    } else {
        2
    }
}

/// The far-field data of the triangles `ids`.
fn cluster(triangles: &[Triangle], ids: &[u32], first: u32, count: u32) -> Node {
    let mut dipole = [0.0; 3];
    let mut weighted = [0.0; 3];
    let mut plain = [0.0; 3];
    let mut area = 0.0;
    for &i in ids {
        let t = &triangles[i as usize];
        let n = t.normal2;
        let w = 0.5 * norm(n);
        dipole = add_scaled(dipole, 0.5, n);
        weighted = add_scaled(weighted, w, t.centre);
        plain = add_scaled(plain, 1.0, t.centre);
        area += w;
    }
    // A cluster of degenerate triangles has no area to weigh by.
    let center = if area > 0.0 {
        weighted.map(|x| x / area)
    } else {
        plain.map(|x| x / ids.len().max(1) as f64)
    };
    let radius = ids
        .iter()
        .flat_map(|&i| {
            let t = &triangles[i as usize];
            [t.a, t.b, t.c]
        })
        .map(|q| norm(sub(q, center)))
        .fold(0.0, f64::max);
    Node {
        center,
        radius,
        dipole,
        first,
        count,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed, outward-facing UV sphere of radius 1 at the origin.
    pub(crate) fn sphere(rings: usize, segments: usize) -> Vec<Triangle> {
        let pi = std::f64::consts::PI;
        let at = |r: usize, s: usize| {
            let th = pi * r as f64 / rings as f64;
            let ph = 2.0 * pi * s as f64 / segments as f64;
            [th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]
        };
        let mut out = Vec::new();
        for r in 0..rings {
            for s in 0..segments {
                let (a, b, c, d) = (at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s + 1));
                if r > 0 {
                    out.push(Triangle::new(a, b, d));
                }
                if r + 1 < rings {
                    out.push(Triangle::new(b, c, d));
                }
            }
        }
        out
    }

    fn exact(tris: &[Triangle], p: P3) -> f64 {
        tris.iter().map(|t| t.solid_angle(p)).sum::<f64>() / (4.0 * std::f64::consts::PI)
    }

    #[test]
    fn tree_agrees_with_the_exact_sum_inside_outside_and_near_the_surface() {
        let tris = sphere(40, 80);
        let tree = WindingTree::new(&tris);
        for (p, want) in [
            ([0.0, 0.0, 0.0], 1.0),
            ([0.3, -0.5, 0.2], 1.0),
            ([0.0, 0.0, 0.98], 1.0),
            ([1.02, 0.0, 0.0], 0.0),
            ([3.0, 2.0, -1.0], 0.0),
            ([0.0, 0.0, 20.0], 0.0),
        ] {
            let w = tree.winding_number(p);
            assert!((w - exact(&tris, p)).abs() < 0.05, "{p:?}: tree {w}");
            assert!((w - want).abs() < 0.05, "{p:?}: {w}, expected {want}");
            assert_eq!(tree.is_inside(p), want == 1.0);
        }
    }

    #[test]
    fn a_sphere_with_a_cap_cut_off_is_still_inside_at_its_centre_and_half_at_the_hole() {
        let tris: Vec<Triangle> = sphere(40, 80)
            .into_iter()
            .filter(|t| t.a[2].max(t.b[2]).max(t.c[2]) < 0.8)
            .collect();
        let tree = WindingTree::new(&tris);
        assert!(tree.is_inside([0.0, 0.0, 0.0]));
        assert!(!tree.is_inside([0.0, 0.0, 3.0]));
        let at_hole = tree.winding_number([0.0, 0.0, 0.8]);
        assert!((at_hole - 0.5).abs() < 0.15, "{at_hole}");
    }

    #[test]
    fn an_inside_out_sphere_has_the_same_inside() {
        let tris: Vec<Triangle> = sphere(20, 40)
            .into_iter()
            .map(|t| Triangle::new(t.a, t.c, t.b))
            .collect();
        let tree = WindingTree::new(&tris);
        assert!((tree.winding_number([0.1, 0.0, 0.0]) + 1.0).abs() < 0.05);
        assert!(tree.is_inside([0.1, 0.0, 0.0]));
        assert!(!tree.is_inside([1.5, 0.0, 0.0]));
    }
}
