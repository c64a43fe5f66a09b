//! Points, triangles and the two queries the distance field is made of: the
//! closest point of a triangle and the solid angle a triangle subtends.

pub(crate) use shrec::vec3::{cross, dot, sub, V3 as P3};

#[inline]
pub(crate) fn add_scaled(a: P3, s: f64, d: P3) -> P3 {
    [a[0] + s * d[0], a[1] + s * d[1], a[2] + s * d[2]]
}

#[inline]
pub(crate) fn norm(a: P3) -> f64 {
    dot(a, a).sqrt()
}

/// A triangle prepared for closest-point queries.
///
/// A triangle whose area is negligible against its longest edge has no
/// usable barycentric frame (the classification below divides by its area),
/// so it is kept as that edge, a segment, which is what it looks like from
/// any distance.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Triangle {
    pub a: P3,
    pub b: P3,
    pub c: P3,
    /// Twice the area vector, (b - a) x (c - a): the unnormalized normal.
    pub normal2: P3,
    /// For a degenerate triangle, its longest edge as `a + t (b - a)`.
    segment: Option<(P3, P3)>,
    /// The centroid and the largest distance from it to a corner: a ball
    /// holding the triangle.
    pub centre: P3,
    pub radius: f64,
    /// For a triangle with an area, its unit normal `n` and `n . a`: no
    /// point is nearer to it than to this plane.
    pub plane: Option<(P3, f64)>,
}

/// Below this ratio of area to squared longest edge a triangle is taken as
/// a segment: its angles are then under about 1e-10 degrees, far below
/// anything the classification can resolve in f64.
const DEGENERATE_AREA_RATIO: f64 = 1e-12;

impl Triangle {
    pub fn new(a: P3, b: P3, c: P3) -> Self {
        let normal2 = shrec::vec3::triangle_normal(a, b, c);
        let edges = [(a, b), (b, c), (c, a)];
        let longest = edges
            .iter()
            .copied()
            .max_by(|x, y| {
                dot(sub(x.1, x.0), sub(x.1, x.0)).total_cmp(&dot(sub(y.1, y.0), sub(y.1, y.0)))
            })
            .unwrap_or((a, b));
        let l2 = dot(sub(longest.1, longest.0), sub(longest.1, longest.0));
        let segment = (norm(normal2) <= DEGENERATE_AREA_RATIO * l2 || l2 == 0.0)
            .then_some((longest.0, sub(longest.1, longest.0)));
        let centre = [0, 1, 2].map(|k| (a[k] + b[k] + c[k]) / 3.0);
        let radius = [a, b, c]
            .iter()
            .map(|q| norm(sub(*q, centre)))
            .fold(0.0, f64::max);
        let plane = segment.is_none().then(|| {
            let n = normal2.map(|x| x / norm(normal2));
            (n, dot(n, a))
        });
        Self {
            a,
            b,
            c,
            normal2,
            segment,
            centre,
            radius,
            plane,
        }
    }

    /// Whether the triangle has an area (a normal direction).
    pub fn has_area(&self) -> bool {
        self.segment.is_none()
    }

