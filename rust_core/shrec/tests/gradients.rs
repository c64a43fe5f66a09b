//! Gradients from scalars (section 9; algorithm notes, "Reliable gradients
//! from scalar data") on small generated volumes: central differences, the
//! reliable-gradient test on a smooth sphere, on a wedge and a cube with sharp
//! edges, on the grid boundary and on degenerate input, and determinism
//! across rayon thread counts.

use shrec::gradient::{
    central_differences, reliable_gradients, reliable_gradients_near, ReliabilityTest,
    ReliableParams,
};
use shrec::{Gradients, Grid, Volume};

fn sample(grid: Grid, f: impl Fn([f64; 3]) -> f64) -> Volume {
    let values = (0..grid.num_vertices())
        .map(|v| {
            let [i, j, k] = grid.vertex_coords(v);
            f(grid.position(i, j, k)) as f32
        })
        .collect();
    Volume::new(grid, values).unwrap()
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn angle_deg(a: [f64; 3], b: [f64; 3]) -> f64 {
    let c = (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (norm(a) * norm(b));
    c.clamp(-1.0, 1.0).acos().to_degrees()
}

fn to_f64(g: [f32; 3]) -> [f64; 3] {
    g.map(f64::from)
}

/// Every grid vertex with its coordinates.
fn vertices(grid: &Grid) -> impl Iterator<Item = (usize, [usize; 3])> + '_ {
    (0..grid.num_vertices()).map(|v| (v, grid.vertex_coords(v)))
}

/// The vertices off the grid boundary where `|f| < band` (near the surface
/// of a distance field), with their coordinates and positions.
fn near_surface<'a>(
    grid: &'a Grid,
    f: impl Fn([f64; 3]) -> f64 + 'a,
    band: f64,
) -> impl Iterator<Item = (usize, [usize; 3], [f64; 3])> + 'a {
    vertices(grid).filter_map(move |(v, [i, j, k])| {
        let p = grid.position(i, j, k);
        (!grid.is_boundary_vertex(i, j, k) && f(p).abs() < band).then_some((v, [i, j, k], p))
    })
}

/// Over the vertices within 1.5 of the surface of `f` ([`near_surface`]):
/// how many there are, how many keep a gradient in `g`, and the largest
/// angle (degrees) between a kept gradient and `normal` there.
fn kept_near_surface(
    grid: &Grid,
    g: &Gradients,
    f: impl Fn([f64; 3]) -> f64,
    normal: impl Fn([f64; 3]) -> [f64; 3],
) -> (usize, usize, f64) {
    let (mut near, mut kept, mut worst) = (0, 0, 0.0f64);
    for (v, _, p) in near_surface(grid, f, 1.5) {
        near += 1;
        if let Some(got) = g.get(v) {
            kept += 1;
            worst = worst.max(angle_deg(to_f64(got), normal(p)));
        }
    }
    (near, kept, worst)
}

#[test]
fn central_differences_are_exact_on_a_linear_field_everywhere() {
    // Dyadic spacing, origin and coefficients: every sample and every
    // difference is exact, so the boundary's one-sided differences must be
    // exact too, and the division by the per-axis spacing is checked exactly.
    let grid = Grid::new([5, 6, 7], [1.0, 0.5, 2.0], [0.5, -1.0, 0.25]).unwrap();
    let volume = sample(grid, |p| 2.0 * p[0] - 3.0 * p[1] + 0.5 * p[2] + 1.0);
    let g = central_differences(&volume);
    assert_eq!(g.values().len(), grid.num_vertices());
    for (v, c) in vertices(&grid) {
        assert_eq!(g.values()[v], [2.0, -3.0, 0.5], "vertex {c:?}");
    }
}

