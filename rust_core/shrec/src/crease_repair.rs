//! Repairs of the sharp-edge graph: edge flips and vertex collapses that
//! take sharp mesh edges off face vertices.
//!
//! A sharp feature of the surface should come out as a chain of mesh edges
//! between selected (edge and corner) vertices: section 8 merges the
//! vertices along the feature into the selected ones, and the triangles on
//! either side of the chain lie on the two faces. A sharp mesh edge (dihedral
//! angle below the SHREC paper's 140 degrees, section 3) at a smooth vertex
//! is then a defect: a quadrilateral diagonal, or a fan of triangles, that
//! cuts across a face next to a feature. It appears where two features come
//! within a cube or two of each other (two edges leaving a corner 44 degrees
//! apart in grid units where the world angle is 90, on 1, 1, 2.5 spacing),
//! so that a face vertex's quadrilaterals reach the other feature: the
//! triangle (face vertex, corner, far edge vertex) then spans two faces, or
//! a face vertex sits inside the triangle of three feature vertices with a
//! fan of three triangles over a face it does not lie on. The positions are
//! right; the connectivity is not.
//!
//! Two local operations repair it, both only when they strictly lower the
//! number of vertices out of place in the sharp-edge graph (an edge vertex
//! without exactly two sharp edges, a smooth vertex with one or more than
//! two, a corner vertex with fewer than three: a 0D feature is where three
//! or more faces meet), and never leaving a fold:
//! - [`flip_spurious_sharp_edges`]: flip a sharp edge when the new edge does
//!   not exist yet and the new pair is neither folded nor turned against the
//!   old pair, ties broken by the number of sharp edges at smooth vertices;
//! - [`collapse_spurious_vertices`]: collapse a smooth vertex with sharp
//!   edges into a neighbour (which keeps its position), when every remaining
//!   edge stays manifold and no triangle turns over.
//!
//! Neither may leave a triangle with an angle under
//! [`CreaseRepairParams::min_angle_deg`], or turned more than
//! [`CreaseRepairParams::max_normal_deviation_deg`] from the tangent plane
//! of one of its face vertices, unless the old triangles already were.
//! Flips with the largest gain go first. Each
//! operation lowers a count, so the sweeps end; vertices and edges are
//! visited in a fixed order, so the result does not depend on the number of
//! threads.
//!
//! Counting corners with fewer than three sharp edges as out of place, and
//! letting a flip leave a 90-degree pair ([`CreaseRepairParams::max_pair_turn_deg`]),
//! took anisotropic TwoCubes seed 1 from 31.3 to 0.0 degrees of angle
//! distance: the third chain of a corner lay across a quadrilateral
//! diagonal, and the flip that restores it leaves the two faces of a
//! concave 90-degree edge, whose normals were a hair over 90 degrees apart;
//! no other volume of the full suite changed.
//!
//! Measured on the full suite with exact gradients (shrec only, against the
//! same code without the repair): anisotropic volumes without degree errors
//! TwoCubes 27 -> 32 of 34, Flange 32 -> 38 of 39, Cone 12 -> 14 of 14,
//! Cannon 13 -> 14 of 15; the largest anisotropic angle distance of Cone
//! 74 -> 24 degrees and of TwoCubes 90 -> 57; the isotropic volumes
//! unchanged. Without the tangent-plane guard, one anisotropic Cone volume
//! went from 17 to 86 degrees; with a 30 degree guard three anisotropic
//! Flange volumes kept 2 to 3 degree errors the repair removes at 60.

use crate::edges::EdgeIndex;
use crate::flip::{apex, cos_between, min_angle_cos, spoils_triangle};
use crate::mesh::FeatureKind;
use crate::vec3::{add, triangle_normal as normal, V3 as V};
use serde::{Deserialize, Serialize};

/// The dihedral angle, in degrees, under which a mesh edge is sharp: the
/// sharp-edge degree test's 140 degrees (section 13.3).
pub const SHARP_DIHEDRAL_DEG: f64 = 140.0;

/// When to repair the sharp-edge graph.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CreaseRepairParams {
    pub enabled: bool,
    /// Dihedral angle (degrees) under which an edge is sharp
    /// ([`SHARP_DIHEDRAL_DEG`]).
    pub sharp_dihedral_deg: f64,
    /// A flip may not leave a triangle with a smaller angle than this
    /// (degrees) unless the old pair already had one.
    pub min_angle_deg: f64,
    /// A repair may not turn a triangle further than this (degrees) from the
    /// tangent plane of one of its face vertices, unless the old triangles
    /// were already further off. Loose on purpose: the planes of face
    /// vertices next to a feature may belong to the other face, and the
    /// guard is there against triangles turned across the surface.
    pub max_normal_deviation_deg: f64,
    /// A flip may not leave its two new triangles with normals further apart
    /// than this (degrees): a fold. 120, the normals of the sharpest
    /// benchmark feature (a 60 degree dihedral); the flip that puts a
    /// 90-degree concave edge of TwoCubes in place at a corner must pass.
    pub max_pair_turn_deg: f64,
    /// Sweeps over the candidate edges; each sweep only looks at edges next to
    /// a flip of the previous one.
    pub max_sweeps: usize,
}

