//! Sampling a field on the grid vertices (SHREC paper section 13.1: "a
//! regular grid sampling of such a scalar field and its gradients").

use rayon::prelude::*;
use shrec::{Gradients, Grid, Volume};

/// Evaluate `field` (value and gradient in f64, world coordinates) at every
/// grid vertex and store both in f32. z-slices are filled in parallel; each
/// value depends only on its vertex, so the result is the same for any
/// number of threads.
pub(crate) fn sample_field<F>(grid: &Grid, field: F) -> (Volume, Gradients)
where
    F: Fn([f64; 3]) -> (f64, [f64; 3]) + Sync,
{
    let [nx, ny, _] = grid.dims();
    let n = grid.num_vertices();
    let mut values = vec![0f32; n];
    let mut grads = vec![[0f32; 3]; n];
    values
        .par_chunks_mut(nx * ny)
        .zip(grads.par_chunks_mut(nx * ny))
        .enumerate()
        .for_each(|(k, (vs, gs))| {
            for j in 0..ny {
                for i in 0..nx {
                    let (f, g) = field(grid.position(i, j, k));
                    vs[i + nx * j] = f as f32;
                    gs[i + nx * j] = [g[0] as f32, g[1] as f32, g[2] as f32];
                }
            }
        });
    // Both lengths equal the grid's vertex count by construction.
    let volume = Volume::new(*grid, values).expect("one value per vertex");
    let gradients = Gradients::new(grid, grads).expect("one gradient per vertex");
    (volume, gradients)
}
