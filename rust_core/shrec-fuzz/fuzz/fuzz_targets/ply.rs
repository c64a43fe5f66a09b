//! The PLY reader (ascii or binary, as the header says), then the mesh
//! written in every format and read back.
#![no_main]

use shrec_io::mesh::MeshFormat;

// The reader ignores `ascii`: the header names the encoding.
libfuzzer_sys::fuzz_target!(|data: &[u8]| shrec_fuzz::mesh(data, MeshFormat::Ply { ascii: false }));