impl Default for CreaseRepairParams {
    fn default() -> Self {
        Self {
            enabled: true,
            sharp_dihedral_deg: SHARP_DIHEDRAL_DEG,
            min_angle_deg: 5.0,
            max_normal_deviation_deg: 60.0,
            max_pair_turn_deg: 120.0,
            max_sweeps: 8,
        }
    }
}

impl CreaseRepairParams {
    /// The cosine under which two triangle normals make a sharp edge.
    pub(crate) fn cos_sharp(&self) -> f64 {
        (180.0 - self.sharp_dihedral_deg).to_radians().cos()
    }
}

/// True when triangles with normals `n` and `m` meet at a sharp edge (a
/// degenerate triangle counts as sharp, as in the degree test).
pub(crate) fn is_sharp(n: V, m: V, cos_sharp: f64) -> bool {
    cos_between(n, m).is_none_or(|c| c < cos_sharp)
}

/// A vertex out of place in the sharp-edge graph: an edge vertex not on one
/// chain, a smooth vertex at the end of one or at a branch, a corner vertex
/// where fewer than three chains meet.
pub(crate) fn out_of_place(kind: FeatureKind, sharp_degree: u32) -> bool {
    match kind {
        FeatureKind::Smooth => sharp_degree != 0 && sharp_degree != 2,
        FeatureKind::Edge => sharp_degree != 2,
        FeatureKind::Corner => sharp_degree < 3,
    }
}

/// The sharp degree of every vertex as the degree test counts it (an edge
/// without one triangle each way counts as sharp), and the sharp edges with
/// one triangle each way, sorted.
pub(crate) fn sharp_graph(
    index: &EdgeIndex,
    triangles: &[[u32; 3]],
    positions: &[V],
    cos_sharp: f64,
) -> (Vec<u32>, Vec<(u32, u32)>) {
    let p = |v: u32| positions[v as usize];
    let tri_normal = |t: u32| {
        let t = triangles[t as usize];
        normal(p(t[0]), p(t[1]), p(t[2]))
    };
    // The sharp edges, each with whether it has one triangle each way, in
    // key order.
    use rayon::prelude::*;
    let sharp: Vec<((u32, u32), bool)> = index
        .initial_edges_par()
        .expect("a fresh index")
        .filter_map(|(e, sides)| {
            let pair = match sides {
                [s, u] if s.forward != u.forward => Some((s.triangle, u.triangle)),
                _ => None,
            };
            pair.is_none_or(|(t, u)| is_sharp(tri_normal(t), tri_normal(u), cos_sharp))
                .then_some((e, pair.is_some()))
        })
        .collect();
    let mut degree = vec![0u32; positions.len()];
    let mut edges = Vec::new();
    for &((x, y), paired) in &sharp {
        degree[x as usize] += 1;
        degree[y as usize] += 1;
        if paired {
            edges.push((x, y));
        }
    }
    (degree, edges)
}

/// The surface normals known at the vertices: how far the triangles stray
/// from the tangent planes of their face vertices.
#[derive(Debug, Clone, Copy)]
pub struct TangentPlanes<'a> {
    /// Per vertex, the unit normal of its tangent plane where it has one
    /// (either sign).
    pub normals: &'a [Option<V>],
    positions: &'a [V],
}

impl<'a> TangentPlanes<'a> {
    pub fn new(normals: &'a [Option<V>], positions: &'a [V]) -> Self {
        Self { normals, positions }
    }

    /// The cosine of the largest angle between triangle `t` and the tangent
    /// plane of one of its vertices (1 when none has a plane, 0 when `t` is
    /// degenerate).
    fn agreement(&self, t: [u32; 3]) -> f64 {
        let p = |v: u32| self.positions[v as usize];
        let n = normal(p(t[0]), p(t[1]), p(t[2]));
        t.iter()
            .filter_map(|&v| self.normals.get(v as usize).copied().flatten())
            .map(|m| cos_between(n, m).map_or(0.0, f64::abs))
            .fold(1.0, f64::min)
    }

    /// True when the new triangles stray no further from the tangent planes
    /// than the old ones or than `cos_limit` allows.
    fn keeps(&self, old: &[[u32; 3]], new: &[[u32; 3]], cos_limit: f64) -> bool {
        let worst = |ts: &[[u32; 3]]| ts.iter().map(|&t| self.agreement(t)).fold(1.0, f64::min);
        worst(new) >= worst(old).min(cos_limit)
    }
}

