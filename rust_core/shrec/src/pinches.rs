//! Pinches: edges and vertices the collapse of section 10 leaves with more
//! than one sheet around them, repaired in the merge map.
//!
//! Section 8's tests 1 and 2 keep the regions of two selected cubes from
//! meeting along two separate stretches, but they do not look at an unmerged
//! vertex: where the region of a selected cube wraps round a vertex that
//! failed the merging tests (computed gradients near a feature make such
//! holes), the vertex's link meets the region twice, and the edge between
//! them gets four triangles; where a region reaches round a gap to touch
//! itself, its vertex gets two fans. Each pinch is repaired by the smallest
//! change of the collapse map that removes it without making another:
//!
//! 1. an unmerged vertex on a pinched edge joins the region on the other end
//!    (the hole closes; the quadrilaterals round it collapse with the rest);
//! 2. otherwise the merged vertices whose quadrilaterals make the pinch's
//!    extra sheets are unmerged, back at their own positions.
//!
//! Every candidate is judged on the quadrilaterals around the output
//! vertices it touches (the vertices a changed dual vertex left or joined,
//! and the pinch's own): all triangles at those vertices come from these
//! quadrilaterals, so their edges and fans are counted exactly. A change is
//! kept only when it removes more pinched edges and vertices than it makes.
//! No change can open a hole: the quadrilaterals form a closed surface but
//! where the grid boundary cuts it, and any collapse map keeps each edge's
//! sides paired; only the open loops along the grid boundary change. Pinches are taken in a fixed order, so the result
//! does not depend on the number of threads; the pass costs nothing when
//! there is no pinch.

use crate::collapse::remove_opposite_pairs;
use crate::lost_corners::collapse_quads;
use crate::pockets::{packed_edge_key, remove_pockets, singular_vertices, Topology};
use rustc_hash::{FxHashMap as HashMap, FxHashSet as HashSet};

/// A change of the collapse map: (dual vertex, new target) pairs.
type Change = Vec<(u32, u32)>;

/// Passes over the pinches; a pass that repairs nothing ends the repair.
const MAX_PASSES: usize = 8;

/// The edges with other than one triangle each way, but the open edges
/// (one triangle) where the grid boundary cuts the surface, sorted.
fn pinched_edges(triangles: &[[u32; 3]]) -> Vec<(u32, u32)> {
    use rayon::prelude::*;
    // (undirected edge, +1 forward or -1 backward) per triangle side, sorted
    // by edge: a flat array sorts in parallel, where a map of every edge of
    // the mesh was the repair's largest cost on a CT scan.
    let mut sides: Vec<(u64, i32)> = triangles
        .par_iter()
        .flat_map_iter(|t| {
            (0..3).map(move |k| {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                (packed_edge_key(a, b), if a < b { 1 } else { -1 })
            })
        })
        .collect();
    sides.par_sort_unstable_by_key(|s| s.0);
    sides
        .chunk_by(|x, y| x.0 == y.0)
        .filter(|run| {
            let dir: i32 = run.iter().map(|s| s.1).sum();
            run.len() > 2 || (run.len() == 2 && dir != 0)
        })
        .map(|run| ((run[0].0 >> 32) as u32, run[0].0 as u32))
        .collect()
}

/// The pinched edges and singular vertices of the whole mesh, in order.
fn pinches(triangles: &[[u32; 3]]) -> (Vec<(u32, u32)>, Vec<u32>) {
    let mut vertices: Vec<u32> = singular_vertices(triangles).into_iter().collect();
    vertices.sort_unstable();
    (pinched_edges(triangles), vertices)
}

/// How many pinched edges and singular vertices touch a vertex of `at`.
fn count(triangles: &[[u32; 3]], at: &HashSet<u32>) -> usize {
    let edges = pinched_edges(triangles)
        .into_iter()
        .filter(|(a, b)| at.contains(a) || at.contains(b))
        .count();
    let vertices = singular_vertices(triangles)
        .into_iter()
        .filter(|v| at.contains(v))
        .count();
    edges + vertices
}

/// The quadrilaterals with a corner mapped to each output vertex.
struct Incidence {
    quads_at: HashMap<u32, Vec<u32>>,
}

impl Incidence {
    fn new(quads: &[[u32; 4]], vertex_map: &[u32]) -> Self {
        let mut quads_at: HashMap<u32, Vec<u32>> = HashMap::default();
        for (q, corners) in quads.iter().enumerate() {
            for &v in corners {
                let list = quads_at.entry(vertex_map[v as usize]).or_default();
                if list.last() != Some(&(q as u32)) {
                    list.push(q as u32);
                }
            }
        }
        Self { quads_at }
    }

