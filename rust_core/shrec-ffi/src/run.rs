//! The two runs every API offers, in safe Rust: extraction from a borrowed
//! volume and remeshing of a borrowed triangle mesh.

use crate::error::FfiError;
use crate::input::{to_gradients, to_mesh, VolumeInput};
use crate::options::{
    core_params, ExtractOptions, GradientSource, RemeshOptions, DEFAULT_REMESH_CUBES,
};
use crate::worker::{run_relayed, START_STAGE};
use serde_json::json;
use shrec::gradient::{
    central_differences, reliable_gradients_for_extraction, ReliableParams,
    DEFAULT_COMPUTED_NEIGHBOURHOOD, EXACT_GRADIENT_NEIGHBOURHOOD,
};
use shrec::{extract_piece, Gradients, Mesh, Params, PieceGradients, Progress, Volume};
use shrec_remesh::{RemeshParams, Resolution};

/// What a successful run hands back: the mesh and its statistics.
#[derive(Debug, Clone)]
pub struct Output {
    pub mesh: Mesh,
    pub stats: serde_json::Value,
}

impl Output {
    /// The feature kind of every vertex (0 smooth, 1 edge, 2 corner); 0 where
    /// the method does not know them.
    pub fn feature_kinds(&self) -> Vec<u8> {
        match &self.mesh.feature_kind {
            Some(k) => k.iter().map(|&k| k as u8).collect(),
            None => vec![0; self.mesh.num_vertices()],
        }
    }
}

/// A progress sink that panics when a chosen stage is reported, so tests can
/// check that a panic deep inside the core's stack never reaches the host.
struct PanicAt<'a> {
    inner: &'a mut dyn Progress,
    stage: Option<&'a str>,
}

impl Progress for PanicAt<'_> {
    fn report(&mut self, stage: &str, fraction: f64) -> bool {
        if self.stage == Some(stage) {
            panic!("deliberate panic at stage \"{stage}\" (debug_panic_at_stage)");
        }
        self.inner.report(stage, fraction)
    }
}

/// A remesh's reports on one scale: the distance field is the first half,
/// the extraction the second (they take about the same time).
struct RemeshProgress<'a> {
    inner: &'a mut dyn Progress,
}

/// The stage the remesher reports while it samples the distance field.
const DISTANCE_STAGE: &str = "distance field";

impl Progress for RemeshProgress<'_> {
    fn report(&mut self, stage: &str, fraction: f64) -> bool {
        let f = fraction.clamp(0.0, 1.0) / 2.0;
        let f = if stage == DISTANCE_STAGE { f } else { 0.5 + f };
        self.inner.report(stage, f)
    }
}

fn report(progress: &mut dyn Progress, stage: &str, fraction: f64) -> Result<(), FfiError> {
    if progress.report(stage, fraction) {
        Ok(())
    } else {
        Err(FfiError::cancelled())
    }
}

/// Extract the isosurface of `volume`, with the host's gradients (three
/// `f32` per vertex) or gradients computed from the scalars. The host's
/// buffers are read here; the run itself goes on a worker thread
/// ([`run_relayed`]) while `progress` is called on this one.
pub fn extract(
    volume: &VolumeInput,
    gradients: Option<&[f32]>,
    options: &ExtractOptions,
    progress: &mut dyn Progress,
) -> Result<Output, FfiError> {
    // The host may cancel before the buffers are read, too.
    report(progress, START_STAGE, 0.0)?;
    let job = ExtractJob::new(volume, gradients, options)?;
    run_relayed(move |p| job.run(p), options.threads, progress)
}

