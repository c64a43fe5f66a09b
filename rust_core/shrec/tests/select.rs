//! Selection of 0D and 1D feature cubes (section 7) and MergeSharp's
//! selection (section 5) on small hand-made inputs: the active cubes, their
//! feature kinds and locations are chosen by the test, not computed.

use shrec::features::{CubeState, IsoVertex, Line, Selection};
use shrec::scan::CubeScan;
use shrec::select::{select_feature_cubes, select_mergesharp, SelectParams};
use shrec::{FeatureKind, Grid};

type Cube = [usize; 3];

/// One active cube of a test input.
#[derive(Debug, Clone, Copy)]
struct Spec {
    at: Cube,
    kind: FeatureKind,
    location: [f64; 3],
    centroid: [f64; 3],
    /// Direction of the sharp line of a 1D cube, when the test gives one.
    line: Option<[f64; 3]>,
}

fn centre(c: Cube) -> [f64; 3] {
    c.map(|x| x as f64 + 0.5)
}

fn cube(at: Cube, kind: FeatureKind, location: [f64; 3]) -> Spec {
    Spec {
        at,
        kind,
        location,
        centroid: centre(at),
        line: None,
    }
}

fn edge(at: Cube) -> Spec {
    cube(at, FeatureKind::Edge, centre(at))
}

fn edge_at(at: Cube, location: [f64; 3]) -> Spec {
    cube(at, FeatureKind::Edge, location)
}

/// A 1D cube at its centre whose sharp line has direction `dir`.
fn edge_along(at: Cube, dir: [f64; 3]) -> Spec {
    Spec {
        line: Some(dir),
        ..edge(at)
    }
}

fn smooth(at: Cube) -> Spec {
    cube(at, FeatureKind::Smooth, centre(at))
}

fn corner(at: Cube) -> Spec {
    cube(at, FeatureKind::Corner, centre(at))
}

/// A test input: the grid, the active cubes (sorted by cube id) and their
/// vertices.
struct Input {
    grid: Grid,
    scan: CubeScan,
    isov: Vec<IsoVertex>,
}

impl Input {
    fn new(grid: Grid, specs: &[Spec]) -> Self {
        let mut specs: Vec<(usize, Spec)> = specs
            .iter()
            .map(|s| (grid.cube_index(s.at[0], s.at[1], s.at[2]), *s))
            .collect();
        specs.sort_by_key(|(id, _)| *id);
        let n = specs.len();
        specs.dedup_by_key(|(id, _)| *id);
        assert_eq!(n, specs.len(), "a cube is listed twice");
        let scan = CubeScan::from_parts(
            &grid,
            vec![0; grid.num_cubes()],
            specs.iter().map(|(id, _)| *id).collect(),
        );
        let isov = specs
            .iter()
            .map(|(_, s)| IsoVertex {
                location: s.location,
                kind: s.kind,
                sharp_line: s.line.map(|dir| Line {
                    point: s.location,
                    dir,
                }),
                centroid: s.centroid,
                surface_point: s.centroid,
                normal: None,
            })
            .collect();
        Self { grid, scan, isov }
    }

    /// A one-layer (2D-style) grid with `nx` x `ny` cubes.
    fn flat(nx: usize, ny: usize, specs: &[Spec]) -> Self {
        Self::new(
            Grid::new([nx + 1, ny + 1, 2], [1.0; 3], [0.0; 3]).unwrap(),
            specs,
        )
    }

    fn cubic(n: usize, specs: &[Spec]) -> Self {
        Self::new(Grid::new([n + 1; 3], [1.0; 3], [0.0; 3]).unwrap(), specs)
    }

    fn shrec(&self, params: &SelectParams) -> Selection {
        select_feature_cubes(&self.grid, &self.scan, &self.isov, params)
    }

    fn mergesharp(&self) -> Selection {
        select_mergesharp(&self.grid, &self.scan, &self.isov, &SelectParams::default())
    }

