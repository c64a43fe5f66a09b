//! The subcommands. Each returns a message for the user on failure.

use crate::progress::{bar, spinner, StageBar};
use clap::Args;
use shrec::{Inside, Method, Params};
use shrec_eval::families::{generate, generate_ct, CtParams, Family, DEFAULT_IDEAL_RESOLUTION};
use shrec_eval::metrics::{
    degree_test, evaluate, grid_boundary, EvalOptions, Report, GRID_BOUNDARY_MARGIN_CUBES,
};
use shrec_eval::suite::{
    format_table, run_suite, summarize, GradientSource, RunRecord, SuiteConfig,
    DEFAULT_COMPUTED_NEIGHBOURHOOD,
};
use shrec_io::inv3::read_inv3;
use shrec_io::mesh::{read_mesh, write_mesh, MeshFormat};
use shrec_io::nrrd::{
    read_gradient_volume, read_scalar_volume, write_gradient_volume, write_scalar_data,
    write_scalar_volume, Encoding, ScalarData, ScalarFile, WriteOptions,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

pub type CmdResult = Result<(), String>;

/// The NRRD key under which `shrec gen` records the isovalue.
pub const ISOVALUE_KEY: &str = shrec_io::nrrd::RECORDED_ISOVALUE_KEY;
const FAMILY_KEY: &str = "shrec_family";

#[derive(Debug, Args)]
pub struct GenArgs {
    /// twocubes, flange, cone or cannon.
    pub family: Family,
    /// Seed of the random orientation and placement.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Grid spacing along x, y, z; the grid is resampled so the object keeps its size.
    #[arg(long, num_args = 3, value_names = ["X", "Y", "Z"], default_values_t = [1.0, 1.0, 1.0])]
    pub spacing: Vec<f64>,
    /// Output scalar volume (NRRD).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Also write the exact gradients (NRRD, sizes 3 X Y Z).
    #[arg(long)]
    pub grad_out: Option<PathBuf>,
    /// Also write the ideal mesh of the level set (PLY, OBJ, OFF or STL by extension).
    #[arg(long)]
    pub ideal_out: Option<PathBuf>,
    /// Compress the volumes with gzip.
    #[arg(long)]
    pub gzip: bool,
    /// Write a CT-like volume instead of the distance field: 16-bit intensities, material
    /// bright, air dark, blurred and noisy (see --psf, --noise). No exact gradients then.
    #[arg(long)]
    pub ct: bool,
    /// CT: point-spread sigma in cubes of the finest spacing.
    #[arg(long, default_value_t = 0.7)]
    pub psf: f64,
    /// CT: noise standard deviation as a fraction of the material/air contrast.
    #[arg(long, default_value_t = 0.01)]
    pub noise: f64,
}

/// NRRD output options: gzip or raw, with these header key/values.
fn write_options(gzip: bool, key_values: Vec<(String, String)>) -> WriteOptions {
    WriteOptions {
        encoding: if gzip { Encoding::Gzip } else { Encoding::Raw },
        key_values,
    }
}

/// What `shrec gen` records in the header (the isovalue, which `shrec
/// extract` uses when `--iso` is not given, the family and the seed).
fn gen_keys(a: &GenArgs, isovalue: f64) -> Vec<(String, String)> {
    vec![
        (ISOVALUE_KEY.into(), format!("{isovalue}")),
        (FAMILY_KEY.into(), a.family.name().into()),
        ("shrec_seed".into(), a.seed.to_string()),
    ]
}

/// Write the ideal mesh of `instance`'s level set at the resolution the
/// suite measures against.
fn write_ideal(
    instance: &shrec_eval::families::Instance,
    spacing: [f64; 3],
    p: &Path,
) -> CmdResult {
    let ideal =
        instance.ideal_mesh(DEFAULT_IDEAL_RESOLUTION * spacing[0].min(spacing[1]).min(spacing[2]));
    let format = MeshFormat::from_path(p).map_err(|e| e.to_string())?;
    write_mesh(p, &ideal, format).map_err(|e| format!("writing {}: {e}", p.display()))?;
    say!(
        "ideal mesh: {} vertices, {} triangles -> {}",
        ideal.num_vertices(),
        ideal.num_triangles(),
        p.display()
    );
    Ok(())
}

pub fn gen(a: GenArgs) -> CmdResult {
    let spacing = [a.spacing[0], a.spacing[1], a.spacing[2]];
    let t = Instant::now();
    if a.ct {
        return gen_ct(&a, spacing, t);
    }
    let g =
        generate(a.family, a.seed, spacing).map_err(|e| format!("generating {}: {e}", a.family))?;
    let grid = *g.volume.grid();
    let opts = write_options(a.gzip, gen_keys(&a, g.isovalue));
    write_scalar_volume(&a.output, &g.volume, &opts)
        .map_err(|e| format!("writing {}: {e}", a.output.display()))?;
    if let Some(p) = &a.grad_out {
        write_gradient_volume(p, &grid, &g.gradients, &opts)
            .map_err(|e| format!("writing {}: {e}", p.display()))?;
    }
    if let Some(p) = &a.ideal_out {
        write_ideal(&g.instance, spacing, p)?;
    }
    let d = grid.dims();
    say!(
        "{} seed {}: {} x {} x {} vertices, spacing {} {} {} -> {} ({:.2} s)",
        a.family,
        a.seed,
        d[0],
        d[1],
        d[2],
        spacing[0],
        spacing[1],
        spacing[2],
        a.output.display(),
        t.elapsed().as_secs_f64()
    );
    say!("isovalue: {}", g.isovalue);
    Ok(())
}

/// How `shrec grad` and `shrec extract` compute gradients from scalars.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum GradientMethod {
    /// Central differences (one-sided at the grid boundary).
    Central,
    /// Central (or, at a kink, one-sided) differences kept only where their neighbours confirm
    /// them (along every axis one within 10 degrees, or along a coarse axis both within 10
    /// degrees times its step ratio): missing near sharp features (section 9).
    Reliable,
}

