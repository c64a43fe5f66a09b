//! The FFI's runs against the core called directly, and the boundary's
//! guarantees: panics caught, cancel distinct, bad buffers refused.

use shrec::{NoProgress, Params};
use shrec_eval::families::{generate, Family};
use shrec_ffi::error::guarded;
use shrec_ffi::input::{ScalarType, VolumeInput};
use shrec_ffi::options::{parse, ExtractOptions};
use shrec_ffi::run;
use shrec_ffi::Status;

fn small_twocubes() -> shrec_eval::families::Generated {
    generate(Family::TwoCubes, 7, [2.5, 2.5, 2.5]).unwrap()
}

fn bytes(values: &[f32]) -> Vec<u8> {
    values.iter().flat_map(|v| v.to_ne_bytes()).collect()
}

/// The host's view of `g`'s samples `scalars` (its values as bytes).
fn input_of<'a>(g: &shrec_eval::families::Generated, scalars: &'a [u8]) -> VolumeInput<'a> {
    let grid = g.volume.grid();
    VolumeInput {
        bytes: scalars,
        scalar_type: ScalarType::F32,
        dims: grid.dims(),
        spacing: grid.spacing(),
        origin: grid.origin(),
    }
}

#[test]
fn extraction_is_the_cores_own() {
    let g = small_twocubes();
    let scalars = bytes(g.volume.values());
    let input = input_of(&g, &scalars);
    let gradients: Vec<f32> = g.gradients.values().iter().flatten().copied().collect();
    let options: ExtractOptions = parse(&format!(r#"{{"isovalue": {}}}"#, g.isovalue)).unwrap();
    let ours = run::extract(&input, Some(&gradients), &options, &mut NoProgress).unwrap();
    let params = Params {
        isovalue: g.isovalue,
        ..Params::default()
    };
    let core = shrec::extract(&g.volume, Some(&g.gradients), &params, &mut NoProgress).unwrap();
    assert_eq!(ours.mesh, core.mesh);
    assert!(ours.mesh.num_triangles() > 1000);
    assert_eq!(ours.stats["gradients"], "input");
    assert_eq!(
        ours.stats["extraction"]["triangles"],
        core.mesh.num_triangles()
    );
}

#[test]
fn a_panic_below_becomes_an_error() {
    let g = small_twocubes();
    let scalars = bytes(g.volume.values());
    let input = input_of(&g, &scalars);
    let options: ExtractOptions = parse(&format!(
        r#"{{"isovalue": {}, "debug_panic_at_stage": "merging"}}"#,
        g.isovalue
    ))
    .unwrap();
    let e = guarded(|| run::extract(&input, None, &options, &mut NoProgress)).unwrap_err();
    assert_eq!(e.status, Status::Panic);
    assert!(
        e.message
            .ends_with("deliberate panic at stage \"merging\" (debug_panic_at_stage)"),
        "{}",
        e.message
    );
    // Cancel at the first report: its own status and the core's message.
    let mut stop = |_: &str, _: f64| false;
    let options: ExtractOptions = parse(&format!(r#"{{"isovalue": {}}}"#, g.isovalue)).unwrap();
    let e = guarded(|| run::extract(&input, None, &options, &mut stop)).unwrap_err();
    assert_eq!(
        (e.status, e.message.as_str()),
        (Status::Cancelled, "cancelled")
    );
}

#[test]
fn remesh_errors_name_the_problem() {
    let e = run::remesh(
        &[0.0; 9],
        &[0, 1, 2],
        &parse(r#"{"cubes": 20, "voxel_size": 0.1}"#).unwrap(),
        &mut NoProgress,
    )
    .unwrap_err();
    assert_eq!(e.status, Status::InvalidArgument);
    assert_eq!(
        e.message,
        "give either cubes or voxel_size for a remesh, not both"
    );
    let e = run::remesh(&[0.0; 9], &[0, 1, 2], &parse("").unwrap(), &mut NoProgress).unwrap_err();
    assert_eq!(
        e.message,
        "every triangle of the input mesh has zero area: there is no surface to rebuild"
    );
}

#[test]
fn pieces_through_the_options_give_the_whole_mesh() {
    let g = small_twocubes();
    let grid = *g.volume.grid();
    let [nx, ny, nz] = grid.dims();
    let layer = nx * ny;
    let scalars = bytes(g.volume.values());
    let gradients: Vec<f32> = g.gradients.values().iter().flatten().copied().collect();
    let whole = run::extract(
        &input_of(&g, &scalars),
        Some(&gradients),
        &parse(&format!(
            r#"{{"isovalue": {}, "inside": "below"}}"#,
            g.isovalue
        ))
        .unwrap(),
        &mut NoProgress,
    )
    .unwrap();
    let in_space = |m: &shrec::Mesh| -> Vec<[[u32; 3]; 3]> {
        m.triangles
            .iter()
            .map(|t| t.map(|v| m.positions[v as usize].map(f32::to_bits)))
            .collect()
    };
    let halo = 16;
    let cuts = [0, (nz - 1) / 3, nz - 1];
    let mut together = Vec::new();
    for c in cuts.windows(2) {
        let (w0, w1) = (c[0].saturating_sub(halo), (c[1] + 1 + halo).min(nz));
        let input = VolumeInput {
            bytes: &scalars[4 * w0 * layer..4 * w1 * layer],
            dims: [nx, ny, w1 - w0],
            ..input_of(&g, &scalars)
        };
        let options = format!(
            r#"{{"isovalue": {}, "inside": "below", "piece": {{"whole_layers": {nz}, "first_layer": {w0}, "core": [{}, {}]}}}}"#,
            g.isovalue, c[0], c[1]
        );
        let piece = run::extract(
            &input,
            Some(&gradients[3 * w0 * layer..3 * w1 * layer]),
            &parse(&options).unwrap(),
            &mut NoProgress,
        )
        .unwrap();
        together.extend(in_space(&piece.mesh));
    }
    assert_eq!(together, in_space(&whole.mesh));
    let e = run::extract(
        &input_of(&g, &scalars),
        None,
        &parse(r#"{"piece": {"whole_layers": 2, "first_layer": 0, "core": [0, 1]}}"#).unwrap(),
        &mut NoProgress,
    )
    .unwrap_err();
    assert_eq!(
        e.message,
        "a piece needs an explicit isovalue: one piece's range is not the whole grid's"
    );
}
