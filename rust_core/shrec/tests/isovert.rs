//! Gradient selection (section 9), isosurface vertex locations (section 6),
//! recomputation after selection and the dual contouring baseline, on small
//! hand-made inputs.

use shrec::dual::DualVertices;
use shrec::features::{CubeState, IsoVertex, Line, Selection};
use shrec::gradient::{GradientPlane, GradientSelector};
use shrec::isovert::{
    compute_isovertices, dual_contouring_positions, locate_isovertices, plane_locations,
    recompute_after_selection, swap_locations, IsovertParams,
};
use shrec::scan::CubeScan;
use shrec::{Error, FeatureKind, Gradients, Grid, Volume};
use std::collections::BTreeSet;

/// Scalars and exact gradients of `f`, which returns (value, world gradient)
/// at a world point.
fn sample(grid: Grid, f: impl Fn([f64; 3]) -> (f64, [f64; 3])) -> (Volume, Gradients) {
    let d = grid.dims();
    let mut values = Vec::with_capacity(grid.num_vertices());
    let mut grads = Vec::with_capacity(grid.num_vertices());
    for k in 0..d[2] {
        for j in 0..d[1] {
            for i in 0..d[0] {
                let (v, g) = f(grid.position(i, j, k));
                values.push(v as f32);
                grads.push(g.map(|x| x as f32));
            }
        }
    }
    let gradients = Gradients::new(&grid, grads).unwrap();
    (Volume::new(grid, values).unwrap(), gradients)
}

fn unit_grid(n: usize) -> Grid {
    Grid::new([n; 3], [1.0; 3], [0.0; 3]).unwrap()
}

fn selected_vertices(
    volume: &Volume,
    gradients: &Gradients,
    cube: [usize; 3],
) -> (BTreeSet<[usize; 3]>, Vec<GradientPlane>) {
    let grid = volume.grid();
    let mut selector = GradientSelector::new(volume, gradients, 0.0, 3).unwrap();
    let mut planes = Vec::new();
    selector.select(grid.cube_index(cube[0], cube[1], cube[2]), &mut planes);
    let set: BTreeSet<[usize; 3]> = planes
        .iter()
        .map(|p| grid.vertex_coords(p.vertex))
        .collect();
    assert_eq!(set.len(), planes.len(), "one plane per vertex");
    (set, planes)
}

/// The wedge max(x - 2.3, z - 3.7): around cube (2, 2, 2) the active edges
/// cross the plane x = 2.3, except in the facet neighbour above, where the
/// z-edges at x = 2 cross the plane z = 3.7, which misses the 2 x 2 x 2 box
/// [1.5, 3.5]^3 around the cube.
#[test]
fn gradient_selection_on_a_wedge() {
    let wedge = |p: [f64; 3]| {
        let (a, b) = (p[0] - 2.3, p[2] - 3.7);
        if a >= b {
            (a, [1.0, 0.0, 0.0])
        } else {
            (b, [0.0, 0.0, 1.0])
        }
    };
    let (volume, gradients) = sample(unit_grid(7), wedge);
    let (got, planes) = selected_vertices(&volume, &gradients, [2, 2, 2]);

    // Endpoints x in {2, 3} of the x-edges of the cube and its facet
    // neighbours (none in the neighbours along x): a plus shape in (y, z),
    // without z = 4, where the x-edges of the upper neighbour are inactive.
    let mut want = BTreeSet::new();
    for x in [2, 3] {
        for y in 1..=4 {
            for z in 1..=4 {
                let along_y = (2..=3).contains(&z);
                let along_z = (2..=3).contains(&y);
                if (along_y || along_z) && z != 4 {
                    want.insert([x, y, z]);
                }
            }
        }
    }
    assert_eq!(want.len(), 20);
    assert_eq!(got, want);
    for p in &planes {
        assert_eq!(p.gradient, [1.0, 0.0, 0.0]);
        assert!(p.value_at([2.3, 0.0, 0.0]).abs() < 1e-6);
    }
    // (2, 2, 4) and (2, 3, 4) end active z-edges of the upper neighbour but
    // their plane z = 3.7 misses the box.
    let grid = volume.grid();
    for v in [[2, 2, 4], [2, 3, 4]] {
        let below = volume.value(v[0], v[1], v[2] - 1);
        let here = volume.value(v[0], v[1], v[2]);
        assert!(below < 0.0 && here >= 0.0, "an active edge ends at {v:?}");
        let id = grid.vertex_index(v[0], v[1], v[2]);
        assert_eq!(gradients.get(id), Some([0.0, 0.0, 1.0]));
    }
}

