//! shrec::extract on a small grid decoded from the bytes.
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| shrec_fuzz::extract(data));
