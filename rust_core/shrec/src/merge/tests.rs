//! Unit tests of section 8 on small hand-made inputs.
//!
//! Most cases use the box field `max(|x-5.5|, |y-5.5|, |z-5.5|) = 3` on a
//! 12^3 grid: the box spans [2.5, 8.5]^3, its faces cut the cubes with index
//! 2 and 8, every active cube has one vertex and a face cube's vertex sits at
//! its centre on the face. The ambiguous-facet cases use fields of +-1 values.

use super::checks::{lies_between, Reject};
use super::distortion::{normal_ok, orientation_ok, small_angle_ok};
use super::extended::{boundary_facets, two_boundaries};
use super::state::Merger;
use super::*;
use crate::features::{CubeState, IsoVertex, Selection};
use crate::mesh::FeatureKind;
use crate::volume::Volume;

fn field(dims: [usize; 3], f: impl Fn([f64; 3]) -> f64) -> Volume {
    let g = Grid::new(dims, [1.0; 3], [0.0; 3]).unwrap();
    let mut v = Vec::with_capacity(g.num_vertices());
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                v.push(f(g.position(i, j, k)) as f32);
            }
        }
    }
    Volume::new(g, v).unwrap()
}

fn box_volume() -> Volume {
    field([12; 3], |p| {
        p.iter().map(|x| (x - 5.5).abs()).fold(0.0, f64::max)
    })
}

/// -1 everywhere except +1 at the listed grid vertices.
fn spikes(dims: [usize; 3], positive: &[[usize; 3]]) -> Volume {
    field(dims, |p| {
        let q = p.map(|x| x.round() as usize);
        if positive.contains(&q) {
            1.0
        } else {
            -1.0
        }
    })
}

/// Everything merging reads, owned, with helpers to build a selection.
struct Fixture {
    volume: Volume,
    scan: CubeScan,
    dual: DualVertices,
    isov: Vec<IsoVertex>,
    selection: Selection,
    positions: Vec<[f64; 3]>,
}

impl Fixture {
    /// Vertices at the centroid of their own edge crossings; every cube smooth,
    /// located at the mean of its vertices; nothing selected.
    fn new(volume: Volume, iso: f64) -> Self {
        let scan = CubeScan::new(&volume, iso);
        let dual = DualVertices::new(volume.grid(), &scan, true).unwrap();
        let positions = dual.centroids(&volume, &scan, iso);
        let isov = (0..scan.active.len())
            .map(|a| {
                let first = dual.first_vertex[a] as usize;
                let n = dual.entry(a).num_vertices();
                let mut m = [0.0; 3];
                for p in &positions[first..first + n] {
                    for t in 0..3 {
                        m[t] += p[t] / n as f64;
                    }
                }
                IsoVertex {
                    location: m,
                    kind: FeatureKind::Smooth,
                    sharp_line: None,
                    centroid: m,
                    surface_point: m,
                    normal: None,
                }
            })
            .collect();
        let selection = Selection {
            state: vec![CubeState::Free; scan.active.len()],
            order: Vec::new(),
        };
        Self {
            volume,
            scan,
            dual,
            isov,
            selection,
            positions,
        }
    }

    fn boxed() -> Self {
        Self::new(box_volume(), 3.0)
    }

    /// Active index of cube (i, j, k).
    fn at(&self, p: [usize; 3]) -> u32 {
        let g = self.volume.grid();
        self.scan
            .active_index(g.cube_index(p[0], p[1], p[2]))
            .unwrap_or_else(|| panic!("cube {p:?} is not active")) as u32
    }

    /// Select cube `p` with the given kind and location; its free active
    /// neighbours become covered by it.
    fn select(&mut self, p: [usize; 3], kind: FeatureKind, location: [f64; 3]) -> u32 {
        let c = self.at(p);
        self.isov[c as usize].kind = kind;
        self.isov[c as usize].location = location;
        self.selection.state[c as usize] = CubeState::Selected;
        self.selection.order.push(c);
        for d in [-1i64, 0, 1] {
            for e in [-1i64, 0, 1] {
                for f in [-1i64, 0, 1] {
                    let q = [p[0] as i64 + d, p[1] as i64 + e, p[2] as i64 + f];
                    let cd = self.volume.grid().cube_dims();
                    if (0..3).any(|t| q[t] < 0 || q[t] >= cd[t] as i64) {
                        continue;
                    }
                    let g = self.volume.grid();
                    let cube = g.cube_index(q[0] as usize, q[1] as usize, q[2] as usize);
                    if let Some(a) = self.scan.active_index(cube) {
                        if self.selection.state[a] == CubeState::Free {
                            self.selection.state[a] = CubeState::Covered { by: c };
                        }
                    }
                }
            }
        }
        c
    }

    /// Select cube `p` as a 1D cube located at its centre.
    fn select_1d(&mut self, p: [usize; 3]) -> u32 {
        let centre = p.map(|x| x as f64 + 0.5);
        self.select(p, FeatureKind::Edge, centre)
    }

    fn vertex(&self, p: [usize; 3]) -> usize {
        self.dual.first_vertex[self.at(p) as usize] as usize
    }

    fn input(&self) -> MergeInput<'_> {
        MergeInput {
            grid: self.volume.grid(),
            scan: &self.scan,
            dual: &self.dual,
            isov: &self.isov,
            selection: &self.selection,
            vertex_positions: &self.positions,
        }
    }

    fn merger(&self) -> Merger<'_> {
        Merger::new(self.input(), &MergeParams::default())
    }

    fn merge(&self, params: &MergeParams) -> MergeMap {
        merge(&self.input(), params)
    }
}

