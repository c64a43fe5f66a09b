//! MergeSharp's selection (section 5, Algorithm 1), the baseline SHREC
//! improves on.
//!
//! C0 (0D feature cubes) and then C1 (1D feature cubes), each sorted by
//! increasing distance from `c.isov` to `c.centroid`; every uncovered cube
//! whose location makes no large-angle triangle with previously selected
//! cubes is selected and covers the (up to) 26 cubes sharing a vertex with
//! it. Decisions:
//! - The distance is Euclidean, in world coordinates (the original grid,
//!   as for the angle test, section 10.1); ties go to the smaller cube id.
//! - The large-angle test is the one SHREC uses (same parameter, same
//!   "connected, pairwise overlapping 3x3x3 regions" condition), see
//!   the `triangle` module.
//! - Algorithm 1 has none of SHREC's other rules: no limit on the distance
//!   from a location to its cube, no test of the cube containing the
//!   location, no configuration rules; a cube selects itself.

use super::params::SelectParams;
use super::state::Engine;
use super::triangle::creates_large_angle_triangle;
use crate::features::{IsoVertex, Selection};
use crate::grid::Grid;
use crate::mesh::FeatureKind;
use crate::scan::CubeScan;

/// See [`crate::select::select_mergesharp`].
pub(crate) fn select(
    grid: &Grid,
    scan: &CubeScan,
    isov: &[IsoVertex],
    params: &SelectParams,
) -> Selection {
    let mut e = Engine::new(grid, scan, isov);
    let cos_max = params.cos_max_angle();
    for kind in [FeatureKind::Corner, FeatureKind::Edge] {
        let mut list: Vec<(f64, usize)> = isov
            .iter()
            .enumerate()
            .filter(|(_, v)| v.kind == kind)
            .map(|(a, v)| {
                let p = grid.grid_to_world(v.location);
                let c = grid.grid_to_world(v.centroid);
                let d2: f64 = (0..3).map(|t| (p[t] - c[t]) * (p[t] - c[t])).sum();
                (d2.sqrt(), a)
            })
            .collect();
        // Stable sort; active indices follow cube ids.
        list.sort_by(|x, y| x.0.total_cmp(&y.0));
        for (_, a) in list {
            if e.is_free(a)
                && !creates_large_angle_triangle(&e, e.coords(a), isov[a].location, cos_max)
            {
                e.select(a, kind == FeatureKind::Corner);
            }
        }
    }
    e.into_selection()
}