    fn index(&self, c: Cube) -> usize {
        self.scan
            .active_index(self.grid.cube_index(c[0], c[1], c[2]))
            .unwrap_or_else(|| panic!("cube {c:?} is not active"))
    }

    fn coords(&self, a: u32) -> Cube {
        self.grid.cube_coords(self.scan.active[a as usize])
    }

    /// The selected cubes in selection order.
    fn selected(&self, s: &Selection) -> Vec<Cube> {
        s.order.iter().map(|&a| self.coords(a)).collect()
    }

    fn state(&self, s: &Selection, c: Cube) -> CubeState {
        s.state[self.index(c)]
    }

    fn covered_by(&self, c: Cube) -> CubeState {
        CubeState::Covered {
            by: self.index(c) as u32,
        }
    }

    /// Section 7's invariants on any selection.
    fn check_invariants(&self, s: &Selection, params: &SelectParams) {
        let sel: Vec<Cube> = self.selected(s);
        let dist = |a: Cube, b: Cube| (0..3).map(|t| a[t].abs_diff(b[t])).max().unwrap();
        for (i, &a) in sel.iter().enumerate() {
            assert_eq!(self.state(s, a), CubeState::Selected);
            for &b in &sel[i + 1..] {
                assert!(
                    dist(a, b) >= 2,
                    "selected cubes {a:?} and {b:?} share a vertex"
                );
            }
            let v = self.isov[self.index(a)];
            let d = (0..3)
                .map(|t| (v.location[t] - centre(a)[t]).abs())
                .fold(0.0, f64::max);
            assert!(d < params.never_beyond, "{a:?} has its location {d} away");
        }
        let n_selected = s
            .state
            .iter()
            .filter(|x| **x == CubeState::Selected)
            .count();
        assert_eq!(n_selected, sel.len());
        for (a, st) in s.state.iter().enumerate() {
            let c = self.coords(a as u32);
            let first = sel.iter().find(|&&b| dist(b, c) == 1);
            match st {
                CubeState::Covered { by } => assert_eq!(Some(&self.coords(*by)), first),
                CubeState::Free => assert_eq!(first, None, "{c:?} is free but touches {first:?}"),
                CubeState::Selected => {}
            }
        }
    }
}

fn no_final_pass() -> SelectParams {
    SelectParams {
        final_unrestricted_pass: false,
        ..SelectParams::default()
    }
}

/// Checks an avoided configuration: `c` (residue (0,0,0), selected first)
/// and `far` (in a later mod-6 class) form it. Without a separator `far` is
/// rejected by the restricted passes and only the final pass takes it; with
/// the selected separator `sep` (residue (2,0,0)) it is accepted right away.
fn check_avoided(input_of: impl Fn(&[Spec]) -> Input, c: Cube, far: Cube, sep: Cube) {
    let alone = input_of(&[edge(c), edge(far)]);
    let s = alone.shrec(&no_final_pass());
    assert_eq!(alone.selected(&s), vec![c], "{far:?} must be rejected");
    assert_eq!(alone.state(&s, far), CubeState::Free);
    let s = alone.shrec(&SelectParams::default());
    assert_eq!(alone.selected(&s), vec![c, far], "the final pass takes it");
    alone.check_invariants(&s, &SelectParams::default());

    let separated = input_of(&[edge(c), edge(far), edge(sep)]);
    let s = separated.shrec(&no_final_pass());
    assert_eq!(separated.selected(&s), vec![c, sep, far]);
    separated.check_invariants(&s, &no_final_pass());
}

