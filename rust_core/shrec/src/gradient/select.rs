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
//! For computed gradients, which are missing near sharp features, `k = 5, 7
//! or 9` applies section 9's three tests to the vertices of the k x k x k
//! subgrid of cubes centred on the cube (section 4's R_c^{k x k x k}, clipped
//! to the grid, so (k + 1)^3 vertices at most):
//!
//! 1. the vertex ends an active edge of the subgrid;
//! 2. its gradient is defined and its plane meets the same 2 x 2 x 2 box as for
//!    k = 3 (section 9 fixes the box, not k);
//! 3. (Figure 17) with Q the subgrid vertices without a gradient and Q_c the
//!    cube's eight corners, let G' be the component of Q_c in the graph on
//!    Q u Q_c with grid edges; the vertex is in Q_c or on the boundary of G'
//!    (not in G', a grid neighbour of a vertex of G').
//!
//! When no vertex of Q is a grid neighbour of a corner, G' is Q_c and its
//! boundary is the 24 outer vertices of the six facet neighbours: the k = 3
//! vertex set. Test 1 is then still read on the subgrid's edges, so an outer
//! vertex may also qualify through its edge leading away from the cube, which
//! k = 3 (edges of the seven cubes only) does not look at.
//!
//! The algorithm notes, which settle the paper for this project, fill only
//! through missing vertices that end an active edge, which keeps the fill
//! near the surface: [`MissingRegion::NearSurface`], the default;
//! [`MissingRegion::All`] is the paper's Q as written.

use crate::cube::{corner_offset, edge_corners};
use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::scan::CubeScan;
use crate::volume::{Gradients, Volume};

/// The neighbourhood size for exact gradients (section 11: "If correct
/// gradients are provided at each grid vertex, then k should equal 3").
pub const EXACT_GRADIENT_NEIGHBOURHOOD: usize = 3;

/// The neighbourhood size for gradients computed from the scalars when a
/// caller does not name one (section 11: "k = 7 or 9").
pub const DEFAULT_COMPUTED_NEIGHBOURHOOD: usize = 7;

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

/// The neighbourhood sizes k of section 11 that the selector accepts: odd,
/// at least 3 (the paper's condition) and at most 9, the largest the paper
/// uses (CT data).
pub const SUPPORTED_NEIGHBOURHOODS: [usize; 4] = [3, 5, 7, 9];

/// Which vertices without a gradient the flood fill of section 9's third
/// test (Figure 17) passes through.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MissingRegion {
    /// The paper's Q: every subgrid vertex whose gradient is undefined.
    All,
    /// The algorithm notes' reading (the default): only those that also end
    /// an active edge of the subgrid, which keeps the fill near the surface.
    #[default]
    NearSurface,
}

/// Flood fill marks, one per subgrid vertex.
const UNSEEN: u8 = 0;
/// In V(G'), the component of the cube's corners.
const IN_COMPONENT: u8 = 1;
/// Looked at and not in V(G'): on its boundary, since only neighbours of
/// V(G') are ever looked at.
const OUTSIDE: u8 = 2;

/// Selects gradient planes cube by cube (section 9). Create one per thread:
/// it keeps scratch buffers between cubes, sized for the largest subgrid up
/// front, so selecting allocates nothing once `out` has grown.
#[derive(Debug)]
pub struct GradientSelector<'a> {
    volume: &'a Volume,
    gradients: &'a Gradients,
    isovalue: f64,
    k: usize,
    missing_region: MissingRegion,
    candidates: Vec<usize>,
    /// Flood fill marks of the subgrid vertices (`UNSEEN`, ...), indexed by
    /// `Subgrid::local`; (k + 1)^3 long for k > 3, empty for k = 3.
    marks: Vec<u8>,
    /// Flood fill work list of subgrid-local indices.
    stack: Vec<usize>,
    /// The active-cube scan of this volume at this isovalue, when known
    /// ([`crate::scan::CubeScan::config`]): the active edges of a cube are
    /// then read from its byte instead of from eight scalars.
    scan: Option<&'a CubeScan>,
}