impl GradientMethod {
    fn name(self) -> &'static str {
        match self {
            Self::Central => "central",
            Self::Reliable => "reliable",
        }
    }

    /// Gradients at every vertex (for `shrec grad`).
    fn compute(self, volume: &shrec::Volume) -> shrec::Gradients {
        match self {
            Self::Central => shrec::gradient::central_differences(volume),
            Self::Reliable => shrec::gradient::reliable_gradients(
                volume,
                &shrec::gradient::ReliableParams::default(),
            ),
        }
    }

    /// Gradients where an extraction at `isovalue` with a `neighbourhood`^3
    /// subgrid reads them: reliable ones only near the surface.
    pub fn compute_for_extraction(
        self,
        volume: &shrec::Volume,
        isovalue: f64,
        neighbourhood: usize,
    ) -> shrec::Gradients {
        match self {
            Self::Central => shrec::gradient::central_differences(volume),
            Self::Reliable => shrec::gradient::reliable_gradients_for_extraction(
                volume,
                &shrec::gradient::ReliableParams::default(),
                isovalue,
                neighbourhood,
            ),
        }
    }
}

#[derive(Debug, Args)]
pub struct GradArgs {
    /// Input scalar volume (NRRD, or an InVesalius project .inv3).
    pub volume: PathBuf,
    /// Output gradient volume (NRRD, sizes 3 X Y Z; zero vectors where missing).
    #[arg(short, long)]
    pub output: PathBuf,
    /// central or reliable.
    #[arg(long, default_value = "reliable")]
    pub method: GradientMethod,
    /// Compress the output with gzip.
    #[arg(long)]
    pub gzip: bool,
}

pub fn grad(a: GradArgs) -> CmdResult {
    let file = read_volume(&a.volume)?;
    let t = Instant::now();
    let g = a.method.compute(&file.volume);
    let seconds = t.elapsed().as_secs_f64();
    let opts = write_options(a.gzip, Vec::new());
    write_gradient_volume(&a.output, file.volume.grid(), &g, &opts)
        .map_err(|e| format!("writing {}: {e}", a.output.display()))?;
    let missing = (0..g.len()).filter(|&v| g.get(v).is_none()).count();
    say!(
        "{} gradients: {} of {} vertices missing, {:.3} s -> {}",
        a.method.name(),
        missing,
        g.len(),
        seconds,
        a.output.display()
    );
    Ok(())
}

/// `shrec gen --ct`: the CT-like volume of the family's object.
fn gen_ct(a: &GenArgs, spacing: [f64; 3], t: Instant) -> CmdResult {
    if a.grad_out.is_some() {
        return Err("--grad-out: a CT-like volume has no exact gradients; use shrec grad".into());
    }
    let params = CtParams {
        psf_sigma_cubes: a.psf,
        noise_fraction: a.noise,
        ..CtParams::default()
    };
    let g = generate_ct(a.family, a.seed, spacing, &params)
        .map_err(|e| format!("generating a CT-like {}: {e}", a.family))?;
    let mut keys = gen_keys(a, g.isovalue);
    keys.push(("shrec_ct_psf".into(), a.psf.to_string()));
    keys.push(("shrec_ct_noise".into(), a.noise.to_string()));
    let opts = write_options(a.gzip, keys);
    write_scalar_volume(&a.output, &g.volume, &opts)
        .map_err(|e| format!("writing {}: {e}", a.output.display()))?;
    if let Some(p) = &a.ideal_out {
        write_ideal(&g.instance, spacing, p)?;
    }
    say!(
        "CT-like {} seed {}: {:?} vertices, psf {} cubes, noise {} of the contrast, {:.3} s -> {}",
        a.family,
        a.seed,
        g.volume.grid().dims(),
        a.psf,
        a.noise,
        t.elapsed().as_secs_f64(),
        a.output.display()
    );
    say!("isovalue: {}", g.isovalue);
    Ok(())
}

