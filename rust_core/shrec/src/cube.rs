//! Topology of one grid cube: corners, edges and facets.
//!
//! Corner numbering is a bit pattern 0bzyx: bit 0 is x, bit 1 is y, bit 2 is z.
//!
//! ```text
//!        6 ---------- 7          edges along x: 0 (0-1), 1 (2-3), 2 (4-5), 3 (6-7)
//!       /|           /|          edges along y: 4 (0-2), 5 (1-3), 6 (4-6), 7 (5-7)
//!      4 ---------- 5 |          edges along z: 8 (0-4), 9 (1-5), 10 (2-6), 11 (3-7)
//!      | |          | |
//!      | 2 ---------|-3          z  y
//!      |/           |/           | /
//!      0 ---------- 1            |/___ x
//! ```
//!
//! An edge along axis `a` is numbered `4 a + u + 2 v`, where u and v are the
//! corner bits of the two other axes taken in increasing axis order. Facet
//! `2 a + s` is the facet at coordinate s (0 or 1) along axis a.

/// Offset of a corner from the cube's lowest corner.
#[inline]
pub const fn corner_offset(c: usize) -> [usize; 3] {
    [c & 1, (c >> 1) & 1, (c >> 2) & 1]
}

/// The two axes other than `a`, in increasing order.
#[inline]
pub const fn other_axes(a: usize) -> (usize, usize) {
    match a {
        0 => (1, 2),
        1 => (0, 2),
        _ => (0, 1),
    }
}

/// Edge id from its axis and the bits of its lower corner along the other two axes.
#[inline]
pub const fn edge_id(axis: usize, corner: usize) -> usize {
    let (u, v) = other_axes(axis);
    4 * axis + ((corner >> u) & 1) + 2 * ((corner >> v) & 1)
}

/// Axis of an edge.
#[inline]
pub const fn edge_axis(e: usize) -> usize {
    e / 4
}

/// The two corners of an edge, lower first.
#[inline]
pub const fn edge_corners(e: usize) -> (usize, usize) {
    let a = e / 4;
    let (u, v) = other_axes(a);
    let lo = ((e & 1) << u) | (((e >> 1) & 1) << v);
    (lo, lo | (1 << a))
}

/// The four corners of facet `f`, in counter-clockwise order seen from
/// outside the cube (against the facet's outward normal).
pub const fn facet_corners(f: usize) -> [usize; 4] {
    let a = f / 2;
    let s = f & 1;
    // The cyclic axis order (a, b, c) is right-handed, so walking
    // (0,0) -> (1,0) -> (1,1) -> (0,1) in (b, c) turns counter-clockwise about +a.
    let b = (a + 1) % 3;
    let c = (a + 2) % 3;
    let base = s << a;
    let ccw_about_plus_a = [
        base,
        base | (1 << b),
        base | (1 << b) | (1 << c),
        base | (1 << c),
    ];
    if s == 1 {
        ccw_about_plus_a
    } else {
        // Seen from outside the low facet we look along +a: reverse the turn.
        [
            ccw_about_plus_a[0],
            ccw_about_plus_a[3],
            ccw_about_plus_a[2],
            ccw_about_plus_a[1],
        ]
    }
}

/// The edge joining two corners that differ in exactly one bit.
#[inline]
pub const fn edge_between(c0: usize, c1: usize) -> usize {
    let d = c0 ^ c1;
    let axis = if d == 1 {
        0
    } else if d == 2 {
        1
    } else {
        2
    };
    let lo = if c0 < c1 { c0 } else { c1 };
    edge_id(axis, lo)
}

/// True when the facet's corners alternate in sign (two diagonally opposite
/// corners positive, the other two negative): the ambiguous facets of section 8.2.
#[inline]
pub fn facet_is_ambiguous(config: u8, f: usize) -> bool {
    let c = facet_corners(f);
    let s = |i: usize| (config >> c[i]) & 1;
    s(0) == s(2) && s(1) == s(3) && s(0) != s(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges_are_consistent() {
        for e in 0..12 {
            let (a, b) = edge_corners(e);
            assert_eq!(a ^ b, 1 << edge_axis(e));
            assert!(a < b);
            assert_eq!(edge_id(edge_axis(e), a), e);
            assert_eq!(edge_between(b, a), e);
        }
        assert_eq!(edge_corners(3), (6, 7));
        assert_eq!(edge_corners(5), (1, 3));
        assert_eq!(edge_corners(10), (2, 6));
    }

    #[test]
    fn facets_turn_counter_clockwise_from_outside() {
        for f in 0..6 {
            let c = facet_corners(f);
            let p = |i: usize| {
                let o = corner_offset(c[i]);
                [o[0] as f64, o[1] as f64, o[2] as f64]
            };
            let (p0, p1, p2) = (p(0), p(1), p(2));
            let u = [p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]];
            let v = [p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]];
            let n = [
                u[1] * v[2] - u[2] * v[1],
                u[2] * v[0] - u[0] * v[2],
                u[0] * v[1] - u[1] * v[0],
            ];
            let a = f / 2;
            let outward = if f & 1 == 1 { 1.0 } else { -1.0 };
            assert_eq!(n[a], outward, "facet {f}");
            for w in 0..4 {
                assert_eq!((c[w] ^ c[(w + 1) % 4]).count_ones(), 1);
            }
        }
    }
}
