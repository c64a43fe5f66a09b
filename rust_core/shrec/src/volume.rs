//! Scalar volumes and per-vertex gradients.

use crate::error::{Error, Result};
use crate::grid::Grid;

/// A gradient whose magnitude is at most this counts as missing: reliable
/// gradient files mark rejected vertices with a zero vector.
pub const MISSING_GRADIENT_MAGNITUDE: f32 = 0.001;

/// Scalars sampled at grid vertices, x fastest.
///
/// A volume holds either every vertex layer of its grid or a window of
/// consecutive z layers ([`Volume::layers`]). A window keeps the whole
/// grid's geometry, so cube ids and unit-grid coordinates in it are those of
/// the whole grid and every computation on a cube is bit for bit the one
/// the whole volume gives, as long as it reads only held layers: this is
/// what blocked extraction ([`crate::blocks`]) rests on.
#[derive(Debug, Clone, PartialEq)]
pub struct Volume {
    grid: Grid,
    values: Vec<f32>,
    /// The first vertex layer held (0 for a whole volume).
    first_layer: usize,
}

impl Volume {
    pub fn new(grid: Grid, values: Vec<f32>) -> Result<Self> {
        if values.len() != grid.num_vertices() {
            return Err(Error::WrongLength {
                what: "scalar array",
                got: values.len(),
                expected: grid.num_vertices(),
            });
        }
        Ok(Self {
            grid,
            values,
            first_layer: 0,
        })
    }

    /// The vertex layers `first_layer..` of `grid` (at least two, within the
    /// grid), `values` x fastest as in a whole volume.
    pub fn layers(grid: Grid, first_layer: usize, values: Vec<f32>) -> Result<Self> {
        let [nx, ny, nz] = grid.dims();
        let layer = nx * ny;
        let n = values.len() / layer;
        if values.len() % layer != 0 || n < 2 || first_layer + n > nz {
            return Err(Error::BadWindow {
                first: first_layer,
                values: values.len(),
                layer,
                layers: nz,
            });
        }
        Ok(Self {
            grid,
            values,
            first_layer,
        })
    }

    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The held values, starting with vertex [`Self::first_vertex`].
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    pub fn into_values(self) -> Vec<f32> {
        self.values
    }

    /// Grid id of the first held vertex: vertex `v` is `values()[v - first_vertex()]`.
    #[inline]
    pub fn first_vertex(&self) -> usize {
        self.first_layer * self.grid.dims()[0] * self.grid.dims()[1]
    }

    /// The vertex layers held.
    pub fn layer_range(&self) -> std::ops::Range<usize> {
        let [nx, ny, _] = self.grid.dims();
        self.first_layer..self.first_layer + self.values.len() / (nx * ny)
    }

    /// The cube layers whose eight corners are held.
    pub fn cube_layer_range(&self) -> std::ops::Range<usize> {
        let l = self.layer_range();
        l.start..l.end - 1
    }

    /// Whether every layer of the grid is held.
    pub fn is_whole(&self) -> bool {
        self.values.len() == self.grid.num_vertices()
    }

    /// The scalar at grid vertex `v`, which must be held.
    #[inline]
    pub fn at(&self, v: usize) -> f32 {
        self.values[v - self.first_vertex()]
    }

    #[inline]
    pub fn value(&self, i: usize, j: usize, k: usize) -> f32 {
        self.at(self.grid.vertex_index(i, j, k))
    }

    /// Smallest and largest scalar, or an error naming the first non-finite one.
    pub fn range(&self) -> Result<(f32, f32)> {
        use rayon::prelude::*;
        const CHUNK: usize = 1 << 16;
        // Min and max are exact, so the result does not depend on how the
        // chunks are shared out.
        let r = self
            .values
            .par_chunks(CHUNK)
            .enumerate()
            .map(|(c, chunk)| ScalarRange::of(chunk, c * CHUNK))
            .reduce(ScalarRange::default, ScalarRange::join);
        self.checked(r)
    }

    /// The range `r` of all the held scalars, or the error naming its first
    /// non-finite one.
    pub(crate) fn checked(&self, r: ScalarRange) -> Result<(f32, f32)> {
        if let Some(v) = r.first_bad {
            let [i, j, k] = self.grid.vertex_coords(v + self.first_vertex());
            return Err(Error::NonFiniteScalar {
                i,
                j,
                k,
                value: self.values[v],
            });
        }
        Ok((r.lo, r.hi))
    }
}

/// Smallest and largest of some scalars, and the position (among all held
/// scalars) of the first non-finite one.
#[derive(Debug, Clone, Copy)]
pub(crate) struct ScalarRange {
    pub lo: f32,
    pub hi: f32,
    pub first_bad: Option<usize>,
}

