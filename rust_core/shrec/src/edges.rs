//! The edges of a triangle mesh, for the repairs that read and flip them.
//!
//! Every repair after the collapse asks the same questions of an edge: which
//! triangle holds it in each direction, and how many triangles share it.
//! Building a hash map of every directed edge for that costs more than the
//! repairs themselves on a mesh where they change a few dozen edges, so the
//! edges are kept as one sorted array (a counting sort by the smaller
//! vertex, then each vertex's few entries sorted: linear time, no hashing),
//! read by binary search, with the edges flips have changed held apart in
//! small maps that take precedence.

use rayon::prelude::*;
use rustc_hash::FxHashMap as HashMap;

/// Sentinel of a directed edge a flip removed.
const REMOVED: u32 = u32::MAX;

/// The undirected edge (smaller, larger) as one sortable key.
pub(crate) fn packed_edge_key(a: u32, b: u32) -> u64 {
    (u64::from(a.min(b)) << 32) | u64::from(a.max(b))
}

/// Items grouped by a vertex id: `emit(v, item)` for each triangle's items
/// (`f(index, triangle, emit)`); returns the start of each vertex's items
/// (one entry per vertex and one past the end) and the items, those of one
/// vertex in triangle order.
pub(crate) fn by_vertex<T: Copy + Default>(
    triangles: &[[u32; 3]],
    f: impl Fn(u32, [u32; 3], &mut dyn FnMut(u32, T)),
) -> (Vec<u32>, Vec<T>) {
    let n = triangles
        .iter()
        .flatten()
        .max()
        .map_or(0, |&m| m as usize + 1);
    let mut start = vec![0u32; n + 1];
    for (t, &tri) in triangles.iter().enumerate() {
        f(t as u32, tri, &mut |v, _| start[v as usize + 1] += 1);
    }
    for v in 0..n {
        start[v + 1] += start[v];
    }
    let mut next = start.clone();
    let mut items = vec![T::default(); start[n] as usize];
    for (t, &tri) in triangles.iter().enumerate() {
        f(t as u32, tri, &mut |v, item| {
            items[next[v as usize] as usize] = item;
            next[v as usize] += 1;
        });
    }
    (start, items)
}

/// `items` grouped by `start` (as [`by_vertex`] returns them), each group
/// sorted: the order of a full sort when the groups are ordered by their
/// first key, in linear time, the groups in parallel.
pub(crate) fn sort_groups<T: Ord + Send>(start: &[u32], items: &mut [T]) {
    let mut rest: &mut [T] = items;
    let mut groups = Vec::with_capacity(start.len());
    for w in start.windows(2) {
        let (group, tail) = rest.split_at_mut((w[1] - w[0]) as usize);
        groups.push(group);
        rest = tail;
    }
    groups.par_iter_mut().for_each(|g| g.sort_unstable());
}

/// One side of an edge: the triangle, and whether it runs from the smaller
/// vertex to the larger.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) struct Side {
    pub key: u64,
    pub triangle: u32,
    pub forward: bool,
}

/// The directed edges of a mesh and how many triangles share each
/// undirected one, as the mesh came (sorted) and as flips left it.
pub(crate) struct EdgeIndex {
    /// Per vertex, where its edges to larger vertices start in `sides`.
    start: Vec<u32>,
    /// Every triangle's three edges, sorted by key then triangle: the
    /// triangles of one edge are one run.
    sides: Vec<Side>,
    /// Directed edges flips changed: the triangle now holding it, or
    /// [`REMOVED`].
    half_changed: HashMap<(u32, u32), u32>,
    /// Undirected edges (smaller, larger) flips changed: their count now.
    count_changed: HashMap<(u32, u32), u32>,
}

impl EdgeIndex {
    pub fn new(triangles: &[[u32; 3]]) -> Self {
        let (start, mut sides) = by_vertex(triangles, |t, tri, emit| {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                emit(
                    a.min(b),
                    Side {
                        key: packed_edge_key(a, b),
                        triangle: t,
                        forward: a < b,
                    },
                );
            }
        });
        sort_groups(&start, &mut sides);
        Self {
            start,
            sides,
            half_changed: HashMap::default(),
            count_changed: HashMap::default(),
        }
    }

    /// The sides of undirected edge (a, b) as the mesh came.
    fn run(&self, a: u32, b: u32) -> &[Side] {
        let lo = a.min(b);
        let Some(w) = self.start.get(lo as usize..lo as usize + 2) else {
            return &[];
        };
        let group = &self.sides[w[0] as usize..w[1] as usize];
        let key = packed_edge_key(a, b);
        let first = group.partition_point(|s| s.key < key);
        let end = first + group[first..].partition_point(|s| s.key == key);
        &group[first..end]
    }

    /// The triangle holding directed edge a -> b (the last one in triangle
    /// order when several do).
    pub fn half(&self, a: u32, b: u32) -> Option<u32> {
        if let Some(&t) = self.half_changed.get(&(a, b)) {
            return (t != REMOVED).then_some(t);
        }
        self.run(a, b)
            .iter()
            .rev()
            .find(|s| s.forward == (a < b))
            .map(|s| s.triangle)
    }

    /// How many triangles hold edge {a, b}, either way (0: no such edge).
    pub fn count(&self, a: u32, b: u32) -> u32 {
        if let Some(&n) = self.count_changed.get(&(a.min(b), a.max(b))) {
            return n;
        }
        self.run(a, b).len() as u32
    }

    /// The edges of the mesh as it came, each with its sides (one run), in
    /// key order, in parallel; None once a flip has changed the mesh.
    pub fn initial_edges_par(
        &self,
    ) -> Option<impl ParallelIterator<Item = ((u32, u32), &[Side])> + '_> {
        (self.half_changed.is_empty() && self.count_changed.is_empty()).then(|| {
            self.start
                .par_windows(2)
                .with_min_len(256)
                .flat_map_iter(move |w| {
                    self.sides[w[0] as usize..w[1] as usize]
                        .chunk_by(|x, y| x.key == y.key)
                        .map(|run| (unpack(run[0].key), run))
                })
        })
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
        self.half_changed.insert((a, c), REMOVED);
        self.half_changed.insert((c, a), REMOVED);
        for (t, tri) in [(t1, new1), (t2, new2)] {
            for k in 0..3 {
                self.half_changed.insert((tri[k], tri[(k + 1) % 3]), t);
            }
        }
        self.count_changed.insert((a.min(c), a.max(c)), 0);
        self.count_changed.insert((b.min(d), b.max(d)), 2);
        [(a, b), (b, c), (c, d), (d, a)].map(|(x, y)| (x.min(y), x.max(y)))
    }
}

