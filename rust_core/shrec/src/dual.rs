//! Manifold Dual Marching Cubes (section 10): isosurface vertices inside
//! cubes, one quadrilateral dual to each active grid edge, and their
//! triangulation.
//!
//! The vertices of a cube are the cycles of its table entry (see
//! [`crate::table`]). The manifold rule of section 10: when two cubes share an
//! ambiguous facet and each has a single vertex, the mesh edge joining those
//! two vertices would lie in four quadrilaterals, so both cubes switch to the
//! complementary configuration (all labels flipped), which gives each of them
//! two vertices.

use crate::cube::{edge_corners, edge_id, facet_is_ambiguous};
use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::scan::{edge_crossing, CubeScan};
use crate::table::{table, ConfigEntry};
use crate::volume::Volume;
use rayon::prelude::*;

/// The isosurface vertices of the active cubes.
#[derive(Debug, Clone)]
pub struct DualVertices {
    /// Per active cube: true when it uses the complementary configuration.
    pub flipped: Vec<bool>,
    /// Per active cube: id of its first isosurface vertex.
    pub first_vertex: Vec<u32>,
    /// Per isosurface vertex: index of its cube in the active list.
    pub vertex_cube: Vec<u32>,
    /// Per active cube: the index of its table entry (its configuration,
    /// complemented when flipped). Merging and the repairs look entries up
    /// for cubes all over the grid; this list of the active cubes stays in
    /// cache where the configuration bytes of the whole grid do not.
    pub table_index: Vec<u8>,
}

impl DualVertices {
    /// Number the isosurface vertices of every active cube, applying the
    /// manifold rule when `manifold_rule` is set.
    pub fn new(grid: &Grid, scan: &CubeScan, manifold_rule: bool) -> Result<Self> {
        let flipped: Vec<bool> = if manifold_rule {
            scan.active
                .par_iter()
                .map(|&cube| needs_complement(grid, scan, cube))
                .collect()
        } else {
            vec![false; scan.active.len()]
        };
        let table_index: Vec<u8> = scan
            .active
            .iter()
            .zip(&flipped)
            .map(|(&cube, &f)| table_index_of(scan.config(cube), f))
            .collect();
        let mut first_vertex = Vec::with_capacity(scan.active.len());
        let mut count = 0usize;
        for &t in &table_index {
            first_vertex.push(count as u32);
            count += table()[t as usize].num_vertices();
            if count > u32::MAX as usize {
                return Err(Error::TooManyVertices { count });
            }
        }
        let mut vertex_cube = Vec::with_capacity(count);
        for (a, &t) in table_index.iter().enumerate() {
            let n = table()[t as usize].num_vertices();
            vertex_cube.extend(std::iter::repeat_n(a as u32, n));
        }
        Ok(Self {
            flipped,
            first_vertex,
            vertex_cube,
            table_index,
        })
    }

    pub fn num_vertices(&self) -> usize {
        self.vertex_cube.len()
    }

    /// The isosurface vertices of active cube `a`.
    pub fn vertices_of(&self, a: usize) -> std::ops::Range<u32> {
        let end = self
            .first_vertex
            .get(a + 1)
            .map_or(self.num_vertices() as u32, |&f| f);
        self.first_vertex[a]..end
    }