#[test]
fn defaults_are_the_paper_values() {
    let p = MergeParams::default();
    assert_eq!(p.min_triangle_angle_deg, 5.0);
    assert_eq!(p.max_normal_change_deg, 30.0);
    assert!(p.extended && p.pair_merging && p.triple_merging && p.per_vertex);
    let back: MergeParams = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
    assert_eq!(back, p);
    let partial: MergeParams = serde_json::from_str(r#"{"extended": false}"#).unwrap();
    assert!(!partial.extended && partial.pair_merging);
}

#[test]
fn connection_directly_or_through_a_merged_cube() {
    // A selected cube on the box edge along z (x = y = 2.5).
    let mut fx = Fixture::boxed();
    let c = fx.select_1d([2, 2, 5]);
    let (next, far) = (fx.at([2, 2, 6]), fx.at([2, 2, 7]));
    let mut m = fx.merger();
    assert_eq!(m.test_connection(next, c), Ok(()));
    assert_eq!(m.test_connection(far, c), Err(Reject::NotConnected));
    assert_eq!(m.check(far, c), Err(Reject::NotConnected));
    // Once (2,2,6) is merged with c, (2,2,7) shares an active facet with it.
    m.assign(next, c);
    assert_eq!(m.test_connection(far, c), Ok(()));
    // A cube inside the box shares no active facet or edge with anything.
    let face = fx.at([3, 3, 2]);
    assert_eq!(m.test_connection(face, c), Err(Reject::NotConnected));
}

#[test]
fn manifold_test_needs_a_quad_with_both_selected_cubes() {
    // On the face z = 2.5: c at (4,4), c' at (6,6), candidate (5,5).
    let mut fx = Fixture::boxed();
    let c = fx.select_1d([4, 4, 2]);
    let c2 = fx.select_1d([6, 6, 2]);
    let a = fx.at([5, 5, 2]);

    // c and c' not connected to each other: no constraint.
    let m = fx.merger();
    assert!(!m.selected_connected(c, c2));
    assert_eq!(m.test_manifold(a, c), Ok(()));

    // Connected through (5,4) -> c and (6,5) -> c', which lie around the
    // grid edge x = 6, y = 5 of the candidate: the quad there has vertices in
    // a, c and c', so merging only collapses it.
    let mut m = fx.merger();
    m.assign(fx.at([5, 4, 2]), c);
    m.assign(fx.at([6, 5, 2]), c2);
    assert!(m.selected_connected(c, c2) && m.selected_connected(c2, c));
    assert_eq!(m.test_manifold(a, c), Ok(()));
    // The same link through a tentative mapping (while a pair is tested).
    let mut m = fx.merger();
    m.assign(fx.at([6, 5, 2]), c2);
    assert!(!m.selected_connected(c, c2));
    m.assign_tentative(fx.at([5, 4, 2]), c);
    assert!(m.selected_connected(c, c2) && m.selected_connected(c2, c));
    m.clear_tentative();
    assert!(!m.selected_connected(c, c2));

    // Connected away from the candidate, through (4,6) -> c and (5,7) -> c':
    // merging a with c would add a second c-c' connection (figure 16(b)).
    let mut m = fx.merger();
    for p in [[4, 5, 2], [4, 6, 2]] {
        m.assign(fx.at(p), c);
    }
    m.assign(fx.at([5, 7, 2]), c2);
    assert!(m.selected_connected(c, c2));
    assert_eq!(m.connected_selected(a)[..], [c.min(c2), c.max(c2)]);
    assert_eq!(m.test_manifold(a, c), Err(Reject::Manifold));
    assert_eq!(m.check(a, c), Err(Reject::Manifold));
}

#[test]
fn between_test_prefers_the_middle_selected_cube() {
    // Three selected cubes along the box edge x = y = 2.5, candidate (3,2,5)
    // beside the middle one and connected to the outer ones through merged
    // cubes (figure 16(a)).
    let build = |first_kind: FeatureKind| {
        let mut fx = Fixture::boxed();
        let s1 = fx.select([2, 2, 3], first_kind, [2.5, 2.5, 3.5]);
        let s2 = fx.select_1d([2, 2, 5]);
        let s3 = fx.select_1d([2, 2, 7]);
        (fx, s1, s2, s3)
    };
    let (fx, s1, s2, s3) = build(FeatureKind::Edge);
    let a = fx.at([3, 2, 5]);
    let mut m = fx.merger();
    m.assign(fx.at([2, 2, 4]), s1);
    m.assign(fx.at([2, 2, 6]), s3);
    assert_eq!(m.connected_selected(a).len(), 3);
    assert_eq!(m.test_between(a, s2), Ok(()));
    assert_eq!(m.test_between(a, s1), Err(Reject::NotBetween));
    assert_eq!(m.test_between(a, s3), Err(Reject::NotBetween));

    // The test concerns 1D cubes: with s1 a 0D cube it neither applies to
    // merging with s1 nor counts as a third 1D cube for s3.
    let (fx, s1, _, s3) = build(FeatureKind::Corner);
    let mut m = fx.merger();
    m.assign(fx.at([2, 2, 4]), s1);
    m.assign(fx.at([2, 2, 6]), s3);
    assert_eq!(m.test_between(a, s1), Ok(()));
    assert_eq!(m.test_between(a, s3), Ok(()));

    assert!(lies_between([0, 0, 1], [0, 0, 0], [0, 0, 2]));
    assert!(lies_between([1, 1, 0], [0, 0, 0], [2, 3, 0]));
    assert!(!lies_between([2, 0, 0], [0, 0, 0], [2, 3, 0]), "a corner");
    assert!(!lies_between([3, 1, 0], [0, 0, 0], [2, 3, 0]), "outside");
}

/// Selected c at (4,4,2) on the face z = 2.5, candidate (5,4,2). All other
/// cubes are covered except (6,3,2) and (6,4,2), so exactly one triangle is
/// tested: (w~, w(6,3), w(6,4)), around the grid edge x = 6, y = 4.
fn one_triangle(w: [f64; 3], tilde: Option<[f64; 3]>) -> (Fixture, u32, u32) {
    let mut fx = Fixture::boxed();
    let c = fx.select(
        [4, 4, 2],
        FeatureKind::Edge,
        [0.0; 3], // replaced below
    );
    fx.isov[c as usize].location = w;
    for s in fx.selection.state.iter_mut() {
        if *s == CubeState::Free {
            *s = CubeState::Covered { by: c };
        }
    }
    for p in [[6, 3, 2], [6, 4, 2]] {
        let a = fx.at(p);
        fx.selection.state[a as usize] = CubeState::Free;
    }
    let a = fx.at([5, 4, 2]);
    if let Some(t) = tilde {
        let v = fx.vertex([5, 4, 2]);
        fx.positions[v] = t;
    }
    (fx, a, c)
}

#[test]
fn distortion_tests_look_only_at_triangles_with_free_cubes() {
    let (fx, a, c) = one_triangle([4.5, 4.5, 2.5], None);
    let tris = fx.merger().test_triangles(a, c);
    assert_eq!(tris.len(), 1);
    assert_eq!(tris[0].tilde, [5.5, 4.5, 2.5]);
    assert_eq!(tris[0].w1, [6.5, 3.5, 2.5]);
    assert_eq!(tris[0].w2, [6.5, 4.5, 2.5]);
    assert_eq!(tris[0].axis, 2);
}

#[test]
fn small_angle_test() {
    // w at the centre of c: angles 63 and 90 degrees.
    let (fx, a, c) = one_triangle([4.5, 4.5, 2.5], None);
    assert_eq!(fx.merger().test_small_angle(a, c), Ok(()));
    assert_eq!(fx.merger().check(a, c), Ok(()));
    // w almost on the line through w(6,3) and w(6,4): about 1.1 degrees at w(6,3).
    let (fx, a, c) = one_triangle([6.45, 6.0, 2.5], None);
    assert_eq!(fx.merger().test_small_angle(a, c), Err(Reject::SmallAngle));
    assert_eq!(fx.merger().check(a, c), Err(Reject::SmallAngle));

    let (p, q) = ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
    let min = 5f64.to_radians();
    assert!(small_angle_ok([0.5, 1.0, 0.0], p, q, min));
    assert!(
        !small_angle_ok([5.0, 0.3, 0.0], p, q, min),
        "3.4 degrees at q"
    );
    assert!(!small_angle_ok(p, p, q, min), "degenerate");
}

#[test]
fn fold_test_passes_with_either_the_normal_or_the_orientation_test() {
    let tri = |fx: &Fixture, a, c| fx.merger().test_triangles(a, c)[0];

    // Flat: both parts pass.
    let (fx, a, c) = one_triangle([4.5, 4.5, 2.5], None);
    let t = tri(&fx, a, c);
    let w = fx.isov[c as usize].location;
    assert!(normal_ok(t.tilde, w, t.w1, t.w2, 30f64.to_radians()));
    assert!(orientation_ok(w, t.w1, t.w2, t.centres, t.axis));
    assert_eq!(fx.merger().test_fold(a, c), Ok(()));

    // w beyond the segment w(6,3) w(6,4): the triangle flips, both fail.
    let (fx, a, c) = one_triangle([7.5, 4.0, 2.5], None);
    assert_eq!(fx.merger().test_small_angle(a, c), Ok(()));
    assert_eq!(fx.merger().test_fold(a, c), Err(Reject::Fold));
    assert_eq!(fx.merger().check(a, c), Err(Reject::Fold));

    // Normal test only: the unmerged triangle already stands almost upright
    // and leans the wrong way; w keeps its normal within 16 degrees although
    // the projection onto the plane z = const turns the other way.
    let (fx, a, c) = one_triangle([6.6, 4.0, 3.5], Some([6.7, 4.0, 3.0]));
    let t = tri(&fx, a, c);
    let w = fx.isov[c as usize].location;
    assert!(normal_ok(t.tilde, w, t.w1, t.w2, 30f64.to_radians()));
    assert!(!orientation_ok(w, t.w1, t.w2, t.centres, t.axis));
    assert_eq!(fx.merger().test_fold(a, c), Ok(()));

    // Orientation test only: the unmerged vertex is far off the face (normal
    // 63 degrees from the merged one), but the merged triangle turns like the
    // cubes around the edge.
    let (fx, a, c) = one_triangle([4.5, 4.5, 2.5], Some([5.5, 4.5, 4.5]));
    let t = tri(&fx, a, c);
    let w = fx.isov[c as usize].location;
    assert!(!normal_ok(t.tilde, w, t.w1, t.w2, 30f64.to_radians()));
    assert!(orientation_ok(w, t.w1, t.w2, t.centres, t.axis));
    assert_eq!(fx.merger().test_fold(a, c), Ok(()));

    // With the orientation failing too, the same tilted vertex is a fold.
    let (fx, a, c) = one_triangle([6.6, 4.0, 3.5], Some([5.5, 4.5, 4.5]));
    assert_eq!(fx.merger().test_fold(a, c), Err(Reject::Fold));
}

/// Two positive vertices (2,1,1) and (2,2,2) on a diagonal of the facet x = 2
/// shared by A = (1,1,1) and B = (2,1,1). Each cube alone would have one
/// vertex, so the manifold rule gives both the complementary configuration:
/// two vertices each. The selected cube is (1,0,0), which covers A and B and
/// touches only one vertex of each.
fn ambiguous_pair() -> (Fixture, u32, u32, u32) {
    let mut fx = Fixture::new(spikes([5; 3], &[[2, 1, 1], [2, 2, 2]]), 0.0);
    let (a, b) = (fx.at([1, 1, 1]), fx.at([2, 1, 1]));
    assert!(fx.dual.flipped[a as usize] && fx.dual.flipped[b as usize]);
    assert_eq!(fx.dual.entry(a as usize).num_vertices(), 2);
    assert_eq!(fx.dual.entry(b as usize).num_vertices(), 2);
    let c = fx.select([1, 0, 0], FeatureKind::Corner, [2.0, 1.0, 1.0]);
    (fx, a, b, c)
}

#[test]
fn ambiguous_facet_test_and_per_vertex_connection() {
    let (fx, a, b, c) = ambiguous_pair();
    let mut m = fx.merger();
    let (va, vb) = (m.vertices(a), m.vertices(b));
    // Both sheets of each cube cross the ambiguous facet x = 2.
    for v in va.clone().chain(vb.clone()) {
        assert_eq!(m.test_ambiguous_facets(v, c), Err(Reject::AmbiguousFacet));
    }
    // A touches c with one of its two vertices only: the cube cannot merge
    // whole, since that would pinch its other sheet into c's vertex.
    let touching: Vec<u32> = va.clone().filter(|&v| m.connected(v, c)).collect();
    assert_eq!(touching.len(), 1);
    let other_sheet = va.clone().find(|v| !touching.contains(v)).unwrap();
    assert_eq!(m.test_connection(other_sheet, c), Err(Reject::NotConnected));
    assert!(!m.try_group(&va.clone().collect::<Vec<_>>(), c));
    // With B merged with c, both tests accept both vertices of A.
    for v in vb.clone() {
        m.assign(v, c);
    }
    for v in va.clone() {
        assert_eq!(m.test_ambiguous_facets(v, c), Ok(()));
        assert_eq!(m.test_connection(v, c), Ok(()));
    }
    // Merged with another selected cube does not count.
    let mut m = fx.merger();
    let other = fx.at([2, 2, 2]);
    for v in vb.clone() {
        m.assign(v, other);
    }
    for v in va.clone() {
        assert_eq!(m.test_ambiguous_facets(v, c), Err(Reject::AmbiguousFacet));
    }
    // Once single vertices merge on their own the test no longer applies.
    m.start_per_vertex();
    for v in va.clone() {
        assert_eq!(m.test_ambiguous_facets(v, c), Ok(()));
    }
    // One-vertex cubes are never constrained.
    let m = fx.merger();
    let single = fx.at([2, 0, 0]);
    assert_eq!(m.num_vertices(single), 1);
    let vs = m.vertices(single).start;
    assert_eq!(m.test_ambiguous_facets(vs, c), Ok(()));
}

#[test]
fn pair_merging_resolves_an_ambiguous_facet_deadlock() {
    let (fx, a, b, c) = ambiguous_pair();
    let single_only = MergeParams {
        pair_merging: false,
        triple_merging: false,
        extended: false,
        ..MergeParams::default()
    };
    let map = fx.merge(&single_only);
    assert_eq!(map.target[a as usize], None);
    assert_eq!(map.target[b as usize], None);
    // The rest of the blob around (2,1,1) merged one cube at a time.
    assert_eq!(map.target[fx.at([2, 0, 0]) as usize], Some(c));

    let with_pairs = MergeParams {
        pair_merging: true,
        ..single_only
    };
    let map = fx.merge(&with_pairs);
    assert_eq!(map.target[a as usize], Some(c));
    assert_eq!(map.target[b as usize], Some(c));
}

#[test]
fn a_vertex_merges_without_the_other_sheet_of_its_cube() {
    let (fx, a, _, c) = ambiguous_pair();
    let only_singles = |per_vertex| MergeParams {
        pair_merging: false,
        triple_merging: false,
        extended: false,
        per_vertex,
        ..MergeParams::default()
    };
    let m = fx.merger();
    let touching = m.vertices(a).find(|&v| m.connected(v, c)).unwrap();
    let other_sheet = m.vertices(a).find(|&v| v != touching).unwrap();
    let whole = fx.merge(&only_singles(false));
    assert_eq!(whole.vertex_target[touching as usize], None);
    let single = fx.merge(&only_singles(true));
    assert_eq!(single.vertex_target[touching as usize], Some(c));
    assert_eq!(single.vertex_target[other_sheet as usize], None);
    // The cube as a whole is not merged: its vertices went different ways.
    assert_eq!(single.target[a as usize], None);
    // Collapse moves only the merged vertex.
    let (map, _, _) = crate::collapse::collapse(&fx.dual, &fx.isov, &single, &fx.positions);
    let rep = fx.dual.first_vertex[c as usize];
    assert_eq!(map[touching as usize], rep);
    assert_eq!(map[other_sheet as usize], other_sheet);
}

/// X = (1,1,1) shares ambiguous facets with Y = (2,1,1) and Z = (1,2,1); all
/// three have two vertices and lie around the grid edge x = y = 2. The
/// selected cube is W = (2,2,1), the fourth cube around that edge.
fn ambiguous_triple() -> (Fixture, [u32; 3], u32) {
    let positive = [
        [1, 1, 1],
        [2, 1, 1],
        [1, 2, 1],
        [2, 2, 2],
        [3, 1, 1],
        [3, 2, 1],
        [3, 1, 2],
        [3, 2, 2],
        [1, 3, 1],
        [2, 3, 1],
        [1, 3, 2],
        [2, 3, 2],
    ];
    let mut fx = Fixture::new(spikes([6; 3], &positive), 0.0);
    let xyz = [fx.at([1, 1, 1]), fx.at([2, 1, 1]), fx.at([1, 2, 1])];
    for &g in &xyz {
        assert_eq!(fx.dual.entry(g as usize).num_vertices(), 2);
    }
    let w = fx.at([2, 2, 1]);
    let loc = fx.isov[w as usize].location;
    let c = fx.select([2, 2, 1], FeatureKind::Corner, loc);
    (fx, xyz, c)
}

#[test]
fn triple_merging_resolves_what_pairs_cannot() {
    let (fx, [x, y, z], c) = ambiguous_triple();
    let whole_cubes = |triple_merging| MergeParams {
        triple_merging,
        per_vertex: false,
        settle: false,
        ..MergeParams::default()
    };
    let cube_vertices = |m: &Merger, cubes: &[u32]| -> Vec<u32> {
        cubes.iter().flat_map(|&g| m.vertices(g)).collect()
    };
    {
        let m = fx.merger();
        for v in m.vertices(x) {
            assert_eq!(m.test_ambiguous_facets(v, c), Err(Reject::AmbiguousFacet));
        }
    }
    let map = fx.merge(&whole_cubes(false));
    for g in [x, y, z] {
        assert_eq!(map.target[g as usize], None, "cube {g} without triples");
    }
    // Why: X needs both Y and Z merged (test 6), Y and Z each need X, and
    // no pair of the three passes.
    let mut m = fx.merger();
    m.replay(&map.vertex_target);
    for pair in [[x, y], [x, z], [y, z]] {
        let group = cube_vertices(&m, &pair);
        assert!(!m.try_group(&group, c), "pair {pair:?}");
    }
    let group = cube_vertices(&m, &[x, y, z]);
    assert!(m.try_group(&group, c));
    let map = fx.merge(&whole_cubes(true));
    for g in [x, y, z] {
        assert_eq!(map.target[g as usize], Some(c), "cube {g} with triples");
    }
    // Vertices merging on their own need no triple: test 6 is for whole cubes.
    let map = fx.merge(&MergeParams {
        triple_merging: false,
        ..MergeParams::default()
    });
    for g in [x, y, z] {
        assert_eq!(map.target[g as usize], Some(c), "cube {g}, single vertices");
    }
}

#[test]
fn ordered_merging_prefers_facet_neighbours() {
    // On the face z = 2.5, (5,5) shares an edge with c1 = (4,4) (selected
    // first) and a facet with c2 = (6,5).
    let mut fx = Fixture::boxed();
    let c1 = fx.select_1d([4, 4, 2]);
    let c2 = fx.select_1d([6, 5, 2]);
    let a = fx.at([5, 5, 2]);
    assert_eq!(
        fx.selection.state[a as usize],
        CubeState::Covered { by: c1 }
    );
    let map = fx.merge(&MergeParams::default());
    assert_eq!(map.target[a as usize], Some(c2));
    assert_eq!(map.target[fx.at([5, 4, 2]) as usize], Some(c1));
    assert_eq!(map.target[c1 as usize], Some(c1));
    assert_eq!(map.target[c2 as usize], Some(c2));
    // MergeSharp takes the first covering cube instead.
    assert_eq!(merge_mergesharp(&fx.input()).target[a as usize], Some(c1));
}

#[test]
fn zero_d_neighbours_merge_before_one_d_neighbours() {
    // (5,5) shares a facet with both; the 1D cube c1 was selected first, but
    // the 0D cube c2 takes its neighbours first.
    let mut fx = Fixture::boxed();
    let c1 = fx.select_1d([4, 5, 2]);
    let c2 = fx.select([6, 5, 2], FeatureKind::Corner, [6.5, 5.5, 2.5]);
    let a = fx.at([5, 5, 2]);
    let map = fx.merge(&MergeParams::default());
    assert_eq!(map.target[a as usize], Some(c2));
    assert_eq!(map.target[fx.at([3, 5, 2]) as usize], Some(c1));
}

#[test]
fn extended_merging_fills_the_gap_between_two_regions() {
    // Selected cubes (2,2,3) and (2,2,7) on the box edge x = y = 2.5 are in a
    // (4,0,0) configuration: the cubes with z = 5 are covered by neither, and
    // each has its z = 5 facet on the boundary of one 3x3x3 region and its
    // z = 6 facet on the boundary of the other.
    let mut fx = Fixture::boxed();
    let c1 = fx.select([2, 2, 3], FeatureKind::Edge, [2.5, 2.5, 3.5]);
    let _c2 = fx.select([2, 2, 7], FeatureKind::Edge, [2.5, 2.5, 7.5]);
    let gap = [fx.at([2, 2, 5]), fx.at([3, 2, 5]), fx.at([2, 3, 5])];
    for &g in &gap {
        assert_eq!(fx.selection.state[g as usize], CubeState::Free);
    }
    let plain = MergeParams {
        extended: false,
        ..MergeParams::default()
    };
    let map = fx.merge(&plain);
    assert_eq!(map.target[fx.at([2, 2, 4]) as usize], Some(c1));
    for &g in &gap {
        assert_eq!(map.target[g as usize], None);
    }
    let map = fx.merge(&MergeParams::default());
    for &g in &gap {
        assert_eq!(map.target[g as usize], Some(c1), "gap cube {g}");
    }
    // Nothing beyond the 5x5x5 regions moves.
    assert_eq!(map.target[fx.at([4, 2, 5]) as usize], None);
}

#[test]
fn extended_merging_takes_cubes_near_the_feature_line() {
    // One selected 1D cube on the box edge x = y = 2.5, its line along z.
    // The edge cubes two steps up and down the edge are outside its 3x3x3
    // region, on no second region's boundary and next to no covered
    // unmerged cube: only their closeness to the line brings them in. The
    // face cube two steps across has its centroid 2 cubes from the line.
    let mut fx = Fixture::boxed();
    let c = fx.select([2, 2, 5], FeatureKind::Edge, [2.5, 2.5, 5.5]);
    fx.isov[c as usize].sharp_line = Some(crate::features::Line {
        point: [2.5, 2.5, 5.5],
        dir: [0.0, 0.0, 1.0],
    });
    let along = [fx.at([2, 2, 7]), fx.at([2, 2, 3])];
    let across = fx.at([4, 2, 5]);
    let off = MergeParams {
        near_line_reach: 0.0,
        ..MergeParams::default()
    };
    let map = fx.merge(&off);
    for &a in &along {
        assert_eq!(map.target[a as usize], None);
    }
    // A reach of one cube takes the edge cubes and leaves the face cube.
    let one = MergeParams {
        near_line_reach: 1.0,
        ..MergeParams::default()
    };
    let map = fx.merge(&one);
    for &a in &along {
        assert_eq!(map.target[a as usize], Some(c), "edge cube {a}");
    }
    assert_eq!(map.target[across as usize], None);
    // The default reach (half the 5x5x5 region) takes the face cube too.
    let map = fx.merge(&MergeParams::default());
    assert_eq!(map.target[across as usize], Some(c));
}

#[test]
fn boundary_facets_of_the_3x3x3_region() {
    let s = [10, 10, 10];
    // Inside the region, on its low x face: facet 0 (x side 0).
    assert_eq!(boundary_facets([9, 10, 10], s), 0b1);
    // Outside, touching the high x face from beyond: facet 0 too.
    assert_eq!(boundary_facets([12, 11, 9], s), 0b1);
    // A corner cube of the region shows three facets.
    assert_eq!(boundary_facets([11, 9, 11], s), 0b10_01_10);
    // The centre and a cube two layers out along a diagonal show none.
    assert_eq!(boundary_facets(s, s), 0);
    assert_eq!(boundary_facets([12, 12, 10], s), 0);
    // Between two regions four apart along x: facets 0 and 1.
    let on_two_boundaries =
        |p, s1, s2| two_boundaries(boundary_facets(p, s1), boundary_facets(p, s2));
    assert!(on_two_boundaries([12, 10, 10], [10, 10, 10], [14, 10, 10]));
    // A single shared facet is not enough.
    assert!(!on_two_boundaries([12, 10, 10], [10, 10, 10], [10, 10, 10]));
}

#[test]
fn mergesharp_merges_with_the_first_covering_cube() {
    let mut fx = Fixture::boxed();
    let c1 = fx.select_1d([2, 2, 4]);
    let c2 = fx.select_1d([2, 2, 6]);
    let map = merge_mergesharp(&fx.input());
    for (a, state) in fx.selection.state.iter().enumerate() {
        let expected = match *state {
            CubeState::Free => None,
            CubeState::Selected => Some(a as u32),
            CubeState::Covered { by } => Some(by),
        };
        assert_eq!(map.target[a], expected);
    }
    // The cube between both regions goes to the one selected first.
    assert_eq!(map.target[fx.at([2, 2, 5]) as usize], Some(c1));
    assert_eq!(map.target[fx.at([2, 2, 7]) as usize], Some(c2));
    assert_eq!(map.target[fx.at([2, 2, 8]) as usize], None);
}

/// The 8 corners of the box as 0D cubes and the middle cube of each of its 12
/// edges as a 1D cube, all located exactly on the feature.
fn box_with_features() -> Fixture {
    let mut fx = Fixture::boxed();
    let ends = [2usize, 8];
    let at = |i: usize| if i == 2 { 2.5 } else { 8.5 };
    for &i in &ends {
        for &j in &ends {
            for &k in &ends {
                fx.select([i, j, k], FeatureKind::Corner, [at(i), at(j), at(k)]);
            }
        }
    }
    for &i in &ends {
        for &j in &ends {
            fx.select([5, i, j], FeatureKind::Edge, [5.5, at(i), at(j)]);
            fx.select([i, 5, j], FeatureKind::Edge, [at(i), 5.5, at(j)]);
            fx.select([i, j, 5], FeatureKind::Edge, [at(i), at(j), 5.5]);
        }
    }
    fx
}

#[test]
fn result_does_not_depend_on_the_thread_count() {
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let fx = box_with_features();
                (fx.merge(&MergeParams::default()), fx.selection.clone())
            })
    };
    let (one, selection) = run(1);
    let (two, _) = run(2);
    assert_eq!(one, two);
    // Every covered cube of this clean box merges.
    for (a, state) in selection.state.iter().enumerate() {
        if *state != CubeState::Free {
            assert!(one.target[a].is_some(), "covered cube {a} unmerged");
        }
    }
}

