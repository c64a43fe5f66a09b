//! f64 vector helpers shared by the families and the metrics.

/// A point or vector in f64.
pub type V3 = [f64; 3];

#[inline]
pub(crate) fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline]
pub(crate) fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline]
pub(crate) fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

#[inline]
pub(crate) fn neg(a: V3) -> V3 {
    [-a[0], -a[1], -a[2]]
}

/// The dot product. The normal-box bound of the metrics' BVH relies on this
/// exact evaluation order (a0*b0 + a1*b1 + a2*b2): rounding is monotone, so a
/// bound computed in the same order is never below a computed dot product.
#[inline]
pub(crate) fn dot(a: V3, b: V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

#[inline]
pub(crate) fn cross(a: V3, b: V3) -> V3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

#[inline]
pub(crate) fn norm2(a: V3) -> f64 {
    dot(a, a)
}

#[inline]
pub(crate) fn norm(a: V3) -> f64 {
    norm2(a).sqrt()
}

/// `a / |a|`; callers guarantee `a != 0`.
#[inline]
pub(crate) fn normalize(a: V3) -> V3 {
    scale(a, 1.0 / norm(a))
}