/// Missing gradients are skipped, planes are tested against the box, and
/// vertices outside the seven cubes are never candidates.
#[test]
fn gradient_selection_skips_missing_and_distant_planes() {
    let grid = unit_grid(6);
    let (volume, mut gradients) = sample(grid, |p| (p[0] - 2.3, [1.0, 0.0, 0.0]));
    let mut g = gradients.values().to_vec();
    let at = |i, j, k| grid.vertex_index(i, j, k);
    g[at(3, 3, 3)] = [0.0; 3]; // missing
    g[at(2, 2, 2)] = [0.0, 0.0, 0.1]; // plane 0.1 (z - 2) - 0.3 = 0: z = 5
    g[at(2, 1, 2)] = [0.0, 0.0, 1.0]; // plane z = 2.3: inside the box
    gradients = Gradients::new(&grid, g).unwrap();
    let (got, planes) = selected_vertices(&volume, &gradients, [2, 2, 2]);
    assert_eq!(got.len(), 24 - 2);
    assert!(!got.contains(&[3, 3, 3]));
    assert!(!got.contains(&[2, 2, 2]));
    assert!(got.contains(&[2, 1, 2]));
    // (2, 2, 0) ends an active edge and its plane meets the box, but it is
    // not a vertex of the cube or of a facet neighbour.
    assert!(!got.contains(&[2, 2, 0]));
    assert!(!got.contains(&[2, 1, 1]));
    let tilted = planes.iter().find(|p| p.vertex == at(2, 1, 2)).unwrap();
    assert_eq!(tilted.gradient, [0.0, 0.0, 1.0]);
}

/// World gradients become unit-grid gradients by multiplying with the spacing.
#[test]
fn gradient_planes_are_in_unit_grid_coordinates() {
    let grid = Grid::new([6; 3], [2.0, 1.0, 0.5], [1.0, -3.0, 0.25]).unwrap();
    // x_world = 1 + 2 q: the plane x_world = 5.6 is q = 2.3.
    let (volume, gradients) = sample(grid, |p| (p[0] - 5.6, [1.0, 0.0, 0.0]));
    let (got, planes) = selected_vertices(&volume, &gradients, [2, 2, 2]);
    assert_eq!(got.len(), 24);
    for p in &planes {
        assert_eq!(p.gradient, [2.0, 0.0, 0.0]);
        assert!(p.value_at([2.3, 7.0, -1.0]).abs() < 1e-5);
    }
}

#[test]
fn neighbourhoods_other_than_3_5_7_9_are_refused() {
    let (volume, gradients) = sample(unit_grid(4), |p| (p[0] - 1.5, [1.0, 0.0, 0.0]));
    for k in [5, 7, 9] {
        assert!(
            GradientSelector::new(&volume, &gradients, 0.0, k).is_ok(),
            "{k}"
        );
    }
    let e = GradientSelector::new(&volume, &gradients, 0.0, 4).unwrap_err();
    assert_eq!(e, Error::UnsupportedNeighbourhood { k: 4 });
    assert_eq!(
        e.to_string(),
        "gradient neighbourhood k = 4 is not supported: k must be 3, 5, 7 or 9 (section 11)"
    );
    let scan = CubeScan::new(&volume, 0.0);
    let at = |k: usize| {
        let params = IsovertParams {
            neighbourhood: k,
            ..IsovertParams::default()
        };
        compute_isovertices(&volume, &gradients, &scan, &params)
    };
    assert_eq!(
        at(11).unwrap_err(),
        Error::UnsupportedNeighbourhood { k: 11 }
    );
    // On a plane every neighbourhood finds the same smooth locations.
    assert_eq!(at(7).unwrap(), at(3).unwrap());
}