#[test]
fn central_differences_are_exact_on_a_quadratic_field_inside() {
    // Central differences are exact for quadratics; one-sided ones are off
    // by half the second derivative times the spacing.
    let spacing = [0.5, 1.25, 2.0];
    let grid = Grid::new([7, 6, 5], spacing, [-1.0, 0.5, -3.0]).unwrap();
    let f = |p: [f64; 3]| p[0] * p[0] + 2.0 * p[1] * p[1] - p[2] * p[2] + p[0] * p[1];
    let exact = |p: [f64; 3]| [2.0 * p[0] + p[1], 4.0 * p[1] + p[0], -2.0 * p[2]];
    let volume = sample(grid, f);
    let g = central_differences(&volume);
    let [nx, _, _] = grid.dims();
    for (v, [i, j, k]) in vertices(&grid) {
        let p = grid.position(i, j, k);
        let got = to_f64(g.values()[v]);
        if !grid.is_boundary_vertex(i, j, k) {
            let want = exact(p);
            for a in 0..3 {
                assert!(
                    (got[a] - want[a]).abs() < 1e-4 * (1.0 + want[a].abs()),
                    "vertex {:?} axis {a}: {got:?} vs {want:?}",
                    [i, j, k]
                );
            }
        }
        // The x component at the x ends: forward / backward difference over
        // one step (f_xx = 2, so off by +-spacing).
        if i == 0 || i + 1 == nx {
            let sign = if i == 0 { 1.0 } else { -1.0 };
            let want = exact(p)[0] + sign * spacing[0];
            assert!((got[0] - want).abs() < 1e-4 * (1.0 + want.abs()));
        }
    }
}

/// Signed distance to a sphere, with its exact (outward) normal.
fn sphere(centre: [f64; 3], radius: f64) -> impl Fn([f64; 3]) -> f64 {
    move |p| norm([p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]]) - radius
}

/// L-infinity distance to an axis-aligned cube: a max of planes whose
/// gradient jumps across the diagonal planes through the edges.
fn linf_cube(centre: [f64; 3], half: f64) -> impl Fn([f64; 3]) -> f64 {
    move |p| {
        (0..3)
            .map(|a| (p[a] - centre[a]).abs())
            .fold(f64::NEG_INFINITY, f64::max)
            - half
    }
}

/// A field with many kinds of vertices (smooth, creased, flat, missing) for
/// the determinism test: a cube minus a sphere plus deterministic ripples.
fn busy_field() -> Volume {
    let grid = Grid::new([23, 19, 21], [1.0, 1.0, 1.5], [0.0; 3]).unwrap();
    let cube = linf_cube([11.0, 9.0, 15.0], 6.0);
    let ball = sphere([13.5, 8.2, 17.0], 4.0);
    sample(grid, move |p| {
        let ripple = 0.3 * (1.7 * p[0]).sin() * (0.9 * p[1] + 0.4 * p[2]).cos();
        let flat = if p[0] < 3.0 { 0.0 } else { 1.0 };
        flat * (cube(p).max(-ball(p)) + ripple)
    })
}

/// The notes' curvature test (the tests below that describe its exclusion
/// zones use it explicitly; the default is the neighbour test).
fn curvature() -> ReliableParams {
    ReliableParams {
        test: ReliabilityTest::Curvature,
        one_sided_at_kinks: false,
        ..ReliableParams::default()
    }
}

/// The neighbour test on central differences alone.
fn neighbours_central() -> ReliableParams {
    ReliableParams {
        one_sided_at_kinks: false,
        ..ReliableParams::default()
    }
}

fn bits(g: &Gradients) -> Vec<[u32; 3]> {
    g.values().iter().map(|v| v.map(f32::to_bits)).collect()
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let volume = busy_field();
    let run = |threads: usize, params: &ReliableParams| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            (
                bits(&central_differences(&volume)),
                bits(&reliable_gradients(&volume, params)),
            )
        })
    };
    for params in [ReliableParams::default(), curvature()] {
        let (cd1, rg1) = run(1, &params);
        let (cd2, rg2) = run(2, &params);
        assert_eq!(cd1, cd2, "central differences");
        assert_eq!(rg1, rg2, "reliable gradients {:?}", params.test);
        // The field must exercise both outcomes for the comparison to mean much.
        let kept = rg1.iter().filter(|g| g.iter().any(|&b| b != 0)).count();
        assert!(kept > 0 && kept < rg1.len(), "{kept} of {} kept", rg1.len());
    }
}

