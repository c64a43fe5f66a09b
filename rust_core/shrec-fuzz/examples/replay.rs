//! Runs files through one harness on the stable toolchain and prints how
//! long each took: for a crash or timeout the fuzzer found, without
//! cargo-fuzz.
//!
//! `cargo run --release -p shrec-fuzz --example replay -- extract FILE...`

use std::time::Instant;

use shrec_io::mesh::MeshFormat;

fn main() {
    let mut args = std::env::args().skip(1);
    let target = args.next().unwrap_or_default();
    let harness: fn(&[u8]) = match target.as_str() {
        "nrrd" => shrec_fuzz::nrrd,
        "ply" => |d| shrec_fuzz::mesh(d, MeshFormat::Ply { ascii: false }),
        "obj" => |d| shrec_fuzz::mesh(d, MeshFormat::Obj),
        "off" => |d| shrec_fuzz::mesh(d, MeshFormat::Off),
        "stl" => |d| shrec_fuzz::mesh(d, MeshFormat::Stl),
        "extract" => shrec_fuzz::extract,
        other => {
            eprintln!("unknown target {other:?}: nrrd, ply, obj, off, stl or extract");
            std::process::exit(2);
        }
    };
    for path in args {
        let data = match std::fs::read(&path) {
            Ok(d) => d,
            Err(e) => {
                eprintln!("{path}: {e}");
                std::process::exit(2);
            }
        };
        let t = Instant::now();
        harness(&data);
        println!("{path}: {:.3} s", t.elapsed().as_secs_f64());
    }
    shrec_fuzz::remove_scratch();
}
