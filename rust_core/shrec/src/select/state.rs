//! The evolving selection: per-active-cube states and a sparse spatial index
//! of the selected cubes.
//!
//! Per-cube data exists only for active cubes (indexed by active index).
//! Whether an arbitrary cube (active or not) is covered is answered from the
//! spatial index: a cube is covered when it is, or shares a vertex with, a
//! selected cube, i.e. lies at cube distance <= 1 from one.

use crate::features::{CubeState, IsoVertex, Selection};
use crate::grid::Grid;
use crate::scan::CubeScan;
use rustc_hash::FxHashMap as HashMap;

/// Side (in cubes) of the bins of the spatial index of selected cubes.
const BIN_WIDTH: i64 = 8;

/// Cube coordinates as signed integers, so offsets may leave the grid.
pub(crate) type Coords = [i64; 3];

/// A selected cube.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Picked {
    pub at: Coords,
    pub index: u32,
    /// Selected in the 0D feature cube phase.
    pub corner: bool,
}

/// L-infinity (cube) distance between two cubes.
#[inline]
pub(crate) fn cube_distance(a: Coords, b: Coords) -> i64 {
    (0..3).map(|t| (a[t] - b[t]).abs()).max().unwrap_or(0)
}

/// L-infinity distance from the centre of cube `at` to the point `p` (both in
/// unit-grid coordinates). NaN when `p` is not finite.
#[inline]
pub(crate) fn centre_distance(at: Coords, p: [f64; 3]) -> f64 {
    let mut d: f64 = 0.0;
    for t in 0..3 {
        let e = (p[t] - (at[t] as f64 + 0.5)).abs();
        if e.is_nan() {
            return f64::NAN;
        }
        d = d.max(e);
    }
    d
}

/// True when the closed cube `at` contains `p`.
#[inline]
pub(crate) fn cube_contains(at: Coords, p: [f64; 3]) -> bool {
    (0..3).all(|t| p[t] >= at[t] as f64 && p[t] <= at[t] as f64 + 1.0)
}

/// The input of the selection and its evolving state.
#[derive(Debug)]
pub(crate) struct Engine<'a> {
    pub grid: &'a Grid,
    pub scan: &'a CubeScan,
    pub isov: &'a [IsoVertex],
    cube_dims: Coords,
    pub state: Vec<CubeState>,
    pub order: Vec<u32>,
    bins: HashMap<Coords, Vec<Picked>>,
}

impl<'a> Engine<'a> {
    /// # Panics
    /// When `isov` does not have one entry per active cube of `scan`.
    pub(crate) fn new(grid: &'a Grid, scan: &'a CubeScan, isov: &'a [IsoVertex]) -> Self {
        assert_eq!(
            isov.len(),
            scan.active.len(),
            "selection needs one isosurface vertex per active cube: {} vertices, {} active cubes",
            isov.len(),
            scan.active.len()
        );
        Self {
            grid,
            scan,
            isov,
            cube_dims: grid.cube_dims().map(|d| d as i64),
            state: vec![CubeState::Free; isov.len()],
            order: Vec::new(),
            bins: HashMap::default(),
        }
    }

    pub(crate) fn into_selection(self) -> Selection {
        Selection {
            state: self.state,
            order: self.order,
        }
    }

    /// Grid coordinates of the active cube with active index `a`.
    #[inline]
    pub(crate) fn coords(&self, a: usize) -> Coords {
        self.grid.cube_coords(self.scan.active[a]).map(|x| x as i64)
    }

    #[inline]
    pub(crate) fn in_grid(&self, q: Coords) -> bool {
        (0..3).all(|t| q[t] >= 0 && q[t] < self.cube_dims[t])
    }

    /// Active index of cube `q`, if `q` is in the grid and active.
    #[inline]
    pub(crate) fn active_at(&self, q: Coords) -> Option<usize> {
        if !self.in_grid(q) {
            return None;
        }
        let id = self
            .grid
            .cube_index(q[0] as usize, q[1] as usize, q[2] as usize);
        self.scan.active_index(id)
    }

    /// Cube id (linear index) of an in-grid cube.
    #[inline]
    pub(crate) fn cube_id(&self, q: Coords) -> usize {
        self.grid
            .cube_index(q[0] as usize, q[1] as usize, q[2] as usize)
    }

    /// The cube containing unit-grid point `p`, if `p` lies in the grid. A
    /// point on a shared facet belongs to the higher cube, except on the upper
    /// grid boundary.
    pub(crate) fn containing_cube(&self, p: [f64; 3]) -> Option<Coords> {
        let mut q = [0i64; 3];
        for t in 0..3 {
            let hi = self.cube_dims[t] as f64;
            if !(p[t] >= 0.0 && p[t] <= hi) {
                return None;
            }
            q[t] = (p[t].floor() as i64).min(self.cube_dims[t] - 1);
        }
        Some(q)
    }

