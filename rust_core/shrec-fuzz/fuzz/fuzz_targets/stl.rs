//! The STL reader, then the mesh written in every format and read back.
#![no_main]

use shrec_io::mesh::MeshFormat;

libfuzzer_sys::fuzz_target!(|data: &[u8]| shrec_fuzz::mesh(data, MeshFormat::Stl));
