//! The plain dual contouring baseline ("dc"): one SVD vertex per cube, no
//! swapping, plane locations, selection or merging.

use super::locate::{cube_centroid, locate_with, Scratch};
use super::{cube_low, distance_outside, IsovertParams};
use crate::dual::DualVertices;
use crate::error::Result;
use crate::gradient::GradientSelector;
use crate::scan::CubeScan;
use crate::volume::{Gradients, Volume};
use rayon::prelude::*;

/// World positions of the isosurface vertices of `dual_vertices`, indexed by
/// vertex id.
///
/// A cube with one isosurface vertex puts it at the location of sections 6.1
/// and 6.2 (the SVD point, with p0/p1/p2 for 1D feature cubes), or at the
/// cube's centroid when that location lies more than `params.max_outside`
/// outside the cube (the algorithm notes do not use such locations as
/// computed, and this baseline has no later stage to repair them). A cube with
/// several vertices puts each at the centroid of the crossings on its own
/// active edges, as section 10 does for unselected cubes.
///
/// Fails like [`super::compute_isovertices`].
pub fn dual_contouring_positions(
    volume: &Volume,
    gradients: &Gradients,
    scan: &CubeScan,
    dual_vertices: &DualVertices,
    params: &IsovertParams,
) -> Result<Vec<[f64; 3]>> {
    GradientSelector::new(volume, gradients, params.isovalue, params.neighbourhood)?;
    let grid = volume.grid();
    let mut positions = dual_vertices.centroids(volume, scan, params.isovalue);
    let single: Vec<Option<[f64; 3]>> = (0..scan.active.len())
        .into_par_iter()
        .map_init(
            || {
                let selector =
                    GradientSelector::new(volume, gradients, params.isovalue, params.neighbourhood)
                        .ok()
                        .map(|s| s.with_scan(scan));
                (selector, Vec::new(), Scratch::default())
            },
            |(selector, planes, scratch), a| {
                if dual_vertices.entry(a).num_vertices() != 1 {
                    return None;
                }
                let cube = scan.active[a];
                if let Some(selector) = selector.as_mut() {
                    selector.select(cube, planes);
                }
                let low = cube_low(grid, cube);
                let centroid = cube_centroid(volume, cube, params.isovalue);
                let spacing = volume.grid().spacing();
                let v = locate_with(planes, low, centroid, params, spacing, scratch);
                let location = if distance_outside(low, v.location) <= params.max_outside {
                    v.location
                } else {
                    v.centroid
                };
                Some(grid.grid_to_world(location))
            },
        )
        .collect();
    for (a, p) in single.into_iter().enumerate() {
        if let Some(p) = p {
            positions[dual_vertices.first_vertex[a] as usize] = p;
        }
    }
    Ok(positions)
}
