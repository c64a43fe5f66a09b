//! Folds left after the other repairs, and triangles standing across a sharp
//! line: removed by collapsing one of their vertices into a neighbour.
//!
//! Merging (section 8) can map the four cubes of a quadrilateral onto three
//! vertices of a sharp chain and a face vertex next to it, in an order that
//! puts the triangle on the wrong side of the chain. Two shapes came out of
//! the anisotropic TwoCubes volumes with computed gradients:
//! - a tent: a face vertex whose three triangles cover the triangle of three
//!   consecutive chain vertices twice, once each way round;
//! - a face vertex whose fan wraps around the end of a chain edge, so that
//!   one of its triangles lies over the face turned upside down.
//!
//! An edge flip ([`crate::flip`]) cannot undo either: in the tent the new
//! edge already exists, and in the wrapped fan the folded pair has no
//! orientation to keep. Collapsing a vertex can: the tent's middle chain
//! vertex into the next one leaves the tent's face vertex with two opposite
//! triangles, which cancel; the wrapped face vertex into the chain end puts
//! its triangles back on the face.
//!
//! The second kind turns up beside corners of the same volumes. Every face
//! that meets a sharp edge contains the edge's line, so the normal of a
//! triangle with an edge vertex is perpendicular to that vertex's line
//! (section 6.1's sharp line, the null direction of its gradient planes) up
//! to the error of the planes. A triangle that joins one chain to a vertex
//! of a face beyond the corner stands across the face between them: its
//! normal runs within [`ACROSS_LINE_DEG`] of one of its edge vertices'
//! lines, 50 to 90 degrees off the surface, and no fold or sliver test sees
//! it. On the seven anisotropic TwoCubes volumes (reliable gradients, k =
//! 7) whose meshes still had triangles over 30 degrees from the ideal
//! surface, the test marked one or two triangles on six of them, all of
//! them among those over 30 degrees. Edge flips alone (tried first) fixed
//! none: every flip of their edges left a triangle across a line.
//!
//! A collapse is taken only when it lowers the number of folded edges around
//! it without adding triangles across a line, or lowers the number across a
//! line without adding folded edges; it must also leave every vertex around
//! it with one closed fan of triangles, turn no surviving triangle over,
//! make no sliver, and put no more vertices out of place in the sharp-edge
//! graph ([`crate::crease_repair`]). A corner
//! vertex never moves, and an edge vertex only into another feature vertex,
//! so the chains keep their ends. The tentative collapse is the one
//! [`crate::crease_repair`] uses for face vertices off their face; here the
//! folded edges come first in the judgement, any vertex but a corner may
//! go, and a moved triangle may cancel with its opposite. Candidates are
//! tried in a fixed order (the defective triangles by id, then their vertices
//! and neighbours by id), so the result does not depend on the number of
//! threads.

use crate::crease_repair::{Collapser, Tentative, GONE};
use crate::flip::{cos_between, spoils_triangle};
use crate::mesh::FeatureKind;
use crate::vec3::triangle_normal as normal;
use rustc_hash::FxHashSet as HashSet;

/// Passes over the folded triangles; each looks at those the previous one
/// left.
const MAX_PASSES: usize = 4;

