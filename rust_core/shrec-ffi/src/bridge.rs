//! The C++ API, a `cxx` bridge: C++ hosts call these with borrowed slices
//! and get the mesh back as `rust::Vec`s; a failure throws `rust::Error`
//! carrying the core's message (`shrec/shrec.hpp` turns it into
//! `shrec::Error` or `shrec::Cancelled`).

use crate::error::{guarded, FfiError};
use crate::input::{ScalarType as Scalar, VolumeInput};
use crate::options::{parse, ExtractOptions, GradientSource as Source, RemeshOptions};
use crate::run::{self, Output};
use std::pin::Pin;

// The opaque C++ sink has nothing to print.
#[allow(missing_debug_implementations)]
#[cxx::bridge(namespace = "shrec")]
pub mod ffi {
    /// The type of the samples a volume's bytes hold.
    #[derive(Debug)]
    enum ScalarType {
        U8,
        I16,
        U16,
        I32,
        F32,
        F64,
    }

    /// The extractors (see `shrec extract --method`).
    #[derive(Debug)]
    enum Method {
        Shrec,
        Dc,
        MergeSharp,
        Mc,
        DualMc,
    }

    /// Where the gradients come from.
    #[derive(Debug)]
    enum GradientSource {
        /// The gradient slice when it is not empty, else reliable gradients.
        Auto,
        Input,
        Reliable,
        Central,
    }

    /// Which side of the isovalue is the solid.
    #[derive(Debug)]
    enum Inside {
        Auto,
        Below,
        Above,
    }

    /// Vertex counts along x, y, z, the spacing and the first vertex's
    /// position.
    #[derive(Debug, Clone, Copy)]
    struct GridGeometry {
        dims: [usize; 3],
        spacing: [f64; 3],
        origin: [f64; 3],
    }

    /// An extraction's parameters; [`default_extract_settings`] gives the
    /// defaults. `json` holds any other option of the C API's options JSON
    /// (for instance `{"params": {...}}`), applied first.
    #[derive(Debug, Clone)]
    struct ExtractSettings {
        has_isovalue: bool,
        /// Used when `has_isovalue`; else the middle of the data range.
        isovalue: f64,
        method: Method,
        gradient_source: GradientSource,
        /// 3, 5, 7 or 9; 0 for the default (3 with input gradients, else 7).
        neighbourhood: u32,
        /// Section 6.1's epsilon; 0 or less for the default.
        singular_value_threshold: f64,
        inside: Inside,
        json: String,
    }

    /// A remesh's parameters; [`default_remesh_settings`] gives the defaults.
    #[derive(Debug, Clone)]
    struct RemeshSettings {
        /// Cubes along the longest side; used when `voxel_size` is 0 or less.
        cubes: u32,
        voxel_size: f64,
        method: Method,
        json: String,
    }

    /// A mesh: three floats per vertex, three indices per triangle, one
    /// feature kind per vertex (0 smooth, 1 edge, 2 corner), and the run's
    /// statistics as JSON.
    #[derive(Debug)]
    struct MeshData {
        positions: Vec<f32>,
        triangles: Vec<u32>,
        feature_kinds: Vec<u8>,
        stats_json: String,
    }

    unsafe extern "C++" {
        include!("shrec-ffi/include/shrec/progress.h");

        /// The host's progress sink (an abstract C++ class).
        type ProgressSink;

        fn report(self: Pin<&mut ProgressSink>, stage: &str, fraction: f64) -> Result<bool>;
    }

    extern "Rust" {
        fn abi_version() -> u32;
        fn default_extract_settings() -> ExtractSettings;
        fn default_remesh_settings() -> RemeshSettings;

        /// Extract from `scalars` (the volume's samples' bytes, x fastest) and
        /// `gradients` (3 floats per vertex, or empty).
        fn extract_volume(
            scalars: &[u8],
            scalar_type: ScalarType,
            geometry: &GridGeometry,
            gradients: &[f32],
            settings: &ExtractSettings,
            progress: Pin<&mut ProgressSink>,
        ) -> Result<MeshData>;

        /// Rebuild the mesh of `positions` (3 per vertex) and `triangles`
        /// (3 per triangle).
        fn remesh_mesh(
            positions: &[f32],
            triangles: &[u32],
            settings: &RemeshSettings,
            progress: Pin<&mut ProgressSink>,
        ) -> Result<MeshData>;
    }
}

fn abi_version() -> u32 {
    crate::c_api::ABI_VERSION
}

fn default_extract_settings() -> ffi::ExtractSettings {
    ffi::ExtractSettings {
        has_isovalue: false,
        isovalue: 0.0,
        method: ffi::Method::Shrec,
        gradient_source: ffi::GradientSource::Auto,
        neighbourhood: 0,
        singular_value_threshold: 0.0,
        inside: ffi::Inside::Auto,
        json: String::new(),
    }
}

fn default_remesh_settings() -> ffi::RemeshSettings {
    ffi::RemeshSettings {
        cubes: crate::options::DEFAULT_REMESH_CUBES as u32,
        voxel_size: 0.0,
        method: ffi::Method::Shrec,
        json: String::new(),
    }
}

/// A shared enum from C++ may hold any value of its underlying type.
fn bad_enum(what: &str, repr: u8) -> FfiError {
    FfiError::invalid(format!("{what} {repr} is not a valid value"))
}

