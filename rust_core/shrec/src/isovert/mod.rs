//! Isosurface vertex locations (section 6).
//!
//! One [`IsoVertex`] per active cube, in unit-grid coordinates (section
//! 10.1), in the order of [`CubeScan::active`]:
//!
//! 1. [`compute_isovertices`]: gradient planes (section 9), their truncated
//!    SVD and the feature kind (6.1), and for 1D feature cubes the choice
//!    among p0, p1 and p2 (6.2, appendix A).
//! 2. [`swap_locations`]: swapping and setting locations between adjacent
//!    cubes (6.3).
//! 3. [`plane_locations`]: locations on the planes separating edge- or
//!    vertex-adjacent 1D feature cubes (6.4).
//!
//! [`locate_isovertices`] runs the three in that order. After selection
//! (section 7), [`recompute_after_selection`] replaces the locations that
//! cannot be used as computed (algorithm notes, "Recompute after
//! selection"). [`dual_contouring_positions`] is the plain dual contouring
//! baseline built from step 1 alone.
//!
//! # Locations far outside their cube
//! The algorithm notes allow a location at most [`IsovertParams::max_outside`]
//! (1.0) outside its cube in the L-infinity distance; farther ones "are not
//! used as computed". We keep them as computed in step 1, because steps 2
//! and 3 can only repair a cube whose location lies outside it (a location
//! inside its own cube is never changed, section 6.3): a far location makes
//! its cube a target for swapping and for plane locations. Whatever is still
//! far after selection gets the centroid in [`recompute_after_selection`]
//! (more than max_outside outside the cube is more than 0.5 + max_outside =
//! 1.5 from its centre, the notes' 1.5), and selection never picks it (the
//! notes' selection rule, same 1.5). The dual contouring baseline has no such
//! later stages and uses the centroid for far locations directly.

use crate::features::IsoVertex;
use crate::grid::Grid;
use crate::scan::CubeScan;
use serde::{Deserialize, Serialize};

pub mod corners;
pub mod dc;
mod eigen3;
mod face_point;
pub mod linf;
pub mod locate;
pub mod planes;
pub mod recompute;
pub mod svd;
pub mod swap;

pub use corners::corners_to_containing_cubes;
pub(crate) use corners::corners_to_containing_cubes_in_place;
pub use dc::dual_contouring_positions;
pub use linf::{linf_closest_point_on_line, linf_distance};
pub use locate::{compute_isovertices, locate_from_planes, locate_in_world_metric};
pub use planes::plane_locations;
pub use recompute::recompute_after_selection;
pub(crate) use recompute::recompute_after_selection_in_place;
pub use svd::PlaneSvd;
pub use swap::swap_locations;

/// The paper's epsilon (sections 6.1 and 11): singular values with
/// sigma_i / sigma_1 <= this are treated as zero.
pub const DEFAULT_SINGULAR_VALUE_THRESHOLD: f64 = 0.1;

/// The gradient neighbourhood k of section 11 for exact gradients.
pub const DEFAULT_NEIGHBOURHOOD: usize = crate::gradient::EXACT_GRADIENT_NEIGHBOURHOOD;

/// How far (L-infinity, unit grid) a location may lie outside its cube
/// (algorithm notes, "Vertex locations").
pub const DEFAULT_MAX_OUTSIDE: f64 = 1.0;

/// Normals further than this (degrees) from a smooth cube's fitted normal
/// belong to another face (an edge's dihedral angles are 60 to 120 degrees
/// in the benchmark, curvature within a 3x3x3 neighbourhood a few degrees).
pub const DEFAULT_SMOOTH_PLANE_AGREEMENT_DEG: f64 = 20.0;

