//! Blocked extraction: the grid cut into slabs of cube layers along z, each
//! extracted from a window that adds ghost layers on both sides, the slabs'
//! triangles stitched into the mesh the whole grid gives, byte for byte.
//!
//! ```text
//!   z ^        window of block b          (read: core + halo on each side)
//!     |   +---------------------------+   <- ze + halo
//!     |   |  halo: computed, dropped   |
//!     |   +---------------------------+   <- ze
//!     |   |  core: triangles kept      |
//!     |   +---------------------------+   <- zb
//!     |   |  halo: computed, dropped   |
//!     |   +---------------------------+   <- zb - halo
//! ```
//!
//! Why it gives the whole grid's mesh: a window ([`Volume::layers`]) keeps
//! the whole grid's geometry, so cube ids, vertex keys and unit-grid
//! coordinates are those of the whole grid, and every stage computes the
//! same bits for a cube whose inputs lie in the window. Every stage reads a
//! bounded neighbourhood (the gradient subgrid of section 9, the selection
//! and merge neighbourhoods of sections 7 and 8, the repairs' vertex stars);
//! only cubes near the window's cut ends see the cut, and their effect
//! reaches a bounded distance. A block keeps the triangles it owns: those
//! whose smallest vertex key (see [`crate::extract`]) lies in a cube of its
//! core. Because the whole grid's mesh lists triangles sorted by their keys,
//! the blocks' triangles in block order are the whole grid's.
//!
//! The algorithm's reach is bounded but not tiny (its stages chain), so the
//! halo is checked, not assumed: each block also computes the triangles
//! owned by the first `halo / 4` layers of its neighbours' cores, and the
//! vertices two blocks both use must agree bit for bit. A disagreement means
//! the halo was too narrow for this volume; the extraction starts again with
//! twice the halo, up to [`MAX_HALO`], and fails with a message after that.

use crate::error::{Error, Result};
use crate::extract::{
    canonical_triangle, check_isovalue, extract_window, Extraction, Method, Params, RawMesh, Stats,
};
use crate::gradient::{central_differences, reliable_gradients_for_extraction, ReliableParams};
use crate::grid::Grid;
use crate::mesh::{FeatureKind, Mesh};
use crate::progress::Progress;
use crate::scan::CubeScan;
use crate::volume::{Gradients, Volume, BRICK};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Ghost cube layers on each side of a block unless asked otherwise. In
/// 16-layer blocks, the seam check passes with 16 on 50 of the 53
/// regression meshes and asks for 32 on the other 3 (docs/benchmark/speed.md).
pub const DEFAULT_HALO: usize = 16;

/// The widest halo tried before giving up.
pub const MAX_HALO: usize = 64;

/// Working memory per held vertex of a window, measured (peak resident
/// memory against window size on a 512^3 TwoCubes volume with reliable
/// gradients, docs/benchmark/speed.md): the scalars, the configuration
/// bytes of two scans (the gradient estimator's and the extraction's), read
/// buffers and the allocator's slack.
pub const BYTES_PER_HELD_VERTEX: usize = 14;

/// Working memory per held vertex for gradients read from a file: dense
/// while the window is extracted.
pub const BYTES_PER_READ_GRADIENT: usize = 12;

/// Working memory per active cube of a window through all stages
/// (locations, selection, merge state, dual vertices, quadrilaterals,
/// triangles and the repairs' maps), measured on the 200^3 Flange.
pub const BYTES_PER_ACTIVE_CUBE: usize = 1000;

/// Memory of the stitched mesh per output triangle (three 8-byte keys while
/// blocks run, 12 bytes in the final mesh) and vertex (key, position, kind).
const BYTES_PER_OUTPUT_TRIANGLE: usize = 24 + 12;
const BYTES_PER_OUTPUT_VERTEX: usize = 8 + 12 + 1 + 16;

/// How the grid is cut.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BlockParams {
    /// Cube layers each block owns; 0 chooses them from `max_memory` (and
    /// takes the whole grid as one block when that is 0 too).
    pub layers: usize,
    /// Ghost cube layers read on each side of a block.
    pub halo: usize,
    /// Memory budget in bytes for the blocks' working sets and the stitched
    /// mesh; 0 for none.
    pub max_memory: usize,
    /// Blocks extracted side by side (their windows held at once, so they
    /// share the budget); 1 extracts one block at a time.
    pub concurrent: usize,
}