impl<'a> GradientSelector<'a> {
    /// A selector for neighbourhood size `k` (section 11): 3 for exact
    /// gradients, 5, 7 or 9 for gradients that may be missing. Any other
    /// value gives [`Error::UnsupportedNeighbourhood`].
    pub fn new(
        volume: &'a Volume,
        gradients: &'a Gradients,
        isovalue: f64,
        k: usize,
    ) -> Result<Self> {
        check_neighbourhood(k)?;
        if gradients.len() != volume.grid().num_vertices() {
            return Err(Error::WrongLength {
                what: "gradient array",
                got: gradients.len(),
                expected: volume.grid().num_vertices(),
            });
        }
        let subgrid_vertices = if k == EXACT_GRADIENT_NEIGHBOURHOOD {
            0
        } else {
            (k + 1).pow(3)
        };
        Ok(Self {
            volume,
            gradients,
            isovalue,
            k,
            missing_region: MissingRegion::default(),
            // Every subgrid vertex enters the lists at most once.
            candidates: Vec::with_capacity(subgrid_vertices.max(64)),
            marks: vec![UNSEEN; subgrid_vertices],
            stack: Vec::with_capacity(subgrid_vertices),
            scan: None,
        })
    }

    /// Read active edges from the configuration bytes of `scan`, which must
    /// be this volume's at this isovalue.
    pub fn with_scan(mut self, scan: &'a CubeScan) -> Self {
        self.scan = Some(scan);
        self
    }

    /// Choose which missing vertices the third test of section 9 fills
    /// through (k > 3 only; k = 3 has no fill).
    pub fn with_missing_region(mut self, region: MissingRegion) -> Self {
        self.missing_region = region;
        self
    }

    /// The neighbourhood size k this selector was made for.
    pub fn neighbourhood(&self) -> usize {
        self.k
    }

    /// Replace the contents of `out` with the selected planes of cube `cube`
    /// (a cube id of the grid), sorted by vertex id, one per vertex even when
    /// the vertex ends several active edges (section 9; the module docs say
    /// which vertices each k considers).
    pub fn select(&mut self, cube: usize, out: &mut Vec<GradientPlane>) {
        if self.k == EXACT_GRADIENT_NEIGHBOURHOOD {
            self.select_exact(cube, out);
        } else {
            self.select_in_subgrid(cube, out);
        }
    }

    /// k = 3: the MergeSharp set of section 9.
    fn select_exact(&mut self, cube: usize, out: &mut Vec<GradientPlane>) {
        out.clear();
        let grid = self.volume.grid();
        let c = grid.cube_coords(cube);
        let centre = [c[0] as f64 + 0.5, c[1] as f64 + 0.5, c[2] as f64 + 0.5];
        let mut consider = |v: usize, p: [usize; 3]| {
            if let Some(plane) =
                plane_at_coords(grid, self.volume, self.gradients, self.isovalue, v, p)
            {
                if plane.meets_box(centre, PLANE_BOX_HALF_WIDTH) {
                    out.push(plane);
                }
            }
        };
        let cd = grid.cube_dims();
        let mut neighbours = [c; 7];
        let mut count = 1;
        for axis in 0..3 {
            if c[axis] > 0 {
                neighbours[count][axis] -= 1;
                count += 1;
            }
            if c[axis] + 1 < cd[axis] {
                neighbours[count][axis] += 1;
                count += 1;
            }
        }
        let neighbours = &neighbours[..count];
        // The cube's configuration byte, from the scan when known.
        let config = |n: [usize; 3]| match self.scan {
            Some(scan) => scan.config(grid.cube_index(n[0], n[1], n[2])),
            None => config_from_scalars(self.volume, self.isovalue, n),
        };
        // Every candidate lies in the 4 x 4 x 4 vertices from c - 1 to c + 2:
        // one bit each, x fastest like vertex ids, so the set bits in order
        // are the candidates sorted by id, each once however many active
        // edges it ends.
        let lo = c.map(|x| x as i64 - 1);
        let mut bits = 0u64;
        for &n in neighbours {
            let mut ends = ACTIVE_EDGE_ENDS[config(n) as usize];
            while ends != 0 {
                let corner = ends.trailing_zeros() as usize;
                ends &= ends - 1;
                let o = corner_offset(corner);
                let l: [i64; 3] = std::array::from_fn(|t| (n[t] + o[t]) as i64 - lo[t]);
                bits |= 1 << (l[0] + 4 * (l[1] + 4 * l[2]));
            }
        }
        while bits != 0 {
            let l = bits.trailing_zeros() as i64;
            bits &= bits - 1;
            let p = [l % 4, (l / 4) % 4, l / 16].map(|x| x as usize);
            let p: [usize; 3] = std::array::from_fn(|t| (lo[t] + p[t] as i64) as usize);
            consider(grid.vertex_index(p[0], p[1], p[2]), p);
        }
    }

