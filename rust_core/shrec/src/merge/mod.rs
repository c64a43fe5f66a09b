//! Merging isosurface vertices with feature vertices (section 8).
//!
//! After selection (section 7) every selected cube `c` owns the vertex
//! `w = isov[c].location`. Merging decides, for the other active cubes, which
//! of them give up their own isosurface vertices and take `w` instead. The
//! result is a [`MergeMap`]: per active cube, the active index of the
//! selected cube it merges with (a selected cube maps to itself).
//! [`merge`] is SHREC's careful merging (sections 8.1 to 8.5);
//! [`merge_mergesharp`] is the MergeSharp baseline of section 5.
//!
//! All geometry is in unit-grid coordinates (section 10.1): the caller passes
//! `isov` and `vertex_positions` already mapped to the grid where cube
//! (i, j, k) spans [i, i+1] x [j, j+1] x [k, k+1], so the angle tests are not
//! biased by anisotropic spacing.
//!
//! # The passes, in order
//!
//! 1. Ordered merging (8.1): neighbours of the selected 0D feature cubes
//!    (`isov[c].kind == Corner`), first the facet neighbours of every such
//!    cube, then the edge neighbours, then the vertex neighbours; then the
//!    same three steps for the other selected cubes (the 1D feature cubes).
//!    Within a step, selected cubes are taken in selection order and
//!    neighbours in a fixed offset order. A merged cube never merges again.
//! 2. Pair merging (8.4), then 1 and 2 again while either merges anything.
//! 3. Extended merging (8.5, [`MergeParams::extended`]): pairs of a covered
//!    unmerged cube with any vertex-adjacent active cube; then triple merging
//!    ([`MergeParams::triple_merging`]); then single cubes on the boundaries of
//!    two selected cubes' 3x3x3 regions; then pairs of such cubes; then the
//!    unmerged cubes of the 5x5x5 region of a selected 1D cube whose
//!    centroid lies within [`MergeParams::near_line_reach`] of its feature
//!    line.
//! 4. When step 3 merged anything, everything from step 1 runs again (a new
//!    merge can make a cube connected, or satisfy its ambiguous facet, that
//!    failed before). Every pass only adds merges, so this ends.
//!
//! Everything runs sequentially in this fixed order, so the result does not
//! depend on the number of threads. A step for one selected cube is skipped
//! when no selected cube within cube distance 5 received a merge since the
//! step last ran for it: everything the step reads is unchanged, so it would
//! merge nothing (a test checks that skipping never changes the result).
//!
//! # Decisions where the paper is ambiguous
//!
//! - **Which cubes are 0D.** A selected cube is a 0D feature cube when its
//!   `isov` kind is `Corner`; every other selected cube counts as 1D.
//!   Selected cubes are visited in `selection.order` (0D first); selected
//!   cubes missing from it follow in active-index order.
//! - **"Covered by c"** (8.1, 8.4, 8.5) means geometrically: sharing a vertex
//!   with `c`, i.e. lying in the 3x3x3 region `R3(c)`, whichever selected cube
//!   covered it first. A cube merged by extended merging does not make its
//!   own neighbours covered: the 8.1 and 8.4 candidates are always the cubes
//!   of some `R3(c)`.
//! - **Test 1, connection, and cubes with several vertices.** A cube `c~` is
//!   connected to `c` when it shares an active facet or edge with `c` or with
//!   a cube merged with `c`. Equivalently: some active grid edge of `c~` lies
//!   in a cube mapped to `c`. Because merging `c~` moves *all* of its vertices
//!   to `w`, the merge test requires *every* isosurface vertex of `c~` to be
//!   connected: each vertex must own an active edge lying in a cube mapped to
//!   `c`. (Otherwise a second sheet through `c~` that never touches `c` would
//!   be pinched into `w`.) Tests 2 and 3 use the cube-level notion (some
//!   vertex connected), as the paper words them.
//! - **Test 2, manifold.** The selected cubes `c' != c` connected to `c~` are
//!   the targets of the cubes sharing an active edge with `c~`. A selected
//!   `c'` is connected to `c` when a cube mapped to `c'` shares an active
//!   facet or edge with a cube mapped to `c` (the two merged vertices are
//!   already joined by a mesh edge or quad diagonal). For every such `c'` some
//!   quadrilateral dual to an active edge of `c~` must have one of its other
//!   three cubes mapped to `c` and another mapped to `c'`; otherwise `c~` is
//!   rejected.
//! - **Test 3, between.** Applied only when `c` itself is a 1D cube, over the
//!   other selected 1D cubes connected to `c~`. The paper states the rule two
//!   ways ("`c` should lie between `c'` and `c''`" and the formal "do not
//!   merge if `c''` lies between `c` and `c'` or `c'` lies between `c` and
//!   `c''`"); the formal one is used: `c~` is rejected when, for some two other
//!   connected 1D cubes, one lies between `c` and the other. "Between" is the
//!   paper's box test: inside the box spanned by the two grid indices and not
//!   on one of its corners.
//! - **Tests 4 and 5, distortion.** For each quadrilateral dual to an active
//!   edge of `c~` (edges on the grid boundary have none), the two triangles of
//!   the diagonal through `c~`'s vertex are tested. The paper tests only
//!   those whose two other cubes are neither covered nor selected. We skip
//!   the triangles with a covered cube that is not merged yet (its vertex may
//!   still move), but test those whose other cubes are merged or selected:
//!   their vertices are final, and a quadrilateral whose four cubes all end
//!   up mapped is otherwise never judged (it collapsed to slivers and folds
//!   between two feature chains before this). A triangle the merge
//!   collapses (both others mapped to one selected cube, or one to `c`) is
//!   not tested.
//!   Test 4 rejects when the angle of `(w, w', w'')` at `w'` or at `w''` is
//!   below [`MergeParams::min_triangle_angle_deg`]. Test 5 passes a triangle
//!   when its normal turns by less than [`MergeParams::max_normal_change_deg`]
//!   (normal test) or when the projections onto the plane perpendicular to
//!   the grid edge keep the turning sense of the three cube centres around
//!   that edge (orientation test). A degenerate triangle passes neither.
//! - **Test 6, ambiguous facets**, for a cube with two *or more* vertices:
//!   for each of its ambiguous facets with a neighbour cube across, that
//!   neighbour must already be mapped to `c` (it may be `c` itself). Cubes
//!   with one vertex are not constrained (the paper's condition starts from
//!   "c~ has more than one isosurface vertex").
//! - **Pairs and triples.** A group is tested member by member with the other
//!   members tentatively mapped to `c` (8.4: "temporarily merges c~ with c,
//!   then applies all the above tests to c~'"), and merged when every member
//!   passes. In addition the group must hang together with `c`: some member
//!   must be connected to `c` with the group unmapped, and every member must be
//!   reachable from such a member through shared active facets or edges
//!   inside the group. (Without this, two cubes touching only each other would
//!   "connect" through one another.) Pairs (8.4) share a facet or edge and both
//!   lie in `R3(c)`. Triples (algorithm notes) are three unmerged active cubes
//!   around one grid edge, one of them in `R3(c)`; with extended merging off
//!   all three must lie in `R3(c)`, so nothing leaves the 3x3x3 region.
//! - **Extended merging.** The vertex-adjacent pairs pair a cube of `R3(c)`
//!   with any unmerged active cube sharing a vertex with it (which may lie
//!   outside `R3(c)`). "A facet of `c~` lies on the boundary of `R3(c)`" means
//!   the facet is one of the unit squares of the surface of the 3x3x3 box,
//!   from inside or from outside; the boundary cubes need such facets for `c`
//!   and for another selected cube `c'` (two different facets of `c~`), and
//!   are tried with both `c` and `c'` (the paper names both), the first in
//!   selection order that passes wins. Boundary pairs share a facet or edge
//!   and both lie on the boundaries of the same two regions.