/// A smooth cube's vertex is refitted to the gradient planes whose foot
/// points lie within this many cubes (of the finest axis) of the foot point
/// nearest to it (see `locate::nearest_foot_planes`). Measured on 14
/// volumes per family, exact gradients: Cone at 1,1,2.5 spacing from 0 to 11
/// volumes without degree errors, Cannon at 1,1,2.5 from 7 to 12, the median
/// Cone angle distance at spacing 1 from 8.9 to 4.4 degrees; flat faces do
/// not change (their planes coincide). From 0 to 0.5 cubes the figures
/// barely change; at 1.5 most of the gain is lost.
pub const DEFAULT_SMOOTH_FOOT_REACH: f64 = 0.5;

/// An unselected, unmerged 1D or 0D cube whose location lies in an inactive
/// cube at most this far (L-infinity, unit grid) outside its own keeps that
/// location as its vertex position (section 10, "assign w the location
/// computed for c"). A location in an inactive cube enters no other vertex's
/// territory; a sharp line that passes just beside a cube of a gap between
/// two selected cubes then keeps a vertex on the edge instead of one at the
/// crossings' centroid, which sits up to 0.7 outside a convex edge. Farther
/// out the vertex drifts across the middle of the neighbouring cube and the
/// quadrilaterals around it turn over (on the full suite at 0.5: three
/// isotropic Flange volumes with 90-degree triangles; at 0.25 none).
pub const DEFAULT_UNMERGED_REACH_OUTSIDE: f64 = 0.25;

/// How far (L-infinity, unit grid) outside its cube the fallback position
/// of a cube holding both faces of a sharp edge may lie on that edge (see
/// `locate::surface_point_near`): half a cube keeps it nearer its own cube's
/// centre than any neighbour's. Full suite, exact gradients, side by side:
/// anisotropic Flange from 26 to 31 volumes without degree errors, isotropic
/// Flange's largest angle distance from 5.6 to 2.8 degrees; at 1.5 cubes
/// (the reach of a location itself) the anisotropic Flange volumes tried got
/// worse.
pub const SURFACE_POINT_LINE_REACH: f64 = HALF_CUBE;

/// Half a cube: the L-infinity distance from a cube's centre to its boundary.
pub const HALF_CUBE: f64 = 0.5;

/// Slack for "the point lies in the cube": points computed on a cube's
/// boundary (p2 when the line grazes the cube, plane intersections through a
/// grid edge) must count as inside despite rounding.
pub const CONTAINMENT_TOLERANCE: f64 = 1e-9;

/// Parameters of section 6.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct IsovertParams {
    /// sigma, the isovalue the cube scan was made with.
    pub isovalue: f64,
    /// The paper's epsilon (section 6.1, 11): sigma_i / sigma_1 <= this
    /// counts as zero.
    pub singular_value_threshold: f64,
    /// k of the k x k x k gradient neighbourhood (sections 9 and 11): 3 for
    /// exact gradients, 5, 7 or 9 for computed ones with missing values.
    pub neighbourhood: usize,
    /// Largest L-infinity distance (unit grid) a location may lie outside its
    /// cube and still be used as computed (see the module docs).
    pub max_outside: f64,
    /// Give every gradient plane the same weight in the least-squares fit
    /// (see [`PlaneSvd::new`]). Off reproduces the paper's literal M with
    /// unnormalized gradient rows.
    pub normalize_gradients: bool,
    /// Run section 6.3 in [`locate_isovertices`].
    pub swap: bool,
    /// Run section 6.4 in [`locate_isovertices`].
    pub plane_locations: bool,
    /// A smooth cube's vertex is refitted to the gradient planes within this
    /// angle (degrees) of its fitted normal when some planes disagree more
    /// (see `locate::agreeing_planes`); 0 keeps the plain fit of 6.1.
    pub smooth_plane_agreement_deg: f64,
    /// A smooth cube's vertex is refitted to the gradient planes whose foot
    /// points lie within this many cubes of the nearest one
    /// ([`DEFAULT_SMOOTH_FOOT_REACH`]); negative keeps every plane.
    pub smooth_foot_reach: f64,
    /// How far outside its cube, in an inactive cube, an unused 1D or 0D
    /// location still serves as the vertex position
    /// ([`DEFAULT_UNMERGED_REACH_OUTSIDE`]); negative: only in covered cubes.
    pub unmerged_reach_outside: f64,
}

