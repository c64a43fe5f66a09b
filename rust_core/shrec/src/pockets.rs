//! Pockets: small closed pieces of surface that the collapse of section 10
//! folds shut against the rest of the mesh.
//!
//! Where two merged regions meet along two separate stretches with a few
//! unmerged vertices between them (a selected vertex whose region wraps
//! round a vertex that failed the merging tests, typically where computed
//! gradients put two feature vertices close together), the quadrilaterals
//! around the unmerged vertices collapse to a closed surface of a few
//! triangles: a tetrahedron of no volume, say, whose edge between the two
//! selected vertices is also an edge of the surface around it. That edge
//! then has four triangles. The opposite pairs of
//! [`crate::collapse::remove_opposite_pairs`] are the smallest pockets (two
//! triangles); this removes the others: a set of at most
//! [`MAX_POCKET_TRIANGLES`] triangles, connected across manifold edges, closed
//! on its own, touching the rest of the mesh only at edges or vertices with
//! more than one sheet, and enclosing almost no volume
//! ([`MAX_POCKET_FLATNESS`]). Removing it leaves the surface around it whole
//! and takes no area from it: the pocket's triangles lie on top of each
//! other.

pub(crate) use crate::edges::packed_edge_key;
use crate::edges::{by_vertex, edge_triangles};
use rayon::prelude::*;
use rustc_hash::FxHashMap as HashMap;

/// Largest pocket removed, in triangles. The collapse makes pockets from the
/// quadrilaterals around one or two unmerged vertices, a dozen triangles at
/// most; a larger closed piece is a part of the object.
pub const MAX_POCKET_TRIANGLES: usize = 24;

/// A pocket encloses at most this volume per area^(3/2) (a sphere has 0.094,
/// a regular tetrahedron 0.051): it is folded flat, not a small solid.
pub const MAX_POCKET_FLATNESS: f64 = 0.01;

fn edge_key(a: u32, b: u32) -> (u32, u32) {
    (a.min(b), a.max(b))
}

/// The triangles around each vertex, in triangle order (a triangle with a
/// repeated corner twice): the start of each vertex's list (one entry per
/// vertex up to the largest id used, and one past the end) and the lists.
pub(crate) fn vertex_stars(triangles: &[[u32; 3]]) -> (Vec<u32>, Vec<u32>) {
    by_vertex(triangles, |t, tri, emit| {
        for v in tri {
            emit(v, t);
        }
    })
}

/// The triangles on the edge with packed key `key`.
fn triangles_on(edges: &[(u64, u32)], key: u64) -> &[(u64, u32)] {
    let lo = edges.partition_point(|e| e.0 < key);
    let hi = lo + edges[lo..].partition_point(|e| e.0 == key);
    &edges[lo..hi]
}

/// Removes the pockets touching non-manifold edges or vertices; returns how
/// many triangles went.
pub fn remove_pockets(triangles: &mut Vec<[u32; 3]>, positions: &[[f64; 3]]) -> usize {
    let topology = Topology::new(triangles);
    remove_pockets_from(triangles, positions, &topology)
}

/// The edges of a mesh with their triangles, and its singular vertices:
/// what the pocket and pinch repairs both start from, found once when the
/// first changes nothing.
pub(crate) struct Topology {
    /// [`edge_triangles`].
    edges: Vec<(u64, u32)>,
    /// [`singular_vertices`].
    singular: rustc_hash::FxHashSet<u32>,
}

impl Topology {
    pub fn new(triangles: &[[u32; 3]]) -> Self {
        let (edges, singular) = rayon::join(
            || edge_triangles(triangles),
            || singular_vertices(triangles),
        );
        Self { edges, singular }
    }

    /// The edges with other than one triangle each way (open edges, with
    /// one triangle, aside), sorted.
    pub fn pinched_edges(&self, triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
        let forward = |&(key, t): &(u64, u32)| {
            let (lo, hi) = ((key >> 32) as u32, key as u32);
            let tri = triangles[t as usize];
            (0..3).any(|k| tri[k] == lo && tri[(k + 1) % 3] == hi)
        };
        self.edges
            .chunk_by(|x, y| x.0 == y.0)
            .filter(|run| run.len() > 2 || (run.len() == 2 && forward(&run[0]) == forward(&run[1])))
            .map(|run| ((run[0].0 >> 32) as u32, run[0].0 as u32))
            .collect()
    }

