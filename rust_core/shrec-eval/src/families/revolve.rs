//! Ideal meshes of surfaces of revolution (SHREC paper section 13.3: "a fine
//! polygonal mesh whose edges lie exactly on the sharp curves").
//!
//! The Flange, Smooth Tip Cone and Cannon level sets are surfaces of
//! revolution of a profile curve in the (r, h) half-plane. A `Profile` is a
//! chain of straight segments and circular arcs whose joints are exact (the
//! sharp profile corners are given, not computed). `Profile::points`
//! samples it at a target spacing and `revolve` turns every profile point
//! into a ring of vertices, `n_k = max(6, ceil(2 pi r_k / res))` of them so
//! that the spacing along every ring is about `res` whatever its radius
//! (refined on strongly curved objects, see [`MAX_CHORD_TURN`]):
//!
//! ```text
//!   ring k+1      b0------b1------b2------b3      one zipper step emits
//!                /  \    /  \    /  \    /  \      (a_i, a_i+1, b_j) or
//!               /    \  /    \  /    \  /    \     (a_i, b_j+1, b_j)
//!   ring k     a0------a1------a2------a3------a4
//! ```
//!
//! Consecutive rings are stitched by merging their angle sequences (a
//! zipper): walking both rings by increasing angle, each step advances the
//! ring whose next vertex comes first and emits one triangle. Every other
//! ring is turned by half a step, so apexes fall between base vertices. No
//! T-junctions, and triangles stay well shaped even near the axis, where
//! rings shrink to six vertices; a profile point on the axis is a single
//! pole vertex.
//!
//! A sharp profile corner becomes a ring of `Edge` vertices: the chain of its
//! ring edges is the sharp circle, every vertex exactly on it.

use super::geom::{add, normalize, scale, to_f64, AxisFrame, V3};
use super::rng::SplitMix64;
use shrec::{FeatureKind, Mesh};
use std::f64::consts::TAU;

/// Axis coordinates are uniform integers in `-AXIS_INT_RANGE..=AXIS_INT_RANGE`
/// (`spec/benchmark.md`, "Families").
pub const AXIS_INT_RANGE: i64 = 5;
/// The anchor point is the grid centre plus an offset uniform in this cube.
pub const OFFSET_HALF_RANGE: f64 = 1.5;

/// The random placement shared by Flange, Smooth Tip Cone and Cannon: a
/// random integer axis and a random offset of an anchor point from the grid
/// centre.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Placement {
    pub axis_integer: [i32; 3],
    pub offset: V3,
    pub frame: AxisFrame,
}

impl Placement {
    /// Draw the axis (not zero), then the offset. The point at axial
    /// coordinate `anchor_h` (0: the centre c itself) goes to the grid centre
    /// plus the offset.
    pub fn draw(rng: &mut SplitMix64, grid_centre: V3, anchor_h: f64) -> Self {
        let axis_integer = rng.int_vector(-AXIS_INT_RANGE, AXIS_INT_RANGE, |v| v != [0; 3]);
        let offset = rng.offset(OFFSET_HALF_RANGE);
        let axis = normalize(to_f64(axis_integer));
        let centre = add(add(grid_centre, offset), scale(axis, -anchor_h));
        Self {
            axis_integer,
            offset,
            frame: AxisFrame::new(centre, axis),
        }
    }

    /// Exact world bounding box of the solid of revolution of `profile`.
    /// Along world axis x a ring (r, h) spans `c_x + h a_x +- r rho` with
    /// `rho = |(u_x, v_x)| = sqrt(1 - a_x^2)`, so the extremes are support
    /// values of the profile in the directions `(rho, +-a_x)`.
    pub fn bounds(&self, profile: &Profile) -> (V3, V3) {
        let f = &self.frame;
        let mut lo = [0.0; 3];
        let mut hi = [0.0; 3];
        for k in 0..3 {
            let rho = f.u[k].hypot(f.v[k]);
            hi[k] = f.centre[k] + profile.support([rho, f.axis[k]]);
            lo[k] = f.centre[k] - profile.support([rho, -f.axis[k]]);
        }
        (lo, hi)
    }