    /// The quadrilaterals around any of `reps`, sorted, once each.
    fn around(&self, reps: &HashSet<u32>) -> Vec<u32> {
        let mut qs: Vec<u32> = reps
            .iter()
            .filter_map(|r| self.quads_at.get(r))
            .flatten()
            .copied()
            .collect();
        qs.sort_unstable();
        qs.dedup();
        qs
    }

    /// Records that dual vertex `v` (a corner of `quads_of_v`) moved from
    /// output vertex `from` to `to`.
    fn moved(
        &mut self,
        quads: &[[u32; 4]],
        vertex_map: &[u32],
        quads_of_v: &[u32],
        from: u32,
        to: u32,
    ) {
        for &q in quads_of_v {
            let still = quads[q as usize]
                .iter()
                .any(|&x| vertex_map[x as usize] == from);
            if !still {
                if let Some(list) = self.quads_at.get_mut(&from) {
                    list.retain(|&x| x != q);
                }
            }
            let list = self.quads_at.entry(to).or_default();
            if let Err(at) = list.binary_search(&q) {
                list.insert(at, q);
            }
        }
    }
}

/// The triangles of quadrilaterals `qs` under `vertex_map`, opposite pairs
/// removed, as the whole mesh would have them.
fn local_triangles(
    quads: &[[u32; 4]],
    qs: &[u32],
    vertex_map: &[u32],
    positions: &[[f64; 3]],
    reverse: bool,
) -> Vec<[u32; 3]> {
    let local: Vec<[u32; 4]> = qs.iter().map(|&q| quads[q as usize]).collect();
    let mut t = collapse_quads(&local, vertex_map, positions, reverse);
    remove_opposite_pairs(&mut t);
    t
}

/// Repairs the pinches of `triangles` (the collapse of `quads` through
/// `vertex_map`, opposite pairs and pockets removed) by changing
/// `vertex_map`; returns how many dual vertices changed their target.
/// `triangles` is made again from the new map when anything changed.
pub fn heal_pinches(
    quads: &[[u32; 4]],
    vertex_map: &mut [u32],
    positions: &[[f64; 3]],
    triangles: &mut Vec<[u32; 3]>,
    reverse: bool,
) -> usize {
    heal_pinches_from(quads, vertex_map, positions, triangles, reverse, None)
}

/// [`heal_pinches`], given the [`Topology`] of `triangles` when it is known.
pub(crate) fn heal_pinches_from(
    quads: &[[u32; 4]],
    vertex_map: &mut [u32],
    positions: &[[f64; 3]],
    triangles: &mut Vec<[u32; 3]>,
    reverse: bool,
    topology: Option<&Topology>,
) -> usize {
    let (mut edges, mut vertices) = match topology {
        Some(t) => (t.pinched_edges(triangles), t.singular_vertices()),
        None => pinches(triangles),
    };
    if edges.is_empty() && vertices.is_empty() {
        return 0;
    }
    // Quadrilaterals per dual vertex, for the incidence updates.
    let mut quads_of: HashMap<u32, Vec<u32>> = HashMap::default();
    let mut incidence = Incidence::new(quads, vertex_map);
    let mut changed = 0;
    for _ in 0..MAX_PASSES {
        let mut members: HashMap<u32, Vec<u32>> = HashMap::default();
        for (v, &m) in vertex_map.iter().enumerate() {
            if m != v as u32 {
                members.entry(m).or_default().push(v as u32);
            }
        }
        let mut repaired = 0;
        let sites: Vec<(Vec<u32>, Vec<Change>)> = edges
            .iter()
            .map(|&(a, b)| {
                (
                    vec![a, b],
                    edge_candidates(quads, &incidence, vertex_map, &members, a, b),
                )
            })
            .chain(vertices.iter().map(|&r| {
                (
                    vec![r],
                    vertex_candidates(
                        quads, &incidence, vertex_map, &members, positions, reverse, r,
                    ),
                )
            }))
            .collect();
        for (site, candidates) in sites {
            for change in candidates {
                // The output vertices whose triangles the change can touch.
                let mut reps: HashSet<u32> = site.iter().copied().collect();
                for &(v, to) in &change {
                    reps.insert(vertex_map[v as usize]);
                    reps.insert(to);
                    reps.insert(v);
                }
                let qs = incidence.around(&reps);
                let before = count(
                    &local_triangles(quads, &qs, vertex_map, positions, reverse),
                    &reps,
                );
                if before == 0 {
                    break; // an earlier repair fixed this site too
                }
                // Tried in place and put back unless kept.
                let old: Vec<u32> = change
                    .iter()
                    .map(|&(v, _)| vertex_map[v as usize])
                    .collect();
                for &(v, to) in &change {
                    vertex_map[v as usize] = to;
                }
                let after = count(
                    &local_triangles(quads, &qs, vertex_map, positions, reverse),
                    &reps,
                );
                if after < before {
                    for (&(v, to), &from) in change.iter().zip(&old) {
                        let qv = quads_of.entry(v).or_insert_with(|| {
                            qs.iter()
                                .copied()
                                .filter(|&q| quads[q as usize].contains(&v))
                                .collect()
                        });
                        incidence.moved(quads, vertex_map, qv, from, to);
                    }
                    changed += change.len();
                    repaired += 1;
                    break;
                }
                for (&(v, _), &from) in change.iter().zip(&old) {
                    vertex_map[v as usize] = from;
                }
            }
        }
        if repaired == 0 {
            break;
        }
        let mut t = collapse_quads(quads, vertex_map, positions, reverse);
        remove_opposite_pairs(&mut t);
        remove_pockets(&mut t, positions);
        *triangles = t;
        (edges, vertices) = pinches(triangles);
        if edges.is_empty() && vertices.is_empty() {
            break;
        }
    }
    if !(edges.is_empty() && vertices.is_empty()) {
        changed += unmerge_around(
            quads, vertex_map, positions, triangles, reverse, &edges, &vertices,
        );
    }
    changed
}

