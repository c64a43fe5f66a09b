//! Scalar volumes and per-vertex gradients.

use crate::error::{Error, Result};
use crate::grid::Grid;

/// A gradient whose magnitude is at most this counts as missing: reliable
/// gradient files mark rejected vertices with a zero vector.
pub const MISSING_GRADIENT_MAGNITUDE: f32 = 0.001;

/// Scalars sampled at grid vertices, x fastest.
#[derive(Debug, Clone, PartialEq)]
pub struct Volume {
    grid: Grid,
    values: Vec<f32>,
}

impl Volume {
    pub fn new(grid: Grid, values: Vec<f32>) -> Result<Self> {
        if values.len() != grid.num_vertices() {
            return Err(Error::WrongLength {
                what: "scalar array",
                got: values.len(),
                expected: grid.num_vertices(),
            });
        }
        Ok(Self { grid, values })
    }

    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    pub fn values(&self) -> &[f32] {
        &self.values
    }

    pub fn into_values(self) -> Vec<f32> {
        self.values
    }

    #[inline]
    pub fn value(&self, i: usize, j: usize, k: usize) -> f32 {
        self.values[self.grid.vertex_index(i, j, k)]
    }

    /// Smallest and largest scalar, or an error naming the first non-finite one.
    pub fn range(&self) -> Result<(f32, f32)> {
        let mut lo = f32::INFINITY;
        let mut hi = f32::NEG_INFINITY;
        for (v, &s) in self.values.iter().enumerate() {
            if !s.is_finite() {
                let [i, j, k] = self.grid.vertex_coords(v);
                return Err(Error::NonFiniteScalar { i, j, k, value: s });
            }
            lo = lo.min(s);
            hi = hi.max(s);
        }
        Ok((lo, hi))
    }
}

/// One gradient per grid vertex, x fastest. Zero (or tiny) vectors mean "missing".
#[derive(Debug, Clone, PartialEq)]
pub struct Gradients {
    values: Vec<[f32; 3]>,
}

impl Gradients {
    pub fn new(grid: &Grid, values: Vec<[f32; 3]>) -> Result<Self> {
        if values.len() != grid.num_vertices() {
            return Err(Error::WrongLength {
                what: "gradient array",
                got: values.len(),
                expected: grid.num_vertices(),
            });
        }
        Ok(Self { values })
    }

    pub fn values(&self) -> &[[f32; 3]] {
        &self.values
    }

    /// The gradient at vertex `v`, or `None` when it is missing (including
    /// non-finite vectors, which carry no direction).
    #[inline]
    pub fn get(&self, v: usize) -> Option<[f32; 3]> {
        let g = self.values[v];
        let m2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        if m2.is_finite() && m2 > MISSING_GRADIENT_MAGNITUDE * MISSING_GRADIENT_MAGNITUDE {
            Some(g)
        } else {
            None
        }
    }
}
