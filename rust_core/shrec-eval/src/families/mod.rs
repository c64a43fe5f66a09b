//! Benchmark families: the synthetic scalar fields with exact gradients of
//! the SHREC paper, section 13.1, and their ideal meshes, section 13.3, as
//! specified in `spec/benchmark.md` ("Families", "Ideal meshes").
//!
//! A [`Family`] names one of the four fields; an [`Instance`] is one seeded
//! object of it, placed relative to a grid's centre. The same seed gives the
//! same object and bit-identical volumes on every platform: randomness comes
//! from the documented generator in [`rng`], and the fields use only
//! `+ - * /`, `sqrt` and comparisons in f64 before rounding to f32.
//!
//! ```
//! use shrec_eval::families::{generate, Family};
//! let g = generate(Family::Cone, 7, [1.0; 3]).unwrap();
//! assert_eq!(g.volume.grid().dims(), [100, 100, 100]);
//! let ideal = g.instance.ideal_mesh(shrec_eval::families::DEFAULT_IDEAL_RESOLUTION);
//! assert!(ideal.num_triangles() > 0);
//! ```

pub mod cannon;
pub mod cone;
pub mod ct;
pub mod flange;
mod geom;
pub mod revolve;
pub mod rng;
mod sample;
pub mod twocubes;

use cannon::Cannon;
use cone::Cone;
pub use ct::{ct_from_distance, ct_volume, generate_ct, CtError, CtGenerated, CtParams};
use flange::Flange;
use rng::SplitMix64;
use serde::{Deserialize, Serialize};
use shrec::{Gradients, Grid, Mesh, Volume};
use twocubes::TwoCubes;

/// Target edge length of ideal meshes in world units (grid spacing 1): half
/// a cube. Curved parts stay far below the cube size (a chord of 0.5 on the
/// Flange's smallest radius, 39.9, deviates from the surface by 0.0008
/// cubes), and the Flange mesh stays under 500k triangles (494,944). The
/// small, strongly curved Cone and Cannon are refined further by
/// [`revolve::MAX_CHORD_TURN`] (edges 0.36 and 0.28).
pub const DEFAULT_IDEAL_RESOLUTION: f64 = 0.5;

/// The four benchmark families of section 13.1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Family {
    /// Union of two rotated cubes: 20 corners (0D features).
    TwoCubes,
    /// Union of two thickened annuli: 12 sharp circles (1D features).
    Flange,
    /// Smooth Tip Cone: one sharp circle with dihedral angle 60 degrees.
    Cone,
    /// Cannon: one sharp circle with dihedral angle 120 degrees.
    Cannon,
}

impl Family {
    pub const ALL: [Family; 4] = [
        Family::TwoCubes,
        Family::Flange,
        Family::Cone,
        Family::Cannon,
    ];

    /// The name used on the command line and in JSON.
    pub fn name(self) -> &'static str {
        match self {
            Family::TwoCubes => "twocubes",
            Family::Flange => "flange",
            Family::Cone => "cone",
            Family::Cannon => "cannon",
        }
    }

    /// The paper's name (Table 1).
    pub fn title(self) -> &'static str {
        match self {
            Family::TwoCubes => "TwoCubes",
            Family::Flange => "Flange",
            Family::Cone => "Smooth Tip Cone",
            Family::Cannon => "Cannon",
        }
    }

    /// The isovalue of Table 1.
    pub fn isovalue(self) -> f64 {
        match self {
            Family::TwoCubes => twocubes::ISOVALUE,
            Family::Flange => flange::ISOVALUE,
            Family::Cone => cone::ISOVALUE,
            Family::Cannon => cannon::ISOVALUE,
        }
    }

    /// Grid vertices per axis at spacing 1 (Table 1).
    pub fn vertices_per_axis(self) -> usize {
        match self {
            Family::TwoCubes => 150,
            Family::Flange => 200,
            Family::Cone | Family::Cannon => 100,
        }
    }

    /// Number of 0D features (degree-3 vertices of the sharp-edge graph,
    /// section 13.3): 14 convex plus 6 saddle corners for TwoCubes.
    pub fn expected_corners(self) -> usize {
        match self {
            Family::TwoCubes => 20,
            _ => 0,
        }
    }

    /// Number of datasets of the family in the paper (section 13.4).
    pub fn paper_count(self) -> usize {
        match self {
            Family::TwoCubes => 34,
            Family::Flange => 39,
            Family::Cone => 14,
            Family::Cannon => 15,
        }
    }

    /// Tag of the family's random stream (see [`rng`]); part of the
    /// reproducibility contract, never to be changed.
    fn stream_tag(self) -> u64 {
        match self {
            Family::TwoCubes => 1,
            Family::Flange => 2,
            Family::Cone => 3,
            Family::Cannon => 4,
        }
    }
}

