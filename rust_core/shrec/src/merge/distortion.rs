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
use super::state::{Inline, Merger, Ring, Vert};
use crate::vec3::{cross, dot, sub};

/// The test triangles of one vertex: two for each of the edges of its cube.
pub(super) type TestTriangles = Inline<TestTriangle, 24>;

/// One triangle of the tests: `c~`'s vertex and the two others.
#[derive(Debug, Clone, Copy, Default)]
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
    pub fn test_triangles(&self, v: Vert, c: u32) -> TestTriangles {
        let a = self.cube_of(v);
        let mut out = TestTriangles::new();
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
            .all(|t| small_angle_ok_with(w, t.w1, t.w2, self.min_angle));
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
            normal_ok_with(t.tilde, w, t.w1, t.w2, self.max_normal_change)
                || orientation_ok(w, t.w1, t.w2, t.centres, t.axis)
        });
        if ok {
            Ok(())
        } else {
            Err(Reject::Fold)
        }
    }
}

/// An angle limit (radians) with its cosine, so that most comparisons
/// with it need no acos.
#[derive(Debug, Clone, Copy)]
pub(super) struct AngleLimit {
    radians: f64,
    cos: f64,
}

/// Cosines farther than this from the limit's are decided without acos:
/// the angles then differ from the limit by at least as much (acos falls
/// at least as steeply as -1), far beyond the last-bit errors of cos and
/// acos, so the decision is the one the computed angle gives.
const COS_GUARD: f64 = 1e-9;

impl AngleLimit {
    pub fn new(radians: f64) -> Self {
        Self {
            radians,
            cos: radians.cos(),
        }
    }

    /// How the angle between `u` and `v` compares with the limit, as the
    /// computed angle `acos(u . v / (|u| |v|))` does; `None` when one of them
    /// is zero (or the angle is not a number).
    fn compare(&self, u: [f64; 3], v: [f64; 3]) -> Option<std::cmp::Ordering> {
        use std::cmp::Ordering;
        let n = (dot(u, u) * dot(v, v)).sqrt();
        // Zero or not a number: no angle.
        if n.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
            return None;
        }
        let c = (dot(u, v) / n).clamp(-1.0, 1.0);
        if (0.0..=std::f64::consts::PI).contains(&self.radians) {
            if c < self.cos - COS_GUARD {
                return Some(Ordering::Greater);
            }
            if c > self.cos + COS_GUARD {
                return Some(Ordering::Less);
            }
        }
        c.acos().partial_cmp(&self.radians)
    }
}

/// Test 4 on one triangle: the angles of `(w, w1, w2)` at `w1` and at `w2`
/// are at least `min_angle` (radians). A degenerate corner fails.
#[cfg(test)]
pub(super) fn small_angle_ok(w: [f64; 3], w1: [f64; 3], w2: [f64; 3], min_angle: f64) -> bool {
    small_angle_ok_with(w, w1, w2, AngleLimit::new(min_angle))
}

/// [`small_angle_ok`] with the limit's cosine at hand.
fn small_angle_ok_with(w: [f64; 3], w1: [f64; 3], w2: [f64; 3], min_angle: AngleLimit) -> bool {
    let ok = |p: [f64; 3], q: [f64; 3], r: [f64; 3]| {
        min_angle
            .compare(sub(q, p), sub(r, p))
            .is_some_and(|o| o != std::cmp::Ordering::Less)
    };
    ok(w1, w, w2) && ok(w2, w, w1)
}

/// The normal part of test 5: the normal of `(w, w1, w2)` is within
/// `max_change` (radians, exclusive) of the normal of `(tilde, w1, w2)`.
#[cfg(test)]
pub(super) fn normal_ok(
    tilde: [f64; 3],
    w: [f64; 3],
    w1: [f64; 3],
    w2: [f64; 3],
    max_change: f64,
) -> bool {
    normal_ok_with(tilde, w, w1, w2, AngleLimit::new(max_change))
}

/// [`normal_ok`] with the limit's cosine at hand.
fn normal_ok_with(
    tilde: [f64; 3],
    w: [f64; 3],
    w1: [f64; 3],
    w2: [f64; 3],
    max_change: AngleLimit,
) -> bool {
    let before = cross(sub(w1, tilde), sub(w2, tilde));
    let after = cross(sub(w1, w), sub(w2, w));
    max_change.compare(before, after) == Some(std::cmp::Ordering::Less)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The comparison decides as the computed angle does, also for angles a
    /// hair either side of the limit, at either end of the range and for
    /// limits outside it.
    #[test]
    fn angle_limit_compares_as_the_computed_angle() {
        let mut unit = crate::test_meshes::uniform(0x2545_f491_4f6c_dd1du64);
        for limit in [
            0.0,
            1e-3,
            0.35,
            1.0,
            std::f64::consts::FRAC_PI_2,
            3.0,
            std::f64::consts::PI,
            4.0,
        ] {
            let lim = AngleLimit::new(limit);
            for i in 0..4000 {
                // Angles spread over [0, pi], and crowded around the limit.
                let a = if i % 2 == 0 {
                    unit() * std::f64::consts::PI
                } else {
                    limit + (unit() - 0.5) * 1e-8
                };
                let u = [1.0, 0.0, 0.0];
                let v = [a.cos(), a.sin(), 0.0].map(|x| x * (0.5 + unit()));
                let n = (dot(u, u) * dot(v, v)).sqrt();
                let expected = (n > 0.0)
                    .then(|| (dot(u, v) / n).clamp(-1.0, 1.0).acos())
                    .and_then(|x| x.partial_cmp(&limit));
                assert_eq!(lim.compare(u, v), expected, "limit {limit} angle {a}");
            }
        }
        assert_eq!(
            AngleLimit::new(0.5).compare([0.0; 3], [1.0, 0.0, 0.0]),
            None
        );
    }
}