/// Deterministic noise inside, large values on the grid boundary: every
/// configuration and cubes with up to four vertices occur.
fn noise(seed: u64, n: usize) -> Volume {
    noise_box(seed, [n; 3])
}

/// [`noise`] on a grid of `dims` vertices.
fn noise_box(seed: u64, dims: [usize; 3]) -> Volume {
    let mut s = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    let g = Grid::new(dims, [1.0; 3], [0.0; 3]).unwrap();
    let mut v = Vec::new();
    for k in 0..dims[2] {
        for j in 0..dims[1] {
            for i in 0..dims[0] {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                let r = (s >> 11) as f64 / (1u64 << 53) as f64;
                v.push(if g.is_boundary_vertex(i, j, k) {
                    1.0
                } else {
                    r as f32
                });
            }
        }
    }
    Volume::new(g, v).unwrap()
}

/// A well-spaced selection on `fx`: every fifth free cube, alternately 0D
/// and 1D, located up to 0.6 outside the cube centre.
fn select_every_fifth(fx: &mut Fixture) {
    let g = *fx.volume.grid();
    for a in (0..fx.scan.active.len()).step_by(5) {
        if fx.selection.state[a] != CubeState::Free {
            continue;
        }
        let p = g.cube_coords(fx.scan.active[a]);
        let wobble = |t: usize| ((a * 7 + t * 13) % 11) as f64 / 10.0 - 0.1;
        let loc = [0, 1, 2].map(|t| p[t] as f64 + wobble(t));
        let kind = if a % 2 == 0 {
            FeatureKind::Corner
        } else {
            FeatureKind::Edge
        };
        fx.select(p, kind, loc);
    }
}

