//! Acceptance checks of the benchmark metrics (SHREC paper sections 12 and
//! 13.3) on hand-made meshes whose answers are known exactly.

use shrec::Mesh;
use shrec_eval::metrics::{
    angle_distance, degree_test, distances, evaluate, validity, EvalOptions, Report,
    SHARP_DIHEDRAL_DEG,
};
use std::collections::{BTreeMap, HashMap};

/// The surface of [0, 1]^3 with every face an n x n grid of squares, each
/// split in two triangles along the diagonal from (i, j) to (i+1, j+1) of
/// the face's (u, v) frame; counter-clockwise from outside, vertices shared.
/// n = 1 gives the 12-triangle cube, n = 4 the 192-triangle one.
fn grid_cube(n: u32) -> Mesh {
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut mesh = Mesh::default();
    let mut vertex = |mesh: &mut Mesh, key: [u32; 3]| -> u32 {
        *index.entry(key).or_insert_with(|| {
            mesh.positions.push(key.map(|c| c as f32 / n as f32));
            (mesh.positions.len() - 1) as u32
        })
    };
    for k in 0..3 {
        // (u, v, k) is a right-handed frame: u x v = +e_k.
        let (u, v) = ((k + 1) % 3, (k + 2) % 3);
        for side in [0, n] {
            for i in 0..n {
                for j in 0..n {
                    let mut corner = |di: u32, dj: u32| {
                        let mut key = [0u32; 3];
                        key[k] = side;
                        key[u] = i + di;
                        key[v] = j + dj;
                        vertex(&mut mesh, key)
                    };
                    let (a, b, c, d) = (corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1));
                    if side == n {
                        mesh.triangles.push([a, b, c]);
                        mesh.triangles.push([a, c, d]);
                    } else {
                        mesh.triangles.push([a, c, b]);
                        mesh.triangles.push([a, d, c]);
                    }
                }
            }
        }
    }
    mesh
}

/// A sphere of `radius` about `centre`: the n x n grid cube pushed onto the
/// sphere with the equal-angle map (tan), 12 n^2 triangles.
fn sphere(n: u32, radius: f64, centre: [f64; 3]) -> Mesh {
    let mut mesh = grid_cube(n);
    for p in &mut mesh.positions {
        let c = p.map(|x| {
            let s = 2.0 * f64::from(x) - 1.0;
            if s.abs() == 1.0 {
                s
            } else {
                (s * std::f64::consts::FRAC_PI_4).tan()
            }
        });
        let len = (c[0] * c[0] + c[1] * c[1] + c[2] * c[2]).sqrt();
        *p = [0, 1, 2].map(|k| (centre[k] + radius * c[k] / len) as f32);
    }
    mesh
}

fn index_of(mesh: &Mesh, p: [f32; 3]) -> usize {
    mesh.positions.iter().position(|&q| q == p).unwrap()
}

fn cube_opts() -> EvalOptions {
    EvalOptions {
        expected_corners: Some(0),
        ..EvalOptions::default()
    }
}

fn assert_valid(r: &Report) {
    assert_eq!(r.non_manifold_edges, 0);
    assert_eq!(r.non_manifold_vertices, 0);
    assert_eq!(r.boundary_edges, 0);
    assert_eq!(r.orientation_errors, 0);
    assert_eq!(r.degenerate_triangles, 0);
    assert_eq!(r.invalid_triangles, 0);
    assert_eq!(r.non_finite_vertices, 0);
    assert_eq!(r.triangles_under_1_deg, 0);
    assert_eq!(r.triangles_under_4_deg, 0);
}

#[test]
fn grid_cube_shapes() {
    let c1 = grid_cube(1);
    assert_eq!((c1.num_vertices(), c1.num_triangles()), (8, 12));
    let c4 = grid_cube(4);
    assert_eq!((c4.num_vertices(), c4.num_triangles()), (98, 192));
    // Outward orientation: the signed volume is +1.
    for m in [&c1, &c4] {
        let vol: f64 = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.positions[i as usize].map(f64::from));
                (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0])
                    + a[2] * (b[0] * c[1] - b[1] * c[0]))
                    / 6.0
            })
            .sum();
        assert!((vol - 1.0).abs() < 1e-12, "{vol}");
    }
}