#[derive(Debug, Args)]
pub struct ExtractArgs {
    /// Input scalar volume (NRRD, attached or detached header, or an InVesalius project .inv3).
    pub volume: PathBuf,
    /// Isovalue; defaults to the value `shrec gen` recorded in the file.
    #[arg(long)]
    pub iso: Option<f64>,
    /// Gradient volume (NRRD, sizes 3 X Y Z) on the same grid. Without it, gradients are
    /// computed from the scalars (see --gradients).
    #[arg(long)]
    pub grad: Option<PathBuf>,
    /// Without --grad: compute reliable gradients (missing near sharp features, the default)
    /// or central differences from the scalars.
    #[arg(long, default_value = "reliable")]
    pub gradients: GradientMethod,
    /// k of the k x k x k gradient neighbourhood (section 9): 3, 5, 7 or 9. Default 3 with
    /// --grad (exact gradients), 7 with computed gradients.
    #[arg(long)]
    pub neighbourhood: Option<usize>,
    /// shrec (the default), dc (plain dual contouring), mergesharp, mc (Marching Cubes) or
    /// dualmc (Manifold Dual Marching Cubes).
    #[arg(long, default_value = "shrec")]
    pub method: Method,
    /// Which side is the solid: auto (the side touching the grid boundary less), below or above.
    #[arg(long, default_value = "auto")]
    pub inside: Inside,
    /// Output mesh; format by extension (.ply binary, .obj, .off, .stl).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Write PLY as ascii instead of binary.
    #[arg(long)]
    pub ascii: bool,
    /// Write the extraction statistics as JSON to this file.
    #[arg(long)]
    pub stats_json: Option<PathBuf>,
    /// Turn off the manifold rule of dual Marching Cubes (for comparison only).
    #[arg(long, hide = true)]
    pub no_manifold_rule: bool,
    /// Memory budget (bytes, or a number with K, M or G): extract block by block, reading a NRRD
    /// volume a few layers at a time, so that the working set stays under the budget. The mesh
    /// is the same, byte for byte, as without it.
    #[arg(long, value_parser = parse_bytes)]
    pub max_memory: Option<usize>,
    /// Cube layers per block (blocked extraction; chosen from --max-memory when not given).
    #[arg(long)]
    pub block_layers: Option<usize>,
    /// Ghost cube layers read on each side of a block; doubled automatically where blocks
    /// disagree.
    #[arg(long, default_value_t = shrec::blocks::DEFAULT_HALO)]
    pub block_halo: usize,
    /// Blocks extracted side by side (blocked extraction): faster where the algorithm's
    /// sequential stages dominate; the blocks share --max-memory.
    #[arg(long, default_value_t = 1)]
    pub blocks_at_once: usize,
}

/// A byte count: a plain number or one with a K, M or G suffix (powers of 1024).
pub fn parse_bytes(s: &str) -> Result<usize, String> {
    let t = s.trim();
    let (num, mult) = match t.char_indices().last() {
        Some((i, c)) if c.is_ascii_alphabetic() => match c.to_ascii_uppercase() {
            'K' => (&t[..i], 1 << 10),
            'M' => (&t[..i], 1 << 20),
            'G' => (&t[..i], 1 << 30),
            // "2T" is a number with a suffix we do not know; "lots" is no
            // number at all, which the parse below says.
            _ if t[..i].trim().parse::<f64>().is_ok() => {
                return Err(format!("\"{s}\": unknown size suffix {c} (use K, M or G)"))
            }
            _ => (t, 1),
        },
        _ => (t, 1),
    };
    let n: f64 = num
        .trim()
        .parse()
        .map_err(|_| format!("\"{s}\" is not a size (a number, optionally with K, M or G)"))?;
    if !(n.is_finite() && n > 0.0) {
        return Err(format!("\"{s}\": the size must be positive"));
    }
    Ok((n * mult as f64) as usize)
}

/// Whether `path` names an InVesalius project (`.inv3`, any case).
fn is_inv3(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("inv3"))
}

/// Reads a scalar volume: an InVesalius project (`.inv3`) or a NRRD file.
pub fn read_volume(path: &Path) -> Result<ScalarFile, String> {
    let result = if is_inv3(path) {
        read_inv3(path).map_err(|e| e.to_string())
    } else {
        read_scalar_volume(path).map_err(|e| e.to_string())
    };
    result.map_err(|e| format!("reading {}: {e}", path.display()))
}

