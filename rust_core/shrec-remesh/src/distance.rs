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
//! Sides are found along each grid row, with far fewer winding numbers than
//! vertices. For a closed mesh (every edge with two triangles) the winding
//! number is an integer off the surface, so a row splits into pieces that
//! cannot cross the surface, each with one query (see
//! `Context::sides_of_closed`). An open mesh's winding number varies
//! smoothly across its holes, so every band vertex gets its own; a run of
//! vertices outside the band cannot cross the surface (every step is
//! shorter than the band's width), so it is on the side of the band
//! vertices at its ends, and where its two ends disagree (the winding number
//! crosses one half away from the surface, capping a hole) each vertex of
//! the run gets its own winding number. The grid's boundary counts as
//! outside; runs that reach it are also checked at every
//! [`OPEN_RUN_STRIDE`]-th vertex.
//!
//! The grid is processed in slabs of one brick layer ([`BRICK`] vertex
//! layers) in parallel; each slab visits its triangles in input order and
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
    /// Winding numbers evaluated (band vertices and checked runs).
    pub winding_queries: usize,
    /// Vertices inside the solid.
    pub inside_vertices: usize,
    pub seconds: f64,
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
    let slabs = nz.div_ceil(BRICK);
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
        let chunk = &mut values[first * BRICK * layer..(last * BRICK * layer).min(nx * ny * nz)];
        let done: Vec<SlabOut> = chunk
            .par_chunks_mut(BRICK * layer)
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
                let (k0, k1) = layer_range(lo, hi, oz, hz, nz);
                (k0 / BRICK, k1.map_or(0, |k| k / BRICK + 1))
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

/// Which side a vertex is on, and for band vertices how far.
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
}

