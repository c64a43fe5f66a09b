//! Mesh validity (benchmark "Metrics", after SHREC paper section 13.3):
//! manifoldness, boundary, orientation consistency, degenerate and badly
//! shaped triangles, and the hostile-input counts.

use super::geom::{cross, dot, norm, sub, Prepared, TriClass};
use super::topology::{EdgeTable, VertexFaces};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use shrec::Mesh;

/// Triangles with a minimum angle below these (degrees) are counted.
pub const SLIVER_DEG: [f64; 2] = [1.0, 4.0];

/// The validity counts of a mesh. All zero (and `min_angle_deg` reasonable)
/// for a clean closed surface.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Validity {
    pub vertices: usize,
    pub triangles: usize,
    /// Distinct undirected edges of the well-formed triangles.
    pub edges: usize,
    /// Edges with more than two incident faces.
    pub non_manifold_edges: usize,
    /// Vertices whose faces do not form a single edge-connected fan (two
    /// cones touching at a vertex, a bow tie).
    pub non_manifold_vertices: usize,
    /// Edges with exactly one incident face.
    pub boundary_edges: usize,
    /// Edges with two faces that traverse them in the same direction.
    pub orientation_errors: usize,
    /// Repeated index, or area below 1e-12 times the squared longest edge.
    pub degenerate_triangles: usize,
    /// Out-of-range or repeated index, or a non-finite corner: skipped by
    /// every metric (repeated-index triangles also count as degenerate).
    pub invalid_triangles: usize,
    /// Of the invalid triangles, those with an index past the vertex array.
    pub out_of_range_triangles: usize,
    /// Vertices with a NaN or infinite coordinate.
    pub non_finite_vertices: usize,
    /// Finite vertices not used by any well-formed triangle.
    pub unreferenced_vertices: usize,
    /// Smallest angle of the non-degenerate triangles, degrees; 0 when there
    /// is none (an empty mesh is as bad as a mesh of needles).
    pub min_angle_deg: f64,
    pub triangles_under_1_deg: usize,
    pub triangles_under_4_deg: usize,
    /// Signed volume enclosed by the well-formed triangles (divergence
    /// theorem, world units cubed): positive when a closed surface faces
    /// outward, negative when it faces inward. Only meaningful when the mesh
    /// is closed and manifold.
    pub signed_volume: f64,
}

/// Computes the validity counts of `mesh`. Never panics on hostile input:
/// bad triangles are counted and skipped.
pub fn validity(mesh: &Mesh) -> Validity {
    let prep = Prepared::new(mesh);
    let edges = EdgeTable::new(&prep);
    validity_prepared(&prep, &edges)
}

/// Smallest interior angle of a triangle, degrees. `atan2(|cross|, dot)` is
/// accurate for needles, where `acos` of a dot product is not.
fn min_angle_deg(c: [[f64; 3]; 3]) -> f64 {
    let mut m = f64::INFINITY;
    for k in 0..3 {
        let e1 = sub(c[(k + 1) % 3], c[k]);
        let e2 = sub(c[(k + 2) % 3], c[k]);
        m = m.min(norm(cross(e1, e2)).atan2(dot(e1, e2)));
    }
    m.to_degrees()
}

