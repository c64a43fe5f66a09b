//! SHREC with gradients computed from the scalars must give a valid mesh
//! even where the gradients are poor: on these volumes the merge map of
//! section 8 once left pockets (a flat closed piece on an edge between two
//! selected vertices: TwoCubes 1, 1, 2.5 seed 5) and pinched edges and
//! vertices round unmerged vertices (seeds 1, 4 and 23) with the notes'
//! curvature test and k = 7.

use shrec::gradient::{reliable_gradients, ReliabilityTest, ReliableParams};
use shrec::isovert::IsovertParams;
use shrec::{extract, Method, NoProgress, Params};
use shrec_eval::families::{generate, Family};
use shrec_eval::metrics::{evaluate, EvalOptions};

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
        let params = Params {
            isovalue: g.isovalue,
            method: Method::Shrec,
            isovert: IsovertParams {
                neighbourhood: 7,
                ..IsovertParams::default()
            },
            ..Params::default()
        };
        let ex = extract(&g.volume, Some(&gradients), &params, &mut NoProgress).unwrap();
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