impl Default for BlockParams {
    fn default() -> Self {
        Self {
            layers: 0,
            halo: DEFAULT_HALO,
            max_memory: 0,
            concurrent: 1,
        }
    }
}

/// Where blocked extraction reads vertex layers of scalars.
pub trait LayerSource {
    /// The whole grid.
    fn grid(&self) -> Grid;
    /// Vertex layers `z0..z1`, x fastest; the error is shown to the user.
    fn scalars(&mut self, z0: usize, z1: usize) -> std::result::Result<Vec<f32>, String>;
    /// Whether layers can be read again, in any order, at no extra cost.
    /// When not (a compressed stream), the layers consecutive windows share
    /// are kept in memory instead of read twice.
    fn seeks(&self) -> bool {
        true
    }
}

/// Where blocked extraction reads vertex layers of gradients.
pub trait GradientLayerSource {
    /// Gradient layers `z0..z1`, x fastest; the error is shown to the user.
    fn gradients(&mut self, z0: usize, z1: usize) -> std::result::Result<Vec<[f32; 3]>, String>;
    /// As [`LayerSource::seeks`].
    fn seeks(&self) -> bool {
        true
    }
}

/// The gradients of a blocked extraction.
#[allow(missing_debug_implementations)]
pub enum BlockGradients<'a> {
    /// None (Dual Marching Cubes).
    None,
    /// Read from a source layer by layer.
    Layers(&'a mut dyn GradientLayerSource),
    /// Reliable gradients from the scalars (section 11) near the surface.
    Reliable(ReliableParams),
    /// Central differences of the scalars.
    Central,
}

/// A whole volume (and its gradients) as a layer source, for tests and for
/// hosts that hold the volume but want blocked memory use downstream.
#[derive(Debug, Clone, Copy)]
pub struct VolumeLayers<'a> {
    pub volume: &'a Volume,
    pub gradients: Option<&'a Gradients>,
}

impl LayerSource for VolumeLayers<'_> {
    fn grid(&self) -> Grid {
        *self.volume.grid()
    }
    fn scalars(&mut self, z0: usize, z1: usize) -> std::result::Result<Vec<f32>, String> {
        let layer = self.volume.grid().dims()[0] * self.volume.grid().dims()[1];
        let first = self.volume.first_vertex();
        let values = self.volume.values();
        (z0 * layer)
            .checked_sub(first)
            .and_then(|a| values.get(a..z1 * layer - first))
            .map(<[f32]>::to_vec)
            .ok_or_else(|| format!("layers {z0}..{z1} are not held"))
    }
}

impl GradientLayerSource for VolumeLayers<'_> {
    fn gradients(&mut self, z0: usize, z1: usize) -> std::result::Result<Vec<[f32; 3]>, String> {
        let g = self.gradients.ok_or("no gradients")?;
        let layer = self.volume.grid().dims()[0] * self.volume.grid().dims()[1];
        if !g.is_banded() && g.layer_range() == (0..self.volume.grid().dims()[2]) {
            return Ok(g.values()[z0 * layer..z1 * layer].to_vec());
        }
        Ok((z0 * layer..z1 * layer)
            .map(|v| g.get(v).unwrap_or([0.0; 3]))
            .collect())
    }
}

/// What the first pass over the layers finds.
struct Survey {
    range: (f32, f32),
    /// Active cubes per cube layer.
    active_per_layer: Vec<usize>,
    /// Grid-boundary vertices below the isovalue, and all of them.
    boundary: (usize, usize),
}

/// One block: its core cube layers and the cube layers of its window.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Block {
    core: (usize, usize),
    window: (usize, usize),
}

