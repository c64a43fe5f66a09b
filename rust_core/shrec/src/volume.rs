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
        use rayon::prelude::*;
        const CHUNK: usize = 1 << 16;
        // Per chunk: (lo, hi, first non-finite index); min and max are exact,
        // so the result does not depend on how the chunks are shared out.
        let (lo, hi, bad) = self
            .values
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(c, chunk)| {
                let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
                let mut bad = None;
                for (i, &s) in chunk.iter().enumerate() {
                    if !s.is_finite() {
                        bad = Some(c * CHUNK + i);
                        break;
                    }
                    lo = lo.min(s);
                    hi = hi.max(s);
                }
                (lo, hi, bad)
            })
            .reduce(
                || (f32::INFINITY, f32::NEG_INFINITY, None),
                |a, b| {
                    let bad = match (a.2, b.2) {
                        (Some(x), Some(y)) => Some(x.min(y)),
                        (x, y) => x.or(y),
                    };
                    (a.0.min(b.0), a.1.max(b.1), bad)
                },
            );
        if let Some(v) = bad {
            let [i, j, k] = self.grid.vertex_coords(v);
            return Err(Error::NonFiniteScalar {
                i,
                j,
                k,
                value: self.values[v],
            });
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