#[test]
fn invariants_hold_on_noise() {
    for seed in 1..4u64 {
        let mut fx = Fixture::new(noise(seed, 12), 0.5);
        assert!((0..fx.scan.active.len()).any(|a| fx.dual.entry(a).num_vertices() >= 3));
        select_every_fifth(&mut fx);
        for params in [
            MergeParams::default(),
            MergeParams {
                extended: false,
                ..MergeParams::default()
            },
        ] {
            let map = fx.merge(&params);
            let m = fx.merger();
            let reach = if params.extended { 2 } else { 1 };
            for (a, t) in map.target.iter().enumerate() {
                let a = a as u32;
                if fx.selection.state[a as usize] == CubeState::Selected {
                    assert_eq!(*t, Some(a));
                } else if let Some(t) = *t {
                    assert_eq!(fx.selection.state[t as usize], CubeState::Selected);
                    assert!(m.cube_distance(a, t) <= reach, "seed {seed}: {a} -> {t}");
                }
            }
            assert_eq!(map, fx.merge(&params), "repeatable");
            assert_eq!(map, merge_with(&fx.input(), &params, false), "skipping");
        }
    }
}

/// A box 6 cubes wide and 54 long along `axis` in a 12 x 12 x 60 grid, its
/// corners selected as 0D cubes and every third cube of its edges as 1D
/// cubes, located on the feature with a wobble of up to 0.3.
fn long_box(axis: usize) -> Fixture {
    let mut dims = [12; 3];
    dims[axis] = 60;
    let centre = |t: usize| if t == axis { 29.5 } else { 5.5 };
    let half = |t: usize| if t == axis { 27.0 } else { 3.0 };
    let mut fx = Fixture::new(
        field(dims, |p| {
            (0..3)
                .map(|t| (p[t] - centre(t)).abs() - half(t))
                .fold(f64::MIN, f64::max)
        }),
        0.0,
    );
    let side = |t: usize, hi: bool| {
        let (c, h) = (centre(t), half(t));
        if hi {
            c + h
        } else {
            c - h
        }
    };
    let mut n = 0usize;
    let mut select = |fx: &mut Fixture, cube: [usize; 3], mut loc: [f64; 3], kind| {
        n += 1;
        loc[(n + axis) % 3] += (n % 7) as f64 / 20.0 - 0.15;
        fx.select(cube, kind, loc);
    };
    for corner in 0..8 {
        let hi = [corner & 1 == 1, corner & 2 == 2, corner & 4 == 4];
        let loc = [0, 1, 2].map(|t| side(t, hi[t]));
        select(
            &mut fx,
            loc.map(|x| x.floor() as usize),
            loc,
            FeatureKind::Corner,
        );
    }
    for edge in 0..4 {
        let hi = [edge & 1 == 1, edge & 2 == 2];
        let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
        for k in (5..54).step_by(3) {
            let mut loc = [0.0; 3];
            loc[axis] = k as f64 + 0.5;
            loc[b] = side(b, hi[0]);
            loc[c] = side(c, hi[1]);
            select(
                &mut fx,
                loc.map(|x| x.floor() as usize),
                loc,
                FeatureKind::Edge,
            );
        }
    }
    fx
}

