//! Small closed meshes, and a random number source, for the tests of the
//! mesh repairs and their geometric tests.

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

/// A unit cube whose faces are `n` x `n` grids, each square split along a
/// diagonal chosen by `pick` (called once per square); vertices shared
/// between faces. Corners are corner vertices, the other vertices on cube
/// edges edge vertices, the rest smooth.
pub fn grid_cube(
    n: u32,
    mut pick: impl FnMut() -> bool,
) -> (Vec<V>, Vec<FeatureKind>, Vec<[u32; 3]>) {
    use rustc_hash::FxHashMap as HashMap;
    let mut ids: HashMap<[u32; 3], u32> = HashMap::default();
    let mut pos = Vec::new();
    let mut kinds = Vec::new();
    let mut id = |c: [u32; 3], pos: &mut Vec<V>, kinds: &mut Vec<FeatureKind>| {
        *ids.entry(c).or_insert_with(|| {
            pos.push(c.map(|x| x as f64 / n as f64));
            let on_side = c.iter().filter(|&&x| x == 0 || x == n).count();
            kinds.push(match on_side {
                3 => FeatureKind::Corner,
                2 => FeatureKind::Edge,
                _ => FeatureKind::Smooth,
            });
            pos.len() as u32 - 1
        })
    };
    let mut tris = Vec::new();
    for axis in 0..3 {
        for side in [0, n] {
            let (u, w) = ((axis + 1) % 3, (axis + 2) % 3);
            for i in 0..n {
                for j in 0..n {
                    let corner = |di: u32, dj: u32| {
                        let mut c = [0; 3];
                        c[axis] = side;
                        c[u] = i + di;
                        c[w] = j + dj;
                        c
                    };
                    let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)]
                        .map(|c| id(c, &mut pos, &mut kinds));
                    let pair = if pick() {
                        [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
                    } else {
                        [[q[0], q[1], q[3]], [q[1], q[2], q[3]]]
                    };
                    for mut t in pair {
                        let nrm = cross(
                            sub(pos[t[1] as usize], pos[t[0] as usize]),
                            sub(pos[t[2] as usize], pos[t[0] as usize]),
                        );
                        let out = if side == 0 { -1.0 } else { 1.0 };
                        if nrm[axis] * out < 0.0 {
                            t.swap(1, 2);
                        }
                        tris.push(t);
                    }
                }
            }
        }
    }
    (pos, kinds, tris)
}

/// True when every directed edge is held by one triangle and its reverse
/// by another (closed, manifold at edges, consistently oriented), and no
/// triangle repeats a vertex.
pub fn closed_and_oriented(tris: &[[u32; 3]]) -> bool {
    use rustc_hash::FxHashMap as HashMap;
    let mut directed: HashMap<(u32, u32), u32> = HashMap::default();
    for t in tris {
        if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
            return false;
        }
        for k in 0..3 {
            *directed.entry((t[k], t[(k + 1) % 3])).or_default() += 1;
        }
    }
    directed
        .iter()
        .all(|(&(a, b), &n)| n == 1 && directed.get(&(b, a)) == Some(&1))
}

/// Uniform numbers in [0, 1) from a xorshift64 generator started at `seed`
/// (non-zero): deterministic test inputs without a dependency.
pub fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64
    }
}