mod checks;
mod distortion;
mod extended;
mod mergesharp;
mod ordered;
mod pair;
mod state;
mod triple;

#[cfg(test)]
mod tests;

pub use mergesharp::merge_mergesharp;

use crate::dual::DualVertices;
use crate::features::{IsoVertex, MergeMap, Selection};
use crate::grid::Grid;
use crate::scan::CubeScan;
use serde::{Deserialize, Serialize};
use state::Merger;

/// Test 4 (section 8.3): smallest angle, in degrees, a merge may leave at the
/// two unmerged vertices of a tested triangle.
pub const MIN_TRIANGLE_ANGLE_DEG: f64 = 5.0;

/// Section 8.5 limits extended merging to the cubes of `R5(c)` "potentially
/// near a 1-dimensional feature through c" and names three kinds of them
/// (pairs with covered cubes, triples, cubes on two regions' boundaries).
/// Cubes along the feature can be none of those, and left unmerged they
/// keep their own vertices a cube or two from the feature, in triangles
/// that straddle it. This reach, the half-width of the 5x5x5 region, takes
/// the cubes of `R5(c)` lying along the feature line rather than across it
/// on the faces. Measured on 14 volumes of each family (exact gradients,
/// isotropic): the largest Flange angle distance goes from 30 to 3 degrees
/// and TwoCubes' from 7.7 to 0.8 against no such pass; without the line
/// restriction (every cube of `R5(c)`) the counts of triangles under 4
/// degrees grow tenfold.
pub const NEAR_LINE_REACH: f64 = 2.5;

