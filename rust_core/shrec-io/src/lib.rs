//! Volume and mesh files for shrec.
//!
//! - [`nrrd`]: NRRD scalar and gradient volumes (reader and writer).
//! - [`mesh`]: PLY, OBJ, OFF and STL meshes.

pub mod mesh;
pub mod nrrd;