#[test]
fn slabs_side_by_side_give_the_one_run_map() {
    // A halo of one layer is too thin: the slabs must find that out at
    // their cuts and grow their halos until they agree.
    let plan = slabs::Plan {
        halo: 1,
        max_halo: 64,
        selected_per_slab: 8,
        min_core_halos: 4,
        max_halo_share: 1.0,
    };
    for axis in 0..3 {
        let fx = long_box(axis);
        let params = MergeParams::default();
        let (target, report) = slabs::merge_in_slabs(&fx.input(), &params, &plan)
            .expect("slabs within the largest halo");
        assert_eq!(report.axis, axis);
        assert!(report.cuts.len() >= 3, "{report:?}");

        let one_run = merge_in_one_run(&fx.input(), &params, true);
        assert!(one_run.target.iter().filter(|t| t.is_some()).count() > 500);
        assert_eq!(
            MergeMap::from_vertices(&fx.dual, target),
            one_run,
            "{report:?}"
        );
    }
    // On noise a halo of one layer disagrees at some cuts, which must grow.
    for seed in 1..3 {
        let mut fx = Fixture::new(noise_box(seed, [6, 6, 32]), 0.5);
        select_every_fifth(&mut fx);
        let params = MergeParams::default();
        let (target, report) = slabs::merge_in_slabs(&fx.input(), &params, &plan)
            .expect("slabs within the largest halo");
        assert!(
            report.halos.iter().any(|&h| h > 1),
            "seed {seed}: {report:?}"
        );
        let one_run = merge_in_one_run(&fx.input(), &params, true);
        assert_eq!(
            MergeMap::from_vertices(&fx.dual, target),
            one_run,
            "seed {seed}: {report:?}"
        );
    }
}

