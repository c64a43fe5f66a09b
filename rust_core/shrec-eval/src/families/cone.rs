//! Smooth Tip Cone (SHREC paper section 13.1; `spec/benchmark.md`,
//! "Families"): `f_cone = r cos(alpha) + h sin(alpha)` with alpha = 30
//! degrees, its tip replaced by the sphere `|q - c|` where `h >= 0` and
//! `h > r tan(alpha)`, truncated by `f = max(f_tip, -h)`. Its level set at 10.2
//! has one sharp circle, the base rim, with dihedral angle 90 - alpha = 60
//! degrees: the test set for dihedral angles below 90 degrees.

use super::geom::{add, scale, sub, Branch, V3};
use super::revolve::{revolve_profile, Placement, Profile};
use super::rng::SplitMix64;
use shrec::Mesh;

pub const ISOVALUE: f64 = 10.2;
/// The cone's half-angle alpha in degrees. The fields use only
/// [`SIN_ALPHA`] and [`COS_ALPHA`], written out so that the sampled volume is
/// bit-identical on every platform (no libm `sin`/`cos`).
pub const ALPHA_DEG: f64 = 30.0;
/// sin 30 degrees.
pub const SIN_ALPHA: f64 = 0.5;
/// cos 30 degrees = sqrt(3) / 2, correctly rounded.
pub const COS_ALPHA: f64 = 0.866_025_403_784_438_6;

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cone {
    pub placement: Placement,
}

/// `r cos(alpha) + h sin(alpha)` and its gradient `cos(alpha) e_r +
/// sin(alpha) a`; on the axis `r` is not differentiable (the cone's own
/// apex line), so there is no gradient.
pub(crate) fn cone_branch(r: f64, h: f64, radial: Option<V3>, axis: V3) -> Branch {
    Branch {
        value: r * COS_ALPHA + h * SIN_ALPHA,
        grad: radial.map(|e| add(scale(e, COS_ALPHA), scale(axis, SIN_ALPHA))),
    }
}

impl Cone {
    pub fn new(rng: &mut SplitMix64, grid_centre: V3) -> Self {
        Self {
            placement: Placement::draw(rng, grid_centre, 0.0),
        }
    }

    pub fn field(&self, q: V3) -> Branch {
        let frame = &self.placement.frame;
        let cyl = frame.cylindrical(q);
        // h > r tan(alpha), multiplied by cos(alpha) > 0 to avoid a rounded
        // tangent; the two branches agree in value and gradient on that
        // boundary (the sphere is tangent to the cone), so nothing hinges on
        // the exact side.
        let tip = if cyl.h >= 0.0 && cyl.h * COS_ALPHA > cyl.r * SIN_ALPHA {
            let d = sub(q, frame.centre);
            let rho = super::geom::norm(d);
            Branch {
                value: rho,
                grad: (rho > 0.0).then(|| scale(d, 1.0 / rho)),
            }
        } else {
            cone_branch(cyl.r, cyl.h, cyl.radial, frame.axis)
        };
        tip.max(Branch::new(-cyl.h, scale(frame.axis, -1.0)))
    }

    /// Counter-clockwise from the base centre: the base disc at h = -s out to
    /// the rim r = s (1 + sin a) / cos a (the one sharp joint), the straight
    /// cone side up to its tangent point with the sphere, (s cos a, s sin a),
    /// then the spherical arc of radius s around c up to the pole (0, s).
    pub fn profile() -> Profile {
        let s = ISOVALUE;
        let rim = s * (1.0 + SIN_ALPHA) / COS_ALPHA;
        Profile::start([0.0, -s], false)
            .line_to([rim, -s], true)
            .line_to([s * COS_ALPHA, s * SIN_ALPHA], false)
            .arc_to([0.0, 0.0], [0.0, s], false)
    }

    pub fn bounds(&self) -> (V3, V3) {
        self.placement.bounds(&Self::profile())
    }

    pub fn ideal_mesh(&self, res: f64) -> Mesh {
        revolve_profile(&Self::profile(), &self.placement.frame, res)
    }

    pub fn describe(&self) -> serde_json::Value {
        let mut v = self.placement.describe();
        v["alpha_deg"] = ALPHA_DEG.into();
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn constants_are_the_correctly_rounded_values() {
        assert_eq!(COS_ALPHA, 0.75f64.sqrt());
        assert!((ALPHA_DEG.to_radians().sin() - SIN_ALPHA).abs() < 1e-15);
        assert!((ALPHA_DEG.to_radians().cos() - COS_ALPHA).abs() < 1e-15);
    }

    #[test]
    fn branches_meet_continuously_at_the_tip_boundary() {
        let c = Cone::new(&mut SplitMix64::stream(4, 3), [49.5; 3]);
        let fr = c.placement.frame;
        // Just either side of the ray h = r tan(alpha).
        for t in [3.0, 10.2, 15.0] {
            let below = c.field(fr.point(t * COS_ALPHA, t * SIN_ALPHA - 1e-9, 1.0));
            let above = c.field(fr.point(t * COS_ALPHA, t * SIN_ALPHA + 1e-9, 1.0));
            assert!((below.value - above.value).abs() < 1e-8);
            let (gb, ga) = (below.grad.unwrap(), above.grad.unwrap());
            assert!(super::super::geom::norm(sub(gb, ga)) < 1e-8);
        }
    }
}
