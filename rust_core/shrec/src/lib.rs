//! Sharp isosurface extraction.
//!
//! The crate holds the SHREC algorithm and the baselines it is compared with
//! (Marching Cubes, Manifold Dual Marching Cubes). It does no file I/O and no
//! printing; one entry point, [`extract`], turns a [`Volume`] (and optional
//! [`Gradients`]) into an [`Extraction`].

pub mod blocks;
pub mod collapse;
pub mod corner_snap;
pub mod crease_repair;
pub mod cube;
pub mod dual;
mod edges;
pub mod error;
pub mod extract;
pub mod features;
pub mod flip;
pub mod folds;
pub mod gradient;
pub mod grid;
pub mod isovert;
pub mod lost_corners;
pub mod marching_cubes;
pub mod merge;
pub mod mesh;
pub mod needles;
pub mod orientation;
pub mod pieces;
pub mod pinches;
pub mod pockets;
pub mod progress;
pub mod scan;
pub mod select;
pub mod table;
#[cfg(test)]
mod test_meshes;
pub mod vec3;
pub mod volume;

pub use blocks::{extract_blocked, BlockGradients, BlockParams, LayerSource, VolumeLayers};
pub use error::{ByteSize, Error, Result};
pub use extract::{extract, extract_traced, Extraction, Method, Params, SharpTrace, Stats};
pub use grid::Grid;
pub use mesh::{FeatureKind, Mesh};
pub use orientation::Inside;
pub use pieces::{extract_piece, PieceGradients};
pub use progress::{NoProgress, Progress};
pub use volume::{Gradients, Volume, MISSING_GRADIENT_MAGNITUDE};