/// The bottom face of the box: `u` = (5,4,2) covered by c = (4,4,2) and
/// unmerged; its neighbours (6,3,2) and (6,4,2) merged into two selected
/// cubes located at `l2` and `l3`.
fn behind_a_quad(l2: [f64; 3], l3: [f64; 3]) -> (Fixture, u32, u32) {
    let mut fx = Fixture::boxed();
    let c = fx.select_1d([4, 4, 2]);
    fx.select([7, 3, 2], FeatureKind::Edge, l2);
    fx.select([7, 5, 2], FeatureKind::Edge, l3);
    let u = fx.vertex([5, 4, 2]) as u32;
    assert_eq!(
        fx.selection.state[fx.at([5, 4, 2]) as usize],
        CubeState::Covered { by: c }
    );
    (fx, u, c)
}

#[test]
fn a_covered_vertex_left_behind_a_turned_over_triangle_merges_at_last() {
    // (6,3,2) and (6,4,2) move to each other's side: the triangle
    // (u, w(6,3,2), w(6,4,2)) turns over.
    let (fx, u, c) = behind_a_quad([6.5, 5.5, 2.5], [6.5, 3.5, 2.5]);
    let (c2, c3) = (fx.at([7, 3, 2]), fx.at([7, 5, 2]));
    let mut m = fx.merger();
    m.assign(fx.vertex([6, 3, 2]) as u32, c2);
    m.assign(fx.vertex([6, 4, 2]) as u32, c3);
    assert_eq!(m.target(u), None);
    assert!(m.settle_pass(2));
    assert_eq!(m.target(u), Some(c));
    // Nothing turned over: it stays.
    let (fx, u, _) = behind_a_quad([6.5, 3.5, 2.5], [6.5, 4.5, 2.5]);
    let mut m = fx.merger();
    m.assign(fx.vertex([6, 3, 2]) as u32, fx.at([7, 3, 2]));
    m.assign(fx.vertex([6, 4, 2]) as u32, fx.at([7, 5, 2]));
    m.settle_pass(2);
    assert_eq!(m.target(u), None);
}

