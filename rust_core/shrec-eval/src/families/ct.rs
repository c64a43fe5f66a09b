//! CT-like volumes of the benchmark families: what a scanner would record of
//! the solid instead of its distance field, for testing the scanned-data path
//! (computed reliable gradients, section 9; material above the isovalue,
//! [`shrec::Inside::Above`]).
//!
//! The solid of an [`Instance`] is `f <= isovalue` (its field is
//! distance-like and grows outwards). A CT volume is made in four steps:
//!
//! 1. **Partial volume.** Each vertex stands for a voxel, the box of one grid
//!    spacing per axis centred on it. Its intensity is
//!    `air + (material - air) * fraction`, where `fraction` is the part of the
//!    box inside the solid, estimated by the sign of the field at
//!    `n x n x n` sub-samples on a regular midpoint lattice of the box.
//! 2. **Point-spread function.** A separable Gaussian, isotropic in world
//!    space (see [`CtParams::psf_sigma_cubes`]), truncated at 3 sigma,
//!    normalized, with replicated boundary values.
//! 3. **Noise.** Additive Gaussian noise, one independent draw per vertex from
//!    a counter-based stream (see [`CtParams::noise_seed`]).
//! 4. **Quantization.** Rounded to the nearest integer and clamped to the
//!    16-bit range `0..=65535`, stored as `f32` (exact for every integer up
//!    to 2^24).
//!
//! A plane cuts a voxel box (centrally symmetric) into parts whose fractions
//! at distances `d` and `-d` add up to 1, and the Gaussian is symmetric, so on
//! a flat face the level halfway between air and material, the returned
//! isovalue, stays on the true surface.
//!
//! Every value depends only on its own inputs and is summed in a fixed order,
//! so the volume is the same bytes for every number of threads. Across
//! platforms, the kernel weights (`exp`) and the noise (`ln`, `cos`) come
//! from libm, whose last bit may differ; that changes a rounded intensity
//! only when the bit decides a tie at .5, which is practically never.

use super::rng::{mix64, SplitMix64};
use super::{family_grid, Family, Instance};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use shrec::{Grid, Volume};

/// Largest intensity of the 16-bit scale.
pub const INTENSITY_MAX: f64 = 65_535.0;

/// Largest accepted [`CtParams::subsamples`]: 16^3 = 4096 field evaluations
/// per boundary voxel is already far beyond what the 1/64 steps of the
/// default need.
pub const MAX_SUBSAMPLES: usize = 16;

/// Base of the noise stream tags: the family's stream tag (1 to 4) is added,
/// so the noise never shares a stream with an object's placement (tags 1 to
/// 4) and two families with the same seed get different noise. Part of the
/// reproducibility contract, never to be changed.
const NOISE_STREAM_TAG_BASE: u64 = 0x4354_0000;

/// Gaussian kernels end at this many sigmas (the omitted tails weigh 0.27%).
const PSF_TRUNCATION_SIGMAS: f64 = 3.0;

/// Slack for rounding in the field values (world units, far above the
/// fields' f64 rounding errors of about 1e-13 and far below a sub-sample
/// step), so a voxel is only ever skipped when it is certainly on one side.
const CLASSIFY_TOLERANCE: f64 = 1e-9;

/// How a CT-like volume is made from a family instance (see the module
/// documentation). Every field has a default, so `{}` in JSON is valid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CtParams {
    /// Intensity of the solid material on the 16-bit scale (default 3000).
    /// Must be brighter than [`CtParams::air_intensity`], as in CT, where
    /// the solid is denser than the air around it.
    pub material_intensity: f64,
    /// Intensity of the air around the solid (default 1000).
    pub air_intensity: f64,
    /// Standard deviation of the Gaussian point-spread function in cubes of
    /// the finest axis (default 0.7): world sigma = this * the smallest
    /// spacing, the same along every axis, so an anisotropic grid blurs the
    /// same physical amount as an isotropic one, as a scanner's PSF does not
    /// depend on how densely the slices are sampled. Along a coarser axis the
    /// kernel is narrower in samples (0.28 samples at spacing 2.5); below 1/3
    /// sample, truncation at 3 sigma leaves the identity. 0 means no blur.
    pub psf_sigma_cubes: f64,
    /// Standard deviation of the additive Gaussian noise as a fraction of the
    /// contrast `material - air` (default 0.01, 20 intensity units for the
    /// default intensities). 0 means no noise.
    pub noise_fraction: f64,
    /// Selects one noise realization (default 0). The stream key is
    /// `mix64(SplitMix64::stream(instance seed, 0x4354_0000 + family
    /// tag).next_u64() ^ noise_seed)` and vertex `v` draws two uniforms from
    /// `SplitMix64::stream(key, v)` for one Box-Muller normal. The noise thus
    /// follows the family seed (another object, other noise) and, for one
    /// object, this field (another value, other noise), and each vertex's
    /// draw is independent of the order in which vertices are visited.
    pub noise_seed: u64,
    /// Sub-samples per axis for the partial-volume fraction (default 4, so
    /// fractions come in steps of 1/64), 1 to [`MAX_SUBSAMPLES`].
    pub subsamples: usize,
}

