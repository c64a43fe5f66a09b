//! Merging (section 8) inside a hand-assembled pipeline: a box whose feature
//! cubes are located exactly on its corners and edges, merged, then the dual
//! quadrilaterals collapsed through the merge map (section 10). The result
//! must be a closed, consistently oriented 2-manifold of genus 0 that keeps
//! every selected feature vertex.

use shrec::dual::{quads, triangulate, DualVertices};
use shrec::features::{CubeState, IsoVertex, MergeMap, Selection};
use shrec::merge::{merge, MergeInput, MergeParams};
use shrec::scan::CubeScan;
use shrec::{FeatureKind, Grid, Volume};
use std::collections::HashMap;

/// An axis-aligned box `lo..hi` as the zero set of `max_t(|x_t - c_t| - h_t)`.
struct BoxCase {
    lo: [f64; 3],
    hi: [f64; 3],
    volume: Volume,
}

impl BoxCase {
    fn new(dims: [usize; 3], lo: [f64; 3], hi: [f64; 3]) -> Self {
        let g = Grid::new(dims, [1.0; 3], [0.0; 3]).unwrap();
        let mut v = Vec::with_capacity(g.num_vertices());
        for k in 0..dims[2] {
            for j in 0..dims[1] {
                for i in 0..dims[0] {
                    let p = g.position(i, j, k);
                    let d = (0..3)
                        .map(|t| (p[t] - 0.5 * (lo[t] + hi[t])).abs() - 0.5 * (hi[t] - lo[t]))
                        .fold(f64::NEG_INFINITY, f64::max);
                    v.push(d as f32);
                }
            }
        }
        Self {
            lo,
            hi,
            volume: Volume::new(g, v).unwrap(),
        }
    }

    /// Index of the cubes containing the low and high planes along axis t.
    fn planes(&self, t: usize) -> [usize; 2] {
        [self.lo[t].floor() as usize, self.hi[t].floor() as usize]
    }

    /// The box coordinate of plane `side` along axis t.
    fn plane(&self, t: usize, side: usize) -> f64 {
        if side == 0 {
            self.lo[t]
        } else {
            self.hi[t]
        }
    }
}

struct Pipeline {
    scan: CubeScan,
    dual: DualVertices,
    isov: Vec<IsoVertex>,
    selection: Selection,
    positions: Vec<[f64; 3]>,
}

