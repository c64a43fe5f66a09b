//! The cube lookup table shared by Marching Cubes and dual Marching Cubes
//! (section 10, Manifold Dual Marching Cubes).
//!
//! For each of the 256 sign configurations (bit c set when corner c is
//! positive, i.e. its scalar is >= the isovalue) the table holds the cycles of
//! active edges that bound the isosurface patches inside the cube. The cycles
//! are found by walking the cube facets: on each facet, every maximal run of
//! negative corners (in cyclic order) is cut off by one segment. On an
//! ambiguous facet the two negative corners are therefore separated, which is
//! the facet rule that makes neighbouring cubes agree, and the cycles are
//! exactly the vertices of the Manifold Dual Marching Cubes table: the
//! connected components of negative corners, except that two diagonally
//! opposite positive corners (i and 7 - i) give two vertices.
//!
//! Each cycle is oriented counter-clockwise seen from its positive side, so
//! a polygon through it faces toward increasing scalar values.

use crate::cube::{edge_between, facet_corners};
use std::sync::OnceLock;

/// Marker for an edge that has no isosurface vertex.
pub const NO_VERTEX: u8 = u8::MAX;

/// Most cycles (isosurface vertices) a cube can hold.
pub const MAX_CYCLES: usize = 4;

/// The table entry of one configuration.
#[derive(Debug, Clone, Copy)]
pub struct ConfigEntry {
    num_cycles: u8,
    cycle_len: [u8; MAX_CYCLES],
    cycle_edges: [[u8; 12]; MAX_CYCLES],
    edge_vertex: [u8; 12],
    num_triangles: u8,
    triangles: [[u8; 3]; MAX_TRIANGLES],
}

/// Most Marching Cubes triangles in one cube: 12 edges in at least one cycle.
pub const MAX_TRIANGLES: usize = 10;

impl ConfigEntry {
    /// Number of isosurface vertices (dual) or polygons (primal) in the cube.
    #[inline]
    pub fn num_vertices(&self) -> usize {
        self.num_cycles as usize
    }

    /// The isosurface vertex that active edge `e` belongs to, or `None` for an inactive edge.
    #[inline]
    pub fn edge_vertex(&self, e: usize) -> Option<usize> {
        let v = self.edge_vertex[e];
        (v != NO_VERTEX).then_some(v as usize)
    }

    /// The active edges of cycle `i`, counter-clockwise seen from the positive side.
    #[inline]
    pub fn cycle(&self, i: usize) -> &[u8] {
        &self.cycle_edges[i][..self.cycle_len[i] as usize]
    }

    /// Marching Cubes triangles (as cube edge ids), facing the positive side.
    /// No triangle edge joins two crossings on a common cube facet unless it is
    /// a cycle segment: such a diagonal would also be a segment of the
    /// neighbouring cube's polygon and lie in more than two triangles.
    #[inline]
    pub fn triangles(&self) -> &[[u8; 3]] {
        &self.triangles[..self.num_triangles as usize]
    }
}

/// The table, computed once.
pub fn table() -> &'static [ConfigEntry; 256] {
    static TABLE: OnceLock<[ConfigEntry; 256]> = OnceLock::new();
    TABLE.get_or_init(|| std::array::from_fn(|config| build_entry(config as u8)))
}

/// Entry for one configuration: the facet walk described in the module docs.
fn build_entry(config: u8) -> ConfigEntry {
    let positive = |c: usize| (config >> c) & 1 == 1;
    // next[e]: the edge that follows e along its cycle.
    let mut next = [NO_VERTEX; 12];
    for f in 0..6 {
        let c = facet_corners(f);
        for start in 0..4 {
            // A negative run begins where a positive corner is followed by a negative one.
            let prev = (start + 3) % 4;
            if positive(c[start]) || !positive(c[prev]) {
                continue;
            }
            let mut end = start;
            while !positive(c[(end + 1) % 4]) {
                end = (end + 1) % 4;
            }
            let entry = edge_between(c[prev], c[start]);
            let exit = edge_between(c[end], c[(end + 1) % 4]);
            next[entry] = exit as u8;
        }
    }
    let mut entry = ConfigEntry {
        num_cycles: 0,
        cycle_len: [0; MAX_CYCLES],
        cycle_edges: [[0; 12]; MAX_CYCLES],
        edge_vertex: [NO_VERTEX; 12],
        num_triangles: 0,
        triangles: [[0; 3]; MAX_TRIANGLES],
    };
    for e0 in 0..12 {
        if next[e0] == NO_VERTEX || entry.edge_vertex[e0] != NO_VERTEX {
            continue;
        }
        let id = entry.num_cycles as usize;
        let mut e = e0;
        let mut len = 0;
        loop {
            entry.edge_vertex[e] = id as u8;
            entry.cycle_edges[id][len] = e as u8;
            len += 1;
            e = next[e] as usize;
            if e == e0 {
                break;
            }
        }
        entry.cycle_len[id] = len as u8;
        entry.num_cycles += 1;
        let cycle = entry.cycle_edges[id];
        for t in triangulate_cycle(&cycle[..len]) {
            entry.triangles[entry.num_triangles as usize] = t;
            entry.num_triangles += 1;
        }
    }
    entry
}