    pub fn describe(&self) -> serde_json::Value {
        serde_json::json!({
            "axis_integer": self.axis_integer,
            "axis": self.frame.axis,
            "offset": self.offset,
            "centre": self.frame.centre,
            "mesh_frame_u": self.frame.u,
            "mesh_frame_v": self.frame.v,
        })
    }
}

/// Largest turn of the surface normal along one mesh edge, in radians (2
/// degrees): edges are at most this times the smallest curvature radius of
/// the surface, so face normals stay within about 1 degree of the exact
/// normals over the face. It refines the small objects (cone: curvature
/// radius 10.2, edges 0.36; cannon: 8.0 at the muzzle, edges 0.28); the
/// Flange (39.9) keeps the requested resolution.
pub const MAX_CHORD_TURN: f64 = 2.0 * std::f64::consts::PI / 180.0;

/// A point of the (r, h) half-plane: `[r, h]`.
pub(crate) type P2 = [f64; 2];

/// One piece of a profile, starting where the previous one ended.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Piece {
    Line {
        to: P2,
    },
    /// An arc of the circle of `radius` around `centre`, from the previous
    /// point to `to`. Angles `phi` are measured from +h towards +r: the point
    /// at `phi` is `centre + radius (sin phi, cos phi)`.
    Arc {
        centre: P2,
        radius: f64,
        to: P2,
    },
}

/// A profile curve: open from the axis to the axis (a sphere-like surface)
/// or closed away from the axis (a torus-like surface). It must run
/// counter-clockwise around the profile region in the (r, h) plane (r to the
/// right, h up), so that the region is on its left: [`revolve`] then orients
/// every triangle outwards.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Profile {
    start: P2,
    /// Is the joint at `start` a sharp corner (closed profiles only)?
    start_sharp: bool,
    /// Each piece with the sharpness of the joint at its end.
    pieces: Vec<(Piece, bool)>,
    closed: bool,
}

/// A sampled profile point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ProfilePoint {
    pub r: f64,
    pub h: f64,
    pub sharp: bool,
}

impl Profile {
    /// Start a profile at `start`; an open profile must start on the axis.
    pub fn start(start: P2, sharp: bool) -> Self {
        Self {
            start,
            start_sharp: sharp,
            pieces: Vec::new(),
            closed: false,
        }
    }

    fn last(&self) -> P2 {
        match self.pieces.last() {
            None => self.start,
            Some((Piece::Line { to } | Piece::Arc { to, .. }, _)) => *to,
        }
    }

    /// A straight segment to `to`; `sharp`: the joint at `to` is a corner.
    pub fn line_to(mut self, to: P2, sharp: bool) -> Self {
        self.pieces.push((Piece::Line { to }, sharp));
        self
    }

    /// An arc around `centre` to `to`; both ends must lie on the circle. The
    /// arc sweeps the angles between those of its ends (angles from +h
    /// towards +r, in [-pi, pi]), which covers every arc in the half-plane
    /// r >= 0, the only place profiles live.
    pub fn arc_to(mut self, centre: P2, to: P2, sharp: bool) -> Self {
        let from = self.last();
        let radius = (to[0] - centre[0]).hypot(to[1] - centre[1]);
        debug_assert!(
            ((from[0] - centre[0]).hypot(from[1] - centre[1]) - radius).abs() < 1e-9 * radius,
            "arc ends are not on one circle"
        );
        self.pieces.push((Piece::Arc { centre, radius, to }, sharp));
        self
    }