/// Flip sharp edges of the oriented triangle mesh in place where that puts
/// fewer vertices out of place in the sharp-edge graph (see the module
/// docs); returns how many edges were flipped. `positions` and
/// `kinds` are indexed by the triangles' vertex ids.
pub fn flip_spurious_sharp_edges(
    triangles: &mut [[u32; 3]],
    positions: &[V],
    kinds: &[FeatureKind],
    planes: TangentPlanes,
    params: &CreaseRepairParams,
) -> usize {
    flip_spurious(triangles, positions, kinds, planes, params).0
}

/// The sharp-edge graph of a mesh ([`sharp_graph`]): per vertex its sharp
/// edges, and the sharp edges sorted.
pub(crate) type SharpGraph = (Vec<u32>, Vec<(u32, u32)>);

/// [`flip_spurious_sharp_edges`], also returning the sharp-edge graph it
/// started from when it flipped nothing (the mesh's graph then).
fn flip_spurious(
    triangles: &mut [[u32; 3]],
    positions: &[V],
    kinds: &[FeatureKind],
    planes: TangentPlanes,
    params: &CreaseRepairParams,
) -> (usize, Option<SharpGraph>) {
    if !params.enabled {
        return (0, None);
    }
    let cos_deviation = params.max_normal_deviation_deg.to_radians().cos();
    let cos_sharp = params.cos_sharp();
    let cos_min_angle = params.min_angle_deg.to_radians().cos();
    let cos_pair_turn = params.max_pair_turn_deg.to_radians().cos();
    let mut index = EdgeIndex::new(triangles);
    let p = |v: u32| positions[v as usize];
    let tri_normal = |t: [u32; 3]| normal(p(t[0]), p(t[1]), p(t[2]));
    let sharp = |n: V, m: V| is_sharp(n, m, cos_sharp);
    let irregular = |v: u32, deg: u32| out_of_place(kinds[v as usize], deg);
    let smooth = |v: u32| kinds[v as usize] == FeatureKind::Smooth;
    // A sharp edge between triangles with normals n and m, one end smooth.
    let spurious = |x: u32, y: u32, n: V, m: V| (smooth(x) || smooth(y)) && sharp(n, m);
    // Only a sharp edge is ever flipped, and an edge changes sharpness only
    // when a flip replaces one of its triangles: each level below looks at
    // the edges sharp at the start and those next to (or made by) a flip.
    let (mut degree, initial) = sharp_graph(&index, triangles, positions, cos_sharp);
    let start = (degree.clone(), initial.clone());
    let mut flips = 0;
    let mut ever_touched: Vec<(u32, u32)> = Vec::new();
    // Largest gains first: a flip that puts four vertices in place before
    // one that puts one, so an early small gain does not block a larger one
    // (the last level takes flips that only lower the sharp edges at smooth
    // vertices).
    for need in (0..=4usize).rev() {
        let mut candidates = initial.clone();
        candidates.extend(&ever_touched);
        candidates.sort_unstable();
        candidates.dedup();
        for _ in 0..params.max_sweeps {
            let mut touched: Vec<(u32, u32)> = Vec::new();
            for &(a, c) in &candidates {
                let (Some(t1), Some(t2)) = (index.half(a, c), index.half(c, a)) else {
                    continue;
                };
                if index.count(a, c) != 2 {
                    continue;
                }
                let (tri1, tri2) = (triangles[t1 as usize], triangles[t2 as usize]);
                let (n1, n2) = (tri_normal(tri1), tri_normal(tri2));
                if !sharp(n1, n2) {
                    continue;
                }
                let b = apex(tri1, a, c);
                let d = apex(tri2, a, c);
                if b == d || index.count(b, d) > 0 {
                    continue;
                }
                // Old pair (a, c, b), (c, a, d); new pair (b, a, d), (d, c, b).
                let new1 = [b, a, d];
                let new2 = [d, c, b];
                let (m1, m2) = (tri_normal(new1), tri_normal(new2));
                let old_sum = add(n1, n2);
                let faces_on = |m: V| cos_between(m, old_sum).is_some_and(|x| x > 0.0);
                if !faces_on(m1)
                    || !faces_on(m2)
                    || cos_between(m1, m2).is_none_or(|x| x < cos_pair_turn)
                {
                    continue;
                }
                let old_quality =
                    min_angle_cos(p(a), p(c), p(b)).max(min_angle_cos(p(c), p(a), p(d)));
                let new_quality =
                    min_angle_cos(p(b), p(a), p(d)).max(min_angle_cos(p(d), p(c), p(b)));
                if new_quality > cos_min_angle && new_quality > old_quality {
                    continue;
                }
                if !planes.keeps(&[tri1, tri2], &[new1, new2], cos_deviation) {
                    continue;
                }
                // The four outer edges keep their directed half in the same
                // place; only the triangle holding it (and so its normal) changes.
                let outer = [
                    ((b, a), n1, m1),
                    ((c, b), n1, m2),
                    ((a, d), n2, m1),
                    ((d, c), n2, m2),
                ];
                let mut before = usize::from(spurious(a, c, n1, n2));
                let mut after = usize::from(spurious(b, d, m1, m2));
                // Sharp degrees of a, b, c, d after the flip.
                let mut new_degree = [a, b, c, d].map(|v| degree[v as usize] as i64);
                let slot = |v: u32| {
                    [a, b, c, d]
                        .iter()
                        .position(|&x| x == v)
                        .expect("quad vertex")
                };
                let mut bump = |x: u32, y: u32, by: i64| {
                    new_degree[slot(x)] += by;
                    new_degree[slot(y)] += by;
                };
                bump(a, c, -1);
                if sharp(m1, m2) {
                    bump(b, d, 1);
                }
                let mut blocked = false;
                for ((x, y), old, new) in outer {
                    let Some(across) = index.half(y, x) else {
                        blocked = true;
                        break;
                    };
                    let na = tri_normal(triangles[across as usize]);
                    before += usize::from(spurious(x, y, old, na));
                    after += usize::from(spurious(x, y, new, na));
                    bump(x, y, i64::from(sharp(new, na)) - i64::from(sharp(old, na)));
                }
                if blocked {
                    continue;
                }
                let quad = [a, b, c, d];
                let irregular_before = (0..4)
                    .filter(|&i| irregular(quad[i], degree[quad[i] as usize]))
                    .count();
                let irregular_after = (0..4)
                    .filter(|&i| irregular(quad[i], new_degree[i].max(0) as u32))
                    .count();
                let gain = irregular_before.saturating_sub(irregular_after);
                if irregular_after > irregular_before
                    || gain < need
                    || (gain == 0 && after >= before)
                {
                    continue;
                }
                for i in 0..4 {
                    degree[quad[i] as usize] = new_degree[i].max(0) as u32;
                }
                let outer = index.flip(triangles, (t1, t2), [a, b, c, d]);
                touched.extend(outer);
                ever_touched.extend(outer);
                ever_touched.push((b.min(d), b.max(d)));
                flips += 1;
            }
            if touched.is_empty() {
                break;
            }
            touched.sort_unstable();
            touched.dedup();
            candidates = touched;
        }
    }
    (flips, (flips == 0).then_some(start))
}

