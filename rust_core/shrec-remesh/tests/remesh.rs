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

#[test]
fn a_turned_box_comes_back_closed_with_its_eight_corners() {
    let input = common::turned_box([1.0, 0.8, 0.6]);
    let out = remesh(&input, &params(40), &mut NoProgress).unwrap();
    let mesh = &out.extraction.mesh;
    assert_closed_manifold(mesh);
    let d = degree_test(mesh, SHARP_DIHEDRAL_DEG);
    assert_eq!(
        (d.vertices_degree_not_2, d.vertices_degree_3),
        (8, 8),
        "{d:?}"
    );
    assert!(d.sharp_edges > 0);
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
        let mesh = &out.extraction.mesh;
        assert_closed_manifold(mesh);
        let d = degree_test(mesh, SHARP_DIHEDRAL_DEG);
        assert_eq!(
            (d.vertices_degree_not_2, d.vertices_degree_3),
            (8, 8),
            "case {case}: half {half:?}, axis {axis:?}, angle {angle}: {d:?}"
        );
    }
}