#[test]
fn long_chords_over_a_turning_feature_wait_for_the_final_pass_on_coarse_axes() {
    // (6,6,6) and (6,6,9) are three cubes apart along z, 7.5 world units on
    // 1,1,2.5 spacing; (6,6,9)'s class (0,0,3) comes after (0,0,0).
    let aniso = |specs: &[Spec]| {
        Input::new(
            Grid::new([13; 3], [1.0, 1.0, 2.5], [0.0; 3]).unwrap(),
            specs,
        )
    };
    let (c, far) = ([6, 6, 6], [6, 6, 9]);
    let turning = [
        edge_along(c, [1.0, 0.0, 0.0]),
        edge_along(far, [0.0, 1.0, 0.0]),
    ];
    let input = aniso(&turning);
    let s = input.shrec(&no_final_pass());
    assert_eq!(
        input.selected(&s),
        vec![c],
        "a 90 degree turn over the chord"
    );
    let s = input.shrec(&SelectParams::default());
    assert_eq!(input.selected(&s), vec![c, far], "the final pass takes it");
    input.check_invariants(&s, &SelectParams::default());

    // A straight feature is accepted at once.
    let straight = aniso(&[
        edge_along(c, [1.0, 0.0, 0.0]),
        edge_along(far, [1.0, 0.0, 0.0]),
    ]);
    let s = straight.shrec(&no_final_pass());
    assert_eq!(straight.selected(&s), vec![c, far]);

    // On a unit grid three cubes are the paper's tight packing.
    let unit = Input::cubic(12, &turning);
    let s = unit.shrec(&no_final_pass());
    assert_eq!(unit.selected(&s), vec![c, far]);

    // Near a 0D location the turn is a corner's, not a curve's.
    let near_corner = aniso(&[turning[0], turning[1], corner([9, 6, 6])]);
    let s = near_corner.shrec(&no_final_pass());
    assert_eq!(near_corner.selected(&s), vec![[9, 6, 6], c, far]);

    // The limit is a parameter; 0 turns the rule off.
    let off = SelectParams {
        long_chord_turn_deg: 0.0,
        ..no_final_pass()
    };
    let s = input.shrec(&off);
    assert_eq!(input.selected(&s), vec![c, far]);
}

#[test]
fn configuration_3_2_0_needs_a_separator() {
    check_avoided(|s| Input::flat(19, 19, s), [6, 6, 0], [9, 8, 0], [8, 6, 0]);
    // Mirrored: the configuration is a permutation of absolute differences.
    check_avoided(|s| Input::flat(19, 19, s), [6, 6, 0], [4, 3, 0], [4, 5, 0]);
}

#[test]
fn configurations_3_2_1_and_3_2_2_need_a_separator() {
    check_avoided(|s| Input::cubic(19, s), [6, 6, 6], [9, 8, 7], [8, 6, 6]);
    check_avoided(|s| Input::cubic(19, s), [6, 6, 6], [9, 8, 8], [8, 6, 6]);
    check_avoided(|s| Input::cubic(19, s), [6, 6, 6], [9, 8, 4], [8, 6, 6]);
}

#[test]
fn configuration_5_3_2_needs_a_separator() {
    // The separator (8,6,6) forms the harmless (3,3,2) with (11,9,8).
    check_avoided(|s| Input::cubic(19, s), [6, 6, 6], [11, 9, 8], [8, 6, 6]);
}

#[test]
fn a_selected_cube_outside_the_box_does_not_separate() {
    // (6,10,0) is selected (residue (0,4,0), before (3,2,0)) but lies outside
    // the box spanned by (6,6,0) and (9,8,0).
    let input = Input::flat(
        19,
        19,
        &[edge([6, 6, 0]), edge([9, 8, 0]), edge([6, 10, 0])],
    );
    let s = input.shrec(&no_final_pass());
    assert_eq!(input.selected(&s), vec![[6, 6, 0], [6, 10, 0]]);
}

