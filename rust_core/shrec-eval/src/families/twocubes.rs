//! TwoCubes (SHREC paper section 13.1; `spec/benchmark.md`, "Families"): the
//! minimum of two L-infinity distances in one rotated frame. Its level set at
//! 20.1 is the boundary of the union of two overlapping cubes, with 14 convex
//! corners and 6 saddle corners, the test set for 0-dimensional features.
//!
//! The paper writes "L1 distance", but level sets of the L1 distance are
//! octahedra; the cubes of its data come from the L-infinity (max) distance.

use super::geom::{add, cross, dot, normalize, scale, sub, to_f64, Branch, V3};
use super::rng::SplitMix64;
use shrec::{FeatureKind, Mesh};
use std::collections::HashMap;

/// Isovalue, and so the half-size of both cubes.
pub const ISOVALUE: f64 = 20.1;
/// The second centre minus the first, in the cube frame (e0, e1, e2).
pub const SECOND_CENTRE_IN_FRAME: [f64; 3] = [18.5, 21.3, 20.7];
/// The first centre is the grid centre plus an offset uniform in this cube.
pub const OFFSET_HALF_RANGE: f64 = 2.0;
/// Coordinates of the random frame vectors are uniform integers in
/// `-INT_RANGE..=INT_RANGE`.
pub const INT_RANGE: i64 = 5;

/// One seeded TwoCubes object.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct TwoCubes {
    pub direction: [i32; 3],
    pub side: [i32; 3],
    pub offset: V3,
    /// Orthonormal right-handed frame: e0 along `direction`, e1 from `side`
    /// by Gram-Schmidt, e2 = e0 x e1.
    pub frame: [V3; 3],
    pub centres: [V3; 2],
}

impl TwoCubes {
    /// Draw the frame vectors (direction, then side direction, neither zero,
    /// not parallel) and then the offset, in that order.
    pub fn new(rng: &mut SplitMix64, grid_centre: V3) -> Self {
        let direction = rng.int_vector(-INT_RANGE, INT_RANGE, |v| v != [0; 3]);
        let side = rng.int_vector(-INT_RANGE, INT_RANGE, |v| {
            // Exact in integers: parallel (or zero) means a zero cross product.
            cross(to_f64(v), to_f64(direction)) != [0.0; 3]
        });
        let offset = rng.offset(OFFSET_HALF_RANGE);
        let e0 = normalize(to_f64(direction));
        let s = to_f64(side);
        let e1 = normalize(sub(s, scale(e0, dot(s, e0))));
        let e2 = cross(e0, e1);
        let frame = [e0, e1, e2];
        let c1 = add(grid_centre, offset);
        let c2 = add(c1, from_frame(&frame, SECOND_CENTRE_IN_FRAME));
        Self {
            direction,
            side,
            offset,
            frame,
            centres: [c1, c2],
        }
    }

    /// `min(f_1, f_2)` with `f_i(q) = max_k |(q - c_i) . e_k|`.
    pub fn field(&self, q: V3) -> Branch {
        let cube = |c: V3| {
            let d = sub(q, c);
            let b = |k: usize| Branch::new(dot(d, self.frame[k]), self.frame[k]).abs();
            b(0).max(b(1)).max(b(2))
        };
        cube(self.centres[0]).min(cube(self.centres[1]))
    }

