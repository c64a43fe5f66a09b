//! Small vector helpers and the branch algebra of the min/max fields.
//!
//! Every family field (SHREC paper section 13.1) is a composition of min, max
//! and absolute values of smooth functions. [`Branch`] carries a value and the
//! gradient of the branch that produced it; combining two branches keeps the
//! gradient of the winner, and an exact tie drops it, because at a tie the
//! field has no gradient (the reference data stores a zero vector there;
//! `spec/benchmark.md`, "Families").

pub(crate) use crate::vec3::{add, cross, dot, norm, normalize, scale, sub, V3};

pub(crate) fn to_f64(v: [i32; 3]) -> V3 {
    [f64::from(v[0]), f64::from(v[1]), f64::from(v[2])]
}

/// A value with the gradient of the branch it came from (`None`: the field is
/// not differentiable there, a tie or a kink).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Branch {
    pub value: f64,
    pub grad: Option<V3>,
}

impl Branch {
    pub fn new(value: f64, grad: V3) -> Self {
        Self {
            value,
            grad: Some(grad),
        }
    }

    /// The larger branch; an exact tie has no gradient.
    #[inline]
    pub fn max(self, other: Self) -> Self {
        if self.value > other.value {
            self
        } else if other.value > self.value {
            other
        } else {
            Self {
                value: self.value,
                grad: None,
            }
        }
    }

    /// The smaller branch; an exact tie has no gradient.
    #[inline]
    pub fn min(self, other: Self) -> Self {
        if self.value < other.value {
            self
        } else if other.value < self.value {
            other
        } else {
            Self {
                value: self.value,
                grad: None,
            }
        }
    }

    /// `|x| = max(x, -x)`: at 0 the two branches tie, so no gradient.
    #[inline]
    pub fn abs(self) -> Self {
        if self.value > 0.0 {
            self
        } else if self.value < 0.0 {
            Self {
                value: -self.value,
                grad: self.grad.map(|g| scale(g, -1.0)),
            }
        } else {
            Self {
                value: 0.0,
                grad: None,
            }
        }
    }

    #[inline]
    pub fn plus(self, c: f64) -> Self {
        Self {
            value: self.value + c,
            grad: self.grad,
        }
    }

    /// The public form: a missing gradient is the zero vector.
    #[inline]
    pub fn pair(self) -> (f64, V3) {
        (self.value, self.grad.unwrap_or([0.0; 3]))
    }
}

/// An orthonormal frame around a directed axis line: centre `c`, unit axis
/// `a`, and `u`, `v` with `(u, v, a)` right-handed. `h(q) = (q - c) . a` and
/// `r(q)` = distance to the axis line, as in `spec/benchmark.md`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AxisFrame {
    pub centre: V3,
    pub axis: V3,
    pub u: V3,
    pub v: V3,
}

/// Cylindrical coordinates of a point in an [`AxisFrame`].
#[derive(Debug, Clone, Copy)]
pub(crate) struct Cylindrical {
    /// Distance to the axis line.
    pub r: f64,
    /// Signed axial coordinate.
    pub h: f64,
    /// Unit radial direction, `None` on the axis (where it is undefined).
    pub radial: Option<V3>,
}

impl AxisFrame {
    /// The frame of a unit axis. `u` is the world axis least aligned with
    /// `axis` made orthogonal to it: a fixed rule, so the ideal mesh is
    /// reproducible (the field does not depend on `u` and `v`).
    pub fn new(centre: V3, axis: V3) -> Self {
        let mut k = 0;
        for i in 1..3 {
            if axis[i].abs() < axis[k].abs() {
                k = i;
            }
        }
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let u = normalize(sub(e, scale(axis, dot(e, axis))));
        let v = cross(axis, u);
        Self { centre, axis, u, v }
    }

    #[inline]
    pub fn cylindrical(&self, q: V3) -> Cylindrical {
        let d = sub(q, self.centre);
        let h = dot(d, self.axis);
        // The radial part directly (not sqrt(|d|^2 - h^2)): accurate near the axis.
        let w = sub(d, scale(self.axis, h));
        let r = norm(w);
        Cylindrical {
            r,
            h,
            radial: (r > 0.0).then(|| scale(w, 1.0 / r)),
        }
    }

    /// World point at radius `r`, height `h` and angle `theta` (from `u`
    /// towards `v`).
    #[inline]
    pub fn point(&self, r: f64, h: f64, theta: f64) -> V3 {
        let (s, c) = theta.sin_cos();
        let radial = add(scale(self.u, c), scale(self.v, s));
        add(self.centre, add(scale(radial, r), scale(self.axis, h)))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn branches_keep_the_winner_and_drop_ties() {
        let a = Branch::new(1.0, [1.0, 0.0, 0.0]);
        let b = Branch::new(2.0, [0.0, 1.0, 0.0]);
        assert_eq!(a.max(b), b);
        assert_eq!(a.min(b), a);
        assert_eq!(a.max(a).grad, None);
        assert_eq!(
            Branch::new(-3.0, [0.0, 0.0, 1.0]).abs(),
            Branch::new(3.0, [-0.0, -0.0, -1.0])
        );
        assert_eq!(Branch::new(0.0, [1.0; 3]).abs().grad, None);
        assert_eq!(a.max(a).pair(), (1.0, [0.0; 3]));
    }

    #[test]
    fn axis_frames_are_orthonormal_and_right_handed() {
        for axis in [
            [1.0, 0.0, 0.0],
            normalize([3.0, -2.0, 5.0]),
            normalize([0.0, 0.0, -1.0]),
        ] {
            let f = AxisFrame::new([1.0, 2.0, 3.0], axis);
            assert!((dot(f.u, f.u) - 1.0).abs() < 1e-15);
            assert!(dot(f.u, f.axis).abs() < 1e-15);
            assert!(norm(sub(cross(f.u, f.v), f.axis)) < 1e-15);
            let p = f.point(2.0, -1.5, 0.7);
            let c = f.cylindrical(p);
            assert!((c.r - 2.0).abs() < 1e-12 && (c.h + 1.5).abs() < 1e-12);
        }
    }
}
