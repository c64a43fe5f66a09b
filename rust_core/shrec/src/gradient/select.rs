//! Selecting the gradients that determine the isosurface vertex location of a
//! cube (section 9).
//!
//! Every selected grid vertex v with scalar s_v and gradient g_v contributes
//! the plane h_v = {x : g_v . (x - v) + s_v = sigma} of equation 1 (section
//! 6.1). Everything here works in unit-grid coordinates (section 10.1): grid
//! vertex (i, j, k) sits at (i, j, k). Since x_world = origin + spacing * q, the
//! gradient with respect to the unit-grid point q is the world gradient
//! multiplied by the spacing, component by component, and the plane keeps its
//! meaning: g_q . (q - v) + s_v = sigma describes the same set of points.
//!
//! For exact gradients (`k = 3`, the paper's choice when correct gradients are
//! given, section 11) the candidates are the endpoints of the active edges of
//! the cube and of its six facet neighbours (the algorithm notes'
//! "3x3x3 neighbourhood", section 9's MergeSharp set). A candidate is kept when
//! it has a gradient and its plane meets the cube enlarged by half a cube on
//! every side (the 2 x 2 x 2 box of section 9, in unit-grid terms as section
//! 10.1 asks).
//!
//! Larger neighbourhoods (k = 5, 7, 9, for computed gradients with missing
//! values) flood-fill through vertices without gradients; they are not
//! implemented yet and [`GradientSelector::new`] refuses them with
//! [`Error::UnsupportedNeighbourhood`]. The selector owns its scratch buffers
//! so that the flood fill can add its own without changing the interface.

use crate::cube::{corner_offset, edge_corners};
use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::volume::{Gradients, Volume};

/// The neighbourhood size for exact gradients (section 11: "If correct
/// gradients are provided at each grid vertex, then k should equal 3").
pub const EXACT_GRADIENT_NEIGHBOURHOOD: usize = 3;

/// Half the edge length of the box a plane must meet, in unit-grid units:
/// the cube (edge 1) enlarged by 0.5 on each side is the 2 x 2 x 2 box of
/// section 9.
pub const PLANE_BOX_HALF_WIDTH: f64 = 1.0;

/// One selected gradient plane (equation 1), in unit-grid coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GradientPlane {
    /// Grid vertex id of v.
    pub vertex: usize,
    /// Position of v in unit-grid coordinates (its integer grid coordinates).
    pub position: [f64; 3],
    /// The gradient with respect to unit-grid coordinates: the world
    /// gradient times the spacing, component by component.
    pub gradient: [f64; 3],
    /// s_v - sigma.
    pub offset: f64,
}

impl GradientPlane {
    /// g_v . (x - v) + s_v - sigma: zero on the plane, and the linear
    /// approximation of (scalar - isovalue) at x.
    #[inline]
    pub fn value_at(&self, x: [f64; 3]) -> f64 {
        let g = self.gradient;
        let v = self.position;
        g[0] * (x[0] - v[0]) + g[1] * (x[1] - v[1]) + g[2] * (x[2] - v[2]) + self.offset
    }

    /// The plane's point nearest its grid vertex, v - (s_v - sigma) g / |g|^2,
    /// in the plane's own coordinates: for the distance-like fields of exact
    /// data, v's nearest surface point, where the plane is tangent.
    #[inline]
    pub fn foot(&self) -> [f64; 3] {
        let g = self.gradient;
        let gg = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        std::array::from_fn(|t| self.position[t] - self.offset * g[t] / gg)
    }

    /// True when the plane meets the axis-aligned box with centre `centre`
    /// and half width `half` on every axis. The plane's linear function takes
    /// its extreme values over the box at corners, value(centre) +- half *
    /// sum |g_i|, so the plane meets the box exactly when zero lies between them.
    #[inline]
    pub fn meets_box(&self, centre: [f64; 3], half: f64) -> bool {
        let reach =
            half * (self.gradient[0].abs() + self.gradient[1].abs() + self.gradient[2].abs());
        self.value_at(centre).abs() <= reach
    }
}

/// Selects gradient planes cube by cube (section 9). Create one per thread:
/// it keeps scratch buffers between cubes.
#[derive(Debug)]
pub struct GradientSelector<'a> {
    volume: &'a Volume,
    gradients: &'a Gradients,
    isovalue: f64,
    candidates: Vec<usize>,
}