#[test]
fn a_smooth_sphere_keeps_every_interior_gradient_near_its_surface() {
    let grid = Grid::new([40, 40, 40], [1.0; 3], [0.0; 3]).unwrap();
    let centre = [19.4, 19.7, 19.55];
    let sdf = sphere(centre, 12.0);
    let volume = sample(grid, &sdf);
    let g = reliable_gradients(&volume, &ReliableParams::default());
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for (v, [i, j, k], p) in near_surface(&grid, &sdf, 2.0) {
        let got = g.get(v).unwrap_or_else(|| {
            panic!(
                "vertex {:?} (sdf {:.2}) lost its gradient",
                [i, j, k],
                sdf(p)
            )
        });
        let normal = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
        let angle = angle_deg(to_f64(got), normal);
        worst = worst.max(angle);
        checked += 1;
    }
    assert!(checked > 5000, "only {checked} vertices near the sphere");
    assert!(
        worst < 2.0,
        "worst angle to the true normal {worst:.3} degrees"
    );
}

/// The 90 degree wedge {x < a, y < b} as max(x - a, y - b), with a and b on
/// grid vertices. Its gradient is e_x where d = (x - a) - (y - b) > 0, e_y
/// where d < 0, and central differences blend the two only on the diagonal
/// plane d = 0 through the sharp edge; d counts grid steps to that plane
/// along either axis.
#[test]
fn a_wedge_loses_exactly_the_gradients_within_two_steps_of_its_crease() {
    let (a, b) = (15.0, 14.0);
    let grid = Grid::new([30, 30, 14], [1.0; 3], [0.0; 3]).unwrap();
    let volume = sample(grid, |p| (p[0] - a).max(p[1] - b));
    let with = reliable_gradients(&volume, &curvature());
    let without = reliable_gradients(
        &volume,
        &ReliableParams {
            extension_pass: false,
            ..curvature()
        },
    );
    let dims = grid.dims();
    let mut next_to_edge = 0;
    let mut on_faces = 0;
    for (v, c) in vertices(&grid) {
        let p = grid.position(c[0], c[1], c[2]);
        if grid.is_boundary_vertex(c[0], c[1], c[2]) {
            assert_eq!(with.values()[v], [0.0; 3], "grid boundary {c:?}");
            continue;
        }
        // Far enough from the grid boundary that no test, of this vertex or
        // of the neighbours the extension pass consults, reaches one-sided
        // differences.
        if (0..3).any(|t| c[t] < 6 || c[t] + 7 > dims[t]) {
            continue;
        }
        let d = (p[0] - a) - (p[1] - b);
        if (p[0] - a).abs() <= 1.0 && (p[1] - b).abs() <= 1.0 {
            next_to_edge += 1;
            assert!(
                with.get(v).is_none(),
                "{c:?} next to the edge kept a gradient"
            );
        }
        match with.get(v) {
            Some(g) => {
                assert!(
                    d.abs() >= 3.0,
                    "{c:?} at {d} steps from the crease kept {g:?}"
                );
                let want = if d > 0.0 {
                    [1.0, 0.0, 0.0]
                } else {
                    [0.0, 1.0, 0.0]
                };
                assert_eq!(g, want, "{c:?}");
                if (p[0] - a).abs() < 0.5 || (p[1] - b).abs() < 0.5 {
                    on_faces += 1;
                }
            }
            None => assert!(
                d.abs() <= 2.0,
                "{c:?} at {d} steps from the crease lost its gradient"
            ),
        }
        // Without the extension pass the distance-2 prediction also rejects
        // the layer three steps out.
        assert_eq!(without.get(v).is_some(), d.abs() >= 4.0, "{c:?}, d = {d}");
    }
    assert!(
        next_to_edge >= 9 && on_faces >= 10,
        "{next_to_edge} {on_faces}"
    );
}