pub fn recorded_isovalue(file: &ScalarFile) -> Option<f64> {
    recorded_in(&file.key_values)
}

/// The isovalue `shrec gen` recorded among a NRRD header's key/values.
fn recorded_in(key_values: &[(String, String)]) -> Option<f64> {
    key_values
        .iter()
        .find(|(k, _)| k == ISOVALUE_KEY)
        .and_then(|(_, v)| v.trim().parse().ok())
}

/// `--iso`, or else the isovalue the volume's header records.
fn chosen_isovalue(a: &ExtractArgs, key_values: &[(String, String)]) -> Result<f64, String> {
    a.iso.or_else(|| recorded_in(key_values)).ok_or_else(|| {
        format!(
            "no --iso given and {} records no {ISOVALUE_KEY} value",
            a.volume.display()
        )
    })
}

/// A gradient volume on another grid than the scalars'.
fn check_gradient_dims(path: &Path, got: [usize; 3], expected: [usize; 3]) -> CmdResult {
    if got == expected {
        return Ok(());
    }
    Err(format!(
        "gradient volume {} has {got:?} vertices but the scalar volume has {expected:?}",
        path.display()
    ))
}

/// How `--max-memory`, `--block-layers`, `--block-halo` and
/// `--blocks-at-once` cut the grid.
fn block_params(a: &ExtractArgs) -> shrec::BlockParams {
    shrec::BlockParams {
        layers: a.block_layers.unwrap_or(0),
        halo: a.block_halo,
        max_memory: a.max_memory.unwrap_or(0),
        concurrent: a.blocks_at_once,
    }
}

/// The gradients of a blocked extraction: those of `file` (from `--grad`),
/// or computed from the scalars as `--gradients` says.
fn block_gradients<'a>(
    a: &ExtractArgs,
    file: Option<&'a mut dyn shrec::blocks::GradientLayerSource>,
) -> shrec::BlockGradients<'a> {
    match (file, a.gradients) {
        _ if !a.method.needs_gradients() => shrec::BlockGradients::None,
        (Some(g), _) => shrec::BlockGradients::Layers(g),
        (None, GradientMethod::Reliable) => {
            shrec::BlockGradients::Reliable(shrec::gradient::ReliableParams::default())
        }
        (None, GradientMethod::Central) => shrec::BlockGradients::Central,
    }
}

pub fn extract(mut a: ExtractArgs) -> CmdResult {
    if a.max_memory.is_none() && a.block_layers.is_none() && !is_inv3(&a.volume) {
        // A volume the machine cannot hold whole goes block by block
        // rather than to the OOM killer.
        if let (Some(needed), Some(available)) = (
            crate::memory::whole_extraction_bytes(&a.volume),
            crate::memory::available_bytes()?,
        ) {
            if let Some(budget) = crate::memory::budget_when_short(needed, available) {
                eprintln!(
                    "note: extracting {} whole needs about {}, more than the {} available: extracting block by block within {} (--max-memory sets the budget)",
                    a.volume.display(),
                    shrec::ByteSize(needed),
                    shrec::ByteSize(available),
                    shrec::ByteSize(budget)
                );
                a.max_memory = Some(budget);
            }
        }
    }
    if (a.max_memory.is_some() || a.block_layers.is_some()) && !is_inv3(&a.volume) {
        return extract_streamed(a);
    }
    let file = read_volume(&a.volume)?;
    let iso = chosen_isovalue(&a, &file.key_values)?;
    let grid = *file.volume.grid();
    let gradients = match &a.grad {
        Some(p) => {
            let g = read_gradient_volume(p).map_err(|e| format!("reading {}: {e}", p.display()))?;
            check_gradient_dims(p, g.grid.dims(), grid.dims())?;
            if a.method.needs_gradients() {
                g.gradients
                    .check_usable()
                    .map_err(|e| format!("gradient volume {}: {e}", p.display()))?;
            }
            Some(g.gradients)
        }
        None if a.method.needs_gradients()
            && a.max_memory.is_none()
            && a.block_layers.is_none() =>
        {
            let t = Instant::now();
            let k = a.neighbourhood.unwrap_or(DEFAULT_COMPUTED_NEIGHBOURHOOD);
            let g = a.gradients.compute_for_extraction(&file.volume, iso, k);
            say!(
                "{} gradients from the scalars: {:.3} s",
                a.gradients.name(),
                t.elapsed().as_secs_f64()
            );
            Some(g)
        }
        None => None,
    };
    let params = extract_params(&a, iso);
    let pb = bar(1000, "extracting");
    let mut sink = StageBar(pb.clone());
    let result = if a.max_memory.is_some() || a.block_layers.is_some() {
        // Only NRRD files are read layer by layer (extract_streamed).
        if a.max_memory.is_some() {
            eprintln!(
                "note: {} is read whole; --max-memory bounds the blocks' working memory only",
                a.volume.display()
            );
        }
        let mut scalars = shrec::VolumeLayers {
            volume: &file.volume,
            gradients: gradients.as_ref(),
        };
        let mut grads = scalars;
        let file_grads = a
            .grad
            .is_some()
            .then_some(&mut grads as &mut dyn shrec::blocks::GradientLayerSource);
        let source = block_gradients(&a, file_grads);
        shrec::extract_blocked(&mut scalars, source, &params, &block_params(&a), &mut sink)
    } else {
        shrec::extract(&file.volume, gradients.as_ref(), &params, &mut sink)
    };
    pb.finish_and_clear();
    let extraction = result.map_err(|e| format!("extracting {}: {e}", a.volume.display()))?;
    report_extraction(&a, iso, &extraction, 4 * grid.num_vertices())
}