impl Default for CtParams {
    fn default() -> Self {
        Self {
            material_intensity: 3000.0,
            air_intensity: 1000.0,
            psf_sigma_cubes: 0.7,
            noise_fraction: 0.01,
            noise_seed: 0,
            subsamples: 4,
        }
    }
}

impl CtParams {
    /// The isovalue of the material surface: halfway between air and
    /// material.
    pub fn isovalue(&self) -> f64 {
        0.5 * (self.air_intensity + self.material_intensity)
    }

    /// Material minus air intensity.
    pub fn contrast(&self) -> f64 {
        self.material_intensity - self.air_intensity
    }

    /// Standard deviation of the noise in intensity units.
    pub fn noise_sigma(&self) -> f64 {
        self.noise_fraction * self.contrast()
    }

    /// Check every field; the error names the first offending one.
    pub fn validate(&self) -> Result<(), CtError> {
        let bad = |name, value, expected| {
            Err(CtError::BadParameter {
                name,
                value,
                expected,
            })
        };
        let in_range = |x: f64| x.is_finite() && (0.0..=INTENSITY_MAX).contains(&x);
        if !in_range(self.air_intensity) {
            return bad("air_intensity", self.air_intensity, "a number in 0..=65535");
        }
        if !in_range(self.material_intensity) {
            return bad(
                "material_intensity",
                self.material_intensity,
                "a number in 0..=65535",
            );
        }
        if self.material_intensity <= self.air_intensity {
            return bad(
                "material_intensity",
                self.material_intensity,
                "brighter than air_intensity",
            );
        }
        if !(self.psf_sigma_cubes.is_finite() && self.psf_sigma_cubes >= 0.0) {
            return bad(
                "psf_sigma_cubes",
                self.psf_sigma_cubes,
                "a finite number >= 0",
            );
        }
        if !(self.noise_fraction.is_finite() && self.noise_fraction >= 0.0) {
            return bad(
                "noise_fraction",
                self.noise_fraction,
                "a finite number >= 0",
            );
        }
        if !(1..=MAX_SUBSAMPLES).contains(&self.subsamples) {
            return bad("subsamples", self.subsamples as f64, "an integer in 1..=16");
        }
        Ok(())
    }
}

/// Why a CT volume could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CtError {
    #[error("CT parameter {name} is {value}; it must be {expected}")]
    BadParameter {
        name: &'static str,
        value: f64,
        expected: &'static str,
    },
    #[error(transparent)]
    Grid(#[from] shrec::Error),
}

/// The CT-like volume of `instance` on `grid` and its isovalue
/// ([`CtParams::isovalue`]); the material is above it. Any grid works, also
/// one covering only part of the object (the blur then replicates the
/// grid's outer values).
pub fn ct_volume(
    instance: &Instance,
    grid: &Grid,
    params: &CtParams,
) -> Result<(Volume, f64), CtError> {
    params.validate()?;
    let fractions = solid_fractions(instance, grid, params.subsamples, true);
    let mut values = blur(fractions, grid, params.psf_sigma_cubes);
    let key = noise_key(instance, params.noise_seed);
    to_intensities(&mut values, grid, params, key);
    Ok((Volume::new(*grid, values)?, params.isovalue()))
}

/// Noise stream tag of [`ct_from_distance`], beside the families' tags 1
/// to 4 under the same base. Part of the reproducibility contract.
const DISTANCE_STREAM_TAG: u64 = NOISE_STREAM_TAG_BASE + 0x100;