#[test]
fn covered_cubes_and_locations_in_covered_cubes_are_never_selected() {
    let input = Input::flat(
        19,
        19,
        &[
            edge([6, 6, 0]),
            // Shares a facet with (6,6,0).
            edge([7, 6, 0]),
            // Location in the inactive cube (7,7,0), covered by (6,6,0).
            edge_at([8, 8, 0], [7.5, 7.5, 0.5]),
            // Location in the covered active cube (7,6,0).
            edge_at([8, 6, 0], [7.9, 6.5, 0.5]),
        ],
    );
    let p = SelectParams::default();
    let s = input.shrec(&p);
    assert_eq!(input.selected(&s), vec![[6, 6, 0]]);
    assert_eq!(input.state(&s, [7, 6, 0]), input.covered_by([6, 6, 0]));
    assert_eq!(input.state(&s, [8, 8, 0]), CubeState::Free);
    assert_eq!(input.state(&s, [8, 6, 0]), CubeState::Free);
    input.check_invariants(&s, &p);
}

/// The triangle test of section 7: (6,6,0) and (8,6,0) are selected first;
/// (8,8,0) comes later (its location is farther from its centre, and its
/// class (2,2,0) follows (2,0,0)). The smooth cube (7,7,0) connects all
/// three pairs.
fn triangle_input(spacing: [f64; 3], candidate_location: [f64; 3], link: bool) -> Input {
    let mut specs = vec![
        edge_at([6, 6, 0], [6.5, 6.5, 0.5]),
        edge_at([8, 6, 0], [8.9, 7.4, 0.5]),
        edge_at([8, 8, 0], candidate_location),
    ];
    if link {
        specs.push(smooth([7, 7, 0]));
    }
    Input::new(Grid::new([16, 16, 2], spacing, [0.0; 3]).unwrap(), &specs)
}

#[test]
fn large_angle_triangles_are_rejected() {
    let p = SelectParams::default();
    // Angle 146 degrees at the vertex of (8,6,0): rejected, in every pass.
    let input = triangle_input([1.0; 3], [9.4, 8.1, 0.5], true);
    let s = input.shrec(&p);
    assert_eq!(input.selected(&s), vec![[6, 6, 0], [8, 6, 0]]);
    assert_eq!(input.state(&s, [8, 8, 0]), CubeState::Free);
    input.check_invariants(&s, &p);

    // Largest angle 95 degrees: accepted.
    let input = triangle_input([1.0; 3], [8.2, 9.9, 0.5], true);
    let s = input.shrec(&p);
    assert_eq!(input.selected(&s), vec![[6, 6, 0], [8, 6, 0], [8, 8, 0]]);

    // Without an active cube between them the cubes are not connected and no
    // triangle is formed.
    let input = triangle_input([1.0; 3], [9.4, 8.1, 0.5], false);
    let s = input.shrec(&p);
    assert_eq!(input.selected(&s), vec![[6, 6, 0], [8, 6, 0], [8, 8, 0]]);

    // Angles are measured in world coordinates: squeezing x by 4 turns the
    // 95 degree angle into 142 degrees.
    let input = triangle_input([0.25, 1.0, 1.0], [8.2, 9.9, 0.5], true);
    let s = input.shrec(&p);
    assert_eq!(input.selected(&s), vec![[6, 6, 0], [8, 6, 0]]);

    // The limit is a parameter.
    let lenient = SelectParams {
        max_triangle_angle_deg: 150.0,
        ..SelectParams::default()
    };
    let input = triangle_input([1.0; 3], [9.4, 8.1, 0.5], true);
    let s = input.shrec(&lenient);
    assert_eq!(input.selected(&s).len(), 3);
}