/// Extract the isosurface block by block; the mesh is the one
/// [`crate::extract`] gives for the whole volume, byte for byte. Fails like
/// [`crate::extract`] on bad input, with [`Error::NotDual`] for Marching
/// Cubes, with [`Error::MemoryBudget`] when even the thinnest block does not
/// fit the budget, and with [`Error::BlockSeam`] when blocks disagree even
/// with a halo of [`MAX_HALO`] layers.
pub fn extract_blocked(
    source: &mut dyn LayerSource,
    mut gradients: BlockGradients,
    params: &Params,
    blocks: &BlockParams,
    progress: &mut dyn Progress,
) -> Result<Extraction> {
    let start = Instant::now();
    if params.method == Method::Mc {
        return Err(Error::NotDual { method: "mc" });
    }
    if params.method.needs_gradients() && matches!(gradients, BlockGradients::None) {
        return Err(Error::MissingGradients {
            method: params.method.name(),
        });
    }
    let iso = params.isovalue;
    if !iso.is_finite() {
        return Err(Error::NonFiniteIsovalue { value: iso });
    }
    let grid = source.grid();
    let survey = survey(source, &grid, iso, blocks, progress)?;
    check_isovalue(iso, survey.range)?;
    let active: usize = survey.active_per_layer.iter().sum();
    if active == 0 {
        return Err(Error::EmptySurface { value: iso });
    }
    let params = Params {
        inside: params
            .inside
            .resolve_counts(survey.boundary.0, survey.boundary.1),
        ..params.clone()
    };
    let survey_seconds = start.elapsed().as_secs_f64();
    let mut halo = blocks.halo.max(1);
    loop {
        let read_gradients = matches!(gradients, BlockGradients::Layers(_));
        let per_vertex =
            BYTES_PER_HELD_VERTEX + usize::from(read_gradients) * BYTES_PER_READ_GRADIENT;
        // The layers kept for the next window: scalars, and gradients read.
        let per_carried = 4 + usize::from(read_gradients) * 12;
        let plan = plan(
            &grid,
            &survey.active_per_layer,
            blocks,
            halo,
            (per_vertex, per_carried),
        )?;
        let concurrent = blocks.concurrent.clamp(1, plan.len());
        match run_blocks(
            source,
            &mut gradients,
            &grid,
            &params,
            &plan,
            halo,
            concurrent,
            progress,
        ) {
            Ok((mesh, mut stats)) => {
                if mesh.triangles.is_empty() {
                    return Err(Error::EmptySurface { value: iso });
                }
                stats.active_cubes = active;
                stats.vertices = mesh.num_vertices();
                stats.triangles = mesh.num_triangles();
                stats.blocks = plan.len();
                stats.block_halo = halo;
                stats
                    .stage_seconds
                    .insert(0, ("survey".into(), survey_seconds));
                stats.total_seconds = start.elapsed().as_secs_f64();
                return Ok(Extraction { mesh, stats });
            }
            Err(Error::BlockSeam { .. }) if halo < MAX_HALO => halo = (halo * 2).min(MAX_HALO),
            Err(e) => return Err(e),
        }
    }
}

/// The first pass: scalar range (failing on the first non-finite scalar),
/// active cubes per cube layer, and the grid-boundary counts that
/// [`Inside::Auto`] decides on, reading a few layers at a time.
fn survey(
    source: &mut dyn LayerSource,
    grid: &Grid,
    iso: f64,
    blocks: &BlockParams,
    progress: &mut dyn Progress,
) -> Result<Survey> {
    let [nx, ny, nz] = grid.dims();
    let layer_bytes = nx * ny * (4 + 1);
    // A quarter of the budget, or as many layers as a block's core.
    let step = if blocks.max_memory > 0 {
        (blocks.max_memory / 4 / layer_bytes).clamp(2, nz)
    } else if blocks.layers > 0 {
        (blocks.layers + 1).clamp(2, nz)
    } else {
        nz
    };
    let mut range = (f32::INFINITY, f32::NEG_INFINITY);
    let mut active_per_layer = vec![0usize; nz - 1];
    let mut counts = (0usize, 0usize);
    // Chunks overlap by one layer so every cube layer is scanned once; the
    // shared layer is kept, not read again, so a stream goes forward only.
    let layer = nx * ny;
    let mut last_layer: Vec<f32> = Vec::new();
    let mut z0 = 0;
    while z0 + 1 < nz {
        let z1 = (z0 + step).min(nz);
        let values = if last_layer.is_empty() {
            read_scalars(source, grid, z0, z1)?
        } else {
            let mut v = std::mem::take(&mut last_layer);
            v.extend_from_slice(&read_scalars(source, grid, z0 + 1, z1)?);
            v
        };
        last_layer = values[values.len() - layer..].to_vec();
        let window = Volume::layers(*grid, z0, values)?;
        let (scan, window_range) = CubeScan::new_with_range(&window, iso);
        let (lo, hi) = window_range?;
        range = (range.0.min(lo), range.1.max(hi));
        let slab = (nx - 1) * (ny - 1);
        for &c in &scan.active {
            active_per_layer[c / slab] += 1;
        }
        // Boundary vertices of layers z0..z1, the last one only at the top.
        let last = if z1 == nz { z1 } else { z1 - 1 };
        let (below, total) = crate::orientation::boundary_counts_in(&window, iso, z0..last);
        counts = (counts.0 + below, counts.1 + total);
        if !progress.report("survey", 0.1 * z1 as f64 / nz as f64) {
            return Err(Error::Cancelled);
        }
        z0 = z1 - 1;
    }
    Ok(Survey {
        range,
        active_per_layer,
        boundary: counts,
    })
}