impl Default for ScalarRange {
    fn default() -> Self {
        Self {
            lo: f32::INFINITY,
            hi: f32::NEG_INFINITY,
            first_bad: None,
        }
    }
}

impl ScalarRange {
    /// The range of `values`, which start at position `at`.
    pub fn of(values: &[f32], at: usize) -> Self {
        // Eight lanes without a branch, which the compiler turns into vector
        // instructions.
        const LANES: usize = 8;
        let (mut lo, mut hi) = ([f32::INFINITY; LANES], [f32::NEG_INFINITY; LANES]);
        let mut finite = [true; LANES];
        let mut lanes = values.chunks_exact(LANES);
        for block in &mut lanes {
            for t in 0..LANES {
                lo[t] = lo[t].min(block[t]);
                hi[t] = hi[t].max(block[t]);
                finite[t] &= block[t].is_finite();
            }
        }
        for &s in lanes.remainder() {
            lo[0] = lo[0].min(s);
            hi[0] = hi[0].max(s);
            finite[0] &= s.is_finite();
        }
        let first_bad = if finite.iter().all(|&x| x) {
            None
        } else {
            values.iter().position(|s| !s.is_finite()).map(|i| at + i)
        };
        Self {
            lo: lo.iter().copied().fold(f32::INFINITY, f32::min),
            hi: hi.iter().copied().fold(f32::NEG_INFINITY, f32::max),
            first_bad,
        }
    }

    pub fn join(self, other: Self) -> Self {
        let first_bad = match (self.first_bad, other.first_bad) {
            (Some(x), Some(y)) => Some(x.min(y)),
            (x, y) => x.or(y),
        };
        Self {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
            first_bad,
        }
    }
}

/// One gradient per grid vertex, x fastest. Zero (or tiny) vectors mean
/// "missing".
///
/// Either dense (every vertex stored) or banded: stored only in the bricks
/// of [`BRICK`]^3 vertices near the surface, every other vertex missing.
/// Reliable gradients for an extraction are banded
/// ([`crate::gradient::reliable_gradients_near`]): only the vertices within
/// reach of an active cube are ever read, and a dense array of a 512^3 scan
/// alone is 1.6 GB.
#[derive(Debug, Clone, PartialEq)]
pub struct Gradients {
    /// Vertex dimensions of the whole grid.
    dims: [usize; 3],
    /// The first vertex layer stored and the vertex dimensions of what is
    /// stored (the whole grid but for gradients of a window, see
    /// [`Gradients::into_layers`]); every vertex outside is missing.
    first_layer: usize,
    stored_dims: [usize; 3],
    storage: Storage,
}

/// Side of the bricks of banded gradients, in vertices.
pub const BRICK: usize = 4;
pub(crate) const BRICK_VERTICES: usize = BRICK * BRICK * BRICK;
const NO_BRICK: u32 = u32::MAX;

#[derive(Debug, Clone, PartialEq)]
enum Storage {
    Dense(Vec<[f32; 3]>),
    Banded {
        /// Bricks per axis.
        bricks: [usize; 3],
        /// Per brick, its place in `values` (in bricks), or [`NO_BRICK`].
        slot: Vec<u32>,
        /// [`BRICK_VERTICES`] gradients per stored brick, x fastest within it.
        values: Vec<[f32; 3]>,
    },
}

/// The bricks of banded gradients on a grid of `dims` vertices, per axis.
pub(crate) fn brick_dims(dims: [usize; 3]) -> [usize; 3] {
    dims.map(|n| n.div_ceil(BRICK))
}

impl Gradients {
    pub fn new(grid: &Grid, values: Vec<[f32; 3]>) -> Result<Self> {
        if values.len() != grid.num_vertices() {
            return Err(Error::WrongLength {
                what: "gradient array",
                got: values.len(),
                expected: grid.num_vertices(),
            });
        }
        Ok(Self {
            dims: grid.dims(),
            first_layer: 0,
            stored_dims: grid.dims(),
            storage: Storage::Dense(values),
        })
    }

