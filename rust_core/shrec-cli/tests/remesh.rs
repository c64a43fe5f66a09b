//! `shrec remesh` end to end: the sharp CAD meshes of Debian's
//! `libcgal-demo`, and the errors a user sees.
//!
//! The CAD meshes are not in the repository: `scripts/cgal-meshes.sh`
//! extracts them and `scripts/test-all.sh` points `SHREC_CGAL_MESHES` at
//! them and sets `SHREC_REQUIRE_CGAL=1`, where their absence fails the test.
//! Elsewhere the test says it was skipped.

use shrec_eval::metrics::{degree_test, validity, SHARP_DIHEDRAL_DEG};
use shrec_io::mesh::read_mesh;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The resolution of the acceptance runs (docs/remesh.md).
const CUBES: &str = "200";

/// The meshes whose sharp-edge graph comes back at 200 cubes with exactly
/// the input's number of vertices of degree other than 2. docs/remesh.md
/// reports the others: thin parts (rotor's blades, blade's open sheet),
/// creases within 2 degrees of the test's threshold (turbine,
/// couplingdown), and a sharp chain broken once (oblong, tripod).
const SAME_CORNERS: [&str; 9] = [
    "fandisk", "anchor", "joint", "pinion", "part", "spool", "cross", "dragknob", "itemb",
];

fn shrec(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shrec"))
        .args(args)
        .output()
        .expect("the shrec binary runs")
}

fn cad_meshes(test: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("SHREC_CGAL_MESHES").map(PathBuf::from);
    if let Some(d) = dir.filter(|d| d.join("fandisk.off").exists()) {
        return Some(d);
    }
    assert!(
        std::env::var("SHREC_REQUIRE_CGAL").as_deref() != Ok("1"),
        "SHREC_REQUIRE_CGAL=1 but SHREC_CGAL_MESHES holds no fandisk.off: run \
         scripts/cgal-meshes.sh DIR (needs apt-get install libcgal-demo)"
    );
    eprintln!("{test}: skipped, SHREC_CGAL_MESHES not set (see scripts/cgal-meshes.sh)");
    None
}

fn remesh(input: &Path, output: &Path, extra: &[&str]) -> String {
    let mut args = vec![
        "remesh",
        input.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = shrec(&args);
    assert!(
        out.status.success(),
        "shrec {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn every_cad_mesh_comes_back_closed_and_manifold_and_most_with_their_corners() {
    let Some(dir) = cad_meshes("every_cad_mesh_comes_back_closed_and_manifold") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| {
            let p = e.ok()?.path();
            (p.extension()? == "off").then(|| p.file_stem()?.to_str().map(String::from))?
        })
        .collect();
    names.sort();
    assert_eq!(names.len(), 15, "{names:?}");
    for name in &names {
        let input = dir.join(format!("{name}.off"));
        let output = tmp.path().join(format!("{name}.ply"));
        remesh(&input, &output, &["--cubes", CUBES]);
        let mesh = read_mesh(&output).unwrap();
        let v = validity(&mesh);
        assert_eq!(
            (
                v.boundary_edges,
                v.non_manifold_edges,
                v.non_manifold_vertices,
                v.orientation_errors,
                v.invalid_triangles
            ),
            (0, 0, 0, 0, 0),
            "{name}: {v:?}"
        );
        if SAME_CORNERS.contains(&name.as_str()) {
            let own = degree_test(&read_mesh(&input).unwrap(), SHARP_DIHEDRAL_DEG);
            let got = degree_test(&mesh, SHARP_DIHEDRAL_DEG);
            assert_eq!(
                got.vertices_degree_not_2, own.vertices_degree_not_2,
                "{name}: degree != 2 vertices"
            );
        }
    }
}

#[test]
fn fandisk_is_judged_against_its_own_sharp_edge_graph() {
    let Some(dir) = cad_meshes("fandisk_is_judged_against_its_own_sharp_edge_graph") else {
        return;
    };
    let tmp = tempfile::tempdir().unwrap();
    let input = dir.join("fandisk.off");
    let output = tmp.path().join("fandisk.ply");
    let said = remesh(&input, &output, &["--cubes", CUBES]);
    assert!(
        said.contains("12946 triangles (0 degenerate), 0 boundary edges"),
        "{said}"
    );
    let out = shrec(&[
        "eval",
        output.to_str().unwrap(),
        "--ideal",
        input.to_str().unwrap(),
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("ideal mesh: 24 sharp-graph vertices of degree != 2"),
        "{text}"
    );
    assert!(
        text.contains("24 sharp-graph vertices of degree != 2 (expected 24), degree errors 0"),
        "{text}"
    );
}

/// A tetrahedron as OFF text whose first vertex is `first_vertex`.
fn tetra_off(first_vertex: &str) -> String {
    format!("OFF\n4 4 0\n{first_vertex}\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n")
}

#[test]
fn a_tetrahedron_remeshes_and_bad_requests_say_why() {
    let tmp = tempfile::tempdir().unwrap();
    let good = tmp.path().join("tetra.off");
    std::fs::write(&good, tetra_off("0 0 0")).unwrap();
    let out = tmp.path().join("out.ply");
    let said = remesh(&good, &out, &["--cubes", "24"]);
    assert!(
        said.contains("4 vertices, 4 triangles (0 degenerate), 0 boundary edges"),
        "{said}"
    );
    let d = degree_test(&read_mesh(&out).unwrap(), SHARP_DIHEDRAL_DEG);
    assert_eq!(
        (d.vertices_degree_not_2, d.vertices_degree_3),
        (4, 4),
        "{d:?}"
    );

    // The same as a scan: blurred, noisy intensities and computed gradients.
    let said = remesh(&good, &out, &["--cubes", "24", "--ct", "--seed", "3"]);
    assert!(
        said.contains("CT-like volume: psf 0.7 cubes, noise 0.01"),
        "{said}"
    );
    let v = validity(&read_mesh(&out).unwrap());
    assert!(v.triangles > 100, "{v:?}");
    assert_eq!((v.boundary_edges, v.non_manifold_edges), (0, 0), "{v:?}");

    let fails = |args: &[&str]| {
        let o = shrec(args);
        assert!(!o.status.success(), "{args:?} should fail");
        String::from_utf8(o.stderr).unwrap()
    };
    let (g, o) = (good.to_str().unwrap(), out.to_str().unwrap());
    let e = fails(&["remesh", g, "-o", o, "--cubes", "3"]);
    assert!(
        e.contains(
            "resolution of 3 cubes along the longest side is too coarse: at least 8 are needed"
        ),
        "{e}"
    );
    let e = fails(&["remesh", g, "-o", o, "--voxel-size=-1"]);
    assert!(
        e.contains("voxel size -1 is not a positive finite number"),
        "{e}"
    );
    let e = fails(&["remesh", g, "-o", o, "--voxel-size", "1e-5"]);
    assert!(e.contains("more than the limit of 1073741824"), "{e}");
    let flat = tmp.path().join("flat.off");
    std::fs::write(&flat, "OFF\n3 1 0\n0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n").unwrap();
    let e = fails(&["remesh", flat.to_str().unwrap(), "-o", o]);
    assert!(
        e.contains("every triangle of the input mesh has zero area"),
        "{e}"
    );
    let missing = tmp.path().join("missing.off");
    let e = fails(&["remesh", missing.to_str().unwrap(), "-o", o]);
    assert!(e.contains("missing.off"), "{e}");
}