fn read_scalars(
    source: &mut dyn LayerSource,
    grid: &Grid,
    z0: usize,
    z1: usize,
) -> Result<Vec<f32>> {
    let values = source
        .scalars(z0, z1)
        .map_err(|message| Error::Source { message })?;
    let expected = grid.dims()[0] * grid.dims()[1] * (z1 - z0);
    if values.len() != expected {
        return Err(Error::WrongLength {
            what: "layers of scalars",
            got: values.len(),
            expected,
        });
    }
    Ok(values)
}

/// The blocks: cores of `blocks.layers` cube layers, or as many as the
/// memory budget allows given the active cubes per layer.
fn plan(
    grid: &Grid,
    active_per_layer: &[usize],
    blocks: &BlockParams,
    halo: usize,
    (bytes_per_vertex, bytes_per_carried): (usize, usize),
) -> Result<Vec<Block>> {
    let [nx, ny, _] = grid.dims();
    let cz = active_per_layer.len();
    let output: usize = active_per_layer
        .iter()
        .map(|&a| a * (2 * BYTES_PER_OUTPUT_TRIANGLE + BYTES_PER_OUTPUT_VERTEX))
        .sum();
    let window_cost = |c0: usize, c1: usize| {
        let (w0, w1) = window_of(c0, c1, halo, cz);
        (w1 + 1 - w0) * nx * ny * bytes_per_vertex
            + usize::from(blocks.concurrent > 1)
                * (2 * halo + BRICK).min(w1 + 1 - w0)
                * nx
                * ny
                * bytes_per_carried
            + active_per_layer[w0..w1].iter().sum::<usize>() * BYTES_PER_ACTIVE_CUBE
    };
    let mut out = Vec::new();
    let mut zb = 0;
    while zb < cz {
        let ze = if blocks.layers > 0 {
            (zb + blocks.layers).min(cz)
        } else if blocks.max_memory == 0 {
            cz
        } else {
            let budget = blocks.max_memory.saturating_sub(output) / blocks.concurrent.max(1);
            if window_cost(zb, zb + 1) > budget {
                return Err(Error::MemoryBudget {
                    budget: blocks.max_memory,
                    needed: window_cost(zb, zb + 1) + output,
                });
            }
            // The largest core that fits, found by doubling then bisecting.
            let (mut ok, mut step) = (zb + 1, 1);
            while ok < cz && window_cost(zb, (ok + step).min(cz)) <= budget {
                ok = (ok + step).min(cz);
                step *= 2;
            }
            let mut bad = (ok + step).min(cz + 1);
            while bad - ok > 1 {
                let mid = (ok + bad) / 2;
                if window_cost(zb, mid) <= budget {
                    ok = mid;
                } else {
                    bad = mid;
                }
            }
            ok
        };
        out.push(Block {
            core: (zb, ze),
            window: window_of(zb, ze, halo, cz),
        });
        zb = ze;
    }
    Ok(out)
}

/// The window of cube layers of core `c0..c1`: `halo` more on each side,
/// its first vertex layer a multiple of the gradient brick so that banded
/// gradients of the window use the whole grid's bricks.
fn window_of(c0: usize, c1: usize, halo: usize, cz: usize) -> (usize, usize) {
    let w0 = c0.saturating_sub(halo) / BRICK * BRICK;
    (w0, (c1 + halo).min(cz))
}

/// A triangle over vertex keys.
type KeyTriangle = [u64; 3];

/// A used vertex: key, position, feature kind.
type KeyVertex = (u64, [f32; 3], Option<FeatureKind>);

