//! The six merging tests of section 8.2 (tests 4 and 5 are in
//! [`super::distortion`]), for one isosurface vertex `v` of cube `c~`. Each
//! takes the current map as it is, so a caller trying a pair or triple maps
//! the other members first.

use super::state::{Coords, Merger, Vert};
use crate::cube::{edge_corners, facet_corners, facet_is_ambiguous};
use crate::features::CubeState;

/// Why a vertex may not merge with a selected cube: the first failing test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Reject {
    /// Test 1: no quadrilateral joins the vertex to a vertex mapped to `c`.
    NotConnected,
    /// The vertex's cube is covered by a selected 0D cube other than `c`
    /// ([`super::MergeParams::corner_claims`]).
    ClaimedByCorner,
    /// Test 2: merging would put an edge between two selected vertices in
    /// four polygons.
    Manifold,
    /// Test 3: the selected cube is not between the other connected 1D cubes.
    NotBetween,
    /// Test 4: a tested triangle would get an angle below the minimum.
    SmallAngle,
    /// Test 5: a tested triangle fails both the normal and the orientation test.
    Fold,
    /// Test 6: the neighbour across an ambiguous facet is not merged with `c`.
    AmbiguousFacet,
    /// The selected vertex lies off the tangent plane of the face the vertex
    /// lies on ([`super::MergeParams::tangent_plane_reach`]).
    OffTangentPlane,
}