#[test]
fn a_vertex_covered_by_a_corner_merges_only_with_that_corner() {
    // The box corner cube (2,2,2) selected as 0D, then (2,2,4) on the edge
    // along z as 1D: (2,2,3) lies in both regions, the corner covered it.
    let mut fx = Fixture::boxed();
    let corner = fx.select([2, 2, 2], FeatureKind::Corner, [2.5, 2.5, 2.5]);
    let edge = fx.select_1d([2, 2, 4]);
    let v = fx.vertex([2, 2, 3]) as u32;
    assert_eq!(
        fx.selection.state[fx.at([2, 2, 3]) as usize],
        CubeState::Covered { by: corner }
    );
    let m = fx.merger();
    assert_eq!(m.test_corner_claim(v, edge), Err(Reject::ClaimedByCorner));
    assert_eq!(m.check(v, edge), Err(Reject::ClaimedByCorner));
    assert_eq!(m.test_corner_claim(v, corner), Ok(()));
    // Without the rule the edge cube could take it.
    let free = MergeParams {
        corner_claims: false,
        ..MergeParams::default()
    };
    let m = Merger::new(fx.input(), &free);
    assert_eq!(m.test_corner_claim(v, edge), Ok(()));
    assert_eq!(m.test_connection(v, edge), Ok(()));
    // And the merge gives it to the corner.
    let map = fx.merge(&MergeParams::default());
    assert_eq!(map.vertex_target[v as usize], Some(corner));
}