    /// World axis-aligned bounding box of the union: its 16 cube corners.
    pub fn bounds(&self) -> (V3, V3) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for c in self.centres {
            for corner in 0..8 {
                let local = [0, 1, 2].map(|k| {
                    if corner >> k & 1 == 1 {
                        ISOVALUE
                    } else {
                        -ISOVALUE
                    }
                });
                let p = add(c, from_frame(&self.frame, local));
                for a in 0..3 {
                    lo[a] = lo[a].min(p[a]);
                    hi[a] = hi[a].max(p[a]);
                }
            }
        }
        (lo, hi)
    }

    pub fn describe(&self) -> serde_json::Value {
        serde_json::json!({
            "direction_integer": self.direction,
            "side_integer": self.side,
            "offset": self.offset,
            "frame": self.frame,
            "centres": self.centres,
            "half_size": ISOVALUE,
            "second_centre_in_frame": SECOND_CENTRE_IN_FRAME,
        })
    }

    /// The ideal mesh (section 13.3). Both cubes are axis-aligned boxes in
    /// the cube frame, so the union's boundary is rectilinear there. The four
    /// distinct plane coordinates per frame axis cut space into 3 x 3 x 3
    /// cells; the boundary consists of the faces between cells inside the
    /// union and cells outside it. Each slab between consecutive planes is
    /// subdivided once, globally, into pieces of length at most `res`, so
    /// neighbouring rectangles share their vertices (no T-junctions) and every
    /// sharp edge and corner of the union lies on lattice points.
    pub fn ideal_mesh(&self, res: f64) -> Mesh {
        // Plane coordinates per axis in the frame, relative to c1; distinct
        // because 0 < SECOND_CENTRE_IN_FRAME[k] < 2 * ISOVALUE.
        let planes: [[f64; 4]; 3] = [0, 1, 2].map(|k| {
            let d = SECOND_CENTRE_IN_FRAME[k];
            let mut p = [-ISOVALUE, ISOVALUE, d - ISOVALUE, d + ISOVALUE];
            p.sort_by(f64::total_cmp);
            p
        });
        // First lattice index of each plane per axis.
        let starts: [[u32; 4]; 3] = planes.map(|p| {
            let mut s = [0u32; 4];
            for i in 0..3 {
                s[i + 1] = s[i] + ((p[i + 1] - p[i]) / res).ceil().max(1.0) as u32;
            }
            s
        });
        let coord = |axis: usize, g: u32| -> f64 {
            let (p, s) = (&planes[axis], &starts[axis]);
            let i = (0..3).rev().find(|&i| g >= s[i]).unwrap_or(0);
            if g == s[i] {
                p[i] // the plane itself, exactly
            } else {
                p[i] + (p[i + 1] - p[i]) * f64::from(g - s[i]) / f64::from(s[i + 1] - s[i])
            }
        };
        let inside = |cell: [i32; 3]| -> bool {
            if cell.iter().any(|&c| !(0..3).contains(&c)) {
                return false;
            }
            let mid = [0, 1, 2]
                .map(|k| 0.5 * (planes[k][cell[k] as usize] + planes[k][cell[k] as usize + 1]));
            let in1 = (0..3).all(|k| mid[k].abs() < ISOVALUE);
            let in2 = (0..3).all(|k| (mid[k] - SECOND_CENTRE_IN_FRAME[k]).abs() < ISOVALUE);
            in1 || in2
        };

        let mut ids: HashMap<[u32; 3], u32> = HashMap::new();
        let mut positions: Vec<[f32; 3]> = Vec::new();
        // Bit k set: the vertex touches a face with normal along frame axis k.
        let mut normal_axes: Vec<u8> = Vec::new();
        let mut triangles: Vec<[u32; 3]> = Vec::new();
        let c1 = self.centres[0];
        let mut vertex = |g: [u32; 3], axis: usize| -> u32 {
            let id = *ids.entry(g).or_insert_with(|| {
                let local = [coord(0, g[0]), coord(1, g[1]), coord(2, g[2])];
                let p = add(c1, from_frame(&self.frame, local));
                positions.push([p[0] as f32, p[1] as f32, p[2] as f32]);
                normal_axes.push(0);
                (positions.len() - 1) as u32
            });
            normal_axes[id as usize] |= 1 << axis;
            id
        };

        for cell in (0..27).map(|n| [n % 3, n / 3 % 3, n / 9]) {
            if !inside(cell) {
                continue;
            }
            for axis in 0..3 {
                for positive in [false, true] {
                    let mut nb = cell;
                    nb[axis] += if positive { 1 } else { -1 };
                    if inside(nb) {
                        continue;
                    }
                    // (axis, b, c) cyclic, so e_b x e_c = e_axis.
                    let (b, c) = ((axis + 1) % 3, (axis + 2) % 3);
                    let plane = starts[axis][cell[axis] as usize + usize::from(positive)];
                    let (cb, cc) = (cell[b] as usize, cell[c] as usize);
                    for gb in starts[b][cb]..starts[b][cb + 1] {
                        for gc in starts[c][cc]..starts[c][cc + 1] {
                            let at = |db: u32, dc: u32| {
                                let mut g = [0u32; 3];
                                g[axis] = plane;
                                g[b] = gb + db;
                                g[c] = gc + dc;
                                g
                            };
                            let v00 = vertex(at(0, 0), axis);
                            let v10 = vertex(at(1, 0), axis);
                            let v11 = vertex(at(1, 1), axis);
                            let v01 = vertex(at(0, 1), axis);
                            // Counter-clockwise around +e_axis is
                            // 00 -> 10 -> 11 -> 01; reversed for -e_axis.
                            if positive {
                                triangles.push([v00, v10, v11]);
                                triangles.push([v00, v11, v01]);
                            } else {
                                triangles.push([v00, v11, v10]);
                                triangles.push([v00, v01, v11]);
                            }
                        }
                    }
                }
            }
        }
        // One normal axis: inside a face; two: on a sharp edge; three: a
        // corner (convex or saddle), where three sharp edges meet.
        let kinds = normal_axes
            .iter()
            .map(|m| match m.count_ones() {
                3 => FeatureKind::Corner,
                2 => FeatureKind::Edge,
                _ => FeatureKind::Smooth,
            })
            .collect();
        Mesh {
            positions,
            triangles,
            feature_kind: Some(kinds),
        }
    }
}

