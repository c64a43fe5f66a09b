//! Debian's real CT example: the InVesalius project `Cranium.inv3` (package
//! `invesalius-examples`), read, extracted at bone through the `shrec` binary
//! with the default method and computed gradients, and checked to be a
//! manifold that is open only where the scan's extent cuts the head.
//!
//! Without the file the tests print that they were skipped, unless
//! `SHREC_REQUIRE_CT=1` (as `scripts/test-all.sh` sets it), where they fail.

use shrec::{Grid, Volume};
use shrec_eval::metrics::{grid_boundary, validity, GRID_BOUNDARY_MARGIN_CUBES};
use shrec_io::inv3::read_inv3;
use shrec_io::mesh::read_mesh;
use shrec_io::nrrd::{read_scalar_volume, write_scalar_data, ScalarData, ScalarType, WriteOptions};
use std::path::Path;
use std::process::Command;

const CRANIUM: &str = "/usr/share/doc/invesalius-examples/examples/Cranium.inv3";

/// Bone in CT: compact bone is several hundred HU and more, soft tissue below
/// about 100 HU. 400 HU keeps the skull and the head holder and leaves out
/// soft tissue and the partial-volume rim around it.
const BONE_HU: &str = "400";

/// The path of the Cranium file, or `None` (with a note) when it is missing
/// and not required.
fn cranium(test: &str) -> Option<&'static Path> {
    let p = Path::new(CRANIUM);
    if p.exists() {
        return Some(p);
    }
    assert!(
        std::env::var("SHREC_REQUIRE_CT").as_deref() != Ok("1"),
        "{CRANIUM} is missing and SHREC_REQUIRE_CT=1: install it with \
         `apt-get install invesalius-examples`"
    );
    eprintln!(
        "{test}: skipped, {CRANIUM} not found (apt-get install invesalius-examples; \
         SHREC_REQUIRE_CT=1 makes this a failure)"
    );
    None
}

#[test]
fn cranium_reads_with_its_geometry() {
    let Some(path) = cranium("cranium_reads_with_its_geometry") else {
        return;
    };
    let f = read_inv3(path).unwrap();
    let g = f.volume.grid();
    assert_eq!(g.dims(), [256, 256, 108]);
    let s = g.spacing();
    assert!((s[0] - 0.957_031_2).abs() < 1e-9, "{s:?}");
    assert!((s[1] - 0.957_031_2).abs() < 1e-9, "{s:?}");
    assert_eq!(s[2], 1.5);
    assert_eq!(f.scalar_type, ScalarType::Int16);
    // Hounsfield units: air at -1024, the densest bone near 3000.
    assert_eq!(f.volume.range().unwrap(), (-1024.0, 2986.0));
    assert!(f
        .key_values
        .contains(&("inv3_modality".to_string(), "CT".to_string())));

    // `shrec convert` writes the same samples as int16 NRRD.
    let dir = tempfile::tempdir().unwrap();
    let nrrd = dir.path().join("cranium.nrrd");
    shrec_ok(&[
        "convert".as_ref(),
        CRANIUM.as_ref(),
        "-o".as_ref(),
        nrrd.as_os_str(),
    ]);
    let back = read_scalar_volume(&nrrd).unwrap();
    assert_eq!(back.scalar_type, ScalarType::Int16);
    assert_eq!(back.volume, f.volume);
}

/// The block of the grid the extraction test runs on, vertex ranges
/// `lo..hi` per axis: the face from the teeth to the orbits, cut by the scan
/// at z = 0. The whole head takes too long for the unoptimised test build;
/// `scripts/render-cranium.sh` extracts all of it.
const BLOCK_LO: [usize; 3] = [96, 160, 0];
const BLOCK_HI: [usize; 3] = [192, 256, 40];