/// The whole repair (see the module docs): flips, collapses of the smooth
/// vertices still out of place, and flips again (a collapse can leave a
/// diagonal a flip now straightens). Returns (flips, collapses).
pub fn repair_sharp_graph(
    triangles: &mut Vec<[u32; 3]>,
    positions: &[V],
    kinds: &[FeatureKind],
    planes: TangentPlanes,
    params: &CreaseRepairParams,
) -> (usize, usize) {
    let (flips, collapses, _) =
        repair_sharp_graph_keeping(triangles, positions, kinds, planes, params);
    (flips, collapses)
}

/// [`repair_sharp_graph`], also returning the mesh's sharp-edge graph when
/// it changed nothing, for the corner repairs that follow.
pub(crate) fn repair_sharp_graph_keeping(
    triangles: &mut Vec<[u32; 3]>,
    positions: &[V],
    kinds: &[FeatureKind],
    planes: TangentPlanes,
    params: &CreaseRepairParams,
) -> (usize, usize, Option<SharpGraph>) {
    let (mut flips, graph) = flip_spurious(triangles, positions, kinds, planes, params);
    let degree = graph.as_ref().map(|(degree, _)| &degree[..]);
    let collapses = collapse_spurious_from(triangles, positions, kinds, planes, params, degree);
    if collapses > 0 {
        flips += flip_spurious_sharp_edges(triangles, positions, kinds, planes, params);
    }
    (
        flips,
        collapses,
        graph.filter(|_| flips == 0 && collapses == 0),
    )
}

/// A triangle removed by a collapse.
pub(crate) const GONE: [u32; 3] = [u32::MAX; 3];

/// The triangles around each vertex, and the mesh as it would be after
/// collapsing one vertex into a neighbour (also used by [`crate::folds`]).
pub(crate) struct Collapser<'a> {
    /// The triangles; removed ones are [`GONE`].
    pub triangles: Vec<[u32; 3]>,
    /// Per vertex, the ids of the live triangles around it.
    pub around: Vec<Vec<u32>>,
    positions: &'a [V],
    kinds: &'a [FeatureKind],
    cos_sharp: f64,
}

/// The edges at a vertex: per neighbour, the normals of the triangles on
/// either side when the edge has exactly one each way.
pub(crate) type EdgesAt = Vec<(u32, Option<(V, V)>)>;

/// A tentative collapse of `from` into `into`: the triangles it changes.
pub(crate) struct Tentative {
    pub from: u32,
    pub into: u32,
    /// (triangle, its new corners; [`GONE`] when it vanishes).
    pub changed: Vec<(u32, [u32; 3])>,
}