/// The parameters `shrec extract` runs with.
fn extract_params(a: &ExtractArgs, iso: f64) -> Params {
    let mut params = Params {
        isovalue: iso,
        method: a.method,
        inside: a.inside,
        manifold_rule: !a.no_manifold_rule,
        ..Params::default()
    };
    params.isovert.neighbourhood = a.neighbourhood.unwrap_or(if a.grad.is_some() {
        shrec::gradient::EXACT_GRADIENT_NEIGHBOURHOOD
    } else {
        DEFAULT_COMPUTED_NEIGHBOURHOOD
    });
    params
}

/// `shrec extract` of a NRRD volume block by block, reading a few layers
/// at a time: the whole volume is never in memory.
fn extract_streamed(a: ExtractArgs) -> CmdResult {
    let open = |p: &Path| {
        shrec_io::NrrdSlabReader::open(p).map_err(|e| format!("reading {}: {e}", p.display()))
    };
    let mut scalars = open(&a.volume)?;
    let grid = scalars.grid();
    let iso = chosen_isovalue(&a, scalars.key_values())?;
    let mut grad_reader = a.grad.as_deref().map(open).transpose()?;
    if let (Some(g), Some(p)) = (&grad_reader, &a.grad) {
        check_gradient_dims(p, g.dims(), grid.dims())?;
    }
    let gradients = block_gradients(
        &a,
        grad_reader
            .as_mut()
            .map(|g| g as &mut dyn shrec::blocks::GradientLayerSource),
    );
    let params = extract_params(&a, iso);
    let blocks = block_params(&a);
    let pb = bar(1000, "extracting");
    let mut sink = StageBar(pb.clone());
    let result = shrec::extract_blocked(&mut scalars, gradients, &params, &blocks, &mut sink);
    pb.finish_and_clear();
    let extraction = result.map_err(|e| format!("extracting {}: {e}", a.volume.display()))?;
    report_extraction(&a, iso, &extraction, 4 * grid.num_vertices())
}

/// Write the mesh and print what `shrec extract` reports.
fn report_extraction(
    a: &ExtractArgs,
    iso: f64,
    extraction: &shrec::Extraction,
    volume_bytes: usize,
) -> CmdResult {
    let format = match MeshFormat::from_path(&a.output).map_err(|e| e.to_string())? {
        MeshFormat::Ply { .. } => MeshFormat::Ply { ascii: a.ascii },
        f => f,
    };
    write_mesh(&a.output, &extraction.mesh, format)
        .map_err(|e| format!("writing {}: {e}", a.output.display()))?;
    let s = &extraction.stats;
    say!(
        "{}: isovalue {iso}, {} active cubes, {} vertices, {} triangles, solid {} the isovalue, {:.3} s -> {}",
        s.method,
        s.active_cubes,
        s.vertices,
        s.triangles,
        s.inside,
        s.total_seconds,
        a.output.display()
    );
    if s.blocks > 0 {
        say!(
            "blocks: {}, {} ghost layers each side",
            s.blocks,
            s.block_halo
        );
    }
    if let Some(kinds) = &extraction.mesh.feature_kind {
        let count = |k| kinds.iter().filter(|&&f| f == k).count();
        say!(
            "features: {} edge vertices, {} corner vertices",
            count(shrec::FeatureKind::Edge),
            count(shrec::FeatureKind::Corner)
        );
    }
    let peak = crate::bench::peak_rss_bytes();
    if peak > 0 {
        say!(
            "peak resident memory: {:.1} MiB ({:.2} x the volume as f32)",
            peak as f64 / (1u64 << 20) as f64,
            peak as f64 / volume_bytes as f64
        );
    }
    if let Some(p) = &a.stats_json {
        let json = serde_json::to_string_pretty(s).map_err(|e| e.to_string())?;
        std::fs::write(p, json + "\n").map_err(|e| format!("writing {}: {e}", p.display()))?;
    }
    Ok(())
}

