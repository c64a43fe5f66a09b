//! The six merging tests of section 8.2 (tests 4 and 5 are in
//! [`super::distortion`]). Each takes the current map as it is, so a caller
//! trying a pair or triple maps the other members first.

use super::state::{Coords, Merger};
use crate::cube::facet_is_ambiguous;

/// Why a cube may not merge with a selected cube: the first failing test.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Reject {
    /// Test 1: some isosurface vertex of the cube is not connected.
    NotConnected,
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
}

impl Merger<'_> {
    /// All six tests for merging cube `a` with selected cube `c`, cheapest first.
    pub fn check(&self, a: u32, c: u32) -> Result<(), Reject> {
        self.test_connection(a, c)?;
        self.test_ambiguous_facets(a, c)?;
        self.test_manifold(a, c)?;
        self.test_between(a, c)?;
        self.test_small_angle(a, c)?;
        self.test_fold(a, c)
    }

    /// Test 1: every isosurface vertex of `a` owns an active edge lying in a
    /// cube mapped to `c`.
    pub fn test_connection(&self, a: u32, c: u32) -> Result<(), Reject> {
        let all = (1u8 << self.num_vertices(a)) - 1;
        if self.connected_mask(a, c) == all {
            Ok(())
        } else {
            Err(Reject::NotConnected)
        }
    }

    /// Test 2: for each selected `c' != c` connected to both `a` and `c`, some
    /// quadrilateral dual to an active edge of `a` has vertices in `a`, `c`
    /// and `c'`.
    pub fn test_manifold(&self, a: u32, c: u32) -> Result<(), Reject> {
        for other in self.connected_selected(a) {
            if other == c || !self.selected_connected(other, c) {
                continue;
            }
            let shared = self.active_edges(a).any(|(e, _)| {
                let ring = self.ring(a, e);
                ring.complete()
                    && ring.others().any(|d| self.target(d) == Some(c))
                    && ring.others().any(|d| self.target(d) == Some(other))
            });
            if !shared {
                return Err(Reject::Manifold);
            }
        }
        Ok(())
    }

    /// Test 3: when `c` is a 1D cube, no other selected 1D cube connected to
    /// `a` may lie between `c` and a third one.
    pub fn test_between(&self, a: u32, c: u32) -> Result<(), Reject> {
        if self.is_zero_d(c) {
            return Ok(());
        }
        let others: Vec<Coords> = self
            .connected_selected(a)
            .into_iter()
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

    /// Test 6: a cube with several vertices merges only when every neighbour
    /// across one of its ambiguous facets is mapped to `c`.
    pub fn test_ambiguous_facets(&self, a: u32, c: u32) -> Result<(), Reject> {
        if self.num_vertices(a) < 2 {
            return Ok(());
        }
        let config = self.input.scan.configs[self.input.scan.active[a as usize]];
        let p = self.coords(a);
        for f in 0..6 {
            if !facet_is_ambiguous(config, f) {
                continue;
            }
            let mut q = p;
            q[f / 2] += if f & 1 == 1 { 1 } else { -1 };
            if let Some(b) = self.cube_at(q) {
                if self.target(b) != Some(c) {
                    return Err(Reject::AmbiguousFacet);
                }
            }
        }
        Ok(())
    }
}

/// The paper's "between": `x` lies in the box with corners `a` and `b` and is
/// not one of the box's corners.
pub(super) fn lies_between(x: Coords, a: Coords, b: Coords) -> bool {
    let inside = (0..3).all(|t| a[t].min(b[t]) <= x[t] && x[t] <= a[t].max(b[t]));
    let corner = (0..3).all(|t| x[t] == a[t] || x[t] == b[t]);
    inside && !corner
}
