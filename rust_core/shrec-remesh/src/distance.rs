//! The signed distance of a surface sampled on a grid, with its exact
//! gradient, in a narrow band.
//!
//! Within `band` of the surface every vertex gets its true distance, the
//! unit direction from its closest surface point as gradient, and the sign
//! of its side of the surface (negative inside, so the solid is below the
//! isovalue 0), from generalized winding numbers as described below. The distances come from scanning each triangle
//! over the vertices within `band` of it, as mesh-to-level-set converters
//! do: no vertex outside the band is ever touched, and a vertex in the band
//! is compared only with the triangles that reach it.
//!
//! Outside the band the value is `+band` or `-band`, whichever side the
//! vertex is on, and the gradient is missing: SHREC reads gradients only
//! around active cubes, and the band covers their neighbourhood.
//!
//! Sides take far fewer winding numbers than vertices. For a closed mesh
//! (every edge with two triangles) the winding number is an integer off the
//! surface, so the vertices fall into components that cannot cross the
//! surface, each with one query (see `Context::sides_of_closed`). Along each
//! grid row, an open mesh's winding number varies
//! smoothly across its holes, so every band vertex gets its own; a run of
//! vertices outside the band cannot cross the surface (every step is
//! shorter than the band's width), so it is on the side of the band
//! vertices at its ends, and where its two ends disagree (the winding number
//! crosses one half away from the surface, capping a hole) each vertex of
//! the run gets its own winding number. The grid's boundary counts as
//! outside; runs that reach it are also checked at every
//! [`OPEN_RUN_STRIDE`]-th vertex.
//!
//! The grid is processed in slabs of [`SLAB_LAYERS`] vertex layers (whole
//! bricks of the banded gradients) in parallel; each slab visits its triangles in input order and
//! keeps a closer triangle only when strictly closer, so ties go to the
//! lowest triangle index and the field is the same bytes for any number of
//! threads.

use crate::error::{Error, Result};
use crate::geometry::{dot, norm, sub, P3};
use crate::surface::Surface;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use shrec::volume::BRICK;
use shrec::{Gradients, Grid, Progress, Volume};
use std::time::Instant;

/// Along a run of an open mesh's vertices outside the band that reaches
/// the grid boundary, the winding number is checked at every this-many
/// vertices (and at its last one); where one of them is inside, every vertex
/// of the run gets its own.
pub const OPEN_RUN_STRIDE: usize = 8;

/// Vertex layers per slab: two brick layers. The slab reads one more layer
/// on each side, which thinner slabs pay more for (fandisk at 200 cubes, 2
/// threads: 0.52 to 0.57 s of distance field with one brick layer, 0.44 to
/// 0.49 s with two).
pub const SLAB_LAYERS: usize = 2 * BRICK;

/// Below this fraction of the finest spacing, a vertex is on the surface: it
/// has no gradient direction of its own, and its value is exactly 0 (on the
/// outside, as the solid is below 0) instead of a rounding error of either
/// sign, so that a vertex plane lying in a face gives that face, not a
/// zigzag through it.
const ON_SURFACE: f64 = 1e-9;

/// Counts and time of one distance field.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DistanceStats {
    pub dims: [usize; 3],
    /// Half-width of the band in cubes of the finest spacing.
    pub band_cubes: f64,
    /// Vertices within the band (with a true distance).
    pub band_vertices: usize,
    /// Winding numbers evaluated.
    pub winding_queries: usize,
    /// Vertices inside the solid.
    pub inside_vertices: usize,
    pub seconds: f64,
    /// Time spent scanning triangles over their vertices (the distances),
    /// summed over the threads.
    pub scan_thread_seconds: f64,
}

/// A signed distance field and its gradients on one grid.
#[derive(Debug, Clone)]
pub struct DistanceField {
    pub volume: Volume,
    pub gradients: Gradients,
    pub stats: DistanceStats,
}