/// The cube's L-infinity distance: crease planes through its 12 edges meet at
/// the corners. Near one edge the wedge's rule holds; where two edges meet,
/// a face vertex three steps from both has no confirmed tangent neighbours
/// for the extension pass, so the test asks three steps from one edge and
/// four from the others.
#[test]
fn a_cube_loses_the_gradients_next_to_its_edges_and_keeps_its_faces() {
    let grid = Grid::new([32, 32, 32], [1.0; 3], [0.0; 3]).unwrap();
    let centre = [15.0, 16.0, 15.0];
    let half = 9.0;
    let f = linf_cube(centre, half);
    let volume = sample(grid, &f);
    let g = reliable_gradients(&volume, &curvature());
    let (mut edge_checked, mut face_checked) = (0, 0);
    for (v, [i, j, k]) in vertices(&grid) {
        let p = grid.position(i, j, k);
        let dist: [f64; 3] = std::array::from_fn(|t| (p[t] - centre[t]).abs());
        // Within one cube of an edge: two coordinates within one step of the
        // face planes, the third within the cube's extent (plus one).
        let near_faces = (0..3).filter(|&t| (dist[t] - half).abs() <= 1.0).count();
        if near_faces >= 2 && dist.iter().all(|&x| x <= half + 1.0) {
            edge_checked += 1;
            assert!(g.get(v).is_none(), "{:?} next to an edge", [i, j, k]);
        }
        // On a face: near the surface, with a dominant axis; offsets are the
        // steps to the crease planes through the face's edges.
        if f(p).abs() > 1.0 {
            continue;
        }
        let axis = (0..3).max_by(|&s, &t| dist[s].total_cmp(&dist[t])).unwrap();
        let mut offsets: Vec<f64> = (0..3)
            .filter(|&t| t != axis)
            .map(|t| dist[axis] - dist[t])
            .collect();
        offsets.sort_by(f64::total_cmp);
        if offsets[0] >= 3.0 && offsets[1] >= 4.0 {
            face_checked += 1;
            let got = g
                .get(v)
                .unwrap_or_else(|| panic!("{:?} on a face lost its gradient", [i, j, k]));
            let mut want = [0.0f32; 3];
            want[axis] = if p[axis] > centre[axis] { 1.0 } else { -1.0 };
            assert_eq!(got, want, "{:?}", [i, j, k]);
        }
    }
    assert!(
        edge_checked > 500 && face_checked > 500,
        "{edge_checked} {face_checked}"
    );
}

#[test]
fn the_grid_boundary_is_never_trusted() {
    // A linear field confirms every gradient, so only the boundary rule and
    // tangent lines leaving the grid can reject a vertex.
    let grid = Grid::new([12, 11, 10], [1.0, 0.5, 2.0], [0.0; 3]).unwrap();
    let volume = sample(grid, |p| p[0] + 0.2 * p[1] - 0.1 * p[2]);
    let cd = central_differences(&volume);
    let g = reliable_gradients(&volume, &curvature());
    let dims = grid.dims();
    for (v, c) in vertices(&grid) {
        if grid.is_boundary_vertex(c[0], c[1], c[2]) {
            assert_eq!(g.values()[v], [0.0; 3], "{c:?}");
        } else if (0..3).all(|t| c[t] >= 3 && c[t] + 4 <= dims[t]) {
            assert_eq!(g.values()[v], cd.values()[v], "{c:?}");
        }
    }
}

#[test]
fn a_constant_volume_has_no_gradients_and_no_nans() {
    let grid = Grid::new([9, 8, 7], [1.0, 2.0, 0.5], [0.0; 3]).unwrap();
    let volume = Volume::new(grid, vec![3.5; grid.num_vertices()]).unwrap();
    let cd = central_differences(&volume);
    assert!(cd.values().iter().all(|g| *g == [0.0; 3]));
    let g = reliable_gradients(&volume, &ReliableParams::default());
    for v in 0..grid.num_vertices() {
        assert!(g.values()[v].iter().all(|x| x.is_finite()));
        assert!(g.get(v).is_none());
    }
}

