//! Recomputing locations after selection (algorithm notes, "Recompute after
//! selection"; the pipeline calls this between sections 7 and 8).
//!
//! An unselected cube (free or covered) whose location lies outside its own
//! cube and either inside another active cube or more than `max_outside`
//! outside its cube (more than 0.5 + 1.0 = 1.5 from its centre, the notes'
//! 1.5) gets a location on the surface near the centroid of its active
//! edges' crossings ([`IsoVertex::surface_point`]): such a location would
//! pull the cube's vertex into a neighbour's territory or far away. The cube
//! becomes smooth (kind and line describe the location, and that point is not
//! a feature point). Selected cubes keep their location.
//!
//! The notes take the centroid itself. Beside a sharp edge the crossings
//! come from edges whose far corners take their values from the other face,
//! where linear interpolation misplaces them, and the centroid sits up to a
//! few tenths of a cube inside the solid on 1,1,2.5 grids; on the full suite
//! the surface point lowers the median angle distance of anisotropic TwoCubes
//! from 12.3 to 0.0 degrees and of anisotropic Flange from 30.4 to 11.9.

use super::{contains, cube_low, distance_outside, for_each_cube_containing, IsovertParams};
use crate::features::{CubeState, IsoVertex, Selection};
use crate::grid::Grid;
use crate::mesh::FeatureKind;
use crate::scan::CubeScan;
use rayon::prelude::*;

/// The locations after selection. Every decision reads only the input, so
/// the cubes are processed in parallel and the result does not depend on the
/// number of threads.
///
/// # Panics
/// When `isovertices` or `selection.state` do not have one entry per active cube.
pub fn recompute_after_selection(
    grid: &Grid,
    scan: &CubeScan,
    isovertices: &[IsoVertex],
    selection: &Selection,
    params: &IsovertParams,
) -> Vec<IsoVertex> {
    let mut out = isovertices.to_vec();
    recompute_after_selection_in_place(grid, scan, &mut out, selection, params);
    out
}

/// [`recompute_after_selection`] on the vertices in place: each cube's new
/// vertex depends on its own old one only.
pub(crate) fn recompute_after_selection_in_place(
    grid: &Grid,
    scan: &CubeScan,
    isovertices: &mut [IsoVertex],
    selection: &Selection,
    params: &IsovertParams,
) {
    assert_eq!(
        isovertices.len(),
        scan.active.len(),
        "one isosurface vertex per active cube"
    );
    assert_eq!(
        selection.state.len(),
        scan.active.len(),
        "one selection state per active cube"
    );
    let recomputed = |a: usize, v: IsoVertex| -> IsoVertex {
        if selection.state[a] == CubeState::Selected {
            return v;
        }
        let own = scan.active[a];
        let low = cube_low(grid, own);
        if contains(low, v.location) {
            return v;
        }
        let outside = distance_outside(low, v.location);
        let far = outside.is_nan() || outside > params.max_outside;
        let mut in_other_active = false;
        if !far {
            for_each_cube_containing(grid, v.location, |cube| {
                in_other_active |= cube != own && scan.active_index(cube).is_some();
            });
        }
        if far || in_other_active {
            IsoVertex {
                location: v.surface_point,
                kind: FeatureKind::Smooth,
                sharp_line: None,
                centroid: v.centroid,
                surface_point: v.surface_point,
                normal: v.normal,
            }
        } else {
            v
        }
    };
    isovertices
        .par_iter_mut()
        .enumerate()
        .for_each(|(a, slot)| *slot = recomputed(a, *slot));
}