/// The bottom face z = 2.5 of the box on a grid with `spacing`: the smooth
/// face cube (5,4,2) with its fitted plane, and the 1D cube (4,4,2) that
/// covers it.
fn face_beside_an_edge(spacing: [f64; 3]) -> (Fixture, u32, u32) {
    let boxed = box_volume();
    let grid = Grid::new(boxed.grid().dims(), spacing, [0.0; 3]).unwrap();
    let mut fx = Fixture::new(Volume::new(grid, boxed.values().to_vec()).unwrap(), 3.0);
    // The fixture's centroids are world positions; merging reads the unit grid.
    let unit = |p: [f64; 3]| std::array::from_fn(|t| p[t] / spacing[t]);
    for p in fx.positions.iter_mut() {
        *p = unit(*p);
    }
    for iv in fx.isov.iter_mut() {
        (iv.location, iv.centroid, iv.surface_point) =
            (unit(iv.location), unit(iv.centroid), unit(iv.surface_point));
    }
    let a = fx.at([5, 4, 2]);
    fx.isov[a as usize].normal = Some([0.0, 0.0, -1.0]);
    let v = fx.vertex([5, 4, 2]) as u32;
    assert_eq!(fx.positions[v as usize], [5.5, 4.5, 2.5]);
    let c = fx.select_1d([4, 4, 2]);
    (fx, v, c)
}

#[test]
fn a_face_vertex_merges_only_into_a_vertex_near_its_tangent_plane() {
    let (mut fx, v, c) = face_beside_an_edge([1.0; 3]);
    for (z, ok) in [(2.5, true), (3.4, true), (3.6, false), (1.4, false)] {
        fx.isov[c as usize].location = [4.5, 4.5, z];
        let r = fx.merger().test_tangent_plane(v, c);
        assert_eq!(r.is_ok(), ok, "selected vertex at z = {z}: {r:?}");
    }
    assert_eq!(fx.merger().check(v, c), Err(Reject::OffTangentPlane));
    // Off when the reach is infinite or NaN.
    for reach in [f64::INFINITY, f64::NAN] {
        let off = MergeParams {
            tangent_plane_reach: reach,
            ..MergeParams::default()
        };
        assert_eq!(
            Merger::new(fx.input(), &off).test_tangent_plane(v, c),
            Ok(())
        );
    }
    // A cube without a fitted plane is not tested.
    let a = fx.at([5, 4, 2]);
    fx.isov[a as usize].normal = None;
    assert_eq!(fx.merger().test_tangent_plane(v, c), Ok(()));
}

#[test]
fn the_tangent_plane_reach_is_in_world_units() {
    // Half a cube off the plane along z: 0.5 on a unit grid, 1.25 cubes of
    // the finest axis when z is 2.5 times coarser.
    let (mut fx, v, c) = face_beside_an_edge([1.0; 3]);
    fx.isov[c as usize].location = [4.5, 4.5, 3.0];
    assert_eq!(fx.merger().test_tangent_plane(v, c), Ok(()));
    let (mut fx, v, c) = face_beside_an_edge([1.0, 1.0, 2.5]);
    fx.isov[c as usize].location = [4.5, 4.5, 3.0];
    assert_eq!(
        fx.merger().test_tangent_plane(v, c),
        Err(Reject::OffTangentPlane)
    );
}

#[test]
fn a_cube_with_several_vertices_is_not_tangent_plane_tested() {
    // Two sheets share one cube and one fitted plane: the plane says
    // nothing about either sheet.
    let (mut fx, a, _, c) = ambiguous_pair();
    fx.isov[a as usize].normal = Some([0.0, 0.0, 1.0]);
    fx.isov[c as usize].location = [2.0, 1.0, 9.0];
    let v = fx.dual.first_vertex[a as usize];
    assert_eq!(fx.merger().test_tangent_plane(v, c), Ok(()));
}
