//! `shrec remesh`: a triangle mesh rebuilt through its signed distance.

use crate::commands::CmdResult;
use crate::progress::{bar, StageBar};
use clap::Args;
use shrec::{Inside, Method, Params};
use shrec_eval::families::{ct_from_distance, CtParams};
use shrec_eval::suite::DEFAULT_COMPUTED_NEIGHBOURHOOD;
use shrec_io::mesh::{read_mesh, write_mesh, MeshFormat};
use shrec_io::nrrd::{write_gradient_volume, write_scalar_volume, Encoding, WriteOptions};
use shrec_remesh::{signed_distance, RemeshParams, Resolution, Surface};
use std::path::PathBuf;
use std::time::Instant;

/// Cubes along the longest side when neither --cubes nor --voxel-size is given.
const DEFAULT_CUBES: usize = 200;

#[derive(Debug, Args)]
pub struct RemeshArgs {
    /// Input mesh (PLY, OBJ, OFF or STL). Holes, non-manifold edges and self-intersections
    /// are fine: the inside is where the generalized winding number is at least one half.
    pub mesh: PathBuf,
    /// Cubes along the longest side of the mesh's bounding box (default 200).
    #[arg(long, conflicts_with = "voxel_size")]
    pub cubes: Option<usize>,
    /// Edge length of the cubes in the mesh's units, instead of --cubes.
    #[arg(long)]
    pub voxel_size: Option<f64>,
    /// shrec (the default), dc (plain dual contouring), mergesharp, mc (Marching Cubes) or
    /// dualmc (Manifold Dual Marching Cubes).
    #[arg(long, default_value = "shrec")]
    pub method: Method,
    /// Output mesh; format by extension (.ply binary, .obj, .off, .stl).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Write PLY as ascii instead of binary.
    #[arg(long)]
    pub ascii: bool,
    /// Half-width of the distance band in cubes (default: what the gradient neighbourhood
    /// reads, 3.71 for k = 3; with --ct, what the blur reads, 3.1 for --psf 0.7).
    #[arg(long)]
    pub band: Option<f64>,
    /// Also write the signed distance (NRRD, negative inside; the CT-like volume with --ct).
    #[arg(long)]
    pub volume_out: Option<PathBuf>,
    /// Also write the exact gradients of the distance (NRRD, sizes 3 X Y Z).
    #[arg(long)]
    pub grad_out: Option<PathBuf>,
    /// Extract from a CT-like volume made of the distance instead (blurred, noisy 16-bit
    /// intensities) with gradients computed from it, as from a scan of the part.
    #[arg(long)]
    pub ct: bool,
    /// CT: point-spread sigma in cubes.
    #[arg(long, default_value_t = 0.7)]
    pub psf: f64,
    /// CT: noise standard deviation as a fraction of the material/air contrast.
    #[arg(long, default_value_t = 0.01)]
    pub noise: f64,
    /// CT: seed of the noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Write the statistics (input, distance field, extraction) as JSON to this file.
    #[arg(long)]
    pub stats_json: Option<PathBuf>,
}

