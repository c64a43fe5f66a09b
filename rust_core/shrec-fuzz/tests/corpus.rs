//! Replays the committed fuzz corpus (`fuzz/corpus/<target>/`) through the
//! harnesses, so that every input the fuzzers kept is checked again by the
//! ordinary `cargo test`, on the stable toolchain and without cargo-fuzz.
//! This is how CI replays the corpus.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};

use shrec_io::mesh::MeshFormat;

type Harness = fn(&[u8]);

/// Every fuzz target and the harness it calls.
const TARGETS: [(&str, Harness); 6] = [
    ("nrrd", shrec_fuzz::nrrd),
    ("ply", |d| {
        shrec_fuzz::mesh(d, MeshFormat::Ply { ascii: false })
    }),
    ("obj", |d| shrec_fuzz::mesh(d, MeshFormat::Obj)),
    ("off", |d| shrec_fuzz::mesh(d, MeshFormat::Off)),
    ("stl", |d| shrec_fuzz::mesh(d, MeshFormat::Stl)),
    ("extract", shrec_fuzz::extract),
];

fn corpus_dir(target: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fuzz/corpus")
        .join(target)
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let entries = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("corpus folder {} is missing: {e}", dir.display()));
    let mut files: Vec<PathBuf> = entries
        .map(|e| {
            e.unwrap_or_else(|e| panic!("listing {}: {e}", dir.display()))
                .path()
        })
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

#[test]
fn every_corpus_file_passes_its_harness() {
    let mut failed = Vec::new();
    for (target, harness) in TARGETS {
        let dir = corpus_dir(target);
        let files = files(&dir);
        assert!(
            !files.is_empty(),
            "corpus folder {} is empty",
            dir.display()
        );
        for path in files {
            let data =
                std::fs::read(&path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()));
            // Each failure names its file; the panic message is printed above.
            if catch_unwind(AssertUnwindSafe(|| harness(&data))).is_err() {
                failed.push(path.display().to_string());
            }
        }
    }
    shrec_fuzz::remove_scratch();
    assert!(
        failed.is_empty(),
        "harness failures:\n{}",
        failed.join("\n")
    );
}