/// A CT-like volume of a solid given by a signed distance (negative inside)
/// sampled on its grid, such as a remeshed input's, and its isovalue. The
/// partial-volume fraction of a voxel is that of a flat surface at the
/// vertex's distance, `clamp(1/2 - d / h)` with `h` the finest spacing
/// (exact for a face aligned with the grid, within a few hundredths for
/// any other orientation); blur, noise (stream keyed by
/// [`CtParams::noise_seed`] alone) and quantization follow as for the
/// families. Values far outside the band (`|d|` over a cube) need only be
/// of the right sign.
pub fn ct_from_distance(distance: &Volume, params: &CtParams) -> Result<(Volume, f64), CtError> {
    params.validate()?;
    let grid = *distance.grid();
    let h = grid.finest_spacing();
    let fractions: Vec<f32> = distance
        .values()
        .par_iter()
        .map(|&d| (0.5 - f64::from(d) / h).clamp(0.0, 1.0) as f32)
        .collect();
    let mut values = blur(fractions, &grid, params.psf_sigma_cubes);
    let key = mix64(SplitMix64::stream(params.noise_seed, DISTANCE_STREAM_TAG).next_u64());
    to_intensities(&mut values, &grid, params, key);
    Ok((Volume::new(grid, values)?, params.isovalue()))
}

/// One CT-like benchmark volume.
#[derive(Debug, Clone)]
pub struct CtGenerated {
    pub instance: Instance,
    pub volume: Volume,
    pub isovalue: f64,
}

/// The family's grid at `spacing`, its seeded instance (the same object as
/// [`super::generate`] makes) and the instance's CT-like volume.
pub fn generate_ct(
    family: Family,
    seed: u64,
    spacing: [f64; 3],
    params: &CtParams,
) -> Result<CtGenerated, CtError> {
    let grid = family_grid(family, spacing)?;
    let instance = Instance::new(family, seed, &grid);
    let (volume, isovalue) = ct_volume(&instance, &grid, params)?;
    Ok(CtGenerated {
        instance,
        volume,
        isovalue,
    })
}

/// The fraction of each voxel box inside the solid, estimated from `n^3`
/// sub-samples.
///
/// The families' fields are distances or min/max of distances, hence
/// 1-Lipschitz: `|f(p) - f(q)| <= |p - q|`. A box lies within its half
/// diagonal of its centre, so when `|f - isovalue|` exceeds the half
/// diagonal the box is wholly on one side, and the same slack decides the
/// next vertices along the row as far as it reaches. With `skip` false every
/// voxel is sub-sampled (the reference for the tests of that shortcut).
fn solid_fractions(instance: &Instance, grid: &Grid, n: usize, skip: bool) -> Vec<f32> {
    let [nx, ny, _] = grid.dims();
    let s = grid.spacing();
    let iso = instance.isovalue();
    let half_diagonal = 0.5 * (s[0] * s[0] + s[1] * s[1] + s[2] * s[2]).sqrt();
    // Midpoints of n equal slices of [-s/2, s/2]: symmetric about the
    // centre, which keeps a flat face's 50% level on the face.
    let offsets: [Vec<f64>; 3] = [0, 1, 2].map(|a| {
        (0..n)
            .map(|m| ((m as f64 + 0.5) / n as f64 - 0.5) * s[a])
            .collect()
    });
    let per_sample = 1.0 / (n * n * n) as f32;
    let field = |p: [f64; 3]| instance.value_and_gradient(p).0;

    let mut fractions = vec![0f32; grid.num_vertices()];
    fractions
        .par_chunks_mut(nx)
        .enumerate()
        .for_each(|(row, line)| {
            let (j, k) = (row % ny, row / ny);
            let mut i = 0;
            while i < nx {
                let p = grid.position(i, j, k);
                let f = field(p);
                let slack = (f - iso).abs() - half_diagonal - CLASSIFY_TOLERANCE;
                if skip && slack > 0.0 {
                    // Vertex i + m is decided when m * sx < slack.
                    let reach = ((slack / s[0]).ceil() as usize).saturating_sub(1);
                    let last = (i + reach).min(nx - 1);
                    line[i..=last].fill(if f < iso { 1.0 } else { 0.0 });
                    i = last + 1;
                    continue;
                }
                let mut inside = 0u32;
                for dz in &offsets[2] {
                    for dy in &offsets[1] {
                        for dx in &offsets[0] {
                            if field([p[0] + dx, p[1] + dy, p[2] + dz]) <= iso {
                                inside += 1;
                            }
                        }
                    }
                }
                line[i] = inside as f32 * per_sample;
                i += 1;
            }
        });
    fractions
}

