//! The command line's rows of docs/robustness.md: each bad input, the exact
//! message on standard error, and nothing written where the run failed.

use std::path::{Path, PathBuf};
use std::process::Command;

/// Runs `shrec`, which must fail; returns its standard error.
fn fails(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_shrec"))
        .args(args)
        .output()
        .expect("the shrec binary runs");
    assert!(!out.status.success(), "shrec {args:?} should fail");
    String::from_utf8(out.stderr).unwrap()
}

fn succeeds(args: &[&str]) -> String {
    let out = Command::new(env!("CARGO_BIN_EXE_shrec"))
        .args(args)
        .output()
        .expect("the shrec binary runs");
    assert!(
        out.status.success(),
        "shrec {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The last line of standard error: progress bars are cleared before it.
fn last_line(stderr: &str) -> &str {
    stderr.trim_end().lines().last().unwrap_or("")
}

/// A raw little-endian float NRRD of `dims` holding `values`.
fn float_nrrd(path: &Path, dims: [usize; 3], components: usize, values: &[f32]) {
    let sizes = if components == 1 {
        format!("{} {} {}", dims[0], dims[1], dims[2])
    } else {
        format!("{components} {} {} {}", dims[0], dims[1], dims[2])
    };
    let dimension = if components == 1 { 3 } else { 4 };
    let mut bytes = format!(
        "NRRD0004\ntype: float\ndimension: {dimension}\nsizes: {sizes}\nencoding: raw\nendian: little\n\n"
    )
    .into_bytes();
    for v in values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    std::fs::write(path, bytes).unwrap();
}

/// A ball of radius 3 on an 8^3 grid, as a signed distance.
fn ball(n: usize) -> Vec<f32> {
    let mut v = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                let d = [i, j, k].map(|c| c as f32 - (n as f32 - 1.0) / 2.0);
                v.push((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() - 3.0);
            }
        }
    }
    v
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

struct Dir(tempfile::TempDir);

impl Dir {
    fn new() -> Self {
        Self(tempfile::tempdir().unwrap())
    }
    fn at(&self, name: &str) -> PathBuf {
        self.0.path().join(name)
    }
}

#[test]
fn a_nan_scalar_in_a_nrrd_names_its_vertex() {
    let d = Dir::new();
    let (vol, out) = (d.at("nan.nrrd"), d.at("out.ply"));
    let mut v = ball(8);
    v[2 + 8 * (3 + 8 * 4)] = f32::NAN;
    float_nrrd(&vol, [8; 3], 1, &v);
    let e = fails(&["extract", s(&vol), "--iso", "0", "-o", s(&out)]);
    assert_eq!(
        last_line(&e),
        format!(
            "error: extracting {}: scalar value at vertex (2, 3, 4) is NaN; every scalar must be finite",
            s(&vol)
        )
    );
    assert!(!out.exists(), "no mesh is written");
}

#[test]
fn a_truncated_nrrd_says_how_much_is_missing() {
    let d = Dir::new();
    let (vol, out) = (d.at("cut.nrrd"), d.at("out.ply"));
    float_nrrd(&vol, [8; 3], 1, &ball(8));
    let bytes = std::fs::read(&vol).unwrap();
    std::fs::write(&vol, &bytes[..bytes.len() - 10]).unwrap();
    let e = fails(&["extract", s(&vol), "--iso", "0", "-o", s(&out)]);
    assert_eq!(
        last_line(&e),
        format!(
            "error: reading {}: NRRD data: expected 2048 bytes of raw data, found 2038: the data are truncated",
            s(&vol)
        )
    );
    assert!(!out.exists());
}

#[test]
fn a_gradient_volume_on_another_grid_is_refused() {
    let d = Dir::new();
    let (vol, grad, out) = (d.at("v.nrrd"), d.at("g.nrrd"), d.at("out.ply"));
    float_nrrd(&vol, [8; 3], 1, &ball(8));
    float_nrrd(&grad, [8, 8, 7], 3, &vec![1.0; 3 * 8 * 8 * 7]);
    let e = fails(&[
        "extract",
        s(&vol),
        "--iso",
        "0",
        "--grad",
        s(&grad),
        "-o",
        s(&out),
    ]);
    assert_eq!(
        last_line(&e),
        format!(
            "error: gradient volume {} has [8, 8, 7] vertices but the scalar volume has [8, 8, 8]",
            s(&grad)
        )
    );
}

#[test]
fn a_gradient_volume_of_zero_vectors_is_refused() {
    let d = Dir::new();
    let (vol, grad, out) = (d.at("v.nrrd"), d.at("g.nrrd"), d.at("out.ply"));
    float_nrrd(&vol, [8; 3], 1, &ball(8));
    float_nrrd(&grad, [8; 3], 3, &vec![0.0; 3 * 512]);
    let e = fails(&[
        "extract",
        s(&vol),
        "--iso",
        "0",
        "--grad",
        s(&grad),
        "-o",
        s(&out),
    ]);
    assert_eq!(
        last_line(&e),
        format!(
            "error: gradient volume {}: every gradient vector is zero or not finite, so none gives a direction: give the gradients of these scalars, or have them computed from the scalars (reliable or central)",
            s(&grad)
        )
    );
    assert!(!out.exists());
    // Marching Cubes does not read them; without --grad they are computed.
    succeeds(&[
        "extract",
        s(&vol),
        "--iso",
        "0",
        "--grad",
        s(&grad),
        "--method",
        "mc",
        "-o",
        s(&out),
    ]);
    succeeds(&["extract", s(&vol), "--iso", "0", "-o", s(&out)]);
    assert!(out.exists());
}

#[test]
fn a_memory_budget_too_small_for_one_block_is_refused() {
    let d = Dir::new();
    let (vol, out) = (d.at("v.nrrd"), d.at("out.ply"));
    float_nrrd(&vol, [8; 3], 1, &ball(8));
    let e = fails(&[
        "extract",
        s(&vol),
        "--iso",
        "0",
        "--max-memory",
        "1K",
        "-o",
        s(&out),
    ]);
    assert_eq!(
        last_line(&e),
        format!(
            "error: extracting {}: a memory budget of 1 KiB is too small: the thinnest block and the mesh need about 217 KiB",
            s(&vol)
        )
    );
    assert!(!out.exists());
}

#[test]
fn a_mesh_without_triangles_or_with_nan_is_refused_by_the_remesher() {
    let d = Dir::new();
    let out = d.at("out.ply");
    let empty = d.at("empty.off");
    std::fs::write(&empty, "OFF\n3 0 0\n0 0 0\n1 0 0\n0 1 0\n").unwrap();
    let e = fails(&["remesh", s(&empty), "-o", s(&out)]);
    assert_eq!(
        last_line(&e),
        format!(
            "error: remeshing {}: the input mesh has no triangles",
            s(&empty)
        )
    );
    let nan = d.at("nan.obj");
    std::fs::write(
        &nan,
        "v 0 0 0\nv 1 nan 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n",
    )
    .unwrap();
    let e = fails(&["remesh", s(&nan), "-o", s(&out)]);
    assert_eq!(
        last_line(&e),
        format!(
            "error: remeshing {}: vertex 1 of the input mesh has a non-finite coordinate NaN",
            s(&nan)
        )
    );
    assert!(!out.exists());
}

#[test]
fn a_non_manifold_mesh_is_rebuilt_closed_and_manifold() {
    let d = Dir::new();
    let (fin, out) = (d.at("fin.off"), d.at("out.off"));
    // A tetrahedron with a fin: a third triangle on its edge 0-1.
    std::fs::write(
        &fin,
        "OFF\n5 5 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n0.5 -1 -1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 0 1 4\n",
    )
    .unwrap();
    let said = succeeds(&["remesh", s(&fin), "-o", s(&out), "--cubes", "24"]);
    assert!(
        said.contains(
            "5 vertices, 5 triangles (0 degenerate), 2 boundary edges, 1 non-manifold edges"
        ),
        "{said}"
    );
    let mesh = shrec_io::mesh::read_mesh(&out).unwrap();
    let v = shrec_eval::metrics::validity::validity(&mesh);
    assert_eq!(
        (
            v.boundary_edges,
            v.non_manifold_edges,
            v.non_manifold_vertices
        ),
        (0, 0, 0),
        "{v:?}"
    );
}

/// A ball of radius 6 on a 64^3 grid: 1 MiB of samples, 10 MiB to extract
/// whole by the command line's reckoning.
fn small_ball_in_a_large_grid(path: &Path) {
    let mut v = Vec::new();
    for k in 0..64 {
        for j in 0..64 {
            for i in 0..64 {
                let d = [i, j, k].map(|c| c as f32 - 31.7);
                v.push((d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt() - 6.0);
            }
        }
    }
    float_nrrd(path, [64; 3], 1, &v);
}

fn with_available(memory: &str, args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shrec"))
        .args(args)
        .env("SHREC_AVAILABLE_MEMORY", memory)
        .output()
        .expect("the shrec binary runs")
}

#[test]
fn a_volume_larger_than_the_memory_available_goes_block_by_block() {
    let d = Dir::new();
    let (vol, whole, blocked) = (d.at("v.nrrd"), d.at("whole.ply"), d.at("blocked.ply"));
    small_ball_in_a_large_grid(&vol);
    let args = |out: &Path| {
        vec![
            "extract".to_string(),
            s(&vol).to_string(),
            "--iso".into(),
            "0".into(),
            "-o".into(),
            s(out).to_string(),
        ]
    };
    let a = args(&whole);
    let a: Vec<&str> = a.iter().map(String::as_str).collect();
    let o = with_available("1G", &a);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!String::from_utf8_lossy(&o.stderr).contains("note:"));

    let b = args(&blocked);
    let b: Vec<&str> = b.iter().map(String::as_str).collect();
    let o = with_available("4M", &b);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!(
            "note: extracting {} whole needs about 10 MiB, more than the 4 MiB available: extracting block by block within 3 MiB (--max-memory sets the budget)",
            s(&vol)
        )),
        "{stderr}"
    );
    assert_eq!(
        std::fs::read(&whole).unwrap(),
        std::fs::read(&blocked).unwrap(),
        "the same mesh, byte for byte"
    );

    // Too little for even one block: refused before anything is held.
    let o = with_available("64K", &b);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(
        last_line(&stderr),
        format!(
            "error: extracting {}: a memory budget of 48 KiB is too small: the thinnest block and the mesh need about 1 MiB",
            s(&vol)
        )
    );
    let o = with_available("lots", &b);
    assert_eq!(
        last_line(&String::from_utf8_lossy(&o.stderr)),
        "error: SHREC_AVAILABLE_MEMORY: \"lots\" is not a size (a number, optionally with K, M or G)"
    );
}
