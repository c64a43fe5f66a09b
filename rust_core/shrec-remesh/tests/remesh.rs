//! Remeshing end to end: closed manifold output with the input's corners,
//! from clean and from broken inputs.

mod common;

use shrec::{Mesh, NoProgress};
use shrec_eval::metrics::{degree_test, validity, SHARP_DIHEDRAL_DEG};
use shrec_remesh::{remesh, Error, RemeshParams, Resolution};

fn params(cubes: usize) -> RemeshParams {
    RemeshParams {
        resolution: Resolution::Cubes(cubes),
        ..RemeshParams::default()
    }
}

fn assert_closed_manifold(mesh: &Mesh) {
    let v = validity(mesh);
    assert!(v.triangles > 0);
    assert_eq!(
        (
            v.boundary_edges,
            v.non_manifold_edges,
            v.non_manifold_vertices,
            v.orientation_errors,
            v.degenerate_triangles
        ),
        (0, 0, 0, 0, 0),
        "{v:?}"
    );
}

/// A box's rebuilt mesh: closed and manifold, its sharp-edge graph with
/// exactly the box's 8 corners, each of degree 3.
fn assert_box(mesh: &Mesh, what: &str) {
    assert_closed_manifold(mesh);
    let d = degree_test(mesh, SHARP_DIHEDRAL_DEG);
    assert_eq!(
        (d.vertices_degree_not_2, d.vertices_degree_3),
        (8, 8),
        "{what}: {d:?}"
    );
    assert!(d.sharp_edges >= 12, "{what}: {d:?}");
}

#[test]
fn a_turned_box_comes_back_closed_with_its_eight_corners() {
    let input = common::turned_box([1.0, 0.8, 0.6]);
    let out = remesh(&input, &params(40), &mut NoProgress).unwrap();
    assert_box(&out.extraction.mesh, "turned box");
    assert_eq!(out.input.boundary_edges, 0);
    assert!(out.distance.band_vertices > 0);
}

#[test]
fn a_box_with_a_hole_and_a_fin_still_gives_a_closed_manifold_mesh() {
    let mut input = common::turned_box([1.0, 0.8, 0.6]);
    // A hole: one triangle of the +x face gone.
    input.triangles.remove(10);
    // A fin on the edge between corners 0 and 1: a third triangle there.
    let (a, b) = (input.positions[0], input.positions[1]);
    input.positions.push([
        0.5 * (a[0] + b[0]),
        0.5 * (a[1] + b[1]) - 0.5,
        0.5 * (a[2] + b[2]) - 0.5,
    ]);
    input.triangles.push([0, 1, 8]);
    let out = remesh(&input, &params(40), &mut NoProgress).unwrap();
    assert_eq!(out.input.boundary_edges, 5);
    assert_eq!(out.input.non_manifold_edges, 1);
    assert_closed_manifold(&out.extraction.mesh);
}

#[test]
fn a_cancelled_remesh_says_so() {
    let input = common::turned_box([1.0, 1.0, 1.0]);
    let mut stop = |_: &str, _: f64| false;
    let e = remesh(&input, &params(20), &mut stop).unwrap_err();
    assert_eq!(e, Error::Core(shrec::Error::Cancelled));
    assert_eq!(e.to_string(), "cancelled");
}

#[test]
fn the_same_mesh_comes_out_for_one_two_and_four_threads() {
    let input = common::turned_box([1.0, 0.7, 0.4]);
    let run = |threads| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| remesh(&input, &params(32), &mut NoProgress).unwrap())
            .extraction
            .mesh
    };
    let one = run(1);
    assert_eq!(run(2), one);
    assert_eq!(run(4), one);
}

#[test]
fn random_turned_boxes_come_back_closed_with_their_eight_corners() {
    // Boxes whose shortest side spans at least 8 cubes, in random
    // orientations: none of them may lose or gain a corner.
    // SHREC_REMESH_CASES=200 runs more than the 12 of CI.
    let cases = std::env::var("SHREC_REMESH_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(12);
    let mut rng = shrec_eval::families::rng::SplitMix64::new(2026);
    for case in 0..cases {
        let half = [0, 1, 2].map(|_| rng.f64_in(0.35, 1.0));
        let axis = [0, 1, 2].map(|_| rng.f64_in(-1.0, 1.0));
        let angle = rng.f64_in(0.0, std::f64::consts::PI);
        let input = common::turned_box_about(half, axis, angle);
        let out = remesh(&input, &params(40), &mut NoProgress).unwrap();
        let what = format!("case {case}: half {half:?}, axis {axis:?}, angle {angle}");
        assert_box(&out.extraction.mesh, &what);
    }
}

#[test]
fn two_overlapping_boxes_in_one_mesh_come_back_as_their_union() {
    // Two closed shells that cut through each other: a self-intersecting
    // mesh whose winding number is 2 where they overlap.
    let (ha, ua, ta) = ([1.0, 0.6, 0.5], [0.3, 0.5, 0.8], 0.4);
    let (hb, ub, tb) = ([0.5, 0.9, 0.7], [0.9, 0.1, 0.4], 1.1);
    let shift = [0.6, 0.3, -0.2];
    let a = common::turned_box_about(ha, ua, ta);
    let b = common::turned_box_about(hb, ub, tb);
    let mut input = a.clone();
    input.positions.extend(
        b.positions
            .iter()
            .map(|p| [0, 1, 2].map(|k| p[k] + shift[k] as f32)),
    );
    input
        .triangles
        .extend(b.triangles.iter().map(|t| t.map(|v| v + 8)));
    let out = remesh(&input, &params(48), &mut NoProgress).unwrap();
    let mesh = &out.extraction.mesh;
    assert_closed_manifold(mesh);
    let volume = shrec_eval::metrics::evaluate(mesh, None, &Default::default())
        .enclosed_volume
        .unwrap();
    // The union's volume and the overlap's, by counting the points of a
    // fine lattice in either box (a point is in a turned box when turning
    // it back puts it within the half-sides).
    let inside = |p: [f64; 3], half: [f64; 3], u: [f64; 3], t: f64| {
        let len = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
        let q = common::rotate(p, u.map(|x| x / len), -t);
        (0..3).all(|k| q[k].abs() <= half[k])
    };
    let (n, side) = (160, 4.0);
    let step = side / n as f64;
    let (mut union, mut both) = (0usize, 0usize);
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let p = [i, j, k].map(|c| -0.5 * side + (c as f64 + 0.5) * step);
                let pb = [0, 1, 2].map(|c| p[c] - shift[c]);
                let (ia, ib) = (inside(p, ha, ua, ta), inside(pb, hb, ub, tb));
                union += usize::from(ia || ib);
                both += usize::from(ia && ib);
            }
        }
    }
    let cell = step * step * step;
    let (union, overlap) = (union as f64 * cell, both as f64 * cell);
    assert!(
        overlap > 0.1 * union,
        "the boxes must overlap: {overlap} of {union}"
    );
    assert!(
        (volume - union).abs() < 0.02 * union,
        "{volume} against the union's {union} (overlap {overlap})"
    );
}