#[allow(clippy::too_many_arguments)]
fn run_blocks(
    source: &mut dyn LayerSource,
    gradients: &mut BlockGradients,
    grid: &Grid,
    params: &Params,
    plan: &[Block],
    halo: usize,
    concurrent: usize,
    progress: &mut dyn Progress,
) -> Result<(Mesh, Stats)> {
    use rayon::prelude::*;
    let mut seams = Seams::new(grid, plan, halo);
    let mut carry = Carry {
        keep_scalars: !source.seeks(),
        keep_gradients: matches!(gradients, BlockGradients::Layers(g) if !g.seeks()),
        ..Carry::default()
    };
    let mut stats = Stats {
        method: params.method,
        inside: params.inside,
        ..Stats::default()
    };
    let fraction = |b: usize, f: f64| 0.1 + 0.85 * (b as f64 + f) / plan.len() as f64;
    let mut done = 0;
    while done < plan.len() {
        let batch = &plan[done..(done + concurrent.max(1)).min(plan.len())];
        let results = if batch.len() == 1 {
            let block = &batch[0];
            let (volume, grads) =
                read_window(source, gradients, &mut carry, grid, params, block, None)?;
            let mut sink = |stage: &str, f: f64| progress.report(stage, fraction(done, f));
            let result = extract_window(&volume, grads.as_ref(), params, &mut sink)?;
            let keep_from = plan
                .get(done + 1)
                .map(|n| n.window.0)
                .filter(|&z| z <= block.window.1);
            carry.keep_window(volume, grads, block.window.0, keep_from, grid);
            vec![result]
        } else {
            // Windows are read one after the other (the source is one
            // stream) and extracted side by side, each extraction's own
            // parallel stages sharing the thread pool. The host hears of
            // the batch as a whole and can cancel between batches.
            let windows = batch
                .iter()
                .enumerate()
                .map(|(i, block)| {
                    let next = plan.get(done + i + 1);
                    read_window(source, gradients, &mut carry, grid, params, block, next)
                })
                .collect::<Result<Vec<_>>>()?;
            if !progress.report("blocks", fraction(done, 0.0)) {
                return Err(Error::Cancelled);
            }
            windows
                .into_par_iter()
                .map(|(volume, grads)| {
                    extract_window(
                        &volume,
                        grads.as_ref(),
                        params,
                        &mut crate::progress::NoProgress,
                    )
                })
                .collect::<Result<Vec<_>>>()?
        };
        for (i, (raw, s)) in results.into_iter().enumerate() {
            for (name, secs) in s.stage_seconds {
                match stats.stage_seconds.iter_mut().find(|(n, _)| *n == name) {
                    Some(entry) => entry.1 += secs,
                    None => stats.stage_seconds.push((name, secs)),
                }
            }
            seams.add(done + i, &raw)?;
        }
        done += batch.len();
        if !progress.report("blocks", fraction(done, 0.0)) {
            return Err(Error::Cancelled);
        }
    }
    let t = Instant::now();
    let mesh = stitch(seams.triangles, seams.vertices, halo)?;
    stats
        .stage_seconds
        .push(("stitching".into(), t.elapsed().as_secs_f64()));
    Ok((mesh, stats))
}

/// The blocks' kept triangles and vertices, and the seam checks between
/// consecutive blocks.
struct Seams<'a> {
    plan: &'a [Block],
    halo: usize,
    /// Cubes per cube layer.
    slab: u64,
    /// Layers next to a seam that both blocks compute and compare.
    band: usize,
    triangles: Vec<KeyTriangle>,
    vertices: Vec<KeyVertex>,
    /// The previous block's triangles of this block's first layers.
    expected_below: Vec<KeyTriangle>,
}

impl<'a> Seams<'a> {
    fn new(grid: &Grid, plan: &'a [Block], halo: usize) -> Self {
        let [nx, ny, _] = grid.dims();
        Self {
            plan,
            halo,
            slab: ((nx - 1) * (ny - 1)) as u64,
            band: (halo / 4).max(1),
            triangles: Vec::new(),
            vertices: Vec::new(),
            expected_below: Vec::new(),
        }
    }

    /// The cube layer owning a turned triangle: that of its first vertex.
    fn layer_of(&self, t: &KeyTriangle) -> usize {
        (t[0] / crate::extract::KEY_VERTICES_PER_CUBE / self.slab) as usize
    }