    /// Table entry in effect for active cube `a`.
    #[inline]
    pub fn entry(&self, a: usize) -> &'static ConfigEntry {
        &table()[self.table_index[a] as usize]
    }

    /// The isosurface vertex of active cube `a` that edge `e` belongs to.
    #[inline]
    pub fn vertex(&self, a: usize, e: usize) -> Option<u32> {
        self.entry(a)
            .edge_vertex(e)
            .map(|v| self.first_vertex[a] + v as u32)
    }

    /// Centroid of the edge crossings of each isosurface vertex's own edges
    /// (`c.centroid` of section 4 when the cube has one vertex).
    pub fn centroids(&self, volume: &Volume, scan: &CubeScan, isovalue: f64) -> Vec<[f64; 3]> {
        let grid = volume.grid();
        // Vertex by vertex, straight into place: a cube with several
        // vertices reads its edges once per vertex, which is rare.
        (0..self.num_vertices())
            .into_par_iter()
            .map(|v| {
                let a = self.vertex_cube[v] as usize;
                let slot = v - self.first_vertex[a] as usize;
                let entry = self.entry(a);
                let cube = scan.active[a];
                let mut sum = [0.0f64; 4];
                for e in 0..12 {
                    if entry.edge_vertex(e) == Some(slot) {
                        let (va, vb) = cube_edge_vertices(grid, cube, e);
                        let p = edge_crossing(grid, volume, va, vb, isovalue);
                        for t in 0..3 {
                            sum[t] += p[t];
                        }
                        sum[3] += 1.0;
                    }
                }
                [sum[0] / sum[3], sum[1] / sum[3], sum[2] / sum[3]]
            })
            .collect()
    }
}

/// The table entry a cube of configuration `config` uses.
#[inline]
fn table_index_of(config: u8, flipped: bool) -> u8 {
    if flipped {
        !config
    } else {
        config
    }
}

/// Grid vertex ids of the two ends of local edge `e` of `cube`.
#[inline]
pub fn cube_edge_vertices(grid: &Grid, cube: usize, e: usize) -> (usize, usize) {
    let [i, j, k] = grid.cube_coords(cube);
    let base = grid.vertex_index(i, j, k);
    let s = grid.vertex_strides();
    let at = |c: usize| base + (c & 1) * s[0] + ((c >> 1) & 1) * s[1] + ((c >> 2) & 1) * s[2];
    let (lo, hi) = edge_corners(e);
    (at(lo), at(hi))
}

/// The manifold rule of section 10 for one cube. A single-vertex cube whose
/// ambiguous facet lies on the grid boundary is also separated: no
/// quadrilateral crosses that facet to join its two sheets, so one vertex
/// would carry two open fans (a pinch where a scan's extent cuts the
/// object); two vertices give two open sheets instead.
fn needs_complement(grid: &Grid, scan: &CubeScan, cube: usize) -> bool {
    let config = scan.config(cube);
    if table()[config as usize].num_vertices() != 1 {
        return false;
    }
    let c = grid.cube_coords(cube);
    let cd = grid.cube_dims();
    (0..6).any(|f| {
        if !facet_is_ambiguous(config, f) {
            return false;
        }
        let (axis, side) = (f / 2, f & 1);
        let mut n = c;
        if side == 1 {
            if n[axis] + 1 >= cd[axis] {
                return true;
            }
            n[axis] += 1;
        } else {
            if n[axis] == 0 {
                return true;
            }
            n[axis] -= 1;
        }
        let neighbour = scan.config(grid.cube_index(n[0], n[1], n[2]));
        table()[neighbour as usize].num_vertices() == 1
    })
}