    /// Close the profile with a segment back to the start.
    pub fn close(mut self) -> Self {
        let start = self.start;
        let sharp = self.start_sharp;
        self.pieces.push((Piece::Line { to: start }, sharp));
        self.closed = true;
        self
    }

    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// Sample points at spacing at most `res` along each piece; piece ends are
    /// the exact given points. A closed profile lists its start once.
    pub fn points(&self, res: f64) -> Vec<ProfilePoint> {
        let mut out = vec![ProfilePoint {
            r: self.start[0],
            h: self.start[1],
            sharp: self.start_sharp,
        }];
        let mut from = self.start;
        for &(piece, sharp) in &self.pieces {
            match piece {
                Piece::Line { to } => {
                    let len = (to[0] - from[0]).hypot(to[1] - from[1]);
                    let m = pieces_for(len, res);
                    for i in 1..m {
                        let t = i as f64 / m as f64;
                        out.push(ProfilePoint {
                            r: from[0] + (to[0] - from[0]) * t,
                            h: from[1] + (to[1] - from[1]) * t,
                            sharp: false,
                        });
                    }
                    from = to;
                }
                Piece::Arc { centre, radius, to } => {
                    let (a0, a1) = (angle_of(centre, from), angle_of(centre, to));
                    let m = pieces_for(radius * (a1 - a0).abs(), res);
                    for i in 1..m {
                        let phi = a0 + (a1 - a0) * (i as f64 / m as f64);
                        out.push(ProfilePoint {
                            r: centre[0] + radius * phi.sin(),
                            h: centre[1] + radius * phi.cos(),
                            sharp: false,
                        });
                    }
                    from = to;
                }
            }
            out.push(ProfilePoint {
                r: from[0],
                h: from[1],
                sharp,
            });
        }
        if self.closed {
            // The last point is the start again.
            out.pop();
        }
        out
    }

    /// The smallest principal curvature radius of the surface of revolution
    /// (infinite if it is flat). Along the profile it is the radius of each
    /// arc; along the rings it is `r / |n_r|` (Meusnier's theorem, `n_r` the
    /// radial part of the unit normal), smallest at the segment end nearest
    /// the axis. Arcs have `|n_r| = r / radius` there, so `radius` covers both.
    /// A segment ending on the axis with `n_r != 0` (a pointed apex) has no
    /// bound and is skipped; the families have none.
    pub fn min_curvature_radius(&self) -> f64 {
        let mut best = f64::INFINITY;
        let mut from = self.start;
        for &(piece, _) in &self.pieces {
            match piece {
                Piece::Line { to } => {
                    let len = (to[0] - from[0]).hypot(to[1] - from[1]);
                    // The outward normal is the tangent turned clockwise,
                    // (t_h, -t_r): its radial part is t_h.
                    let normal_r = ((to[1] - from[1]) / len).abs();
                    let r = from[0].min(to[0]);
                    if normal_r > 0.0 && r > 0.0 {
                        best = best.min(r / normal_r);
                    }
                    from = to;
                }
                Piece::Arc { radius, to, .. } => {
                    best = best.min(radius);
                    from = to;
                }
            }
        }
        best
    }

    /// The support function of the profile region, `max p . d` over the
    /// profile curve, exact for segments and arcs. Used for exact bounding
    /// boxes of the solids.
    pub fn support(&self, d: P2) -> f64 {
        let dotp = |p: P2| p[0] * d[0] + p[1] * d[1];
        let mut best = dotp(self.start);
        let mut from = self.start;
        for &(piece, _) in &self.pieces {
            match piece {
                Piece::Line { to } => {
                    best = best.max(dotp(to));
                    from = to;
                }
                Piece::Arc { centre, radius, to } => {
                    best = best.max(dotp(to));
                    // The circle's support point is at the angle of `d`; it
                    // counts if the arc passes through that angle.
                    let (a0, a1) = (angle_of(centre, from), angle_of(centre, to));
                    let psi = d[0].atan2(d[1]);
                    if (a0.min(a1)..=a0.max(a1)).contains(&psi) {
                        best = best.max(dotp(centre) + radius * d[0].hypot(d[1]));
                    }
                    from = to;
                }
            }
        }
        best
    }
}

