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
//! Every candidate is checked on the whole collapsed mesh (pinches anywhere
//! must not increase) and kept only when the pinches fall in number; the
//! pass runs only when there is a pinch, and in a fixed order.

use crate::collapse::remove_opposite_pairs;
use crate::lost_corners::collapse_quads;
use crate::pockets::{remove_pockets, singular_vertices};
use std::collections::{HashMap, HashSet};

/// Rounds of repair; each round fixes at least one pinch or stops.
const MAX_ROUNDS: usize = 16;

/// The non-manifold edges (not exactly one triangle each way) and vertices
/// (more than one fan) of a triangle set.
fn pinches(triangles: &[[u32; 3]], num_vertices: usize) -> (Vec<(u32, u32)>, Vec<u32>) {
    let mut directed: HashMap<(u32, u32), i32> = HashMap::with_capacity(triangles.len() * 3);
    let mut count: HashMap<(u32, u32), u32> = HashMap::with_capacity(triangles.len() * 3);
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            let key = (a.min(b), a.max(b));
            *directed.entry(key).or_default() += if a < b { 1 } else { -1 };
            *count.entry(key).or_default() += 1;
        }
    }
    let mut edges: Vec<(u32, u32)> = count
        .iter()
        .filter(|(k, &c)| c != 2 || directed[k] != 0)
        .map(|(k, _)| *k)
        .collect();
    edges.sort_unstable();
    let mut vertices: Vec<u32> = singular_vertices(triangles, num_vertices)
        .into_iter()
        .collect();
    vertices.sort_unstable();
    (edges, vertices)
}

/// The collapsed mesh of `vertex_map`, with its opposite pairs and pockets
/// removed, as [`crate::extract`] makes it.
fn collapsed(
    quads: &[[u32; 4]],
    vertex_map: &[u32],
    positions: &[[f64; 3]],
    reverse: bool,
) -> Vec<[u32; 3]> {
    let mut t = collapse_quads(quads, vertex_map, positions, reverse);
    remove_opposite_pairs(&mut t);
    remove_pockets(&mut t, positions);
    t
}

/// Repairs the pinches of `triangles` (the collapse of `quads` through
/// `vertex_map`) by changing `vertex_map`; returns how many dual vertices
/// changed their target. `triangles` is replaced when anything changed.
pub fn heal_pinches(
    quads: &[[u32; 4]],
    vertex_map: &mut [u32],
    positions: &[[f64; 3]],
    triangles: &mut Vec<[u32; 3]>,
    reverse: bool,
) -> usize {
    let n = positions.len();
    let (mut edges, mut vertices) = pinches(triangles, n);
    let mut changed = 0;
    for _ in 0..MAX_ROUNDS {
        let before = edges.len() + vertices.len();
        if before == 0 {
            break;
        }
        // Which dual vertices map to each output vertex.
        let mut members: HashMap<u32, Vec<u32>> = HashMap::new();
        for (v, &m) in vertex_map.iter().enumerate() {
            if m != v as u32 {
                members.entry(m).or_default().push(v as u32);
            }
        }
        let candidates = candidates(quads, vertex_map, &members, triangles, &edges, &vertices);
        let mut improved = false;
        for change in candidates {
            let mut trial = vertex_map.to_vec();
            for &(v, target) in &change {
                trial[v as usize] = target;
            }
            let tris = collapsed(quads, &trial, positions, reverse);
            let (e, vs) = pinches(&tris, n);
            if e.len() + vs.len() < before {
                vertex_map.copy_from_slice(&trial);
                *triangles = tris;
                (edges, vertices) = (e, vs);
                changed += change.len();
                improved = true;
                break;
            }
        }
        if !improved {
            break;
        }
    }
    changed
}

/// Changes of the collapse map to try, each a list of (dual vertex, new
/// target), in a fixed order: per pinched edge, its unmerged end joining the
/// other, then the members of the edge's ends in quadrilaterals on the edge
/// unmerged; per pinched vertex, the members in the quadrilaterals of every
/// fan but the largest unmerged.
fn candidates(
    quads: &[[u32; 4]],
    vertex_map: &[u32],
    members: &HashMap<u32, Vec<u32>>,
    triangles: &[[u32; 3]],
    edges: &[(u32, u32)],
    vertices: &[u32],
) -> Vec<Vec<(u32, u32)>> {
    let alone = |x: u32| vertex_map[x as usize] == x && !members.contains_key(&x);
    let mut out: Vec<Vec<(u32, u32)>> = Vec::new();
    // The quadrilaterals whose collapsed cycle passes through an edge or
    // vertex, with the corners that map to it.
    let mapped = |q: &[u32; 4]| q.map(|v| vertex_map[v as usize]);
    for &(a, b) in edges {
        for (x, y) in [(a, b), (b, a)] {
            if alone(x) {
                out.push(vec![(x, y)]);
            }
        }
        let mut unmerge: Vec<u32> = Vec::new();
        for q in quads {
            let m = mapped(q);
            let on_edge = (0..4).any(|i| {
                let (p, r) = (m[i], m[(i + 1) % 4]);
                (p == a && r == b) || (p == b && r == a)
            });
            if on_edge {
                for (i, &v) in q.iter().enumerate() {
                    if (m[i] == a || m[i] == b) && v != m[i] {
                        unmerge.push(v);
                    }
                }
            }
        }
        push_unmerge(&mut out, unmerge);
    }
    for &r in vertices {
        for fan in smaller_fans(triangles, r) {
            let mut unmerge: Vec<u32> = Vec::new();
            for q in quads {
                let m = mapped(q);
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
    }
    out
}

fn push_unmerge(out: &mut Vec<Vec<(u32, u32)>>, mut unmerge: Vec<u32>) {
    unmerge.sort_unstable();
    unmerge.dedup();
    if !unmerge.is_empty() {
        out.push(unmerge.iter().map(|&v| (v, v)).collect());
    }
}

/// The link vertices of every fan of `r` but the one with most triangles
/// (the first of those on ties).
fn smaller_fans(triangles: &[[u32; 3]], r: u32) -> Vec<HashSet<u32>> {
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
    let largest = (0..fans.len())
        .max_by_key(|&f| (fans[f].len(), std::cmp::Reverse(f)))
        .unwrap_or(0);
    fans.iter()
        .enumerate()
        .filter(|&(f, _)| f != largest)
        .map(|(_, fan)| fan.iter().flat_map(|&i| link[i]).collect())
        .collect()
}