/// One quadrilateral per active grid edge that has four cubes around it,
/// with vertices in counter-clockwise order seen from the positive side.
/// Edges on the grid boundary have fewer cubes and give no quadrilateral.
pub fn quads(volume: &Volume, scan: &CubeScan, dv: &DualVertices) -> Vec<[u32; 4]> {
    let grid = volume.grid();
    let s = grid.vertex_strides();
    // At most three quadrilaterals per cube (one per axis of its corner-0
    // edges), kept in a fixed array so no cube allocates; collected in cube
    // order.
    (0..scan.active.len())
        .into_par_iter()
        .flat_map_iter(|a| {
            let cube = scan.active[a];
            let config = scan.config(cube);
            let c = grid.cube_coords(cube);
            let mut out: [Option<[u32; 4]>; 3] = [None; 3];
            for axis in 0..3 {
                // The edge from the cube's corner 0 along `axis`; every interior
                // edge is corner-0 edge of exactly one cube.
                if ((config ^ (config >> (1 << axis))) & 1) == 0 {
                    continue;
                }
                let (b, cc) = (axis_after(axis, 1), axis_after(axis, 2));
                if c[b] == 0 || c[cc] == 0 {
                    continue;
                }
                let mut q = [0u32; 4];
                let mut complete = true;
                // Counter-clockwise about +axis in the (b, cc) plane.
                for (slot, (db, dc)) in [(1, 1), (0, 1), (0, 0), (1, 0)].into_iter().enumerate() {
                    let mut n = c;
                    n[b] -= db;
                    n[cc] -= dc;
                    let ncube = grid.cube_index(n[0], n[1], n[2]);
                    let corner = (db << b) | (dc << cc);
                    let e = edge_id(axis, corner);
                    match scan.active_index(ncube).and_then(|na| dv.vertex(na, e)) {
                        Some(v) => q[slot] = v,
                        None => complete = false,
                    }
                }
                if !complete {
                    continue;
                }
                let v0 = grid.vertex_index(c[0], c[1], c[2]);
                let lower_positive = volume.at(v0) >= volume.at(v0 + s[axis]);
                if lower_positive {
                    q.reverse();
                }
                out[axis] = Some(q);
            }
            out.into_iter().flatten()
        })
        .collect()
}

/// The axis `step` places after `axis` in the cyclic order x, y, z.
#[inline]
fn axis_after(axis: usize, step: usize) -> usize {
    (axis + step) % 3
}

/// Triangulate polygons given as vertex quadruples, after vertices may have
/// been identified by merging: repeated consecutive vertices are removed,
/// polygons collapsed to a point, an edge or a pair of edges are dropped, and
/// a quadrilateral is split along the diagonal that maximizes the smaller of
/// its two triangles' minimum angles (algorithm notes, "Final vertex positions").
pub fn triangulate(polygons: &[[u32; 4]], positions: &[[f64; 3]], reverse: bool) -> Vec<[u32; 3]> {
    let per_poly: Vec<Option<[[u32; 3]; 2]>> = polygons
        .par_iter()
        .map(|q| {
            let mut v: Vec<u32> = Vec::with_capacity(4);
            for &x in q {
                if v.last() != Some(&x) {
                    v.push(x);
                }
            }
            while v.len() > 1 && v.first() == v.last() {
                v.pop();
            }
            let tri = |a: u32, b: u32, c: u32| if reverse { [a, c, b] } else { [a, b, c] };
            match v.len() {
                3 => Some([tri(v[0], v[1], v[2]), [u32::MAX; 3]]),
                4 if v[0] != v[2] && v[1] != v[3] => {
                    let p = |i: usize| positions[v[i] as usize];
                    // The cosines of the smallest angles of each split's
                    // two triangles.
                    let c02 = [largest_cos(p(0), p(1), p(2)), largest_cos(p(0), p(2), p(3))];
                    let c13 = [largest_cos(p(0), p(1), p(3)), largest_cos(p(1), p(2), p(3))];
                    // A non-convex quadrilateral split through its reflex
                    // vertex is two triangles facing one way; the other split
                    // overlaps itself (a fold), however good its angles.
                    let fold02 = folds(p(0), p(1), p(2), p(3));
                    let fold13 = folds(p(1), p(2), p(3), p(0));
                    let use02 = if fold02 != fold13 {
                        fold13
                    } else {
                        smallest_angle_at_least(c02, c13)
                    };
                    Some(if use02 {
                        [tri(v[0], v[1], v[2]), tri(v[0], v[2], v[3])]
                    } else {
                        [tri(v[0], v[1], v[3]), tri(v[1], v[2], v[3])]
                    })
                }
                _ => None,
            }
        })
        .collect();
    let mut out = Vec::with_capacity(polygons.len() * 2);
    for t in per_poly.into_iter().flatten() {
        out.push(t[0]);
        if t[1][0] != u32::MAX {
            out.push(t[1]);
        }
    }
    out
}

