//! SHREC on full-size benchmark volumes with exact gradients, measured the
//! way the suite measures it: the quality the isotropic full suite reaches on
//! every Flange and on most TwoCubes volumes must not regress.

use shrec::{extract, Method, NoProgress, Params};
use shrec_eval::families::{generate, Family, DEFAULT_IDEAL_RESOLUTION};
use shrec_eval::metrics::{evaluate, EvalOptions, Report};

fn shrec_report(family: Family, seed: u64) -> Report {
    shrec_report_at(family, seed, [1.0; 3])
}

fn shrec_report_at(family: Family, seed: u64, spacing: [f64; 3]) -> Report {
    let g = generate(family, seed, spacing).unwrap();
    let params = Params {
        isovalue: g.isovalue,
        method: Method::Shrec,
        ..Params::default()
    };
    let ex = extract(&g.volume, Some(&g.gradients), &params, &mut NoProgress).unwrap();
    let finest = spacing.iter().copied().fold(f64::INFINITY, f64::min);
    let ideal = g.instance.ideal_mesh(DEFAULT_IDEAL_RESOLUTION * finest);
    let opts = EvalOptions {
        bounds: Some(g.volume.grid().bounds()),
        cube_size: finest,
        expected_corners: Some(family.expected_corners()),
        ..EvalOptions::default()
    };
    evaluate(&ex.mesh, Some(&ideal), &opts)
}

fn assert_clean(r: &Report, what: &str) {
    assert_eq!(r.boundary_edges, 0, "{what}");
    assert_eq!(r.non_manifold_edges, 0, "{what}");
    assert_eq!(r.non_manifold_vertices, 0, "{what}");
    assert_eq!(r.orientation_errors, 0, "{what}");
    assert_eq!(r.degenerate_triangles, 0, "{what}");
    assert_eq!(r.triangles_under_1_deg, 0, "{what}");
    assert_eq!(r.triangles_over_90_deg, Some(0), "{what}: a fold");
}

#[test]
fn flange_edges_are_clean_chains() {
    // Both circles of both annuli, convex and concave 90-degree edges: every
    // isotropic Flange volume of the full suite has no degree error and an
    // angle distance under 6 degrees.
    let r = shrec_report(Family::Flange, 1);
    assert_clean(&r, "flange 1");
    assert_eq!(r.degree_errors, 0);
    let angle = r.angle_distance_oriented_deg.unwrap();
    assert!(angle < 5.0, "angle distance {angle}");
}

#[test]
fn twocubes_corners_are_single_vertices() {
    // 14 convex and 6 saddle corners, each one degree-3 vertex of the sharp
    // graph, and the faces within a degree of the ideal ones.
    let r = shrec_report(Family::TwoCubes, 3);
    assert_clean(&r, "twocubes 3");
    assert_eq!(r.sharp_vertices_degree_3, 20);
    assert_eq!(r.degree_errors, 0);
    let angle = r.angle_distance_oriented_deg.unwrap();
    assert!(angle < 1.0, "angle distance {angle}");
}

#[test]
fn twocubes_corners_thinner_than_a_cube_keep_their_vertex() {
    // At 1, 1, 2.5 spacing, seed 1 has a corner whose tip holds a grid
    // vertex of its own (a closed component of 8 dual vertices), seed 11 a
    // corner cube reaching only a cap between two chains; both corners lost
    // every triangle in the collapse, and seed 1's next corner had its third
    // chain across a quadrilateral diagonal (angle distances were 41.4 and
    // 51.8 degrees).
    for seed in [1, 11] {
        let r = shrec_report_at(Family::TwoCubes, seed, [1.0, 1.0, 2.5]);
        let what = format!("twocubes aniso {seed}");
        assert_clean(&r, &what);
        assert_eq!(r.sharp_vertices_degree_3, 20, "{what}");
        assert_eq!(r.degree_errors, 0, "{what}");
        let angle = r.angle_distance_oriented_deg.unwrap();
        assert!(angle < 5.0, "{what}: angle distance {angle}");
    }
}
