//! Active cubes and edge crossings (sections 2 and 4).
//!
//! A vertex is positive when its scalar is >= the isovalue. The scan stores one
//! configuration byte per cube (bit c set when corner c is positive) and the
//! sorted list of active cubes; nothing else is kept per voxel.

use crate::error::Result;
use crate::grid::Grid;
use crate::volume::{ScalarRange, Volume};
use rayon::prelude::*;

/// Configuration bytes of every cube and the sorted ids of the active ones.
#[derive(Debug, Clone)]
pub struct CubeScan {
    /// Configuration bytes of the scanned cube layers, from cube `first_cube`.
    configs: Vec<u8>,
    first_cube: usize,
    pub active: Vec<usize>,
    /// Cubes per row along x: a cube's row is its id divided by this.
    row_len: usize,
    /// Where each row of cubes starts in `active` (one entry per row and one
    /// past the end): a lookup searches a row's few active cubes, not all.
    row_start: Vec<u32>,
}

impl CubeScan {
    /// Scan every cube in parallel, one z-slab of cubes per task. Each
    /// vertex of the slab's four vertex rows per cube row is compared with
    /// the isovalue once, and a cube's byte is assembled from the sign bits
    /// of its eight corners (corner c at offset (c & 1, c >> 1 & 1, c >> 2)).
    ///
    /// A window of layers ([`Volume::layers`]) scans the cube layers whose
    /// corners it holds; every other cube reads as inactive.
    pub fn new(volume: &Volume, isovalue: f64) -> Self {
        Self::scan(volume, isovalue, false).0
    }

    /// [`Self::new`], and [`Volume::range`] of the held scalars found in the
    /// same pass (each slab also reads the range of its lower vertex layer,
    /// the last slab of its upper one too, while the layer is in cache).
    /// The scan of a volume whose range is an error means nothing.
    pub fn new_with_range(volume: &Volume, isovalue: f64) -> (Self, Result<(f32, f32)>) {
        let (scan, range) = Self::scan(volume, isovalue, true);
        (scan, volume.checked(range))
    }

    /// The scan, and with `with_range` the range of the held scalars (the
    /// empty range without).
    fn scan(volume: &Volume, isovalue: f64, with_range: bool) -> (Self, ScalarRange) {
        let grid = volume.grid();
        let [cx, cy, _] = grid.cube_dims();
        let nx = grid.dims()[0];
        let slab = cx * cy;
        let values = volume.values();
        let first_vertex = volume.first_vertex();
        let layers = volume.cube_layer_range();
        let mut configs = vec![0u8; slab * layers.len()];
        let layer_len = nx * grid.dims()[1];
        let layer_range = |kk: usize| {
            let at = grid.vertex_index(0, 0, kk) - first_vertex;
            ScalarRange::of(&values[at..at + layer_len], at)
        };
        let per_slab: Vec<(Vec<usize>, ScalarRange)> = configs
            .par_chunks_mut(slab)
            .enumerate()
            .map(|(local_k, out)| {
                let k = layers.start + local_k;
                let mut range = ScalarRange::default();
                if with_range {
                    range = layer_range(k);
                    if k + 1 == layers.end {
                        range = range.join(layer_range(k + 1));
                    }
                }
                let signs = |j: usize, kk: usize, row: &mut Vec<u8>| {
                    let start = grid.vertex_index(0, j, kk) - first_vertex;
                    row.clear();
                    row.extend(
                        values[start..start + nx]
                            .iter()
                            .map(|&v| u8::from(f64::from(v) >= isovalue)),
                    );
                };
                // Rows (j, k), (j + 1, k), (j, k + 1), (j + 1, k + 1); the
                // upper pair of one cube row is the lower pair of the next.
                let (mut lo0, mut lo1, mut hi0, mut hi1) = (
                    Vec::with_capacity(nx),
                    Vec::with_capacity(nx),
                    Vec::with_capacity(nx),
                    Vec::with_capacity(nx),
                );
                signs(0, k, &mut lo0);
                signs(0, k + 1, &mut lo1);
                let mut active = Vec::new();
                for j in 0..cy {
                    signs(j + 1, k, &mut hi0);
                    signs(j + 1, k + 1, &mut hi1);
                    let row = &mut out[cx * j..cx * (j + 1)];
                    for (i, c) in row.iter_mut().enumerate() {
                        let config = lo0[i]
                            | lo0[i + 1] << 1
                            | hi0[i] << 2
                            | hi0[i + 1] << 3
                            | lo1[i] << 4
                            | lo1[i + 1] << 5
                            | hi1[i] << 6
                            | hi1[i + 1] << 7;
                        *c = config;
                    }
                    let base = cx * (j + cy * k);
                    active.extend(
                        row.iter()
                            .enumerate()
                            .filter(|(_, &c)| c != 0 && c != 255)
                            .map(|(i, _)| base + i),
                    );
                    std::mem::swap(&mut lo0, &mut hi0);
                    std::mem::swap(&mut lo1, &mut hi1);
                }
                (active, range)
            })
            .collect();
        let range = if !with_range {
            ScalarRange::default()
        } else if layers.is_empty() {
            // No cube layer: the held vertex layers still have a range.
            ScalarRange::of(values, 0)
        } else {
            per_slab
                .iter()
                .map(|(_, r)| *r)
                .fold(ScalarRange::default(), ScalarRange::join)
        };
        let active: Vec<usize> = per_slab.into_iter().flat_map(|(a, _)| a).collect();
        let mut scan = Self::from_parts(grid, configs, active);
        scan.first_cube = layers.start * slab;
        (scan, range)
    }

