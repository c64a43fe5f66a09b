//! The large-angle triangle test (MergeSharp's rule, kept by section 7).
//!
//! A candidate cube c is rejected when its location forms, with the locations
//! of two already selected cubes s1 and s2, a triangle with an angle of at
//! least `max_triangle_angle_deg` (140 degrees) at any of its three corners.
//! Only triangles the merged mesh could contain are considered (algorithm
//! notes): the three cubes' 3x3x3 regions overlap pairwise (cube distance
//! <= 2 for every pair) and the three cubes are connected to each other
//! pairwise. Two cubes at cube distance <= 2 are *connected* when some active
//! cube lies in the overlap of their 3x3x3 regions, i.e. some active cube
//! shares a vertex with (or is) both of them: the isosurface then passes
//! between them locally. (The reference implementation asks for an active
//! grid edge in the overlap region, which amounts to the same.) Angles are
//! measured with the locations in world coordinates (section 10.1). A
//! triangle with two coincident corners counts as large-angled (it is
//! degenerate, as a collinear one is).

use super::state::{cube_distance, Coords, Engine, Picked};
use crate::vec3::{dot, sub};

/// Cube distance below which two 3x3x3 regions overlap.
pub(crate) const REGION_OVERLAP_REACH: i64 = 2;

/// True when cubes `a` and `b` (cube distance <= 2) are connected: some active
/// cube lies in the overlap of their 3x3x3 regions.
pub(crate) fn connected(e: &Engine<'_>, a: Coords, b: Coords) -> bool {
    let lo = [0, 1, 2].map(|t| a[t].max(b[t]) - 1);
    let hi = [0, 1, 2].map(|t| a[t].min(b[t]) + 1);
    for z in lo[2]..=hi[2] {
        for y in lo[1]..=hi[1] {
            for x in lo[0]..=hi[0] {
                if e.active_at([x, y, z]).is_some() {
                    return true;
                }
            }
        }
    }
    false
}

/// True when the triangle `p` has an angle whose cosine is <= `cos_max`
/// (an angle >= the limit), or two coincident corners.
pub(crate) fn has_large_angle(p: [[f64; 3]; 3], cos_max: f64) -> bool {
    for i in 0..3 {
        let u = sub(p[(i + 1) % 3], p[i]);
        let v = sub(p[(i + 2) % 3], p[i]);
        let (uu, vv) = (dot(u, u), dot(v, v));
        if uu == 0.0 || vv == 0.0 {
            return true;
        }
        if dot(u, v) <= cos_max * (uu * vv).sqrt() {
            return true;
        }
    }
    false
}

/// True when selecting the cube at `at`, whose vertex would sit at unit-grid
/// location `loc`, creates a large-angle triangle with two selected cubes.
pub(crate) fn creates_large_angle_triangle(
    e: &Engine<'_>,
    at: Coords,
    loc: [f64; 3],
    cos_max: f64,
) -> bool {
    let near: Vec<Picked> = e
        .selected_near(at, REGION_OVERLAP_REACH)
        .into_iter()
        .filter(|s| connected(e, at, s.at))
        .collect();
    if near.len() < 2 {
        return false;
    }
    let world = |a: u32| e.grid.grid_to_world(e.isov[a as usize].location);
    let p0 = e.grid.grid_to_world(loc);
    for (i, s1) in near.iter().enumerate() {
        for s2 in &near[i + 1..] {
            if cube_distance(s1.at, s2.at) <= REGION_OVERLAP_REACH
                && connected(e, s1.at, s2.at)
                && has_large_angle([p0, world(s1.index), world(s2.index)], cos_max)
            {
                return true;
            }
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn triangle_with_angle(deg: f64) -> [[f64; 3]; 3] {
        let r = deg.to_radians();
        [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [r.cos() * 0.7, r.sin() * 0.7, 0.0],
        ]
    }

    #[test]
    fn angle_limit_is_inclusive_at_140_degrees() {
        let c = 140f64.to_radians().cos();
        assert!(!has_large_angle(triangle_with_angle(139.9), c));
        assert!(has_large_angle(triangle_with_angle(140.1), c));
        assert!(has_large_angle(triangle_with_angle(179.0), c));
        assert!(!has_large_angle(triangle_with_angle(60.0), c));
        // The large angle may sit at any corner.
        let t = triangle_with_angle(150.0);
        assert!(has_large_angle([t[1], t[2], t[0]], c));
        assert!(has_large_angle([t[2], t[0], t[1]], c));
        // Degenerate: coincident corners.
        assert!(has_large_angle([[0.0; 3], [0.0; 3], [1.0, 0.0, 0.0]], c));
    }
}
