//! Which side of the isosurface is the solid (algorithm notes, "Orientation").
//!
//! Triangles face outward from the solid. In distance fields the solid has
//! values below the isovalue; in CT scans the material is brighter, so the
//! solid is above. `Auto` picks the side that touches the grid boundary less:
//! air surrounds a scanned part, large distances surround a distance-field object.

use crate::volume::Volume;
use serde::{Deserialize, Serialize};

/// The side of the isovalue that is inside the solid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Inside {
    /// Decide from the data: the side that touches the grid boundary less.
    #[default]
    Auto,
    /// The solid has values below the isovalue (distance fields).
    Below,
    /// The solid has values at or above the isovalue (CT scans).
    Above,
}

impl std::str::FromStr for Inside {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "auto" => Ok(Self::Auto),
            "below" => Ok(Self::Below),
            "above" => Ok(Self::Above),
            _ => Err(format!(
                "unknown inside side \"{s}\": expected auto, below or above"
            )),
        }
    }
}

impl std::fmt::Display for Inside {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Auto => "auto",
            Self::Below => "below",
            Self::Above => "above",
        })
    }
}

impl Inside {
    /// Resolve `Auto` against the data; `Below` or `Above` come back unchanged.
    /// A tie resolves to `Below`.
    pub fn resolve(self, volume: &Volume, isovalue: f64) -> Inside {
        match self {
            Self::Below | Self::Above => self,
            Self::Auto => {
                let nz = volume.grid().dims()[2];
                let (below, total) = boundary_counts_in(volume, isovalue, 0..nz);
                self.resolve_counts(below, total)
            }
        }
    }
}

impl Inside {
    /// `Auto` resolved from the grid-boundary vertices: `below` of `total`
    /// are below the isovalue (counted in pieces by [`boundary_counts_in`]
    /// when the volume is read in pieces).
    pub fn resolve_counts(self, below: usize, total: usize) -> Inside {
        match self {
            Self::Below | Self::Above => self,
            Self::Auto if below <= total - below => Self::Below,
            Self::Auto => Self::Above,
        }
    }
}

/// Grid-boundary vertices of vertex layers `layers` (which `volume` must
/// hold): how many are below the isovalue, and how many there are.
pub(crate) fn boundary_counts_in(
    volume: &Volume,
    isovalue: f64,
    layers: std::ops::Range<usize>,
) -> (usize, usize) {
    let grid = volume.grid();
    let [nx, ny, nz] = grid.dims();
    let mut below = 0usize;
    let mut total = 0usize;
    let mut count = |i: usize, j: usize, k: usize| {
        total += 1;
        if f64::from(volume.value(i, j, k)) < isovalue {
            below += 1;
        }
    };
    for k in layers {
        for j in 0..ny {
            if k == 0 || k + 1 == nz || j == 0 || j + 1 == ny {
                for i in 0..nx {
                    count(i, j, k);
                }
            } else {
                count(0, j, k);
                count(nx - 1, j, k);
            }
        }
    }
    (below, total)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Grid;

    fn ball(bright_inside: bool) -> Volume {
        let g = Grid::new([9, 9, 9], [1.0; 3], [0.0; 3]).unwrap();
        let mut v = Vec::new();
        for k in 0..9 {
            for j in 0..9 {
                for i in 0..9 {
                    let d = ((i as f32 - 4.0).powi(2)
                        + (j as f32 - 4.0).powi(2)
                        + (k as f32 - 4.0).powi(2))
                    .sqrt();
                    v.push(if bright_inside { 10.0 - d } else { d });
                }
            }
        }
        Volume::new(g, v).unwrap()
    }

    #[test]
    fn auto_finds_the_solid_side() {
        assert_eq!(Inside::Auto.resolve(&ball(false), 2.5), Inside::Below);
        assert_eq!(Inside::Auto.resolve(&ball(true), 7.5), Inside::Above);
        assert_eq!(Inside::Above.resolve(&ball(false), 2.5), Inside::Above);
    }
}