    /// True when every edge has two triangles and no vertex is singular:
    /// [`remove_pockets`] then has nothing to remove.
    pub fn is_manifold(&self) -> bool {
        self.singular.is_empty() && self.edges.chunk_by(|x, y| x.0 == y.0).all(|r| r.len() == 2)
    }

    /// The singular vertices, sorted.
    pub fn singular_vertices(&self) -> Vec<u32> {
        let mut v: Vec<u32> = self.singular.iter().copied().collect();
        v.sort_unstable();
        v
    }
}

/// [`remove_pockets`] from the mesh's [`Topology`].
pub(crate) fn remove_pockets_from(
    triangles: &mut Vec<[u32; 3]>,
    positions: &[[f64; 3]],
    topology: &Topology,
) -> usize {
    let (edges, singular_v) = (&topology.edges, &topology.singular);
    let singular_edge = |t: &[u32; 3], k: usize| {
        triangles_on(edges, packed_edge_key(t[k], t[(k + 1) % 3])).len() != 2
    };
    let any_singular_edge = edges.chunk_by(|x, y| x.0 == y.0).any(|run| run.len() != 2);
    if singular_v.is_empty() && !any_singular_edge {
        return 0;
    }
    // Components across manifold edges: two triangles on an edge of exactly
    // two, oriented consistently.
    let n = triangles.len();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    for run in edges.chunk_by(|x, y| x.0 == y.0) {
        if let [(_, a), (_, b)] = run[..] {
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            if ra != rb {
                parent[ra.max(rb) as usize] = ra.min(rb);
            }
        }
    }
    let mut members: HashMap<u32, Vec<u32>> = HashMap::default();
    for i in 0..n as u32 {
        let r = find(&mut parent, i);
        members.entry(r).or_default().push(i);
    }
    let mut dead = vec![false; n];
    let mut roots: Vec<u32> = members.keys().copied().collect();
    roots.sort_unstable();
    for r in roots {
        let ts = &members[&r];
        if ts.len() > MAX_POCKET_TRIANGLES || ts.len() * 2 > n {
            continue;
        }
        let touches = ts.iter().any(|&t| {
            let tri = triangles[t as usize];
            (0..3).any(|k| singular_edge(&tri, k) || singular_v.contains(&tri[k]))
        });
        if !touches || !closed(ts.iter().map(|&t| triangles[t as usize])) {
            continue;
        }
        let (area, volume) = area_and_volume(ts.iter().map(|&t| triangles[t as usize]), positions);
        if volume.abs() <= MAX_POCKET_FLATNESS * area.powf(1.5) {
            for &t in ts {
                dead[t as usize] = true;
            }
        }
    }
    crate::collapse::remove_marked(triangles, &dead)
}

/// Every directed edge of the set has its reverse in the set, once.
fn closed(ts: impl Iterator<Item = [u32; 3]>) -> bool {
    let mut directed: HashMap<(u32, u32), i32> = HashMap::default();
    for t in ts {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            *directed.entry(edge_key(a, b)).or_default() += if a < b { 1 } else { -1 };
        }
    }
    directed.values().all(|&c| c == 0)
}

