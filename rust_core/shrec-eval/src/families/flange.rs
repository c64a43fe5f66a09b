//! Flange (SHREC paper section 13.1; `spec/benchmark.md`, "Families"): the
//! union of two thickened annuli,
//! `f = min( max(|r - R| - W, |h|), max(|r - R|, |h| - H) )`.
//! Its level set at 10.1 is a torus-like solid whose cross-section is a
//! "plus": 12 sharp circles (convex and concave, dihedral 90 degrees) and no
//! corners, the test set for 1-dimensional features.

use super::geom::{Branch, V3};
use super::revolve::{revolve_profile, Placement, Profile};
use super::rng::SplitMix64;
use shrec::Mesh;

pub const ISOVALUE: f64 = 10.1;
/// Radius of the annuli's middle circle.
pub const RADIUS: f64 = 60.0;
/// Extra half-width of the wide annulus.
pub const WIDTH: f64 = 10.0;
/// Extra half-height of the tall annulus.
pub const HEIGHT: f64 = 10.0;

#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Flange {
    pub placement: Placement,
}

impl Flange {
    pub fn new(rng: &mut SplitMix64, grid_centre: V3) -> Self {
        Self {
            placement: Placement::draw(rng, grid_centre, 0.0),
        }
    }

    pub fn field(&self, q: V3) -> Branch {
        let frame = &self.placement.frame;
        let cyl = frame.cylindrical(q);
        // d(r - R)/dq is the radial unit vector, undefined on the axis.
        let ring = Branch {
            value: cyl.r - RADIUS,
            grad: cyl.radial,
        }
        .abs();
        let height = Branch::new(cyl.h, frame.axis).abs();
        let wide = ring.plus(-WIDTH).max(height);
        let tall = ring.max(height.plus(-HEIGHT));
        wide.min(tall)
    }

    /// The "plus" cross-section, counter-clockwise: the wide annulus
    /// r in [R - W - s, R + W + s], |h| <= s, joined with the tall annulus
    /// r in [R - s, R + s], |h| <= H + s, with s the isovalue. All 12 joints
    /// are sharp.
    pub fn profile() -> Profile {
        let s = ISOVALUE;
        let (r0, r1, r2, r3) = (
            RADIUS - WIDTH - s,
            RADIUS - s,
            RADIUS + s,
            RADIUS + WIDTH + s,
        );
        let (h1, h2) = (s, HEIGHT + s);
        Profile::start([r0, -h1], true)
            .line_to([r1, -h1], true)
            .line_to([r1, -h2], true)
            .line_to([r2, -h2], true)
            .line_to([r2, -h1], true)
            .line_to([r3, -h1], true)
            .line_to([r3, h1], true)
            .line_to([r2, h1], true)
            .line_to([r2, h2], true)
            .line_to([r1, h2], true)
            .line_to([r1, h1], true)
            .line_to([r0, h1], true)
            .close()
    }

    pub fn bounds(&self) -> (V3, V3) {
        self.placement.bounds(&Self::profile())
    }

    pub fn ideal_mesh(&self, res: f64) -> Mesh {
        revolve_profile(&Self::profile(), &self.placement.frame, res)
    }

    pub fn describe(&self) -> serde_json::Value {
        let mut v = self.placement.describe();
        v["radius"] = RADIUS.into();
        v["width"] = WIDTH.into();
        v["height"] = HEIGHT.into();
        v
    }
}

#[cfg(test)]
mod tests {
    use super::super::geom::{norm, scale, sub};
    use super::*;

    #[test]
    fn gradients_of_the_four_walls() {
        let f = Flange::new(&mut SplitMix64::stream(1, 2), [99.5; 3]);
        let fr = f.placement.frame;
        let at = |r: f64, h: f64| fr.point(r, h, 0.3);
        let out = fr.cylindrical(at(1.0, 0.0)).radial.unwrap();
        let close = |a: V3, b: V3| norm(sub(a, b)) < 1e-12;
        // Outer and inner wall of the wide annulus, top and bottom of the tall one.
        let (v, g) = f.field(at(RADIUS + WIDTH + ISOVALUE, 2.0)).pair();
        assert!((v - ISOVALUE).abs() < 1e-9 && close(g, out));
        let (v, g) = f.field(at(RADIUS - WIDTH - ISOVALUE, 2.0)).pair();
        assert!((v - ISOVALUE).abs() < 1e-9 && close(g, scale(out, -1.0)));
        let (v, g) = f.field(at(RADIUS + 1.0, HEIGHT + ISOVALUE)).pair();
        assert!((v - ISOVALUE).abs() < 1e-9 && close(g, fr.axis));
        let (v, g) = f.field(at(RADIUS + 1.0, -(HEIGHT + ISOVALUE))).pair();
        assert!((v - ISOVALUE).abs() < 1e-9 && close(g, scale(fr.axis, -1.0)));
        // On the axis the radial direction is undefined: no gradient.
        assert_eq!(f.field(fr.centre).pair().1, [0.0; 3]);
    }
}
