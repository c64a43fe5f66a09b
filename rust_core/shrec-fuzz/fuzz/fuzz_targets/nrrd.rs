//! NRRD scalar and gradient readers, the slab reader, write and read back.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| shrec_fuzz::nrrd(data));