impl<'a> Collapser<'a> {
    pub fn new(
        triangles: Vec<[u32; 3]>,
        positions: &'a [V],
        kinds: &'a [FeatureKind],
        cos_sharp: f64,
    ) -> Self {
        let mut around = vec![Vec::new(); positions.len()];
        for (t, tri) in triangles.iter().enumerate() {
            for &v in tri {
                around[v as usize].push(t as u32);
            }
        }
        Self {
            triangles,
            around,
            positions,
            kinds,
            cos_sharp,
        }
    }

    pub fn normal(&self, t: [u32; 3]) -> V {
        let p = |v: u32| self.position(v);
        normal(p(t[0]), p(t[1]), p(t[2]))
    }

    /// The live triangles around `v`, with `tent` applied when given.
    pub fn star(&self, v: u32, tent: Option<&Tentative>) -> Vec<[u32; 3]> {
        let live = |t: &[u32; 3]| *t != GONE;
        let Some(tent) = tent else {
            return self.around[v as usize]
                .iter()
                .map(|&id| self.triangles[id as usize])
                .filter(live)
                .collect();
        };
        if v == tent.from {
            return Vec::new();
        }
        let mut ids: Vec<u32> = self.around[v as usize].clone();
        if v == tent.into {
            ids.extend(&self.around[tent.from as usize]);
            ids.sort_unstable();
            ids.dedup();
        }
        ids.into_iter()
            .map(|id| {
                tent.changed
                    .iter()
                    .find(|c| c.0 == id)
                    .map_or(self.triangles[id as usize], |c| c.1)
            })
            .filter(live)
            .collect()
    }

    /// The edges at `v` (with `tent` applied): per neighbour, the normals of
    /// the triangles on either side when the edge has exactly one each way
    /// (None otherwise); and whether v's triangles make one closed fan.
    pub fn edges(&self, v: u32, tent: Option<&Tentative>) -> (EdgesAt, bool) {
        let star = self.star(v, tent);
        let mut others: Vec<u32> = star.iter().flatten().copied().filter(|&x| x != v).collect();
        others.sort_unstable();
        others.dedup();
        let mut manifold = true;
        let edges = others
            .iter()
            .map(|&o| {
                // The first two triangles on edge (v, o) and how many there
                // are, without a list per edge.
                let mut first = [[0u32; 3]; 2];
                let mut count = 0;
                for t in star.iter().filter(|t| t.contains(&o)) {
                    if count < 2 {
                        first[count] = *t;
                    }
                    count += 1;
                }
                let forward = |t: &[u32; 3]| (0..3).any(|k| t[k] == v && t[(k + 1) % 3] == o);
                let ok = count == 2 && forward(&first[0]) != forward(&first[1]);
                manifold &= ok;
                (
                    o,
                    ok.then(|| (self.normal(first[0]), self.normal(first[1]))),
                )
            })
            .collect();
        // With one triangle each way at every edge, each triangle (v, a, b)
        // leads from a to b, and one fan is one cycle through them all: two
        // fans meeting at v (a pinch) make two.
        if manifold && !star.is_empty() {
            let next = |a: u32| {
                star.iter().find_map(|t| {
                    let k = t.iter().position(|&x| x == v).expect("in its star");
                    (t[(k + 1) % 3] == a).then_some(t[(k + 2) % 3])
                })
            };
            let start = others[0];
            let mut cur = start;
            let mut steps = 0;
            while let Some(b) = next(cur) {
                cur = b;
                steps += 1;
                if cur == start || steps > others.len() {
                    break;
                }
            }
            manifold = cur == start && steps == others.len();
        }
        (edges, manifold)
    }

    /// Sharp degree of `v` and whether its triangles make one closed fan
    /// with every edge between exactly two, oppositely oriented.
    pub fn degree(&self, v: u32, tent: Option<&Tentative>) -> (u32, bool) {
        let (edges, manifold) = self.edges(v, tent);
        (self.sharp_degree(&edges), manifold)
    }

    /// How many of the edges ([`Self::edges`]) are sharp, as the degree
    /// test counts them.
    pub fn sharp_degree(&self, edges: &EdgesAt) -> u32 {
        edges
            .iter()
            .filter(|(_, pair)| pair.is_none_or(|(n, m)| is_sharp(n, m, self.cos_sharp)))
            .count() as u32
    }

    pub fn position(&self, v: u32) -> V {
        self.positions[v as usize]
    }

    pub fn irregular(&self, v: u32, deg: u32) -> bool {
        out_of_place(self.kinds[v as usize], deg)
    }

