//! Small meshes made in the tests themselves.

use shrec::Mesh;

/// Rotation by `angle` radians about the unit axis `u`.
pub fn rotate(p: [f64; 3], u: [f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    let d = u[0] * p[0] + u[1] * p[1] + u[2] * p[2];
    let x = [
        u[1] * p[2] - u[2] * p[1],
        u[2] * p[0] - u[0] * p[2],
        u[0] * p[1] - u[1] * p[0],
    ];
    [0, 1, 2].map(|k| p[k] * c + x[k] * s + u[k] * d * (1.0 - c))
}

/// A box of half-sides `half`, turned about a skew axis so that none of
/// its faces is aligned with the grid, triangles counter-clockwise outside.
pub fn turned_box(half: [f64; 3]) -> Mesh {
    let n = 1.0f64 / 3f64.sqrt();
    turned_box_about(half, [n, 2.0 * n / 5f64.sqrt(), n / 5f64.sqrt()], 0.7)
}

/// A box of half-sides `half` turned by `angle` radians about `axis`.
pub fn turned_box_about(half: [f64; 3], axis: [f64; 3], angle: f64) -> Mesh {
    let len = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let axis = axis.map(|x| x / len);
    let mut positions = Vec::new();
    for k in 0..8 {
        let p = [0, 1, 2].map(|a| if k >> a & 1 == 1 { half[a] } else { -half[a] });
        positions.push(rotate(p, axis, angle).map(|x| x as f32));
    }
    // Corner k has bit a set when it is on the + side of axis a.
    let quads = [
        [0, 2, 3, 1], // -z
        [4, 5, 7, 6], // +z
        [0, 1, 5, 4], // -y
        [2, 6, 7, 3], // +y
        [0, 4, 6, 2], // -x
        [1, 3, 7, 5], // +x
    ];
    let triangles = quads
        .iter()
        .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
        .collect();
    Mesh {
        positions,
        triangles,
        feature_kind: None,
    }
}
