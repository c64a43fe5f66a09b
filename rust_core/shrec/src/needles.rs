//! Edge collapses that remove needles: triangles with two nearly coincident
//! vertices.
//!
//! Where the surface passes within a hair of a grid vertex, every cube
//! around that vertex holds a sliver of it, and their isosurface vertices
//! (section 10's locations, or the centroids of crossings that all sit next
//! to the grid vertex) land almost on top of each other. The quadrilaterals
//! between them become triangles with a vanishing edge and angles of a
//! fraction of a degree, whose normals are noise. No edge flip helps (the
//! short edge is the problem, not the diagonal); collapsing it does.
//!
//! An edge is collapsed only when it is the short edge of a needle (smallest
//! angle under [`NeedleParams::max_angle_deg`], shortest edge under
//! [`NeedleParams::max_edge_ratio`] of the next one), it has two triangles
//! and its endpoints share no neighbour besides their opposite vertices (the
//! link condition, so the surface stays a manifold), at most one endpoint is
//! a feature vertex (which then stays where it is; otherwise both move to
//! the midpoint), and no remaining triangle around it turns by more than
//! [`NeedleParams::max_normal_change_deg`] or ends up with a smaller
//! smallest angle than the needle had. Triangles are visited in index
//! order, so the result does not depend on the number of threads. Where the
//! link condition keeps two coincident vertices apart, the smooth one moves
//! off the other instead ([`separate_coincident`]).

use crate::mesh::FeatureKind;
use crate::vec3::{dot, sub, triangle_normal, V3 as V};
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// When to collapse a needle's short edge.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct NeedleParams {
    pub enabled: bool,
    /// A triangle whose smallest angle is under this (degrees) may be a
    /// needle. 4 degrees, the limit under which the SHREC paper counts
    /// triangles as thin: on 14 volumes of each family (exact gradients) no
    /// triangle under 4 degrees is left at spacing 1 (there were 145 on
    /// Flange, 43 on TwoCubes) and degree errors and angle distances do not
    /// change.
    pub max_angle_deg: f64,
    /// ... when its shortest edge is under this fraction of the next shortest
    /// (a cap, with its two short edges alike, is left to the flips).
    pub max_edge_ratio: f64,
    /// The triangles around the collapsed edge may turn by at most this
    /// (degrees).
    pub max_normal_change_deg: f64,
    /// Passes over the triangles.
    pub max_sweeps: usize,
}

impl Default for NeedleParams {
    fn default() -> Self {
        Self {
            enabled: true,
            max_angle_deg: 4.0,
            max_edge_ratio: 0.25,
            max_normal_change_deg: 45.0,
            max_sweeps: 4,
        }
    }
}

fn length(a: V, b: V) -> f64 {
    let d = sub(a, b);
    dot(d, d).sqrt()
}

/// Smallest angle of a triangle, radians (0 when degenerate).
fn smallest_angle(p: V, q: V, r: V) -> f64 {
    crate::dual::min_angle(p, q, r)
}