#[test]
fn enclosed_volume_only_for_closed_meshes() {
    let cube = grid_cube(4);
    let r = evaluate(&cube, None, &cube_opts());
    assert!((r.enclosed_volume.unwrap() - 1.0).abs() < 1e-9);
    let mut inside_out = cube.clone();
    for t in &mut inside_out.triangles {
        t.swap(1, 2);
    }
    let r = evaluate(&inside_out, None, &cube_opts());
    assert!((r.enclosed_volume.unwrap() + 1.0).abs() < 1e-9);
    let mut open = cube;
    open.triangles.pop();
    assert_eq!(evaluate(&open, None, &cube_opts()).enclosed_volume, None);
    assert_eq!(
        evaluate(&Mesh::default(), None, &cube_opts()).enclosed_volume,
        None
    );
}

#[test]
fn coarse_cube_against_fine_cube_is_perfect() {
    let coarse = grid_cube(1);
    let fine = grid_cube(4);
    let r = evaluate(&coarse, Some(&fine), &cube_opts());
    assert_eq!((r.vertices, r.triangles), (8, 12));
    assert_eq!(r.angle_distance_oriented_deg, Some(0.0));
    assert_eq!(r.angle_distance_unoriented_deg, Some(0.0));
    assert_eq!(r.triangles_over_30_deg, Some(0));
    assert_eq!(r.triangles_over_90_deg, Some(0));
    assert_eq!(r.sharp_vertices_degree_3, 8);
    assert_eq!(r.sharp_vertices_degree_not_2, 8);
    assert_eq!(r.sharp_edges, 12);
    assert_eq!(r.degree_errors, 8);
    assert_valid(&r);
    assert!((r.min_angle_deg - 45.0).abs() < 1e-12);
    assert_eq!(r.hausdorff_cubes, Some(0.0));
    assert_eq!(r.rms_cubes, Some(0.0));

    // The pieces agree with the report.
    let d = degree_test(&coarse, SHARP_DIHEDRAL_DEG);
    assert_eq!(d.histogram, BTreeMap::from([(3, 8)]));
    let d = degree_test(&fine, SHARP_DIHEDRAL_DEG);
    // The fine cube: 8 corners of degree 3, 12 * 3 edge vertices of degree 2.
    assert_eq!(d.histogram, BTreeMap::from([(2, 36), (3, 8)]));
    assert_eq!(d.sharp_edges, 48);
    let v = validity(&fine);
    assert_eq!(
        (v.edges, v.boundary_edges, v.orientation_errors),
        (288, 0, 0)
    );
    let a = angle_distance(&fine, &coarse, 0.01);
    assert_eq!((a.oriented_deg, a.unoriented_deg), (0.0, 0.0));
    assert_eq!(a.per_triangle_deg.len(), 192);

    // TwoCubes-style expectation: |8 - 20| degree errors.
    let opts = EvalOptions {
        expected_corners: Some(20),
        ..EvalOptions::default()
    };
    assert_eq!(evaluate(&coarse, Some(&fine), &opts).degree_errors, 12);
    // None counts N itself.
    let opts = EvalOptions {
        expected_corners: None,
        ..EvalOptions::default()
    };
    assert_eq!(evaluate(&coarse, None, &opts).degree_errors, 8);
}

#[test]
fn each_mesh_against_itself() {
    for m in [
        grid_cube(1),
        grid_cube(4),
        sphere(6, 1.0, [0.0; 3]),
        sphere(5, 30.0, [3.0, -2.0, 7.0]),
    ] {
        let a = angle_distance(&m, &m, 0.01);
        assert_eq!(a.oriented_deg, 0.0);
        assert_eq!(a.unoriented_deg, 0.0);
        let r = evaluate(&m, Some(&m), &EvalOptions::default());
        assert_eq!(r.angle_distance_oriented_deg, Some(0.0));
        // Samples of a tilted triangle are off its plane by rounding only.
        assert!(r.hausdorff_cubes.unwrap() < 1e-12);
        assert_valid(&r);
    }
}