/// The signed distance of `surface` on `grid` within `band_cubes` cubes of
/// the finest spacing (see the module documentation).
pub fn signed_distance(
    surface: &Surface,
    grid: &Grid,
    band_cubes: f64,
    progress: &mut dyn Progress,
) -> Result<DistanceField> {
    if !(band_cubes.is_finite() && band_cubes >= 1.0) {
        return Err(Error::BadBand { value: band_cubes });
    }
    let start = Instant::now();
    let [nx, ny, nz] = grid.dims();
    let layer = nx * ny;
    let slabs = nz.div_ceil(SLAB_LAYERS);
    let band = band_cubes * grid.finest_spacing();
    let ctx = Context {
        surface,
        grid,
        band,
        buckets: Buckets::new(surface, grid, band, slabs),
    };
    let mut values = vec![0.0f32; nx * ny * nz];
    let mut outs: Vec<SlabOut> = Vec::with_capacity(slabs);
    // Slabs go in batches between progress reports; the batches only decide
    // when a report is made, never what a slab computes.
    let batch = (2 * rayon::current_num_threads()).max(1);
    for first in (0..slabs).step_by(batch) {
        if !progress.report("distance field", first as f64 / slabs as f64) {
            return Err(shrec::Error::Cancelled.into());
        }
        let last = (first + batch).min(slabs);
        let chunk = &mut values
            [first * SLAB_LAYERS * layer..(last * SLAB_LAYERS * layer).min(nx * ny * nz)];
        let done: Vec<SlabOut> = chunk
            .par_chunks_mut(SLAB_LAYERS * layer)
            .enumerate()
            .map(|(q, vals)| ctx.slab(first + q, vals))
            .collect();
        outs.extend(done);
    }
    progress.report("distance field", 1.0);
    let mut stats = DistanceStats {
        dims: grid.dims(),
        band_cubes,
        ..DistanceStats::default()
    };
    let mut bricks = Vec::new();
    let mut grads = Vec::with_capacity(outs.iter().map(|o| o.gradients.len()).sum());
    for o in outs {
        stats.band_vertices += o.band;
        stats.winding_queries += o.queries;
        stats.inside_vertices += o.inside;
        stats.scan_thread_seconds += o.scan_seconds;
        bricks.extend(o.bricks);
        grads.extend(o.gradients);
    }
    let gradients = Gradients::from_bricks(grid, &bricks, grads)?;
    let volume = Volume::new(*grid, values)?;
    stats.seconds = start.elapsed().as_secs_f64();
    Ok(DistanceField {
        volume,
        gradients,
        stats,
    })
}

/// Per slab, the triangles whose band reaches one of its vertex layers, in
/// input order (compressed rows).
struct Buckets {
    offsets: Vec<usize>,
    ids: Vec<u32>,
}

impl Buckets {
    fn new(surface: &Surface, grid: &Grid, band: f64, slabs: usize) -> Self {
        let nz = grid.dims()[2];
        let (oz, hz) = (grid.origin()[2], grid.spacing()[2]);
        let span: Vec<(usize, usize)> = surface
            .triangles
            .par_iter()
            .map(|t| {
                let lo = t.a[2].min(t.b[2]).min(t.c[2]) - band;
                let hi = t.a[2].max(t.b[2]).max(t.c[2]) + band;
                // Slab s reads layers s L - 1 ..= s L + L (one beyond its own
                // on each side, see `Context::slab`).
                match layer_range(lo, hi, oz, hz, nz) {
                    (ka, Some(kb)) => (
                        ka.saturating_sub(SLAB_LAYERS).div_ceil(SLAB_LAYERS),
                        ((kb + 1) / SLAB_LAYERS + 1).min(slabs),
                    ),
                    (_, None) => (0, 0),
                }
            })
            .collect();
        let mut offsets = vec![0usize; slabs + 1];
        for &(s0, s1) in &span {
            for s in s0..s1 {
                offsets[s + 1] += 1;
            }
        }
        for s in 0..slabs {
            offsets[s + 1] += offsets[s];
        }
        let mut next = offsets.clone();
        let mut ids = vec![0u32; offsets[slabs]];
        for (t, &(s0, s1)) in span.iter().enumerate() {
            for s in s0..s1 {
                ids[next[s]] = t as u32;
                next[s] += 1;
            }
        }
        Self { offsets, ids }
    }

    fn of(&self, slab: usize) -> &[u32] {
        &self.ids[self.offsets[slab]..self.offsets[slab + 1]]
    }
}

/// The grid indices `k0..=k1` (clamped to `0..n`) of the positions
/// `origin + k step` within `[lo, hi]`, widened by a rounding's worth so no
/// vertex at the very edge is lost (an extra one is only tested in vain);
/// `k1` is `None` when the range misses the grid.
fn layer_range(lo: f64, hi: f64, origin: f64, step: f64, n: usize) -> (usize, Option<usize>) {
    let a = ((lo - origin) / step).floor();
    let b = ((hi - origin) / step).ceil();
    if !(b >= 0.0 && a <= (n - 1) as f64) {
        return (0, None);
    }
    (a.max(0.0) as usize, Some(b.min((n - 1) as f64) as usize))
}

