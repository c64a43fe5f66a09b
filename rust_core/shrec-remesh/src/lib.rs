//! Sharp remeshing of triangle meshes: the mesh's signed distance with exact
//! gradients sampled on a grid fitted to it, then SHREC.
//!
//! Scanned and CAD-exported meshes are often broken (holes, non-manifold
//! edges, self-intersections, slivers). Rebuilding them through a volume
//! gives a clean closed manifold mesh; with SHREC on the exact distance and
//! gradients of the input, its sharp edges and corners survive the rebuild.
//!
//! - [`Surface`]: the input checked and prepared (winding-number hierarchy).
//! - [`fitted_grid`]: the grid, from a number of cubes along the longest
//!   side or a voxel size.
//! - [`signed_distance`]: the narrow-band distance field and its gradients,
//!   signed by generalized winding numbers (see [`Surface::winding_number`]).
//! - [`remesh`]: all of it and the extraction.

mod distance;
mod error;
mod fit;
mod geometry;
mod surface;
mod winding;

pub use distance::{signed_distance, DistanceField, DistanceStats, OPEN_RUN_STRIDE};
pub use error::{Error, Result};
pub use fit::{fitted_grid, Resolution, DEFAULT_MAX_GRID_VERTICES, GRID_OFFSET_CUBES, MIN_CUBES};
pub use surface::{Surface, SurfaceStats};

use serde::{Deserialize, Serialize};
use shrec::{Extraction, Grid, Inside, Mesh, Params, Progress};
use std::time::Instant;

/// Half-width of the band, in cubes, that covers every gradient SHREC reads
/// with a `k x k x k` neighbourhood (sections 9 and 11): the vertices up to
/// `(k - 1) / 2` cubes beyond an active cube are read, and an active cube's
/// far corner is at most a cube diagonal from the surface, so they are
/// within `((k - 1) / 2 + 1)` cube diagonals of it. A quarter cube more
/// keeps rounding off the edge.
pub fn band_for_neighbourhood(k: usize) -> f64 {
    ((k.saturating_sub(1) / 2 + 1) as f64) * 3f64.sqrt() + 0.25
}

/// Cubes of margin around the mesh's box: the band plus one cube (less
/// [`GRID_OFFSET_CUBES`] on one side), so the surface never meets the
/// grid's boundary and every band vertex of it is in the grid.
pub fn margin_for_band(band_cubes: f64) -> usize {
    band_cubes.ceil() as usize + 1
}

/// How to remesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RemeshParams {
    pub resolution: Resolution,
    /// Half-width of the distance band in cubes; `None`: the reach of the
    /// extraction's gradient neighbourhood ([`band_for_neighbourhood`]).
    pub band_cubes: Option<f64>,
    /// The largest grid accepted, in vertices.
    pub max_grid_vertices: usize,
    /// The extraction. Its isovalue and inside side are set by [`remesh`]
    /// (0, below: the solid has negative distance).
    pub extract: Params,
}

impl Default for RemeshParams {
    fn default() -> Self {
        Self {
            resolution: Resolution::Cubes(200),
            band_cubes: None,
            max_grid_vertices: DEFAULT_MAX_GRID_VERTICES,
            extract: Params::default(),
        }
    }
}

impl RemeshParams {
    /// The band half-width used, in cubes.
    pub fn band(&self) -> f64 {
        self.band_cubes
            .unwrap_or_else(|| band_for_neighbourhood(self.extract.isovert.neighbourhood))
    }

    /// The grid `surface` is sampled on.
    pub fn grid(&self, surface: &Surface) -> Result<Grid> {
        let (lo, hi) = surface.bounds();
        fitted_grid(
            lo,
            hi,
            self.resolution,
            margin_for_band(self.band()),
            self.max_grid_vertices,
        )
    }
}

/// A rebuilt mesh and how it was made.
#[derive(Debug)]
pub struct Remeshed {
    pub extraction: Extraction,
    pub grid: Grid,
    pub input: SurfaceStats,
    pub distance: DistanceStats,
    /// Wall time of everything: preparation, distance field, extraction.
    pub seconds: f64,
}

/// Rebuild `mesh` through its signed distance with SHREC (or the method of
/// `params.extract`).
pub fn remesh(mesh: &Mesh, params: &RemeshParams, progress: &mut dyn Progress) -> Result<Remeshed> {
    let start = Instant::now();
    let surface = Surface::new(mesh)?;
    let grid = params.grid(&surface)?;
    let field = signed_distance(&surface, &grid, params.band(), progress)?;
    let extract = Params {
        isovalue: 0.0,
        inside: Inside::Below,
        ..params.extract.clone()
    };
    let extraction = shrec::extract(&field.volume, Some(&field.gradients), &extract, progress)?;
    Ok(Remeshed {
        extraction,
        grid,
        input: surface.stats,
        distance: field.stats,
        seconds: start.elapsed().as_secs_f64(),
    })
}