#[test]
fn moved_vertex_tilts_the_top_face() {
    // Lift the corner (1, 1, 1) by a tenth of the side. Both top triangles
    // contain it (the diagonal runs from (0, 0) to (1, 1)); their planes
    // become z = 1 + 0.1 y and z = 1 + 0.1 x, tilted by atan(0.1) from the
    // ideal normal +z. The side faces x = 1 and y = 1 stay in their planes.
    let mut coarse = grid_cube(1);
    let fine = grid_cube(4);
    let corner = index_of(&coarse, [1.0, 1.0, 1.0]);
    coarse.positions[corner][2] = 1.1;
    // The lift as stored (1.1 is not an f32), so the check can be tight.
    let lift = f64::from(coarse.positions[corner][2]) - 1.0;
    let tilt = lift.atan().to_degrees();
    let a = angle_distance(&coarse, &fine, 0.01);
    // Every sample of a tilted triangle is nearest to the ideal top face,
    // whose normal is the best match: the directed distance is the tilt.
    assert!(
        (a.directed_pq_deg - tilt).abs() < 1e-9,
        "{}",
        a.directed_pq_deg
    );
    assert!(a.oriented_deg >= tilt - 1e-9);
    assert!(a.unoriented_deg >= tilt - 1e-9);
    let tilted: Vec<f64> = a
        .per_triangle_deg
        .iter()
        .copied()
        .filter(|&x| x > 1e-9)
        .collect();
    assert_eq!(tilted.len(), 2);
    assert!(tilted.iter().all(|x| (x - tilt).abs() < 1e-9));
    assert_eq!(a.over_30, 0);
    let r = evaluate(&coarse, Some(&fine), &cube_opts());
    assert!(r.angle_distance_oriented_deg.unwrap() >= tilt - 1e-9);
    // The lifted corner is 0.1 from the ideal cube.
    assert!((r.hausdorff_cubes.unwrap() - lift).abs() < 1e-12);
    assert!(r.rms_cubes.unwrap() > 0.0);
}

#[test]
fn flipped_triangle() {
    let mut coarse = grid_cube(1);
    coarse.triangles[5].swap(1, 2);
    let fine = grid_cube(4);
    let r = evaluate(&coarse, Some(&fine), &cube_opts());
    assert_eq!(r.orientation_errors, 3);
    let o = r.angle_distance_oriented_deg.unwrap();
    assert!((o - 180.0).abs() < 1e-9, "{o}");
    assert!(r.angle_distance_unoriented_deg.unwrap() < 1e-9);
    assert_eq!(r.triangles_over_90_deg, Some(1));
    assert_eq!(r.boundary_edges, 0);
}

#[test]
fn removed_triangle_leaves_a_boundary() {
    let mut coarse = grid_cube(1);
    coarse.triangles.remove(7);
    let r = evaluate(&coarse, Some(&grid_cube(4)), &cube_opts());
    assert_eq!(r.boundary_edges, 3);
    assert_eq!(r.orientation_errors, 0);
    assert_eq!(r.non_manifold_edges, 0);
    // The hole is within the ideal surface: no angle error one way, and the
    // ideal samples over the hole still see the neighbouring faces.
    assert!(r.angle_distance_oriented_deg.is_some());
}

#[test]
fn fin_is_a_non_manifold_edge() {
    let mut coarse = grid_cube(1);
    // A third face on the edge (0,0,0)-(1,0,0), sticking out below.
    let a = index_of(&coarse, [0.0, 0.0, 0.0]) as u32;
    let b = index_of(&coarse, [1.0, 0.0, 0.0]) as u32;
    coarse.positions.push([0.5, -0.5, -0.5]);
    let c = (coarse.positions.len() - 1) as u32;
    coarse.triangles.push([a, b, c]);
    let v = validity(&coarse);
    assert_eq!(v.non_manifold_edges, 1);
    assert_eq!(v.boundary_edges, 2);
    let r = evaluate(&coarse, Some(&grid_cube(4)), &cube_opts());
    assert!(r.non_manifold_edges >= 1);
}