/// Collapse vertices of folded triangles and of triangles across a line into
/// a neighbour where that removes the defect (module docs). `lines`: per
/// vertex, the world direction of its sharp line (None, or a shorter slice,
/// for none); `cos_fold`: two triangles whose normals have a smaller cosine
/// are folded; `cos_sharp`: the sharp-edge limit of the degree test;
/// `cos_min_angle`: the sliver limit. Returns how many vertices were
/// collapsed.
pub fn unfold(
    triangles: &mut Vec<[u32; 3]>,
    positions: &[[f64; 3]],
    kinds: &[FeatureKind],
    lines: &[Option<[f64; 3]>],
    cos_fold: f64,
    cos_sharp: f64,
    cos_min_angle: f64,
) -> usize {
    let across = Across::new(lines);
    // The first pass's defective triangles, found without the collapser's
    // per-vertex lists: a mesh with none is left as it is at once.
    let first = defective_at_start(triangles, positions, &across, cos_fold);
    if first.is_empty() {
        return 0;
    }
    let mut first = Some(first);
    let mut m = Collapser::new(std::mem::take(triangles), positions, kinds, cos_sharp);
    let defective = |m: &Collapser, t: u32| is_folded(m, t, cos_fold) || across.live(m, t);
    let mut collapsed = 0;
    for _ in 0..MAX_PASSES {
        // Read-only over the mesh, so in parallel; collected in id order.
        let folded: Vec<u32> = first.take().unwrap_or_else(|| {
            use rayon::prelude::*;
            let m = &m;
            (0..m.triangles.len() as u32)
                .into_par_iter()
                .filter(|&t| defective(m, t))
                .collect()
        });
        let before = collapsed;
        for t in folded {
            if !defective(&m, t) {
                continue;
            }
            let mut from = m.triangles[t as usize];
            from.sort_unstable();
            let mut best: Option<((usize, usize), Tentative)> = None;
            for s in from {
                // What the collapses of s are judged against, the same for
                // each neighbour: computed at the first that may collapse.
                let mut before: Option<Option<Before>> = None;
                for n in m.neighbours(s) {
                    if !may_collapse(kinds[s as usize], kinds[n as usize]) {
                        continue;
                    }
                    let Some(tent) = tentative(&m, s, n, cos_min_angle) else {
                        continue;
                    };
                    let Some(b) = before
                        .get_or_insert_with(|| Before::new(&m, s, cos_fold, &across))
                        .as_ref()
                    else {
                        continue;
                    };
                    let Some(score) = judge(&m, &tent, b, cos_fold, &across) else {
                        continue;
                    };
                    if best.as_ref().is_none_or(|(b, _)| score < *b) {
                        best = Some((score, tent));
                    }
                }
            }
            if let Some((_, tent)) = best {
                m.apply(&tent);
                collapsed += 1;
            }
        }
        if collapsed == before {
            break;
        }
    }
    *triangles = m.into_triangles();
    collapsed
}

/// True when normal `n` of triangle `tri` is within the angle of cosine
/// `cos` of the line of one of its vertices (either way along it).
fn is_across(n: [f64; 3], tri: [u32; 3], lines: &[Option<[f64; 3]>], cos: f64) -> bool {
    tri.iter().any(|&v| {
        lines
            .get(v as usize)
            .copied()
            .flatten()
            .is_some_and(|d| cos_between(n, d).is_some_and(|c| c.abs() > cos))
    })
}

/// A corner stays; an edge vertex joins another feature vertex only.
fn may_collapse(from: FeatureKind, into: FeatureKind) -> bool {
    match from {
        FeatureKind::Smooth => true,
        FeatureKind::Edge => into != FeatureKind::Smooth,
        FeatureKind::Corner => false,
    }
}

/// The triangles of a mesh none of whose triangles is gone that the first
/// pass of [`unfold`] takes as defective ([`is_folded`] or across a line),
/// in id order: the same tests on each triangle's normal and the stars of
/// its corners, computed once per triangle and per vertex, in parallel.
fn defective_at_start(
    triangles: &[[u32; 3]],
    positions: &[[f64; 3]],
    across: &Across,
    cos_fold: f64,
) -> Vec<u32> {
    use rayon::prelude::*;
    let p = |v: u32| positions[v as usize];
    let normals: Vec<[f64; 3]> = triangles
        .par_iter()
        .map(|t| normal(p(t[0]), p(t[1]), p(t[2])))
        .collect();
    let (start, stars) = crate::pockets::vertex_stars(triangles);
    let star = |v: u32| &stars[start[v as usize] as usize..start[v as usize + 1] as usize];
    (0..triangles.len() as u32)
        .into_par_iter()
        .filter(|&t| {
            let (tri, n) = (triangles[t as usize], normals[t as usize]);
            let corners = |u: u32| triangles[u as usize];
            let normal_of = |u: u32| normals[u as usize];
            turned_neighbour(t, tri, n, star, corners, normal_of, cos_fold)
                || is_across(n, tri, across.lines, across.cos)
        })
        .collect()
}

