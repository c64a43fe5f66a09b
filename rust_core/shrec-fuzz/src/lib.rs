//! Fuzz harnesses for shrec.
//!
//! Each harness takes arbitrary bytes, feeds them to one entry point and
//! checks what must hold whatever the bytes are: no panic, a non-empty
//! message on failure, and on success the invariants of the result. The
//! cargo-fuzz targets in `fuzz/` are one call each of these functions, and
//! the replay test (`tests/corpus.rs`) runs every corpus file through them
//! under the ordinary `cargo test`, so CI replays the corpus on the stable
//! toolchain without cargo-fuzz.
//!
//! - [`nrrd()`]: the NRRD scalar and gradient readers, checked against the
//!   slab reader and against a write and read back.
//! - [`mesh()`]: the PLY, OBJ, OFF and STL readers, checked by writing the
//!   mesh in every format and reading it back.
//! - [`extract()`]: `shrec::extract` on a small grid decoded from the bytes
//!   ([`extract::Case`]), with random scalars, isovalue, gradients, method
//!   and parameters.
//!
//! A failed check panics, which is what the fuzzer reports as a crash.

pub mod extract;
pub mod mesh;
pub mod nrrd;
mod scratch;

pub use extract::extract;
pub use mesh::mesh;
pub use nrrd::nrrd;
pub use scratch::remove as remove_scratch;

/// Whether two floats are the same value: equal bits, or both NaN (text
/// formats keep NaN but not its sign or payload).
pub(crate) fn same_f32(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

pub(crate) fn same_points(a: &[[f32; 3]], b: &[[f32; 3]]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| (0..3).all(|c| same_f32(p[c], q[c])))
}
