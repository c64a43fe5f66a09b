//! Small closed meshes for the tests of the mesh repairs.

use crate::mesh::FeatureKind;
use crate::vec3::{cross, dot, sub, V3 as V};

/// A unit cube, each face split into four triangles around a smooth
/// centre vertex; the eight corners are corner vertices, so the sharp
/// graph is the twelve cube edges and every vertex is in place.
pub fn cube() -> (Vec<V>, Vec<FeatureKind>, Vec<[u32; 3]>) {
    let mut pos: Vec<V> = (0..8)
        .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
        .collect();
    let mut kinds = vec![FeatureKind::Corner; 8];
    let mut tris = Vec::new();
    for axis in 0..3 {
        for side in 0..2 {
            let mut centre = [0.5; 3];
            centre[axis] = side as f64;
            let mut n = [0.0f64; 3];
            n[axis] = if side == 1 { 1.0 } else { -1.0 };
            let u = [n[1].abs() + n[2].abs(), n[0].abs(), 0.0];
            let w = cross(n, u);
            let mut corners: Vec<u32> = (0..8u32)
                .filter(|&i| pos[i as usize][axis] == side as f64)
                .collect();
            let angle = |i: &u32| {
                let d = sub(pos[*i as usize], centre);
                dot(d, w).atan2(dot(d, u))
            };
            corners.sort_by(|a, b| angle(a).total_cmp(&angle(b)));
            let c = pos.len() as u32;
            pos.push(centre);
            kinds.push(FeatureKind::Smooth);
            for k in 0..4 {
                tris.push([c, corners[k], corners[(k + 1) % 4]]);
            }
        }
    }
    (pos, kinds, tris)
}

/// The triangles as a sorted set, each rotated to start at its smallest id.
pub fn canonical(tris: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut out: Vec<[u32; 3]> = tris
        .iter()
        .map(|t| {
            let k = (0..3).min_by_key(|&k| t[k]).unwrap();
            [t[k], t[(k + 1) % 3], t[(k + 2) % 3]]
        })
        .collect();
    out.sort_unstable();
    out
}

/// The triangles holding the directed edges a -> b and b -> a, and their
/// third vertices.
pub fn edge_triangles(tris: &[[u32; 3]], a: u32, b: u32) -> (usize, usize, u32, u32) {
    let holds = |t: &[u32; 3], x: u32, y: u32| (0..3).any(|k| t[k] == x && t[(k + 1) % 3] == y);
    let t1 = tris.iter().position(|t| holds(t, a, b)).unwrap();
    let t2 = tris.iter().position(|t| holds(t, b, a)).unwrap();
    let apex = |t: [u32; 3]| t.into_iter().find(|&v| v != a && v != b).unwrap();
    (t1, t2, apex(tris[t1]), apex(tris[t2]))
}