/// True when live triangle `t` has a neighbour across one of its edges (the
/// triangle with that edge the other way round) turned against it.
fn is_folded(m: &Collapser, t: u32, cos_fold: f64) -> bool {
    let tri = m.triangles[t as usize];
    if tri == GONE {
        return false;
    }
    let star = |v: u32| &m.around[v as usize][..];
    let corners = |u: u32| m.triangles[u as usize];
    let normal_of = |u: u32| m.normal(m.triangles[u as usize]);
    turned_neighbour(t, tri, m.normal(tri), star, corners, normal_of, cos_fold)
}

/// The test of [`is_folded`] for triangle `t` (corners `tri`, normal `n`),
/// given the triangles around each vertex and each triangle's corners and
/// normal (asked for only once the corners hold the edge): some triangle
/// holding an edge of `t` the other way round has a normal whose cosine
/// with `n` is under `cos_fold`.
fn turned_neighbour<'s>(
    t: u32,
    tri: [u32; 3],
    n: [f64; 3],
    star: impl Fn(u32) -> &'s [u32],
    corners: impl Fn(u32) -> [u32; 3],
    normal_of: impl Fn(u32) -> [f64; 3],
    cos_fold: f64,
) -> bool {
    (0..3).any(|k| {
        let (a, b) = (tri[k], tri[(k + 1) % 3]);
        star(b).iter().any(|&u| {
            let other = corners(u);
            u != t
                && (0..3).any(|j| other[j] == b && other[(j + 1) % 3] == a)
                && cos_between(n, normal_of(u)).is_some_and(|c| c < cos_fold)
        })
    })
}

