//! The point of a line closest to a given point under the L-infinity
//! distance (appendix A), used for p2 of section 6.2.
//!
//! Along the line x(t) = q + t u, the distance f(t) = max_i |t u_i + d_i|
//! (d = q - p) is convex and piecewise linear, and its minimum sits where two
//! coordinate terms have equal magnitude: t u_i + d_i = +-(t u_j + d_j) for
//! some pair of axes (appendix A's tangency argument, with the sign of the
//! "sum" form settled as the algorithm notes ask). We therefore test every
//! candidate t of both forms for the three axis pairs, plus the zeros of each
//! coordinate term (which cover axes the line does not move along), evaluate
//! the true L-infinity distance of each, and keep the minimum.

/// Candidates whose distances differ by less than this relative amount are
/// ties; among ties the point with the smaller Euclidean distance wins, which
/// picks the middle of a flat minimum rather than one of its ends.
const TIE_TOLERANCE: f64 = 1e-12;

/// L-infinity distance between two points.
#[inline]
pub fn linf_distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] - b[0])
        .abs()
        .max((a[1] - b[1]).abs())
        .max((a[2] - b[2]).abs())
}

/// The point of the line through `point` with direction `dir` that is
/// closest to `target` in the L-infinity distance. `dir` need not be unit;
/// a zero direction returns `point`.
pub fn linf_closest_point_on_line(point: [f64; 3], dir: [f64; 3], target: [f64; 3]) -> [f64; 3] {
    let d = [
        point[0] - target[0],
        point[1] - target[1],
        point[2] - target[2],
    ];
    let at = |t: f64| {
        [
            point[0] + t * dir[0],
            point[1] + t * dir[1],
            point[2] + t * dir[2],
        ]
    };
    let mut candidates = [0.0f64; 9];
    let mut n = 0;
    for (i, j) in [(0, 1), (0, 2), (1, 2)] {
        // t u_i + d_i = t u_j + d_j
        let diff = dir[i] - dir[j];
        if diff != 0.0 {
            candidates[n] = (d[j] - d[i]) / diff;
            n += 1;
        }
        // t u_i + d_i = -(t u_j + d_j)
        let sum = dir[i] + dir[j];
        if sum != 0.0 {
            candidates[n] = -(d[i] + d[j]) / sum;
            n += 1;
        }
    }
    for i in 0..3 {
        if dir[i] != 0.0 {
            candidates[n] = -d[i] / dir[i];
            n += 1;
        }
    }
    let mut best = point;
    let mut best_linf = linf_distance(point, target);
    let mut best_l2 = l2_squared(point, target);
    for &t in &candidates[..n] {
        if !t.is_finite() {
            continue;
        }
        let x = at(t);
        let linf = linf_distance(x, target);
        let l2 = l2_squared(x, target);
        let tie = (linf - best_linf).abs() <= TIE_TOLERANCE * best_linf.max(linf).max(1.0);
        if (linf < best_linf && !tie) || (tie && l2 < best_l2) {
            best = x;
            best_linf = linf;
            best_l2 = l2;
        }
    }
    best
}

#[inline]
fn l2_squared(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// xorshift64*: deterministic test inputs without a dependency.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            let r = self.0.wrapping_mul(0x2545_F491_4F6C_DD1D);
            (r >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    /// Brute force: ternary search on the convex function f(t), started from
    /// a wide bracket around the Euclidean closest parameter.
    fn brute_force(q: [f64; 3], u: [f64; 3], p: [f64; 3]) -> f64 {
        let f = |t: f64| linf_distance([q[0] + t * u[0], q[1] + t * u[1], q[2] + t * u[2]], p);
        let uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
        let t0 = -((q[0] - p[0]) * u[0] + (q[1] - p[1]) * u[1] + (q[2] - p[2]) * u[2]) / uu;
        let span = 1e3 / uu.sqrt();
        let (mut lo, mut hi) = (t0 - span, t0 + span);
        for _ in 0..300 {
            let m1 = lo + (hi - lo) / 3.0;
            let m2 = hi - (hi - lo) / 3.0;
            if f(m1) <= f(m2) {
                hi = m2;
            } else {
                lo = m1;
            }
        }
        f(0.5 * (lo + hi))
    }

    fn on_line(x: [f64; 3], q: [f64; 3], u: [f64; 3]) -> bool {
        let w = [x[0] - q[0], x[1] - q[1], x[2] - q[2]];
        let c = [
            w[1] * u[2] - w[2] * u[1],
            w[2] * u[0] - w[0] * u[2],
            w[0] * u[1] - w[1] * u[0],
        ];
        let norm = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        norm(c) <= 1e-9 * norm(u) * norm(w).max(1.0)
    }

    #[test]
    fn matches_brute_force_on_random_lines() {
        let mut rng = Rng(0x1234_5678_9ABC_DEF1);
        for case in 0..20_000 {
            let q = [
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
            ];
            let mut u = [
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
                rng.range(-1.0, 1.0),
            ];
            // Every few cases, lines parallel to an axis or a coordinate plane,
            // and lines with equal or opposite components: the degenerate
            // denominators of appendix A.
            match case % 7 {
                1 => u[rng.0 as usize % 3] = 0.0,
                2 => {
                    u = [0.0; 3];
                    u[rng.0 as usize % 3] = 1.0;
                }
                3 => u[1] = u[0],
                4 => u[2] = -u[1],
                _ => {}
            }
            if u.iter().all(|&x| x == 0.0) {
                continue;
            }
            let p = [
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
                rng.range(-3.0, 3.0),
            ];
            let x = linf_closest_point_on_line(q, u, p);
            let got = linf_distance(x, p);
            let want = brute_force(q, u, p);
            assert!(
                got <= want + 1e-9,
                "case {case}: q {q:?} u {u:?} p {p:?}: got {got}, brute force {want}"
            );
            assert!(on_line(x, q, u), "case {case}: {x:?} is not on the line");
        }
    }

    #[test]
    fn the_point_lies_in_a_cube_the_line_crosses() {
        // The line crosses the unit cube only near its corner (1, 1, 1): the
        // Euclidean closest point to the centre is outside, the L-infinity
        // one inside (figure 5(b)).
        let q = [0.98, 0.98, 0.98];
        let u = [1.0, 1.0, -1.5];
        let x = linf_closest_point_on_line(q, u, [0.5; 3]);
        assert!(x.iter().all(|&c| (0.0..=1.0).contains(&c)), "{x:?}");
        assert!(on_line(x, q, u));
    }

    #[test]
    fn flat_minimum_takes_the_middle() {
        // Along x only: every t with |t + d_x| <= 0.3 has distance 0.3.
        let x = linf_closest_point_on_line([5.0, 0.3, 0.2], [1.0, 0.0, 0.0], [0.0; 3]);
        assert_eq!(x, [0.0, 0.3, 0.2]);
        assert_eq!(
            linf_closest_point_on_line([1.0; 3], [0.0; 3], [0.0; 3]),
            [1.0; 3]
        );
    }
}