impl Merger<'_> {
    /// All six tests, and the tangent-plane test, for merging vertex `v` with
    /// selected cube `c`, cheapest first.
    pub fn check(&self, v: Vert, c: u32) -> Result<(), Reject> {
        self.test_corner_claim(v, c)?;
        // Tests 1, 2 and 3 all start from the selected cubes connected to v.
        let connected = self.connected_selected(v);
        if connected.binary_search(&c).is_err() {
            return Err(Reject::NotConnected);
        }
        self.test_ambiguous_facets(v, c)?;
        self.manifold_among(v, c, &connected)?;
        self.between_among(c, &connected)?;
        self.test_tangent_plane(v, c)?;
        self.test_distortion(v, c)
    }

    /// With [`super::MergeParams::tangent_plane_reach`]: `c`'s vertex lies
    /// near the tangent plane through the surface point of `v`'s cube, where
    /// that point lies on one face (the feature a face vertex merges into
    /// bounds that face).
    pub fn test_tangent_plane(&self, v: Vert, c: u32) -> Result<(), Reject> {
        let a = self.cube_of(v);
        let iv = &self.input.isov[a as usize];
        let Some(n) = iv.normal else {
            return Ok(());
        };
        if self.num_vertices(a) > 1 {
            return Ok(());
        }
        // The normal is in world proportions: measure in world units, in
        // cubes of the finest axis.
        let p = iv.surface_point;
        let w = self.input.isov[c as usize].location;
        let m = self.finest_axis_metric;
        let d = (0..3)
            .map(|t| n[t] * (w[t] - p[t]) * m[t])
            .sum::<f64>()
            .abs();
        if d > self.tangent_plane_reach {
            Err(Reject::OffTangentPlane)
        } else {
            Ok(())
        }
    }

    /// With [`super::MergeParams::corner_claims`]: a vertex whose cube a
    /// selected 0D cube covered merges with that cube or not at all.
    pub fn test_corner_claim(&self, v: Vert, c: u32) -> Result<(), Reject> {
        if let CubeState::Covered { by } = self.input.selection.state[self.cube_of(v) as usize] {
            if self.corner_claims && by != c && self.is_zero_d(by) {
                return Err(Reject::ClaimedByCorner);
            }
        }
        Ok(())
    }

    /// Test 1: some quadrilateral around `v` has a corner mapped to `c`.
    pub fn test_connection(&self, v: Vert, c: u32) -> Result<(), Reject> {
        if self.connected(v, c) {
            Ok(())
        } else {
            Err(Reject::NotConnected)
        }
    }

    /// Test 2: for each selected `c' != c` connected to both `v` and `c`, some
    /// quadrilateral around `v` has corners mapped to `c` and to `c'`.
    pub fn test_manifold(&self, v: Vert, c: u32) -> Result<(), Reject> {
        self.manifold_among(v, c, &self.connected_selected(v))
    }

    /// Test 2 with `connected`, the selected cubes connected to `v`.
    fn manifold_among(&self, v: Vert, c: u32, connected: &[u32]) -> Result<(), Reject> {
        let a = self.cube_of(v);
        for &other in connected {
            if other == c || !self.selected_connected(other, c) {
                continue;
            }
            let shared = self.edges_of(v).any(|e| {
                let ring = self.ring(a, e);
                ring.complete()
                    && self.ring_vertices(&ring).any(|u| self.target(u) == Some(c))
                    && self
                        .ring_vertices(&ring)
                        .any(|u| self.target(u) == Some(other))
            });
            if !shared {
                return Err(Reject::Manifold);
            }
        }
        Ok(())
    }

    /// Test 3: when `c` is a 1D cube, no other selected 1D cube connected to
    /// `v` may lie between `c` and a third one.
    #[cfg(test)]
    pub fn test_between(&self, v: Vert, c: u32) -> Result<(), Reject> {
        self.between_among(c, &self.connected_selected(v))
    }

    /// Test 3 with `connected`, the selected cubes connected to the vertex.
    fn between_among(&self, c: u32, connected: &[u32]) -> Result<(), Reject> {
        if self.is_zero_d(c) {
            return Ok(());
        }
        let others: Vec<Coords> = connected
            .iter()
            .copied()
            .filter(|&s| s != c && !self.is_zero_d(s))
            .map(|s| self.coords(s))
            .collect();
        let pc = self.coords(c);
        for (i, &p1) in others.iter().enumerate() {
            for &p2 in &others[i + 1..] {
                if lies_between(p2, pc, p1) || lies_between(p1, pc, p2) {
                    return Err(Reject::NotBetween);
                }
            }
        }
        Ok(())
    }

    /// Test 6: in a cube with several vertices merging as a whole, for each
    /// ambiguous facet that `v`'s sheet crosses, the vertex of the cube
    /// across that facet on the same sheet must already be mapped to `c`.
    /// Once single vertices merge on their own ([`Merger::per_vertex`]) the
    /// test no longer applies: it keeps the sheets of one cube together when
    /// the cube moves as one, and a vertex moving alone takes no other sheet
    /// with it. (Along a thin wedge, such as the 60-degree edge of the
    /// cone, every cube of the second sheet shares an ambiguous facet with
    /// the next, and the test would refuse the whole row.)
    pub fn test_ambiguous_facets(&self, v: Vert, c: u32) -> Result<(), Reject> {
        let a = self.cube_of(v);
        if self.num_vertices(a) < 2 || self.per_vertex {
            return Ok(());
        }
        let config = self.input.scan.config(self.input.scan.active[a as usize]);
        for f in 0..6 {
            if !facet_is_ambiguous(config, f) {
                continue;
            }
            let mut across: Coords = [0; 3];
            across[f / 2] = if f & 1 == 1 { 1 } else { -1 };
            for e in self.edges_of(v).filter(|&e| edge_in_facet(e, f)) {
                let ring = self.ring(a, e);
                let Some(s) = (1..4).find(|&s| ring.offsets[s] == across) else {
                    continue;
                };
                if let Some(u) = self.ring_vertex(&ring, s) {
                    if self.target(u) != Some(c) {
                        return Err(Reject::AmbiguousFacet);
                    }
                }
            }
        }
        Ok(())
    }
}

/// True when both corners of local edge `e` are corners of facet `f`.
fn edge_in_facet(e: usize, f: usize) -> bool {
    let (lo, hi) = edge_corners(e);
    let corners = facet_corners(f);
    corners.contains(&lo) && corners.contains(&hi)
}

/// The paper's "between": `x` lies in the box with corners `a` and `b` and is
/// not one of the box's corners.
pub(super) fn lies_between(x: Coords, a: Coords, b: Coords) -> bool {
    let inside = (0..3).all(|t| a[t].min(b[t]) <= x[t] && x[t] <= a[t].max(b[t]));
    let corner = (0..3).all(|t| x[t] == a[t] || x[t] == b[t]);
    inside && !corner
}