    /// Keep block `b`'s triangles (blocks come in order), after checking
    /// its view of the previous core's last layers and the previous
    /// block's view of its first ones.
    fn add(&mut self, b: usize, raw: &RawMesh) -> Result<()> {
        let block = self.plan[b];
        let band = self.band;
        let mut own = Vec::new();
        let mut below = Vec::new();
        let mut above = Vec::new();
        for t in &raw.triangles {
            let k = canonical_triangle(t.map(|v| raw.keys[v as usize]));
            let z = self.layer_of(&k);
            if z < block.core.0 {
                if z + band >= block.core.0 {
                    below.push(k);
                }
            } else if z < block.core.1 {
                own.push((k, *t));
            } else if z < block.core.1 + band {
                above.push(k);
            }
        }
        own.sort_unstable();
        below.sort_unstable();
        above.sort_unstable();
        let own_keys: Vec<KeyTriangle> = own.iter().map(|(k, _)| *k).collect();
        if b > 0 {
            let seam = Error::BlockSeam {
                layer: block.core.0,
                halo: self.halo,
            };
            let first = own_keys.partition_point(|k| self.layer_of(k) < block.core.0 + band);
            if own_keys[..first] != self.expected_below[..] {
                return Err(seam);
            }
            let from = self
                .triangles
                .partition_point(|k| self.layer_of(k) + band < block.core.0);
            if self.triangles[from..] != below[..] {
                return Err(seam);
            }
        }
        // Only the next core's layers: a band wider than that core reaches
        // into the cores after it, which their own blocks check.
        let next_end = self.plan.get(b + 1).map_or(block.core.1, |n| n.core.1);
        above.retain(|k| self.layer_of(k) < next_end);
        self.expected_below = above;
        let mut used: Vec<u32> = own.iter().flat_map(|(_, t)| *t).collect();
        used.sort_unstable();
        used.dedup();
        self.vertices.extend(used.into_iter().map(|v| {
            let p = raw.positions[v as usize];
            (
                raw.keys[v as usize],
                [p[0] as f32, p[1] as f32, p[2] as f32],
                raw.kinds.as_ref().map(|k| k[v as usize]),
            )
        }));
        self.triangles.extend(own_keys);
        Ok(())
    }
}

/// The window of `block` as a volume and its gradients.
#[allow(clippy::too_many_arguments)]
fn read_window(
    source: &mut dyn LayerSource,
    gradients: &mut BlockGradients,
    carry: &mut Carry,
    grid: &Grid,
    params: &Params,
    block: &Block,
    keep_for: Option<&Block>,
) -> Result<(Volume, Option<Gradients>)> {
    let (w0, w1) = block.window;
    let [nx, ny, _] = grid.dims();
    let layer = nx * ny;
    // What the next window shares with this one, when it must be kept now
    // (windows read together); otherwise the caller keeps it once this
    // window's extraction is over and its working memory free.
    let keep_from = keep_for.map(|n| n.window.0).filter(|&z| z <= w1);
    let values = carry
        .scalars
        .take(w0, w1 + 1, layer, |a, b| read_scalars(source, grid, a, b))?;
    if carry.keep_scalars {
        carry.scalars.keep(&values, w0, keep_from, layer);
    }
    let local = Grid::new([nx, ny, w1 + 1 - w0], grid.spacing(), grid.origin())?;
    let local = Volume::new(local, values)?;
    let k = params.isovert.neighbourhood;
    let grads = match gradients {
        BlockGradients::None => None,
        BlockGradients::Central => Some(central_differences(&local)),
        BlockGradients::Reliable(r) => Some(reliable_gradients_for_extraction(
            &local,
            r,
            params.isovalue,
            k,
        )),
        BlockGradients::Layers(src) => {
            let g = carry.gradients.take(w0, w1 + 1, layer, |a, b| {
                let g = src
                    .gradients(a, b)
                    .map_err(|message| Error::Source { message })?;
                if g.len() != (b - a) * layer {
                    return Err(Error::WrongLength {
                        what: "layers of gradients",
                        got: g.len(),
                        expected: (b - a) * layer,
                    });
                }
                Ok(g)
            })?;
            if carry.keep_gradients {
                carry.gradients.keep(&g, w0, keep_from, layer);
            }
            Some(Gradients::new(local.grid(), g)?)
        }
    };
    let grads = grads.map(|g| g.into_layers(grid, w0)).transpose()?;
    let volume = Volume::layers(*grid, w0, local.into_values())?;
    Ok((volume, grads))
}

/// The layers two consecutive windows share, kept from one read to the
/// next: the source is then read forward only, once per layer (a gzip
/// stream read backward starts again from its beginning, which made a
/// blocked run's reading quadratic in the number of blocks).
#[derive(Default)]
struct Carry {
    scalars: Kept<f32>,
    gradients: Kept<[f32; 3]>,
    /// Whether to keep anything: only for sources that do not seek.
    keep_scalars: bool,
    keep_gradients: bool,
}