#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// Input scalar volume (NRRD, or an InVesalius project .inv3).
    pub volume: PathBuf,
    /// Output NRRD volume, in the sample type of the input.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Compress the output with gzip.
    #[arg(long)]
    pub gzip: bool,
}

pub fn convert(a: ConvertArgs) -> CmdResult {
    let file = read_volume(&a.volume)?;
    let data = ScalarData::from_f32(file.scalar_type, file.volume.values());
    let opts = write_options(a.gzip, file.key_values.clone());
    write_scalar_data(&a.output, file.volume.grid(), &data, &opts)
        .map_err(|e| format!("writing {}: {e}", a.output.display()))?;
    say!(
        "{:?} vertices, spacing {:?}, {} -> {}",
        file.volume.grid().dims(),
        file.volume.grid().spacing(),
        file.scalar_type,
        a.output.display()
    );
    Ok(())
}

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The mesh to measure (PLY, OBJ or OFF).
    pub mesh: PathBuf,
    /// The ideal mesh to measure angle distance and Hausdorff distance against; without
    /// --corners or a family volume, its own sharp-edge graph is the degree test's reference.
    #[arg(long)]
    pub ideal: Option<PathBuf>,
    /// The volume the mesh came from: its grid box sets the rescale to the unit cube, and a
    /// family recorded by `shrec gen` sets the expected number of corners.
    #[arg(long)]
    pub volume: Option<PathBuf>,
    /// Expected number of vertices of degree other than 2 in the sharp-edge graph (20 for
    /// TwoCubes). Default: the family's count with --volume, else the ideal mesh's own count.
    #[arg(long)]
    pub corners: Option<usize>,
    /// Epsilon of the extended neighbourhood, in the frame rescaled to the unit cube.
    #[arg(long, default_value_t = 0.01)]
    pub eps: f64,
    /// Mesh edges with a dihedral angle below this (degrees) are sharp.
    #[arg(long, default_value_t = 140.0)]
    pub dihedral: f64,
    /// Print one run object of the benchmark JSON instead of a report.
    #[arg(long)]
    pub json: bool,
    /// Also list the N triangles farthest in angle from the ideal mesh (with --ideal): where
    /// a mesh goes wrong.
    #[arg(long, default_value_t = 0)]
    pub worst: usize,
}

/// The `n` triangles of `mesh` with the largest oriented angle to `ideal`
/// within `eps` of the box's longest side, worst first.
fn print_worst(mesh: &shrec::Mesh, ideal: &shrec::Mesh, opts: &EvalOptions, n: usize) {
    let (lo, hi) = opts.bounds.unwrap_or_else(|| {
        ideal.positions.iter().fold(
            ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]),
            |(lo, hi), p| {
                (
                    [0, 1, 2].map(|k| lo[k].min(f64::from(p[k]))),
                    [0, 1, 2].map(|k| hi[k].max(f64::from(p[k]))),
                )
            },
        )
    });
    let side = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    let a = shrec_eval::metrics::angle_distance(mesh, ideal, opts.eps * side);
    let mut order: Vec<usize> = (0..a.per_triangle_deg.len())
        .filter(|&t| a.per_triangle_deg[t].is_finite())
        .collect();
    order.sort_by(|&x, &y| a.per_triangle_deg[y].total_cmp(&a.per_triangle_deg[x]));
    say!("  worst triangles (oriented angle, centroid, feature kinds of the corners):");
    for &t in order.iter().take(n) {
        let tri = mesh.triangles[t];
        let c = [0, 1, 2].map(|k| {
            tri.iter()
                .map(|&v| f64::from(mesh.positions[v as usize][k]))
                .sum::<f64>()
                / 3.0
        });
        let kinds = mesh.feature_kind.as_ref().map_or(String::new(), |f| {
            format!(" {:?}", tri.map(|v| f[v as usize] as u8))
        });
        say!(
            "    {t}: {:.1} deg at ({:.4}, {:.4}, {:.4}){kinds}",
            a.per_triangle_deg[t],
            c[0],
            c[1],
            c[2]
        );
    }
}