/// Test 5 (section 8.3): a tested triangle whose normal turns by less than
/// this many degrees passes the normal test.
pub const MAX_NORMAL_CHANGE_DEG: f64 = 30.0;

/// Parameters of section 8. `Default` gives the paper's values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MergeParams {
    /// Test 4: minimum triangle angle in degrees ([`MIN_TRIANGLE_ANGLE_DEG`]).
    pub min_triangle_angle_deg: f64,
    /// Test 5: maximum normal change in degrees ([`MAX_NORMAL_CHANGE_DEG`]).
    pub max_normal_change_deg: f64,
    /// Pair merging of section 8.4 (on in the paper).
    pub pair_merging: bool,
    /// Triple merging (section 8.5, detailed by the algorithm notes; on).
    pub triple_merging: bool,
    /// Extended merging into the 5x5x5 region (section 8.5; on by default).
    pub extended: bool,
    /// Extended merging also tries the cubes of a selected 1D cube's 5x5x5
    /// region whose edge-crossing centroid lies within this distance (unit
    /// grid) of the cube's feature line; 0 turns it off. See
    /// [`NEAR_LINE_REACH`].
    pub near_line_reach: f64,
}

impl Default for MergeParams {
    fn default() -> Self {
        Self {
            min_triangle_angle_deg: MIN_TRIANGLE_ANGLE_DEG,
            max_normal_change_deg: MAX_NORMAL_CHANGE_DEG,
            pair_merging: true,
            triple_merging: true,
            extended: true,
            near_line_reach: NEAR_LINE_REACH,
        }
    }
}

/// What merging reads. Per-cube slices are indexed by active index
/// (position in `scan.active`).
#[derive(Debug, Clone, Copy)]
pub struct MergeInput<'a> {
    pub grid: &'a Grid,
    pub scan: &'a CubeScan,
    pub dual: &'a DualVertices,
    /// Section 6's result per active cube, locations in unit-grid coordinates.
    pub isov: &'a [IsoVertex],
    pub selection: &'a Selection,
    /// Unit-grid position of each dual vertex as if nothing were merged
    /// (one entry per dual vertex, `dual.num_vertices()`).
    pub vertex_positions: &'a [[f64; 3]],
}

/// SHREC's merging, sections 8.1 to 8.5 (see the module documentation for
/// the order of the passes and the decisions taken where the paper is
/// ambiguous).
///
/// # Panics
/// When the per-cube slices do not have one entry per active cube or
/// `vertex_positions` does not have one entry per dual vertex.
pub fn merge(input: &MergeInput, params: &MergeParams) -> MergeMap {
    merge_with(input, params, true)
}

/// [`merge`], optionally re-running every step in every round instead of
/// skipping steps whose inputs did not change (the result is the same).
fn merge_with(input: &MergeInput, params: &MergeParams, skip_unchanged: bool) -> MergeMap {
    let mut merger = Merger::new(*input, params);
    merger.skip_unchanged = skip_unchanged;
    merger.run(params);
    MergeMap {
        target: merger.into_target(),
    }
}

impl Merger<'_> {
    /// All passes, in the order described in the module documentation.
    fn run(&mut self, params: &MergeParams) {
        loop {
            loop {
                let ordered = self.ordered_pass();
                let paired = params.pair_merging && self.pair_pass();
                if !(ordered || paired) {
                    break;
                }
            }
            let mut changed = false;
            if params.extended {
                changed |= self.vertex_pair_pass();
            }
            if params.triple_merging {
                changed |= self.triple_pass();
            }
            if params.extended {
                changed |= self.boundary_single_pass();
                changed |= self.boundary_pair_pass();
                if params.near_line_reach > 0.0 {
                    changed |= self.near_line_pass(params.near_line_reach);
                }
            }
            if !changed {
                break;
            }
        }
    }
}

/// Why active cube `a` is not merged: for each selected cube within cube
/// distance 2, the first of the six tests that rejects merging `a` into it
/// under the final map `map` (`None` when all pass). For diagnosis tools.
pub fn explain_rejections(
    input: &MergeInput,
    params: &MergeParams,
    map: &MergeMap,
    a: usize,
) -> Vec<(usize, Option<String>)> {
    let mut m = Merger::new(*input, params);
    m.replay(&map.target);
    let mut out = Vec::new();
    if m.target(a as u32).is_some() {
        return out;
    }
    for c in m.selected_in_order() {
        if m.cube_distance(a as u32, c) <= 2 {
            let r = m.check(a as u32, c).err().map(|r| format!("{r:?}"));
            out.push((c as usize, r));
        }
    }
    out
}