#[test]
fn mod6_order_packs_a_line_tightly() {
    // A straight 1D feature along x through cubes (x, 6, 0), x = 0..=18.
    // (0,0,0) mod 6: x = 0, 6, 12, 18; (1,0,0) and (5,0,0) are covered;
    // (2,0,0): 2, 8, 14; (4,0,0): 4, 10, 16 (each 2 from both neighbours);
    // (3,0,0) covered. Every second cube: spacing 2.
    let specs: Vec<Spec> = (0..=18).map(|x| edge([x, 6, 0])).collect();
    let input = Input::flat(19, 13, &specs);
    let p = SelectParams::default();
    let s = input.shrec(&p);
    let xs: Vec<usize> = input.selected(&s).iter().map(|c| c[0]).collect();
    assert_eq!(xs, vec![0, 6, 12, 18, 2, 8, 14, 4, 10, 16]);
    input.check_invariants(&s, &p);

    // Shifted by one: (0,0,0): 6, 12; (1,0,0): 1; (5,0,0): 17; (2,0,0): 8, 14
    // (2 is covered by 1); (4,0,0): 4, 10 (16 is covered by 17); (3,0,0):
    // all covered.
    let specs: Vec<Spec> = (1..=17).map(|x| edge([x, 6, 0])).collect();
    let input = Input::flat(19, 13, &specs);
    let s = input.shrec(&p);
    let xs: Vec<usize> = input.selected(&s).iter().map(|c| c[0]).collect();
    assert_eq!(xs, vec![6, 12, 1, 17, 8, 14, 4, 10]);
    input.check_invariants(&s, &p);

    // MergeSharp takes the cubes by id when all locations are at their
    // centroids: every second cube from the first.
    let s = input.mergesharp();
    let xs: Vec<usize> = input.selected(&s).iter().map(|c| c[0]).collect();
    assert_eq!(xs, vec![1, 3, 5, 7, 9, 11, 13, 15, 17]);
}

#[test]
fn corner_first_and_the_neighbourhood_rule() {
    let p = SelectParams::default();
    // The 0D cube (6,6,0) is selected first. (8,6,0) is in configuration
    // (2,0,0) with it and its facet neighbour (8,7,0), 2 away from the
    // corner cube and not covered by it, is a 1D feature cube: (8,6,0) is
    // skipped (and so is (8,7,0), for the same reason). (9,6,0), in
    // configuration (3,0,0), is selected and covers both.
    let input = Input::flat(
        19,
        19,
        &[
            corner([6, 6, 0]),
            edge([8, 6, 0]),
            edge([8, 7, 0]),
            edge([9, 6, 0]),
        ],
    );
    let s = input.shrec(&p);
    assert_eq!(input.selected(&s), vec![[6, 6, 0], [9, 6, 0]]);
    assert_eq!(input.state(&s, [8, 6, 0]), input.covered_by([9, 6, 0]));
    assert_eq!(input.state(&s, [8, 7, 0]), input.covered_by([9, 6, 0]));
    input.check_invariants(&s, &p);

    // Without the other 1D feature cube next to it, (8,6,0) is taken first
    // (class (2,0,0) comes before (3,0,0)).
    let input = Input::flat(
        19,
        19,
        &[
            corner([6, 6, 0]),
            edge([8, 6, 0]),
            smooth([8, 7, 0]),
            edge([9, 6, 0]),
        ],
    );
    let s = input.shrec(&p);
    assert_eq!(input.selected(&s), vec![[6, 6, 0], [8, 6, 0]]);
    assert_eq!(input.state(&s, [9, 6, 0]), input.covered_by([8, 6, 0]));

    // The restricted passes select neither cube, each next to the other; the
    // final pass drops the rule near corners with the other restrictions and
    // takes the first of them in cube-id order, which covers the second.
    let input = Input::flat(
        19,
        19,
        &[corner([6, 6, 0]), edge([8, 6, 0]), edge([8, 7, 0])],
    );
    assert_eq!(
        input.selected(&input.shrec(&no_final_pass())),
        vec![[6, 6, 0]]
    );
    let s = input.shrec(&p);
    assert_eq!(input.selected(&s), vec![[6, 6, 0], [8, 6, 0]]);
    assert_eq!(input.state(&s, [8, 7, 0]), input.covered_by([8, 6, 0]));
}

