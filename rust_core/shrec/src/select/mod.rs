//! Selection of 0D and 1D feature cubes (section 7).
//!
//! SHREC picks a well-spaced subset of the cubes whose isosurface vertices
//! lie on sharp features; the vertices of these selected cubes become the
//! feature vertices of the mesh and merging (section 8) gathers the cubes
//! around them. [`select_feature_cubes`] is SHREC's selection,
//! [`select_mergesharp`] the MergeSharp baseline (section 5, Algorithm 1).
//!
//! # The rules (section 7 and the algorithm notes)
//! - Never select two cubes sharing a vertex: selecting `c` covers every
//!   active cube sharing a vertex with `c` (recorded as
//!   [`CubeState::Covered`] with the first coverer), and a covered cube is
//!   never selected.
//! - Never select a cube whose location is at L-infinity distance
//!   `>= never_beyond` (1.5) from the cube centre, nor one whose location
//!   lies in an already covered cube.
//! - Never select a cube whose location makes a triangle with an angle of
//!   140 degrees or more with two already selected cubes
//!   (the `triangle` module, world coordinates).
//! - 0D feature cubes first, then 1D feature cubes near the selected 0D
//!   cubes, then all 1D feature cubes in the mod-6 order, avoiding (3,2,0),
//!   (3,2,1), (3,2,2) and (5,3,2) configurations with selected cubes unless
//!   a selected cube separates the pair, and finally a pass without the
//!   configuration restrictions.
//!
//! # Decisions where the paper is open
//!
//! **Distances and passes.** The distance of a location from "its cube" is
//! the L-infinity distance from the cube *centre* to the location, in cube
//! units (unit-grid coordinates): the passes' first limit 0.51 is "inside
//! the cube, with rounding slack", and 1.5 then means "at most one cube
//! outside", matching the 1.0 limit of the vertex locations. A pass with
//! limit `L` considers the cubes with distance `<= L`. Each pass runs the
//! *whole* order of its phase (as the reference implementation does): for
//! 0D cubes the sorted list, for 1D cubes the full mod-6 order. The passes
//! apply to the 0D phase, to the near-0D phase and to the general 1D phase
//! ("within each" in the notes). For the 0D list, which is sorted by that
//! distance, the passes select exactly what a single pass in sorted order
//! would (a rejection is never undone: selections, covered cubes and
//! triangles only grow); they matter for the 1D cubes, whose mod-6 order
//! ignores the distance. The final unrestricted pass is one mod-6 sweep with
//! no distance limit besides `never_beyond`.
//!
//! **Which cube a 0D location selects, and what the [`Selection`] records.**
//! For a 0D feature cube `c` with location `p` (and `p` within
//! `never_beyond` of `c`), the selected cube `t` is `c` when `c`'s closed
//! cube contains `p`; otherwise the active cube containing `p` (a point on a
//! shared facet belongs to the higher cube); otherwise (`p` in an inactive
//! cube or outside the grid) the active cube whose centre has the minimum
//! L-infinity distance to `p`, ties to the smaller cube id (`c` itself is
//! always a candidate, so one exists). The [`Selection`] records `t`: it is
//! `t` that is `Selected`, listed in `order` and that covers its
//! neighbours. Like every selected cube, `t` contributes its *own* location
//! `isov[t].location` (the dual stage places a selected cube's vertex at its
//! computed location); after the swapping of section 6.3 a location lying
//! in another active cube has normally been passed to that cube, so this is
//! the feature point in the usual case. Therefore the large-angle test of a
//! 0D candidate uses `isov[t].location`, and it is rejected when either `p`
//! or `isov[t].location` lies in a covered cube or `isov[t].location` is at
//! `>= never_beyond` from `t`. The computing cube `c`, when different from
//! `t`, is usually covered by `t`; nothing else records it. 0D candidates
//! are taken in increasing order of the distance of `p` to `c`'s centre,
//! ties by cube id.
//!
//! **Covered.** A cube (active or not) is covered when it is selected or
//! shares a vertex with a selected cube; the location rule uses this for
//! inactive cubes too, but per-cube state is kept only for active cubes.
//!
//! **Large-angle triangles.** See the `triangle` module: the three cubes are
//! pairwise at cube distance <= 2 (their 3x3x3 regions overlap) and
//! pairwise *connected* (an active cube shares a vertex with both); an
//! angle `>=` the limit at any corner rejects; a degenerate triangle
//! (coincident corners) rejects.
//!
//! **Near 0D cubes.** After the 0D phase, the 1D feature cubes at cube
//! distance <= 3 (7x7x7 subgrid, `corner_region`) from some cube selected in
//! the 0D phase are processed in the mod-6 order (with the passes) before
//! the others. The neighbourhood rule: a candidate `c'` in a (2,0,0),
//! (2,1,0) or (2,1,1) configuration with such a 0D cube `c` is rejected when
//! one of the 18 cubes sharing an edge or facet with `c'` is at cube distance
//! exactly 2 from `c` (inside the 5x5x5 subgrid, `corner_rule_region`, and
//! not covered by `c`) and is an active 1D feature cube. The rule applies in
//! the restricted passes; the final unrestricted pass drops it with the
//! other configuration restrictions, as the reference implementation does.
//! (Keeping it there leaves the cubes between a corner and the first 1D cube
//! selected beyond it uncovered, and their vertices notch the edges: on 8
//! isotropic TwoCubes volumes, 8 instead of 5 come out without degree
//! errors once it is dropped, with the edge flips of [`crate::flip`]
//! removing the slivers that keeping it used to avoid.)
//!
//! **Configurations.** The avoided configurations are checked against every
//! already selected cube, 0D or 1D. A pair is excused when some *selected*
//! cube separates it in the paper's sense (in the closed box spanned by the
//! pair, strictly inside along at least one axis); the separator may have
//! been selected in any earlier pass. The (5,3,2) rule is the same with the
//! configuration (5,3,2).
//!
//! **The mod-6 order and parallelism.** The order of the residue classes is
//! given in `order`: (0,0,0); then (+-1,0,0), (+-2,0,0), (3,0,0) with their
//! permutations; then (ka,kb,0) from (+-1,+-1,0) to (3,3,0); then
//! (ka,kb,kc) from (+-1,+-1,+-1) to (3,3,3). Each residue class (e.g.
//! (1,0,0) and (5,0,0) are two classes) is one step. Within a class, every
//! candidate is decided in parallel against the state before the class, and
//! the accepted ones are then selected in cube-id order, each re-checked
//! against the current state. The result cannot depend on the number of
//! threads: decisions read an immutable snapshot and are applied
//! sequentially. It also equals processing the class sequentially in
//! cube-id order, because the decisions are independent: two cubes of one
//! class are at cube distance >= 6, and a decision for cube `c` only reads
//! which cubes are selected within cube distance 5 of `c` (coverage of `c`:
//! 1; coverage of the cube containing `c`'s location, which is within 1 of
//! `c` since its distance is < 1.5: 2; triangles: 2; configurations and
//! separators: 5; the neighbourhood rule reads only the 0D selection, fixed
//! by then), while selecting a cube changes only the cube and its
//! neighbours within distance 1. With `never_beyond > 4.5` the location
//! reach could exceed 5, and classes are then processed sequentially.
//!
//! **Grid boundary.** Unlike the reference implementation, cubes on the grid
//! boundary are not excluded; neighbourhoods are clipped to the grid.
//!
//! **MergeSharp.** See `mergesharp`: Algorithm 1 literally, with world
//! Euclidean distances `|isov - centroid|`, the same triangle test and no
//! other rule.
//!
//! [`CubeState::Covered`]: crate::features::CubeState::Covered