    /// Calls `f` on every selected cube at cube distance <= `r` from `q`.
    pub(crate) fn for_selected_near(&self, q: Coords, r: i64, mut f: impl FnMut(&Picked)) {
        if self.bins.is_empty() {
            return;
        }
        let lo = q.map(|x| (x - r).div_euclid(BIN_WIDTH));
        let hi = q.map(|x| (x + r).div_euclid(BIN_WIDTH));
        for bz in lo[2]..=hi[2] {
            for by in lo[1]..=hi[1] {
                for bx in lo[0]..=hi[0] {
                    if let Some(bin) = self.bins.get(&[bx, by, bz]) {
                        for p in bin {
                            if cube_distance(p.at, q) <= r {
                                f(p);
                            }
                        }
                    }
                }
            }
        }
    }

    /// The selected cubes at cube distance <= `r` from `q`, in selection order
    /// within each bin.
    pub(crate) fn selected_near(&self, q: Coords, r: i64) -> Vec<Picked> {
        let mut v = Vec::new();
        self.for_selected_near(q, r, |p| v.push(*p));
        v
    }

    /// True when cube `q` (active or not) is selected or shares a vertex with
    /// a selected cube.
    pub(crate) fn is_covered(&self, q: Coords) -> bool {
        let mut hit = false;
        self.for_selected_near(q, 1, |_| hit = true);
        hit
    }

    /// True when `p` lies in a covered cube (a point outside the grid lies in
    /// no cube and so in no covered cube).
    pub(crate) fn location_in_covered(&self, p: [f64; 3]) -> bool {
        self.containing_cube(p).is_some_and(|q| self.is_covered(q))
    }

    #[inline]
    pub(crate) fn is_free(&self, a: usize) -> bool {
        self.state[a] == CubeState::Free
    }

    /// Select active cube `a`: mark it, record it in the order and the index,
    /// and cover every active cube sharing a vertex with it (the first
    /// coverer is kept).
    pub(crate) fn select(&mut self, a: usize, corner: bool) {
        debug_assert!(self.is_free(a), "selecting a cube that is not free");
        let at = self.coords(a);
        let index = a as u32;
        self.state[a] = CubeState::Selected;
        self.order.push(index);
        self.bins
            .entry(at.map(|x| x.div_euclid(BIN_WIDTH)))
            .or_default()
            .push(Picked { at, index, corner });
        for dz in -1..=1 {
            for dy in -1..=1 {
                for dx in -1..=1 {
                    if (dx, dy, dz) == (0, 0, 0) {
                        continue;
                    }
                    if let Some(n) = self.active_at([at[0] + dx, at[1] + dy, at[2] + dz]) {
                        if self.state[n] == CubeState::Free {
                            self.state[n] = CubeState::Covered { by: index };
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::FeatureKind;

    fn vertex(p: [f64; 3]) -> IsoVertex {
        IsoVertex {
            location: p,
            kind: FeatureKind::Smooth,
            sharp_line: None,
            centroid: p,
            surface_point: p,
            normal: None,
        }
    }

    #[test]
    fn covering_and_spatial_queries() {
        let grid = Grid::new([21, 21, 21], [1.0; 3], [0.0; 3]).unwrap();
        let cubes: Vec<[usize; 3]> = vec![[9, 9, 9], [10, 10, 10], [10, 9, 9], [12, 9, 9]];
        let mut active: Vec<usize> = cubes
            .iter()
            .map(|c| grid.cube_index(c[0], c[1], c[2]))
            .collect();
        active.sort_unstable();
        let scan = CubeScan::from_parts(&grid, vec![0; grid.num_cubes()], active);
        let isov: Vec<IsoVertex> = (0..4).map(|_| vertex([0.0; 3])).collect();
        let mut e = Engine::new(&grid, &scan, &isov);
        let a = e.active_at([9, 9, 9]).unwrap();
        e.select(a, false);
        let b = e.active_at([10, 10, 10]).unwrap();
        let c = e.active_at([10, 9, 9]).unwrap();
        let d = e.active_at([12, 9, 9]).unwrap();
        assert_eq!(e.state[a], CubeState::Selected);
        assert_eq!(e.state[b], CubeState::Covered { by: a as u32 });
        assert_eq!(e.state[c], CubeState::Covered { by: a as u32 });
        assert_eq!(e.state[d], CubeState::Free);
        assert!(e.is_covered([8, 8, 8]));
        assert!(!e.is_covered([11, 9, 9]));
        assert!(e.location_in_covered([10.99, 10.5, 8.0]));
        assert!(!e.location_in_covered([11.01, 10.5, 8.0]));
        assert!(!e.location_in_covered([-0.5, 10.5, 8.0]));
        // Bin boundaries: cube 7 and 9 are in different bins.
        assert_eq!(e.selected_near([7, 9, 9], 2).len(), 1);
        assert_eq!(e.selected_near([6, 9, 9], 2).len(), 0);
        e.select(d, false);
        assert_eq!(e.order, vec![a as u32, d as u32]);
        assert_eq!(e.selected_near([11, 9, 9], 2).len(), 2);
        assert_eq!(e.containing_cube([20.0, 0.0, 3.5]), Some([19, 0, 3]));
        assert_eq!(e.containing_cube([20.01, 0.0, 3.5]), None);
        assert!((centre_distance([1, 1, 1], [1.5, 2.9, 1.0]) - 1.4).abs() < 1e-12);
        assert!(centre_distance([1, 1, 1], [f64::NAN, 0.0, 0.0]).is_nan());
    }
}