#[test]
fn tetrahedra_sharing_a_vertex() {
    let tet = |o: [f32; 3], s: f32, base: u32| {
        let p = vec![
            o,
            [o[0] + s, o[1], o[2]],
            [o[0], o[1] + s, o[2]],
            [o[0], o[1], o[2] + s],
        ];
        let t = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]].map(|t: [u32; 3]| t.map(|i| i + base));
        (p, t)
    };
    let (mut positions, t1) = tet([0.0; 3], 1.0, 0);
    // The second one is the first mirrored through the origin, sharing
    // vertex 0: orientation is kept by reversing its faces.
    let (p2, t2) = tet([0.0; 3], -1.0, 3);
    positions.extend_from_slice(&p2[1..]);
    let remap = |i: u32| if i == 3 { 0 } else { i };
    let mut triangles = t1.to_vec();
    triangles.extend(t2.iter().map(|t| [remap(t[0]), remap(t[2]), remap(t[1])]));
    let mesh = Mesh {
        positions,
        triangles,
        feature_kind: None,
    };
    let v = validity(&mesh);
    assert_eq!(v.non_manifold_vertices, 1);
    assert_eq!(
        (v.non_manifold_edges, v.boundary_edges, v.orientation_errors),
        (0, 0, 0)
    );
    assert_eq!(v.edges, 12);
}

#[test]
fn slivers_and_zero_area() {
    // A needle: the angle at the origin is atan(0.01) = 0.57 degrees.
    let needle = Mesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.01, 0.0]],
        triangles: vec![[0, 1, 2]],
        feature_kind: None,
    };
    let v = validity(&needle);
    assert_eq!((v.triangles_under_1_deg, v.triangles_under_4_deg), (1, 1));
    assert!((v.min_angle_deg - 0.01f64.atan().to_degrees()).abs() < 1e-4);
    assert_eq!(v.degenerate_triangles, 0);
    // A 3-degree wedge counts under 4 only.
    let t3 = 3f64.to_radians().tan() as f32;
    let wedge = Mesh {
        positions: vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, t3, 0.0]],
        ..needle.clone()
    };
    let v = validity(&wedge);
    assert_eq!((v.triangles_under_1_deg, v.triangles_under_4_deg), (0, 1));

    // Zero area: three collinear points, and three coincident points.
    let mut cube = grid_cube(1);
    cube.positions.push([2.0, 0.0, 0.0]);
    cube.positions.push([3.0, 0.0, 0.0]);
    cube.positions.push([4.0, 0.0, 0.0]);
    cube.positions.push([5.0, 5.0, 5.0]);
    cube.positions.push([5.0, 5.0, 5.0]);
    cube.positions.push([5.0, 5.0, 5.0]);
    cube.triangles.push([8, 9, 10]);
    cube.triangles.push([11, 12, 13]);
    let r = evaluate(&cube, Some(&grid_cube(4)), &cube_opts());
    assert_eq!(r.degenerate_triangles, 2);
    assert_eq!(r.invalid_triangles, 0);
    assert!((r.min_angle_deg - 45.0).abs() < 1e-12);
    // They are ignored by the angle distance.
    assert_eq!(r.angle_distance_oriented_deg, Some(0.0));
}

#[test]
fn hostile_input_does_not_panic() {
    let fine = grid_cube(4);
    let mut bad = grid_cube(1);
    bad.positions[0] = [f32::NAN, 0.0, 0.0];
    bad.positions.push([f32::INFINITY, 1.0, 1.0]);
    bad.triangles.push([0, 1, 100]);
    bad.triangles.push([u32::MAX, 2, 3]);
    bad.triangles.push([2, 2, 3]);
    bad.triangles.push([8, 1, 2]);
    let r = evaluate(&bad, Some(&fine), &cube_opts());
    assert_eq!(r.non_finite_vertices, 2);
    // Six cube triangles touch vertex 0, plus the four appended ones.
    let around_0 = grid_cube(1)
        .triangles
        .iter()
        .filter(|t| t.contains(&0))
        .count();
    assert_eq!(r.invalid_triangles, around_0 + 4);
    assert_eq!(r.degenerate_triangles, 1);
    assert!(r.boundary_edges > 0);
    assert!(r.angle_distance_oriented_deg.is_some());
    // Hostile ideal mesh, hostile everything, empty meshes.
    let _ = evaluate(&fine, Some(&bad), &cube_opts());
    let _ = evaluate(&bad, Some(&bad), &cube_opts());
    let empty = Mesh::default();
    let r = evaluate(&empty, Some(&fine), &cube_opts());
    assert_eq!(r.angle_distance_oriented_deg, None);
    assert_eq!(r.hausdorff_cubes, None);
    assert_eq!(r.min_angle_deg, 0.0);
    let r = evaluate(&fine, Some(&empty), &cube_opts());
    assert_eq!(
        (r.angle_distance_oriented_deg, r.triangles_over_30_deg),
        (None, None)
    );
    let r = evaluate(&empty, None, &EvalOptions::default());
    assert_eq!(r.vertices, 0);
    let all_nan = Mesh {
        positions: vec![[f32::NAN; 3]; 3],
        triangles: vec![[0, 1, 2]],
        feature_kind: None,
    };
    let r = evaluate(&all_nan, Some(&all_nan), &cube_opts());
    assert_eq!((r.invalid_triangles, r.non_finite_vertices), (1, 3));
    assert_eq!(r.angle_distance_oriented_deg, None);
    let (h, rms) = distances(&all_nan, &fine);
    assert!(h.is_nan() && rms.is_nan());
    // Serializes (the JSON of benchmark.md) and round-trips.
    let json = serde_json::to_string(&r).unwrap();
    let back: Report = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r);
}

