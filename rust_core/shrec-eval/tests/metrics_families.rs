//! The metrics on the benchmark's own ideal meshes (SHREC paper sections
//! 13.1 and 13.3): an ideal mesh is a clean closed surface whose sharp
//! skeleton has exactly the family's corners, and it is at angle distance
//! exactly 0 from itself.

use shrec_eval::families::{family_grid, Family, Instance, DEFAULT_IDEAL_RESOLUTION};
use shrec_eval::metrics::{evaluate, EvalOptions};
use std::time::Instant;

#[test]
fn ideal_meshes_pass_their_own_benchmark() {
    for family in Family::ALL {
        let grid = family_grid(family, [1.0; 3]).unwrap();
        let instance = Instance::new(family, 1, &grid);
        let ideal = instance.ideal_mesh(DEFAULT_IDEAL_RESOLUTION);
        let opts = EvalOptions {
            bounds: Some(grid.bounds()),
            expected_corners: Some(family.expected_corners()),
            ..EvalOptions::default()
        };
        let t = Instant::now();
        let r = evaluate(&ideal, Some(&ideal), &opts);
        println!(
            "{}: {} triangles, evaluated against itself in {:.2} s, min angle {:.1} deg",
            family.name(),
            r.triangles,
            t.elapsed().as_secs_f64(),
            r.min_angle_deg
        );
        assert_eq!(r.degree_errors, 0, "{family:?}");
        assert_eq!(r.sharp_vertices_degree_not_2, family.expected_corners());
        assert_eq!(r.sharp_vertices_degree_3, family.expected_corners());
        assert_eq!(r.angle_distance_oriented_deg, Some(0.0), "{family:?}");
        assert_eq!(r.angle_distance_unoriented_deg, Some(0.0), "{family:?}");
        assert_eq!(r.triangles_over_30_deg, Some(0));
        assert!(r.hausdorff_cubes.unwrap() < 1e-9);
        assert_eq!(
            (
                r.non_manifold_edges,
                r.non_manifold_vertices,
                r.boundary_edges,
                r.orientation_errors,
                r.degenerate_triangles,
                r.invalid_triangles,
            ),
            (0, 0, 0, 0, 0, 0),
            "{family:?}"
        );
    }
}