/// Normalized samples of a Gaussian with standard deviation `sigma` (in
/// samples) at the integer offsets within 3 sigma, centre in the middle.
fn gaussian_kernel(sigma: f64) -> Vec<f32> {
    if sigma <= 0.0 {
        return vec![1.0];
    }
    // The epsilon keeps a tap that sits exactly at 3 sigma (sigma = 1).
    let radius = (PSF_TRUNCATION_SIGMAS * sigma + 1e-9).floor() as i64;
    let weights: Vec<f64> = (-radius..=radius)
        .map(|t| (-((t * t) as f64) / (2.0 * sigma * sigma)).exp())
        .collect();
    let total: f64 = weights.iter().sum();
    weights.iter().map(|w| (w / total) as f32).collect()
}

/// The point-spread function: one separable Gaussian pass per axis, with
/// `sigma_cubes` in cubes of the finest axis (see
/// [`CtParams::psf_sigma_cubes`]).
fn blur(mut values: Vec<f32>, grid: &Grid, sigma_cubes: f64) -> Vec<f32> {
    let sigma_world = sigma_cubes * grid.finest_spacing();
    let spacing = grid.spacing();
    let mut scratch = Vec::new();
    for (axis, s) in spacing.into_iter().enumerate() {
        let kernel = gaussian_kernel(sigma_world / s);
        if kernel.len() == 1 {
            continue;
        }
        scratch.resize(values.len(), 0.0);
        blur_axis(&values, &mut scratch, grid.dims(), axis, &kernel);
        std::mem::swap(&mut values, &mut scratch);
    }
    values
}

/// One pass of `kernel` along `axis` from `src` into `dst`, indices clamped
/// to the grid (replicated boundary). Output rows (along x) are filled in
/// parallel; each sum runs over the kernel in the same order on every
/// thread count.
fn blur_axis(src: &[f32], dst: &mut [f32], dims: [usize; 3], axis: usize, kernel: &[f32]) {
    let [nx, ny, nz] = dims;
    let radius = kernel.len() / 2;
    let source_index =
        |pos: usize, tap: usize, len: usize| (pos + tap).saturating_sub(radius).min(len - 1);
    dst.par_chunks_mut(nx).enumerate().for_each(|(row, out)| {
        let (j, k) = (row % ny, row / ny);
        if axis == 0 {
            let line = &src[row * nx..][..nx];
            for (i, o) in out.iter_mut().enumerate() {
                *o = kernel
                    .iter()
                    .enumerate()
                    .map(|(t, w)| w * line[source_index(i, t, nx)])
                    .sum();
            }
        } else {
            // Whole rows at a time: contiguous reads, the inner loop
            // vectorizes.
            out.fill(0.0);
            for (t, &w) in kernel.iter().enumerate() {
                let src_row = if axis == 1 {
                    source_index(j, t, ny) + ny * k
                } else {
                    j + ny * source_index(k, t, nz)
                };
                for (o, &x) in out.iter_mut().zip(&src[src_row * nx..][..nx]) {
                    *o += w * x;
                }
            }
        }
    });
}

/// The key of the noise stream (see [`CtParams::noise_seed`]).
fn noise_key(instance: &Instance, noise_seed: u64) -> u64 {
    let tag = NOISE_STREAM_TAG_BASE + instance.family().stream_tag();
    mix64(SplitMix64::stream(instance.seed(), tag).next_u64() ^ noise_seed)
}

