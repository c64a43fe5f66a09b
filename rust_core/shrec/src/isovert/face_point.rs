//! A surface point for a cube that holds two faces of a sharp edge but not
//! the edge itself (used for [`crate::features::IsoVertex::surface_point`]).
//!
//! On 1,1,2.5 grids a long cube can lie beside an edge, its corners reaching
//! both faces while the edge passes just outside it. Its crossings then lie
//! on two flanks a long cube side apart, and their centroid lies between
//! them, up to 0.9 cubes inside the solid (measured with the diagnose example
//! on anisotropic Flange volumes). Neither the edge line (outside the cube)
//! nor one face's plane through the centroid (which may lie beyond the edge)
//! is a point of the surface in the cube. The point of one face's plane
//! nearest the centroid within the cube is, when the other face does not cut
//! it off: the solid is the intersection of the two half-spaces at a convex
//! edge and their union at a concave one.

use crate::gradient::GradientPlane;
use crate::vec3::dot;

/// Bisection steps for the multiplier of the box-constrained projection: the
/// bracket starts a few cubes wide, and 60 halvings bring it far below any
/// distance that matters.
const BISECTION_STEPS: usize = 60;

/// A face: unit outward normal `n` and offset `d`, the plane n . x = d.
#[derive(Debug, Clone, Copy)]
struct Face {
    n: [f64; 3],
    d: f64,
}

impl Face {
    fn value(&self, x: [f64; 3]) -> f64 {
        dot(self.n, x) - self.d
    }
}

/// Unit normal and foot point (the plane's point nearest its grid vertex,
/// which for distance-like fields is that vertex's nearest surface point).
fn normal_and_foot(p: &GradientPlane) -> Option<([f64; 3], [f64; 3])> {
    let gg = dot(p.gradient, p.gradient);
    if !(gg.is_finite() && gg > 0.0) {
        return None;
    }
    let len = gg.sqrt();
    Some((p.gradient.map(|g| g / len), p.foot()))
}

/// The point of `face`'s plane nearest `c` within the box `[lo, hi]`, if the
/// plane meets the box. The nearest point is clamp(c - lambda n) for the
/// multiplier lambda that puts it on the plane, and n . clamp(c - lambda n)
/// does not increase with lambda, so bisection finds it.
fn nearest_on_plane_in_box(
    face: Face,
    c: [f64; 3],
    lo: [f64; 3],
    hi: [f64; 3],
) -> Option<[f64; 3]> {
    let at = |lambda: f64| -> [f64; 3] {
        std::array::from_fn(|t| (c[t] - lambda * face.n[t]).clamp(lo[t], hi[t]))
    };
    let diagonal = (0..3).map(|t| (hi[t] - lo[t]).powi(2)).sum::<f64>().sqrt();
    let reach = face.value(c).abs() + 2.0 * diagonal + 1.0;
    let (mut below, mut above) = (-reach, reach);
    if !(face.value(at(below)) >= 0.0 && face.value(at(above)) <= 0.0) {
        return None;
    }
    for _ in 0..BISECTION_STEPS {
        let mid = 0.5 * (below + above);
        if face.value(at(mid)) > 0.0 {
            below = mid;
        } else {
            above = mid;
        }
    }
    let q = at(0.5 * (below + above));
    q.iter().all(|x| x.is_finite()).then_some(q)
}

/// The average plane of `members` (normals agree within the clustering
/// limit, so the plain mean is a fair fit for a flat or gently curved face).
fn fit_face(members: &[([f64; 3], [f64; 3])]) -> Option<Face> {
    let mut sum = [0.0f64; 3];
    for (n, _) in members {
        for t in 0..3 {
            sum[t] += n[t];
        }
    }
    let len = dot(sum, sum).sqrt();
    if !(len.is_finite() && len > 0.0) {
        return None;
    }
    let n = sum.map(|x| x / len);
    let d = members.iter().map(|(_, f)| dot(n, *f)).sum::<f64>() / members.len() as f64;
    Some(Face { n, d })
}