fn method(m: ffi::Method) -> Result<shrec::Method, FfiError> {
    Ok(match m {
        ffi::Method::Shrec => shrec::Method::Shrec,
        ffi::Method::Dc => shrec::Method::Dc,
        ffi::Method::MergeSharp => shrec::Method::MergeSharp,
        ffi::Method::Mc => shrec::Method::Mc,
        ffi::Method::DualMc => shrec::Method::DualMc,
        _ => return Err(bad_enum("method", m.repr)),
    })
}

fn scalar_type(t: ffi::ScalarType) -> Result<Scalar, FfiError> {
    Ok(match t {
        ffi::ScalarType::U8 => Scalar::U8,
        ffi::ScalarType::I16 => Scalar::I16,
        ffi::ScalarType::U16 => Scalar::U16,
        ffi::ScalarType::I32 => Scalar::I32,
        ffi::ScalarType::F32 => Scalar::F32,
        ffi::ScalarType::F64 => Scalar::F64,
        _ => return Err(bad_enum("scalar type", t.repr)),
    })
}

fn extract_options(s: &ffi::ExtractSettings) -> Result<ExtractOptions, FfiError> {
    let mut o: ExtractOptions = parse(&s.json)?;
    if s.has_isovalue {
        o.isovalue = Some(s.isovalue);
    }
    o.method = method(s.method)?;
    o.gradients = match s.gradient_source {
        ffi::GradientSource::Auto => Source::Auto,
        ffi::GradientSource::Input => Source::Input,
        ffi::GradientSource::Reliable => Source::Reliable,
        ffi::GradientSource::Central => Source::Central,
        g => return Err(bad_enum("gradient source", g.repr)),
    };
    if s.neighbourhood > 0 {
        o.neighbourhood = Some(s.neighbourhood as usize);
    }
    if s.singular_value_threshold > 0.0 {
        o.singular_value_threshold = Some(s.singular_value_threshold);
    }
    o.inside = match s.inside {
        ffi::Inside::Auto => shrec::Inside::Auto,
        ffi::Inside::Below => shrec::Inside::Below,
        ffi::Inside::Above => shrec::Inside::Above,
        i => return Err(bad_enum("inside", i.repr)),
    };
    Ok(o)
}

fn remesh_options(s: &ffi::RemeshSettings) -> Result<RemeshOptions, FfiError> {
    let mut o: RemeshOptions = parse(&s.json)?;
    if s.voxel_size > 0.0 {
        o.voxel_size = Some(s.voxel_size);
    } else {
        o.cubes = Some(s.cubes as usize);
    }
    o.method = method(s.method)?;
    Ok(o)
}

/// The C++ sink as the core's progress: an exception thrown by the sink
/// stops the run and is reported with its message.
struct CxxProgress<'a> {
    sink: Pin<&'a mut ffi::ProgressSink>,
    failure: Option<String>,
}

impl shrec::Progress for CxxProgress<'_> {
    fn report(&mut self, stage: &str, fraction: f64) -> bool {
        match self.sink.as_mut().report(stage, fraction) {
            Ok(go_on) => go_on,
            Err(e) => {
                self.failure = Some(e.what().to_string());
                false
            }
        }
    }
}

/// A run's result for C++, or its error with the sink's exception first.
fn finish(r: Result<Output, FfiError>, sink: CxxProgress) -> Result<ffi::MeshData, FfiError> {
    if let Some(what) = sink.failure {
        return Err(FfiError::error(format!("the progress sink threw: {what}")));
    }
    let out = r?;
    Ok(ffi::MeshData {
        positions: out.mesh.positions.as_flattened().to_vec(),
        triangles: out.mesh.triangles.as_flattened().to_vec(),
        feature_kinds: out.feature_kinds(),
        stats_json: serde_json::to_string(&out.stats).unwrap_or_default(),
    })
}

fn extract_volume(
    scalars: &[u8],
    scalar_type_: ffi::ScalarType,
    geometry: &ffi::GridGeometry,
    gradients: &[f32],
    settings: &ffi::ExtractSettings,
    progress: Pin<&mut ffi::ProgressSink>,
) -> Result<ffi::MeshData, FfiError> {
    let mut sink = CxxProgress {
        sink: progress,
        failure: None,
    };
    let r = guarded(|| {
        let volume = VolumeInput {
            bytes: scalars,
            scalar_type: scalar_type(scalar_type_)?,
            dims: geometry.dims,
            spacing: geometry.spacing,
            origin: geometry.origin,
        };
        let gradients = (!gradients.is_empty()).then_some(gradients);
        run::extract(&volume, gradients, &extract_options(settings)?, &mut sink)
    });
    guarded(|| finish(r, sink))
}

fn remesh_mesh(
    positions: &[f32],
    triangles: &[u32],
    settings: &ffi::RemeshSettings,
    progress: Pin<&mut ffi::ProgressSink>,
) -> Result<ffi::MeshData, FfiError> {
    let mut sink = CxxProgress {
        sink: progress,
        failure: None,
    };
    let r = guarded(|| run::remesh(positions, triangles, &remesh_options(settings)?, &mut sink));
    guarded(|| finish(r, sink))
}