/// A convex polygon of at most [`Polygon::MAX`] corners: a triangle clipped
/// by axis-aligned slabs.
#[derive(Clone, Copy)]
struct Polygon {
    corners: [P3; Polygon::MAX],
    len: usize,
}

impl Polygon {
    /// A triangle cut by two slabs (four planes) has at most 3 + 4 corners.
    const MAX: usize = 8;

    fn of(t: &crate::geometry::Triangle) -> Self {
        let mut corners = [[0.0; 3]; Self::MAX];
        corners[..3].copy_from_slice(&[t.a, t.b, t.c]);
        Self { corners, len: 3 }
    }

    /// The part with `lo <= p[axis] <= hi`.
    fn clip(&self, axis: usize, lo: f64, hi: f64) -> Self {
        self.clip_half(axis, lo, 1.0).clip_half(axis, hi, -1.0)
    }

    /// The part with `side * (p[axis] - at) >= 0` (Sutherland-Hodgman).
    fn clip_half(&self, axis: usize, at: f64, side: f64) -> Self {
        let mut out = Self {
            corners: [[0.0; 3]; Self::MAX],
            len: 0,
        };
        let n = self.len;
        for e in 0..n {
            let (p, q) = (self.corners[e], self.corners[(e + 1) % n]);
            let (dp, dq) = (side * (p[axis] - at), side * (q[axis] - at));
            if dp >= 0.0 {
                out.push(p);
            }
            if (dp >= 0.0) != (dq >= 0.0) {
                let t = dp / (dp - dq);
                let mut x = [0.0; 3];
                for a in 0..3 {
                    x[a] = p[a] + t * (q[a] - p[a]);
                }
                // Exactly on the plane, whatever the rounding of t.
                x[axis] = at;
                out.push(x);
            }
        }
        out
    }

    fn push(&mut self, p: P3) {
        // A convex polygon clipped by a plane gains at most one corner, so
        // MAX is never reached by the two slabs' four planes.
        if self.len < Self::MAX {
            self.corners[self.len] = p;
            self.len += 1;
        }
    }

    /// The range of the corners along `axis`, `None` when empty.
    fn extent(&self, axis: usize) -> Option<(f64, f64)> {
        let c = &self.corners[..self.len];
        let first = c.first()?;
        Some(c.iter().fold((first[axis], first[axis]), |(lo, hi), p| {
            (lo.min(p[axis]), hi.max(p[axis]))
        }))
    }
}

/// Union-find over `0..n` with path halving and union by size.
struct DisjointSets {
    parent: Vec<u32>,
    size: Vec<u32>,
}

impl DisjointSets {
    fn new(n: usize) -> Self {
        Self {
            parent: (0..n as u32).collect(),
            size: vec![1; n],
        }
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let up = self.parent[self.parent[x as usize] as usize];
            self.parent[x as usize] = up;
            x = up;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        let (big, small) = if self.size[a as usize] >= self.size[b as usize] {
            (a, b)
        } else {
            (b, a)
        };
        self.parent[small as usize] = big;
        self.size[big as usize] += self.size[small as usize];
    }
}

/// Which side of the surface a vertex is on.
#[derive(Clone, Copy, PartialEq)]
enum Side {
    Outside,
    Inside,
}

struct Context<'a> {
    surface: &'a Surface,
    grid: &'a Grid,
    band: f64,
    buckets: Buckets,
}

/// What one slab adds to the gradients and the counts.
struct SlabOut {
    /// Ids of the bricks with at least one gradient, increasing.
    bricks: Vec<usize>,
    gradients: Vec<[f32; 3]>,
    band: usize,
    queries: usize,
    inside: usize,
    scan_seconds: f64,
}