/// The corners of `t` rotated so the smallest id comes first: two triangles
/// on the same vertices are the same or opposite exactly when these are
/// equal or reversed.
fn canonical(t: [u32; 3]) -> [u32; 3] {
    let k = (0..3).min_by_key(|&k| t[k]).expect("three corners");
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

/// The collapse of `s` into `n`: s's triangles with n vanish, the others
/// take n in place of s, and a moved triangle that meets its opposite among
/// n's triangles cancels with it. None when a moved triangle would double
/// one of n's, or turn over or become a sliver.
fn tentative(m: &Collapser, s: u32, n: u32, cos_min_angle: f64) -> Option<Tentative> {
    // n's triangles after the collapse, before any cancels: (id, corners).
    let mut at_n: Vec<(u32, [u32; 3])> = Vec::new();
    let mut changed: Vec<(u32, [u32; 3])> = Vec::new();
    for &t in &m.around[s as usize] {
        let tri = m.triangles[t as usize];
        if tri.contains(&n) {
            changed.push((t, GONE));
        } else {
            let moved = tri.map(|x| if x == s { n } else { x });
            changed.push((t, moved));
            at_n.push((t, moved));
        }
    }
    at_n.extend(
        m.around[n as usize]
            .iter()
            .filter(|&&t| !m.triangles[t as usize].contains(&s))
            .map(|&t| (t, m.triangles[t as usize])),
    );
    let mut gone: HashSet<u32> = HashSet::default();
    let corners = |t: [u32; 3]| t.map(|v| m.position(v));
    for &(t, moved) in changed.iter().filter(|c| c.1 != GONE) {
        if gone.contains(&t) {
            continue;
        }
        let key = canonical(moved);
        let reversed = [key[0], key[2], key[1]];
        let twin = at_n.iter().find(|&&(u, other)| {
            u != t && !gone.contains(&u) && {
                let c = canonical(other);
                c == key || c == reversed
            }
        });
        match twin {
            Some(&(_, other)) if canonical(other) == key => return None,
            Some(&(u, _)) => {
                gone.insert(t);
                gone.insert(u);
            }
            None => {
                let old = m.triangles[t as usize];
                if spoils_triangle(corners(old), corners(moved), cos_min_angle) {
                    return None;
                }
            }
        }
    }
    for c in &mut changed {
        if gone.remove(&c.0) {
            c.1 = GONE;
        }
    }
    // What is left cancelled one of n's own triangles.
    changed.extend(gone.into_iter().map(|u| (u, GONE)));
    changed.sort_unstable();
    Some(Tentative {
        from: s,
        into: n,
        changed,
    })
}

/// Folded edges and vertices out of place among `vertices` (with `tent`
/// applied when given); None when a star there is not one closed fan, or
/// when either count goes past its limit in `limits` (the counting stops
/// there).
fn count_defects(
    m: &Collapser,
    vertices: &[u32],
    tent: Option<&Tentative>,
    cos_fold: f64,
    limits: (usize, usize),
) -> Option<(usize, usize)> {
    let mut folds: HashSet<(u32, u32)> = HashSet::default();
    let mut out = 0;
    for &v in vertices {
        let (edges, manifold) = m.edges(v, tent);
        if edges.is_empty() {
            continue;
        }
        if !manifold {
            return None;
        }
        for &(o, pair) in &edges {
            if pair.is_none_or(|(a, b)| cos_between(a, b).is_none_or(|c| c < cos_fold)) {
                folds.insert((v.min(o), v.max(o)));
            }
        }
        out += usize::from(m.irregular(v, m.sharp_degree(&edges)));
        if folds.len() > limits.0 || out > limits.1 {
            return None;
        }
    }
    Some((folds.len(), out))
}

/// The mesh around a vertex `s` before any collapse of it: its ring, and
/// the folded edges, vertices out of place and triangles across a line
/// among the ring and `s`.
struct Before {
    ring: Vec<u32>,
    folds: usize,
    out: usize,
    across: usize,
}

impl Before {
    /// None when a star around `s` is not one closed fan already (such
    /// stars are left alone).
    fn new(m: &Collapser, s: u32, cos_fold: f64, across: &Across) -> Option<Self> {
        let ring = m.neighbours(s);
        let mut with_from = ring.clone();
        with_from.push(s);
        let (folds, out) = count_defects(m, &with_from, None, cos_fold, (usize::MAX, usize::MAX))?;
        let across = across.around(m, &with_from, None);
        Some(Self {
            ring,
            folds,
            out,
            across,
        })
    }
}

/// (folded edges, vertices out of place) around `tent` after it, when it
/// lowers the folded edges, puts no more vertices out of place and leaves
/// every vertex with one closed fan; `before` is the mesh around
/// `tent.from` as it is.
fn judge(
    m: &Collapser,
    tent: &Tentative,
    before: &Before,
    cos_fold: f64,
    across: &Across,
) -> Option<(usize, usize)> {
    // More folded edges or more vertices out of place than before never
    // pass below.
    let limits = (before.folds, before.out);
    let (folds_after, out_after) = count_defects(m, &before.ring, Some(tent), cos_fold, limits)?;
    let across_after = across.around(m, &before.ring, Some(tent));
    let better = (folds_after < before.folds && across_after <= before.across)
        || (folds_after <= before.folds && across_after < before.across);
    (better && out_after <= before.out).then_some((folds_after + across_after, out_after))
}

/// A triangle whose normal is within this angle (degrees) of the line of
/// one of its edge vertices is across that line (module docs). Faces contain
/// the line, so their normals are 90 degrees from it; 60 leaves 30 degrees
/// for the error of computed planes.
pub const ACROSS_LINE_DEG: f64 = 60.0;

/// Which triangles stand across the sharp line of one of their edge
/// vertices.
struct Across<'a> {
    /// Per vertex, the world direction of its line (None: no line).
    lines: &'a [Option<[f64; 3]>],
    cos: f64,
}