/// Whether splitting quadrilateral (a, b, c, d) along a-c gives two
/// triangles facing opposite ways (normals more than 90 degrees apart).
fn folds(a: [f64; 3], b: [f64; 3], c: [f64; 3], d: [f64; 3]) -> bool {
    use crate::vec3::{dot, triangle_normal};
    dot(triangle_normal(a, b, c), triangle_normal(a, c, d)) < 0.0
}

/// Smallest interior angle (radians) of a triangle; 0 for a degenerate one.
pub fn min_angle(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    // The smallest angle has the largest cosine, and acos falls
    // monotonically: one acos of the largest cosine is the smallest of the
    // three angles (a corner with a zero side counts as cosine 1, angle 0).
    largest_cos(a, b, c).acos()
}

/// Cosines closer than this are compared through their angles (see
/// [`smallest_angle_at_least`]).
const COS_TIE: f64 = 1e-12;

/// Whether the smaller of the angles with cosines `a` is at least the
/// smaller of those with cosines `b` (all in [-1, 1]), as their acos
/// compare, with acos taken only when the largest cosines of the two
/// pairs are within [`COS_TIE`]: farther apart, the angles differ by at
/// least as much (acos falls at least as steeply as -1), far beyond the
/// last-bit errors of acos, so the order of the cosines decides.
pub(crate) fn smallest_angle_at_least(a: [f64; 2], b: [f64; 2]) -> bool {
    let (ca, cb) = (a[0].max(a[1]), b[0].max(b[1]));
    if ca < cb - COS_TIE {
        true
    } else if ca > cb + COS_TIE {
        false
    } else {
        a[0].acos().min(a[1].acos()) >= b[0].acos().min(b[1].acos())
    }
}

/// The cosine of the smallest interior angle of a triangle: the largest
/// of its three cosines, clamped to [-1, 1] (1 for a corner with a zero
/// side, as [`min_angle`] counts it).
pub(crate) fn largest_cos(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let cos = |p: [f64; 3], q: [f64; 3], r: [f64; 3]| {
        let u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
        let w = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
        let nu = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        let nw = (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
        if nu == 0.0 || nw == 0.0 {
            return 1.0;
        }
        ((u[0] * w[0] + u[1] * w[1] + u[2] * w[2]) / (nu * nw)).clamp(-1.0, 1.0)
    };
    cos(a, b, c).max(cos(b, c, a)).max(cos(c, a, b))
}

#[cfg(test)]
mod split_tests {
    use super::*;

    /// The guarded comparison decides as the angles do, for cosines spread
    /// over [-1, 1] and for pairs within a few last bits of each other.
    #[test]
    fn smallest_angle_comparison_agrees_with_acos() {
        let mut unit = crate::test_meshes::uniform(0x9e37_79b9_7f4a_7c15u64);
        for i in 0..20000 {
            let a = [2.0 * unit() - 1.0, 2.0 * unit() - 1.0];
            let b = if i % 2 == 0 {
                [2.0 * unit() - 1.0, 2.0 * unit() - 1.0]
            } else {
                // Near ties: the same cosines nudged by a few ulps.
                let nudge = |x: f64| f64::from_bits((x.to_bits() as i64 + (i % 7) - 3) as u64);
                [nudge(a[0]).clamp(-1.0, 1.0), nudge(a[1]).clamp(-1.0, 1.0)]
            };
            let expected = a[0].acos().min(a[1].acos()) >= b[0].acos().min(b[1].acos());
            assert_eq!(smallest_angle_at_least(a, b), expected, "{a:?} {b:?}");
        }
        assert!(smallest_angle_at_least([f64::NAN, 0.5], [0.5, 0.9]));
        assert!(!smallest_angle_at_least([f64::NAN; 2], [0.5, 0.9]));
    }
}