impl Context<'_> {
    fn position(&self, i: usize, j: usize, k: usize) -> P3 {
        self.grid.position(i, j, k)
    }

    /// Slab `s`: its vertex layers' values into `values`, its bricks'
    /// gradients returned.
    fn slab(&self, s: usize, values: &mut [f32]) -> SlabOut {
        let [nx, ny, nz] = self.grid.dims();
        let layer = nx * ny;
        let own_layers = values.len() / layer;
        let k0 = s * SLAB_LAYERS;
        // The slab's layers and one more on each side, read only to join
        // the components of `sides_of_closed` across the slab's faces.
        let e0 = k0.saturating_sub(1);
        let layers = (k0 + own_layers + 1).min(nz) - e0;
        let own = (k0 - e0) * layer..(k0 - e0 + own_layers) * layer;
        // Squared distance and triangle of the closest triangle so far.
        let mut best = vec![(f64::INFINITY, u32::MAX); layers * layer];
        let scan = Instant::now();
        for &t in self.buckets.of(s) {
            self.scan_triangle(t, e0, layers, &mut best);
        }
        let scan_seconds = scan.elapsed().as_secs_f64();
        let band2 = self.band * self.band;
        let mut out = SlabOut {
            bricks: Vec::new(),
            gradients: Vec::new(),
            band: 0,
            queries: 0,
            inside: 0,
            scan_seconds,
        };
        // Distance and closest surface point of each band vertex; infinite
        // distance outside the band.
        let mut dist = vec![f64::INFINITY; best.len()];
        let mut closest = vec![[0.0f64; 3]; best.len()];
        for (idx, &(d2, t)) in best.iter().enumerate() {
            if d2 <= band2 {
                let p = self.vertex(e0, idx);
                let q = self.surface.triangles[t as usize].closest_point(p);
                dist[idx] = norm(sub(p, q));
                closest[idx] = q;
            }
        }
        drop(best);
        out.band = dist[own.clone()].iter().filter(|d| d.is_finite()).count();
        let mut side = vec![Side::Outside; dist.len()];
        if self.surface.stats.is_closed() {
            self.sides_of_closed(e0, layers, own.clone(), &dist, &mut side, &mut out);
        } else {
            for idx in own.clone() {
                if dist[idx].is_finite() {
                    out.queries += 1;
                    side[idx] = self.side_at(self.vertex(e0, idx));
                }
            }
            let (d, sd) = (&dist[own.clone()], &mut side[own.clone()]);
            self.sides_of_open_runs(k0, own_layers, d, sd, &mut out);
        }
        let h = self.grid.finest_spacing();
        let far = self.band as f32;
        let mut dirs = vec![[0.0f32; 3]; values.len()];
        for (local, idx) in own.clone().enumerate() {
            let d = dist[idx];
            let sign = if side[idx] == Side::Inside { -1.0 } else { 1.0 };
            if !d.is_finite() {
                values[local] = sign as f32 * far;
            } else if d > ON_SURFACE * h {
                values[local] = (sign * d) as f32;
                let g = sub(self.vertex(e0, idx), closest[idx]).map(|x| sign * x / d);
                dirs[local] = g.map(|x| x as f32);
            } else {
                values[local] = 0.0;
            }
        }
        out.inside = side[own].iter().filter(|&&s| s == Side::Inside).count();
        self.collect_bricks(s, own_layers, &dirs, &mut out);
        out
    }

    /// The position of vertex `idx` of the slab starting at layer `k0`.
    fn vertex(&self, k0: usize, idx: usize) -> P3 {
        let [nx, ny, _] = self.grid.dims();
        let (i, rest) = (idx % nx, idx / nx);
        self.position(i, rest % ny, k0 + rest / ny)
    }

    fn side_at(&self, p: P3) -> Side {
        if self.surface.tree.is_inside(p) {
            Side::Inside
        } else {
            Side::Outside
        }
    }

    /// Sides of a closed mesh's vertices. Two grid neighbours are on the
    /// same side when their distances from the surface add up to more than
    /// the step between them: the two surface-free balls of those radii
    /// around them then cover the segment between them. The slab thus falls
    /// into components, split only where the surface passes between
    /// neighbours, and each component with a vertex in `own` gets
    /// the winding number of its vertex farthest from the surface (the
    /// cheapest and best-conditioned query; ties to the lowest index); a
    /// component at the grid's boundary is outside without a query, as a
    /// closed mesh's winding number is 0 there. Components are made of the
    /// pieces of rows that such links join, then joined across rows and
    /// layers.
    fn sides_of_closed(
        &self,
        k0: usize,
        layers: usize,
        own: std::ops::Range<usize>,
        dist: &[f64],
        side: &mut [Side],
        out: &mut SlabOut,
    ) {
        let [nx, ny, nz] = self.grid.dims();
        // Strictly farther than a step, with room for rounding.
        let link = self.grid.spacing().map(|h| h * (1.0 + 1e-6));
        let mut piece = vec![0u32; dist.len()];
        let mut pieces = 0u32;
        for row in 0..layers * ny {
            let d = &dist[row * nx..(row + 1) * nx];
            let mut start = 0;
            while start < nx {
                let mut end = start;
                while end + 1 < nx && d[end] + d[end + 1] > link[0] {
                    end += 1;
                }
                piece[row * nx + start..=row * nx + end].fill(pieces);
                pieces += 1;
                start = end + 1;
            }
        }
        let mut sets = DisjointSets::new(pieces as usize);
        let layer = nx * ny;
        for idx in 0..dist.len() {
            let (j, lk) = ((idx / nx) % ny, idx / layer);
            for (next, axis, inside) in
                [(idx + nx, 1, j + 1 < ny), (idx + layer, 2, lk + 1 < layers)]
            {
                if inside && piece[idx] != piece[next] && dist[idx] + dist[next] > link[axis] {
                    sets.union(piece[idx], piece[next]);
                }
            }
        }
        // Per component: whether it reaches the grid's boundary, and its
        // farthest vertex.
        let mut boundary = vec![false; pieces as usize];
        let mut needed = vec![false; pieces as usize];
        let mut far = vec![(f64::NEG_INFINITY, 0usize); pieces as usize];
        for (idx, &d) in dist.iter().enumerate() {
            let root = sets.find(piece[idx]) as usize;
            needed[root] |= own.contains(&idx);
            let (i, j, k) = (idx % nx, (idx / nx) % ny, k0 + idx / layer);
            if i == 0 || i + 1 == nx || j == 0 || j + 1 == ny || k == 0 || k + 1 == nz {
                boundary[root] = true;
            }
            if d > far[root].0 {
                far[root] = (d, idx);
            }
        }
        let mut sides = vec![Side::Outside; pieces as usize];
        for root in 0..pieces as usize {
            if sets.find(root as u32) as usize == root && needed[root] && !boundary[root] {
                out.queries += 1;
                sides[root] = self.side_at(self.vertex(k0, far[root].1));
            }
        }
        for (idx, s) in side.iter_mut().enumerate() {
            *s = sides[sets.find(piece[idx]) as usize];
        }
    }

    /// Keep triangle `t` as the closest at every vertex of the slab's
    /// layers `k0..k0 + layers` within the band of it where it is strictly
    /// closer than the best so far.
    fn scan_triangle(&self, t: u32, k0: usize, layers: usize, best: &mut [(f64, u32)]) {
        let tri = &self.surface.triangles[t as usize];
        let [nx, ny, _] = self.grid.dims();
        let o = self.grid.origin();
        let hs = self.grid.spacing();
        let band2 = self.band * self.band;
        let (centre, radius) = (tri.centre, tri.radius);
        self.for_each_row_reach(t, k0, layers, |row, i0, i1| {
            let (j, k) = (row % ny, k0 + row / ny);
            let (y, z) = (o[1] + j as f64 * hs[1], o[2] + k as f64 * hs[2]);
            let (dy, dz) = (y - centre[1], z - centre[2]);
            for i in i0..=i1 {
                let p = [o[0] + i as f64 * hs[0], y, z];
                let cell = &mut best[row * nx + i];
                // No triangle is nearer than its bounding sphere or its
                // plane: most vertices already have a nearer triangle and
                // skip the closest point. The sphere rejects the triangles
                // off to the side in a fine mesh, whose planes are all
                // about as near as the nearest triangle.
                let dx = p[0] - centre[0];
                let reach = cell.0.sqrt() + radius;
                if dx * dx + dy * dy + dz * dz > reach * reach {
                    continue;
                }
                if let Some((n, c)) = tri.plane {
                    let off = dot(n, p) - c;
                    if off * off > cell.0 {
                        continue;
                    }
                }
                let d2 = tri.dist2(p);
                if d2 <= band2 && d2 < cell.0 {
                    *cell = (d2, t);
                }
            }
        });
    }

    /// For each row (index `(k - k0) ny + j` within the slab's layers
    /// `k0..k0 + layers`) that triangle `t`'s band reaches, `f(row, i0, i1)`
    /// with the vertices `i0..=i1` of the row that may be within the band
    /// of it (a superset: the caller measures).
    fn for_each_row_reach(
        &self,
        t: u32,
        k0: usize,
        layers: usize,
        mut f: impl FnMut(usize, usize, usize),
    ) {
        let tri = &self.surface.triangles[t as usize];
        let [nx, ny, nz] = self.grid.dims();
        let o = self.grid.origin();
        let hs = self.grid.spacing();
        let r = self.band;
        let lo = [0, 1, 2].map(|a| tri.a[a].min(tri.b[a]).min(tri.c[a]) - r);
        let hi = [0, 1, 2].map(|a| tri.a[a].max(tri.b[a]).max(tri.c[a]) + r);
        let (ja, Some(jb)) = layer_range(lo[1], hi[1], o[1], hs[1], ny) else {
            return;
        };
        let (ia, Some(ib)) = layer_range(lo[0], hi[0], o[0], hs[0], nx) else {
            return;
        };
        let (kz0, Some(kz1)) = layer_range(lo[2], hi[2], o[2], hs[2], nz) else {
            return;
        };
        let (ks, ke) = (kz0.max(k0), kz1.min(k0 + layers - 1));
        if ks > ke {
            return;
        }
        // The plane's slab |n.p - c| <= r bounds each row further.
        let plane = tri.plane;
        let whole = Polygon::of(tri);
        // Clipping pays for itself only on triangles wider than the band;
        // a smaller one is bounded well enough by its bounding sphere.
        let clip = (0..3).any(|a| hi[a] - lo[a] > 3.0 * r);
        let (centre, reach) = (tri.centre, r + tri.radius);
        for k in ks..=ke {
            let z = o[2] + k as f64 * hs[2];
            let dz = z - centre[2];
            let left = reach * reach - dz * dz;
            if left < 0.0 {
                continue;
            }
            // A vertex within r of the triangle has its closest point within
            // r of it along every axis: in the part of the triangle between
            // the planes z -+ r (and then y -+ r), whose extent plus r bounds
            // the vertex along the remaining axes.
            let layer = whole.clip(2, z - r, z + r);
            let (jl, jh) = if clip {
                let Some((ylo, yhi)) = layer.extent(1) else {
                    continue;
                };
                let (jl, Some(jh)) = layer_range(ylo - r, yhi + r, o[1], hs[1], ny) else {
                    continue;
                };
                (jl, jh)
            } else {
                let w = left.sqrt();
                let (jl, Some(jh)) = layer_range(centre[1] - w, centre[1] + w, o[1], hs[1], ny)
                else {
                    continue;
                };
                (jl, jh)
            };
            for j in jl.max(ja)..=jh.min(jb) {
                let y = o[1] + j as f64 * hs[1];
                let dy = y - centre[1];
                let rest2 = left - dy * dy;
                if rest2 < 0.0 {
                    continue;
                }
                let (xlo, xhi) = if clip {
                    let Some(e) = layer.clip(1, y - r, y + r).extent(0) else {
                        continue;
                    };
                    (e.0 - r, e.1 + r)
                } else {
                    let w = rest2.sqrt();
                    (centre[0] - w, centre[0] + w)
                };
                let (xa, Some(xb)) = layer_range(xlo, xhi, o[0], hs[0], nx) else {
                    continue;
                };
                let (mut i0, mut i1) = (ia.max(xa), ib.min(xb));
                if let Some((n, c)) = plane {
                    let rest = n[1] * y + n[2] * z - c;
                    if n[0].abs() > 1e-12 {
                        let xa = (-r - rest) / n[0];
                        let xb = (r - rest) / n[0];
                        let (x0, x1) = (xa.min(xb), xa.max(xb));
                        let (a, b) = layer_range(x0, x1, o[0], hs[0], nx);
                        let Some(b) = b else { continue };
                        i0 = i0.max(a);
                        i1 = i1.min(b);
                    } else if rest.abs() > r {
                        continue;
                    }
                }
                if i0 > i1 {
                    continue;
                }
                f((k - k0) * ny + j, i0, i1);
            }
        }
    }

    /// Sides of an open mesh's vertices outside the band, row by row (see
    /// the module documentation); the band vertices have theirs.
    fn sides_of_open_runs(
        &self,
        k0: usize,
        layers: usize,
        dist: &[f64],
        side: &mut [Side],
        out: &mut SlabOut,
    ) {
        let [nx, ny, _] = self.grid.dims();
        for row in 0..layers * ny {
            let base = row * nx;
            let mut i = 0;
            while i < nx {
                if dist[base + i].is_finite() {
                    i += 1;
                    continue;
                }
                let start = i;
                while i < nx && !dist[base + i].is_finite() {
                    i += 1;
                }
                // Ends: the band vertex beyond the run, or the grid boundary.
                let left = (start > 0).then(|| side[base + start - 1]);
                let right = (i < nx).then(|| side[base + i]);
                let at_boundary = left.is_none() || right.is_none();
                let (l, r) = (
                    left.unwrap_or(Side::Outside),
                    right.unwrap_or(Side::Outside),
                );
                let mut uniform = (l == r).then_some(l);
                if uniform == Some(Side::Outside) && at_boundary {
                    let probes = (start..i).step_by(OPEN_RUN_STRIDE).chain([i - 1]);
                    for x in probes {
                        out.queries += 1;
                        if self.side_at(self.vertex(k0, base + x)) == Side::Inside {
                            uniform = None;
                            break;
                        }
                    }
                }
                for x in start..i {
                    side[base + x] = uniform.unwrap_or_else(|| {
                        out.queries += 1;
                        self.side_at(self.vertex(k0, base + x))
                    });
                }
            }
        }
    }

    /// The bricks of slab `s` holding a band vertex with a gradient.
    fn collect_bricks(&self, s: usize, layers: usize, dirs: &[[f32; 3]], out: &mut SlabOut) {
        let [nx, ny, nz] = self.grid.dims();
        let bricks = [nx.div_ceil(BRICK), ny.div_ceil(BRICK), nz.div_ceil(BRICK)];
        let mut cube = [[0.0f32; 3]; BRICK * BRICK * BRICK];
        for lz in 0..layers.div_ceil(BRICK) {
            let bz = s * SLAB_LAYERS / BRICK + lz;
            for by in 0..bricks[1] {
                for bx in 0..bricks[0] {
                    let mut any = false;
                    cube.fill([0.0; 3]);
                    for lk in 0..BRICK.min(layers - lz * BRICK) {
                        for lj in 0..BRICK.min(ny - by * BRICK) {
                            for li in 0..BRICK.min(nx - bx * BRICK) {
                                let (i, j) = (bx * BRICK + li, by * BRICK + lj);
                                let g = dirs[((lz * BRICK + lk) * ny + j) * nx + i];
                                if g != [0.0; 3] {
                                    cube[li + BRICK * (lj + BRICK * lk)] = g;
                                    any = true;
                                }
                            }
                        }
                    }
                    if any {
                        out.bricks.push(bx + bricks[0] * (by + bricks[1] * bz));
                        out.gradients.extend_from_slice(&cube);
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Triangle;
    use shrec::{Mesh, NoProgress};

    /// A closed, outward-facing UV sphere of radius 1 at the origin, with
    /// `cap` keeping only the triangles below that height (a hole above).
    fn sphere(rings: usize, segments: usize, cap: f64) -> Mesh {
        let pi = std::f64::consts::PI;
        let mut positions = Vec::new();
        for r in 0..=rings {
            for s in 0..segments {
                let th = pi * r as f64 / rings as f64;
                let ph = 2.0 * pi * s as f64 / segments as f64;
                positions
                    .push([th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()].map(|x| x as f32));
            }
        }
        let at = |r: usize, s: usize| (r * segments + s % segments) as u32;
        let mut triangles = Vec::new();
        for r in 0..rings {
            for s in 0..segments {
                let (a, b, c, d) = (at(r, s), at(r + 1, s), at(r + 1, s + 1), at(r, s + 1));
                if r > 0 {
                    triangles.push([a, b, d]);
                }
                if r + 1 < rings {
                    triangles.push([b, c, d]);
                }
            }
        }
        // The poles' rings collapse to points: weld them.
        for t in &mut triangles {
            for v in t.iter_mut() {
                if (*v as usize) < segments {
                    *v = 0;
                } else if *v as usize >= rings * segments {
                    *v = (rings * segments) as u32;
                }
            }
        }
        triangles.retain(|t| t.iter().all(|&v| f64::from(positions[v as usize][2]) < cap));
        Mesh {
            positions,
            triangles,
            feature_kind: None,
        }
    }

    fn field(mesh: &Mesh, cubes: usize) -> (Surface, Grid, DistanceField) {
        let surface = Surface::new(mesh).unwrap();
        let (lo, hi) = surface.bounds();
        let grid = crate::fitted_grid(lo, hi, crate::Resolution::Cubes(cubes), 5, 1 << 24).unwrap();
        let f = signed_distance(&surface, &grid, 3.0, &mut NoProgress).unwrap();
        (surface, grid, f)
    }

    #[test]
    fn band_values_are_the_distances_to_every_triangle_with_the_winding_numbers_sign() {
        check_against_brute_force(&sphere(12, 24, 2.0), 20);
    }

    #[test]
    fn a_hollow_ball_has_its_cavity_outside() {
        // A sphere and, inside it, a smaller one facing inward: a shell
        // whose cavity touches neither the grid's boundary nor the outside.
        let mut mesh = sphere(12, 24, 2.0);
        let inner = sphere(10, 20, 2.0);
        let base = mesh.positions.len() as u32;
        mesh.positions
            .extend(inner.positions.iter().map(|p| p.map(|x| 0.6 * x)));
        mesh.triangles.extend(
            inner
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[2] + base, t[1] + base]),
        );
        let f = check_against_brute_force(&mesh, 24);
        assert!(f.stats.inside_vertices > 0);
    }

    /// Every vertex's side against the exact winding number, every band
    /// vertex's value and gradient against the distance to every triangle.
    fn check_against_brute_force(mesh: &Mesh, cubes: usize) -> DistanceField {
        let (surface, grid, f) = field(mesh, cubes);
        let tris: Vec<Triangle> = surface.triangles.clone();
        let [nx, ny, nz] = grid.dims();
        let band = 3.0 * grid.finest_spacing();
        let gradients = f.gradients.values();
        let mut checked = 0;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = grid.position(i, j, k);
                    let v = grid.vertex_index(i, j, k);
                    let exact = tris
                        .iter()
                        .map(|t| t.dist2(p))
                        .fold(f64::INFINITY, f64::min)
                        .sqrt();
                    let w: f64 = tris.iter().map(|t| t.solid_angle(p)).sum::<f64>()
                        / (4.0 * std::f64::consts::PI);
                    let value = f64::from(f.volume.at(v));
                    assert_eq!(value < 0.0, w > 0.5, "side at {p:?}: {value}, w {w}");
                    if exact <= band {
                        checked += 1;
                        assert!(
                            (value.abs() - exact).abs() < 1e-6,
                            "{p:?}: {value} vs {exact}"
                        );
                        let g = gradients[v].map(f64::from);
                        let len = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
                        // A vertex on the surface (the poles) has no direction.
                        let want = if exact > ON_SURFACE * grid.finest_spacing() {
                            1.0
                        } else {
                            0.0
                        };
                        assert!((len - want).abs() < 1e-6, "{p:?}: |g| = {len}");
                    } else {
                        assert_eq!(value.abs(), band as f32 as f64);
                        assert_eq!(gradients[v], [0.0; 3]);
                    }
                }
            }
        }
        assert_eq!(checked, f.stats.band_vertices);
        // One winding number per component of a slab, not per band vertex.
        assert!(
            f.stats.winding_queries * 20 < f.stats.band_vertices,
            "{:?}",
            f.stats
        );
        f
    }

    #[test]
    fn an_open_sphere_is_signed_by_its_winding_number_everywhere() {
        let mesh = sphere(16, 32, 0.7);
        let (surface, grid, f) = field(&mesh, 20);
        assert!(!surface.stats.is_closed());
        let [nx, ny, nz] = grid.dims();
        let mut inside = 0;
        for k in 0..nz {
            for j in 0..ny {
                for i in 0..nx {
                    let p = grid.position(i, j, k);
                    let w = surface.winding_number(p);
                    let value = f.volume.at(grid.vertex_index(i, j, k));
                    // Away from the cap's edge, where the winding number is
                    // one half, the side is that of the winding number.
                    if (w.abs() - 0.5).abs() > 0.05 {
                        assert_eq!(value < 0.0, w.abs() >= 0.5, "{p:?}: {value}, w {w}");
                    }
                    inside += usize::from(value < 0.0);
                }
            }
        }
        assert_eq!(inside, f.stats.inside_vertices);
        assert!(inside > 0);
    }

    #[test]
    fn the_field_is_the_same_bytes_for_any_number_of_threads() {
        let mesh = sphere(10, 20, 0.6);
        let run = |threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| field(&mesh, 24).2)
        };
        let one = run(1);
        for n in [2, 3] {
            let other = run(n);
            assert_eq!(other.volume.values(), one.volume.values());
            assert_eq!(other.gradients, one.gradients);
        }
    }

    #[test]
    fn a_band_under_one_cube_is_refused() {
        let mesh = sphere(6, 12, 2.0);
        let surface = Surface::new(&mesh).unwrap();
        let (lo, hi) = surface.bounds();
        let grid = crate::fitted_grid(lo, hi, crate::Resolution::Cubes(10), 3, 1 << 20).unwrap();
        let e = signed_distance(&surface, &grid, 0.5, &mut NoProgress).unwrap_err();
        assert_eq!(
            e.to_string(),
            "band half-width 0.5 cubes is not a number of at least 1"
        );
    }
}