fn unpack(key: u64) -> (u32, u32) {
    ((key >> 32) as u32, key as u32)
}

/// (undirected edge, triangle) for every edge of every triangle, sorted, so
/// that the triangles of one edge are one run.
pub(crate) fn edge_triangles(triangles: &[[u32; 3]]) -> Vec<(u64, u32)> {
    let (start, mut e) = by_vertex(triangles, |t, tri, emit| {
        for k in 0..3 {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            emit(a.min(b), (packed_edge_key(a, b), t));
        }
    });
    sort_groups(&start, &mut e);
    e
}

#[cfg(test)]
mod tests {
    use super::*;

    type EdgeMap = HashMap<(u32, u32), u32>;

    /// The maps the index stands for, built the plain way: the triangle
    /// holding each directed edge, and the count of each undirected one.
    fn plain(triangles: &[[u32; 3]]) -> (EdgeMap, EdgeMap) {
        let mut half = HashMap::default();
        let mut count = HashMap::default();
        for (t, tri) in triangles.iter().enumerate() {
            for k in 0..3 {
                let (a, b) = (tri[k], tri[(k + 1) % 3]);
                half.insert((a, b), t as u32);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        (half, count)
    }

    fn agrees(index: &EdgeIndex, triangles: &[[u32; 3]], vertices: u32) {
        let (half, count) = plain(triangles);
        for a in 0..vertices {
            for b in 0..vertices {
                assert_eq!(index.half(a, b), half.get(&(a, b)).copied(), "half {a} {b}");
                assert_eq!(
                    index.count(a, b),
                    count.get(&(a.min(b), a.max(b))).copied().unwrap_or(0),
                    "count {a} {b}"
                );
            }
        }
    }

    #[test]
    fn answers_as_maps_do_before_and_after_flips() {
        // A 4 x 4 grid of vertices, squares split along alternating
        // diagonals, plus a fin (a triangle repeated the other way round)
        // and a duplicate, so that some edges have three or four triangles.
        let mut tris = Vec::new();
        for y in 0..3u32 {
            for x in 0..3u32 {
                let v = y * 4 + x;
                if (x + y) % 2 == 0 {
                    tris.push([v, v + 1, v + 5]);
                    tris.push([v, v + 5, v + 4]);
                } else {
                    tris.push([v, v + 1, v + 4]);
                    tris.push([v + 1, v + 5, v + 4]);
                }
            }
        }
        tris.push([0, 5, 1]);
        tris.push([10, 11, 15]);
        let mut index = EdgeIndex::new(&tris);
        agrees(&index, &tris, 17);
        let parallel: Vec<(u32, u32)> =
            index.initial_edges_par().unwrap().map(|(e, _)| e).collect();
        let mut expected: Vec<(u32, u32)> = plain(&tris).1.keys().copied().collect();
        expected.sort_unstable();
        assert_eq!(parallel, expected);
        // Flip the diagonal 5 -> 10 of square (5, 6, 10, 9): triangles
        // (5, 10, 9) = (a, c, b) and (10, 5, 6) = (c, a, d)... find them.
        let t1 = index.half(5, 10).unwrap();
        let t2 = index.half(10, 5).unwrap();
        assert_eq!(tris[t1 as usize], [5, 10, 9]);
        let outer = index.flip(&mut tris, (t1, t2), [5, 9, 10, 6]);
        assert_eq!(outer, [(5, 9), (9, 10), (6, 10), (5, 6)]);
        agrees(&index, &tris, 17);
        assert!(index.initial_edges_par().is_none());
        // And back.
        let (u1, u2) = (index.half(9, 6).unwrap(), index.half(6, 9).unwrap());
        index.flip(&mut tris, (u1, u2), [9, 10, 6, 5]);
        agrees(&index, &tris, 17);
    }
}