#[test]
fn non_finite_scalars_give_missing_not_nan_gradients() {
    let grid = Grid::new([12, 12, 12], [1.0; 3], [0.0; 3]).unwrap();
    let mut values: Vec<f32> = sample(grid, |p| p[0] + 0.5 * p[2]).into_values();
    values[grid.vertex_index(6, 6, 6)] = f32::NAN;
    values[grid.vertex_index(4, 7, 5)] = f32::INFINITY;
    let volume = Volume::new(grid, values).unwrap();
    let g = reliable_gradients(&volume, &curvature());
    assert!(g.values().iter().flatten().all(|x| x.is_finite()));
    assert!(
        g.get(grid.vertex_index(6, 7, 6)).is_none(),
        "next to the NaN"
    );
    // Its lines along the axes (three steps each way) avoid every vertex
    // whose differences touch a non-finite scalar.
    assert!(
        g.get(grid.vertex_index(3, 3, 3)).is_some(),
        "away from them"
    );
}

#[test]
fn params_default_to_the_notes_and_fill_gaps_from_defaults() {
    let d = ReliableParams::default();
    assert_eq!(d.orthogonal_angle_deg, 20.0);
    assert_eq!(d.prediction_angle_deg, 20.0);
    assert_eq!(d.orthogonal_agreement_angle_deg, 5.0);
    assert!(d.extension_pass);
    assert_eq!(d.test, ReliabilityTest::Neighbours);
    assert_eq!(d.neighbour_angle_deg, 10.0);
    let parsed: ReliableParams = serde_json::from_str("{}").unwrap();
    assert_eq!(parsed, d);
    let parsed: ReliableParams = serde_json::from_str(r#"{"prediction_angle_deg": 10}"#).unwrap();
    assert_eq!(parsed.prediction_angle_deg, 10.0);
    assert_eq!(parsed.orthogonal_angle_deg, 20.0);
    let back: ReliableParams = serde_json::from_str(&serde_json::to_string(&d).unwrap()).unwrap();
    assert_eq!(back, d);
}

/// The neighbour test on the wedge: central differences blend the two faces
/// only on the crease plane d = 0 (a and b on grid vertices), and the layers
/// d = +-1 each have a neighbour on their own face along every axis. So
/// exactly the plane d = 0 is lost, and every kept gradient is exact.
#[test]
fn the_neighbour_test_loses_only_the_blended_crease_plane_of_a_wedge() {
    let (a, b) = (15.0, 14.0);
    let grid = Grid::new([30, 30, 14], [1.0; 3], [0.0; 3]).unwrap();
    let volume = sample(grid, |p| (p[0] - a).max(p[1] - b));
    let g = reliable_gradients(&volume, &neighbours_central());
    let mut kept_next_to_crease = 0;
    for (v, c) in vertices(&grid) {
        if grid.is_boundary_vertex(c[0], c[1], c[2]) {
            assert!(g.get(v).is_none(), "grid boundary {c:?}");
            continue;
        }
        let p = grid.position(c[0], c[1], c[2]);
        let d = (p[0] - a) - (p[1] - b);
        match g.get(v) {
            Some(got) => {
                assert!(d != 0.0, "{c:?} on the crease plane kept {got:?}");
                let want = if d > 0.0 {
                    [1.0, 0.0, 0.0]
                } else {
                    [0.0, 1.0, 0.0]
                };
                assert_eq!(got, want, "{c:?}");
                kept_next_to_crease += usize::from(d.abs() == 1.0);
            }
            None => assert_eq!(d, 0.0, "{c:?} at {d} steps lost its gradient"),
        }
    }
    assert!(kept_next_to_crease > 400, "{kept_next_to_crease}");
}

/// The neighbour test on a cube with edges between grid planes: a kept
/// gradient near the surface is within the neighbour angle (10 degrees) of
/// the face normal (a difference barely reaching across an edge blends a
/// little of the other face in), and the vertices whose differences blend in
/// more (20 degrees or more from the face) are all lost.
#[test]
fn the_neighbour_test_keeps_only_exact_gradients_on_a_cube() {
    let grid = Grid::new([32, 32, 32], [1.0; 3], [0.0; 3]).unwrap();
    let centre = [15.3, 16.6, 15.45];
    let half = 8.8;
    let f = linf_cube(centre, half);
    let volume = sample(grid, &f);
    let cd = central_differences(&volume);
    let g = reliable_gradients(&volume, &neighbours_central());
    let (mut kept, mut near, mut blends_lost) = (0, 0, 0);
    let mut worst: f64 = 0.0;
    for (v, [i, j, k], p) in near_surface(&grid, &f, 1.5) {
        near += 1;
        let dist: [f64; 3] = std::array::from_fn(|t| (p[t] - centre[t]).abs());
        let axis = (0..3).max_by(|&s, &t| dist[s].total_cmp(&dist[t])).unwrap();
        let mut want = [0.0f64; 3];
        want[axis] = if p[axis] > centre[axis] { 1.0 } else { -1.0 };
        let blend = angle_deg(to_f64(cd.get(v).unwrap()), want);
        match g.get(v) {
            Some(got) => {
                kept += 1;
                let off = angle_deg(to_f64(got), want);
                worst = worst.max(off);
                assert!(
                    off < 10.0,
                    "{:?} kept a gradient {off} degrees off",
                    [i, j, k]
                );
            }
            None => blends_lost += usize::from(blend >= 20.0),
        }
        if blend >= 20.0 {
            assert!(g.get(v).is_none(), "{:?} kept a blend", [i, j, k]);
        }
    }
    assert!(kept * 10 > near * 8, "kept {kept} of {near}");
    assert!(blends_lost > 50, "{blends_lost}");
    assert!(
        worst > 0.0,
        "no blend kept at all: the test would not see one"
    );
}

/// With one-sided differences at kinks (the default), the differences next
/// to an edge no longer reach across it: near the surface almost every
/// vertex keeps a gradient, and the kept ones are the exact face normals
/// but for a few where two edges meet.
#[test]
fn one_sided_differences_keep_exact_gradients_up_to_the_edges_of_a_cube() {
    let grid = Grid::new([32, 32, 32], [1.0, 1.0, 2.5], [0.0; 3]).unwrap();
    let centre = [15.3, 16.6, 38.1];
    let half = 8.8;
    let f = linf_cube(centre, half);
    let volume = sample(grid, &f);
    let g = reliable_gradients(&volume, &ReliableParams::default());
    let central = reliable_gradients(&volume, &neighbours_central());
    let (mut kept, mut kept_central, mut near, mut off) = (0, 0, 0, 0);
    for (v, [i, j, k], p) in near_surface(&grid, &f, 1.5) {
        near += 1;
        kept_central += usize::from(central.get(v).is_some());
        let Some(got) = g.get(v) else {
            continue;
        };
        kept += 1;
        let dist: [f64; 3] = std::array::from_fn(|t| (p[t] - centre[t]).abs());
        let axis = (0..3).max_by(|&s, &t| dist[s].total_cmp(&dist[t])).unwrap();
        let mut want = [0.0f64; 3];
        want[axis] = if p[axis] > centre[axis] { 1.0 } else { -1.0 };
        let angle = angle_deg(to_f64(got), want);
        assert!(
            angle < 10.0,
            "{:?} kept a gradient {angle} degrees off",
            [i, j, k]
        );
        off += usize::from(angle > 1e-3);
    }
    assert!(kept * 100 >= near * 97, "kept {kept} of {near}");
    assert!(
        kept > kept_central,
        "{kept} against {kept_central} from central differences"
    );
    assert!(off * 100 <= kept, "{off} of {kept} not exact");
}

/// On an anisotropic grid the normal of a curved face turns further per
/// step along the coarse axis; the neighbour angle grows with the step, so
/// a sphere keeps its gradients near the surface there too.
#[test]
fn a_sphere_on_an_anisotropic_grid_keeps_its_gradients() {
    let grid = Grid::new([40, 40, 20], [1.0, 1.0, 2.5], [0.0; 3]).unwrap();
    let centre = [19.4, 19.7, 24.3];
    let sdf = sphere(centre, 10.0);
    let volume = sample(grid, &sdf);
    let g = reliable_gradients(&volume, &ReliableParams::default());
    let (near, kept, worst) = kept_near_surface(&grid, &g, &sdf, |p| {
        [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]]
    });
    assert!(near > 1000, "{near}");
    assert!(kept * 100 >= near * 98, "kept {kept} of {near}");
    assert!(worst < 5.0, "worst angle {worst:.2} degrees");
}