impl<'a> GradientSelector<'a> {
    /// A selector for neighbourhood size `k`. Only `k = 3` (exact gradients)
    /// is supported so far; any other value gives
    /// [`Error::UnsupportedNeighbourhood`].
    pub fn new(
        volume: &'a Volume,
        gradients: &'a Gradients,
        isovalue: f64,
        k: usize,
    ) -> Result<Self> {
        check_neighbourhood(k)?;
        if gradients.values().len() != volume.grid().num_vertices() {
            return Err(Error::WrongLength {
                what: "gradient array",
                got: gradients.values().len(),
                expected: volume.grid().num_vertices(),
            });
        }
        Ok(Self {
            volume,
            gradients,
            isovalue,
            candidates: Vec::with_capacity(64),
        })
    }

    /// Replace the contents of `out` with the selected planes of cube `cube`
    /// (a cube id of the grid), sorted by vertex id, one per vertex even when
    /// the vertex ends several active edges.
    pub fn select(&mut self, cube: usize, out: &mut Vec<GradientPlane>) {
        out.clear();
        let grid = self.volume.grid();
        let c = grid.cube_coords(cube);
        self.candidates.clear();
        push_active_edge_endpoints(self.volume, self.isovalue, c, &mut self.candidates);
        let cd = grid.cube_dims();
        for axis in 0..3 {
            if c[axis] > 0 {
                let mut n = c;
                n[axis] -= 1;
                push_active_edge_endpoints(self.volume, self.isovalue, n, &mut self.candidates);
            }
            if c[axis] + 1 < cd[axis] {
                let mut n = c;
                n[axis] += 1;
                push_active_edge_endpoints(self.volume, self.isovalue, n, &mut self.candidates);
            }
        }
        // A vertex shared by several active edges gives one plane, not several.
        self.candidates.sort_unstable();
        self.candidates.dedup();
        let centre = [c[0] as f64 + 0.5, c[1] as f64 + 0.5, c[2] as f64 + 0.5];
        for &v in &self.candidates {
            if let Some(plane) = plane_at(grid, self.volume, self.gradients, self.isovalue, v) {
                if plane.meets_box(centre, PLANE_BOX_HALF_WIDTH) {
                    out.push(plane);
                }
            }
        }
    }
}

/// Refuse neighbourhood sizes that are not implemented yet.
pub fn check_neighbourhood(k: usize) -> Result<()> {
    if k == EXACT_GRADIENT_NEIGHBOURHOOD {
        Ok(())
    } else {
        Err(Error::UnsupportedNeighbourhood { k })
    }
}

/// The plane of vertex `v` (equation 1) in unit-grid coordinates, or `None`
/// when its gradient is missing.
pub fn plane_at(
    grid: &Grid,
    volume: &Volume,
    gradients: &Gradients,
    isovalue: f64,
    v: usize,
) -> Option<GradientPlane> {
    let g = gradients.get(v)?;
    let s = grid.spacing();
    let [i, j, k] = grid.vertex_coords(v);
    Some(GradientPlane {
        vertex: v,
        position: [i as f64, j as f64, k as f64],
        gradient: [
            f64::from(g[0]) * s[0],
            f64::from(g[1]) * s[1],
            f64::from(g[2]) * s[2],
        ],
        offset: f64::from(volume.values()[v]) - isovalue,
    })
}

/// Append the endpoints of the active edges of cube `c` (grid coordinates of
/// its lowest corner). An edge is active when one endpoint is below the
/// isovalue and the other at or above it (section 9's first test).
fn push_active_edge_endpoints(volume: &Volume, isovalue: f64, c: [usize; 3], out: &mut Vec<usize>) {
    let grid = volume.grid();
    let values = volume.values();
    let base = grid.vertex_index(c[0], c[1], c[2]);
    let s = grid.vertex_strides();
    let corner_vertex = |corner: usize| {
        let o = corner_offset(corner);
        base + o[0] * s[0] + o[1] * s[1] + o[2] * s[2]
    };
    let positive = |v: usize| f64::from(values[v]) >= isovalue;
    for e in 0..12 {
        let (lo, hi) = edge_corners(e);
        let (a, b) = (corner_vertex(lo), corner_vertex(hi));
        if positive(a) != positive(b) {
            out.push(a);
            out.push(b);
        }
    }
}