#[test]
fn params_default_and_round_trip() {
    let p = IsovertParams::default();
    assert_eq!(p.singular_value_threshold, 0.1);
    assert_eq!(p.neighbourhood, 3);
    assert_eq!(p.max_outside, 1.0);
    let json = serde_json::to_string(&p).unwrap();
    assert_eq!(serde_json::from_str::<IsovertParams>(&json).unwrap(), p);
    let partial: IsovertParams = serde_json::from_str(r#"{"isovalue": 2.5}"#).unwrap();
    assert_eq!(partial.isovalue, 2.5);
    assert_eq!(partial.singular_value_threshold, 0.1);
}

// ---------------------------------------------------------------------------
// The box max(|x - cx|, |y - cy|, |z - cz|) - r with exact gradients.

struct BoxField {
    centre: [f64; 3],
    half: f64,
}

impl BoxField {
    fn eval(&self, p: [f64; 3]) -> (f64, [f64; 3]) {
        let d = [0, 1, 2].map(|t| p[t] - self.centre[t]);
        let mut a = 0;
        for t in 1..3 {
            if d[t].abs() > d[a].abs() {
                a = t;
            }
        }
        let mut g = [0.0; 3];
        g[a] = d[a].signum();
        (d[a].abs() - self.half, g)
    }

    fn corners(&self) -> Vec<[f64; 3]> {
        (0..8)
            .map(|c| {
                [0, 1, 2].map(|t| {
                    let s = if (c >> t) & 1 == 1 { 1.0 } else { -1.0 };
                    self.centre[t] + s * self.half
                })
            })
            .collect()
    }

    /// The 12 edges as (start corner, end corner) in world coordinates.
    fn edges(&self) -> Vec<([f64; 3], [f64; 3])> {
        let c = self.corners();
        let mut out = Vec::new();
        for a in 0..8usize {
            for t in 0..3 {
                if (a >> t) & 1 == 0 {
                    out.push((c[a], c[a | (1 << t)]));
                }
            }
        }
        out
    }
}

/// Does the segment from `a` to `b` meet the closed box [lo, hi]? (slabs)
fn segment_meets_box(a: [f64; 3], b: [f64; 3], lo: [f64; 3], hi: [f64; 3]) -> bool {
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for t in 0..3 {
        let d = b[t] - a[t];
        if d == 0.0 {
            if a[t] < lo[t] || a[t] > hi[t] {
                return false;
            }
        } else {
            let (mut s0, mut s1) = ((lo[t] - a[t]) / d, (hi[t] - a[t]) / d);
            if s0 > s1 {
                std::mem::swap(&mut s0, &mut s1);
            }
            t0 = t0.max(s0);
            t1 = t1.min(s1);
        }
    }
    t0 <= t1
}

fn distance_to_line(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let u = [0, 1, 2].map(|t| b[t] - a[t]);
    let w = [0, 1, 2].map(|t| p[t] - a[t]);
    let uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
    let s = (w[0] * u[0] + w[1] * u[1] + w[2] * u[2]) / uu;
    let r = [0, 1, 2].map(|t| w[t] - s * u[t]);
    (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt()
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

/// Plain dual contouring puts every single-vertex cube's vertex on the box:
/// exactly on the corner a cube contains, on the line of an edge a cube
/// meets, on the surface everywhere.
fn check_dc_on_box(spacing: [f64; 3], origin: [f64; 3], field: BoxField) {
    let grid = Grid::new([14; 3], spacing, origin).unwrap();
    // The box faces must not fall on grid planes, or gradients tie.
    for c in field.corners() {
        for x in grid.world_to_grid(c) {
            assert!((x - x.round()).abs() > 0.05, "face on a grid plane: {x}");
        }
    }
    let (volume, gradients) = sample(grid, |p| field.eval(p));
    let scan = CubeScan::new(&volume, 0.0);
    let dv = DualVertices::new(&grid, &scan, true).unwrap();
    let params = IsovertParams::default();
    let positions = dual_contouring_positions(&volume, &gradients, &scan, &dv, &params).unwrap();
    assert_eq!(positions.len(), dv.num_vertices());

    let corners = field.corners();
    let edges = field.edges();
    let (mut corner_checks, mut edge_checks) = (0, 0);
    for (a, &cube) in scan.active.iter().enumerate() {
        assert_eq!(
            dv.entry(a).num_vertices(),
            1,
            "a box needs one vertex per cube"
        );
        let p = positions[dv.first_vertex[a] as usize];
        let c = grid.cube_coords(cube);
        let lo = grid.position(c[0], c[1], c[2]);
        let hi = grid.position(c[0] + 1, c[1] + 1, c[2] + 1);
        let inside = |q: [f64; 3]| (0..3).all(|t| q[t] >= lo[t] && q[t] <= hi[t]);
        // On the surface: L-infinity distance to the centre is the half size.
        let (value, _) = field.eval(p);
        assert!(
            value.abs() < 1e-6,
            "cube {c:?}: {p:?} is {value} off the box"
        );
        if let Some(k) = corners.iter().find(|&&k| inside(k)) {
            assert!(
                dist(p, *k) < 1e-6,
                "cube {c:?}: {p:?} is not the corner {k:?}"
            );
            corner_checks += 1;
        } else if let Some((s, e)) = edges
            .iter()
            .find(|(s, e)| segment_meets_box(*s, *e, lo, hi))
        {
            let d = distance_to_line(p, *s, *e);
            assert!(
                d < 1e-6,
                "cube {c:?}: {p:?} is {d} off the edge {s:?}-{e:?}"
            );
            edge_checks += 1;
        }
    }
    assert_eq!(corner_checks, 8);
    assert!(edge_checks >= 12 * 4, "only {edge_checks} edge cubes");
}

#[test]
fn dual_contouring_puts_vertices_on_box_corners_and_edges() {
    check_dc_on_box(
        [1.0; 3],
        [0.0; 3],
        BoxField {
            centre: [6.37, 6.71, 6.13],
            half: 3.52,
        },
    );
}

#[test]
fn dual_contouring_on_an_anisotropic_grid() {
    check_dc_on_box(
        [0.8, 1.1, 1.35],
        [-2.0, 0.5, 1.0],
        BoxField {
            centre: [3.23, 8.05, 9.6],
            half: 3.7,
        },
    );
}

/// On the box, section 6.1 classifies the cubes holding a box corner as
/// corners at exactly that corner.
#[test]
fn box_corner_cubes_are_0d_feature_cubes() {
    let grid = Grid::new([14; 3], [0.9, 1.2, 1.05], [0.3, -0.2, 0.1]).unwrap();
    let field = BoxField {
        centre: [6.2, 7.3, 6.9],
        half: 3.6,
    };
    let (volume, gradients) = sample(grid, |p| field.eval(p));
    let scan = CubeScan::new(&volume, 0.0);
    let iv = compute_isovertices(&volume, &gradients, &scan, &IsovertParams::default()).unwrap();
    assert_eq!(iv.len(), scan.active.len());
    let mut found = 0;
    for k in field.corners() {
        let q = grid.world_to_grid(k);
        let cube = grid.cube_index(q[0] as usize, q[1] as usize, q[2] as usize);
        let a = scan
            .active_index(cube)
            .expect("the corner's cube is active");
        assert_eq!(iv[a].kind, FeatureKind::Corner);
        assert!(dist(iv[a].location, q) < 1e-6);
        found += 1;
    }
    assert_eq!(found, 8);
    let edges = iv.iter().filter(|v| v.kind == FeatureKind::Edge).count();
    assert!(edges > 0);
    for v in iv.iter().filter(|v| v.kind == FeatureKind::Edge) {
        let line = v.sharp_line.unwrap();
        // Box edges are axis-aligned: the direction is a unit axis vector.
        let big = line.dir.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!((big - 1.0).abs() < 1e-9, "{:?}", line.dir);
    }
}

// ---------------------------------------------------------------------------
// Swapping, plane locations and recomputation on hand-made locations.

fn scan_of(grid: &Grid, cubes: &[[usize; 3]]) -> CubeScan {
    let mut configs = vec![0u8; grid.num_cubes()];
    let mut active: Vec<usize> = cubes
        .iter()
        .map(|c| grid.cube_index(c[0], c[1], c[2]))
        .collect();
    active.sort_unstable();
    for &c in &active {
        configs[c] = 1;
    }
    CubeScan::from_parts(grid, configs, active)
}

/// One hand-made isosurface vertex: cube, location, kind, line direction.
type Spec = ([usize; 3], [f64; 3], FeatureKind, Option<[f64; 3]>);

/// Isosurface vertices for `scan`, one per active cube, from `spec`.
fn isoverts(grid: &Grid, scan: &CubeScan, spec: &[Spec]) -> Vec<IsoVertex> {
    let mut out = vec![None; scan.active.len()];
    for &(c, location, kind, dir) in spec {
        let a = scan
            .active_index(grid.cube_index(c[0], c[1], c[2]))
            .unwrap();
        out[a] = Some(IsoVertex {
            location,
            kind,
            sharp_line: dir.map(|dir| Line {
                point: location,
                dir,
            }),
            centroid: c.map(|x| x as f64 + 0.5),
            surface_point: c.map(|x| x as f64 + 0.5),
            normal: None,
        });
    }
    out.into_iter().map(|v| v.unwrap()).collect()
}

fn index_of(grid: &Grid, scan: &CubeScan, c: [usize; 3]) -> usize {
    scan.active_index(grid.cube_index(c[0], c[1], c[2]))
        .unwrap()
}

const X: Option<[f64; 3]> = Some([1.0, 0.0, 0.0]);

#[test]
fn swap_exchanges_locations_that_lie_in_each_other() {
    let grid = unit_grid(6);
    let (a, b, c) = ([1, 1, 1], [2, 1, 1], [3, 3, 3]);
    let scan = scan_of(&grid, &[a, b, c]);
    let before = isoverts(
        &grid,
        &scan,
        &[
            (a, [2.2, 1.5, 1.5], FeatureKind::Edge, X),
            (b, [1.7, 1.4, 1.6], FeatureKind::Corner, None),
            (c, [3.5, 3.5, 3.5], FeatureKind::Smooth, None),
        ],
    );
    let after = swap_locations(&grid, &scan, &before, &IsovertParams::default());
    let (ia, ib, ic) = (
        index_of(&grid, &scan, a),
        index_of(&grid, &scan, b),
        index_of(&grid, &scan, c),
    );
    assert_eq!(after[ia].location, [1.7, 1.4, 1.6]);
    assert_eq!(after[ia].kind, FeatureKind::Corner);
    assert_eq!(after[ia].sharp_line, None);
    assert_eq!(after[ib].location, [2.2, 1.5, 1.5]);
    assert_eq!(after[ib].kind, FeatureKind::Edge);
    assert_eq!(after[ib].sharp_line.unwrap().dir, [1.0, 0.0, 0.0]);
    // Centroids stay with their cubes; unrelated cubes do not move.
    assert_eq!(after[ia].centroid, before[ia].centroid);
    assert_eq!(after[ib].centroid, before[ib].centroid);
    assert_eq!(after[ic], before[ic]);
}

#[test]
fn swap_sets_a_location_that_lies_in_a_third_cube() {
    let grid = unit_grid(6);
    // a's point lies in b (sharing an edge with a); b's lies in a third cube.
    let (a, b) = ([1, 1, 1], [2, 2, 1]);
    let scan = scan_of(&grid, &[a, b]);
    let before = isoverts(
        &grid,
        &scan,
        &[
            (a, [2.3, 2.2, 1.5], FeatureKind::Edge, X),
            (b, [3.4, 2.5, 1.5], FeatureKind::Smooth, None),
        ],
    );
    let after = swap_locations(&grid, &scan, &before, &IsovertParams::default());
    let (ia, ib) = (index_of(&grid, &scan, a), index_of(&grid, &scan, b));
    assert_eq!(after[ia], before[ia]);
    assert_eq!(after[ib].location, [2.3, 2.2, 1.5]);
    assert_eq!(after[ib].kind, FeatureKind::Edge);
    assert_eq!(after[ib].centroid, before[ib].centroid);
}

#[test]
fn swap_never_moves_a_location_inside_its_own_cube() {
    let grid = unit_grid(6);
    let (a, b, c) = ([1, 1, 1], [2, 1, 1], [1, 3, 1]);
    let scan = scan_of(&grid, &[a, b, c]);
    let before = isoverts(
        &grid,
        &scan,
        &[
            // a's point is in b, but b holds its own point.
            (a, [2.2, 1.5, 1.5], FeatureKind::Edge, X),
            (b, [2.5, 1.5, 1.5], FeatureKind::Edge, X),
            // A smooth cube's point outside it does not trigger anything,
            // nor does a point more than 1.0 outside.
            (c, [1.5, 1.5, 1.5], FeatureKind::Smooth, None),
        ],
    );
    let after = swap_locations(&grid, &scan, &before, &IsovertParams::default());
    assert_eq!(after, before);
    let far = isoverts(
        &grid,
        &scan,
        &[
            (a, [1.5, 3.6, 1.5], FeatureKind::Edge, X),
            (b, [2.5, 1.5, 1.5], FeatureKind::Edge, X),
            (c, [1.5, 3.5, 3.5], FeatureKind::Corner, None),
        ],
    );
    assert_eq!(
        swap_locations(&grid, &scan, &far, &IsovertParams::default()),
        far
    );
}

#[test]
fn plane_location_between_edge_adjacent_cubes() {
    let grid = unit_grid(6);
    // c and c' share the z-edge at x = y = 2 (figure 6). The line through
    // (1.5, 1.2, 1.5) along (1, 1, 0) passes through both and meets the
    // plane x + y = 4 at (2.15, 1.85, 1.5), inside (2, 1, 1).
    let (c, c2, t1, t2) = ([1, 1, 1], [2, 2, 1], [2, 1, 1], [1, 2, 1]);
    let s = std::f64::consts::FRAC_1_SQRT_2;
    let diagonal = [s, s, 0.0];
    let dir = Some(diagonal);
    let scan = scan_of(&grid, &[c, c2, t1, t2]);
    let before = isoverts(
        &grid,
        &scan,
        &[
            (c, [1.5, 1.2, 1.5], FeatureKind::Edge, dir),
            (c2, [2.5, 2.2, 1.5], FeatureKind::Edge, dir),
            (t1, [2.5, 0.6, 1.5], FeatureKind::Smooth, None),
            (t2, [1.5, 2.5, 1.5], FeatureKind::Smooth, None),
        ],
    );
    let after = plane_locations(&grid, &scan, &before);
    let i1 = index_of(&grid, &scan, t1);
    let p = after[i1].location;
    assert!(dist(p, [2.15, 1.85, 1.5]) < 1e-12, "{p:?}");
    assert_eq!(after[i1].kind, FeatureKind::Edge);
    assert_eq!(after[i1].sharp_line.unwrap().dir, diagonal);
    assert_eq!(after[i1].centroid, before[i1].centroid);
    for q in [c, c2, t2] {
        let i = index_of(&grid, &scan, q);
        assert_eq!(after[i], before[i]);
    }

    // Without a point inside c' the pair does not qualify.
    let mut loose = before.clone();
    loose[index_of(&grid, &scan, c2)].location = [3.5, 2.2, 1.5];
    assert_eq!(plane_locations(&grid, &scan, &loose), loose);
    // Nor does it when the in-between cube already holds its own point.
    let mut held = before.clone();
    held[i1].location = [2.9, 1.1, 1.2];
    assert_eq!(plane_locations(&grid, &scan, &held), held);
}

#[test]
fn plane_location_between_vertex_adjacent_cubes() {
    let grid = unit_grid(6);
    // c and c' share only the vertex (2, 2, 2) (figure 7). The line through
    // (1.5, 1.3, 1.6) along (1, 1, 1) meets x + y + z = 6 at
    // (2.0333.., 1.8333.., 2.1333..), inside (2, 1, 2).
    let (c, c2, t) = ([1, 1, 1], [2, 2, 2], [2, 1, 2]);
    let s = 1.0 / 3f64.sqrt();
    let dir = Some([s; 3]);
    let scan = scan_of(&grid, &[c, c2, t, [1, 2, 1]]);
    let before = isoverts(
        &grid,
        &scan,
        &[
            (c, [1.5, 1.3, 1.6], FeatureKind::Edge, dir),
            (c2, [2.5, 2.3, 2.6], FeatureKind::Corner, None),
            (t, [3.2, 1.5, 2.5], FeatureKind::Edge, X),
            ([1, 2, 1], [1.5, 3.5, 1.5], FeatureKind::Smooth, None),
        ],
    );
    let after = plane_locations(&grid, &scan, &before);
    let it = index_of(&grid, &scan, t);
    let want = [1.5 + 8.0 / 15.0, 1.3 + 8.0 / 15.0, 1.6 + 8.0 / 15.0];
    assert!(
        dist(after[it].location, want) < 1e-12,
        "{:?}",
        after[it].location
    );
    assert_eq!(after[it].kind, FeatureKind::Edge);
    // (1, 2, 1) is in between too, but p_I is not in it.
    let other = index_of(&grid, &scan, [1, 2, 1]);
    assert_eq!(after[other], before[other]);
}

#[test]
fn recompute_after_selection_replaces_unusable_locations() {
    let grid = unit_grid(7);
    let cubes = [
        [1, 1, 1], // selected, point outside: kept
        [2, 1, 1], // free, point in the active cube (3, 1, 1): centroid
        [3, 1, 1], // covered, point 1.2 outside in inactive space: centroid
        [1, 3, 1], // free, point 0.4 outside in an inactive cube: kept
        [3, 3, 3], // free, point inside: kept
    ];
    let scan = scan_of(&grid, &cubes);
    let before = isoverts(
        &grid,
        &scan,
        &[
            (cubes[0], [0.5, 1.5, 1.5], FeatureKind::Corner, None),
            (cubes[1], [3.5, 1.5, 1.5], FeatureKind::Edge, X),
            (cubes[2], [3.5, 1.5, 3.2], FeatureKind::Edge, X),
            (cubes[3], [1.5, 4.4, 1.5], FeatureKind::Edge, X),
            (cubes[4], [3.2, 3.9, 3.1], FeatureKind::Smooth, None),
        ],
    );
    let idx: Vec<usize> = cubes.iter().map(|&c| index_of(&grid, &scan, c)).collect();
    let mut state = vec![CubeState::Free; cubes.len()];
    state[idx[0]] = CubeState::Selected;
    state[idx[2]] = CubeState::Covered { by: idx[0] as u32 };
    let selection = Selection {
        state,
        order: vec![idx[0] as u32],
    };
    let after =
        recompute_after_selection(&grid, &scan, &before, &selection, &IsovertParams::default());
    assert_eq!(after[idx[0]], before[idx[0]]);
    for i in [idx[1], idx[2]] {
        assert_eq!(after[i].location, before[i].centroid);
        assert_eq!(after[i].kind, FeatureKind::Smooth);
        assert_eq!(after[i].sharp_line, None);
    }
    assert_eq!(after[idx[3]], before[idx[3]]);
    assert_eq!(after[idx[4]], before[idx[4]]);
}

// ---------------------------------------------------------------------------
// Determinism.

/// A rotated cube united with a sphere: corners, edges, smooth parts and
/// concave creases where the two meet.
fn rotated_box_and_sphere(p: [f64; 3]) -> (f64, [f64; 3]) {
    let (ca, sa) = (0.5f64.cos(), 0.5f64.sin());
    let (cb, sb) = (0.3f64.cos(), 0.3f64.sin());
    // Rows of a rotation about z by 0.5 then about x by 0.3.
    let r = [
        [ca, -sa, 0.0],
        [cb * sa, cb * ca, -sb],
        [sb * sa, sb * ca, cb],
    ];
    let c = [9.3, 10.1, 8.6];
    let d = [0, 1, 2].map(|t| p[t] - c[t]);
    let proj = r.map(|row| row[0] * d[0] + row[1] * d[1] + row[2] * d[2]);
    let mut a = 0;
    for t in 1..3 {
        if proj[t].abs() > proj[a].abs() {
            a = t;
        }
    }
    let box_value = proj[a].abs() - 4.2;
    let box_grad = r[a].map(|x| x * proj[a].signum());
    let s = [14.2, 13.1, 12.4];
    let e = [0, 1, 2].map(|t| p[t] - s[t]);
    let len = (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]).sqrt();
    let sphere_value = len - 3.9;
    if box_value <= sphere_value {
        (box_value, box_grad)
    } else {
        (sphere_value, e.map(|x| x / len))
    }
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let grid = Grid::new([20, 21, 19], [1.0, 1.1, 0.95], [0.0; 3]).unwrap();
    let (volume, gradients) = sample(grid, rotated_box_and_sphere);
    let scan = CubeScan::new(&volume, 0.0);
    let dv = DualVertices::new(&grid, &scan, true).unwrap();
    let params = IsovertParams::default();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let iv = locate_isovertices(&volume, &gradients, &scan, &params).unwrap();
            let selection = Selection {
                state: (0..iv.len())
                    .map(|a| {
                        if a % 7 == 0 {
                            CubeState::Selected
                        } else {
                            CubeState::Free
                        }
                    })
                    .collect(),
                order: Vec::new(),
            };
            let recomputed = recompute_after_selection(&grid, &scan, &iv, &selection, &params);
            let dc = dual_contouring_positions(&volume, &gradients, &scan, &dv, &params).unwrap();
            (iv, recomputed, dc)
        })
    };
    let one = run(1);
    let two = run(2);
    assert_eq!(one, two);
    let count = |k: FeatureKind| one.0.iter().filter(|v| v.kind == k).count();
    assert!(
        count(FeatureKind::Corner) >= 8,
        "{}",
        count(FeatureKind::Corner)
    );
    assert!(
        count(FeatureKind::Edge) > 50,
        "{}",
        count(FeatureKind::Edge)
    );
    assert!(count(FeatureKind::Smooth) > 50);
}
