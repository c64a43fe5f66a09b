//! The few 3-vector operations the geometric tests share, on plain arrays
//! (the stages store points as `[f64; 3]`); public for the crates built on
//! the core, such as the remesher.

pub type V3 = [f64; 3];

#[inline]
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

/// Area-weighted normal (b - a) x (c - a) of triangle (a, b, c).
#[inline]
pub fn triangle_normal(a: V3, b: V3, c: V3) -> V3 {
    cross(sub(b, a), sub(c, a))
}

/// Euclidean distance from `q` to the line through `p` with unit direction `dir`.
pub(crate) fn distance_to_line(q: V3, p: V3, dir: V3) -> f64 {
    let v = sub(q, p);
    let t = dot(v, dir);
    let w = sub(v, [t * dir[0], t * dir[1], t * dir[2]]);
    dot(w, w).sqrt()
}