pub(crate) fn validity_prepared(prep: &Prepared, table: &EdgeTable) -> Validity {
    let mut v = Validity {
        vertices: prep.pos.len(),
        triangles: prep.num_triangles(),
        edges: table.edges.len(),
        non_finite_vertices: prep.non_finite_vertices,
        ..Validity::default()
    };
    for e in 0..table.edges.len() {
        let f = table.faces(e);
        match f.len() {
            1 => v.boundary_edges += 1,
            2 => {
                if f[0].forward == f[1].forward {
                    v.orientation_errors += 1;
                }
            }
            _ => v.non_manifold_edges += 1,
        }
    }
    for c in &prep.class {
        v.invalid_triangles += usize::from(c.invalid());
        v.degenerate_triangles += usize::from(c.degenerate());
        v.out_of_range_triangles += usize::from(*c == TriClass::OutOfRange);
    }
    let referenced = prep.referenced_vertices();
    v.unreferenced_vertices = prep
        .pos
        .iter()
        .zip(&referenced)
        .filter(|(p, &r)| !r && p.iter().all(|x| x.is_finite()))
        .count();

    // Minimum angles: the per-triangle values are reduced with min and
    // counts, which are exact, so any thread count gives the same result.
    let (min_angle, under) = (0..prep.num_triangles())
        .into_par_iter()
        .filter(|&t| prep.class[t] == TriClass::Good)
        .map(|t| {
            let a = min_angle_deg(prep.corners(t));
            (a, SLIVER_DEG.map(|s| usize::from(a < s)))
        })
        .reduce(
            || (f64::INFINITY, [0, 0]),
            |x, y| (x.0.min(y.0), [x.1[0] + y.1[0], x.1[1] + y.1[1]]),
        );
    v.min_angle_deg = if min_angle.is_finite() {
        min_angle
    } else {
        0.0
    };
    v.triangles_under_1_deg = under[0];
    v.triangles_under_4_deg = under[1];

    // A sequential sum: the same bits whatever the thread count.
    v.signed_volume = (0..prep.num_triangles())
        .filter(|&t| !prep.class[t].invalid())
        .map(|t| {
            let c = prep.corners(t);
            dot(c[0], cross(c[1], c[2])) / 6.0
        })
        .sum();

    v.non_manifold_vertices = non_manifold_vertex_flags(prep)
        .iter()
        .filter(|&&f| f)
        .count();
    v
}

/// How far from the grid's bounding box, in cubes of each axis, an open or
/// pinched part of an extracted mesh may lie and still be where the grid cuts
/// the surface: a dual vertex lies in its cube (at most 1 cube from the face
/// for a cube on the grid boundary) and the repairs after vertex placement
/// (flips, collapses) move it a fraction of a cube further.
pub const GRID_BOUNDARY_MARGIN_CUBES: f64 = 2.0;

/// Where the open and pinched parts of a mesh extracted from a grid lie. A
/// surface cut by the grid's extent is open only along the grid's bounding
/// box; a boundary edge or a non-manifold vertex elsewhere is a defect.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct GridBoundary {
    /// Boundary edges whose two ends lie within the margin of the same face
    /// of the box.
    pub boundary_edges_on_box: usize,
    /// The other boundary edges: a hole, or a stretch of the cut pulled in
    /// by more than the margin (merging moves a cut's vertices onto features
    /// up to a few cubes inside).
    pub boundary_edges_off_box: usize,
    /// Loops of boundary edges (connected through shared vertices) with no
    /// vertex within the margin of the box: holes.
    pub holes: usize,
    /// Non-manifold vertices within the margin of a face of the box (where
    /// two open fans touch on the cut).
    pub non_manifold_vertices_on_box: usize,
    pub non_manifold_vertices_off_box: usize,
}