/// `x0 e0 + x1 e1 + x2 e2`.
fn from_frame(frame: &[V3; 3], x: V3) -> V3 {
    add(
        add(scale(frame[0], x[0]), scale(frame[1], x[1])),
        scale(frame[2], x[2]),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn instance(seed: u64) -> TwoCubes {
        TwoCubes::new(&mut SplitMix64::stream(seed, 1), [74.5; 3])
    }

    #[test]
    fn frame_is_orthonormal_and_second_centre_is_where_the_spec_puts_it() {
        for seed in 1..=20 {
            let t = instance(seed);
            for i in 0..3 {
                for j in 0..3 {
                    let e = if i == j { 1.0 } else { 0.0 };
                    assert!((dot(t.frame[i], t.frame[j]) - e).abs() < 1e-14);
                }
            }
            let d = sub(t.centres[1], t.centres[0]);
            for (e, x) in t.frame.iter().zip(SECOND_CENTRE_IN_FRAME) {
                assert!((dot(d, *e) - x).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn corners_are_14_convex_and_6_saddles() {
        let t = instance(3);
        let mesh = t.ideal_mesh(0.5);
        let kinds = mesh.feature_kind.as_ref().unwrap();
        let mut convex = 0;
        let mut saddle = 0;
        for (v, k) in kinds.iter().enumerate() {
            if *k != FeatureKind::Corner {
                continue;
            }
            let p = mesh.positions[v].map(f64::from);
            // A convex corner is a corner of one cube.
            let is_cube_corner = t.centres.iter().any(|&c| {
                let d = sub(p, c);
                (0..3).all(|k| (dot(d, t.frame[k]).abs() - ISOVALUE).abs() < 1e-4)
            });
            if is_cube_corner {
                convex += 1;
            } else {
                saddle += 1;
            }
        }
        assert_eq!((convex, saddle), (14, 6));
    }

    #[test]
    fn kinks_and_ties_have_no_gradient() {
        let t = instance(5);
        // At the first centre all three components are 0: |x| has a kink.
        assert_eq!(t.field(t.centres[0]).pair(), (0.0, [0.0; 3]));
        // Away from ties the gradient is a signed frame vector.
        let q = add(t.centres[0], from_frame(&t.frame, [-7.0, 1.0, 2.0]));
        let (f, g) = t.field(q).pair();
        assert!((f - 7.0).abs() < 1e-12);
        assert_eq!(g, scale(t.frame[0], -1.0));
    }
}