impl std::fmt::Display for Family {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// A family name that is not one of [`Family::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("unknown family {given:?}; valid names: twocubes, flange, cone, cannon")]
pub struct ParseFamilyError {
    pub given: String,
}

impl std::str::FromStr for Family {
    type Err = ParseFamilyError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Family::ALL
            .into_iter()
            .find(|f| f.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| ParseFamilyError {
                given: s.to_string(),
            })
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Shape {
    TwoCubes(TwoCubes),
    Flange(Flange),
    Cone(Cone),
    Cannon(Cannon),
}

/// One seeded object of a family: its centre, axis or frame, and constants.
#[derive(Debug, Clone, PartialEq)]
pub struct Instance {
    family: Family,
    seed: u64,
    shape: Shape,
}

impl Instance {
    /// The object of `family` for `seed`, placed relative to `grid.center()`
    /// as `spec/benchmark.md` says: random integer vectors with coordinates
    /// in [-5, 5] and an offset of the centre uniform in [-2, 2]^3
    /// (TwoCubes) or [-1.5, 1.5]^3 (the others; for the Cannon the offset
    /// places the middle of the object, c - 34.5 a).
    pub fn new(family: Family, seed: u64, grid: &Grid) -> Instance {
        let mut rng = SplitMix64::stream(seed, family.stream_tag());
        let centre = grid.center();
        let shape = match family {
            Family::TwoCubes => Shape::TwoCubes(TwoCubes::new(&mut rng, centre)),
            Family::Flange => Shape::Flange(Flange::new(&mut rng, centre)),
            Family::Cone => Shape::Cone(Cone::new(&mut rng, centre)),
            Family::Cannon => Shape::Cannon(Cannon::new(&mut rng, centre)),
        };
        Instance {
            family,
            seed,
            shape,
        }
    }

    pub fn family(&self) -> Family {
        self.family
    }

    pub fn seed(&self) -> u64 {
        self.seed
    }

    pub fn isovalue(&self) -> f64 {
        self.family.isovalue()
    }

    /// The exact field value and gradient at a world point. The gradient is
    /// that of the active branch of every min/max; where the field is not
    /// differentiable (an exact tie between branches, |x| at x = 0, the axis
    /// of r) it is exactly the zero vector, the "missing" marker of the
    /// reference data.
    pub fn value_and_gradient(&self, p: [f64; 3]) -> (f64, [f64; 3]) {
        match &self.shape {
            Shape::TwoCubes(s) => s.field(p),
            Shape::Flange(s) => s.field(p),
            Shape::Cone(s) => s.field(p),
            Shape::Cannon(s) => s.field(p),
        }
        .pair()
    }

    /// Sample values and gradients at every vertex of `grid` (in parallel
    /// over z-slices; the result does not depend on the thread count).
    pub fn sample(&self, grid: &Grid) -> (Volume, Gradients) {
        sample::sample_field(grid, |p| self.value_and_gradient(p))
    }

    /// The exact world axis-aligned bounding box of the solid `f <= isovalue`.
    pub fn bounds(&self) -> ([f64; 3], [f64; 3]) {
        match &self.shape {
            Shape::TwoCubes(s) => s.bounds(),
            Shape::Flange(s) => s.bounds(),
            Shape::Cone(s) => s.bounds(),
            Shape::Cannon(s) => s.bounds(),
        }
    }

    /// The smallest gap between the solid and the grid's outer faces, in
    /// cubes of the respective axis (negative: the object leaves the grid).
    /// The benchmark asks for at least 3.
    pub fn margin_cubes(&self, grid: &Grid) -> f64 {
        let (lo, hi) = grid.bounds();
        let (blo, bhi) = self.bounds();
        let s = grid.spacing();
        (0..3)
            .map(|a| ((blo[a] - lo[a]) / s[a]).min((hi[a] - bhi[a]) / s[a]))
            .fold(f64::INFINITY, f64::min)
    }