    /// The point of the triangle closest to `p` (Voronoi regions of the
    /// vertices, then of the edges, then the face).
    pub fn closest_point(&self, p: P3) -> P3 {
        if let Some((o, d)) = self.segment {
            let l2 = dot(d, d);
            if l2 == 0.0 {
                return o;
            }
            return add_scaled(o, (dot(sub(p, o), d) / l2).clamp(0.0, 1.0), d);
        }
        let (a, b, c) = (self.a, self.b, self.c);
        let ab = sub(b, a);
        let ac = sub(c, a);
        let ap = sub(p, a);
        let d1 = dot(ab, ap);
        let d2 = dot(ac, ap);
        if d1 <= 0.0 && d2 <= 0.0 {
            return a;
        }
        let bp = sub(p, b);
        let d3 = dot(ab, bp);
        let d4 = dot(ac, bp);
        if d3 >= 0.0 && d4 <= d3 {
            return b;
        }
        let vc = d1 * d4 - d3 * d2;
        if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
            return add_scaled(a, d1 / (d1 - d3), ab);
        }
        let cp = sub(p, c);
        let d5 = dot(ab, cp);
        let d6 = dot(ac, cp);
        if d6 >= 0.0 && d5 <= d6 {
            return c;
        }
        let vb = d5 * d2 - d1 * d6;
        if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
            return add_scaled(a, d2 / (d2 - d6), ac);
        }
        let va = d3 * d6 - d5 * d4;
        if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
            return add_scaled(b, (d4 - d3) / ((d4 - d3) + (d5 - d6)), sub(c, b));
        }
        let denom = 1.0 / (va + vb + vc);
        add_scaled(add_scaled(a, vb * denom, ab), vc * denom, ac)
    }

    /// Squared distance from `p` to the triangle.
    #[inline]
    pub fn dist2(&self, p: P3) -> f64 {
        let d = sub(p, self.closest_point(p));
        dot(d, d)
    }

    /// Signed solid angle the triangle subtends at `p` (Van Oosterom and
    /// Strackee): positive when `p` sees the triangle's back, i.e. when `p`
    /// is behind a counter-clockwise triangle, as a point inside an
    /// outward-facing closed mesh is behind every one of its triangles.
    pub fn solid_angle(&self, p: P3) -> f64 {
        let a = sub(self.a, p);
        let b = sub(self.b, p);
        let c = sub(self.c, p);
        let (la, lb, lc) = (norm(a), norm(b), norm(c));
        let num = dot(a, cross(b, c));
        let den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
        2.0 * num.atan2(den)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute_closest(t: &Triangle, p: P3) -> f64 {
        // Dense barycentric sampling: an upper bound within the step.
        let n = 400;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            for j in 0..=(n - i) {
                let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
                let q = add_scaled(add_scaled(t.a, u, sub(t.b, t.a)), v, sub(t.c, t.a));
                best = best.min(norm(sub(p, q)));
            }
        }
        best
    }

    #[test]
    fn closest_point_matches_sampling_in_every_region() {
        let t = Triangle::new([0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.5, 1.5, 0.0]);
        let probes = [
            [-1.0, -1.0, 0.3],
            [3.0, -0.5, -0.2],
            [0.5, 2.5, 0.1],
            [1.0, -1.0, 0.5],
            [1.6, 1.2, -0.4],
            [-0.6, 0.9, 0.2],
            [0.8, 0.5, 0.7],
            [0.8, 0.5, -0.7],
        ];
        for p in probes {
            let d = t.dist2(p).sqrt();
            let s = brute_closest(&t, p);
            assert!(d <= s + 1e-12, "{p:?}: {d} above sampled {s}");
            assert!(s - d < 1e-2, "{p:?}: {d} far below sampled {s}");
        }
    }

    #[test]
    fn degenerate_triangles_are_their_longest_edge() {
        let t = Triangle::new([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]);
        assert!(!t.has_area());
        assert_eq!(t.closest_point([1.5, 1.0, 0.0]), [1.5, 0.0, 0.0]);
        assert_eq!(t.closest_point([-1.0, 0.0, 0.0]), [0.0, 0.0, 0.0]);
        let point = Triangle::new([1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [1.0, 1.0, 1.0]);
        assert_eq!(point.dist2([1.0, 1.0, 3.0]), 4.0);
    }

    #[test]
    fn solid_angles_of_a_closed_tetrahedron_sum_to_four_pi_inside_and_zero_outside() {
        let v = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        // Counter-clockwise seen from outside.
        let faces = [[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
        let tris: Vec<Triangle> = faces
            .iter()
            .map(|f| Triangle::new(v[f[0]], v[f[1]], v[f[2]]))
            .collect();
        let total = |p: P3| tris.iter().map(|t| t.solid_angle(p)).sum::<f64>();
        let four_pi = 4.0 * std::f64::consts::PI;
        assert!((total([0.1, 0.2, 0.15]) - four_pi).abs() < 1e-12);
        assert!(total([1.0, 1.0, 1.0]).abs() < 1e-12);
        assert!(total([-0.3, 0.2, 0.4]).abs() < 1e-12);
    }
}