pub fn remesh(a: RemeshArgs) -> CmdResult {
    let start = Instant::now();
    let mesh = read_mesh(&a.mesh).map_err(|e| format!("reading {}: {e}", a.mesh.display()))?;
    let fail = |e: shrec_remesh::Error| format!("remeshing {}: {e}", a.mesh.display());
    let mut extract = Params {
        method: a.method,
        ..Params::default()
    };
    if a.ct {
        extract.isovert.neighbourhood = DEFAULT_COMPUTED_NEIGHBOURHOOD;
    }
    let params = RemeshParams {
        resolution: match a.voxel_size {
            Some(s) => Resolution::VoxelSize(s),
            None => Resolution::Cubes(a.cubes.unwrap_or(DEFAULT_CUBES)),
        },
        // A CT-like volume needs true distances only as far as the blur
        // reaches (3 sigma, plus the half cube of a voxel's partial volume);
        // its gradients come from the scalars.
        band_cubes: a.band.or(a.ct.then(|| (3.0 * a.psf + 1.0).max(2.0))),
        extract,
        ..RemeshParams::default()
    };
    let surface = Surface::new(&mesh).map_err(fail)?;
    let grid = params.grid(&surface).map_err(fail)?;
    let s = &surface.stats;
    say!(
        "{}: {} vertices, {} triangles ({} degenerate), {} boundary edges, {} non-manifold edges",
        a.mesh.display(),
        s.vertices,
        s.triangles,
        s.degenerate_triangles,
        s.boundary_edges,
        s.non_manifold_edges
    );
    let pb = bar(1000, "distance field");
    let mut sink = StageBar(pb.clone());
    let field = signed_distance(&surface, &grid, params.band(), &mut sink).map_err(fail)?;
    let d = &field.stats;
    say!(
        "distance field: grid {:?}, spacing {}, band {:.2} cubes, {} band vertices, {} winding numbers, {:.3} s (triangle scan {:.3} thread-seconds)",
        d.dims,
        grid.spacing()[0],
        d.band_cubes,
        d.band_vertices,
        d.winding_queries,
        d.seconds,
        d.scan_thread_seconds
    );
    let raw = |keys| WriteOptions {
        encoding: Encoding::Raw,
        key_values: keys,
    };
    if let Some(p) = &a.grad_out {
        write_gradient_volume(p, &grid, &field.gradients, &raw(Vec::new()))
            .map_err(|e| format!("writing {}: {e}", p.display()))?;
    }
    let (volume, gradients, iso, inside) = if a.ct {
        let ct = CtParams {
            psf_sigma_cubes: a.psf,
            noise_fraction: a.noise,
            noise_seed: a.seed,
            ..CtParams::default()
        };
        let (v, iso) = ct_from_distance(&field.volume, &ct).map_err(|e| e.to_string())?;
        let t = Instant::now();
        let g = shrec::gradient::reliable_gradients_for_extraction(
            &v,
            &shrec::gradient::ReliableParams::default(),
            iso,
            params.extract.isovert.neighbourhood,
        );
        say!(
            "CT-like volume: psf {} cubes, noise {}; reliable gradients {:.3} s",
            a.psf,
            a.noise,
            t.elapsed().as_secs_f64()
        );
        (v, g, iso, Inside::Above)
    } else {
        (field.volume, field.gradients, 0.0, Inside::Below)
    };
    if let Some(p) = &a.volume_out {
        let keys = vec![(crate::commands::ISOVALUE_KEY.into(), format!("{iso}"))];
        write_scalar_volume(p, &volume, &raw(keys))
            .map_err(|e| format!("writing {}: {e}", p.display()))?;
    }
    let extract = Params {
        isovalue: iso,
        inside,
        ..params.extract.clone()
    };
    pb.reset();
    let result = shrec::extract(&volume, Some(&gradients), &extract, &mut sink);
    pb.finish_and_clear();
    let extraction = result.map_err(|e| format!("extracting {}: {e}", a.mesh.display()))?;
    let format = match MeshFormat::from_path(&a.output).map_err(|e| e.to_string())? {
        MeshFormat::Ply { .. } => MeshFormat::Ply { ascii: a.ascii },
        f => f,
    };
    write_mesh(&a.output, &extraction.mesh, format)
        .map_err(|e| format!("writing {}: {e}", a.output.display()))?;
    let x = &extraction.stats;
    say!(
        "{}: {} active cubes, {} vertices, {} triangles, {:.3} s -> {}",
        x.method,
        x.active_cubes,
        x.vertices,
        x.triangles,
        x.total_seconds,
        a.output.display()
    );
    say!(
        "total: {:.3} s (reading the mesh, distance field, extraction, writing)",
        start.elapsed().as_secs_f64()
    );
    if let Some(p) = &a.stats_json {
        let json = serde_json::json!({
            "input": surface.stats,
            "distance": field.stats,
            "extraction": x,
            "total_seconds": start.elapsed().as_secs_f64(),
        });
        let text = serde_json::to_string_pretty(&json).map_err(|e| e.to_string())?;
        std::fs::write(p, text + "\n").map_err(|e| format!("writing {}: {e}", p.display()))?;
    }
    Ok(())
}
