//! Grid geometry: vertex dimensions, spacing, origin and index arithmetic.
//!
//! Vertex (i, j, k) sits at `origin + (i sx, j sy, k sz)`; x varies fastest in
//! every array indexed by vertex. A cube is named by its lowest corner, so cube
//! (i, j, k) exists for i < nx - 1 and so on. Every stage asks the grid for
//! strides instead of recomputing them.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

const AXES: [char; 3] = ['x', 'y', 'z'];

/// A regular grid of vertices.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    dims: [usize; 3],
    spacing: [f64; 3],
    origin: [f64; 3],
}

impl Grid {
    /// A grid with `dims` vertices per axis. Fails on fewer than 2 vertices
    /// along an axis, non-positive or non-finite spacing, non-finite origin,
    /// or a vertex count that does not fit in memory addresses.
    pub fn new(dims: [usize; 3], spacing: [f64; 3], origin: [f64; 3]) -> Result<Self> {
        for a in 0..3 {
            if dims[a] < 2 {
                return Err(Error::GridTooThin {
                    axis: AXES[a],
                    value: dims[a],
                });
            }
            if !(spacing[a].is_finite() && spacing[a] > 0.0) {
                return Err(Error::BadSpacing {
                    axis: AXES[a],
                    value: spacing[a],
                });
            }
            if !origin[a].is_finite() {
                return Err(Error::BadOrigin {
                    axis: AXES[a],
                    value: origin[a],
                });
            }
        }
        // Vertex ids and byte sizes of f32 gradient arrays must stay addressable.
        dims[0]
            .checked_mul(dims[1])
            .and_then(|n| n.checked_mul(dims[2]))
            .and_then(|n| n.checked_mul(12))
            .ok_or(Error::DimsOverflow { dims })?;
        Ok(Self {
            dims,
            spacing,
            origin,
        })
    }

    pub fn dims(&self) -> [usize; 3] {
        self.dims
    }
    pub fn spacing(&self) -> [f64; 3] {
        self.spacing
    }
    /// The smallest spacing: the world length of one cube of the finest
    /// axis, the unit of the distance limits that are meant in world terms.
    pub fn finest_spacing(&self) -> f64 {
        finest_spacing(self.spacing)
    }
    pub fn origin(&self) -> [f64; 3] {
        self.origin
    }

    pub fn num_vertices(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// Number of cubes along each axis.
    pub fn cube_dims(&self) -> [usize; 3] {
        [self.dims[0] - 1, self.dims[1] - 1, self.dims[2] - 1]
    }

    pub fn num_cubes(&self) -> usize {
        let c = self.cube_dims();
        c[0] * c[1] * c[2]
    }

    /// Linear index of vertex (i, j, k).
    #[inline]
    pub fn vertex_index(&self, i: usize, j: usize, k: usize) -> usize {
        i + self.dims[0] * (j + self.dims[1] * k)
    }

    /// Inverse of [`Grid::vertex_index`].
    #[inline]
    pub fn vertex_coords(&self, v: usize) -> [usize; 3] {
        let i = v % self.dims[0];
        let r = v / self.dims[0];
        [i, r % self.dims[1], r / self.dims[1]]
    }

    /// Index offsets to step one vertex along x, y and z.
    #[inline]
    pub fn vertex_strides(&self) -> [usize; 3] {
        [1, self.dims[0], self.dims[0] * self.dims[1]]
    }

    /// Linear index of cube (i, j, k) (the cube whose lowest corner is vertex (i, j, k)).
    #[inline]
    pub fn cube_index(&self, i: usize, j: usize, k: usize) -> usize {
        let c = self.cube_dims();
        i + c[0] * (j + c[1] * k)
    }

    /// Inverse of [`Grid::cube_index`].
    #[inline]
    pub fn cube_coords(&self, c: usize) -> [usize; 3] {
        let cd = self.cube_dims();
        let i = c % cd[0];
        let r = c / cd[0];
        [i, r % cd[1], r / cd[1]]
    }

    /// World position of vertex (i, j, k).
    #[inline]
    pub fn position(&self, i: usize, j: usize, k: usize) -> [f64; 3] {
        [
            self.origin[0] + i as f64 * self.spacing[0],
            self.origin[1] + j as f64 * self.spacing[1],
            self.origin[2] + k as f64 * self.spacing[2],
        ]
    }

    /// World position of a point given in (fractional) grid coordinates.
    #[inline]
    pub fn grid_to_world(&self, g: [f64; 3]) -> [f64; 3] {
        [
            self.origin[0] + g[0] * self.spacing[0],
            self.origin[1] + g[1] * self.spacing[1],
            self.origin[2] + g[2] * self.spacing[2],
        ]
    }

    /// Grid coordinates of a world point: the unit-grid mapping of section 10.1.
    #[inline]
    pub fn world_to_grid(&self, p: [f64; 3]) -> [f64; 3] {
        [
            (p[0] - self.origin[0]) / self.spacing[0],
            (p[1] - self.origin[1]) / self.spacing[1],
            (p[2] - self.origin[2]) / self.spacing[2],
        ]
    }

    /// The world-space bounding box of the grid: (min corner, max corner).
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        let hi = self.position(self.dims[0] - 1, self.dims[1] - 1, self.dims[2] - 1);
        (self.origin, hi)
    }

    /// World position of the grid centre.
    pub fn center(&self) -> [f64; 3] {
        let (lo, hi) = self.bounds();
        [
            0.5 * (lo[0] + hi[0]),
            0.5 * (lo[1] + hi[1]),
            0.5 * (lo[2] + hi[2]),
        ]
    }

    /// True when vertex (i, j, k) lies on the outer layer of the grid.
    #[inline]
    pub fn is_boundary_vertex(&self, i: usize, j: usize, k: usize) -> bool {
        i == 0
            || j == 0
            || k == 0
            || i + 1 == self.dims[0]
            || j + 1 == self.dims[1]
            || k + 1 == self.dims[2]
    }
}

/// The smallest of three spacings ([`Grid::finest_spacing`]).
pub fn finest_spacing(spacing: [f64; 3]) -> f64 {
    spacing.iter().copied().fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_bad_geometry_with_named_values() {
        let e = Grid::new([4, 1, 4], [1.0; 3], [0.0; 3]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "grid has 1 vertices along y; at least 2 are needed"
        );
        let e = Grid::new([4, 4, 4], [1.0, 1.0, 0.0], [0.0; 3]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "spacing along z is 0; it must be a positive finite number"
        );
        let e = Grid::new([usize::MAX / 2, 4, 4], [1.0; 3], [0.0; 3]).unwrap_err();
        assert!(matches!(e, Error::DimsOverflow { .. }));
    }

    #[test]
    fn index_round_trips() {
        let g = Grid::new([5, 6, 7], [1.0, 2.0, 0.5], [1.0, -1.0, 3.0]).unwrap();
        for v in [0, 1, 29, 100, 209] {
            let [i, j, k] = g.vertex_coords(v);
            assert_eq!(g.vertex_index(i, j, k), v);
        }
        for c in [0, 3, 50, 119] {
            let [i, j, k] = g.cube_coords(c);
            assert_eq!(g.cube_index(i, j, k), c);
        }
        assert_eq!(g.position(1, 1, 2), [2.0, 1.0, 4.0]);
        let w = g.grid_to_world([0.5, 0.25, 1.0]);
        assert_eq!(g.world_to_grid(w), [0.5, 0.25, 1.0]);
        assert_eq!(g.num_cubes(), 4 * 5 * 6);
    }
}