    /// k = 5, 7, 9: section 9's three tests on the k x k x k subgrid.
    fn select_in_subgrid(&mut self, cube: usize, out: &mut Vec<GradientPlane>) {
        out.clear();
        let Self {
            volume,
            gradients,
            isovalue,
            k,
            missing_region,
            candidates,
            marks,
            stack,
            scan: _,
        } = self;
        let (volume, gradients, isovalue) = (*volume, *gradients, *isovalue);
        let grid = volume.grid();
        let c = grid.cube_coords(cube);
        let sub = Subgrid::around(volume, c, (*k - 1) / 2);
        let marks = &mut marks[..sub.num_vertices()];
        marks.fill(UNSEEN);
        stack.clear();
        candidates.clear();

        // Q_c is in G' whatever its gradients, and its vertices are
        // candidates themselves; G' grows from it through Q.
        for corner in 0..8 {
            let o = corner_offset(corner);
            let p = [
                c[0] + o[0] - sub.lo[0],
                c[1] + o[1] - sub.lo[1],
                c[2] + o[2] - sub.lo[2],
            ];
            let l = sub.local(p);
            marks[l] = IN_COMPONENT;
            stack.push(l);
            candidates.push(sub.global(p));
        }
        while let Some(l) = stack.pop() {
            let p = sub.local_coords(l);
            for axis in 0..3 {
                for q in sub.axis_neighbours(p, axis).into_iter().flatten() {
                    let m = sub.local(q);
                    if marks[m] != UNSEEN {
                        continue;
                    }
                    let v = sub.global(q);
                    let gq = [q[0] + sub.lo[0], q[1] + sub.lo[1], q[2] + sub.lo[2]];
                    let in_q = gradients.get_at(v, gq).is_none()
                        && match missing_region {
                            MissingRegion::All => true,
                            MissingRegion::NearSurface => sub.ends_active_edge(volume, isovalue, q),
                        };
                    if in_q {
                        marks[m] = IN_COMPONENT;
                        stack.push(m);
                    } else {
                        // A neighbour of V(G') outside it: on the boundary.
                        marks[m] = OUTSIDE;
                        candidates.push(v);
                    }
                }
            }
        }

        // The fill finds vertices in stack order; the output is by vertex id.
        candidates.sort_unstable();
        let centre = [c[0] as f64 + 0.5, c[1] as f64 + 0.5, c[2] as f64 + 0.5];
        for &v in candidates.iter() {
            let g = grid.vertex_coords(v);
            let p = [g[0] - sub.lo[0], g[1] - sub.lo[1], g[2] - sub.lo[2]];
            if !sub.ends_active_edge(volume, isovalue, p) {
                continue;
            }
            if let Some(plane) = plane_at(grid, volume, gradients, isovalue, v) {
                if plane.meets_box(centre, PLANE_BOX_HALF_WIDTH) {
                    out.push(plane);
                }
            }
        }
    }
}

/// The vertices of a k x k x k subgrid of cubes around a cube, clipped to the
/// grid, with subgrid-local coordinates (x fastest, like the grid).
#[derive(Debug, Clone, Copy)]
struct Subgrid {
    /// Grid coordinates of the lowest subgrid vertex.
    lo: [usize; 3],
    /// Vertices per axis.
    n: [usize; 3],
    /// Grid vertex id of `lo`.
    base: usize,
    strides: [usize; 3],
}

impl Subgrid {
    /// The cubes within `r` of cube `c` along every axis, as vertices, cut
    /// by the grid's ends and by a window's held layers.
    fn around(volume: &Volume, c: [usize; 3], r: usize) -> Self {
        let grid = volume.grid();
        let dims = grid.dims();
        let layers = volume.layer_range();
        let first = [0, 0, layers.start];
        let last = [dims[0] - 1, dims[1] - 1, layers.end - 1];
        let lo: [usize; 3] = std::array::from_fn(|a| c[a].saturating_sub(r).max(first[a]));
        let n: [usize; 3] = std::array::from_fn(|a| (c[a] + 1 + r).min(last[a]) + 1 - lo[a]);
        Self {
            lo,
            n,
            base: grid.vertex_index(lo[0], lo[1], lo[2]),
            strides: grid.vertex_strides(),
        }
    }

