//! Active cubes and edge crossings (sections 2 and 4).
//!
//! A vertex is positive when its scalar is >= the isovalue. The scan stores one
//! configuration byte per cube (bit c set when corner c is positive) and the
//! sorted list of active cubes; nothing else is kept per voxel.

use crate::cube::corner_offset;
use crate::grid::Grid;
use crate::volume::Volume;
use rayon::prelude::*;

/// Configuration bytes of every cube and the sorted ids of the active ones.
#[derive(Debug, Clone)]
pub struct CubeScan {
    pub configs: Vec<u8>,
    pub active: Vec<usize>,
}

impl CubeScan {
    /// Scan every cube in parallel, one z-slab of cubes per task.
    pub fn new(volume: &Volume, isovalue: f64) -> Self {
        let grid = volume.grid();
        let [cx, cy, _] = grid.cube_dims();
        let slab = cx * cy;
        let values = volume.values();
        let strides = grid.vertex_strides();
        let corner_step: [usize; 8] = std::array::from_fn(|c| {
            let o = corner_offset(c);
            o[0] * strides[0] + o[1] * strides[1] + o[2] * strides[2]
        });
        let mut configs = vec![0u8; grid.num_cubes()];
        let active_per_slab: Vec<Vec<usize>> = configs
            .par_chunks_mut(slab)
            .enumerate()
            .map(|(k, out)| {
                let mut active = Vec::new();
                for j in 0..cy {
                    for i in 0..cx {
                        let v0 = grid.vertex_index(i, j, k);
                        let mut config = 0u8;
                        for (c, step) in corner_step.iter().enumerate() {
                            if f64::from(values[v0 + step]) >= isovalue {
                                config |= 1 << c;
                            }
                        }
                        out[i + cx * j] = config;
                        if config != 0 && config != 255 {
                            active.push(grid.cube_index(i, j, k));
                        }
                    }
                }
                active
            })
            .collect();
        let active = active_per_slab.concat();
        Self { configs, active }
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

    /// Index of cube `cube` in the active list, if it is active.
    #[inline]
    pub fn active_index(&self, cube: usize) -> Option<usize> {
        self.active.binary_search(&cube).ok()
    }
}

/// Point where the isosurface crosses the grid edge from vertex `a` to vertex
/// `b`, by linear interpolation (section 4, with the sign of the denominator
/// settled by the algorithm notes: alpha = (sigma - s_a) / (s_b - s_a)).
#[inline]
pub fn edge_crossing(grid: &Grid, volume: &Volume, a: usize, b: usize, isovalue: f64) -> [f64; 3] {
    let sa = f64::from(volume.values()[a]);
    let sb = f64::from(volume.values()[b]);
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
