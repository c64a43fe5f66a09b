//! Folds left after the other repairs: a triangle turned over against its
//! neighbour across an edge, removed by collapsing one of its vertices into a
//! neighbour.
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
//! A collapse is taken only when it lowers the number of folded edges around
//! it, leaves every vertex around it with one closed fan of triangles, turns
//! no surviving triangle over, makes no sliver, and puts no more vertices out
//! of place in the sharp-edge graph ([`crate::crease_repair`]). A corner
//! vertex never moves, and an edge vertex only into another feature vertex,
//! so the chains keep their ends. Candidates are tried in a fixed order (the
//! folded triangles by id, then their vertices and neighbours by id), so the
//! result does not depend on the number of threads.

use crate::crease_repair::{is_sharp, out_of_place};
use crate::flip::{cos_between, spoils_triangle};
use crate::mesh::FeatureKind;
use crate::vec3::{triangle_normal as normal, V3 as V};
use std::collections::{HashMap, HashSet};

/// A removed triangle.
const DEAD: [u32; 3] = [u32::MAX; 3];

/// Collapse vertices of folded triangles into a neighbour where that removes
/// the fold (module docs). `cos_fold`: two triangles whose normals have a
/// smaller cosine are folded; `cos_sharp`: the sharp-edge limit of the
/// degree test; `cos_min_angle`: the sliver limit. Returns how many vertices
/// were collapsed.
pub fn unfold(
    triangles: &mut Vec<[u32; 3]>,
    positions: &[V],
    kinds: &[FeatureKind],
    cos_fold: f64,
    cos_sharp: f64,
    cos_min_angle: f64,
) -> usize {
    let mut m = Mesh::new(std::mem::take(triangles), positions);
    let mut collapsed = 0;
    // A collapse changes only the stars of its ring, so each pass looks at
    // the folded triangles left by the previous one; a few passes suffice.
    for _ in 0..4 {
        let folded: Vec<u32> = (0..m.tris.len() as u32)
            .filter(|&t| m.is_folded(t, cos_fold))
            .collect();
        let mut any = false;
        for t in folded {
            if !m.is_folded(t, cos_fold) {
                continue;
            }
            let mut best: Option<((usize, usize), Collapse)> = None;
            let tri = m.tris[t as usize];
            let mut from: Vec<u32> = tri.to_vec();
            from.sort_unstable();
            for s in from {
                for n in m.neighbours(s) {
                    if !may_collapse(kinds[s as usize], kinds[n as usize]) {
                        continue;
                    }
                    let Some(c) = m.try_collapse(s, n, kinds, cos_fold, cos_sharp, cos_min_angle)
                    else {
                        continue;
                    };
                    if best.as_ref().is_none_or(|(score, _)| c.score < *score) {
                        best = Some((c.score, c));
                    }
                }
            }
            if let Some((_, c)) = best {
                m.apply(&c);
                collapsed += 1;
                any = true;
            }
        }
        if !any {
            break;
        }
    }
    *triangles = m.tris.into_iter().filter(|t| *t != DEAD).collect();
    collapsed
}

/// A corner stays; an edge vertex joins another feature vertex only.
fn may_collapse(from: FeatureKind, into: FeatureKind) -> bool {
    match from {
        FeatureKind::Smooth => true,
        FeatureKind::Edge => into != FeatureKind::Smooth,
        FeatureKind::Corner => false,
    }
}

/// The triangles and, per vertex, the ids of the live triangles around it.
struct Mesh<'a> {
    tris: Vec<[u32; 3]>,
    around: Vec<Vec<u32>>,
    positions: &'a [V],
}

/// A collapse that passed every test: the triangles it changes (`DEAD` when
/// they go) and (folded edges, vertices out of place) after it.
struct Collapse {
    from: u32,
    changed: Vec<(u32, [u32; 3])>,
    score: (usize, usize),
}

