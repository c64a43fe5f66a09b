//! The grid a mesh is sampled on: its bounding box, centred, with a margin.

use crate::error::{Error, Result};
use crate::geometry::P3;
use serde::{Deserialize, Serialize};
use shrec::Grid;

/// How fine the grid is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Resolution {
    /// This many cubes along the longest side of the mesh's bounding box
    /// (the margin comes on top).
    Cubes(usize),
    /// Cubes of this edge length, in the mesh's units.
    VoxelSize(f64),
}

/// Fewer cubes than this along the longest side leave nothing of a shape's
/// features to find.
pub const MIN_CUBES: usize = 8;

/// The largest grid [`fitted_grid`] makes by default: 2^30 vertices, whose
/// distance field alone is 4 GiB of f32.
pub const DEFAULT_MAX_GRID_VERTICES: usize = 1 << 30;

/// How far the grid is moved off the centred placement, in cubes per axis.
///
/// CAD parts have faces at round coordinates, and a number of cubes along
/// the longest side makes the spacing a round fraction of the box too, so a
/// centred grid puts whole faces exactly on planes of grid vertices (every
/// face at the box's extremes, for a start). Their distances are then zero
/// up to rounding, with random signs, and the isosurface zigzags through the
/// vertices of the plane: on the anchor at 200 cubes, 1117 vertices of
/// degree other than 2 in the sharp-edge graph instead of 14. Fractions far
/// from every ratio of small integers (those of the golden ratio) keep
/// such faces well between vertex planes.
pub const GRID_OFFSET_CUBES: [f64; 3] = [0.381_966, 0.236_068, 0.145_898];

/// A grid of isotropic cubes covering the box `lo..hi` with at least
/// `margin - 1` cubes beyond it on every side: centred on it, then moved by
/// [`GRID_OFFSET_CUBES`].
pub fn fitted_grid(
    lo: P3,
    hi: P3,
    resolution: Resolution,
    margin: usize,
    max_vertices: usize,
) -> Result<Grid> {
    let ext = [hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]];
    let longest = ext[0].max(ext[1]).max(ext[2]);
    let h = match resolution {
        Resolution::Cubes(n) if n < MIN_CUBES => {
            return Err(Error::TooFewCubes {
                cubes: n,
                min: MIN_CUBES,
            })
        }
        Resolution::Cubes(n) => longest / n as f64,
        Resolution::VoxelSize(s) if !(s.is_finite() && s > 0.0) => {
            return Err(Error::BadVoxelSize { value: s })
        }
        Resolution::VoxelSize(s) => s,
    };
    if !(h.is_finite() && h > 0.0) {
        // Only a mesh of zero extent gets here, and it has no area.
        return Err(Error::NoArea);
    }
    // A rounding's worth below a whole number of cubes is that number.
    let cubes = ext.map(|e| ((e / h) * (1.0 - 1e-12)).ceil().max(1.0) + 2.0 * margin as f64);
    let dims = cubes.map(|c| c + 1.0);
    let vertices = dims[0] * dims[1] * dims[2];
    // Finite by construction: the extents and the spacing are finite.
    if vertices > max_vertices as f64 {
        return Err(Error::GridTooLarge {
            dims: dims.map(|d| d.min(usize::MAX as f64) as usize),
            vertices: vertices.min(usize::MAX as f64) as usize,
            limit: max_vertices,
        });
    }
    let origin =
        [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]) - 0.5 * cubes[a] * h + GRID_OFFSET_CUBES[a] * h);
    Ok(Grid::new(dims.map(|d| d as usize), [h; 3], origin)?)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_longest_side_gets_the_cubes_and_the_box_is_centred_up_to_the_offset() {
        let g = fitted_grid(
            [0.0, 0.0, 0.0],
            [2.0, 1.0, 0.5],
            Resolution::Cubes(20),
            3,
            DEFAULT_MAX_GRID_VERTICES,
        )
        .unwrap();
        assert_eq!(g.dims(), [27, 17, 12]);
        assert_eq!(g.spacing(), [0.1; 3]);
        let (lo, hi) = g.bounds();
        for a in 0..3 {
            let mid = [1.0, 0.5, 0.25][a] + 0.1 * GRID_OFFSET_CUBES[a];
            assert!((0.5 * (lo[a] + hi[a]) - mid).abs() < 1e-12);
        }
        let x0 = -0.3 + 0.1 * GRID_OFFSET_CUBES[0];
        assert!((lo[0] - x0).abs() < 1e-12 && (hi[0] - (x0 + 2.6)).abs() < 1e-12);
    }

    #[test]
    fn bad_resolutions_and_huge_grids_are_refused() {
        let (lo, hi) = ([0.0; 3], [1.0; 3]);
        let max = DEFAULT_MAX_GRID_VERTICES;
        let e = fitted_grid(lo, hi, Resolution::Cubes(3), 2, max).unwrap_err();
        assert_eq!(
            e.to_string(),
            "resolution of 3 cubes along the longest side is too coarse: at least 8 are needed"
        );
        let e = fitted_grid(lo, hi, Resolution::VoxelSize(0.0), 2, max).unwrap_err();
        assert_eq!(
            e.to_string(),
            "voxel size 0 is not a positive finite number"
        );
        let e = fitted_grid(lo, hi, Resolution::VoxelSize(1e-4), 2, max).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("the grid would have [10005, 10005, 10005] vertices"),
            "{e}"
        );
    }
}
