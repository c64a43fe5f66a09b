//! Parameters of the selection of 0D and 1D feature cubes (section 7).

use serde::{Deserialize, Serialize};

/// The paper's large-angle triangle limit: a cube is not selected when its
/// location forms a triangle with an angle of this many degrees or more with
/// two already selected cubes (sections 7 and 11).
pub const MAX_TRIANGLE_ANGLE_DEG: f64 = 140.0;

/// The limits on the L-infinity distance from a cube's centre to its location
/// (in cube units) of the successive selection passes (algorithm notes,
/// "Selection"). The last entry means "no limit".
pub const DISTANCE_PASSES: [f64; 5] = [0.51, 0.6, 0.7, 0.8, f64::INFINITY];

/// A cube whose location is at L-infinity distance this much or more from
/// the cube's centre (in cube units) is never selected (algorithm notes).
pub const NEVER_BEYOND: f64 = 1.5;

/// 1D feature cubes "near" a selected 0D feature cube are those in the
/// `CORNER_REGION`^3 subgrid centred on it (section 7: 7x7x7).
pub const CORNER_REGION: usize = 7;

/// The subgrid of a selected 0D feature cube in which the neighbourhood rule
/// of section 7 looks for other 1D feature cubes (5x5x5).
pub const CORNER_RULE_REGION: usize = 5;

/// [`SelectParams::long_chord_turn_deg`]: two selected 1D cubes three or
/// more cubes apart along a coarse axis whose feature directions differ by
/// more than this many degrees are avoided like the paper's (3, 2, *)
/// configurations (see `select::config::is_long_curved_chord`). Full suite,
/// exact gradients, side by side: anisotropic Cannon from 14 to 15 of 15
/// volumes without degree errors (seed 9's muzzle rim chords of 70 degrees,
/// 4 degree errors, are split); the angle distance of six anisotropic volumes
/// moves (Cannon seeds 2, 5: 16.1 -> 23.8, 13.6 -> 21.3; 9, 15: 26.8 -> 19.0,
/// 20.1 -> 18.0; Cone 6, 11: 13.8 -> 16.1, 17.4 -> 18.6), every other volume
/// is unchanged. Avoiding every three-cube gap along a coarse axis instead
/// turned over triangles on some 25 anisotropic Flange volumes.
pub const LONG_CHORD_TURN_DEG: f64 = 40.0;

/// Parameters of [`crate::select::select_feature_cubes`] and
/// [`crate::select::select_mergesharp`]. `Default` gives the paper's values.
///
/// In serialized form an infinite entry of `distance_passes` is written as
/// `null` (JSON has no infinity) and `null` reads back as "no limit".
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SelectParams {
    /// Reject a cube whose location makes a triangle with an angle of at
    /// least this many degrees (measured in world coordinates) with two
    /// selected cubes. Default [`MAX_TRIANGLE_ANGLE_DEG`].
    pub max_triangle_angle_deg: f64,
    /// Limits on the L-infinity distance from the cube centre to the location
    /// of the successive passes; each pass runs the whole selection order.
    /// Default [`DISTANCE_PASSES`].
    #[serde(with = "limits_serde")]
    pub distance_passes: Vec<f64>,
    /// Never select a cube whose location is at L-infinity distance
    /// `>= never_beyond` from the cube centre. Default [`NEVER_BEYOND`].
    pub never_beyond: f64,
    /// Side of the subgrid around a selected 0D feature cube whose 1D feature
    /// cubes are selected right after the 0D cubes. Default [`CORNER_REGION`].
    pub corner_region: usize,
    /// Side of the subgrid of the 0D feature cube in which the neighbourhood
    /// rule looks for other 1D feature cubes. Default [`CORNER_RULE_REGION`].
    pub corner_rule_region: usize,
    /// Run the last pass of section 7 that selects remaining uncovered 1D
    /// feature cubes without the configuration restrictions. Default true;
    /// turning it off shows what the restricted passes alone select.
    pub final_unrestricted_pass: bool,
    /// Outside the last pass, do not select a 1D cube three or more cubes
    /// along a coarse axis (spacing at least twice the finest) from a
    /// selected 1D cube, with no selected cube between, when their feature
    /// directions differ by more than this many degrees and no 0D location
    /// lies within 5 cubes. Not finite or not positive turns it off; it
    /// never applies on isotropic grids. Default [`LONG_CHORD_TURN_DEG`].
    pub long_chord_turn_deg: f64,
}

impl Default for SelectParams {
    fn default() -> Self {
        Self {
            max_triangle_angle_deg: MAX_TRIANGLE_ANGLE_DEG,
            distance_passes: DISTANCE_PASSES.to_vec(),
            never_beyond: NEVER_BEYOND,
            corner_region: CORNER_REGION,
            corner_rule_region: CORNER_RULE_REGION,
            final_unrestricted_pass: true,
            long_chord_turn_deg: LONG_CHORD_TURN_DEG,
        }
    }
}

impl SelectParams {
    /// Cube-distance radius of the `corner_region` subgrid (3 for 7x7x7).
    pub(crate) fn corner_radius(&self) -> i64 {
        (self.corner_region.saturating_sub(1) / 2) as i64
    }

    /// Cube-distance radius of the `corner_rule_region` subgrid (2 for 5x5x5).
    pub(crate) fn corner_rule_radius(&self) -> i64 {
        (self.corner_rule_region.saturating_sub(1) / 2) as i64
    }

    /// Cosine of `long_chord_turn_deg`, None when the rule is off.
    pub(crate) fn long_chord_cos(&self) -> Option<f64> {
        let d = self.long_chord_turn_deg;
        (d.is_finite() && d > 0.0).then(|| d.to_radians().cos())
    }

    /// Cosine of `max_triangle_angle_deg`: an angle is large when its cosine
    /// is at most this.
    pub(crate) fn cos_max_angle(&self) -> f64 {
        self.max_triangle_angle_deg.to_radians().cos()
    }
}

/// Serde for a list of limits where `null` stands for "no limit" (infinity).
mod limits_serde {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &[f64], s: S) -> Result<S::Ok, S::Error> {
        s.collect_seq(v.iter().map(|x| x.is_finite().then_some(*x)))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Vec<f64>, D::Error> {
        let v: Vec<Option<f64>> = Vec::deserialize(d)?;
        Ok(v.into_iter().map(|x| x.unwrap_or(f64::INFINITY)).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_the_papers_values() {
        let p = SelectParams::default();
        assert_eq!(p.max_triangle_angle_deg, 140.0);
        assert_eq!(p.distance_passes, vec![0.51, 0.6, 0.7, 0.8, f64::INFINITY]);
        assert_eq!(p.never_beyond, 1.5);
        assert_eq!(p.corner_radius(), 3);
        assert_eq!(p.corner_rule_radius(), 2);
        assert!(p.final_unrestricted_pass);
        assert!((p.cos_max_angle() - (-0.766_044_443_118_978)).abs() < 1e-12);
    }

    #[test]
    fn json_round_trip_keeps_the_unlimited_pass() {
        let p = SelectParams::default();
        let s = serde_json::to_string(&p).unwrap();
        assert!(s.contains("[0.51,0.6,0.7,0.8,null]"), "{s}");
        let q: SelectParams = serde_json::from_str(&s).unwrap();
        assert_eq!(p, q);
        let partial: SelectParams = serde_json::from_str(r#"{"never_beyond": 1.25}"#).unwrap();
        assert_eq!(partial.never_beyond, 1.25);
        assert_eq!(partial.distance_passes, p.distance_passes);
    }
}
