//! The distortion tests of section 8.3 (merging tests 4 and 5).
//!
//! For each quadrilateral `q` around the vertex `w~` of cube `c~` being
//! merged, the diagonal through `w~` splits `q` into two triangles
//! `(w~, w', w'')`. Triangles with a covered vertex that is not merged yet
//! are skipped (section 8.3); merging replaces `w~` by the
//! selected vertex `w`:
//!
//! ```text
//!        w''                 w''
//!       /  \                /  \
//!     w~ -- w'    ==>      w -- w'       angles at w' and w'' >= 5 degrees,
//!                                        and normal turns < 30 degrees
//!                                        or the turning sense about e is kept
//! ```

use super::checks::Reject;
use super::state::{Merger, Ring, Vert};
use crate::vec3::{cross, dot, sub};

/// One triangle of the tests: `c~`'s vertex and the two others.
#[derive(Debug, Clone, Copy)]
pub(super) struct TestTriangle {
    /// Unmerged position of `c~`'s vertex.
    pub tilde: [f64; 3],
    pub w1: [f64; 3],
    pub w2: [f64; 3],
    /// Centres of the cubes of `tilde`, `w1` and `w2`.
    pub centres: [[f64; 3]; 3],
    /// Axis of the grid edge the three cubes share.
    pub axis: usize,
}

impl Merger<'_> {
    /// The triangles tests 4 and 5 look at when merging vertex `v`.
    pub fn test_triangles(&self, v: Vert, c: u32) -> Vec<TestTriangle> {
        let a = self.cube_of(v);
        let mut out = Vec::new();
        for e in self.edges_of(v) {
            let ring = self.ring(a, e);
            if !ring.complete() {
                continue;
            }
            for (i, j) in [(1, 2), (2, 3)] {
                if let Some(t) = self.triangle(v, &ring, i, j, c) {
                    out.push(t);
                }
            }
        }
        out
    }

    fn triangle(&self, v: Vert, ring: &Ring, i: usize, j: usize, c: u32) -> Option<TestTriangle> {
        let vi = self.ring_vertex(ring, i)?;
        let vj = self.ring_vertex(ring, j)?;
        // A vertex that is covered but not merged may still move: its
        // triangle says nothing yet (section 8.3). A mapped vertex is final,
        // so its triangles are tested unless merging `v` collapses them (both
        // others mapped to one selected cube, or one of them to `c`).
        let unsettled = |x: Vert| self.target(x).is_none() && self.counts_as_covered(x);
        if unsettled(vi) || unsettled(vj) {
            return None;
        }
        let (ti, tj) = (self.target(vi), self.target(vj));
        if (ti.is_some() && ti == tj) || ti == Some(c) || tj == Some(c) {
            return None;
        }
        let p = self.coords(self.cube_of(v));
        let centre = |s: usize| {
            let o = ring.offsets[s];
            [0, 1, 2].map(|t| (p[t] + o[t]) as f64 + 0.5)
        };
        Some(TestTriangle {
            tilde: self.input.vertex_positions[v as usize],
            w1: self.position(vi),
            w2: self.position(vj),
            centres: [centre(0), centre(i), centre(j)],
            axis: ring.axis,
        })
    }

    /// Test 4: no tested triangle `(w, w', w'')` has an angle below the
    /// minimum at `w'` or at `w''`.
    #[cfg(test)]
    pub fn test_small_angle(&self, v: Vert, c: u32) -> Result<(), Reject> {
        self.small_angle_on(&self.test_triangles(v, c), c)
    }

    /// Test 5: every tested triangle passes the normal test or the
    /// orientation test.
    pub fn test_fold(&self, v: Vert, c: u32) -> Result<(), Reject> {
        self.fold_on(&self.test_triangles(v, c), c)
    }

    /// Tests 4 and 5 on the same triangles, found once.
    pub fn test_distortion(&self, v: Vert, c: u32) -> Result<(), Reject> {
        let triangles = self.test_triangles(v, c);
        self.small_angle_on(&triangles, c)?;
        self.fold_on(&triangles, c)
    }

    /// Test 4 on `triangles` (those of [`Self::test_triangles`]).
    fn small_angle_on(&self, triangles: &[TestTriangle], c: u32) -> Result<(), Reject> {
        let w = self.input.isov[c as usize].location;
        let ok = triangles
            .iter()
            .all(|t| small_angle_ok(w, t.w1, t.w2, self.min_angle));
        if ok {
            Ok(())
        } else {
            Err(Reject::SmallAngle)
        }
    }

    /// Test 5 on `triangles` (those of [`Self::test_triangles`]).
    fn fold_on(&self, triangles: &[TestTriangle], c: u32) -> Result<(), Reject> {
        let w = self.input.isov[c as usize].location;
        let ok = triangles.iter().all(|t| {
            normal_ok(t.tilde, w, t.w1, t.w2, self.max_normal_change)
                || orientation_ok(w, t.w1, t.w2, t.centres, t.axis)
        });
        if ok {
            Ok(())
        } else {
            Err(Reject::Fold)
        }
    }
}

/// Angle between two vectors in radians; `None` when one of them is zero.
fn angle_between(u: [f64; 3], v: [f64; 3]) -> Option<f64> {
    let n = (dot(u, u) * dot(v, v)).sqrt();
    (n > 0.0).then(|| (dot(u, v) / n).clamp(-1.0, 1.0).acos())
}

/// Test 4 on one triangle: the angles of `(w, w1, w2)` at `w1` and at `w2`
/// are at least `min_angle` (radians). A degenerate corner fails.
pub(super) fn small_angle_ok(w: [f64; 3], w1: [f64; 3], w2: [f64; 3], min_angle: f64) -> bool {
    let at = |p: [f64; 3], q: [f64; 3], r: [f64; 3]| angle_between(sub(q, p), sub(r, p));
    let ok = |angle: Option<f64>| angle.is_some_and(|x| x >= min_angle);
    ok(at(w1, w, w2)) && ok(at(w2, w, w1))
}

/// The normal part of test 5: the normal of `(w, w1, w2)` is within
/// `max_change` (radians, exclusive) of the normal of `(tilde, w1, w2)`.
pub(super) fn normal_ok(
    tilde: [f64; 3],
    w: [f64; 3],
    w1: [f64; 3],
    w2: [f64; 3],
    max_change: f64,
) -> bool {
    let before = cross(sub(w1, tilde), sub(w2, tilde));
    let after = cross(sub(w1, w), sub(w2, w));
    angle_between(before, after).is_some_and(|x| x < max_change)
}

/// The orientation part of test 5: projected onto the plane perpendicular to
/// `axis`, `(w, w1, w2)` turns the same way as the centres of the three cubes
/// around the grid edge (strictly; collinear projections fail).
pub(super) fn orientation_ok(
    w: [f64; 3],
    w1: [f64; 3],
    w2: [f64; 3],
    centres: [[f64; 3]; 3],
    axis: usize,
) -> bool {
    let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
    let orient = |p: [f64; 3], q: [f64; 3], r: [f64; 3]| {
        (q[b] - p[b]) * (r[c] - p[c]) - (q[c] - p[c]) * (r[b] - p[b])
    };
    let cubes = orient(centres[0], centres[1], centres[2]);
    let merged = orient(w, w1, w2);
    cubes * merged > 0.0
}