    /// The ideal mesh of the level set (section 13.3): closed, oriented
    /// outwards (counter-clockwise seen from outside, where f increases),
    /// with chains of edges exactly on the sharp curves, vertices exactly on
    /// the corners and edges of length about `resolution` (world units)
    /// elsewhere. Feature kinds: `Corner` at the 20 TwoCubes corners, `Edge`
    /// on sharp curves, `Smooth` elsewhere.
    ///
    /// # Panics
    /// If `resolution` is not a positive finite number.
    pub fn ideal_mesh(&self, resolution: f64) -> Mesh {
        assert!(
            resolution.is_finite() && resolution > 0.0,
            "ideal mesh resolution must be a positive finite number, got {resolution}"
        );
        match &self.shape {
            Shape::TwoCubes(s) => s.ideal_mesh(resolution),
            Shape::Flange(s) => s.ideal_mesh(resolution),
            Shape::Cone(s) => s.ideal_mesh(resolution),
            Shape::Cannon(s) => s.ideal_mesh(resolution),
        }
    }

    /// Centre, axis or frame, and constants, for the record.
    pub fn describe(&self) -> serde_json::Value {
        let mut v = match &self.shape {
            Shape::TwoCubes(s) => s.describe(),
            Shape::Flange(s) => s.describe(),
            Shape::Cone(s) => s.describe(),
            Shape::Cannon(s) => s.describe(),
        };
        v["family"] = self.family.name().into();
        v["seed"] = self.seed.into();
        v["isovalue"] = self.isovalue().into();
        let (lo, hi) = self.bounds();
        v["bounds"] = serde_json::json!([lo, hi]);
        v
    }
}

/// The family's grid at `spacing`: per axis `floor((n - 1) / s + 1e-9) + 1`
/// vertices (n from [`Family::vertices_per_axis`]) from origin 0, so a coarser
/// spacing resamples the same physical box and the object keeps its size
/// (section 10.1; `spec/benchmark.md` asks for spacing (1, 1, 2.5)).
pub fn family_grid(family: Family, spacing: [f64; 3]) -> Result<Grid, shrec::Error> {
    let n = family.vertices_per_axis();
    let mut dims = [0usize; 3];
    for a in 0..3 {
        let s = spacing[a];
        if !(s.is_finite() && s > 0.0) {
            return Err(shrec::Error::BadSpacing {
                axis: ['x', 'y', 'z'][a],
                value: s,
            });
        }
        // The 1e-9 keeps exact divisions such as 149 / 0.5 from rounding
        // down; the cast saturates, and Grid::new rejects absurd sizes.
        dims[a] = ((n - 1) as f64 / s + 1e-9).floor() as usize + 1;
    }
    Grid::new(dims, spacing, [0.0; 3])
}

/// One generated benchmark volume.
#[derive(Debug, Clone)]
pub struct Generated {
    pub instance: Instance,
    pub volume: Volume,
    pub gradients: Gradients,
    pub isovalue: f64,
}

/// The grid, the seeded instance and its sampled values and exact gradients.
pub fn generate(family: Family, seed: u64, spacing: [f64; 3]) -> Result<Generated, shrec::Error> {
    let grid = family_grid(family, spacing)?;
    let instance = Instance::new(family, seed, &grid);
    let (volume, gradients) = instance.sample(&grid);
    Ok(Generated {
        instance,
        volume,
        gradients,
        isovalue: family.isovalue(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_errors_list_valid_names() {
        for f in Family::ALL {
            assert_eq!(f.name().parse::<Family>(), Ok(f));
            assert_eq!(f.name().to_uppercase().parse::<Family>(), Ok(f));
            assert_eq!(f.to_string(), f.name());
            assert_eq!(
                serde_json::to_value(f).unwrap(),
                serde_json::json!(f.name())
            );
        }
        let e = "cubes".parse::<Family>().unwrap_err();
        assert_eq!(
            e.to_string(),
            "unknown family \"cubes\"; valid names: twocubes, flange, cone, cannon"
        );
    }

    #[test]
    fn anisotropic_grids_keep_the_physical_size() {
        let g = family_grid(Family::TwoCubes, [1.0, 1.0, 2.5]).unwrap();
        assert_eq!(g.dims(), [150, 150, 60]);
        let g = family_grid(Family::Flange, [0.5, 1.0, 1.0]).unwrap();
        assert_eq!(g.dims(), [399, 200, 200]);
        assert!(family_grid(Family::Cone, [1.0, 0.0, 1.0]).is_err());
    }
}