    /// Banded gradients: `present` lists the stored bricks (ids x fastest
    /// over [`brick_dims`], increasing) and `values` holds
    /// [`BRICK_VERTICES`] gradients for each, vertex (i, j, k) of brick
    /// (bx, by, bz) at offset (i - BRICK bx) + BRICK ((j - BRICK by) + BRICK
    /// (k - BRICK bz)); places past the grid's end are ignored.
    pub(crate) fn banded(grid: &Grid, present: &[usize], values: Vec<[f32; 3]>) -> Self {
        let bricks = brick_dims(grid.dims());
        let mut slot = vec![NO_BRICK; bricks[0] * bricks[1] * bricks[2]];
        for (s, &b) in present.iter().enumerate() {
            slot[b] = s as u32;
        }
        debug_assert_eq!(values.len(), present.len() * BRICK_VERTICES);
        Self {
            dims: grid.dims(),
            first_layer: 0,
            stored_dims: grid.dims(),
            storage: Storage::Banded {
                bricks,
                slot,
                values,
            },
        }
    }

    /// Banded gradients from outside the crate (a distance field computed
    /// only near a surface): `bricks` lists the stored bricks of
    /// [`BRICK`]^3 vertices by id (x fastest over the grid's
    /// `dims.div_ceil(BRICK)` bricks per axis), strictly increasing, and
    /// `values` holds [`BRICK`]^3 vectors per listed brick in the layout of
    /// [`Self::banded`].
    pub fn from_bricks(grid: &Grid, bricks: &[usize], values: Vec<[f32; 3]>) -> Result<Self> {
        let total: usize = brick_dims(grid.dims()).iter().product();
        let sorted = bricks.windows(2).all(|w| w[0] < w[1]);
        if !sorted || bricks.last().is_some_and(|&b| b >= total) {
            return Err(Error::WrongLength {
                what: "brick list (increasing ids within the grid)",
                got: bricks.len(),
                expected: total,
            });
        }
        if values.len() != bricks.len() * BRICK_VERTICES {
            return Err(Error::WrongLength {
                what: "banded gradient array",
                got: values.len(),
                expected: bricks.len() * BRICK_VERTICES,
            });
        }
        Ok(Self::banded(grid, bricks, values))
    }

    /// Number of grid vertices covered (stored or not).
    pub fn len(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether only the bricks near the surface are stored.
    pub fn is_banded(&self) -> bool {
        matches!(self.storage, Storage::Banded { .. })
    }

    /// One vector per grid vertex, x fastest: borrowed when dense; for banded
    /// gradients a dense copy with zero vectors outside the band.
    pub fn values(&self) -> std::borrow::Cow<'_, [[f32; 3]]> {
        match &self.storage {
            Storage::Dense(v) if self.stored_dims == self.dims => std::borrow::Cow::Borrowed(v),
            _ => {
                let first = self.first_layer * self.dims[0] * self.dims[1];
                let stored = self.stored_dims.iter().product::<usize>();
                std::borrow::Cow::Owned(
                    (0..self.len())
                        .map(|v| match v.checked_sub(first) {
                            Some(l) if l < stored => self.raw(l),
                            _ => [0.0; 3],
                        })
                        .collect(),
                )
            }
        }
    }

    /// Gradients computed on a window of `grid` (a grid of the same x and y
    /// dimensions and as many z layers as the window) placed at vertex layer
    /// `first_layer` of `grid`; vertices outside the window are missing.
    pub fn into_layers(self, grid: &Grid, first_layer: usize) -> Result<Self> {
        let d = grid.dims();
        let s = self.stored_dims;
        if self.first_layer != 0 || s[0] != d[0] || s[1] != d[1] || first_layer + s[2] > d[2] {
            return Err(Error::BadWindow {
                first: first_layer,
                values: s[0] * s[1] * s[2],
                layer: d[0] * d[1],
                layers: d[2],
            });
        }
        Ok(Self {
            dims: d,
            first_layer,
            ..self
        })
    }

    /// The stored vectors of dense gradients (of the stored layers), or
    /// `None` for banded ones.
    pub(crate) fn into_dense(self) -> Option<Vec<[f32; 3]>> {
        match self.storage {
            Storage::Dense(v) => Some(v),
            Storage::Banded { .. } => None,
        }
    }

    /// The vertex layers stored.
    pub fn layer_range(&self) -> std::ops::Range<usize> {
        self.first_layer..self.first_layer + self.stored_dims[2]
    }

    /// The stored vector at vertex `v` (zero outside the band).
    #[inline]
    fn raw(&self, v: usize) -> [f32; 3] {
        match &self.storage {
            Storage::Dense(values) => values[v],
            Storage::Banded { .. } => {
                let [nx, ny, _] = self.stored_dims;
                let (i, r) = (v % nx, v / nx);
                self.raw_at(v, [i, r % ny, r / ny])
            }
        }
    }