pub fn eval(a: EvalArgs) -> CmdResult {
    let mesh = read_mesh(&a.mesh).map_err(|e| format!("reading {}: {e}", a.mesh.display()))?;
    let ideal = match &a.ideal {
        Some(p) => Some(read_mesh(p).map_err(|e| format!("reading {}: {e}", p.display()))?),
        None => None,
    };
    let mut record = RunRecord::default();
    let mut opts = EvalOptions {
        eps: a.eps,
        sharp_dihedral_deg: a.dihedral,
        ..EvalOptions::default()
    };
    let mut corners = a.corners;
    let mut grid_margin = None;
    if let Some(p) = &a.volume {
        let file = read_volume(p)?;
        let grid = file.volume.grid();
        opts.bounds = Some(grid.bounds());
        grid_margin = Some(grid.spacing().map(|s| s * GRID_BOUNDARY_MARGIN_CUBES));
        let s = grid.spacing();
        opts.cube_size = s[0].min(s[1]).min(s[2]);
        record.dims = Some(grid.dims());
        record.spacing = Some(s);
        record.isovalue = recorded_isovalue(&file);
        if let Some((_, f)) = file.key_values.iter().find(|(k, _)| k == FAMILY_KEY) {
            if let Ok(family) = f.parse::<Family>() {
                record.family = Some(family);
                corners = corners.or(Some(family.expected_corners()));
            }
        }
    }
    // Without a count of our own, the reference is the ideal mesh's own
    // sharp-edge graph: its vertices of degree other than 2 (a remeshed
    // input against the input itself).
    if let (None, Some(m)) = (corners, &ideal) {
        let own = degree_test(m, a.dihedral).vertices_degree_not_2;
        if !a.json {
            say!("ideal mesh: {own} sharp-graph vertices of degree != 2");
        }
        corners = Some(own);
    }
    opts.expected_corners = Some(corners.unwrap_or(0));
    let t = Instant::now();
    let pb = spinner("evaluating");
    let report = evaluate(&mesh, ideal.as_ref(), &opts);
    pb.finish_and_clear();
    record.eval_seconds = Some(t.elapsed().as_secs_f64());
    if a.json {
        record.metrics = Some(report);
        say!(
            "{}",
            serde_json::to_string_pretty(&record).map_err(|e| e.to_string())?
        );
    } else {
        print_report(&a.mesh, &report, opts.expected_corners.unwrap_or(0));
        if let (Some(ideal), true) = (&ideal, a.worst > 0) {
            print_worst(&mesh, ideal, &opts, a.worst);
        }
        if let (Some(bounds), Some(margin)) = (opts.bounds, grid_margin) {
            let g = grid_boundary(&mesh, bounds, margin);
            say!(
                "  grid boundary (within {GRID_BOUNDARY_MARGIN_CUBES} cubes of the box): boundary edges {} on it, {} off it, holes (loops off it) {}; non-manifold vertices {} on it, {} off it",
                g.boundary_edges_on_box,
                g.boundary_edges_off_box,
                g.holes,
                g.non_manifold_vertices_on_box,
                g.non_manifold_vertices_off_box
            );
        }
    }
    Ok(())
}

fn print_report(path: &Path, r: &Report, corners: usize) {
    say!(
        "{}: {} vertices, {} triangles",
        path.display(),
        r.vertices,
        r.triangles
    );
    say!(
        "  degree test: {} sharp-graph vertices of degree != 2 (expected {corners}), degree errors {}",
        r.sharp_vertices_degree_not_2, r.degree_errors
    );
    if let (Some(o), Some(u)) = (
        r.angle_distance_oriented_deg,
        r.angle_distance_unoriented_deg,
    ) {
        say!("  angle distance: {o:.2} deg oriented, {u:.2} deg unoriented");
        say!(
            "  triangles over 30/40/50/90 deg: {}/{}/{}/{}",
            r.triangles_over_30_deg.unwrap_or(0),
            r.triangles_over_40_deg.unwrap_or(0),
            r.triangles_over_50_deg.unwrap_or(0),
            r.triangles_over_90_deg.unwrap_or(0)
        );
    }
    if let (Some(h), Some(rms)) = (r.hausdorff_cubes, r.rms_cubes) {
        say!("  distance to ideal: Hausdorff {h:.3} cubes, RMS {rms:.3} cubes");
    }
    say!(
        "  validity: {} non-manifold edges, {} non-manifold vertices, {} boundary edges, {} orientation errors, {} degenerate, {} invalid",
        r.non_manifold_edges, r.non_manifold_vertices, r.boundary_edges, r.orientation_errors, r.degenerate_triangles, r.invalid_triangles
    );
    say!(
        "  min angle {:.2} deg; {} triangles under 1 deg, {} under 4 deg",
        r.min_angle_deg,
        r.triangles_under_1_deg,
        r.triangles_under_4_deg
    );
}