/// Sorts the boundary edges and non-manifold vertices of `mesh` into those on
/// the box `bounds` (within `margin[a]` of a face normal to axis a) and the
/// others. See [`GRID_BOUNDARY_MARGIN_CUBES`] for the margin of a grid.
pub fn grid_boundary(mesh: &Mesh, bounds: ([f64; 3], [f64; 3]), margin: [f64; 3]) -> GridBoundary {
    let prep = Prepared::new(mesh);
    let table = EdgeTable::new(&prep);
    let (lo, hi) = bounds;
    // Bit 2a: near the low face of axis a; bit 2a+1: near the high face.
    let near = |v: u32| -> u8 {
        let p = prep.pos[v as usize];
        (0..3).fold(0u8, |m, a| {
            m | (u8::from(p[a] <= lo[a] + margin[a]) << (2 * a))
                | (u8::from(p[a] >= hi[a] - margin[a]) << (2 * a + 1))
        })
    };
    let mut g = GridBoundary::default();
    // Boundary loops: a union-find over the vertices of boundary edges.
    let mut parent: std::collections::HashMap<u32, u32> = std::collections::HashMap::new();
    fn find(p: &mut std::collections::HashMap<u32, u32>, x: u32) -> u32 {
        let mut r = x;
        while let Some(&q) = p.get(&r) {
            if q == r {
                break;
            }
            r = q;
        }
        p.insert(x, r);
        r
    }
    for e in 0..table.edges.len() {
        if table.faces(e).len() == 1 {
            let (a, b) = table.vertices(e);
            if near(a) & near(b) != 0 {
                g.boundary_edges_on_box += 1;
            } else {
                g.boundary_edges_off_box += 1;
            }
            parent.entry(a).or_insert(a);
            parent.entry(b).or_insert(b);
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            if ra != rb {
                parent.insert(ra.max(rb), ra.min(rb));
            }
        }
    }
    let mut touches: std::collections::HashMap<u32, bool> = std::collections::HashMap::new();
    let vertices: Vec<u32> = parent.keys().copied().collect();
    for v in vertices {
        let r = find(&mut parent, v);
        *touches.entry(r).or_default() |= near(v) != 0;
    }
    g.holes = touches.values().filter(|&&t| !t).count();
    for (v, &f) in non_manifold_vertex_flags(&prep).iter().enumerate() {
        if f {
            if near(v as u32) != 0 {
                g.non_manifold_vertices_on_box += 1;
            } else {
                g.non_manifold_vertices_off_box += 1;
            }
        }
    }
    g
}