fn area_and_volume(ts: impl Iterator<Item = [u32; 3]>, positions: &[[f64; 3]]) -> (f64, f64) {
    let (mut area, mut volume) = (0.0, 0.0);
    for t in ts {
        let [a, b, c] = t.map(|v| positions[v as usize]);
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let w = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        area += 0.5 * (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        // Relative to the first corner of the first triangle would do as
        // well; the set is closed, so any origin gives the same volume.
        volume += (a[0] * n[0] + a[1] * n[1] + a[2] * n[2]) / 6.0;
    }
    (area, volume)
}

/// Vertices whose triangles form more than one fan (or an open fan and
/// something else): the link of the vertex is not one cycle.
pub fn singular_vertices(triangles: &[[u32; 3]]) -> rustc_hash::FxHashSet<u32> {
    let largest = triangles.iter().flatten().max().map_or(0, |&m| m as usize);
    if largest > 8 * triangles.len() + 64 {
        // A few triangles of a large mesh (the pinch repair judges its
        // changes on such pieces): number their vertices afresh, so the
        // per-vertex tables are as long as the piece, not the mesh.
        let mut ids: Vec<u32> = triangles.iter().flatten().copied().collect();
        ids.sort_unstable();
        ids.dedup();
        let local: Vec<[u32; 3]> = triangles
            .iter()
            .map(|t| t.map(|v| ids.partition_point(|&x| x < v) as u32))
            .collect();
        return singular_in(&local)
            .into_iter()
            .map(|v| ids[v as usize])
            .collect();
    }
    singular_in(triangles)
}

/// [`singular_vertices`] with per-vertex tables up to the largest id.
fn singular_in(triangles: &[[u32; 3]]) -> rustc_hash::FxHashSet<u32> {
    let (start, tris) = vertex_stars(triangles);
    let groups: Vec<(u32, &[u32])> = start
        .windows(2)
        .enumerate()
        .map(|(v, w)| (v as u32, &tris[w[0] as usize..w[1] as usize]))
        .filter(|(_, g)| g.len() >= 2)
        .collect();
    groups
        .par_iter()
        .with_min_len(64)
        .map_init(
            || (Vec::new(), Vec::new(), Vec::new()),
            |(link, seen, stack): &mut (Vec<(u32, u32)>, Vec<bool>, Vec<usize>), &(v, group)| {
                // The other two corners of each triangle, as an edge of the link.
                link.clear();
                link.extend(group.iter().map(|&t| {
                    let tri = triangles[t as usize];
                    let k = tri.iter().position(|&x| x == v).unwrap_or(0);
                    (tri[(k + 1) % 3], tri[(k + 2) % 3])
                }));
                seen.clear();
                seen.resize(link.len(), false);
                stack.clear();
                stack.push(0usize);
                seen[0] = true;
                let mut reached = 1;
                while let Some(i) = stack.pop() {
                    let (a, b) = link[i];
                    for (j, &(c, d)) in link.iter().enumerate() {
                        if !seen[j] && (c == a || c == b || d == a || d == b) {
                            seen[j] = true;
                            reached += 1;
                            stack.push(j);
                        }
                    }
                }
                (reached != link.len()).then_some(v)
            },
        )
        .flatten()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The regular octahedron, outward-facing: vertices +x, -x, +y, -y, +z, -z.
    fn octahedron() -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let p = vec![
            [1.0, 0.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, -1.0, 0.0],
            [0.0, 0.0, 1.0],
            [0.0, 0.0, -1.0],
        ];
        let t = vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ];
        (p, t)
    }

    /// A closed tetrahedron on the octahedron's edge +x +y, its other two
    /// corners at `x` and `y`.
    fn with_tetrahedron(x: [f64; 3], y: [f64; 3]) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let (mut p, mut t) = octahedron();
        p.push(x);
        p.push(y);
        let [a, b, c, d] = [0, 2, 6, 7];
        t.extend([[a, c, b], [a, b, d], [a, d, c], [b, c, d]]);
        (p, t)
    }

    fn edge_uses(t: &[[u32; 3]], a: u32, b: u32) -> usize {
        t.iter()
            .filter(|x| x.contains(&a) && x.contains(&b))
            .count()
    }

    #[test]
    fn a_closed_manifold_mesh_is_left_alone() {
        let (p, mut t) = octahedron();
        assert_eq!(remove_pockets(&mut t, &p), 0);
        assert_eq!(t.len(), 8);
    }

    #[test]
    fn a_flat_tetrahedron_on_an_edge_goes_and_the_edge_is_manifold_again() {
        let (p, mut t) = with_tetrahedron([0.5, 0.5, 0.001], [0.5, 0.5, -0.001]);
        assert_eq!(edge_uses(&t, 0, 2), 4);
        assert_eq!(remove_pockets(&mut t, &p), 4);
        assert_eq!(t, octahedron().1);
        assert_eq!(edge_uses(&t, 0, 2), 2);
    }

    #[test]
    fn a_tetrahedron_with_volume_stays() {
        let (p, mut t) = with_tetrahedron([1.0, 1.0, 0.5], [1.0, 1.0, -0.5]);
        assert_eq!(remove_pockets(&mut t, &p), 0);
        assert_eq!(t.len(), 12);
    }

    #[test]
    fn two_fans_at_a_vertex_are_a_singular_vertex() {
        // Two triangles sharing only vertex 0.
        let t = [[0, 1, 2], [0, 3, 4]];
        let s = singular_vertices(&t);
        assert_eq!(s.into_iter().collect::<Vec<_>>(), vec![0]);
        let (_, oct) = octahedron();
        assert!(singular_vertices(&oct).is_empty());
    }
}