/// The last resort where the passes leave pinches (where every small
/// change makes a pinch beside the one it removes, as on walls thinner
/// than a cube): every member of the output vertices within a reach of the
/// remaining pinches is unmerged, and the reach doubles until no pinch is
/// left. With nothing merged the surface is the one Manifold Dual Marching
/// Cubes makes (section 10), which has no pinch; a pinch that remains with
/// nothing merged in its component is left as it is.
/// Returns how many dual vertices changed their target.
fn unmerge_around(
    quads: &[[u32; 4]],
    vertex_map: &mut [u32],
    positions: &[[f64; 3]],
    triangles: &mut Vec<[u32; 3]>,
    reverse: bool,
    edges: &[(u32, u32)],
    vertices: &[u32],
) -> usize {
    let mut site: Vec<u32> = edges
        .iter()
        .flat_map(|&(a, b)| [a, b])
        .chain(vertices.iter().copied())
        .collect();
    let mut changed = 0;
    let mut reach = 1;
    loop {
        // The region grows ring by ring; once a ring adds nothing it holds
        // the whole of the sites' components.
        let mut region: HashSet<u32> = site.iter().copied().collect();
        let mut saturated = false;
        for _ in 0..reach {
            let ring: Vec<u32> = triangles
                .iter()
                .filter(|t| t.iter().any(|v| region.contains(v)))
                .flatten()
                .copied()
                .filter(|v| !region.contains(v))
                .collect();
            if ring.is_empty() {
                saturated = true;
                break;
            }
            region.extend(ring);
        }
        let mut moved = 0;
        for (v, m) in vertex_map.iter_mut().enumerate() {
            if *m != v as u32 && region.contains(m) {
                *m = v as u32;
                moved += 1;
            }
        }
        changed += moved;
        if moved > 0 {
            let mut t = collapse_quads(quads, vertex_map, positions, reverse);
            remove_opposite_pairs(&mut t);
            remove_pockets(&mut t, positions);
            *triangles = t;
        }
        let (e, v) = pinches(triangles);
        let merged = vertex_map.iter().enumerate().any(|(v, &m)| m != v as u32);
        // Each round either unmerges something or widens the reach until
        // the region stops growing, so the loop ends; a pinch left with
        // nothing merged in its component is not one unmerging can undo.
        if (e.is_empty() && v.is_empty()) || !merged || (moved == 0 && saturated) {
            return changed;
        }
        site = e.iter().flat_map(|&(a, b)| [a, b]).chain(v).collect();
        reach *= 2;
    }
}