/// Vertex locations by hand: a cube cut by one box plane is smooth at its
/// centroid, one cut by two planes lies on the box edge, one cut by three on
/// the box corner. Selected: the 8 corner cubes (0D), then cubes every third
/// step along each box edge (1D), starting three steps from a corner and
/// staying two steps from the far corner.
fn pipeline(case: &BoxCase) -> Pipeline {
    let grid = case.volume.grid();
    let scan = CubeScan::new(&case.volume, 0.0);
    let dual = DualVertices::new(grid, &scan, true).unwrap();
    let centroids = dual.centroids(&case.volume, &scan, 0.0);
    let mut isov = Vec::with_capacity(scan.active.len());
    for (a, &cube) in scan.active.iter().enumerate() {
        assert_eq!(dual.entry(a).num_vertices(), 1);
        let c = grid.cube_coords(cube);
        let mut location = centroids[dual.first_vertex[a] as usize];
        let mut planes = 0;
        for t in 0..3 {
            if let Some(side) = case.planes(t).iter().position(|&p| p == c[t]) {
                location[t] = case.plane(t, side);
                planes += 1;
            }
        }
        let kind = match planes {
            1 => FeatureKind::Smooth,
            2 => FeatureKind::Edge,
            3 => FeatureKind::Corner,
            _ => panic!("active cube {c:?} cut by {planes} box planes"),
        };
        isov.push(IsoVertex {
            location,
            kind,
            sharp_line: None,
            centroid: centroids[dual.first_vertex[a] as usize],
            surface_point: centroids[dual.first_vertex[a] as usize],
            normal: None,
        });
    }
    let positions = (0..dual.num_vertices())
        .map(|v| isov[dual.vertex_cube[v] as usize].location)
        .collect();

    let mut selected: Vec<[usize; 3]> = Vec::new();
    for i in case.planes(0) {
        for j in case.planes(1) {
            for k in case.planes(2) {
                selected.push([i, j, k]);
            }
        }
    }
    for t in 0..3 {
        let [lo, hi] = case.planes(t);
        let (u, w) = ((t + 1) % 3, (t + 2) % 3);
        for pu in case.planes(u) {
            for pw in case.planes(w) {
                let mut s = lo + 3;
                while s + 2 <= hi {
                    let mut c = [0; 3];
                    c[t] = s;
                    c[u] = pu;
                    c[w] = pw;
                    selected.push(c);
                    s += 3;
                }
            }
        }
    }
    let mut selection = Selection {
        state: vec![CubeState::Free; scan.active.len()],
        order: Vec::new(),
    };
    let cd = grid.cube_dims();
    for c in selected {
        let a = scan
            .active_index(grid.cube_index(c[0], c[1], c[2]))
            .unwrap();
        assert_eq!(selection.state[a], CubeState::Free, "{c:?} already covered");
        selection.state[a] = CubeState::Selected;
        selection.order.push(a as u32);
        for dz in 0..3 {
            for dy in 0..3 {
                for dx in 0..3 {
                    let q = [c[0] + dx, c[1] + dy, c[2] + dz];
                    if q.contains(&0) || (0..3).any(|t| q[t] > cd[t]) {
                        continue;
                    }
                    let cube = grid.cube_index(q[0] - 1, q[1] - 1, q[2] - 1);
                    if let Some(n) = scan.active_index(cube) {
                        if selection.state[n] == CubeState::Free {
                            selection.state[n] = CubeState::Covered { by: a as u32 };
                        }
                    }
                }
            }
        }
    }
    Pipeline {
        scan,
        dual,
        isov,
        selection,
        positions,
    }
}

impl Pipeline {
    fn input<'a>(&'a self, grid: &'a Grid) -> MergeInput<'a> {
        MergeInput {
            grid,
            scan: &self.scan,
            dual: &self.dual,
            isov: &self.isov,
            selection: &self.selection,
            vertex_positions: &self.positions,
        }
    }

    /// Section 10's collapse: every vertex of a mapped cube becomes the
    /// (first) vertex of its selected cube, located at that cube's location.
    fn collapse(&self, case: &BoxCase, map: &MergeMap) -> (Vec<[f64; 3]>, Vec<[u32; 3]>) {
        let rep = |v: u32| match map.target[self.dual.vertex_cube[v as usize] as usize] {
            Some(t) => self.dual.first_vertex[t as usize],
            None => v,
        };
        let positions: Vec<[f64; 3]> = (0..self.dual.num_vertices() as u32)
            .map(|v| {
                let a = self.dual.vertex_cube[v as usize] as usize;
                match map.target[a] {
                    Some(t) => self.isov[t as usize].location,
                    None => self.positions[v as usize],
                }
            })
            .collect();
        let polys: Vec<[u32; 4]> = quads(&case.volume, &self.scan, &self.dual)
            .into_iter()
            .map(|q| q.map(rep))
            .collect();
        let triangles = triangulate(&polys, &positions, false);
        (positions, triangles)
    }
}

/// Panics unless every undirected edge lies in exactly two triangles that
/// use it in opposite directions; returns (vertices, edges, faces).
fn assert_closed_manifold(triangles: &[[u32; 3]]) -> (usize, usize, usize) {
    let mut uses: HashMap<(u32, u32), (usize, usize)> = HashMap::new();
    for t in triangles {
        assert!(
            t[0] != t[1] && t[1] != t[2] && t[0] != t[2],
            "degenerate {t:?}"
        );
        for w in 0..3 {
            let (a, b) = (t[w], t[(w + 1) % 3]);
            let e = uses.entry((a.min(b), a.max(b))).or_default();
            if a < b {
                e.0 += 1;
            } else {
                e.1 += 1;
            }
        }
    }
    for (e, &(forward, backward)) in &uses {
        assert_eq!(
            (forward, backward),
            (1, 1),
            "edge {e:?} used {forward} times forward and {backward} backward"
        );
    }
    let mut vertices: Vec<u32> = triangles.iter().flatten().copied().collect();
    vertices.sort_unstable();
    vertices.dedup();
    (vertices.len(), uses.len(), triangles.len())
}