/// Facets (bit f set for facet f) that contain cube edge `e`.
fn edge_facets(e: usize) -> u8 {
    let (lo, _) = crate::cube::edge_corners(e);
    let axis = e / 4;
    let mut m = 0u8;
    for a in 0..3 {
        if a != axis {
            m |= 1 << (2 * a + ((lo >> a) & 1));
        }
    }
    m
}

/// Crossing point of edge `e` taken at its midpoint, in cube coordinates.
fn edge_midpoint(e: usize) -> [f64; 3] {
    let (a, b) = crate::cube::edge_corners(e);
    let (oa, ob) = (crate::cube::corner_offset(a), crate::cube::corner_offset(b));
    [0, 1, 2].map(|k| 0.5 * (oa[k] + ob[k]) as f64)
}

/// Triangulate a cycle by dynamic programming over its diagonals, never using
/// a diagonal between two crossings on a common facet and maximizing the
/// smallest angle (measured at edge midpoints).
fn triangulate_cycle(cycle: &[u8]) -> Vec<[u8; 3]> {
    let n = cycle.len();
    let allowed = |i: usize, j: usize| {
        let adjacent = j == i + 1 || (i == 0 && j == n - 1);
        adjacent || edge_facets(cycle[i] as usize) & edge_facets(cycle[j] as usize) == 0
    };
    let p = |i: usize| edge_midpoint(cycle[i] as usize);
    // best[i][j]: best smallest angle triangulating the sub-polygon i..=j, with choice[i][j] the apex.
    let mut best = vec![vec![f64::INFINITY; n]; n];
    let mut choice = vec![vec![usize::MAX; n]; n];
    for len in 2..n {
        for i in 0..n - len {
            let j = i + len;
            best[i][j] = f64::NEG_INFINITY;
            if !allowed(i, j) {
                continue;
            }
            for k in i + 1..j {
                if !allowed(i, k) || !allowed(k, j) {
                    continue;
                }
                let left = if k == i + 1 {
                    f64::INFINITY
                } else {
                    best[i][k]
                };
                let right = if j == k + 1 {
                    f64::INFINITY
                } else {
                    best[k][j]
                };
                let here = crate::dual::min_angle(p(i), p(k), p(j));
                let score = left.min(right).min(here);
                if score > best[i][j] {
                    best[i][j] = score;
                    choice[i][j] = k;
                }
            }
        }
    }
    let mut out = Vec::new();
    let mut stack = vec![(0, n - 1)];
    while let Some((i, j)) = stack.pop() {
        if j < i + 2 {
            continue;
        }
        let k = choice[i][j];
        assert!(
            k != usize::MAX,
            "cycle {cycle:?} has no facet-safe triangulation"
        );
        out.push([cycle[i], cycle[k], cycle[j]]);
        stack.push((i, k));
        stack.push((k, j));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cube::{corner_offset, edge_corners};

    /// The vertex count of the Manifold Dual Marching Cubes table as the
    /// algorithm notes define it, computed independently by union-find.
    fn mdmc_vertex_count(config: u8) -> usize {
        let positive = |c: usize| (config >> c) & 1 == 1;
        let pos: Vec<usize> = (0..8).filter(|&c| positive(c)).collect();
        if pos.len() == 2 && pos[0] + pos[1] == 7 {
            return 2;
        }
        let mut parent: Vec<usize> = (0..8).collect();
        fn find(p: &mut [usize], x: usize) -> usize {
            let mut x = x;
            while p[x] != x {
                x = p[x];
            }
            x
        }
        for e in 0..12 {
            let (a, b) = edge_corners(e);
            if !positive(a) && !positive(b) {
                let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
                parent[ra] = rb;
            }
        }
        let mut roots: Vec<usize> = (0..8)
            .filter(|&c| !positive(c))
            .map(|c| find(&mut parent, c))
            .collect();
        roots.sort_unstable();
        roots.dedup();
        // A cube with all corners negative has no isosurface.
        if pos.is_empty() {
            0
        } else {
            roots.len()
        }
    }

    #[test]
    fn vertex_counts_match_the_manifold_dual_table() {
        for config in 0..=255u8 {
            assert_eq!(
                table()[config as usize].num_vertices(),
                mdmc_vertex_count(config),
                "config {config:#010b}"
            );
        }
    }

    #[test]
    fn every_active_edge_is_in_exactly_one_cycle() {
        for config in 0..=255u8 {
            let t = &table()[config as usize];
            let mut seen = [0; 12];
            for i in 0..t.num_vertices() {
                for &e in t.cycle(i) {
                    seen[e as usize] += 1;
                    assert_eq!(t.edge_vertex(e as usize), Some(i));
                }
            }
            for (e, &count) in seen.iter().enumerate() {
                let (a, b) = edge_corners(e);
                let active = ((config >> a) ^ (config >> b)) & 1 == 1;
                assert_eq!(count, usize::from(active), "config {config} edge {e}");
            }
        }
    }

    #[test]
    fn cycles_face_the_positive_side() {
        // Polygon through edge midpoints: its Newell normal must agree with the
        // direction from negative to positive corners along its edges.
        for config in 1..=254u8 {
            let t = &table()[config as usize];
            for i in 0..t.num_vertices() {
                let pts: Vec<[f64; 3]> = t
                    .cycle(i)
                    .iter()
                    .map(|&e| {
                        let (a, b) = edge_corners(e as usize);
                        let (oa, ob) = (corner_offset(a), corner_offset(b));
                        [0, 1, 2].map(|k| 0.5 * (oa[k] + ob[k]) as f64)
                    })
                    .collect();
                let mut n = [0.0; 3];
                for w in 0..pts.len() {
                    let (p, q) = (pts[w], pts[(w + 1) % pts.len()]);
                    n[0] += (p[1] - q[1]) * (p[2] + q[2]);
                    n[1] += (p[2] - q[2]) * (p[0] + q[0]);
                    n[2] += (p[0] - q[0]) * (p[1] + q[1]);
                }
                let mut toward_positive = 0.0;
                for &e in t.cycle(i) {
                    let (_, b) = edge_corners(e as usize);
                    let axis = e as usize / 4;
                    let sign = if (config >> b) & 1 == 1 { 1.0 } else { -1.0 };
                    toward_positive += sign * n[axis];
                }
                assert!(toward_positive > 0.0, "config {config:#010b} cycle {i}");
            }
        }
    }

    #[test]
    fn complements_share_active_edges_and_swap_the_roles_of_the_signs() {
        for config in 0..=255u8 {
            let (t, c) = (&table()[config as usize], &table()[!config as usize]);
            for e in 0..12 {
                assert_eq!(t.edge_vertex(e).is_some(), c.edge_vertex(e).is_some());
            }
            // The complement's vertices are the components of this
            // configuration's positive corners, by the same definition.
            assert_eq!(
                c.num_vertices(),
                mdmc_vertex_count(!config),
                "config {config}"
            );
            // A single-vertex cube with an ambiguous facet becomes two
            // vertices under the manifold rule of section 10.
            let ambiguous = (0..6).any(|f| crate::cube::facet_is_ambiguous(config, f));
            if t.num_vertices() == 1 && ambiguous {
                assert_eq!(c.num_vertices(), 2, "config {config:#010b}");
            }
        }
    }

    #[test]
    fn triangles_cover_each_cycle() {
        for config in 0..=255u8 {
            let t = &table()[config as usize];
            let expected: usize = (0..t.num_vertices()).map(|i| t.cycle(i).len() - 2).sum();
            assert_eq!(t.triangles().len(), expected, "config {config}");
        }
    }

    #[test]
    fn single_negative_corner_is_one_triangle() {
        let t = &table()[0b1111_1110];
        assert_eq!(t.num_vertices(), 1);
        assert_eq!(t.cycle(0), &[0, 4, 8]);
    }
}