/// Extract from a NRRD file read by shrec-io (any type, encoding, attached
/// or detached header), with gradients from a second NRRD file when given.
/// The isovalue defaults to the one the file records (`shrec gen` writes
/// it), else the middle of the data range.
pub fn extract_file(
    path: &std::path::Path,
    gradient_path: Option<&std::path::Path>,
    options: &ExtractOptions,
    progress: &mut dyn Progress,
) -> Result<Output, FfiError> {
    report(progress, START_STAGE, 0.0)?;
    let file = shrec_io::nrrd::read_scalar_volume(path)
        .map_err(|e| FfiError::error(format!("reading {}: {e}", path.display())))?;
    let recorded = file
        .key_values
        .iter()
        .find(|(k, _)| k == shrec_io::nrrd::RECORDED_ISOVALUE_KEY)
        .and_then(|(_, v)| v.trim().parse::<f64>().ok());
    let gradients = match gradient_path {
        Some(p) => {
            let g = shrec_io::nrrd::read_gradient_volume(p)
                .map_err(|e| FfiError::error(format!("reading {}: {e}", p.display())))?;
            if g.grid.dims() != file.volume.grid().dims() {
                return Err(FfiError::error(format!(
                    "{} has {:?} vertices, the volume {:?}",
                    p.display(),
                    g.grid.dims(),
                    file.volume.grid().dims()
                )));
            }
            Some(g.gradients)
        }
        None => None,
    };
    let job = ExtractJob::from_owned(file.volume, gradients, options, recorded)?;
    run_relayed(move |p| job.run(p), options.threads, progress)
}

/// An extraction with everything it reads owned.
struct ExtractJob {
    volume: Volume,
    /// The core cube layers of a piece ([`shrec::extract_piece`]).
    piece_core: Option<(usize, usize)>,
    /// The host's gradients, converted; `None` when computed.
    input_gradients: Option<Gradients>,
    source: GradientSource,
    params: Params,
    debug_panic_at_stage: Option<String>,
}

impl ExtractJob {
    fn new(
        volume: &VolumeInput,
        gradients: Option<&[f32]>,
        options: &ExtractOptions,
    ) -> Result<Self, FfiError> {
        // The gradient source is checked before the volume is read: a run
        // that cannot go on says so at once.
        if options.gradients == GradientSource::Input
            && gradients.is_none()
            && options.method.needs_gradients()
        {
            return Err(FfiError::invalid(
                "gradient source \"input\" needs a gradient array (3 f32 per grid vertex)",
            ));
        }
        let volume_data = volume.to_volume()?;
        let computed = matches!(
            options.gradients,
            GradientSource::Reliable | GradientSource::Central
        );
        let gradients = match gradients {
            Some(g) if options.method.needs_gradients() && !computed => {
                Some(to_gradients(volume_data.grid(), g)?)
            }
            _ => None,
        };
        Self::from_owned(volume_data, gradients, options, None)
    }

    /// The job for a volume and gradients already in the core's types;
    /// `recorded` is an isovalue the volume's file names, used when the
    /// options give none.
    fn from_owned(
        volume: Volume,
        gradients: Option<Gradients>,
        options: &ExtractOptions,
        recorded: Option<f64>,
    ) -> Result<Self, FfiError> {
        let source = match (options.gradients, &gradients) {
            (GradientSource::Auto, Some(_)) => GradientSource::Input,
            (GradientSource::Auto, None) => GradientSource::Reliable,
            (GradientSource::Input, None) if options.method.needs_gradients() => {
                return Err(FfiError::invalid(
                    "gradient source \"input\" needs gradients (3 f32 per grid vertex)",
                ))
            }
            (s, _) => s,
        };
        let mut volume = volume;
        let mut gradients = gradients;
        let (lo, hi) = volume.range()?;
        let mut piece_core = None;
        if let Some(p) = &options.piece {
            if options.isovalue.is_none() {
                return Err(FfiError::invalid(
                    "a piece needs an explicit isovalue: one piece's range is not the whole grid's",
                ));
            }
            let local = *volume.grid();
            let [nx, ny, nz] = local.dims();
            if p.first_layer + nz > p.whole_layers {
                return Err(FfiError::invalid(format!(
                    "a piece of {nz} vertex layers from layer {} does not fit a grid of {} layers",
                    p.first_layer, p.whole_layers
                )));
            }
            let whole =
                shrec::Grid::new([nx, ny, p.whole_layers], local.spacing(), local.origin())?;
            volume = Volume::layers(whole, p.first_layer, volume.into_values())?;
            gradients = gradients
                .map(|g| g.into_layers(&whole, p.first_layer))
                .transpose()?;
            piece_core = Some((p.core[0], p.core[1]));
        }
        let mut params = core_params(&options.params)?;
        params.isovalue = options
            .isovalue
            .or(recorded)
            .unwrap_or((f64::from(lo) + f64::from(hi)) / 2.0);
        params.method = options.method;
        params.inside = options.inside;
        params.isovert.neighbourhood = options.neighbourhood.unwrap_or(match source {
            GradientSource::Input => EXACT_GRADIENT_NEIGHBOURHOOD,
            _ => DEFAULT_COMPUTED_NEIGHBOURHOOD,
        });
        if let Some(t) = options.singular_value_threshold {
            params.isovert.singular_value_threshold = t;
        }
        let input_gradients = match source {
            GradientSource::Input if params.method.needs_gradients() => gradients,
            _ => None,
        };
        Ok(Self {
            volume,
            piece_core,
            input_gradients,
            source,
            params,
            debug_panic_at_stage: options.debug_panic_at_stage.clone(),
        })
    }

