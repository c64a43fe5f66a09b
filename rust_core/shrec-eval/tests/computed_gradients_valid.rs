//! SHREC with gradients computed from the scalars must give a valid mesh
//! even where the gradients are poor: on these volumes the merge map of
//! section 8 once left pockets (a flat closed piece on an edge between two
//! selected vertices: TwoCubes 1, 1, 2.5 seed 5) and pinched edges and
//! vertices round unmerged vertices (seeds 1, 4 and 23) with the notes'
//! curvature test and k = 7.

use shrec::gradient::{reliable_gradients, ReliabilityTest, ReliableParams};
use shrec::isovert::IsovertParams;
use shrec::{extract, Extraction, Gradients, Method, NoProgress, Params};
use shrec_eval::families::{generate, Family, Generated, DEFAULT_IDEAL_RESOLUTION};
use shrec_eval::metrics::{evaluate, EvalOptions};

/// SHREC on `g` with `gradients` and the k = 7 selection.
fn extract_k7(g: &Generated, gradients: &Gradients) -> Extraction {
    let params = Params {
        isovalue: g.isovalue,
        method: Method::Shrec,
        isovert: IsovertParams {
            neighbourhood: 7,
            ..IsovertParams::default()
        },
        ..Params::default()
    };
    extract(&g.volume, Some(gradients), &params, &mut NoProgress).unwrap()
}

#[test]
fn pockets_and_pinches_are_repaired() {
    let spacing = [1.0, 1.0, 2.5];
    let reliable = ReliableParams {
        test: ReliabilityTest::Curvature,
        one_sided_at_kinks: false,
        ..ReliableParams::default()
    };
    for seed in [1, 4, 5, 23] {
        let g = generate(Family::TwoCubes, seed, spacing).unwrap();
        let gradients = reliable_gradients(&g.volume, &reliable);
        let ex = extract_k7(&g, &gradients);
        let opts = EvalOptions {
            bounds: Some(g.volume.grid().bounds()),
            cube_size: 1.0,
            ..EvalOptions::default()
        };
        let r = evaluate(&ex.mesh, None, &opts);
        let what = format!("twocubes aniso {seed}");
        assert_eq!(r.boundary_edges, 0, "{what}");
        assert_eq!(r.non_manifold_edges, 0, "{what}");
        assert_eq!(r.non_manifold_vertices, 0, "{what}");
        assert_eq!(r.orientation_errors, 0, "{what}");
        assert!(
            ex.stats.removed_pockets + ex.stats.healed_pinches > 0,
            "{what}: nothing to repair any more; choose volumes that need it"
        );
    }
}

/// Beside corners of anisotropic TwoCubes, merging left triangles that join
/// one chain to a vertex of a face beyond the corner, standing across the
/// face between them (normals along an edge vertex's line, 36 and 90
/// degrees from the ideal surface on seeds 22 and 34, and 2 degree errors
/// on 34); `folds.rs` collapses them away.
#[test]
fn triangles_across_a_sharp_line_are_collapsed() {
    let spacing = [1.0, 1.0, 2.5];
    for seed in [22, 34] {
        let g = generate(Family::TwoCubes, seed, spacing).unwrap();
        let gradients = reliable_gradients(&g.volume, &ReliableParams::default());
        let ex = extract_k7(&g, &gradients);
        let opts = EvalOptions {
            bounds: Some(g.volume.grid().bounds()),
            cube_size: 1.0,
            expected_corners: Some(Family::TwoCubes.expected_corners()),
            ..EvalOptions::default()
        };
        let ideal = g.instance.ideal_mesh(DEFAULT_IDEAL_RESOLUTION);
        let r = evaluate(&ex.mesh, Some(&ideal), &opts);
        let what = format!("twocubes aniso {seed}");
        assert!(ex.stats.unfolded_vertices > 0, "{what}: nothing collapsed");
        assert_eq!(r.degree_errors, 0, "{what}");
        let ad = r.angle_distance_oriented_deg.expect("an ideal mesh");
        assert!(ad < 30.0, "{what}: angle distance {ad:.1}");
        assert_eq!(r.non_manifold_edges + r.non_manifold_vertices, 0, "{what}");
        assert_eq!(r.boundary_edges + r.orientation_errors, 0, "{what}");
    }
}