/// Along the coarse axis of an anisotropic grid a single neighbour within
/// the scaled angle (25 degrees at spacing 2.5) would vouch for a blend
/// beside a crease; there both neighbours must agree. On a cube turned to a
/// generic angle to the axes (the max of six planes), every kept gradient is
/// close to its face's normal: within 7.3 degrees, where one neighbour
/// within the scaled angle kept blends 9.7 degrees off.
#[test]
fn blends_beside_the_edges_of_a_turned_cube_on_an_anisotropic_grid_are_not_kept() {
    let grid = Grid::new([40, 40, 20], [1.0, 1.0, 2.5], [0.0; 3]).unwrap();
    let unit = |v: [f64; 3]| {
        let l = norm(v);
        v.map(|x| x / l)
    };
    let a = unit([0.62, 0.64, 0.45]);
    let b = unit([0.17, 0.51, -0.85]);
    let b = unit(std::array::from_fn(|t| {
        b[t] - (a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) * a[t]
    }));
    let c = [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ];
    let normals: Vec<[f64; 3]> = [a, b, c]
        .into_iter()
        .flat_map(|n| [n, n.map(|x| -x)])
        .collect();
    let o = [19.3, 20.1, 24.7];
    let plane = move |n: [f64; 3], p: [f64; 3]| {
        n[0] * (p[0] - o[0]) + n[1] * (p[1] - o[1]) + n[2] * (p[2] - o[2]) - 9.0
    };
    let face = {
        let normals = normals.clone();
        move |p: [f64; 3]| {
            normals
                .iter()
                .copied()
                .max_by(|&m, &n| plane(m, p).total_cmp(&plane(n, p)))
                .unwrap()
        }
    };
    let f = |p: [f64; 3]| plane(face(p), p);
    let volume = sample(grid, f);
    let g = reliable_gradients(&volume, &ReliableParams::default());
    let (near, kept, worst) = kept_near_surface(&grid, &g, f, &face);
    assert!(near > 1000, "{near}");
    assert!(kept * 100 >= near * 80, "kept {kept} of {near}");
    assert!(worst < 8.0, "worst angle {worst:.2} degrees");
}