/// The samples of `volume` in the vertex ranges `lo..hi`, with their world
/// positions kept.
fn crop(volume: &Volume, lo: [usize; 3], hi: [usize; 3]) -> (Grid, Vec<i16>) {
    let g = volume.grid();
    let dims = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let mut values = Vec::with_capacity(dims.iter().product());
    for k in lo[2]..hi[2] {
        for j in lo[1]..hi[1] {
            for i in lo[0]..hi[0] {
                values.push(volume.value(i, j, k) as i16);
            }
        }
    }
    let grid = Grid::new(dims, g.spacing(), g.position(lo[0], lo[1], lo[2])).unwrap();
    (grid, values)
}

fn shrec_ok(args: &[&std::ffi::OsStr]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_shrec"))
        .args(args)
        .output()
        .expect("the shrec binary runs");
    assert!(
        out.status.success(),
        "shrec {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[test]
fn cranium_bone_surface_is_manifold_and_open_only_at_the_grid_boundary() {
    let Some(path) = cranium("cranium_bone_surface_is_manifold_and_open_only_at_the_grid_boundary")
    else {
        return;
    };
    let dir = tempfile::tempdir().unwrap();
    // The whole head through `shrec extract FILE.inv3`, with the fast
    // Marching Cubes: the command reads the project file itself.
    let mc = dir.path().join("cranium-mc.ply");
    let stdout = shrec_ok(&[
        "extract".as_ref(),
        path.as_os_str(),
        "--iso".as_ref(),
        BONE_HU.as_ref(),
        "--method".as_ref(),
        "mc".as_ref(),
        "-o".as_ref(),
        mc.as_os_str(),
    ]);
    assert!(stdout.contains("mc: isovalue 400"), "{stdout}");

    // SHREC with computed gradients (the defaults) on a block of the head.
    let file = read_inv3(path).unwrap();
    let (grid, values) = crop(&file.volume, BLOCK_LO, BLOCK_HI);
    let block = dir.path().join("block.nrrd");
    write_scalar_data(
        &block,
        &grid,
        &ScalarData::Int16(values),
        &WriteOptions::default(),
    )
    .unwrap();
    let mesh_path = dir.path().join("block.ply");
    let stdout = shrec_ok(&[
        "extract".as_ref(),
        block.as_os_str(),
        "--iso".as_ref(),
        BONE_HU.as_ref(),
        "-o".as_ref(),
        mesh_path.as_os_str(),
    ]);
    assert!(stdout.contains("shrec: isovalue 400"), "{stdout}");
    eprintln!("{stdout}");

    let mesh = read_mesh(&mesh_path).unwrap();
    assert!(mesh.num_triangles() > 5_000, "{}", mesh.num_triangles());
    let v = validity(&mesh);
    let margin = grid.spacing().map(|s| s * GRID_BOUNDARY_MARGIN_CUBES);
    let b = grid_boundary(&mesh, grid.bounds(), margin);
    eprintln!("{v:?}\n{b:?}");
    assert_eq!(v.non_manifold_edges, 0, "{v:?}");
    assert_eq!(v.orientation_errors, 0, "{v:?}");
    assert_eq!(v.invalid_triangles, 0, "{v:?}");
    // The block cuts the bone on its faces: the surface is open there and
    // nowhere else. Merging pulls stretches of the cut onto features a few
    // cubes inside, so the test is on loops: every loop of boundary edges
    // reaches the box.
    assert!(b.boundary_edges_on_box > 0, "{b:?}");
    assert_eq!(b.holes, 0, "{b:?}");
    // No pinch anywhere, on the cut either: a single-vertex cube whose
    // ambiguous facet lies on the grid boundary is separated (manifold
    // rule), and needle collapses never join two vertices of the cut.
    assert_eq!(v.non_manifold_vertices, 0, "{v:?} {b:?}");
}

#[test]
fn inv3_errors_name_the_file_and_the_problem() {
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.inv3");
    std::fs::write(&bad, b"<?xml version=\"1.0\"?>").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_shrec"))
        .args([
            "extract".as_ref(),
            bad.as_os_str(),
            "--iso".as_ref(),
            "1".as_ref(),
        ])
        .args(["-o".as_ref(), dir.path().join("m.ply").as_os_str()])
        .output()
        .expect("the shrec binary runs");
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("bad.inv3: not an InVesalius project"), "{e}");
}