/// A standard normal draw for vertex `v` (Box-Muller, cosine branch only:
/// one draw per vertex keeps each vertex's noise independent of the others'
/// existence, so any sub-range of the grid could be regenerated alone).
fn vertex_normal(key: u64, v: usize) -> f64 {
    let mut rng = SplitMix64::stream(key, v as u64);
    // 1 - [0, 1) is in (0, 1], so the logarithm is finite.
    let u1 = 1.0 - rng.unit_f64();
    let u2 = rng.unit_f64();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

/// Fractions to quantized intensities with noise, in place.
fn to_intensities(values: &mut [f32], grid: &Grid, params: &CtParams, key: u64) {
    let [nx, ny, _] = grid.dims();
    let air = params.air_intensity;
    let contrast = params.contrast();
    let sigma = params.noise_sigma();
    let slice = nx * ny;
    values
        .par_chunks_mut(slice)
        .enumerate()
        .for_each(|(k, part)| {
            for (local, x) in part.iter_mut().enumerate() {
                let mut intensity = air + contrast * f64::from(*x);
                if sigma > 0.0 {
                    intensity += sigma * vertex_normal(key, k * slice + local);
                }
                *x = intensity.round().clamp(0.0, INTENSITY_MAX) as f32;
            }
        });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernels_are_normalized_symmetric_and_truncated_at_three_sigma() {
        assert_eq!(gaussian_kernel(0.0), vec![1.0]);
        assert_eq!(gaussian_kernel(0.3), vec![1.0]);
        assert_eq!(gaussian_kernel(0.7).len(), 5);
        assert_eq!(gaussian_kernel(1.0).len(), 7);
        for sigma in [0.4, 0.7, 1.0, 2.3] {
            let k = gaussian_kernel(sigma);
            let total: f32 = k.iter().sum();
            assert!((total - 1.0).abs() < 1e-6, "{sigma}: {total}");
            let reversed: Vec<f32> = k.iter().rev().copied().collect();
            assert_eq!(k, reversed);
        }
    }

    /// Where the field crosses the isovalue on the lines through the
    /// centre of the object's bounding box along each axis.
    fn surface_points(instance: &Instance) -> Vec<[f64; 3]> {
        let (lo, hi) = instance.bounds();
        let centre = [0, 1, 2].map(|a| 0.5 * (lo[a] + hi[a]));
        let iso = instance.isovalue();
        let f = |p: [f64; 3]| instance.value_and_gradient(p).0 - iso;
        let mut points = Vec::new();
        for axis in 0..3 {
            let steps = ((hi[axis] - lo[axis]) / 0.25).ceil() as usize + 8;
            let at = |m: usize| {
                let mut p = centre;
                p[axis] = lo[axis] - 1.0 + 0.25 * m as f64;
                p
            };
            for m in 0..steps {
                if (f(at(m)) <= 0.0) != (f(at(m + 1)) <= 0.0) {
                    points.push(at(m));
                }
            }
        }
        points
    }

    #[test]
    fn skipping_far_voxels_matches_sub_sampling_every_voxel() {
        for family in Family::ALL {
            for spacing in [[1.0; 3], [1.0, 1.0, 2.5]] {
                let full = family_grid(family, spacing).unwrap();
                let instance = Instance::new(family, 5, &full);
                let points = surface_points(&instance);
                assert!(points.len() >= 2, "{family}: {points:?}");
                for p in points {
                    // Off the lattice on purpose: the surface meets the
                    // boxes anywhere.
                    let origin = [0, 1, 2].map(|a| p[a] - 6.3 * spacing[a]);
                    let grid = Grid::new([13, 12, 11], spacing, origin).unwrap();
                    let fast = solid_fractions(&instance, &grid, 4, true);
                    let slow = solid_fractions(&instance, &grid, 4, false);
                    assert_eq!(fast, slow, "{family} {spacing:?} at {p:?}");
                    assert!(fast.iter().any(|&x| x > 0.0 && x < 1.0));
                }
            }
        }
    }

    #[test]
    fn noise_keys_follow_seed_family_and_noise_seed() {
        let grid = family_grid(Family::Cone, [1.0; 3]).unwrap();
        let a = Instance::new(Family::Cone, 1, &grid);
        let b = Instance::new(Family::Cone, 2, &grid);
        let c = Instance::new(Family::Cannon, 1, &grid);
        let keys = [
            noise_key(&a, 0),
            noise_key(&a, 1),
            noise_key(&b, 0),
            noise_key(&c, 0),
        ];
        let distinct: std::collections::HashSet<u64> = keys.into_iter().collect();
        assert_eq!(distinct.len(), 4);
        assert_eq!(noise_key(&a, 0), noise_key(&a.clone(), 0));
    }

    #[test]
    fn normal_draws_have_unit_variance() {
        let n = 100_000;
        let draws: Vec<f64> = (0..n).map(|v| vertex_normal(42, v)).collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        let var = draws.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(mean.abs() < 0.02, "{mean}");
        assert!((var - 1.0).abs() < 0.02, "{var}");
    }
}