/// The angle phi of `p` around `centre` (from +h towards +r), in [-pi, pi].
fn angle_of(centre: P2, p: P2) -> f64 {
    (p[0] - centre[0]).atan2(p[1] - centre[1])
}

/// Number of equal pieces of length at most `res` for a length `len`.
fn pieces_for(len: f64, res: f64) -> usize {
    ((len / res).ceil() as usize).max(1)
}

/// Vertices of a ring of radius `r` at target spacing `res`: about `res`
/// along the ring, at least 6 so that the smallest rings stay round enough
/// for well-shaped triangles.
fn ring_count(r: f64, res: f64) -> usize {
    ((TAU * r / res).ceil() as usize).max(6)
}

/// The ideal mesh of the solid of revolution of `profile` (section 13.3):
/// edges of length about `res`, or shorter where the surface curves so
/// strongly that an edge would turn the normal by more than
/// [`MAX_CHORD_TURN`]. The refined spacing applies to the whole surface, so
/// triangles stay near-isotropic.
pub(crate) fn revolve_profile(profile: &Profile, frame: &AxisFrame, res: f64) -> Mesh {
    let res = res.min(MAX_CHORD_TURN * profile.min_curvature_radius());
    revolve(&profile.points(res), profile.is_closed(), frame, res)
}

/// Revolve the sampled profile around the frame's axis (section 13.3). A
/// profile point with `r == 0` is a pole (one vertex); the first and last
/// points of an open profile must be poles.
pub(crate) fn revolve(points: &[ProfilePoint], closed: bool, frame: &AxisFrame, res: f64) -> Mesh {
    let mut rings = Vec::with_capacity(points.len());
    let mut positions = Vec::new();
    let mut kinds = Vec::new();
    for (k, p) in points.iter().enumerate() {
        let count = if p.r == 0.0 { 1 } else { ring_count(p.r, res) };
        // Every other ring is turned by half a step, so the apex of each
        // zipper triangle lands between the two base vertices instead of
        // above one of them: near-isosceles triangles, whose normals match
        // the surface's best (on a sphere the face normal points at the
        // circumcentre, which a right triangle has on its hypotenuse).
        let ring = Ring {
            first: positions.len() as u32,
            count,
            half_step: k % 2 == 1,
        };
        let kind = if p.sharp {
            FeatureKind::Edge
        } else {
            FeatureKind::Smooth
        };
        for j in 0..count {
            let q = frame.point(p.r, p.h, ring.angle(j));
            positions.push([q[0] as f32, q[1] as f32, q[2] as f32]);
            kinds.push(kind);
        }
        rings.push(ring);
    }
    debug_assert!(closed || (rings[0].count == 1 && rings[rings.len() - 1].count == 1));

    let pairs = if closed {
        points.len()
    } else {
        points.len() - 1
    };
    let mut triangles = Vec::new();
    for k in 0..pairs {
        zipper(rings[k], rings[(k + 1) % points.len()], &mut triangles);
    }
    Mesh {
        positions,
        triangles,
        feature_kind: Some(kinds),
    }
}

/// One ring of vertices: ids `first..first + count`; vertex `i` at the
/// angle `(i + half_step / 2) / count` of a turn. A count of 1 is a pole.
#[derive(Debug, Clone, Copy)]
struct Ring {
    first: u32,
    count: usize,
    half_step: bool,
}

impl Ring {
    fn angle(&self, i: usize) -> f64 {
        let offset = if self.half_step { 0.5 } else { 0.0 };
        TAU * (i as f64 + offset) / self.count as f64
    }

    /// Twice the position of vertex `i` in steps, `2 i + half_step`: angles
    /// compare exactly as `twice(i) / count` in integers.
    fn twice(&self, i: usize) -> usize {
        2 * i + usize::from(self.half_step)
    }

    fn id(&self, i: usize) -> u32 {
        self.first + (i % self.count) as u32
    }
}