    /// [`Self::raw`] where the caller knows the vertex's coordinates `c`,
    /// which spares the banded storage two divisions per lookup.
    #[inline]
    fn raw_at(&self, v: usize, c: [usize; 3]) -> [f32; 3] {
        match &self.storage {
            Storage::Dense(values) => values[v],
            Storage::Banded {
                bricks,
                slot,
                values,
            } => {
                let [i, j, k] = c;
                let b = i / BRICK + bricks[0] * (j / BRICK + bricks[1] * (k / BRICK));
                match slot.get(b) {
                    Some(&s) if s != NO_BRICK => {
                        let local = i % BRICK + BRICK * (j % BRICK + BRICK * (k % BRICK));
                        values[s as usize * BRICK_VERTICES + local]
                    }
                    _ => [0.0; 3],
                }
            }
        }
    }

    /// The gradient at vertex `v`, or `None` when it is missing (including
    /// non-finite vectors, which carry no direction).
    #[inline]
    pub fn get(&self, v: usize) -> Option<[f32; 3]> {
        let first = self.first_layer * self.dims[0] * self.dims[1];
        let [sx, sy, sz] = self.stored_dims;
        let local = v.checked_sub(first).filter(|&l| l < sx * sy * sz)?;
        Self::present(self.raw(local))
    }

