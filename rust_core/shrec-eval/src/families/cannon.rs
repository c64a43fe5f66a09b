//! Cannon (SHREC paper section 13.1; `spec/benchmark.md`, "Families"): a
//! ball of radius D sin(alpha) around b = c - D a, tangent to the cone
//! `f_cone = r cos(alpha) + h sin(alpha)` (apex c, opening towards -a),
//! which is cut by the flat muzzle plane h = -N. Where
//! `cos(angle(q - b, a)) >= sin(alpha)`: `f = max(f_cone, h + N)`; elsewhere
//! `f = |q - b| - D sin(alpha)`. Its level set at 0 has one sharp circle, the
//! muzzle rim, with dihedral angle 90 + alpha = 120 degrees: the test set
//! for dihedral angles above 90 degrees.

use super::cone::{cone_branch, COS_ALPHA, SIN_ALPHA};
use super::geom::{dot, norm, scale, sub, Branch, V3};
use super::revolve::{revolve_profile, Placement, Profile};
use super::rng::SplitMix64;
use shrec::Mesh;

pub const ISOVALUE: f64 = 0.0;
/// Distance from the cone apex c back to the ball centre b.
pub const BALL_DISTANCE: f64 = 38.0;
/// Distance from the apex c back to the muzzle plane.
pub const MUZZLE_DISTANCE: f64 = 12.0;
/// The object spans h in [-57, -12]; the point at its middle, h = -34.5,
/// goes to the grid centre plus the offset.
pub const ANCHOR_H: f64 = -34.5;

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Cannon {
    pub placement: Placement,
}

impl Cannon {
    pub fn new(rng: &mut SplitMix64, grid_centre: V3) -> Self {
        Self {
            placement: Placement::draw(rng, grid_centre, ANCHOR_H),
        }
    }

    fn ball_centre(&self) -> V3 {
        let f = &self.placement.frame;
        sub(f.centre, scale(f.axis, BALL_DISTANCE))
    }

    pub fn field(&self, q: V3) -> Branch {
        let frame = &self.placement.frame;
        let qb = sub(q, self.ball_centre());
        let rho = norm(qb);
        // cos(angle(q - b, a)) >= sin(alpha), multiplied by |q - b| so that
        // q = b (angle undefined) falls on the cone side, where the value is
        // the same and the gradient is missing either way.
        if dot(qb, frame.axis) >= SIN_ALPHA * rho {
            let cyl = frame.cylindrical(q);
            let cone = cone_branch(cyl.r, cyl.h, cyl.radial, frame.axis);
            cone.max(Branch::new(cyl.h + MUZZLE_DISTANCE, frame.axis))
        } else {
            Branch::new(rho - BALL_DISTANCE * SIN_ALPHA, scale(qb, 1.0 / rho))
        }
    }

    /// Counter-clockwise from the far pole of the ball (0, -D - D sin a):
    /// the ball arc around (0, -D) up to its tangent point with the cone,
    /// (D sin a cos a, -D + D sin^2 a), the cone side up to the muzzle rim
    /// (N tan a, -N) (the one sharp joint), then the muzzle disc to the axis.
    pub fn profile() -> Profile {
        let (d, n) = (BALL_DISTANCE, MUZZLE_DISTANCE);
        let radius = d * SIN_ALPHA;
        Profile::start([0.0, -d - radius], false)
            .arc_to(
                [0.0, -d],
                [radius * COS_ALPHA, -d + radius * SIN_ALPHA],
                false,
            )
            .line_to([n * SIN_ALPHA / COS_ALPHA, -n], true)
            .line_to([0.0, -n], false)
    }

    pub fn bounds(&self) -> (V3, V3) {
        self.placement.bounds(&Self::profile())
    }

    pub fn ideal_mesh(&self, res: f64) -> Mesh {
        revolve_profile(&Self::profile(), &self.placement.frame, res)
    }

    pub fn describe(&self) -> serde_json::Value {
        let mut v = self.placement.describe();
        v["alpha_deg"] = super::cone::ALPHA_DEG.into();
        v["ball_centre"] = serde_json::json!(self.ball_centre());
        v["ball_radius"] = (BALL_DISTANCE * SIN_ALPHA).into();
        v["ball_distance"] = BALL_DISTANCE.into();
        v["muzzle_distance"] = MUZZLE_DISTANCE.into();
        v["anchor_h"] = ANCHOR_H.into();
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn object_spans_muzzle_to_far_side_of_the_ball() {
        let c = Cannon::new(&mut SplitMix64::stream(2, 4), [49.5; 3]);
        let fr = c.placement.frame;
        // Far pole of the ball and centre of the muzzle are on the level set.
        assert!(c.field(fr.point(0.0, -57.0, 0.0)).value.abs() < 1e-12);
        assert!(c.field(fr.point(0.0, -12.0, 0.0)).value.abs() < 1e-12);
        // The anchor is at the grid centre plus the offset.
        let anchor = fr.point(0.0, ANCHOR_H, 0.0);
        for (a, o) in anchor.iter().zip(c.placement.offset) {
            assert!((a - 49.5 - o).abs() < 1e-12);
        }
    }
}
