//! Sharp isosurface extraction.
//!
//! The crate holds the SHREC algorithm and the baselines it is compared with
//! (Marching Cubes, dual Marching Cubes). It does no file I/O and no printing;
//! one entry point, [`extract`], turns a [`Volume`] (and optional
//! [`Gradients`]) into an [`Extraction`].

pub mod error;
pub mod grid;
pub mod mesh;
pub mod progress;
pub mod volume;

pub use error::{Error, Result};
pub use grid::Grid;
pub use mesh::{FeatureKind, Mesh};
pub use progress::{NoProgress, Progress};
pub use volume::{Gradients, Volume, MISSING_GRADIENT_MAGNITUDE};