fn check_case(case: &BoxCase, params: &MergeParams) {
    let grid = *case.volume.grid();
    let p = pipeline(case);
    let map = merge(&p.input(&grid), params);
    for (a, state) in p.selection.state.iter().enumerate() {
        match *state {
            CubeState::Selected => assert_eq!(map.target[a], Some(a as u32)),
            CubeState::Covered { .. } => {}
            CubeState::Free => {}
        }
        if let Some(t) = map.target[a] {
            assert_eq!(p.selection.state[t as usize], CubeState::Selected);
        }
    }
    let covered = p
        .selection
        .state
        .iter()
        .filter(|s| matches!(s, CubeState::Covered { .. }))
        .count();
    let unmerged_covered = p
        .selection
        .state
        .iter()
        .zip(&map.target)
        .filter(|(s, t)| matches!(s, CubeState::Covered { .. }) && t.is_none())
        .count();
    assert_eq!(
        unmerged_covered, 0,
        "{unmerged_covered} of {covered} covered cubes left unmerged"
    );
    // Every cube on a box edge or corner merges, so the feature lines are
    // made of selected vertices only.
    for (a, v) in p.isov.iter().enumerate() {
        if v.kind != FeatureKind::Smooth {
            assert!(map.target[a].is_some(), "feature cube {a} unmerged");
        }
    }

    let (positions, triangles) = p.collapse(case, &map);
    let (v, e, f) = assert_closed_manifold(&triangles);
    assert_eq!(v as i64 - e as i64 + f as i64, 2, "Euler characteristic");
    // The eight corners are mesh vertices.
    let used: Vec<[f64; 3]> = {
        let mut ids: Vec<u32> = triangles.iter().flatten().copied().collect();
        ids.sort_unstable();
        ids.dedup();
        ids.iter().map(|&i| positions[i as usize]).collect()
    };
    for i in 0..2 {
        for j in 0..2 {
            for k in 0..2 {
                let corner = [case.plane(0, i), case.plane(1, j), case.plane(2, k)];
                assert!(used.contains(&corner), "corner {corner:?} missing");
            }
        }
    }
    // Every triangle faces outward: its normal points away from the centre.
    let centre = [0, 1, 2].map(|t| 0.5 * (case.lo[t] + case.hi[t]));
    for t in &triangles {
        let [a, b, c] = t.map(|i| positions[i as usize]);
        let u = [0, 1, 2].map(|s| b[s] - a[s]);
        let w = [0, 1, 2].map(|s| c[s] - a[s]);
        let n = [
            u[1] * w[2] - u[2] * w[1],
            u[2] * w[0] - u[0] * w[2],
            u[0] * w[1] - u[1] * w[0],
        ];
        let m = [0, 1, 2].map(|s| (a[s] + b[s] + c[s]) / 3.0 - centre[s]);
        assert!(
            n[0] * m[0] + n[1] * m[1] + n[2] * m[2] > 0.0,
            "triangle {t:?} faces inward"
        );
    }
}

#[test]
fn merged_cube_is_closed_and_manifold() {
    let case = BoxCase::new([12; 3], [2.5; 3], [8.5; 3]);
    check_case(&case, &MergeParams::default());
}

#[test]
fn merged_uneven_box_is_closed_and_manifold() {
    // Edges of different lengths leave gaps that only extended merging fills
    // (a (4,0,0) configuration along x) and off-centre planes.
    let case = BoxCase::new([16, 14, 13], [2.3, 2.7, 1.6], [12.6, 10.2, 10.4]);
    check_case(&case, &MergeParams::default());
}
