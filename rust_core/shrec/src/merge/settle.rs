//! The last merging pass: covered vertices that stayed behind a fold.
//!
//! The distortion tests (section 8.3) skip every triangle with a covered
//! vertex that is not merged yet, because that vertex is expected to merge
//! and the triangle to collapse. When it then fails its own tests, the
//! merges that skipped it were never judged against its final position, and
//! a quadrilateral between it and two selected cubes can end up turned over
//! (on the full suite, four of the five anisotropic volumes with a triangle
//! over 90 degrees). Such a vertex is merged after all, into the selected
//! cube that covered it or another one it is connected to, when the
//! connection, manifold and fold tests pass: the small-angle and between
//! tests guard against thin triangles and misplaced chains, lesser evils than
//! a fold.

use super::distortion::orientation_ok;
use super::state::{Merger, Vert};
use crate::features::CubeState;
use crate::vec3::{cross, dot, sub};

impl Merger<'_> {
    /// Merge every covered, unmerged vertex that sits in a turned-over
    /// triangle (see the module docs). Vertices are visited in id order, so
    /// the result does not depend on the number of threads. Returns whether
    /// anything merged.
    /// Candidates other than the covering cube lie within cube distance
    /// `reach` (2 with extended merging, whose reach that is, else 1).
    pub fn settle_pass(&mut self, reach: i64) -> bool {
        let mut changed = false;
        for v in 0..self.input.vertex_positions.len() as Vert {
            if self.target(v).is_some() || !self.in_layers(self.cube_of(v)) {
                continue;
            }
            let by = match self.input.selection.state[self.cube_of(v) as usize] {
                CubeState::Covered { by } => by,
                _ => continue,
            };
            if !self.in_turned_over_triangle(v) {
                continue;
            }
            let a = self.cube_of(v);
            let mut candidates = vec![by];
            candidates.extend(
                self.connected_selected(v)
                    .iter()
                    .copied()
                    .filter(|&c| c != by && self.cube_distance(a, c) <= reach),
            );
            for c in candidates {
                let ok = self.test_connection(v, c).is_ok()
                    && self.test_manifold(v, c).is_ok()
                    && self.test_fold(v, c).is_ok();
                if ok {
                    self.assign(v, c);
                    changed = true;
                    break;
                }
            }
        }
        changed
    }

    /// True when some triangle of the diagonal through `v` in a
    /// quadrilateral around it, at the current positions, has turned by more
    /// than 90 degrees from its unmerged shape and fails the orientation
    /// test of section 8.3 (its projection along the grid edge turns against
    /// the cubes around the edge).
    fn in_turned_over_triangle(&self, v: Vert) -> bool {
        let a = self.cube_of(v);
        let p = self.coords(a);
        let unmerged = |x: Vert| self.input.vertex_positions[x as usize];
        for e in self.edges_of(v) {
            let ring = self.ring(a, e);
            if !ring.complete() {
                continue;
            }
            let centre = |s: usize| {
                let o = ring.offsets[s];
                [0, 1, 2].map(|t| (p[t] + o[t]) as f64 + 0.5)
            };
            for (i, j) in [(1, 2), (2, 3)] {
                let (Some(vi), Some(vj)) = (self.ring_vertex(&ring, i), self.ring_vertex(&ring, j))
                else {
                    continue;
                };
                if self.target(vi).is_some() && self.target(vi) == self.target(vj) {
                    continue;
                }
                let before = cross(
                    sub(unmerged(vi), unmerged(v)),
                    sub(unmerged(vj), unmerged(v)),
                );
                let (w, wi, wj) = (self.position(v), self.position(vi), self.position(vj));
                let after = cross(sub(wi, w), sub(wj, w));
                let turned = dot(before, after) < 0.0;
                if turned
                    && !orientation_ok(w, wi, wj, [centre(0), centre(i), centre(j)], ring.axis)
                {
                    return true;
                }
            }
        }
        false
    }
}