/// `0.5 x + zig(z)` on a 1 x 1 x 2.5 grid, `zig` piecewise linear through
/// `values` at the z vertices.
fn zigzag_along_z(values: &'static [f64]) -> (Grid, impl Fn([f64; 3]) -> f64) {
    let h = 2.5;
    let grid = Grid::new([7, 7, values.len()], [1.0, 1.0, h], [0.0; 3]).unwrap();
    let f = move |p: [f64; 3]| {
        let t = (p[2] / h).clamp(0.0, (values.len() - 1) as f64);
        let k = (t.floor() as usize).min(values.len() - 2);
        let s = t - k as f64;
        0.5 * p[0] + (1.0 - s) * values[k] + s * values[k + 1]
    };
    (grid, f)
}

#[test]
fn a_turning_point_between_two_creases_has_no_gradient() {
    // Down, up, down, then steeper down along the coarse axis, as beside a
    // corner of an anisotropic TwoCubes (z steps 2 to 5 hold its samples).
    // At z step 3 the axis turns between two kinks with no straight side,
    // every difference along it straddles a crease, and the central one is
    // confirmed by the central difference below it, blended the same way.
    let (grid, f) = zigzag_along_z(&[2.8, 1.377, -0.047, 0.471, -0.953, -3.129, -5.3, -7.5, -9.7]);
    let volume = sample(grid, &f);
    let without = ReliableParams {
        one_sided_at_kinks: false,
        ..ReliableParams::default()
    };
    let central = reliable_gradients(&volume, &without);
    let g = reliable_gradients(&volume, &ReliableParams::default());
    let mut checked = 0;
    for (v, [i, j, k]) in vertices(&grid) {
        if !(2..=4).contains(&i) || !(1..=5).contains(&j) {
            continue;
        }
        let slope = |a: usize, b: usize| {
            let at = |k: usize| f([0.0, 0.0, 2.5 * k as f64]);
            [0.5, 0.0, (at(b) - at(a)) / 2.5]
        };
        // Beside it one side is straight, and its difference is the face's.
        let face = match k {
            3 => {
                assert!(
                    central.get(v).is_some(),
                    "the blend at {i} {j} {k} is confirmed"
                );
                assert_eq!(g.get(v), None, "kept a blend at {i} {j} {k}");
                checked += 1;
                continue;
            }
            2 => slope(1, 2),
            4 => slope(4, 5),
            _ => continue,
        };
        let got = g.get(v).map(to_f64).expect("a face gradient");
        assert!(angle_deg(got, face) < 1e-3, "at {i} {j} {k}: {got:?}");
        checked += 1;
    }
    assert_eq!(checked, 3 * 5 * 3);
}
#[test]
fn a_smooth_turning_point_keeps_its_difference() {
    // An axis tangent to a curved face: the slopes change sign at z = 7.5
    // but bend the same way on both sides, so the difference there stays,
    // exact (a quadratic's central difference).
    let grid = Grid::new([7, 7, 9], [1.0, 1.0, 2.5], [0.0; 3]).unwrap();
    let f = |p: [f64; 3]| 0.5 * p[0] + (p[2] - 7.5) * (p[2] - 7.5) / 5.0;
    let volume = sample(grid, f);
    let one_sided = shrec::gradient::estimate::kink_free_differences(&volume);
    for (v, [i, j, k]) in vertices(&grid) {
        if (2..=6).contains(&i) && k == 3 {
            assert_eq!(one_sided[v], [0.5, 0.0, 0.0], "at {i} {j} {k}");
        }
    }
}