impl<'a> Across<'a> {
    fn new(lines: &'a [Option<[f64; 3]>]) -> Self {
        Self {
            lines,
            cos: ACROSS_LINE_DEG.to_radians().cos(),
        }
    }

    fn is(&self, m: &Collapser, tri: [u32; 3]) -> bool {
        is_across(m.normal(tri), tri, self.lines, self.cos)
    }

    fn live(&self, m: &Collapser, t: u32) -> bool {
        let tri = m.triangles[t as usize];
        tri != GONE && self.is(m, tri)
    }

    /// How many distinct triangles around `vertices` are across a line.
    fn around(&self, m: &Collapser, vertices: &[u32], tent: Option<&Tentative>) -> usize {
        let seen: HashSet<[u32; 3]> = vertices
            .iter()
            .flat_map(|&v| m.star(v, tent))
            .filter(|&tri| tri != GONE)
            .map(canonical)
            .collect();
        seen.into_iter().filter(|&t| self.is(m, t)).count()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_meshes::{canonical, cube, edge_triangles};

    fn cosines() -> (f64, f64, f64) {
        (
            150f64.to_radians().cos(),
            40f64.to_radians().cos(),
            5f64.to_radians().cos(),
        )
    }

    #[test]
    fn a_triangle_is_across_a_line_its_normal_is_near() {
        let lines = [Some([1.0, 0.0, 0.0]), None, None];
        let cos = ACROSS_LINE_DEG.to_radians().cos();
        let tilted = |deg: f64| {
            let a = deg.to_radians();
            [a.cos(), a.sin(), 0.0]
        };
        // Either way along the line; a face containing it is never across.
        for (n, across) in [
            ([1.0, 0.0, 0.0], true),
            ([-1.0, 0.0, 0.0], true),
            (tilted(55.0), true),
            (tilted(65.0), false),
            ([0.0, 0.0, 1.0], false),
        ] {
            assert_eq!(is_across(n, [0, 1, 2], &lines, cos), across, "{n:?}");
        }
        // Vertices without a line, or beyond the slice, have none.
        assert!(!is_across([1.0, 0.0, 0.0], [1, 2, 7], &lines, cos));
    }

    #[test]
    fn a_clean_cube_is_left_alone() {
        let (pos, kinds, mut tris) = cube();
        let before = tris.clone();
        let (f, s, a) = cosines();
        assert_eq!(unfold(&mut tris, &pos, &kinds, &[], f, s, a), 0);
        assert_eq!(tris, before);
    }

    /// The tent of the module docs on a cube edge: the edge split at an edge
    /// vertex m, one face keeps the whole edge, and a face vertex p beside
    /// the chain covers the triangle (0, m, 1) once each way round.
    #[test]
    fn a_tent_over_a_chain_is_removed() {
        let (mut pos, mut kinds, mut tris) = cube();
        let clean = canonical(&tris);
        let (t1, _, b, d) = edge_triangles(&tris, 0, 1);
        let m = pos.len() as u32;
        pos.push([0.5, 0.0, 0.0]);
        kinds.push(FeatureKind::Edge);
        // The face holding 0 -> 1 goes through m.
        tris[t1] = [0, m, b];
        tris.push([m, 1, b]);
        // The face holding 1 -> 0 keeps it; p lies on that face.
        let (centre, mid) = (pos[d as usize], pos[m as usize]);
        let p = pos.len() as u32;
        pos.push(std::array::from_fn(|k| mid[k] + 0.2 * (centre[k] - mid[k])));
        kinds.push(FeatureKind::Smooth);
        tris.push([p, 0, 1]);
        tris.push([p, 1, m]);
        tris.push([p, m, 0]);
        let (f, s, a) = cosines();
        assert_eq!(unfold(&mut tris, &pos, &kinds, &[], f, s, a), 1);
        assert_eq!(canonical(&tris), clean);
    }
}
