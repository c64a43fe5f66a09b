//! Volume and mesh files for shrec.
//!
//! - [`nrrd`]: NRRD scalar and gradient volumes (reader and writer).
//! - [`inv3`]: InVesalius project files (`.inv3`, a gzip-compressed tar of
//!   `main.plist` and the raw `matrix.dat`), read into the same
//!   [`nrrd::ScalarFile`] as a NRRD volume.
//! - [`mesh`]: PLY, OBJ, OFF and STL meshes.

pub mod inv3;
pub mod mesh;
pub mod nrrd;

pub use nrrd::NrrdSlabReader;