/// Vertex `v` lies within `reach` vertices of an active cube (cube c reaching
/// c - reach to c + 1 + reach per axis).
fn near_active(grid: &Grid, active: &[[usize; 3]], v: usize, reach: usize) -> bool {
    let p = grid.vertex_coords(v);
    active
        .iter()
        .any(|c| (0..3).all(|a| p[a] + reach >= c[a] && p[a] <= c[a] + 1 + reach))
}

#[test]
fn banded_reliable_gradients_are_the_dense_ones_near_the_surface() {
    let volume = busy_field();
    let grid = *volume.grid();
    for iso in [0.0, 0.8] {
        let scan = shrec::scan::CubeScan::new(&volume, iso);
        let active: Vec<[usize; 3]> = scan.active.iter().map(|&c| grid.cube_coords(c)).collect();
        assert!(!active.is_empty());
        for params in [ReliableParams::default(), neighbours_central()] {
            let dense = reliable_gradients(&volume, &params);
            for reach in [1, 4] {
                let banded = reliable_gradients_near(&volume, &params, &scan.active, reach);
                assert!(banded.is_banded());
                assert_eq!(banded.len(), dense.len());
                let (mut near, mut kept) = (0, 0);
                for v in 0..grid.num_vertices() {
                    if near_active(&grid, &active, v, reach) {
                        near += 1;
                        let (a, b) = (banded.get(v), dense.get(v));
                        assert_eq!(
                            a.map(|g| g.map(f32::to_bits)),
                            b.map(|g| g.map(f32::to_bits)),
                            "iso {iso}, reach {reach}, vertex {:?}",
                            grid.vertex_coords(v)
                        );
                        kept += usize::from(a.is_some());
                    }
                }
                // Both outcomes occur near the surface, and the band is a
                // part of the grid, not all of it.
                assert!(kept > 0 && kept < near, "{kept} of {near}");
                assert!(near < grid.num_vertices(), "{near}");
            }
        }
        // The curvature test reaches further: it stays dense.
        let c = reliable_gradients_near(&volume, &curvature(), &scan.active, 4);
        assert!(!c.is_banded());
        assert_eq!(bits(&c), bits(&reliable_gradients(&volume, &curvature())));
    }
}