    fn run(self, progress: &mut dyn Progress) -> Result<Output, FfiError> {
        let mut progress = PanicAt {
            inner: progress,
            stage: self.debug_panic_at_stage.as_deref(),
        };
        let progress: &mut dyn Progress = &mut progress;
        let params = &self.params;
        if let Some(core) = self.piece_core {
            let gradients = match (self.input_gradients, self.source) {
                _ if !params.method.needs_gradients() => PieceGradients::None,
                (Some(g), _) => PieceGradients::Given(g),
                (None, GradientSource::Central) => PieceGradients::Central,
                (None, _) => PieceGradients::Reliable(ReliableParams::default()),
            };
            let extraction = extract_piece(self.volume, gradients, params, core, progress)?;
            return Ok(output_of(extraction, params, self.source));
        }
        let gradients = if !params.method.needs_gradients() {
            None
        } else if self.input_gradients.is_some() {
            self.input_gradients
        } else {
            report(progress, "gradients", 0.0)?;
            Some(match self.source {
                GradientSource::Central => central_differences(&self.volume),
                _ => reliable_gradients_for_extraction(
                    &self.volume,
                    &ReliableParams::default(),
                    params.isovalue,
                    params.isovert.neighbourhood,
                ),
            })
        };
        let extraction = shrec::extract(&self.volume, gradients.as_ref(), params, progress)?;
        Ok(output_of(extraction, params, self.source))
    }
}

/// An extraction's output with the statistics of how it was asked for.
fn output_of(extraction: shrec::Extraction, params: &Params, source: GradientSource) -> Output {
    let stats = json!({
        "isovalue": params.isovalue,
        "gradients": source,
        "neighbourhood": params.isovert.neighbourhood,
        "extraction": extraction.stats,
    });
    Output {
        mesh: extraction.mesh,
        stats,
    }
}

/// Rebuild a triangle mesh (three `f32` per vertex, three indices per
/// triangle) through its signed distance, as `shrec remesh` does; on a
/// worker thread as [`extract`].
pub fn remesh(
    positions: &[f32],
    triangles: &[u32],
    options: &RemeshOptions,
    progress: &mut dyn Progress,
) -> Result<Output, FfiError> {
    report(progress, START_STAGE, 0.0)?;
    let mesh = to_mesh(positions, triangles)?;
    let mut extract = core_params(&options.params)?;
    extract.method = options.method;
    let resolution = match (options.cubes, options.voxel_size) {
        (Some(_), Some(_)) => {
            return Err(FfiError::invalid(
                "give either cubes or voxel_size for a remesh, not both",
            ))
        }
        (_, Some(s)) => Resolution::VoxelSize(s),
        (n, None) => Resolution::Cubes(n.unwrap_or(DEFAULT_REMESH_CUBES)),
    };
    let params = RemeshParams {
        resolution,
        band_cubes: options.band_cubes,
        extract,
        ..RemeshParams::default()
    };
    let panic_at = options.debug_panic_at_stage.clone();
    run_relayed(
        move |progress| {
            let mut progress = PanicAt {
                inner: progress,
                stage: panic_at.as_deref(),
            };
            let mut progress = RemeshProgress {
                inner: &mut progress,
            };
            remeshed(shrec_remesh::remesh(&mesh, &params, &mut progress)?)
        },
        options.threads,
        progress,
    )
}

fn remeshed(r: shrec_remesh::Remeshed) -> Result<Output, FfiError> {
    let stats = json!({
        "grid": {
            "dims": r.grid.dims(),
            "spacing": r.grid.spacing(),
            "origin": r.grid.origin(),
        },
        "input": r.input,
        "distance": r.distance,
        "extraction": r.extraction.stats,
        "total_seconds": r.seconds,
    });
    Ok(Output {
        mesh: r.extraction.mesh,
        stats,
    })
}