/// The corners of `t` rotated so the smallest id comes first: two triangles
/// on the same vertices are the same or opposite exactly when these are
/// equal or reversed.
fn canonical(t: [u32; 3]) -> [u32; 3] {
    let k = (0..3).min_by_key(|&k| t[k]).expect("three corners");
    [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
}

fn opposite(a: [u32; 3], b: [u32; 3]) -> bool {
    let (a, b) = (canonical(a), canonical(b));
    a[0] == b[0] && a[1] == b[2] && a[2] == b[1]
}

impl<'a> Mesh<'a> {
    fn new(tris: Vec<[u32; 3]>, positions: &'a [V]) -> Self {
        let mut around = vec![Vec::new(); positions.len()];
        for (t, tri) in tris.iter().enumerate() {
            for &v in tri {
                around[v as usize].push(t as u32);
            }
        }
        Self {
            tris,
            around,
            positions,
        }
    }

    fn normal(&self, t: [u32; 3]) -> V {
        let p = |v: u32| self.positions[v as usize];
        normal(p(t[0]), p(t[1]), p(t[2]))
    }

    fn neighbours(&self, v: u32) -> Vec<u32> {
        let mut n: Vec<u32> = self.around[v as usize]
            .iter()
            .flat_map(|&t| self.tris[t as usize])
            .filter(|&x| x != v)
            .collect();
        n.sort_unstable();
        n.dedup();
        n
    }

    /// True when live triangle `t` has a neighbour across one of its edges
    /// (the triangle with that edge the other way round) turned against it.
    fn is_folded(&self, t: u32, cos_fold: f64) -> bool {
        let tri = self.tris[t as usize];
        if tri == DEAD {
            return false;
        }
        let n = self.normal(tri);
        (0..3).any(|k| {
            let (a, b) = (tri[k], tri[(k + 1) % 3]);
            self.around[b as usize].iter().any(|&u| {
                u != t
                    && has_edge(self.tris[u as usize], b, a)
                    && cos_between(n, self.normal(self.tris[u as usize]))
                        .is_some_and(|c| c < cos_fold)
            })
        })
    }

    /// The star of `v` with `changes` applied (new triangles listed in
    /// `added` join the stars of their corners).
    fn star(&self, v: u32, changes: &HashMap<u32, [u32; 3]>, added: &[[u32; 3]]) -> Vec<[u32; 3]> {
        let mut out: Vec<[u32; 3]> = self.around[v as usize]
            .iter()
            .map(|&t| changes.get(&t).copied().unwrap_or(self.tris[t as usize]))
            .filter(|t| *t != DEAD && t.contains(&v))
            .collect();
        out.extend(added.iter().filter(|t| t.contains(&v)));
        out
    }

    /// Collapse `s` into `n` tentatively and judge it (module docs).
    fn try_collapse(
        &self,
        s: u32,
        n: u32,
        kinds: &[FeatureKind],
        cos_fold: f64,
        cos_sharp: f64,
        cos_min_angle: f64,
    ) -> Option<Collapse> {
        let p = |v: u32| self.positions[v as usize];
        let mut changes: HashMap<u32, [u32; 3]> = HashMap::new();
        let mut moved: Vec<(u32, [u32; 3])> = Vec::new();
        for &t in &self.around[s as usize] {
            let tri = self.tris[t as usize];
            if tri.contains(&n) {
                changes.insert(t, DEAD);
            } else {
                moved.push((t, tri.map(|x| if x == s { n } else { x })));
            }
        }
        // A moved triangle that meets its opposite among n's others cancels
        // with it; one that meets its own copy would double a face.
        for &(t, new) in &moved {
            if changes.get(&t) == Some(&DEAD) {
                continue;
            }
            let twin = self.around[n as usize]
                .iter()
                .copied()
                .chain(moved.iter().map(|m| m.0))
                .filter(|&u| u != t && changes.get(&u) != Some(&DEAD))
                .find(|&u| {
                    let other = moved
                        .iter()
                        .find(|m| m.0 == u)
                        .map_or(self.tris[u as usize], |m| m.1);
                    canonical(other) == canonical(new) || opposite(other, new)
                });
            match twin {
                Some(u) => {
                    let other = moved
                        .iter()
                        .find(|m| m.0 == u)
                        .map_or(self.tris[u as usize], |m| m.1);
                    if !opposite(other, new) {
                        return None;
                    }
                    changes.insert(t, DEAD);
                    changes.insert(u, DEAD);
                }
                None => {
                    let old = self.tris[t as usize];
                    if spoils_triangle(old.map(p), new.map(p), cos_min_angle) {
                        return None;
                    }
                    changes.entry(t).or_insert(new);
                }
            }
        }
        let mut ring = self.neighbours(s);
        ring.retain(|&v| v != n);
        ring.push(n);
        let no_changes = HashMap::new();
        let old_star = |v: u32| self.star(v, &no_changes, &[]);
        let new_star = |v: u32| self.star(v, &changes, &[]);
        // n's star also holds s's moved triangles: they are listed under
        // their ids in s's list, which n's does not have.
        let n_star_new = {
            let mut st = new_star(n);
            for (&t, &tri) in &changes {
                if tri != DEAD && !self.around[n as usize].contains(&t) {
                    st.push(tri);
                }
            }
            st
        };
        let star_after = |v: u32| {
            if v == n {
                n_star_new.clone()
            } else {
                new_star(v)
            }
        };
        let mut ring_before = ring.clone();
        ring_before.push(s);
        let (folds_before, out_before) =
            self.assess(&ring_before, old_star, kinds, cos_fold, cos_sharp)?;
        let (folds_after, out_after) =
            self.assess(&ring, star_after, kinds, cos_fold, cos_sharp)?;
        if folds_after >= folds_before || out_after > out_before {
            return None;
        }
        let mut changed: Vec<(u32, [u32; 3])> = changes.into_iter().collect();
        changed.sort_unstable();
        Some(Collapse {
            from: s,
            changed,
            score: (folds_after, out_after),
        })
    }

    /// Over the vertices `at` with stars given by `star`: the folded edges
    /// and the vertices out of place in the sharp-edge graph, or None when a
    /// vertex's triangles do not make one closed fan.
    fn assess(
        &self,
        at: &[u32],
        star: impl Fn(u32) -> Vec<[u32; 3]>,
        kinds: &[FeatureKind],
        cos_fold: f64,
        cos_sharp: f64,
    ) -> Option<(usize, usize)> {
        let mut folds: HashSet<(u32, u32)> = HashSet::new();
        let mut out = 0;
        for &v in at {
            let st = star(v);
            if st.is_empty() {
                continue;
            }
            // Around v each triangle (v, a, b) links a to b; one closed fan
            // links every neighbour once each way, in a single cycle.
            let mut next: HashMap<u32, (u32, [u32; 3])> = HashMap::new();
            for &t in &st {
                let k = t.iter().position(|&x| x == v).expect("in its star");
                let (a, b) = (t[(k + 1) % 3], t[(k + 2) % 3]);
                if next.insert(a, (b, t)).is_some() {
                    return None;
                }
            }
            let start = *next.keys().min().expect("non-empty star");
            let mut cur = start;
            for step in 0..next.len() {
                let (b, _) = *next.get(&cur)?;
                cur = b;
                if cur == start && step + 1 != next.len() {
                    return None;
                }
            }
            if cur != start {
                return None;
            }
            // The edge (v, b) lies between (v, a, b) and (v, b, c).
            let mut degree = 0u32;
            for &(b, t) in next.values() {
                let (_, u) = next[&b];
                let (nt, nu) = (self.normal(t), self.normal(u));
                if is_sharp(nt, nu, cos_sharp) {
                    degree += 1;
                }
                if cos_between(nt, nu).is_none_or(|c| c < cos_fold) {
                    folds.insert((v.min(b), v.max(b)));
                }
            }
            out += usize::from(out_of_place(kinds[v as usize], degree));
        }
        Some((folds.len(), out))
    }

    fn apply(&mut self, c: &Collapse) {
        let mut touched = Vec::new();
        for &(t, new) in &c.changed {
            let old = self.tris[t as usize];
            for v in old {
                self.around[v as usize].retain(|&x| x != t);
            }
            self.tris[t as usize] = new;
            if new != DEAD {
                for v in new {
                    self.around[v as usize].push(t);
                    touched.push(v);
                }
            }
        }
        debug_assert!(self.around[c.from as usize].is_empty());
        for v in touched {
            let list = &mut self.around[v as usize];
            list.sort_unstable();
            list.dedup();
        }
    }
}

fn has_edge(t: [u32; 3], a: u32, b: u32) -> bool {
    (0..3).any(|k| t[k] == a && t[(k + 1) % 3] == b)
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
    fn a_clean_cube_is_left_alone() {
        let (pos, kinds, mut tris) = cube();
        let before = tris.clone();
        let (f, s, a) = cosines();
        assert_eq!(unfold(&mut tris, &pos, &kinds, f, s, a), 0);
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
        assert_eq!(unfold(&mut tris, &pos, &kinds, f, s, a), 1);
        assert_eq!(canonical(&tris), clean);
    }
}
