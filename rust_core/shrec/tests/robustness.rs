//! The core's rows of docs/robustness.md: each bad input and the exact
//! message a user of the command line or of a host sees for it.

use shrec::{extract, Error, Gradients, Grid, Method, NoProgress, Params, Volume};

/// A ball of radius 5 on a 16^3 grid, as a distance, with its gradients.
fn ball() -> (Volume, Gradients) {
    let grid = Grid::new([16; 3], [1.0; 3], [0.0; 3]).unwrap();
    let mut values = Vec::new();
    let mut grads = Vec::new();
    for k in 0..16 {
        for j in 0..16 {
            for i in 0..16 {
                let d = [i as f32 - 7.5, j as f32 - 7.3, k as f32 - 7.1];
                let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                values.push(r - 5.0);
                grads.push(d.map(|c| c / r));
            }
        }
    }
    (
        Volume::new(grid, values).unwrap(),
        Gradients::new(&grid, grads).unwrap(),
    )
}

fn shrec_at(iso: f64) -> Params {
    Params {
        isovalue: iso,
        ..Params::default()
    }
}

#[test]
fn an_infinite_scalar_is_named_with_its_vertex() {
    let (v, g) = ball();
    let mut values = v.into_values();
    values[3 + 16 * (4 + 16 * 5)] = f32::INFINITY;
    let v = Volume::new(*g_grid(), values).unwrap();
    let e = extract(&v, Some(&g), &shrec_at(0.0), &mut NoProgress).unwrap_err();
    assert_eq!(
        e.to_string(),
        "scalar value at vertex (3, 4, 5) is inf; every scalar must be finite"
    );
}

fn g_grid() -> &'static Grid {
    static GRID: std::sync::OnceLock<Grid> = std::sync::OnceLock::new();
    GRID.get_or_init(|| Grid::new([16; 3], [1.0; 3], [0.0; 3]).unwrap())
}

#[test]
fn a_constant_volume_has_no_surface_at_its_value() {
    let grid = *g_grid();
    let v = Volume::new(grid, vec![7.0; grid.num_vertices()]).unwrap();
    let g = Gradients::new(&grid, vec![[1.0, 0.0, 0.0]; grid.num_vertices()]).unwrap();
    let e = extract(&v, Some(&g), &shrec_at(7.0), &mut NoProgress).unwrap_err();
    assert_eq!(
        e.to_string(),
        "the isosurface at isovalue 7 is empty (no active cube)"
    );
    let e = extract(&v, Some(&g), &shrec_at(7.5), &mut NoProgress).unwrap_err();
    assert_eq!(
        e.to_string(),
        "isovalue 7.5 is outside the data range [7, 7]: the isosurface is empty"
    );
}

#[test]
fn negative_spacing_and_overflowing_dims_are_refused() {
    assert_eq!(
        Grid::new([4, 4, 4], [1.0, -0.5, 1.0], [0.0; 3])
            .unwrap_err()
            .to_string(),
        "spacing along y is -0.5; it must be a positive finite number"
    );
    assert_eq!(
        Grid::new([4, 4, 4], [1.0, 1.0, f64::NAN], [0.0; 3])
            .unwrap_err()
            .to_string(),
        "spacing along z is NaN; it must be a positive finite number"
    );
    let huge = 1usize << 22;
    assert_eq!(
        Grid::new([huge, huge, huge], [1.0; 3], [0.0; 3])
            .unwrap_err()
            .to_string(),
        "grid dimensions [4194304, 4194304, 4194304] overflow the addressable number of vertices"
    );
}

#[test]
fn a_gradient_array_of_another_size_is_refused() {
    let grid = *g_grid();
    let small = Grid::new([16, 16, 15], [1.0; 3], [0.0; 3]).unwrap();
    let (v, _) = ball();
    let g = Gradients::new(&small, vec![[1.0, 0.0, 0.0]; small.num_vertices()]).unwrap();
    let e = extract(&v, Some(&g), &shrec_at(0.0), &mut NoProgress).unwrap_err();
    assert_eq!(
        e.to_string(),
        "gradient array has 3840 values, expected 4096 (one per grid vertex)"
    );
    assert_eq!(
        Gradients::new(&grid, vec![[0.0; 3]; 10])
            .unwrap_err()
            .to_string(),
        "gradient array has 10 values, expected 4096 (one per grid vertex)"
    );
}

#[test]
fn given_gradients_that_are_all_missing_are_refused_but_extraction_copes() {
    let grid = *g_grid();
    let (v, g) = ball();
    assert_eq!(g.check_usable(), Ok(()));
    for bad in [[0.0f32; 3], [f32::NAN; 3], [1e-4, 0.0, 0.0]] {
        let none = Gradients::new(&grid, vec![bad; grid.num_vertices()]).unwrap();
        let e = none.check_usable().unwrap_err();
        assert_eq!(e, Error::NoUsableGradients);
        assert_eq!(
            e.to_string(),
            "every gradient vector is zero or not finite, so none gives a direction: give the gradients of these scalars, or have them computed from the scalars (reliable or central)"
        );
        // Extraction itself takes them (computed reliable gradients can
        // all be missing): every vertex falls back to its cube's edge
        // points, and the mesh is still closed and manifold.
        for method in [Method::Shrec, Method::MergeSharp, Method::Dc] {
            let p = Params {
                method,
                ..shrec_at(0.0)
            };
            let mesh = extract(&v, Some(&none), &p, &mut NoProgress).unwrap().mesh;
            assert!(mesh.num_triangles() > 100, "{method:?}");
            let mut edges = std::collections::HashMap::new();
            for t in &mesh.triangles {
                for e in 0..3 {
                    let (a, b) = (t[e], t[(e + 1) % 3]);
                    *edges.entry((a.min(b), a.max(b))).or_insert(0) += 1;
                }
            }
            assert!(
                edges.values().all(|&n| n == 2),
                "{method:?}: not closed and manifold"
            );
        }
    }
    // Half of them missing: a mesh, closed.
    let mut some = g.values().into_owned();
    for (i, x) in some.iter_mut().enumerate() {
        if i % 2 == 0 {
            *x = [0.0; 3];
        }
    }
    let some = Gradients::new(&grid, some).unwrap();
    let mesh = extract(&v, Some(&some), &shrec_at(0.0), &mut NoProgress)
        .unwrap()
        .mesh;
    assert!(mesh.num_triangles() > 100);
}

#[test]
fn a_cancel_in_the_middle_stops_with_its_own_message() {
    let (v, g) = ball();
    let mut stages = Vec::new();
    let mut cancel_at_merging = |stage: &str, _: f64| {
        stages.push(stage.to_string());
        stage != "selection"
    };
    let e = extract(&v, Some(&g), &shrec_at(0.0), &mut cancel_at_merging).unwrap_err();
    assert_eq!(e, Error::Cancelled);
    assert_eq!(e.to_string(), "cancelled");
    assert_eq!(
        stages,
        ["active cubes", "vertex locations", "selection"],
        "stopped at the first report that asked to"
    );
}
