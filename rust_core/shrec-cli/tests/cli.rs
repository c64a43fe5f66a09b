//! End to end through the `shrec` binary: gen, extract, eval, and the errors a user sees.

use std::path::Path;
use std::process::{Command, Output};

fn shrec(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shrec"))
        .args(args)
        .output()
        .expect("the shrec binary runs")
}

fn ok(args: &[&str]) -> String {
    let out = shrec(args);
    assert!(
        out.status.success(),
        "shrec {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

fn err(args: &[&str]) -> String {
    let out = shrec(args);
    assert!(!out.status.success(), "shrec {args:?} should fail");
    String::from_utf8(out.stderr).unwrap()
}

fn p(dir: &Path, name: &str) -> String {
    dir.join(name).to_str().unwrap().to_string()
}

#[test]
fn gen_extract_eval_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let vol = p(dir.path(), "cone.nrrd");
    let grad = p(dir.path(), "cone-grad.nrrd");
    let ideal = p(dir.path(), "cone-ideal.ply");
    let stdout = ok(&[
        "gen",
        "cone",
        "--seed",
        "2",
        "-o",
        &vol,
        "--grad-out",
        &grad,
        "--ideal-out",
        &ideal,
    ]);
    assert!(stdout.contains("isovalue: 10.2"), "{stdout}");

    for method in ["shrec", "mc", "dualmc"] {
        let mesh = p(dir.path(), &format!("cone-{method}.ply"));
        let stats = p(dir.path(), &format!("cone-{method}.json"));
        // No --iso: the value recorded by gen is used.
        let stdout = ok(&[
            "extract",
            &vol,
            "--grad",
            &grad,
            "--method",
            method,
            "-o",
            &mesh,
            "--stats-json",
            &stats,
        ]);
        assert!(stdout.contains("isovalue 10.2"), "{stdout}");
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
        assert_eq!(s["method"], method);
        assert_eq!(s["inside"], "below");
        assert!(s["triangles"].as_u64().unwrap() > 5000);

        let json = ok(&["eval", &mesh, "--ideal", &ideal, "--volume", &vol, "--json"]);
        let r: serde_json::Value = serde_json::from_str(&json).unwrap();
        assert_eq!(r["family"], "cone");
        assert_eq!(r["dims"], serde_json::json!([100, 100, 100]));
        assert_eq!(r["triangles"], s["triangles"]);
        assert_eq!(r["boundary_edges"], 0);
        assert_eq!(r["non_manifold_edges"], 0);
        assert_eq!(r["orientation_errors"], 0);
        let angle = r["angle_distance_oriented_deg"].as_f64().unwrap();
        if method == "shrec" {
            // The 60 degree rim comes out as one chain of mesh edges.
            assert_eq!(r["degree_errors"], 0);
            assert!(angle < 15.0, "{angle}");
        } else {
            // Smooth baselines cannot make it a clean chain.
            assert!(r["degree_errors"].as_u64().unwrap() > 0);
            assert!(angle > 15.0, "{angle}");
        }
        assert!(r["error"].is_null());
    }

    // The ideal mesh is its own perfect reconstruction.
    let json = ok(&[
        "eval", &ideal, "--ideal", &ideal, "--volume", &vol, "--json",
    ]);
    let r: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(r["degree_errors"], 0);
    assert!(r["angle_distance_oriented_deg"].as_f64().unwrap() < 1e-6);
}

#[test]
fn user_errors_are_clear() {
    let dir = tempfile::tempdir().unwrap();
    let missing = p(dir.path(), "missing.nrrd");
    let e = err(&[
        "extract",
        &missing,
        "--iso",
        "1",
        "-o",
        &p(dir.path(), "x.ply"),
    ]);
    assert!(
        e.starts_with("error: reading ") && e.contains("missing.nrrd"),
        "{e}"
    );

    let vol = p(dir.path(), "cannon.nrrd");
    ok(&["gen", "cannon", "-o", &vol]);
    let e = err(&[
        "extract",
        &vol,
        "--iso",
        "1000",
        "--method",
        "mc",
        "-o",
        &p(dir.path(), "x.ply"),
    ]);
    assert!(e.contains("isovalue 1000 is outside the data range"), "{e}");
    // Without --grad the gradients come from the scalars.
    let out = ok(&["extract", &vol, "-o", &p(dir.path(), "x.ply")]);
    assert!(out.contains("reliable gradients from the scalars"), "{out}");
    let e = err(&[
        "extract",
        &vol,
        "--method",
        "mc",
        "-o",
        &p(dir.path(), "x.xyz"),
    ]);
    assert!(e.contains("xyz"), "{e}");
    let e = err(&["gen", "sphere", "-o", &vol]);
    assert!(e.contains("sphere"), "{e}");
    let e = err(&["suite", "--gradients", "reliable-k4", "--seeds", "1"]);
    assert!(e.contains("k must be 3, 5, 7 or 9"), "{e}");
    let e = err(&[
        "extract",
        &vol,
        "--neighbourhood",
        "6",
        "-o",
        &p(dir.path(), "x.ply"),
    ]);
    assert!(e.contains("k = 6 is not supported"), "{e}");
}

#[test]
fn grad_writes_what_extract_computes() {
    // `shrec grad` then `extract --grad` gives the same mesh as letting
    // `extract` compute the same gradients itself, at the same k.
    let dir = tempfile::tempdir().unwrap();
    let vol = p(dir.path(), "cannon.nrrd");
    ok(&["gen", "cannon", "-o", &vol]);
    for method in ["central", "reliable"] {
        let grad = p(dir.path(), &format!("{method}.nrrd"));
        let out = ok(&["grad", &vol, "--method", method, "-o", &grad]);
        assert!(
            out.contains(&format!("{method} gradients:")) && out.contains("vertices missing"),
            "{out}"
        );
        let a = p(dir.path(), &format!("{method}-a.ply"));
        let b = p(dir.path(), &format!("{method}-b.ply"));
        ok(&[
            "extract",
            &vol,
            "--grad",
            &grad,
            "--neighbourhood",
            "7",
            "-o",
            &a,
        ]);
        ok(&["extract", &vol, "--gradients", method, "-o", &b]);
        assert_eq!(
            std::fs::read(&a).unwrap(),
            std::fs::read(&b).unwrap(),
            "{method}"
        );
    }
    let e = err(&[
        "grad",
        &p(dir.path(), "none.nrrd"),
        "-o",
        &p(dir.path(), "g.nrrd"),
    ]);
    assert!(e.contains("none.nrrd"), "{e}");
}

#[test]
fn ct_like_volumes_extract_from_their_scalars() {
    let dir = tempfile::tempdir().unwrap();
    let vol = p(dir.path(), "ct.nrrd");
    let out = ok(&["gen", "cannon", "--ct", "--noise", "0.02", "-o", &vol]);
    assert!(
        out.contains("CT-like cannon") && out.contains("isovalue: 2000"),
        "{out}"
    );
    let mesh = p(dir.path(), "ct.ply");
    let out = ok(&["extract", &vol, "-o", &mesh]);
    assert!(out.contains("solid above the isovalue"), "{out}");
    let e = err(&[
        "gen",
        "cannon",
        "--ct",
        "-o",
        &vol,
        "--grad-out",
        &p(dir.path(), "g.nrrd"),
    ]);
    assert!(e.contains("no exact gradients"), "{e}");
    let out = ok(&[
        "suite",
        "--families",
        "cannon",
        "--seeds",
        "1",
        "--isotropic-only",
        "--methods",
        "shrec",
        "--ct-noise",
        "0.005,0.02",
    ]);
    assert!(
        out.contains("reliable-k7-ct0.5")
            && out.contains("reliable-k7-ct2")
            && out.contains("2 runs"),
        "{out}"
    );
}

#[test]
fn suite_writes_json_and_charts() {
    let dir = tempfile::tempdir().unwrap();
    let json = p(dir.path(), "r.json");
    let plots = p(dir.path(), "plots");
    let stdout = ok(&[
        "suite",
        "--families",
        "cannon",
        "--seeds",
        "1",
        "--isotropic-only",
        "--methods",
        "mc,dualmc",
        "--json",
        &json,
        "--plot",
        &plots,
    ]);
    assert!(
        stdout.contains("cannon") && stdout.contains("2 runs"),
        "{stdout}"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(r["suite"], "quick");
    let runs = r["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["method"], "mc");
    assert_eq!(runs[1]["method"], "dualmc");
    for name in [
        "cannon-exact-1x1x1-angle.png",
        "cannon-exact-1x1x1-degree.png",
    ] {
        let bytes = std::fs::read(Path::new(&plots).join(name)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name}");
    }
}

#[test]
fn bench_times_every_method_on_the_extract_meshes() {
    let dir = tempfile::tempdir().unwrap();
    let vol = p(dir.path(), "cone.nrrd");
    let grad = p(dir.path(), "cone-grad.nrrd");
    ok(&[
        "gen",
        "cone",
        "--seed",
        "3",
        "-o",
        &vol,
        "--grad-out",
        &grad,
    ]);
    let json = p(dir.path(), "bench.json");
    let stdout = ok(&[
        "--threads",
        "2",
        "bench",
        &vol,
        "--grad",
        &grad,
        "--runs",
        "3",
        "--no-flying-edges",
        "--json",
        &json,
    ]);
    assert!(stdout.contains("median of 3 runs"), "{stdout}");
    assert!(
        stdout.contains("vtkFlyingEdges3D: not measured: skipped"),
        "{stdout}"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(r["threads"], 2);
    assert_eq!(r["flying_edges_seconds"], serde_json::Value::Null);
    let runs = r["runs"].as_array().unwrap();
    let pairs: Vec<(String, String)> = runs
        .iter()
        .map(|x| {
            (
                x["method"].as_str().unwrap().to_string(),
                x["gradients"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    let want = [
        ("shrec", "exact"),
        ("mergesharp", "exact"),
        ("dc", "exact"),
        ("shrec", "reliable"),
        ("mergesharp", "reliable"),
        ("dc", "reliable"),
        ("dualmc", "none"),
        ("mc", "none"),
    ];
    assert_eq!(
        pairs,
        want.map(|(m, g)| (m.to_string(), g.to_string())).to_vec()
    );
    // Each benched run is the mesh `shrec extract` writes for the same input.
    for x in runs {
        let (method, gradients) = (
            x["method"].as_str().unwrap(),
            x["gradients"].as_str().unwrap(),
        );
        assert_eq!(x["runs"], 3);
        assert!(x["median_seconds"].as_f64().unwrap() > 0.0);
        assert!(x["peak_rss_bytes"].as_u64().unwrap() > 0);
        let stats = p(dir.path(), "stats.json");
        let mesh = p(dir.path(), "mesh.ply");
        let mut args = vec![
            "extract",
            &vol,
            "--method",
            method,
            "-o",
            &mesh,
            "--stats-json",
            &stats,
        ];
        if gradients == "exact" {
            args.extend(["--grad", &grad]);
        }
        ok(&args);
        let s: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&stats).unwrap()).unwrap();
        assert_eq!(x["triangles"], s["triangles"], "{method} with {gradients}");
    }
    let times = r["gradient_times"].as_array().unwrap();
    assert_eq!(times[0]["method"], "reliable");
    assert_eq!(times[1]["method"], "reliable-every-vertex");
    assert_eq!(times[2]["method"], "central");
}

#[test]
fn bench_scaling_fits_an_exponent() {
    let dir = tempfile::tempdir().unwrap();
    let json = p(dir.path(), "scaling.json");
    let stdout = ok(&[
        "bench",
        "--scaling",
        "cone",
        "--sizes",
        "40,60",
        "--runs",
        "1",
        "--json",
        &json,
    ]);
    assert!(
        stdout.contains("time ~ (voxels + active cubes)^"),
        "{stdout}"
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let rows = r["rows"].as_array().unwrap();
    assert_eq!(rows[0]["dims"], serde_json::json!([40, 40, 40]));
    assert_eq!(rows[1]["dims"], serde_json::json!([60, 60, 60]));
    assert_eq!(rows[1]["voxels"], 216_000);
    assert!(r["fitted_exponent"].as_f64().is_some());
    assert!(err(&["bench"]).contains("give a volume (VOL.nrrd) or --scaling FAMILY"));
    assert!(err(&["bench", "--scaling", "cone", "--sizes", "4"]).contains("too few"));
}

#[test]
fn the_same_ply_bytes_on_1_2_and_4_threads() {
    let dir = tempfile::tempdir().unwrap();
    let vol = p(dir.path(), "tc.nrrd");
    let grad = p(dir.path(), "tc-grad.nrrd");
    ok(&[
        "gen",
        "twocubes",
        "--seed",
        "5",
        "--spacing",
        "1",
        "1",
        "2.5",
        "-o",
        &vol,
        "--grad-out",
        &grad,
    ]);
    let ct = p(dir.path(), "flange-ct.nrrd");
    ok(&[
        "gen", "flange", "--seed", "2", "--ct", "--noise", "0.01", "-o", &ct,
    ]);
    let cases: [(&str, Vec<&str>); 4] = [
        ("exact", vec![&vol, "--grad", &grad]),
        ("reliable", vec![&vol]),
        ("ct reliable", vec![&ct]),
        (
            "ct dc",
            vec![&ct, "--method", "dc", "--gradients", "central"],
        ),
    ];
    for (name, input) in cases {
        let mut first: Option<Vec<u8>> = None;
        for threads in ["1", "2", "4"] {
            let mesh = p(dir.path(), &format!("out-{threads}.ply"));
            let mut args = vec!["--threads", threads, "extract"];
            args.extend(input.iter().copied());
            args.extend(["-o", &mesh]);
            ok(&args);
            let bytes = std::fs::read(&mesh).unwrap();
            assert!(bytes.len() > 10_000, "{name}: {} bytes", bytes.len());
            match &first {
                None => first = Some(bytes),
                Some(b) => assert!(*b == bytes, "{name}: {threads} threads wrote other bytes"),
            }
        }
    }
}

#[test]
fn max_memory_reads_block_by_block_and_writes_the_same_ply_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let vol = p(dir.path(), "fl.nrrd");
    let grad = p(dir.path(), "fl-grad.nrrd");
    ok(&[
        "gen",
        "flange",
        "--seed",
        "4",
        "-o",
        &vol,
        "--grad-out",
        &grad,
        "--gzip",
    ]);
    for (name, input) in [
        ("exact", vec![vol.as_str(), "--grad", &grad]),
        ("reliable", vec![vol.as_str()]),
    ] {
        let whole = p(dir.path(), "whole.ply");
        let blocked = p(dir.path(), "blocked.ply");
        let mut args = vec!["extract"];
        args.extend(input.iter().copied());
        ok(&[&args[..], &["-o", &whole]].concat());
        let out = ok(&[&args[..], &["-o", &blocked, "--max-memory", "100M"]].concat());
        let blocks: usize = out
            .lines()
            .find_map(|l| l.strip_prefix("blocks: "))
            .and_then(|l| l.split(',').next())
            .and_then(|n| n.parse().ok())
            .unwrap_or_else(|| panic!("{name}: no block count in {out}"));
        assert!(blocks >= 2, "{name}: {blocks} blocks");
        assert!(
            std::fs::read(&whole).unwrap() == std::fs::read(&blocked).unwrap(),
            "{name}: the blocked mesh differs"
        );
    }
    let e = err(&["extract", &vol, "-o", "x.ply", "--max-memory", "1M"]);
    assert!(e.contains("a memory budget of 1 MiB is too small"), "{e}");
    let e = err(&["extract", &vol, "-o", "x.ply", "--max-memory", "100Q"]);
    assert!(e.contains("unknown size suffix Q"), "{e}");
    let e = err(&[
        "extract",
        &vol,
        "-o",
        "x.ply",
        "--max-memory",
        "100M",
        "--method",
        "mc",
    ]);
    assert!(e.contains("mc is not a dual method"), "{e}");
}

#[test]
fn a_closed_standard_output_does_not_stop_the_work() {
    let dir = tempfile::tempdir().unwrap();
    let vol = p(dir.path(), "cone.nrrd");
    let grad = p(dir.path(), "cone-grad.nrrd");
    ok(&["gen", "cone", "-o", &vol, "--grad-out", &grad]);
    let mesh = p(dir.path(), "cone.ply");
    // The reader goes away before the first line (`shrec ... | head -0`).
    let mut child = Command::new(env!("CARGO_BIN_EXE_shrec"))
        .args(["extract", &vol, "--grad", &grad, "-o", &mesh])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stderr).is_empty());
    assert!(std::fs::metadata(&mesh).unwrap().len() > 10_000);
}