#[test]
fn bounds_and_cube_size() {
    // The coarse cube lifted by 0.5: its bottom face runs through the middle
    // of the ideal cube, its top face 0.5 above the ideal top.
    let mut coarse = grid_cube(1);
    for p in &mut coarse.positions {
        p[2] += 0.5;
    }
    let fine = grid_cube(4);
    // Default bounds (the ideal unit cube, eps = 0.01): a sample of the
    // lifted bottom face (normal -z) off its centre is nearest to an ideal
    // side face, and the ideal bottom, 0.5 away, is out of the extended
    // ball: exactly 90 degrees. Nothing does worse.
    let r = evaluate(&coarse, Some(&fine), &cube_opts());
    let o = r.angle_distance_oriented_deg.unwrap();
    assert!((o - 90.0).abs() < 1e-9, "{o}");
    // Hausdorff in cube units: 0.5 world, cube size 0.25 -> 2 cubes.
    let opts = EvalOptions {
        cube_size: 0.25,
        ..cube_opts()
    };
    let r = evaluate(&coarse, Some(&fine), &opts);
    assert!((r.hausdorff_cubes.unwrap() - 2.0).abs() < 1e-12);
    assert!(
        (r.rms_cubes.unwrap()
            - evaluate(&coarse, Some(&fine), &cube_opts())
                .rms_cubes
                .unwrap()
                * 4.0)
            .abs()
            < 1e-12
    );
    // A grid box 100 wide makes eps_world = 1: every ideal face with the
    // right normal is within reach of every sample, so the distance is 0.
    let opts = EvalOptions {
        bounds: Some(([0.0; 3], [100.0; 3])),
        ..cube_opts()
    };
    let r = evaluate(&coarse, Some(&fine), &opts);
    assert_eq!(r.angle_distance_oriented_deg, Some(0.0));
}

#[test]
fn deterministic_across_thread_counts() {
    let p = sphere(24, 40.0, [100.0, 100.0, 100.0]);
    let mut q = sphere(37, 40.3, [100.2, 99.9, 100.0]);
    // Some noise so that ties and near-ties are not all exact.
    for (i, v) in q.positions.iter_mut().enumerate() {
        v[0] += ((i * 7919) % 13) as f32 * 0.003;
    }
    let opts = EvalOptions {
        bounds: Some(([0.0; 3], [200.0; 3])),
        ..EvalOptions::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                (
                    evaluate(&p, Some(&q), &opts),
                    angle_distance(&p, &q, 2.0).per_triangle_deg,
                )
            })
    };
    let (r1, a1) = run(1);
    let (r2, a2) = run(2);
    let (r3, a3) = run(3);
    assert_eq!(r1, r2);
    assert_eq!(r1, r3);
    assert_eq!(
        a1.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
        a2.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
    );
    assert_eq!(a1.len(), a3.len());
    assert!(r1.angle_distance_oriented_deg.unwrap() > 0.0);
    assert_valid(&r1);
}
