//! The error type of remeshing.

use thiserror::Error;

/// What can go wrong between an input mesh and its rebuilt surface. Messages
/// name the offending value so a host can show them as they are.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum Error {
    #[error("the input mesh has no triangles")]
    NoTriangles,
    #[error("vertex {index} of the input mesh has a non-finite coordinate {value}")]
    NonFiniteVertex { index: usize, value: f32 },
    #[error("triangle {triangle} of the input mesh refers to vertex {vertex}, but the mesh has {vertices} vertices")]
    IndexOutOfRange {
        triangle: usize,
        vertex: u32,
        vertices: usize,
    },
    #[error("every triangle of the input mesh has zero area: there is no surface to rebuild")]
    NoArea,
    #[error("resolution of {cubes} cubes along the longest side is too coarse: at least {min} are needed")]
    TooFewCubes { cubes: usize, min: usize },
    #[error("voxel size {value} is not a positive finite number")]
    BadVoxelSize { value: f64 },
    #[error("the grid would have {dims:?} vertices ({vertices} in all), more than the limit of {limit}; use fewer cubes or a larger voxel size")]
    GridTooLarge {
        dims: [usize; 3],
        vertices: usize,
        limit: usize,
    },
    #[error("band half-width {value} cubes is not a number of at least 1")]
    BadBand { value: f64 },
    #[error(transparent)]
    Core(#[from] shrec::Error),
}

pub type Result<T> = std::result::Result<T, Error>;