/// Flags the vertices whose incident faces form more than one
/// edge-connected fan: two faces around v are linked when they share an edge
/// (v, u), i.e. another vertex u. A small union-find per vertex.
fn non_manifold_vertex_flags(prep: &Prepared) -> Vec<bool> {
    let vf = VertexFaces::new(prep);
    (0..prep.pos.len())
        .into_par_iter()
        .map_init(
            || (Vec::<(u32, u32)>::new(), Vec::<u32>::new()),
            |(others, parent), v| {
                let faces = vf.faces(v);
                if faces.len() <= 1 {
                    return false;
                }
                others.clear();
                parent.clear();
                for (local, &t) in faces.iter().enumerate() {
                    parent.push(local as u32);
                    for &u in &prep.mesh.triangles[t as usize] {
                        if u as usize != v {
                            others.push((u, local as u32));
                        }
                    }
                }
                others.sort_unstable();
                fn find(parent: &mut [u32], mut x: u32) -> u32 {
                    while parent[x as usize] != x {
                        let up = parent[parent[x as usize] as usize];
                        parent[x as usize] = up;
                        x = up;
                    }
                    x
                }
                let mut components = faces.len();
                for w in others.windows(2) {
                    if w[0].0 == w[1].0 {
                        let (a, b) = (find(parent, w[0].1), find(parent, w[1].1));
                        if a != b {
                            parent[a as usize] = b;
                            components -= 1;
                        }
                    }
                }
                components > 1
            },
        )
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn mesh(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Mesh {
        Mesh {
            positions: positions.to_vec(),
            triangles: triangles.to_vec(),
            feature_kind: None,
        }
    }

    const TET: [[u32; 3]; 4] = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]];
    const TET_P: [[f32; 3]; 4] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, 1.0],
    ];

    #[test]
    fn closed_tetrahedron_is_clean() {
        let v = validity(&mesh(&TET_P, &TET));
        assert_eq!(v.edges, 6);
        assert_eq!(
            (v.boundary_edges, v.non_manifold_edges, v.orientation_errors),
            (0, 0, 0)
        );
        assert_eq!((v.non_manifold_vertices, v.degenerate_triangles), (0, 0));
        assert!((v.min_angle_deg - 45.0).abs() < 1e-12);
    }

    #[test]
    fn enclosed_volume_has_the_orientation_sign() {
        // The corner tetrahedron encloses 1/6; turned inside out, -1/6, and
        // moving it away from the origin does not change the volume.
        let outward = validity(&mesh(&TET_P, &TET)).signed_volume;
        assert!((outward - 1.0 / 6.0).abs() < 1e-12, "{outward}");
        let flipped: Vec<[u32; 3]> = TET.iter().map(|t| [t[0], t[2], t[1]]).collect();
        let inward = validity(&mesh(&TET_P, &flipped)).signed_volume;
        assert!((inward + 1.0 / 6.0).abs() < 1e-12, "{inward}");
        let moved = TET_P.map(|p| [p[0] + 5.0, p[1] - 3.0, p[2] + 7.0]);
        let far = validity(&mesh(&moved, &TET)).signed_volume;
        assert!((far - 1.0 / 6.0).abs() < 1e-9, "{far}");
    }

    #[test]
    fn empty_mesh() {
        let v = validity(&Mesh::default());
        assert_eq!(v, Validity::default());
    }

    #[test]
    fn bow_tie_is_a_non_manifold_vertex() {
        // Two triangles sharing vertex 0 only.
        let p = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [-1.0, -1.0, 0.0],
        ];
        let v = validity(&mesh(&p, &[[0, 1, 2], [0, 3, 4]]));
        assert_eq!(v.non_manifold_vertices, 1);
        assert_eq!(v.boundary_edges, 6);
        // An open fan of two triangles around vertex 0 is one fan.
        let v = validity(&mesh(&p, &[[0, 1, 2], [0, 2, 3]]));
        assert_eq!(v.non_manifold_vertices, 0);
    }

    #[test]
    fn grid_boundary_sorts_open_parts_by_the_box() {
        // Two triangles on the box face z = 0 sharing vertex 0, and an open
        // triangle in the middle of the box.
        let p = [
            [5.0, 5.0, 0.2],
            [6.0, 5.0, 0.0],
            [6.0, 6.0, 0.5],
            [4.0, 5.0, 0.0],
            [4.0, 4.0, 0.3],
            [5.0, 5.0, 5.0],
            [6.0, 5.0, 5.0],
            [5.0, 6.0, 5.0],
        ];
        let m = mesh(&p, &[[0, 1, 2], [0, 3, 4], [5, 6, 7]]);
        let bounds = ([0.0; 3], [10.0; 3]);
        let g = grid_boundary(&m, bounds, [1.0; 3]);
        assert_eq!(
            g,
            GridBoundary {
                boundary_edges_on_box: 6,
                boundary_edges_off_box: 3,
                holes: 1,
                non_manifold_vertices_on_box: 1,
                non_manifold_vertices_off_box: 0,
            }
        );
        // With a smaller margin the edge from (6, 6, 0.5) leaves the face.
        let g = grid_boundary(&m, bounds, [0.4; 3]);
        assert_eq!((g.boundary_edges_on_box, g.boundary_edges_off_box), (4, 5));
        // An edge between two different faces is not on the box.
        let p = [[0.0, 5.0, 5.0], [5.0, 0.0, 5.0], [5.0, 5.0, 5.0]];
        let g = grid_boundary(&mesh(&p, &[[0, 1, 2]]), bounds, [0.5; 3]);
        assert_eq!((g.boundary_edges_on_box, g.boundary_edges_off_box), (0, 3));
        // Its loop reaches two faces of the box: an open cut, not a hole.
        assert_eq!(g.holes, 0);
        assert_eq!(
            grid_boundary(&mesh(&TET_P, &TET), bounds, [1.0; 3]),
            GridBoundary::default()
        );
    }

    #[test]
    fn hostile_triangles_are_counted() {
        let mut p = TET_P.to_vec();
        p.push([f32::NAN, 0.0, 0.0]);
        let mut t = TET.to_vec();
        t.push([0, 1, 4]); // non-finite corner
        t.push([0, 1, 99]); // out of range
        t.push([1, 1, 2]); // repeated index
        t.push([u32::MAX, u32::MAX, u32::MAX]);
        let v = validity(&mesh(&p, &t));
        assert_eq!(v.invalid_triangles, 4);
        assert_eq!(v.out_of_range_triangles, 2);
        assert_eq!(v.non_finite_vertices, 1);
        assert_eq!(v.degenerate_triangles, 1);
        assert_eq!(v.boundary_edges, 0);
        assert_eq!(v.unreferenced_vertices, 0);
    }
}