impl Carry {
    /// Keep layers `from..` of a window starting at layer `first`, from
    /// the window itself (its extraction is over).
    fn keep_window(
        &mut self,
        volume: Volume,
        gradients: Option<Gradients>,
        first: usize,
        from: Option<usize>,
        grid: &Grid,
    ) {
        let layer = grid.dims()[0] * grid.dims()[1];
        if self.keep_scalars {
            self.scalars
                .keep_owned(volume.into_values(), first, from, layer);
        }
        match gradients.and_then(Gradients::into_dense) {
            Some(g) if self.keep_gradients => self.gradients.keep_owned(g, first, from, layer),
            _ => self.gradients.values.clear(),
        }
    }
}

/// Vertex layers `first..` of one kind of value.
struct Kept<T> {
    first: usize,
    values: Vec<T>,
}

impl<T> Default for Kept<T> {
    fn default() -> Self {
        Self {
            first: 0,
            values: Vec::new(),
        }
    }
}

impl<T: Copy> Kept<T> {
    /// Layers `z0..z1` of `layer` values each: the kept ones, then the rest
    /// from `read`, in the kept layers' own allocation.
    fn take(
        &mut self,
        z0: usize,
        z1: usize,
        layer: usize,
        read: impl FnOnce(usize, usize) -> Result<Vec<T>>,
    ) -> Result<Vec<T>> {
        let mut out = std::mem::take(&mut self.values);
        let kept_end = (self.first + out.len() / layer).min(z1);
        if out.is_empty() || self.first > z0 || kept_end <= z0 {
            return read(z0, z1);
        }
        out.truncate((kept_end - self.first) * layer);
        out.drain(..(z0 - self.first) * layer);
        if kept_end < z1 {
            out.extend_from_slice(&read(kept_end, z1)?);
        }
        Ok(out)
    }

    /// Keep layers `from..` of `values` (layers `first..`), or nothing.
    fn keep(&mut self, values: &[T], first: usize, from: Option<usize>, layer: usize) {
        self.values.clear();
        if let Some(from) = from.filter(|&f| f >= first) {
            self.first = from;
            self.values = values[(from - first) * layer..].to_vec();
        }
    }

    /// [`Self::keep`] from a window's own values, which it takes over.
    fn keep_owned(&mut self, mut values: Vec<T>, first: usize, from: Option<usize>, layer: usize) {
        self.values.clear();
        if let Some(from) = from.filter(|&f| f >= first) {
            values.drain(..(from - first) * layer);
            self.first = from;
            self.values = values;
        }
    }
}

/// The mesh of the blocks' triangles (in block order, each block's sorted:
/// so sorted) and their vertices; a vertex two blocks placed differently is
/// a seam disagreement.
fn stitch(triangles: Vec<KeyTriangle>, mut vertices: Vec<KeyVertex>, halo: usize) -> Result<Mesh> {
    use rayon::prelude::*;
    vertices.par_sort_unstable_by_key(|v| v.0);
    let mut unique: Vec<KeyVertex> = Vec::with_capacity(vertices.len());
    for v in vertices {
        match unique.last() {
            Some(u) if u.0 == v.0 => {
                if u.1.map(f32::to_bits) != v.1.map(f32::to_bits) || u.2 != v.2 {
                    return Err(Error::BlockSeam {
                        layer: usize::MAX,
                        halo,
                    });
                }
            }
            _ => unique.push(v),
        }
    }
    if unique.len() > u32::MAX as usize {
        return Err(Error::TooManyVertices {
            count: unique.len(),
        });
    }
    let id = |k: u64| {
        unique
            .binary_search_by_key(&k, |v| v.0)
            .map_or(u32::MAX, |i| i as u32)
    };
    let out_tri: Vec<[u32; 3]> = triangles.par_iter().map(|t| t.map(id)).collect();
    let has_kinds = unique.first().is_some_and(|v| v.2.is_some());
    Ok(Mesh {
        positions: unique.iter().map(|v| v.1).collect(),
        feature_kind: has_kinds.then(|| {
            unique
                .iter()
                .map(|v| v.2.unwrap_or(FeatureKind::Smooth))
                .collect()
        }),
        triangles: out_tri,
    })
}