    /// The configuration byte of cube `cube` (0 outside the scanned layers).
    #[inline]
    pub fn config(&self, cube: usize) -> u8 {
        cube.checked_sub(self.first_cube)
            .and_then(|c| self.configs.get(c))
            .copied()
            .unwrap_or(0)
    }

    /// A scan from the configuration bytes of every cube and the sorted
    /// active cube ids.
    pub fn from_parts(grid: &Grid, configs: Vec<u8>, active: Vec<usize>) -> Self {
        let [cx, cy, cz] = grid.cube_dims();
        let rows = cy * cz;
        let row_len = cx.max(1);
        let mut row_start = vec![0u32; rows + 1];
        for &c in &active {
            row_start[(c / row_len).min(rows - 1) + 1] += 1;
        }
        for r in 0..rows {
            row_start[r + 1] += row_start[r];
        }
        Self {
            configs,
            first_cube: 0,
            active,
            row_len,
            row_start,
        }
    }

    /// The active cubes among `c` and the 26 cubes sharing a grid vertex
    /// with it, as (active index, cube coordinates), x fastest.
    pub fn active_around<'a>(
        &'a self,
        grid: &'a Grid,
        c: [usize; 3],
    ) -> impl Iterator<Item = (usize, [usize; 3])> + 'a {
        let dims = grid.cube_dims();
        (0..27).filter_map(move |k| {
            let d = [k % 3, (k / 3) % 3, k / 9];
            let mut q = [0usize; 3];
            for t in 0..3 {
                let x = (c[t] + d[t]).checked_sub(1)?;
                if x >= dims[t] {
                    return None;
                }
                q[t] = x;
            }
            self.active_index(grid.cube_index(q[0], q[1], q[2]))
                .map(|a| (a, q))
        })
    }

    /// The active indices of the cubes `first .. first + len`, which lie in
    /// one row along x: one search of the row's few active cubes for a run
    /// of neighbours.
    pub fn active_in_run(&self, first: usize, len: usize) -> std::ops::Range<usize> {
        let row = first / self.row_len;
        let (Some(&lo), Some(&hi)) = (self.row_start.get(row), self.row_start.get(row + 1)) else {
            return 0..0;
        };
        let (lo, hi) = (lo as usize, hi as usize);
        let cubes = &self.active[lo..hi];
        lo + cubes.partition_point(|&c| c < first)..lo + cubes.partition_point(|&c| c < first + len)
    }

    /// Index of cube `cube` in the active list, if it is active.
    #[inline]
    pub fn active_index(&self, cube: usize) -> Option<usize> {
        let row = cube / self.row_len;
        let (&lo, &hi) = (self.row_start.get(row)?, self.row_start.get(row + 1)?);
        let (lo, hi) = (lo as usize, hi as usize);
        self.active[lo..hi]
            .binary_search(&cube)
            .ok()
            .map(|i| lo + i)
    }
}

/// Point where the isosurface crosses the grid edge from vertex `a` to vertex
/// `b`, by linear interpolation (section 4, with the sign of the denominator
/// settled by the algorithm notes: alpha = (sigma - s_a) / (s_b - s_a)).
#[inline]
pub fn edge_crossing(grid: &Grid, volume: &Volume, a: usize, b: usize, isovalue: f64) -> [f64; 3] {
    let sa = f64::from(volume.at(a));
    let sb = f64::from(volume.at(b));
    let alpha = if sb != sa {
        ((isovalue - sa) / (sb - sa)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    let [ia, ja, ka] = grid.vertex_coords(a);
    let [ib, jb, kb] = grid.vertex_coords(b);
    let pa = grid.position(ia, ja, ka);
    let pb = grid.position(ib, jb, kb);
    [0, 1, 2].map(|t| pa[t] + alpha * (pb[t] - pa[t]))
}