#[derive(Debug, Args)]
pub struct SuiteArgs {
    /// 3 volumes per family at spacing 1,1,1 and 1,1,2.5, one timing each (the default).
    #[arg(long, conflicts_with = "full")]
    pub quick: bool,
    /// The SHREC paper's counts: 34 TwoCubes, 39 Flange, 14 Cone, 15 Cannon, isotropic and anisotropic.
    #[arg(long)]
    pub full: bool,
    /// Comma-separated methods (shrec, dc, mergesharp, mc, dualmc; default shrec,dualmc for
    /// --quick and all five for --full).
    #[arg(long, value_delimiter = ',')]
    pub methods: Option<Vec<Method>>,
    /// Comma-separated gradient sources: exact (the fields' own, k = 3), central or reliable
    /// (computed from the scalars only, k = 7), or central-kN / reliable-kN for k = 5, 7, 9.
    #[arg(long, value_delimiter = ',')]
    pub gradients: Option<Vec<GradientSource>>,
    /// Comma-separated families (default: all four).
    #[arg(long, value_delimiter = ',')]
    pub families: Option<Vec<Family>>,
    /// Volumes per family (seeds 1..=N), overriding --quick/--full.
    #[arg(long)]
    pub seeds: Option<usize>,
    /// Run CT-like volumes instead of the distance fields, one per noise level (fractions of
    /// the material/air contrast, e.g. 0.005,0.01,0.02), with computed gradients.
    #[arg(long, value_delimiter = ',')]
    pub ct_noise: Option<Vec<f64>>,
    /// Point-spread sigma of the CT-like volumes, in cubes of the finest spacing.
    #[arg(long, default_value_t = 0.7)]
    pub ct_psf: f64,
    /// Run only the isotropic spacing 1, 1, 1.
    #[arg(long)]
    pub isotropic_only: bool,
    /// The reliable-gradient thresholds as JSON, e.g. '{"neighbour_angle_deg": 15}'
    /// (fields of shrec::gradient::ReliableParams; the rest keep their defaults).
    #[arg(long)]
    pub reliable_params: Option<String>,
    /// Extractions per run for the median time.
    #[arg(long)]
    pub repeats: Option<usize>,
    /// Write the results as JSON to this file.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Draw per-volume angle distance and degree error charts (PNG) into this folder.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Do not run anything: read the results of an earlier `--json` file (to print or plot them again).
    #[arg(long)]
    pub from_json: Option<PathBuf>,
}

pub fn suite(a: SuiteArgs) -> CmdResult {
    let mut config = if a.full {
        SuiteConfig::full()
    } else {
        SuiteConfig::quick()
    };
    if let Some(m) = a.methods {
        config.methods = m;
    }
    if let Some(n) = a.ct_noise {
        config.ct_noise = n;
        config.ct_psf = a.ct_psf;
        if !config.ct_noise.is_empty() && config.gradients == [GradientSource::Exact] {
            config.gradients = vec![GradientSource::Reliable(DEFAULT_COMPUTED_NEIGHBOURHOOD)];
        }
    }
    if let Some(g) = a.gradients {
        config.gradients = g;
    }
    if let Some(f) = a.families {
        config.families = f;
    }
    if let Some(n) = a.seeds {
        config.seeds_per_family = Some(n);
    }
    if a.isotropic_only {
        config.spacings.retain(|&s| s == [1.0; 3]);
    }
    if let Some(j) = &a.reliable_params {
        config.reliable = serde_json::from_str(j).map_err(|e| format!("--reliable-params: {e}"))?;
    }
    if let Some(r) = a.repeats {
        config.repeats = r.max(1);
    }
    let t = Instant::now();
    if let Some(p) = &a.from_json {
        let text =
            std::fs::read_to_string(p).map_err(|e| format!("reading {}: {e}", p.display()))?;
        let report: shrec_eval::suite::SuiteReport =
            serde_json::from_str(&text).map_err(|e| format!("reading {}: {e}", p.display()))?;
        print!("{}", format_table(&summarize(&report), report.threads));
        if let Some(dir) = &a.plot {
            let files = crate::plot::plot_suite(&report, dir)?;
            say!("{} charts -> {}", files.len(), dir.display());
        }
        return Ok(());
    }
    let pb = bar(config.num_runs() as u64, "suite");
    let report = run_suite(&config, |r| {
        pb.inc(1);
        if let Some(e) = &r.error {
            pb.suspend(|| {
                eprintln!(
                    "run failed: {} seed {} {}: {e}",
                    r.family.map(|f| f.name()).unwrap_or("?"),
                    r.seed.unwrap_or(0),
                    r.method.as_deref().unwrap_or("?")
                )
            });
        }
    });
    pb.finish_and_clear();
    print!("{}", format_table(&summarize(&report), report.threads));
    say!(
        "{} runs in {:.1} s",
        report.runs.len(),
        t.elapsed().as_secs_f64()
    );
    if let Some(p) = &a.json {
        let json = serde_json::to_string_pretty(&report).map_err(|e| e.to_string())?;
        std::fs::write(p, json + "\n").map_err(|e| format!("writing {}: {e}", p.display()))?;
        say!("results -> {}", p.display());
    }
    if let Some(dir) = &a.plot {
        let files = crate::plot::plot_suite(&report, dir)?;
        say!("{} charts -> {}", files.len(), dir.display());
    }
    Ok(())
}