impl Context<'_> {
    fn position(&self, i: usize, j: usize, k: usize) -> P3 {
        self.grid.position(i, j, k)
    }

    /// Slab `s`: its vertex layers' values into `values`, its bricks'
    /// gradients returned.
    fn slab(&self, s: usize, values: &mut [f32]) -> SlabOut {
        let [nx, ny, _] = self.grid.dims();
        let layer = nx * ny;
        let layers = values.len() / layer;
        let k0 = s * BRICK;
        // Squared distance and triangle of the closest triangle so far.
        let mut best = vec![(f64::INFINITY, u32::MAX); values.len()];
        for &t in self.buckets.of(s) {
            self.scan_triangle(t, k0, layers, &mut best);
        }
        let band2 = self.band * self.band;
        let mut out = SlabOut {
            bricks: Vec::new(),
            gradients: Vec::new(),
            band: 0,
            queries: 0,
            inside: 0,
        };
        // Distance and closest surface point of each band vertex; infinite
        // distance outside the band.
        let mut dist = vec![f64::INFINITY; best.len()];
        let mut closest = vec![[0.0f64; 3]; best.len()];
        for (idx, &(d2, t)) in best.iter().enumerate() {
            if d2 <= band2 {
                let p = self.vertex(k0, idx);
                let q = self.surface.triangles[t as usize].closest_point(p);
                dist[idx] = norm(sub(p, q));
                closest[idx] = q;
                out.band += 1;
            }
        }
        drop(best);
        let mut side = vec![Side::Outside; dist.len()];
        if self.surface.stats.is_closed() {
            self.sides_of_closed(k0, layers, &dist, &mut side, &mut out);
        } else {
            for (idx, &d) in dist.iter().enumerate() {
                if d.is_finite() {
                    out.queries += 1;
                    side[idx] = self.side_at(self.vertex(k0, idx));
                }
            }
            self.sides_of_open_runs(k0, layers, &dist, &mut side, &mut out);
        }
        let h = self.grid.finest_spacing();
        let far = self.band as f32;
        let mut dirs = vec![[0.0f32; 3]; dist.len()];
        for (idx, &d) in dist.iter().enumerate() {
            let sign = if side[idx] == Side::Inside { -1.0 } else { 1.0 };
            if !d.is_finite() {
                values[idx] = sign as f32 * far;
                continue;
            }
            values[idx] = if d > ON_SURFACE * h {
                (sign * d) as f32
            } else {
                0.0
            };
            if d > ON_SURFACE * h {
                let g = sub(self.vertex(k0, idx), closest[idx]).map(|x| sign * x / d);
                dirs[idx] = g.map(|x| x as f32);
            }
        }
        out.inside = side.iter().filter(|&&s| s == Side::Inside).count();
        self.collect_bricks(s, layers, &dirs, &mut out);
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

    /// Sides of a closed mesh's vertices, row by row. Two neighbours in a
    /// row are on the same side when either is farther than the step from
    /// the surface: the ball of that radius around it holds the other and
    /// no surface. The row thus falls into pieces, split only between two
    /// vertices both within a step of the surface, and each piece gets the
    /// winding number of its vertex farthest from the surface (the cheapest
    /// and best-conditioned query); a piece at the grid's boundary is outside
    /// without a query, as a closed mesh's winding number is 0 there.
    fn sides_of_closed(
        &self,
        k0: usize,
        layers: usize,
        dist: &[f64],
        side: &mut [Side],
        out: &mut SlabOut,
    ) {
        let [nx, ny, _] = self.grid.dims();
        // Strictly farther than a step, with room for rounding.
        let link = self.grid.spacing()[0] * (1.0 + 1e-6);
        for row in 0..layers * ny {
            let d = &dist[row * nx..(row + 1) * nx];
            let mut start = 0;
            while start < nx {
                let mut end = start;
                while end + 1 < nx && (d[end] > link || d[end + 1] > link) {
                    end += 1;
                }
                let s = if start == 0 || end == nx - 1 {
                    Side::Outside
                } else {
                    let far = (start..=end)
                        .max_by(|&a, &b| d[a].total_cmp(&d[b]).then(b.cmp(&a)))
                        .unwrap_or(start);
                    out.queries += 1;
                    self.side_at(self.vertex(k0, row * nx + far))
                };
                side[row * nx + start..=row * nx + end].fill(s);
                start = end + 1;
            }
        }
    }

    /// Keep triangle `t` as the closest at every vertex of the slab's
    /// layers `k0..k0 + layers` within the band of it where it is strictly
    /// closer than the best so far.
    fn scan_triangle(&self, t: u32, k0: usize, layers: usize, best: &mut [(f64, u32)]) {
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
        let plane = tri.has_area().then(|| {
            let n = tri.normal2.map(|x| x / norm(tri.normal2));
            (n, dot(n, tri.a))
        });
        let band2 = r * r;
        for k in ks..=ke {
            let z = o[2] + k as f64 * hs[2];
            for j in ja..=jb {
                let y = o[1] + j as f64 * hs[1];
                let (mut i0, mut i1) = (ia, ib);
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
                let row = ((k - k0) * ny + j) * nx;
                for i in i0..=i1 {
                    let p = [o[0] + i as f64 * hs[0], y, z];
                    let d2 = tri.dist2(p);
                    let cell = &mut best[row + i];
                    if d2 <= band2 && d2 < cell.0 {
                        *cell = (d2, t);
                    }
                }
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
        for by in 0..bricks[1] {
            for bx in 0..bricks[0] {
                let mut any = false;
                cube.fill([0.0; 3]);
                for lk in 0..layers {
                    for lj in 0..BRICK {
                        let j = by * BRICK + lj;
                        if j >= ny {
                            break;
                        }
                        for li in 0..BRICK {
                            let i = bx * BRICK + li;
                            if i >= nx {
                                break;
                            }
                            let idx = (lk * ny + j) * nx + i;
                            if dirs[idx] != [0.0; 3] {
                                cube[li + BRICK * (lj + BRICK * lk)] = dirs[idx];
                                any = true;
                            }
                        }
                    }
                }
                if any {
                    out.bricks.push(bx + bricks[0] * (by + bricks[1] * s));
                    out.gradients.extend_from_slice(&cube);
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
        let mesh = sphere(12, 24, 2.0);
        let (surface, grid, f) = field(&mesh, 20);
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
        // One winding number per piece of a row, not per band vertex.
        assert!(
            f.stats.winding_queries * 3 < f.stats.band_vertices,
            "{:?}",
            f.stats
        );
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