#[test]
fn cubes_near_corners_come_before_other_1d_cubes() {
    // (9,9,0) is within the 7x7x7 subgrid of the corner cube (6,6,0) (cube
    // distance 3); (12,12,0) is not but its class (0,0,0) comes first in the
    // mod-6 order. Both are free of conflicts; the near one is selected
    // before the far one.
    let input = Input::flat(
        19,
        19,
        &[corner([6, 6, 0]), edge([9, 9, 0]), edge([12, 12, 0])],
    );
    let s = input.shrec(&SelectParams::default());
    assert_eq!(input.selected(&s), vec![[6, 6, 0], [9, 9, 0], [12, 12, 0]]);
}

#[test]
fn a_0d_location_selects_the_cube_containing_it() {
    let p = SelectParams::default();
    // The corner point computed by (6,6,0) lies in the active cube (7,6,0):
    // that cube is selected and covers the computing cube.
    let input = Input::flat(
        19,
        19,
        &[
            cube([6, 6, 0], FeatureKind::Corner, [7.3, 6.5, 0.5]),
            smooth([7, 6, 0]),
        ],
    );
    let s = input.shrec(&p);
    assert_eq!(input.selected(&s), vec![[7, 6, 0]]);
    assert_eq!(input.state(&s, [6, 6, 0]), input.covered_by([7, 6, 0]));

    // The point lies in the inactive cube (5,7,0): the active cube whose
    // centre is closest (L-infinity) is (4,7,0) at 0.8; (5,8,0) is at 0.9
    // and the computing cube at 1.2.
    let input = Input::flat(
        19,
        19,
        &[
            cube([6, 6, 0], FeatureKind::Corner, [5.3, 7.6, 0.5]),
            smooth([4, 7, 0]),
            smooth([5, 8, 0]),
        ],
    );
    let s = input.shrec(&p);
    assert_eq!(input.selected(&s), vec![[4, 7, 0]]);
    assert_eq!(input.state(&s, [5, 8, 0]), input.covered_by([4, 7, 0]));
    assert_eq!(input.state(&s, [6, 6, 0]), CubeState::Free);
}

#[test]
fn distance_passes_prefer_locations_close_to_their_cube() {
    // (6,6,0) comes first in the mod-6 order but its location is 0.9 from
    // its centre; (7,6,0)'s is at its centre.
    let input = Input::flat(
        19,
        19,
        &[edge_at([6, 6, 0], [5.6, 6.5, 0.5]), edge([7, 6, 0])],
    );
    let s = input.shrec(&SelectParams::default());
    assert_eq!(input.selected(&s), vec![[7, 6, 0]]);
    assert_eq!(input.state(&s, [6, 6, 0]), input.covered_by([7, 6, 0]));

    // A single unlimited pass follows the mod-6 order only.
    let single = SelectParams {
        distance_passes: vec![f64::INFINITY],
        ..SelectParams::default()
    };
    let s = input.shrec(&single);
    assert_eq!(input.selected(&s), vec![[6, 6, 0]]);

    // The same holds for 0D feature cubes.
    let input = Input::flat(
        19,
        19,
        &[
            cube([6, 6, 0], FeatureKind::Corner, [5.6, 6.5, 0.5]),
            corner([7, 6, 0]),
        ],
    );
    let s = input.shrec(&SelectParams::default());
    assert_eq!(input.selected(&s), vec![[7, 6, 0]]);
}

#[test]
fn locations_1_5_away_are_never_selected() {
    let p = SelectParams::default();
    for kind in [FeatureKind::Edge, FeatureKind::Corner] {
        let at = [6, 6, 0];
        let input = Input::flat(19, 19, &[cube(at, kind, [8.0, 6.5, 0.5])]);
        assert!(input.shrec(&p).order.is_empty(), "{kind:?} at 1.5");
        let input = Input::flat(19, 19, &[cube(at, kind, [7.99, 6.5, 0.5])]);
        assert_eq!(
            input.selected(&input.shrec(&p)),
            vec![at],
            "{kind:?} at 1.49"
        );
        let input = Input::flat(19, 19, &[cube(at, kind, [f64::NAN, 6.5, 0.5])]);
        assert!(input.shrec(&p).order.is_empty(), "{kind:?} at NaN");
    }
    // Smooth cubes are never selected at all.
    let input = Input::flat(19, 19, &[smooth([6, 6, 0])]);
    assert!(input.shrec(&p).order.is_empty());
}