/// With the planes (world coordinates) falling into exactly two faces whose
/// normals differ by more than `agreement_deg`: the point of either face
/// nearest `centroid` within the cube `[lo, hi]` that the other face does
/// not cut off, the nearer of the two, with its face's normal. `None` when
/// the planes describe one face or more than two, or neither face has such a
/// point in the cube.
pub(super) fn two_face_point_in_cube(
    world: &[GradientPlane],
    lo: [f64; 3],
    hi: [f64; 3],
    centroid: [f64; 3],
    agreement_deg: f64,
) -> Option<([f64; 3], [f64; 3])> {
    if !(agreement_deg > 0.0 && agreement_deg < 90.0) {
        return None;
    }
    let cos_limit = agreement_deg.to_radians().cos();
    let planes: Vec<([f64; 3], [f64; 3])> = world.iter().filter_map(normal_and_foot).collect();
    let distance = |f: [f64; 3]| {
        let d: [f64; 3] = std::array::from_fn(|t| f[t] - centroid[t]);
        dot(d, d)
    };
    let nearest = |set: &[([f64; 3], [f64; 3])]| {
        set.iter()
            .copied()
            .min_by(|a, b| distance(a.1).total_cmp(&distance(b.1)))
    };
    let seed_a = nearest(&planes)?;
    let (a, rest): (Vec<_>, Vec<_>) = planes
        .iter()
        .partition(|(n, _)| dot(*n, seed_a.0) >= cos_limit);
    let seed_b = nearest(&rest)?;
    let (b, third): (Vec<_>, Vec<_>) = rest
        .iter()
        .partition(|(n, _)| dot(*n, seed_b.0) >= cos_limit);
    if !third.is_empty() {
        return None;
    }
    let (fa, fb) = (fit_face(&a)?, fit_face(&b)?);
    // Convex when each face's surface points lie behind the other's plane.
    let behind: f64 = b.iter().map(|(_, f)| fa.value(*f)).sum::<f64>()
        + a.iter().map(|(_, f)| fb.value(*f)).sum::<f64>();
    if !behind.is_finite() || behind == 0.0 {
        return None;
    }
    let convex = behind < 0.0;
    [(fa, fb), (fb, fa)]
        .into_iter()
        .filter_map(|(on, other)| {
            let q = nearest_on_plane_in_box(on, centroid, lo, hi)?;
            let kept = if convex {
                other.value(q) <= 0.0
            } else {
                other.value(q) >= 0.0
            };
            kept.then_some((q, on.n))
        })
        .min_by(|x, y| distance(x.0).total_cmp(&distance(y.0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The plane n . x = d seen from grid vertex `v` (offset = signed
    /// distance for a unit normal).
    fn plane(n: [f64; 3], d: f64, v: [f64; 3]) -> GradientPlane {
        let len = dot(n, n).sqrt();
        let n = n.map(|x| x / len);
        GradientPlane {
            vertex: 0,
            position: v,
            gradient: n,
            offset: dot(n, v) - d,
        }
    }

    /// Grid-vertex planes of two faces through the x axis: face A with
    /// normal `na` seen from vertices at y = -0.3, -0.2 (feet on y = 0) and
    /// face B with normal `nb` seen from z = -0.4, -0.3 (feet on z = 0).
    fn two_faces(na: [f64; 3], nb: [f64; 3], a_side: f64, b_side: f64) -> Vec<GradientPlane> {
        let mut out = Vec::new();
        for x in [0.0, 1.0] {
            out.push(plane(na, 0.0, [x, -0.3, a_side]));
            out.push(plane(na, 0.0, [x, -0.2, 2.0 * a_side]));
            out.push(plane(nb, 0.0, [x, b_side, -0.4]));
            out.push(plane(nb, 0.0, [x, 2.0 * b_side, -0.3]));
        }
        out
    }

    /// The solid y, z >= 0: a convex edge along x.
    fn ridge() -> Vec<GradientPlane> {
        two_faces([0.0, -1.0, 0.0], [0.0, 0.0, -1.0], 1.0, 1.0)
    }

    #[test]
    fn convex_edge_outside_the_cube_gives_the_face_point_nearest_the_centroid() {
        let (lo, hi) = ([0.0, -0.2, 0.3], [1.0, 0.8, 2.8]);
        let (q, n) = two_face_point_in_cube(&ridge(), lo, hi, [0.5, 0.3, 1.5], 20.0)
            .expect("a point on face y = 0");
        assert_eq!(n, [0.0, -1.0, 0.0]);
        assert!(
            (q[0] - 0.5).abs() < 1e-9 && q[1].abs() < 1e-9 && (q[2] - 1.5).abs() < 1e-9,
            "{q:?}"
        );
    }

    #[test]
    fn face_plane_beyond_a_convex_edge_is_refused() {
        // The cube sees face y = 0 only where z < 0, beyond the edge, where
        // the surface is face z = 0, which does not reach the cube.
        let (lo, hi) = ([0.0, -0.3, -0.9], [1.0, 0.7, -0.1]);
        assert_eq!(
            two_face_point_in_cube(&ridge(), lo, hi, [0.5, 0.2, -0.5], 20.0),
            None
        );
    }

    #[test]
    fn concave_edge_keeps_the_face_beyond_the_other_plane() {
        // The solid y <= 0 or z <= 0, outward normals +y and +z.
        let valley = two_faces([0.0, 1.0, 0.0], [0.0, 0.0, 1.0], 1.0, 1.0);
        let (lo, hi) = ([0.0, -0.3, 0.3], [1.0, 0.7, 2.8]);
        let (q, n) = two_face_point_in_cube(&valley, lo, hi, [0.5, -0.2, 1.5], 20.0)
            .expect("a point on face y = 0");
        assert_eq!(n, [0.0, 1.0, 0.0]);
        assert!(
            (q[0] - 0.5).abs() < 1e-9 && q[1].abs() < 1e-9 && (q[2] - 1.5).abs() < 1e-9,
            "{q:?}"
        );
    }

    #[test]
    fn one_face_or_three_give_nothing() {
        let one: Vec<GradientPlane> = ridge().into_iter().step_by(4).collect();
        let (lo, hi) = ([0.0, -0.2, 0.3], [1.0, 0.8, 2.8]);
        assert_eq!(
            two_face_point_in_cube(&one, lo, hi, [0.5, 0.3, 1.5], 20.0),
            None
        );
        let mut three = ridge();
        three.push(plane([-1.0, 0.0, 0.0], 0.0, [-0.5, 0.5, 0.5]));
        assert_eq!(
            two_face_point_in_cube(&three, lo, hi, [0.5, 0.3, 1.5], 20.0),
            None
        );
    }

    #[test]
    fn the_projection_stays_in_the_box() {
        let face = Face {
            n: [0.0, 0.6, 0.8],
            d: 0.9,
        };
        let q = nearest_on_plane_in_box(face, [3.0, 3.0, 3.0], [0.0; 3], [1.0; 3]).expect("meets");
        assert!((face.value(q)).abs() < 1e-9);
        assert!(q.iter().all(|&x| (0.0..=1.0).contains(&x)), "{q:?}");
        let far = Face {
            n: [0.0, 0.0, 1.0],
            d: 5.0,
        };
        assert_eq!(
            nearest_on_plane_in_box(far, [0.5; 3], [0.0; 3], [1.0; 3]),
            None
        );
    }
}
