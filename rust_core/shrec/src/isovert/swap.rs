//! Swapping locations between adjacent cubes (section 6.3).
//!
//! Our reading of the section, where it leaves room:
//! - The moving cube c is a 0D or 1D feature cube. The section is about
//!   points on sharp features (a smooth cube is never selected, so where its
//!   location sits does not decide which cube represents a feature).
//! - "Adjacent" is the paper's general sense (section 7 marks "any adjacent
//!   cube sharing a vertex"): c' shares a facet, an edge or a vertex with c.
//!   c.isovLoc must lie at most `max_outside` outside c (farther locations are
//!   not used as computed, algorithm notes), which with the default 1.0 puts
//!   it in one of those 26 neighbours anyway.
//! - c' must be active (only active cubes have locations) and its own
//!   location must lie outside c' ("a location inside its own cube is never
//!   changed"). c' may be of any kind: if the feature point of c lies in c',
//!   c' is the cube that should carry it.
//! - Swap: when c'.isovLoc lies in c, the two cubes exchange their locations,
//!   and with them the feature kinds and sharp lines the locations were
//!   computed with. Otherwise c'.isovLoc lies in a third cube (or outside the
//!   grid) and c' takes a copy of c's location, kind and line; c keeps its own.
//!   Centroids never move.
//! - Order: cubes are processed one after another in increasing active index,
//!   each seeing the changes of the earlier ones. The result is therefore the
//!   same for any number of threads. A cube that received a location inside
//!   itself is not changed again, because its location is now inside it.
//! - When c.isovLoc lies on the boundary between several neighbours, c' is
//!   the first of them (in cube id order) that is active and whose location
//!   lies outside it.

use super::{contains, cube_low, distance_outside, for_each_cube_containing, IsovertParams};
use crate::features::IsoVertex;
use crate::grid::Grid;
use crate::mesh::FeatureKind;
use crate::scan::CubeScan;

/// Section 6.3 on the locations of all active cubes (indexed like
/// [`CubeScan::active`]); returns the new locations.
pub fn swap_locations(
    grid: &Grid,
    scan: &CubeScan,
    isovertices: &[IsoVertex],
    params: &IsovertParams,
) -> Vec<IsoVertex> {
    let mut out = isovertices.to_vec();
    swap_locations_in_place(grid, scan, &mut out, params);
    out
}

/// [`swap_locations`] on the vertices in place: the swaps read the
/// locations as the earlier swaps left them, so no copy is needed.
pub(crate) fn swap_locations_in_place(
    grid: &Grid,
    scan: &CubeScan,
    out: &mut [IsoVertex],
    params: &IsovertParams,
) {
    assert_eq!(
        out.len(),
        scan.active.len(),
        "one isosurface vertex per active cube"
    );
    for a in 0..out.len() {
        let v = out[a];
        if v.kind == FeatureKind::Smooth {
            continue;
        }
        let cube_a = scan.active[a];
        let low_a = cube_low(grid, cube_a);
        if contains(low_a, v.location) || distance_outside(low_a, v.location) > params.max_outside {
            continue;
        }
        let ca = grid.cube_coords(cube_a);
        let mut target = None;
        for_each_cube_containing(grid, v.location, |cube_b| {
            if target.is_some() || cube_b == cube_a {
                return;
            }
            let cb = grid.cube_coords(cube_b);
            if (0..3).any(|t| ca[t].abs_diff(cb[t]) > 1) {
                return;
            }
            if let Some(b) = scan.active_index(cube_b) {
                if !contains(cube_low(grid, cube_b), out[b].location) {
                    target = Some(b);
                }
            }
        });
        let Some(b) = target else {
            continue;
        };
        let w = out[b];
        if contains(low_a, w.location) {
            out[a] = IsoVertex {
                centroid: v.centroid,
                surface_point: v.surface_point,
                normal: v.normal,
                ..w
            };
            out[b] = IsoVertex {
                centroid: w.centroid,
                surface_point: w.surface_point,
                normal: w.normal,
                ..v
            };
        } else {
            out[b] = IsoVertex {
                centroid: w.centroid,
                surface_point: w.surface_point,
                normal: w.normal,
                ..v
            };
        }
    }
}