mod config;
mod mergesharp;
mod order;
mod params;
mod shrec;
mod state;
mod triangle;

pub use params::{
    SelectParams, CORNER_REGION, CORNER_RULE_REGION, DISTANCE_PASSES, MAX_TRIANGLE_ANGLE_DEG,
    NEVER_BEYOND,
};

use crate::features::{IsoVertex, Selection};
use crate::grid::Grid;
use crate::scan::CubeScan;

/// SHREC's selection of 0D and 1D feature cubes (section 7).
///
/// `isov` holds one vertex per active cube of `scan` (same order as
/// `scan.active`), locations in unit-grid coordinates. The result has one
/// state per active cube and the selected cubes in selection order, 0D
/// phase first. Deterministic and independent of the number of rayon
/// threads. See the module documentation for the rules and decisions.
///
/// # Panics
/// When `isov.len() != scan.active.len()`.
pub fn select_feature_cubes(
    grid: &Grid,
    scan: &CubeScan,
    isov: &[IsoVertex],
    params: &SelectParams,
) -> Selection {
    shrec::select(grid, scan, isov, params, Some(shrec::MIN_PARALLEL_CLASS))
}

/// MergeSharp's selection (section 5, Algorithm 1): 0D then 1D feature cubes
/// sorted by `|isov - centroid|`; an uncovered cube making no large-angle
/// triangle is selected and covers its 26 neighbours. Sequential.
///
/// # Panics
/// When `isov.len() != scan.active.len()`.
pub fn select_mergesharp(
    grid: &Grid,
    scan: &CubeScan,
    isov: &[IsoVertex],
    params: &SelectParams,
) -> Selection {
    mergesharp::select(grid, scan, isov, params)
}