    /// The neighbours of `v`, sorted.
    pub fn neighbours(&self, v: u32) -> Vec<u32> {
        let mut n: Vec<u32> = self
            .star(v, None)
            .iter()
            .flatten()
            .copied()
            .filter(|&x| x != v)
            .collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// Carry out `tent`.
    pub fn apply(&mut self, tent: &Tentative) {
        let n = tent.into;
        for &(id, new) in &tent.changed {
            let old = self.triangles[id as usize];
            self.triangles[id as usize] = new;
            if new == GONE {
                for v in old {
                    self.around[v as usize].retain(|&x| x != id);
                }
            } else {
                self.around[n as usize].push(id);
            }
        }
        self.around[tent.from as usize].clear();
        self.around[n as usize].sort_unstable();
        self.around[n as usize].dedup();
    }

    /// The live triangles.
    pub fn into_triangles(self) -> Vec<[u32; 3]> {
        self.triangles.into_iter().filter(|t| *t != GONE).collect()
    }
}

/// Collapse smooth vertices into a neighbour where that lowers the number of
/// vertices out of place in the sharp-edge graph (see the module docs: a
/// face vertex whose triangles cover a face it does not lie on). The
/// surviving vertex keeps its position. Returns how many vertices went.
pub fn collapse_spurious_vertices(
    triangles: &mut Vec<[u32; 3]>,
    positions: &[V],
    kinds: &[FeatureKind],
    planes: TangentPlanes,
    params: &CreaseRepairParams,
) -> usize {
    collapse_spurious_from(triangles, positions, kinds, planes, params, None)
}

/// [`collapse_spurious_vertices`], given the sharp degree of every vertex
/// of the mesh as it is when it is known ([`sharp_graph`]).
fn collapse_spurious_from(
    triangles: &mut Vec<[u32; 3]>,
    positions: &[V],
    kinds: &[FeatureKind],
    planes: TangentPlanes,
    params: &CreaseRepairParams,
    degree_at_start: Option<&[u32]>,
) -> usize {
    if !params.enabled {
        return 0;
    }
    let cos_deviation = params.max_normal_deviation_deg.to_radians().cos();
    let cos_min_angle = params.min_angle_deg.to_radians().cos();
    // Only a smooth vertex with a sharp edge is ever collapsed: without one
    // the mesh stays as it is, and the per-vertex lists are not needed.
    let smooth_with_sharp_edge = |degree: &[u32]| {
        (degree.iter().zip(kinds)).any(|(&d, &k)| d > 0 && k == FeatureKind::Smooth)
    };
    if degree_at_start.is_some_and(|d| !smooth_with_sharp_edge(d)) {
        return 0;
    }
    let mut m = Collapser::new(
        std::mem::take(triangles),
        positions,
        kinds,
        params.cos_sharp(),
    );
    let p = |v: u32| positions[v as usize];
    // The vertices with a sharp edge in the mesh as it came, so that the
    // exact degree is only computed for those: a collapse marks its ring,
    // the only vertices whose triangles it changes, to be checked exactly.
    let sharp_at_start: Vec<bool> = match degree_at_start {
        // The degree test's count is the one `Collapser::degree` makes.
        Some(degree) => degree.iter().map(|&d| d > 0).collect(),
        None => maybe_sharp_vertices(&m, kinds),
    };
    let mut changed_ring = vec![false; positions.len()];
    let mut collapsed = 0;
    for s in 0..positions.len() as u32 {
        if kinds[s as usize] != FeatureKind::Smooth || m.around[s as usize].is_empty() {
            continue;
        }
        if !changed_ring[s as usize] && !sharp_at_start[s as usize] {
            continue;
        }
        let (deg_s, _) = m.degree(s, None);
        if deg_s == 0 {
            continue;
        }
        let ring = m.neighbours(s);
        let mut affected = ring.clone();
        affected.push(s);
        let before = affected
            .iter()
            .filter(|&&v| m.irregular(v, m.degree(v, None).0))
            .count();
        // The neighbour that leaves fewest vertices out of place (the
        // first of them in id order).
        let mut best: Option<(usize, Tentative)> = None;
        for &n in &ring {
            let star = m.around[s as usize].clone();
            let mut changed = Vec::new();
            let mut ok = true;
            let mut vanish = 0;
            for &id in &star {
                let t = m.triangles[id as usize];
                if t.contains(&n) {
                    changed.push((id, GONE));
                    vanish += 1;
                    continue;
                }
                let new = t.map(|x| if x == s { n } else { x });
                if spoils_triangle(t.map(p), new.map(p), cos_min_angle) {
                    ok = false;
                    break;
                }
                changed.push((id, new));
            }
            if !ok || vanish != 2 {
                continue;
            }
            let old: Vec<[u32; 3]> = star.iter().map(|&id| m.triangles[id as usize]).collect();
            let new: Vec<[u32; 3]> = changed.iter().map(|c| c.1).filter(|t| *t != GONE).collect();
            if !planes.keeps(&old, &new, cos_deviation) {
                continue;
            }
            let tent = Tentative {
                from: s,
                into: n,
                changed,
            };
            // Only fewer vertices out of place than before and than the best
            // so far can win: counting stops once that is out of reach.
            let bound = best.as_ref().map_or(before, |b| b.0.min(before));
            let mut after = 0;
            let mut manifold = true;
            for &v in &ring {
                let (d, ok) = m.degree(v, Some(&tent));
                manifold &= ok;
                after += usize::from(m.irregular(v, d));
                if !manifold || after >= bound {
                    break;
                }
            }
            if manifold && after < bound {
                best = Some((after, tent));
            }
        }
        if let Some((_, tent)) = best {
            m.apply(&tent);
            for &v in &ring {
                changed_ring[v as usize] = true;
            }
            collapsed += 1;
        }
    }
    *triangles = m.into_triangles();
    collapsed
}

/// A quick superset of the smooth vertices with a sharp edge (two triangles
/// around it far apart, or an edge without one triangle each way), in
/// parallel.
fn maybe_sharp_vertices(m: &Collapser, kinds: &[FeatureKind]) -> Vec<bool> {
    use rayon::prelude::*;
    let tri_normals: Vec<V> = m.triangles.par_iter().map(|&t| m.normal(t)).collect();
    let maybe_sharp = |v: u32| {
        let ids = &m.around[v as usize];
        let far = ids.iter().enumerate().any(|(i, &x)| {
            ids[i + 1..].iter().any(|&y| {
                is_sharp(
                    tri_normals[x as usize],
                    tri_normals[y as usize],
                    m.cos_sharp,
                )
            })
        });
        let mut ends: Vec<(u32, i32)> = Vec::with_capacity(2 * ids.len());
        for &id in ids {
            let t = m.triangles[id as usize];
            let k = t.iter().position(|&x| x == v).expect("in its star");
            ends.push((t[(k + 1) % 3], 1));
            ends.push((t[(k + 2) % 3], -1));
        }
        ends.sort_unstable();
        let paired = ends.len() % 2 == 0
            && ends
                .chunks(2)
                .all(|c| c[0].0 == c[1].0 && c[0].1 + c[1].1 == 0);
        far || !paired
    };
    (0..m.around.len() as u32)
        .into_par_iter()
        .map(|s| {
            kinds[s as usize] == FeatureKind::Smooth
                && !m.around[s as usize].is_empty()
                && maybe_sharp(s)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_meshes::{canonical, cube, edge_triangles};
    use crate::vec3::{dot, sub};

    #[test]
    fn the_cube_faces_point_outwards() {
        let (pos, _, tris) = cube();
        for t in &tris {
            let n = normal(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]);
            let c = pos[t[0] as usize];
            assert!(dot(n, sub(c, [0.5; 3])) > 0.0);
        }
    }

    #[test]
    fn a_corner_needs_three_chains() {
        // A 0D feature is where three or more faces meet: a corner vertex
        // with two sharp edges is a chain passing a misplaced corner.
        assert!(out_of_place(FeatureKind::Corner, 0));
        assert!(out_of_place(FeatureKind::Corner, 2));
        assert!(!out_of_place(FeatureKind::Corner, 3));
        assert!(!out_of_place(FeatureKind::Corner, 4));
        assert!(out_of_place(FeatureKind::Edge, 3));
        assert!(!out_of_place(FeatureKind::Edge, 2));
        assert!(!out_of_place(FeatureKind::Smooth, 0));
        assert!(out_of_place(FeatureKind::Smooth, 1));
    }

    /// Neither repair changes anything.
    fn assert_untouched(pos: &[V], kinds: &[FeatureKind], mut tris: Vec<[u32; 3]>) {
        let before = tris.clone();
        let params = CreaseRepairParams::default();
        let planes = TangentPlanes::new(&[], pos);
        assert_eq!(
            flip_spurious_sharp_edges(&mut tris, pos, kinds, planes, &params),
            0
        );
        assert_eq!(
            collapse_spurious_vertices(&mut tris, pos, kinds, planes, &params),
            0
        );
        assert_eq!(tris, before);
    }

    #[test]
    fn a_clean_mesh_is_left_alone() {
        let (pos, kinds, tris) = cube();
        assert_untouched(&pos, &kinds, tris);
    }

    #[test]
    fn a_diagonal_across_a_cube_edge_is_flipped_back() {
        let (pos, kinds, mut tris) = cube();
        let clean = canonical(&tris);
        // Cube edge 0-1 between the faces y = 0 and z = 0: replace it by the
        // diagonal between the two face centres, which crosses the edge.
        let (t1, t2, b, d) = edge_triangles(&tris, 0, 1);
        tris[t1] = [b, 0, d];
        tris[t2] = [d, 1, b];
        let params = CreaseRepairParams::default();
        assert_eq!(
            flip_spurious_sharp_edges(
                &mut tris,
                &pos,
                &kinds,
                TangentPlanes::new(&[], &pos),
                &params
            ),
            1
        );
        assert_eq!(canonical(&tris), clean);
        // Switched off, the broken mesh stays as it is.
        tris[t1] = [b, 0, d];
        tris[t2] = [d, 1, b];
        let broken = tris.clone();
        let off = CreaseRepairParams {
            enabled: false,
            ..params
        };
        assert_eq!(
            flip_spurious_sharp_edges(&mut tris, &pos, &kinds, TangentPlanes::new(&[], &pos), &off),
            0
        );
        assert_eq!(tris, broken);
    }

    #[test]
    fn a_face_vertex_off_its_face_is_collapsed() {
        let (mut pos, mut kinds, mut tris) = cube();
        let clean = canonical(&tris);
        // Split one triangle of the face z = 0 at a smooth vertex pushed 0.4
        // out of the face: a fan of three triangles with sharp edges at it.
        let t = tris
            .iter()
            .position(|t| t.iter().all(|&v| pos[v as usize][2] == 0.0))
            .unwrap();
        let [a, b, c] = tris[t];
        let mut s = [0.0; 3];
        for v in [a, b, c] {
            s = add(s, pos[v as usize]);
        }
        let s = [s[0] / 3.0, s[1] / 3.0, -0.4];
        let sv = pos.len() as u32;
        pos.push(s);
        kinds.push(FeatureKind::Smooth);
        tris[t] = [a, b, sv];
        tris.push([b, c, sv]);
        tris.push([c, a, sv]);
        let params = CreaseRepairParams::default();
        let (_, collapses) = repair_sharp_graph(
            &mut tris,
            &pos,
            &kinds,
            TangentPlanes::new(&[], &pos),
            &params,
        );
        assert_eq!(collapses, 1);
        assert_eq!(canonical(&tris), clean);
    }

    #[test]
    fn a_smooth_vertex_on_a_chain_is_kept() {
        // Cube edge 0-1 split at its midpoint, a smooth vertex: the chain
        // runs through it with two sharp edges, which is in place.
        let (mut pos, mut kinds, mut tris) = cube();
        let m = pos.len() as u32;
        pos.push([0.5, 0.0, 0.0]);
        kinds.push(FeatureKind::Smooth);
        let (t1, t2, b, d) = edge_triangles(&tris, 0, 1);
        tris[t1] = [0, m, b];
        tris.push([m, 1, b]);
        tris[t2] = [1, m, d];
        tris.push([m, 0, d]);
        assert_untouched(&pos, &kinds, tris);
    }

    /// Random damage (face vertices pushed off their faces, every vertex
    /// jittered, random diagonals) never makes the repairs break the mesh:
    /// it stays closed and consistently oriented, and the repairs never put
    /// more vertices out of place than they found.
    #[test]
    fn repairs_keep_a_damaged_mesh_closed_and_oriented() {
        use crate::corner_snap::snap_truncated_corners;
        use crate::test_meshes::{closed_and_oriented, grid_cube};
        let mut next = crate::test_meshes::uniform(0x2545_f491_4f6c_dd1du64);
        let out_of_place = |pos: &[V], kinds: &[FeatureKind], tris: &[[u32; 3]]| {
            let m = Collapser {
                triangles: tris.to_vec(),
                around: {
                    let mut a = vec![Vec::new(); pos.len()];
                    for (t, tri) in tris.iter().enumerate() {
                        for &v in tri {
                            a[v as usize].push(t as u32);
                        }
                    }
                    a
                },
                positions: pos,
                kinds,
                cos_sharp: (180.0 - SHARP_DIHEDRAL_DEG).to_radians().cos(),
            };
            (0..pos.len() as u32)
                .filter(|&v| {
                    !m.around[v as usize].is_empty() && m.irregular(v, m.degree(v, None).0)
                })
                .count()
        };
        let params = CreaseRepairParams::default();
        let mut repaired = 0;
        for _ in 0..40 {
            let (mut pos, mut kinds, mut tris) = grid_cube(4, || next() < 0.5);
            for (v, p) in pos.iter_mut().enumerate() {
                for x in p.iter_mut() {
                    *x += 0.02 * (next() - 0.5);
                }
                if kinds[v] == FeatureKind::Smooth && next() < 0.15 {
                    let push = 0.3 * (next() - 0.3);
                    for x in p.iter_mut() {
                        *x += push
                            * (*x - 0.5).signum()
                            * f64::from(u8::from((*x - 0.5).abs() > 0.45));
                    }
                }
            }
            assert!(closed_and_oriented(&tris));
            let before = out_of_place(&pos, &kinds, &tris);
            let (flips, collapses) = repair_sharp_graph(
                &mut tris,
                &pos,
                &kinds,
                TangentPlanes::new(&[], &pos),
                &params,
            );
            let snaps = snap_truncated_corners(&mut tris, &mut pos, &mut kinds, &params);
            repaired += flips + collapses + snaps;
            assert!(closed_and_oriented(&tris));
            assert!(out_of_place(&pos, &kinds, &tris) <= before);
        }
        // The damage is real: the repairs had work to do.
        assert!(repaired > 0);
    }
}