/// Collapse needle edges of the oriented triangle mesh in place; `positions`
/// may move (the merged vertex) and `triangles` loses two triangles per
/// collapse. Returns the number of edges collapsed.
pub fn collapse_needles(
    triangles: &mut Vec<[u32; 3]>,
    positions: &mut [V],
    kinds: &[FeatureKind],
    params: &NeedleParams,
) -> usize {
    if !params.enabled {
        return 0;
    }
    let max_angle = params.max_angle_deg.to_radians();
    let cos_turn = params.max_normal_change_deg.to_radians().cos();
    let mut alive = vec![true; triangles.len()];
    // Triangles around each vertex (dead ones are skipped on use), made
    // when the first needle is found: before any collapse, so from the mesh
    // as it came. Most meshes have none.
    let mut around: Option<Vec<Vec<usize>>> = None;
    let num_vertices = positions.len();
    let stars = |triangles: &[[u32; 3]]| {
        let mut around: Vec<Vec<usize>> = vec![Vec::new(); num_vertices];
        for (t, tri) in triangles.iter().enumerate() {
            for &v in tri {
                around[v as usize].push(t);
            }
        }
        around
    };
    // The needle of a triangle and its shortest side, when it is one: what
    // a sweep looks at first, from the triangle's corners alone.
    let needle = |tri: [u32; 3], positions: &[V]| {
        let p = tri.map(|v| positions[v as usize]);
        let angle = smallest_angle(p[0], p[1], p[2]);
        if angle >= max_angle {
            return None;
        }
        let mut sides: [(f64, usize); 3] =
            std::array::from_fn(|k| (length(p[k], p[(k + 1) % 3]), k));
        sides.sort_by(|a, b| a.0.total_cmp(&b.0));
        (sides[0].0 <= params.max_edge_ratio * sides[1].0).then_some((angle, sides[0].1))
    };
    let mut collapsed = 0;
    let mut touched = vec![false; positions.len()];
    for _ in 0..params.max_sweeps {
        // A collapse moves u and rewrites v to u: a triangle with neither
        // among its corners is as it was when the sweep began, so which
        // triangles are needles then is found in parallel, and the sweep
        // looks again only at triangles some collapse touched.
        let before: Vec<bool> = {
            use rayon::prelude::*;
            let (triangles, positions) = (&*triangles, &*positions);
            (0..triangles.len())
                .into_par_iter()
                .map(|t| alive[t] && needle(triangles[t], positions).is_some())
                .collect()
        };
        touched.fill(false);
        let mut changed = false;
        for t in 0..triangles.len() {
            if !alive[t] {
                continue;
            }
            let tri = triangles[t];
            if !before[t] && tri.iter().all(|&v| !touched[v as usize]) {
                continue;
            }
            let Some((angle, k)) = needle(tri, positions) else {
                continue;
            };
            let (u, v) = (tri[k], tri[(k + 1) % 3]);
            let around = around.get_or_insert_with(|| stars(triangles));
            if try_collapse(
                u, v, angle, cos_turn, triangles, positions, kinds, &mut alive, around,
            ) {
                touched[u as usize] = true;
                touched[v as usize] = true;
                collapsed += 1;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    let mut i = 0;
    triangles.retain(|_| {
        i += 1;
        alive[i - 1]
    });
    collapsed + separate_coincident(triangles, positions, kinds, cos_turn)
}

/// Moves each smooth vertex that lies exactly on a neighbour, where the
/// link condition kept the collapse from joining them, to the centroid of
/// its neighbours, or half way there: the two triangles on their edge had
/// no area. (The pinch repair puts an unmerged vertex back at its own
/// location, which can be the very point of the feature vertex it was
/// merged into.) A move is kept only when every triangle around the vertex
/// keeps an area and turns by less than the needle collapse allows.
/// Returns how many vertices moved.
fn separate_coincident(
    triangles: &[[u32; 3]],
    positions: &mut [V],
    kinds: &[FeatureKind],
    cos_turn: f64,
) -> usize {
    let smooth = |x: u32| {
        kinds
            .get(x as usize)
            .is_none_or(|k| *k == FeatureKind::Smooth)
    };
    let mut movable: BTreeSet<u32> = BTreeSet::new();
    for t in triangles {
        for k in 0..3 {
            let (a, b) = (t[k], t[(k + 1) % 3]);
            if positions[a as usize] == positions[b as usize] {
                movable.extend([a, b].into_iter().filter(|&x| smooth(x)));
            }
        }
    }
    if movable.is_empty() {
        return 0;
    }
    let mut around: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (i, t) in triangles.iter().enumerate() {
        for &x in t {
            if movable.contains(&x) {
                around.entry(x).or_default().push(i);
            }
        }
    }
    let mut moved = 0;
    for (&x, fan) in &around {
        let here = positions[x as usize];
        let still_coincident = fan.iter().any(|&t| {
            triangles[t]
                .iter()
                .any(|&y| y != x && positions[y as usize] == here)
        });
        if !still_coincident {
            continue;
        }
        let link: BTreeSet<u32> = fan
            .iter()
            .flat_map(|&t| triangles[t])
            .filter(|&y| y != x)
            .collect();
        let mut centroid = [0.0; 3];
        for &y in &link {
            let p = positions[y as usize];
            (0..3).for_each(|a| centroid[a] += p[a] / link.len() as f64);
        }
        for share in [1.0, 0.5, 0.25] {
            let target: V = std::array::from_fn(|a| here[a] + share * (centroid[a] - here[a]));
            let fits = fan.iter().all(|&t| {
                let tri = triangles[t];
                let at = |y: u32| {
                    if y == x {
                        target
                    } else {
                        positions[y as usize]
                    }
                };
                let n1 = triangle_normal(at(tri[0]), at(tri[1]), at(tri[2]));
                let l1 = dot(n1, n1).sqrt();
                let p = tri.map(|y| positions[y as usize]);
                let n0 = triangle_normal(p[0], p[1], p[2]);
                let l0 = dot(n0, n0).sqrt();
                let q = tri.map(at);
                let longest = (0..3)
                    .map(|k| {
                        let e = sub(q[(k + 1) % 3], q[k]);
                        dot(e, e)
                    })
                    .fold(0.0, f64::max);
                // Twice the area against the degenerate-triangle bound of the
                // validity metrics (area under 1e-12 of the longest side squared).
                l1 > 2e-12 * longest && (l0 == 0.0 || dot(n0, n1) >= cos_turn * l0 * l1)
            });
            if fits {
                positions[x as usize] = target;
                moved += 1;
                break;
            }
        }
    }
    moved
}

/// Collapse edge (u, v) into u when the rules of the module documentation
/// allow it.
#[allow(clippy::too_many_arguments)]
fn try_collapse(
    u: u32,
    v: u32,
    needle_angle: f64,
    cos_turn: f64,
    triangles: &mut [[u32; 3]],
    positions: &mut [V],
    kinds: &[FeatureKind],
    alive: &mut [bool],
    around: &mut [Vec<usize>],
) -> bool {
    let live = |x: u32, alive: &[bool]| -> Vec<usize> {
        around[x as usize]
            .iter()
            .copied()
            .filter(|&t| alive[t])
            .collect()
    };
    let (tu, tv) = (live(u, alive), live(v, alive));
    let shared: Vec<usize> = tu.iter().copied().filter(|t| tv.contains(t)).collect();
    if shared.len() != 2 {
        return false;
    }
    // Link condition: the only common neighbours are the two opposite vertices.
    let neighbours = |ts: &[usize], me: u32| -> BTreeSet<u32> {
        ts.iter()
            .flat_map(|&t| triangles[t])
            .filter(|&x| x != me)
            .collect()
    };
    let (nu, nv) = (neighbours(&tu, u), neighbours(&tv, v));
    let opposite: BTreeSet<u32> = shared
        .iter()
        .flat_map(|&t| triangles[t])
        .filter(|&x| x != u && x != v)
        .collect();
    let common: BTreeSet<u32> = nu
        .intersection(&nv)
        .copied()
        .filter(|&x| x != u && x != v)
        .collect();
    if common != opposite || opposite.len() != 2 {
        return false;
    }
    // Two vertices on the open boundary (where the grid cuts the surface)
    // joined across the inside would pinch it: one vertex, two open fans.
    let on_boundary = |ts: &[usize], me: u32| {
        let mut seen: BTreeMap<u32, usize> = BTreeMap::new();
        for &t in ts {
            for x in triangles[t] {
                if x != me {
                    *seen.entry(x).or_default() += 1;
                }
            }
        }
        seen.values().any(|&c| c == 1)
    };
    if on_boundary(&tu, u) && on_boundary(&tv, v) {
        return false;
    }
    let feature = |x: u32| {
        kinds
            .get(x as usize)
            .is_some_and(|k| *k != FeatureKind::Smooth)
    };
    let target = match (feature(u), feature(v)) {
        (true, true) => return false,
        (true, false) => positions[u as usize],
        (false, true) => positions[v as usize],
        (false, false) => {
            let (a, b) = (positions[u as usize], positions[v as usize]);
            [0, 1, 2].map(|t| 0.5 * (a[t] + b[t]))
        }
    };
    // Every surviving triangle around u or v, with both moved to the target.
    let moved: Vec<usize> = tu
        .iter()
        .chain(&tv)
        .copied()
        .filter(|t| !shared.contains(t))
        .collect();
    let at = |x: u32| {
        if x == u || x == v {
            target
        } else {
            positions[x as usize]
        }
    };
    for &t in &moved {
        let tri = triangles[t];
        let before = tri.map(|x| positions[x as usize]);
        let after = tri.map(at);
        let (n0, n1) = (
            triangle_normal(before[0], before[1], before[2]),
            triangle_normal(after[0], after[1], after[2]),
        );
        let (l0, l1) = (dot(n0, n0).sqrt(), dot(n1, n1).sqrt());
        if l1 == 0.0 {
            return false;
        }
        if l0 > 0.0 && dot(n0, n1) < cos_turn * l0 * l1 {
            return false;
        }
        if smallest_angle(after[0], after[1], after[2]) < needle_angle {
            return false;
        }
    }
    for &t in &shared {
        alive[t] = false;
    }
    for &t in &tv {
        if alive[t] {
            for x in triangles[t].iter_mut() {
                if *x == v {
                    *x = u;
                }
            }
            around[u as usize].push(t);
        }
    }
    positions[u as usize] = target;
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use rustc_hash::FxHashMap as HashMap;

    /// A fan of six triangles around the centre 0 of a hexagon (1..=6), with
    /// vertex 7 a hair from the centre splitting the triangle (0, 1, 2).
    fn hexagon_with_needle() -> (Vec<[u32; 3]>, Vec<V>) {
        let mut positions = vec![[0.0, 0.0, 0.0]];
        for i in 0..6 {
            let a = (i as f64) * std::f64::consts::PI / 3.0;
            positions.push([a.cos(), a.sin(), 0.0]);
        }
        positions.push([1e-3, 2e-3, 0.0]);
        let mut triangles = vec![[0, 1, 7], [7, 1, 2], [0, 7, 2]];
        for i in 2..=6u32 {
            triangles.push([0, i, i % 6 + 1]);
        }
        (triangles, positions)
    }

    fn min_angle_deg(triangles: &[[u32; 3]], positions: &[V]) -> f64 {
        triangles
            .iter()
            .map(|t| {
                let p = t.map(|v| positions[v as usize]);
                smallest_angle(p[0], p[1], p[2]).to_degrees()
            })
            .fold(180.0, f64::min)
    }

    #[test]
    fn a_needle_edge_collapses_and_the_fan_is_whole_again() {
        let (mut triangles, mut positions) = hexagon_with_needle();
        assert!(min_angle_deg(&triangles, &positions) < 1.0);
        let kinds = vec![FeatureKind::Smooth; positions.len()];
        let n = collapse_needles(
            &mut triangles,
            &mut positions,
            &kinds,
            &NeedleParams::default(),
        );
        assert_eq!(n, 1);
        assert_eq!(triangles.len(), 6);
        assert!(min_angle_deg(&triangles, &positions) > 59.0);
        // Still a closed fan: every rim edge once, every spoke twice.
        let mut count: HashMap<(u32, u32), usize> = HashMap::default();
        for t in &triangles {
            for k in 0..3 {
                let (a, b) = (t[k], t[(k + 1) % 3]);
                *count.entry((a.min(b), a.max(b))).or_default() += 1;
            }
        }
        assert_eq!(count.len(), 12);
        assert_eq!(count.values().filter(|&&c| c == 2).count(), 6);
    }

    #[test]
    fn a_feature_vertex_stays_put_and_two_feature_vertices_stay_apart() {
        let (triangles, positions) = hexagon_with_needle();
        let mut kinds = vec![FeatureKind::Smooth; positions.len()];
        kinds[7] = FeatureKind::Edge;
        let (mut t1, mut p1) = (triangles.clone(), positions.clone());
        assert_eq!(
            collapse_needles(&mut t1, &mut p1, &kinds, &NeedleParams::default()),
            1
        );
        let used: BTreeSet<u32> = t1.iter().flatten().copied().collect();
        let kept = if used.contains(&7) { 7 } else { 0 };
        assert_eq!(p1[kept], positions[7]);
        kinds[0] = FeatureKind::Corner;
        let (mut t2, mut p2) = (triangles.clone(), positions.clone());
        assert_eq!(
            collapse_needles(&mut t2, &mut p2, &kinds, &NeedleParams::default()),
            0
        );
        assert_eq!(t2, triangles);
    }

    #[test]
    fn caps_and_well_shaped_triangles_are_left_alone() {
        // A cap: angle of almost 180 degrees, two equal short edges.
        let positions = vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [1.0, 0.01, 0.0],
            [1.0, -1.0, 0.0],
        ];
        let mut triangles = vec![[0, 1, 2], [1, 0, 3]];
        let kinds = vec![FeatureKind::Smooth; 4];
        let mut p = positions.clone();
        assert_eq!(
            collapse_needles(&mut triangles, &mut p, &kinds, &NeedleParams::default()),
            0
        );
        assert_eq!(triangles.len(), 2);
    }
}