impl Default for IsovertParams {
    fn default() -> Self {
        Self {
            isovalue: 0.0,
            singular_value_threshold: DEFAULT_SINGULAR_VALUE_THRESHOLD,
            neighbourhood: DEFAULT_NEIGHBOURHOOD,
            max_outside: DEFAULT_MAX_OUTSIDE,
            normalize_gradients: true,
            swap: true,
            plane_locations: true,
            smooth_plane_agreement_deg: DEFAULT_SMOOTH_PLANE_AGREEMENT_DEG,
            smooth_foot_reach: DEFAULT_SMOOTH_FOOT_REACH,
            unmerged_reach_outside: DEFAULT_UNMERGED_REACH_OUTSIDE,
        }
    }
}

/// Section 6 in full: [`compute_isovertices`], then [`swap_locations`] and
/// [`plane_locations`] as `params` enables them.
pub fn locate_isovertices(
    volume: &crate::volume::Volume,
    gradients: &crate::volume::Gradients,
    scan: &CubeScan,
    params: &IsovertParams,
) -> crate::error::Result<Vec<IsoVertex>> {
    let grid = volume.grid();
    let mut iv = compute_isovertices(volume, gradients, scan, params)?;
    if params.swap {
        swap::swap_locations_in_place(grid, scan, &mut iv, params);
    }
    if params.plane_locations {
        planes::plane_locations_in_place(grid, scan, &mut iv);
    }
    Ok(iv)
}

/// Grid coordinates of the lowest corner of cube `cube`, as reals.
#[inline]
pub(crate) fn cube_low(grid: &Grid, cube: usize) -> [f64; 3] {
    grid.cube_coords(cube).map(|x| x as f64)
}

/// Centre of the cube with lowest corner `low`.
#[inline]
pub(crate) fn centre_of(low: [f64; 3]) -> [f64; 3] {
    low.map(|x| x + HALF_CUBE)
}

/// L-infinity distance from `p` to the closed cube with lowest corner `low`
/// (zero inside).
#[inline]
pub(crate) fn distance_outside(low: [f64; 3], p: [f64; 3]) -> f64 {
    let c = centre_of(low);
    (linf_distance(c, p) - HALF_CUBE).max(0.0)
}

/// True when `p` lies in the closed cube with lowest corner `low`, up to
/// [`CONTAINMENT_TOLERANCE`].
#[inline]
pub(crate) fn contains(low: [f64; 3], p: [f64; 3]) -> bool {
    distance_outside(low, p) <= CONTAINMENT_TOLERANCE
}

/// The grid cubes whose closed boxes contain `p` (up to
/// [`CONTAINMENT_TOLERANCE`]): one for an interior point, up to eight for a
/// point on a grid vertex. Calls `f` with each cube id, in increasing id order.
pub(crate) fn for_each_cube_containing(grid: &Grid, p: [f64; 3], mut f: impl FnMut(usize)) {
    let cd = grid.cube_dims();
    let mut ranges = [(0usize, 0usize); 3];
    for a in 0..3 {
        if !p[a].is_finite() {
            return;
        }
        let lo = (p[a] - CONTAINMENT_TOLERANCE).floor();
        let hi = (p[a] + CONTAINMENT_TOLERANCE).floor();
        // Cube index i covers [i, i + 1]; a point at the far grid face
        // belongs to the last cube.
        let lo = lo.max(0.0);
        let hi = hi.min(cd[a] as f64 - 1.0);
        if lo > hi {
            return;
        }
        ranges[a] = (lo as usize, hi as usize);
    }
    for k in ranges[2].0..=ranges[2].1 {
        for j in ranges[1].0..=ranges[1].1 {
            for i in ranges[0].0..=ranges[0].1 {
                f(grid.cube_index(i, j, k));
            }
        }
    }
}