    /// [`Self::get`] for vertex `v` at grid coordinates `c` (which must be
    /// `v`'s).
    #[inline]
    pub fn get_at(&self, v: usize, c: [usize; 3]) -> Option<[f32; 3]> {
        debug_assert_eq!(
            v,
            c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2]),
            "coordinates of another vertex"
        );
        if self.first_layer == 0 && self.stored_dims[2] == self.dims[2] {
            return Self::present(self.raw_at(v, c));
        }
        let z = c[2].checked_sub(self.first_layer)?;
        if z >= self.stored_dims[2] {
            return None;
        }
        let first = self.first_layer * self.dims[0] * self.dims[1];
        Self::present(self.raw_at(v - first, [c[0], c[1], z]))
    }

    /// Refuses gradients a user gave when not one stored vector is present
    /// (see [`Self::get`]): a gradient volume of zero vectors is more likely
    /// the wrong file or array than a field without direction. Computed
    /// gradients are not checked: reliable ones can rightly be all missing
    /// on a small solid that is nothing but edges. Stops at the first
    /// present vector, so it costs nothing on real gradients.
    pub fn check_usable(&self) -> Result<()> {
        let values = match &self.storage {
            Storage::Dense(v) => v,
            Storage::Banded { values, .. } => values,
        };
        if values.iter().any(|&g| Self::present(g).is_some()) {
            Ok(())
        } else {
            Err(Error::NoUsableGradients)
        }
    }

    #[inline]
    fn present(g: [f32; 3]) -> Option<[f32; 3]> {
        let m2 = g[0] * g[0] + g[1] * g[1] + g[2] * g[2];
        if m2.is_finite() && m2 > MISSING_GRADIENT_MAGNITUDE * MISSING_GRADIENT_MAGNITUDE {
            Some(g)
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_is_exact_and_names_the_first_non_finite_scalar() {
        // 131,103 vertices: two whole chunks of 65,536 and a short third,
        // with a remainder of 7 after the lanes of eight.
        let grid = Grid::new([131, 91, 11], [1.0; 3], [0.0; 3]).unwrap();
        let n = grid.num_vertices();
        let values: Vec<f32> = (0..n)
            .map(|v| ((v as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15) >> 40) as f32 - 8e6)
            .collect();
        let lo = values.iter().copied().fold(f32::INFINITY, f32::min);
        let hi = values.iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let volume = Volume::new(grid, values.clone()).unwrap();
        assert_eq!(volume.range().unwrap(), (lo, hi));
        let (_, scanned) = crate::scan::CubeScan::new_with_range(&volume, 0.0);
        assert_eq!(scanned.unwrap(), (lo, hi));
        // The extremes in the remainder of the last chunk.
        let mut ends = values.clone();
        ends[n - 1] = 1e9;
        ends[n - 2] = -1e9;
        assert_eq!(
            Volume::new(grid, ends).unwrap().range().unwrap(),
            (-1e9, 1e9)
        );
        // Non-finite values in a lane, in the remainder, in two chunks: the
        // first by id is named.
        for (bad, first) in [
            (vec![(70_000, f32::NAN)], 70_000),
            (vec![(n - 3, f32::INFINITY)], n - 3),
            (vec![(100_000, f32::NEG_INFINITY), (9, f32::NAN)], 9),
            (vec![(65_535, f32::NAN), (65_536, f32::NAN)], 65_535),
            // In the last vertex layer, which only the last slab reads.
            (vec![(n - 131 * 91 + 5, f32::NAN)], n - 131 * 91 + 5),
        ] {
            let mut v = values.clone();
            for &(at, x) in &bad {
                v[at] = x;
            }
            let volume = Volume::new(grid, v).unwrap();
            let [i, j, k] = grid.vertex_coords(first);
            // The scan's range, layer by layer, says the same.
            let (_, scanned) = crate::scan::CubeScan::new_with_range(&volume, 0.0);
            assert_eq!(format!("{scanned:?}"), format!("{:?}", volume.range()));
            match volume.range() {
                Err(Error::NonFiniteScalar {
                    i: a, j: b, k: c, ..
                }) => {
                    assert_eq!([a, b, c], [i, j, k], "{bad:?}")
                }
                other => panic!("{bad:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn banded_gradients_read_their_bricks_and_nothing_else() {
        // 6 x 5 x 3 vertices: 2 x 2 x 1 bricks, the last ones cut by the
        // grid's end. Store brick 1 (x 4..5, y 0..3) only.
        let grid = Grid::new([6, 5, 3], [1.0; 3], [0.0; 3]).unwrap();
        let mut values = vec![[0.0f32; 3]; BRICK_VERTICES];
        let at = |i: usize, j: usize, k: usize| (i - 4) + BRICK * (j + BRICK * k);
        values[at(5, 2, 1)] = [1.0, 2.0, 3.0];
        values[at(4, 0, 0)] = [0.0, 0.0, 1e-9];
        let g = Gradients::banded(&grid, &[1], values);
        assert!(g.is_banded());
        assert_eq!(g.len(), 90);
        assert_eq!(g.get(grid.vertex_index(5, 2, 1)), Some([1.0, 2.0, 3.0]));
        // A stored tiny vector is missing, as in dense storage.
        assert_eq!(g.get(grid.vertex_index(4, 0, 0)), None);
        // Outside the stored brick: missing.
        assert_eq!(g.get(grid.vertex_index(1, 2, 1)), None);
        assert_eq!(g.get(grid.vertex_index(5, 4, 2)), None);
        let dense = g.values();
        assert_eq!(dense.len(), 90);
        let nonzero: Vec<usize> = (0..90).filter(|&v| dense[v] != [0.0; 3]).collect();
        assert_eq!(
            nonzero,
            vec![grid.vertex_index(4, 0, 0), grid.vertex_index(5, 2, 1)]
        );
        let as_dense = Gradients::new(&grid, dense.into_owned()).unwrap();
        for v in 0..90 {
            assert_eq!(as_dense.get(v), g.get(v));
        }
    }

    #[test]
    fn a_window_reads_its_layers_by_whole_grid_ids() {
        let grid = Grid::new([3, 2, 6], [1.0; 3], [0.0; 3]).unwrap();
        let all: Vec<f32> = (0..36).map(|v| v as f32).collect();
        let w = Volume::layers(grid, 2, all[12..30].to_vec()).unwrap();
        assert_eq!(w.layer_range(), 2..5);
        assert_eq!(w.cube_layer_range(), 2..4);
        assert!(!w.is_whole());
        assert_eq!(w.first_vertex(), 12);
        assert_eq!(w.at(grid.vertex_index(1, 1, 4)), 28.0);
        assert_eq!(w.value(2, 0, 2), 14.0);
        assert_eq!(w.range().unwrap(), (12.0, 29.0));
        let e = Volume::layers(grid, 5, all[..12].to_vec()).unwrap_err();
        assert_eq!(
            e.to_string(),
            "a window of 12 scalars from layer 5 is not at least two whole layers of 6 vertices within the grid's 6"
        );
        assert!(Volume::layers(grid, 0, all[..6].to_vec()).is_err());

        // Gradients of the window's own grid, placed at its layers.
        let local = Grid::new([3, 2, 3], [1.0; 3], [0.0; 3]).unwrap();
        let g = Gradients::new(&local, vec![[1.0, 0.0, 0.0]; 18]).unwrap();
        let g = g.into_layers(&grid, 2).unwrap();
        assert_eq!(g.len(), 36);
        assert_eq!(g.layer_range(), 2..5);
        assert_eq!(g.get(11), None);
        assert_eq!(g.get(12), Some([1.0, 0.0, 0.0]));
        assert_eq!(g.get_at(29, [2, 1, 4]), Some([1.0, 0.0, 0.0]));
        assert_eq!(g.get_at(30, [0, 0, 5]), None);
        assert_eq!(g.values().iter().filter(|v| v[0] == 1.0).count(), 18);
        let g = Gradients::new(&local, vec![[1.0, 0.0, 0.0]; 18]).unwrap();
        assert!(g.into_layers(&grid, 4).is_err());
    }
}