#[test]
fn mergesharp_sorts_by_distance_to_the_centroid() {
    let mut far = edge_at([6, 6, 0], [6.8, 6.5, 0.5]);
    far.centroid = [6.5, 6.5, 0.5];
    let near = edge_at([7, 6, 0], [7.6, 6.5, 0.5]);
    // 0D cubes come first even when farther from their centroid.
    let mut c0 = cube([12, 6, 0], FeatureKind::Corner, [12.5, 6.5, 0.5]);
    c0.centroid = [12.5, 7.4, 0.5];
    let input = Input::flat(19, 19, &[far, near, c0, edge([13, 6, 0])]);
    let s = input.mergesharp();
    assert_eq!(input.selected(&s), vec![[12, 6, 0], [7, 6, 0]]);
    assert_eq!(input.state(&s, [6, 6, 0]), input.covered_by([7, 6, 0]));
    assert_eq!(input.state(&s, [13, 6, 0]), input.covered_by([12, 6, 0]));
    input.check_invariants(&s, &SelectParams::default());
}

#[test]
fn mergesharp_applies_the_triangle_test() {
    // Same geometry as the SHREC triangle test; MergeSharp sorts by distance
    // to the centroid (the cube centres here), so (6,6,0) then (8,6,0) then
    // (8,8,0), which makes the 146 degree triangle.
    let mut input = triangle_input([1.0; 3], [9.4, 8.1, 0.5], true);
    let c = input.index([8, 8, 0]);
    input.isov[c].centroid = [8.5, 8.6, 0.5];
    let s = input.mergesharp();
    assert_eq!(input.selected(&s), vec![[6, 6, 0], [8, 6, 0]]);
}

/// A deterministic pseudo-random generator (64-bit LCG).
struct Lcg(u64);

impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// Two spherical shells of active cubes, mostly 1D feature cubes with
/// jittered locations, a few 0D and smooth cubes: every mod-6 class has
/// enough candidates to be evaluated in parallel.
fn shells(n: usize) -> Input {
    let mut rng = Lcg(0x5EED);
    let c = n as f64 / 2.0;
    let mut specs = Vec::new();
    for z in 0..n {
        for y in 0..n {
            for x in 0..n {
                let p = centre([x, y, z]);
                let r = ((p[0] - c).powi(2) + (p[1] - c).powi(2) + (p[2] - c).powi(2)).sqrt();
                if (r - 0.45 * n as f64).abs() > 1.0 && (r - 0.22 * n as f64).abs() > 1.0 {
                    continue;
                }
                let u = rng.unit();
                let kind = if u < 0.02 {
                    FeatureKind::Corner
                } else if u < 0.85 {
                    FeatureKind::Edge
                } else {
                    FeatureKind::Smooth
                };
                let jitter = if rng.unit() < 0.6 { 0.45 } else { 1.4 };
                let location = p.map(|v| v + jitter * (2.0 * rng.unit() - 1.0));
                specs.push(cube([x, y, z], kind, location));
            }
        }
    }
    Input::new(
        Grid::new([n + 1; 3], [1.0, 0.8, 1.2], [2.0, -1.0, 0.5]).unwrap(),
        &specs,
    )
}

#[test]
fn result_does_not_depend_on_the_number_of_threads() {
    let input = shells(56);
    assert!(
        input.isov.len() > 15_000,
        "{} active cubes",
        input.isov.len()
    );
    let p = SelectParams::default();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| input.shrec(&p))
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two);
    assert!(one.order.len() > 500, "{} selected", one.order.len());
    input.check_invariants(&one, &p);
    let ms = input.mergesharp();
    input.check_invariants(
        &ms,
        &SelectParams {
            never_beyond: f64::INFINITY,
            ..SelectParams::default()
        },
    );
}