    fn num_vertices(&self) -> usize {
        self.n[0] * self.n[1] * self.n[2]
    }

    #[inline]
    fn local(&self, p: [usize; 3]) -> usize {
        p[0] + self.n[0] * (p[1] + self.n[1] * p[2])
    }

    #[inline]
    fn local_coords(&self, l: usize) -> [usize; 3] {
        let r = l / self.n[0];
        [l % self.n[0], r % self.n[1], r / self.n[1]]
    }

    #[inline]
    fn global(&self, p: [usize; 3]) -> usize {
        self.base + p[0] * self.strides[0] + p[1] * self.strides[1] + p[2] * self.strides[2]
    }

    /// The subgrid neighbours of local vertex `p` one step down and up `axis`.
    #[inline]
    fn axis_neighbours(&self, p: [usize; 3], axis: usize) -> [Option<[usize; 3]>; 2] {
        let down = (p[axis] > 0).then(|| {
            let mut q = p;
            q[axis] -= 1;
            q
        });
        let up = (p[axis] + 1 < self.n[axis]).then(|| {
            let mut q = p;
            q[axis] += 1;
            q
        });
        [down, up]
    }

    /// Section 9's first test, read on the subgrid's own edges so that the
    /// selection depends on nothing outside the k x k x k subgrid.
    fn ends_active_edge(&self, volume: &Volume, isovalue: f64, p: [usize; 3]) -> bool {
        let positive = |q: [usize; 3]| f64::from(volume.at(self.global(q))) >= isovalue;
        let sign = positive(p);
        (0..3).any(|axis| {
            self.axis_neighbours(p, axis)
                .into_iter()
                .flatten()
                .any(|q| positive(q) != sign)
        })
    }
}

/// Refuse neighbourhood sizes other than those of [`SUPPORTED_NEIGHBOURHOODS`].
pub fn check_neighbourhood(k: usize) -> Result<()> {
    if SUPPORTED_NEIGHBOURHOODS.contains(&k) {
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
    plane_at_coords(grid, volume, gradients, isovalue, v, grid.vertex_coords(v))
}

/// [`plane_at`] for vertex `v` at grid coordinates `p` (which must be `v`'s).
#[inline]
fn plane_at_coords(
    grid: &Grid,
    volume: &Volume,
    gradients: &Gradients,
    isovalue: f64,
    v: usize,
    p: [usize; 3],
) -> Option<GradientPlane> {
    let g = gradients.get_at(v, p)?;
    let s = grid.spacing();
    Some(GradientPlane {
        vertex: v,
        position: p.map(|x| x as f64),
        gradient: [
            f64::from(g[0]) * s[0],
            f64::from(g[1]) * s[1],
            f64::from(g[2]) * s[2],
        ],
        offset: f64::from(volume.at(v)) - isovalue,
    })
}

/// Per configuration byte (bit k set when corner k is at or above the
/// isovalue), the corners that end an active edge of the cube.
const ACTIVE_EDGE_ENDS: [u8; 256] = {
    let mut table = [0u8; 256];
    let mut config = 0;
    while config < 256 {
        let mut e = 0;
        while e < 12 {
            let (lo, hi) = edge_corners(e);
            if (config >> lo) & 1 != (config >> hi) & 1 {
                table[config] |= (1 << lo) | (1 << hi);
            }
            e += 1;
        }
        config += 1;
    }
    table
};

/// The configuration byte of cube `c` (grid coordinates of its lowest
/// corner) as the active-cube scan makes it: bit k set when corner k is at
/// or above the isovalue; 0 (inactive) for a cube outside the held layers.
fn config_from_scalars(volume: &Volume, isovalue: f64, c: [usize; 3]) -> u8 {
    if !volume.cube_layer_range().contains(&c[2]) {
        return 0;
    }
    let grid = volume.grid();
    let base = grid.vertex_index(c[0], c[1], c[2]);
    let s = grid.vertex_strides();
    (0..8).fold(0u8, |config, corner| {
        let o = corner_offset(corner);
        let v = base + o[0] * s[0] + o[1] * s[1] + o[2] * s[2];
        config | (u8::from(f64::from(volume.at(v)) >= isovalue) << corner)
    })
}