/// Stitch ring `a` (earlier on the profile) to ring `b`. Orientation: with
/// the profile region on the left of the profile direction s, the outward
/// normal is `e_theta x e_s`, so a triangle (a_i, a_i+1, b_j) and a
/// triangle (a_i, b_j+1, b_j) are counter-clockwise seen from outside.
fn zipper(a: Ring, b: Ring, out: &mut Vec<[u32; 3]>) {
    let (na, nb) = (a.count, b.count);
    if na == 1 {
        for j in 0..nb {
            out.push([a.first, b.id(j + 1), b.id(j)]);
        }
        return;
    }
    if nb == 1 {
        for i in 0..na {
            out.push([a.id(i), a.id(i + 1), b.first]);
        }
        return;
    }
    // Starting from the edge (a_0, b_0), advance the ring whose next vertex
    // has the smaller angle, compared exactly in integers so the result does
    // not depend on rounding; after na + nb triangles both rings are back at
    // their start.
    let (mut i, mut j) = (0usize, 0usize);
    while i < na || j < nb {
        let advance_a = j == nb || (i < na && a.twice(i + 1) * nb <= b.twice(j + 1) * na);
        if advance_a {
            out.push([a.id(i), a.id(i + 1), b.id(j)]);
            i += 1;
        } else {
            out.push([a.id(i), b.id(j + 1), b.id(j)]);
            j += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sphere_profile_is_closed_and_oriented() {
        let frame = AxisFrame::new([0.0; 3], [0.0, 0.0, 1.0]);
        let profile = Profile::start([0.0, -5.0], false).arc_to([0.0, 0.0], [0.0, 5.0], false);
        let pts = profile.points(0.5);
        assert_eq!(pts.first().map(|p| p.r), Some(0.0));
        assert_eq!(pts.last().map(|p| (p.r, p.h)), Some((0.0, 5.0)));
        let mesh = revolve(&pts, false, &frame, 0.5);
        // Every directed edge once: closed and consistently oriented.
        let mut directed = std::collections::HashSet::new();
        for t in &mesh.triangles {
            for e in 0..3 {
                assert!(directed.insert((t[e], t[(e + 1) % 3])));
            }
        }
        for &(x, y) in &directed {
            assert!(directed.contains(&(y, x)));
        }
        // Outward: the signed volume is positive and close to the ball's.
        let mut vol = 0.0;
        for t in &mesh.triangles {
            let p = t.map(|v| mesh.positions[v as usize].map(f64::from));
            vol += super::super::geom::dot(p[0], super::super::geom::cross(p[1], p[2])) / 6.0;
        }
        let exact = 4.0 / 3.0 * std::f64::consts::PI * 125.0;
        assert!(vol > 0.99 * exact && vol < exact, "{vol} vs {exact}");
    }

    #[test]
    fn support_is_exact_on_arcs() {
        let profile = Profile::start([0.0, -5.0], false).arc_to([0.0, 0.0], [0.0, 5.0], false);
        let d = [0.6, 0.8];
        assert!((profile.support(d) - 5.0).abs() < 1e-12);
        assert!((profile.support([0.0, -1.0]) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn zipper_covers_both_rings_once() {
        let ring = |first, count, half_step| Ring {
            first,
            count,
            half_step,
        };
        for half in [false, true] {
            let mut tris = Vec::new();
            zipper(ring(0, 7, false), ring(7, 13, half), &mut tris);
            assert_eq!(tris.len(), 20);
            // Each ring edge is used once, in ring order.
            let mut used = std::collections::HashSet::new();
            for t in &tris {
                for e in 0..3 {
                    used.insert((t[e], t[(e + 1) % 3]));
                }
            }
            for i in 0..7u32 {
                assert!(used.contains(&(i, (i + 1) % 7)));
            }
            for j in 0..13u32 {
                assert!(used.contains(&(7 + (j + 1) % 13, 7 + j)));
            }
        }
        let mut pole = Vec::new();
        zipper(ring(0, 1, false), ring(1, 6, true), &mut pole);
        assert_eq!(pole.len(), 6);
    }
}