/// Changes of the collapse map to try at pinched edge (a, b), each a list of
/// (dual vertex, new target), in a fixed order: an unmerged end joining the
/// other, then the members of both ends in quadrilaterals on the edge
/// unmerged.
fn edge_candidates(
    quads: &[[u32; 4]],
    incidence: &Incidence,
    vertex_map: &[u32],
    members: &HashMap<u32, Vec<u32>>,
    a: u32,
    b: u32,
) -> Vec<Change> {
    let alone = |x: u32| vertex_map[x as usize] == x && !members.contains_key(&x);
    let mut out: Vec<Change> = Vec::new();
    for (x, y) in [(a, b), (b, a)] {
        if alone(x) {
            out.push(vec![(x, y)]);
        }
    }
    // Members of either end, of a alone and of b alone, in quadrilaterals on
    // the edge; then every member of a, of b.
    let (mut of_a, mut of_b) = (Vec::new(), Vec::new());
    for q in incidence.around(&HashSet::from_iter([a])) {
        let q = quads[q as usize];
        let m = q.map(|v| vertex_map[v as usize]);
        let on_edge = (0..4).any(|i| {
            let (p, r) = (m[i], m[(i + 1) % 4]);
            (p == a && r == b) || (p == b && r == a)
        });
        if on_edge {
            for (i, &v) in q.iter().enumerate() {
                if v != m[i] {
                    if m[i] == a {
                        of_a.push(v);
                    } else if m[i] == b {
                        of_b.push(v);
                    }
                }
            }
        }
    }
    push_unmerge(&mut out, of_a.iter().chain(&of_b).copied().collect());
    push_unmerge(&mut out, of_a);
    push_unmerge(&mut out, of_b);
    for x in [a, b] {
        push_unmerge(&mut out, members.get(&x).cloned().unwrap_or_default());
    }
    push_unmerge(
        &mut out,
        star_members(quads, incidence, vertex_map, members, &[a, b]),
    );
    out
}

/// The last resort at a pinch: every member of every output vertex of the
/// quadrilaterals around it unmerged (the surface there as Manifold Dual
/// Marching Cubes makes it).
fn star_members(
    quads: &[[u32; 4]],
    incidence: &Incidence,
    vertex_map: &[u32],
    members: &HashMap<u32, Vec<u32>>,
    site: &[u32],
) -> Vec<u32> {
    let mut reps: Vec<u32> = incidence
        .around(&site.iter().copied().collect())
        .iter()
        .flat_map(|&q| quads[q as usize].map(|v| vertex_map[v as usize]))
        .collect();
    reps.sort_unstable();
    reps.dedup();
    reps.iter()
        .filter_map(|r| members.get(r))
        .flatten()
        .copied()
        .collect()
}

/// Changes to try at singular vertex `r`: per fan, smallest first, the
/// members of `r` in that fan's quadrilaterals unmerged; then every member.
fn vertex_candidates(
    quads: &[[u32; 4]],
    incidence: &Incidence,
    vertex_map: &[u32],
    members: &HashMap<u32, Vec<u32>>,
    positions: &[[f64; 3]],
    reverse: bool,
    r: u32,
) -> Vec<Change> {
    let qs = incidence.around(&HashSet::from_iter([r]));
    let local = local_triangles(quads, &qs, vertex_map, positions, reverse);
    let mut out = Vec::new();
    for fan in fans_smallest_first(&local, r) {
        let mut unmerge: Vec<u32> = Vec::new();
        for &q in &qs {
            let q = quads[q as usize];
            let m = q.map(|v| vertex_map[v as usize]);
            if m.contains(&r) && m.iter().any(|x| fan.contains(x)) {
                for (i, &v) in q.iter().enumerate() {
                    if m[i] == r && v != r {
                        unmerge.push(v);
                    }
                }
            }
        }
        push_unmerge(&mut out, unmerge);
    }
    push_unmerge(&mut out, members.get(&r).cloned().unwrap_or_default());
    push_unmerge(
        &mut out,
        star_members(quads, incidence, vertex_map, members, &[r]),
    );
    out
}

fn push_unmerge(out: &mut Vec<Change>, mut unmerge: Vec<u32>) {
    unmerge.sort_unstable();
    unmerge.dedup();
    if !unmerge.is_empty() {
        out.push(unmerge.iter().map(|&v| (v, v)).collect());
    }
}

/// The link vertices of each fan of `r`, fewest triangles first (ties in
/// order of first triangle).
fn fans_smallest_first(triangles: &[[u32; 3]], r: u32) -> Vec<HashSet<u32>> {
    let link: Vec<[u32; 2]> = triangles
        .iter()
        .filter_map(|t| {
            let k = t.iter().position(|&x| x == r)?;
            Some([t[(k + 1) % 3], t[(k + 2) % 3]])
        })
        .collect();
    let mut fan_of = vec![usize::MAX; link.len()];
    let mut fans: Vec<Vec<usize>> = Vec::new();
    for start in 0..link.len() {
        if fan_of[start] != usize::MAX {
            continue;
        }
        let id = fans.len();
        let mut stack = vec![start];
        fan_of[start] = id;
        let mut fan = Vec::new();
        while let Some(i) = stack.pop() {
            fan.push(i);
            for j in 0..link.len() {
                if fan_of[j] == usize::MAX && link[j].iter().any(|x| link[i].contains(x)) {
                    fan_of[j] = id;
                    stack.push(j);
                }
            }
        }
        fans.push(fan);
    }
    fans.sort_by_key(|f| f.len());
    fans.iter()
        .map(|fan| fan.iter().flat_map(|&i| link[i]).collect())
        .collect()
}
