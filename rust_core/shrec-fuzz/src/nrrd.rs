//! The NRRD harness: both whole-file readers, the slab reader on the same
//! bytes, and a write and read back of whatever was read.

use std::path::Path;

use shrec::Grid;
use shrec_io::nrrd::{
    parse_gradient_volume, parse_scalar_volume, read_gradient_volume, read_scalar_volume,
    write_gradient_volume, write_scalar_data, Encoding, GradientFile, NrrdError, NrrdSlabReader,
    ScalarData, ScalarFile, ScalarType, WriteOptions,
};

use crate::{same_f32, same_points, scratch};

/// The name the input is written under in the scratch folder. A detached
/// header is resolved against that folder by every reader, so a header that
/// names this file reads the same bytes everywhere.
const INPUT_NAME: &str = "input.nrrd";
/// Written and removed again within one call, so no input can name it.
const ROUND_TRIP_NAME: &str = "round-trip.nrrd";

/// Reads `data` as a scalar and as a gradient NRRD volume, and checks:
///
/// - no panic, and every error has a message;
/// - at most one of the two readers accepts the bytes (3 axes or 4);
/// - an accepted volume is a valid grid (at least 2 vertices per axis,
///   finite positive spacing, finite origin) with one sample per vertex,
///   and integer types give integers within the type's range;
/// - the slab reader accepts exactly the files the whole-file readers
///   accept, with the same grid, key/values and bit-identical samples, read
///   at once or one layer at a time from the last;
/// - what was read, written again (raw or gzip) and read back, is the same.
pub fn nrrd(data: &[u8]) {
    scratch::with_dir(|dir| {
        let input = dir.join(INPUT_NAME);
        std::fs::write(&input, data)
            .unwrap_or_else(|e| panic!("cannot write {}: {e}", input.display()));
        let scalar = parse_scalar_volume(data, Some(dir));
        let gradient = parse_gradient_volume(data, Some(dir));
        let slab = read_with_slab_reader(&input);
        match (&scalar, &gradient) {
            (Ok(_), Ok(_)) => panic!("the bytes read both as a scalar and as a gradient volume"),
            (Ok(s), Err(g)) => {
                check_message(g);
                check_scalar_file(s);
                check_slab_scalars(s, slab);
                round_trip_scalars(s, dir, data.len());
            }
            (Err(s), Ok(g)) => {
                check_message(s);
                check_gradient_file(g);
                check_slab_gradients(g, slab);
                round_trip_gradients(g, dir, data.len());
            }
            (Err(s), Err(g)) => {
                check_message(s);
                check_message(g);
                if let Ok(what) = slab {
                    panic!(
                        "the slab reader read {what} that both whole-file readers reject: \
                         scalar reader: {s}; gradient reader: {g}"
                    );
                }
            }
        }
    })
}

fn check_message(e: &NrrdError) {
    assert!(!e.to_string().is_empty(), "empty message for {e:?}");
}

fn check_grid(grid: &Grid, samples: usize) {
    let dims = grid.dims();
    assert!(dims.iter().all(|&n| n >= 2), "dims {dims:?}");
    assert_eq!(
        samples,
        dims.iter().product::<usize>(),
        "samples for dims {dims:?}"
    );
    let spacing = grid.spacing();
    assert!(
        spacing.iter().all(|s| s.is_finite() && *s > 0.0),
        "spacing {spacing:?}"
    );
    let origin = grid.origin();
    assert!(origin.iter().all(|o| o.is_finite()), "origin {origin:?}");
}

/// The range of values a sample of an integer type converts to; `None`
/// for floating-point types.
fn integer_range(t: ScalarType) -> Option<(f32, f32)> {
    Some(match t {
        ScalarType::Int8 => (i8::MIN as f32, i8::MAX as f32),
        ScalarType::UInt8 => (0.0, u8::MAX as f32),
        ScalarType::Int16 => (i16::MIN as f32, i16::MAX as f32),
        ScalarType::UInt16 => (0.0, u16::MAX as f32),
        ScalarType::Int32 => (i32::MIN as f32, i32::MAX as f32),
        ScalarType::UInt32 => (0.0, u32::MAX as f32),
        ScalarType::Float | ScalarType::Double => return None,
    })
}

fn check_samples(t: ScalarType, values: impl Iterator<Item = f32>) {
    let Some((lo, hi)) = integer_range(t) else {
        return;
    };
    for x in values {
        assert!(
            x.fract() == 0.0 && (lo..=hi).contains(&x),
            "{t} sample read as {x}"
        );
    }
}

fn check_scalar_file(f: &ScalarFile) {
    let v = &f.volume;
    assert!(v.is_whole(), "a whole-file read gave a window");
    check_grid(v.grid(), v.values().len());
    check_samples(f.scalar_type, v.values().iter().copied());
}

fn check_gradient_file(f: &GradientFile) {
    assert_eq!(f.gradients.len(), f.grid.num_vertices());
    let values = f.gradients.values();
    check_grid(&f.grid, values.len());
    check_samples(f.scalar_type, values.iter().flatten().copied());
}

/// What the slab reader read from a file.
enum SlabRead {
    Scalars {
        grid: Grid,
        scalar_type: ScalarType,
        key_values: Vec<(String, String)>,
        values: Vec<f32>,
    },
    Gradients {
        grid: Grid,
        scalar_type: ScalarType,
        key_values: Vec<(String, String)>,
        values: Vec<[f32; 3]>,
    },
}

impl std::fmt::Display for SlabRead {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SlabRead::Scalars { grid, .. } => write!(f, "scalars on {:?}", grid.dims()),
            SlabRead::Gradients { grid, .. } => write!(f, "gradients on {:?}", grid.dims()),
        }
    }
}

/// Every layer through the slab reader, read at once; and, when that
/// worked, again one layer at a time from the last, which restarts
/// compressed and text streams, and must give the same samples.
fn read_with_slab_reader(path: &Path) -> Result<SlabRead, NrrdError> {
    let mut r = NrrdSlabReader::open(path)?;
    let nz = r.dims()[2];
    let grid = r.grid();
    assert_eq!(grid.dims(), r.dims());
    assert_eq!(grid.spacing(), r.spacing());
    assert_eq!(grid.origin(), r.origin());
    let scalar_type = r.scalar_type();
    let key_values = r.key_values().to_vec();
    let layer = grid.dims()[0] * grid.dims()[1];
    match r.components() {
        1 => {
            let values = r.read_scalar_layers(0, nz)?;
            assert_eq!(values.len(), layer * nz);
            for z in (0..nz).rev() {
                let one = r
                    .read_scalar_layers(z, z + 1)
                    .unwrap_or_else(|e| panic!("layer {z} alone after all layers read: {e}"));
                let whole = &values[z * layer..(z + 1) * layer];
                assert!(
                    one.len() == layer && one.iter().zip(whole).all(|(a, b)| same_f32(*a, *b)),
                    "layer {z} read alone differs from the same layer read with all"
                );
            }
            assert!(r.read_gradient_layers(0, nz).is_err());
            Ok(SlabRead::Scalars {
                grid,
                scalar_type,
                key_values,
                values,
            })
        }
        3 => {
            let values = r.read_gradient_layers(0, nz)?;
            assert_eq!(values.len(), layer * nz);
            for z in (0..nz).rev() {
                let one = r
                    .read_gradient_layers(z, z + 1)
                    .unwrap_or_else(|e| panic!("layer {z} alone after all layers read: {e}"));
                assert!(
                    same_points(&one, &values[z * layer..(z + 1) * layer]),
                    "layer {z} read alone differs from the same layer read with all"
                );
            }
            assert!(r.read_scalar_layers(0, nz).is_err());
            Ok(SlabRead::Gradients {
                grid,
                scalar_type,
                key_values,
                values,
            })
        }
        c => panic!("the slab reader has {c} components"),
    }
}

fn check_slab_scalars(f: &ScalarFile, slab: Result<SlabRead, NrrdError>) {
    match slab {
        Ok(SlabRead::Scalars {
            grid,
            scalar_type,
            key_values,
            values,
        }) => {
            assert_eq!(&grid, f.volume.grid(), "slab reader grid");
            assert_eq!(scalar_type, f.scalar_type, "slab reader type");
            assert_eq!(key_values, f.key_values, "slab reader key/values");
            let same = values.len() == f.volume.values().len()
                && values
                    .iter()
                    .zip(f.volume.values())
                    .all(|(a, b)| same_f32(*a, *b));
            assert!(same, "the slab reader's scalars differ");
        }
        Ok(other) => panic!("the slab reader read {other} from a scalar volume"),
        Err(e) => {
            panic!("the slab reader rejects a scalar volume the whole-file reader reads: {e}")
        }
    }
}

fn check_slab_gradients(f: &GradientFile, slab: Result<SlabRead, NrrdError>) {
    match slab {
        Ok(SlabRead::Gradients {
            grid,
            scalar_type,
            key_values,
            values,
        }) => {
            assert_eq!(grid, f.grid, "slab reader grid");
            assert_eq!(scalar_type, f.scalar_type, "slab reader type");
            assert_eq!(key_values, f.key_values, "slab reader key/values");
            assert!(
                same_points(&values, &f.gradients.values()),
                "the slab reader's gradients differ"
            );
        }
        Ok(other) => panic!("the slab reader read {other} from a gradient volume"),
        Err(e) => {
            panic!("the slab reader rejects a gradient volume the whole-file reader reads: {e}")
        }
    }
}

/// Raw or gzip, picked by the input so both get their share.
fn encoding_for(len: usize) -> Encoding {
    if len % 2 == 0 {
        Encoding::Raw
    } else {
        Encoding::Gzip
    }
}

/// Writes with the file's key/values; a pair that NRRD cannot hold (the
/// writer refuses those with a message) is dropped and the write repeated
/// without any.
fn write_keeping_pairs(
    key_values: &[(String, String)],
    encoding: Encoding,
    write: impl Fn(&WriteOptions) -> Result<(), NrrdError>,
) -> Vec<(String, String)> {
    let opts = WriteOptions {
        encoding,
        key_values: key_values.to_vec(),
    };
    match write(&opts) {
        Ok(()) => opts.key_values,
        Err(NrrdError::InvalidInput(m)) if m.contains("key/value pair") => {
            let bare = WriteOptions {
                encoding,
                key_values: Vec::new(),
            };
            write(&bare).unwrap_or_else(|e| panic!("writing without key/values: {e}"));
            Vec::new()
        }
        Err(e) => panic!("writing what was read: {e}"),
    }
}

fn round_trip_scalars(f: &ScalarFile, dir: &Path, len: usize) {
    let path = dir.join(ROUND_TRIP_NAME);
    let grid = f.volume.grid();
    // Samples back in the file's type: from_f32 inverts the reader's
    // conversion for samples that came from that type.
    let data = ScalarData::from_f32(f.scalar_type, f.volume.values());
    let kept = write_keeping_pairs(&f.key_values, encoding_for(len), |opts| {
        write_scalar_data(&path, grid, &data, opts)
    });
    let back = read_scalar_volume(&path);
    let _ = std::fs::remove_file(&path);
    let back = back.unwrap_or_else(|e| panic!("reading back what was written: {e}"));
    assert_eq!(back.volume.grid(), grid, "grid after a round trip");
    assert_eq!(back.scalar_type, f.scalar_type, "type after a round trip");
    assert_eq!(back.key_values, kept, "key/values after a round trip");
    let same = back
        .volume
        .values()
        .iter()
        .zip(f.volume.values())
        .all(|(a, b)| same_f32(*a, *b));
    assert!(same, "samples after a round trip");
}

fn round_trip_gradients(f: &GradientFile, dir: &Path, len: usize) {
    let path = dir.join(ROUND_TRIP_NAME);
    let kept = write_keeping_pairs(&f.key_values, encoding_for(len), |opts| {
        write_gradient_volume(&path, &f.grid, &f.gradients, opts)
    });
    let back = read_gradient_volume(&path);
    let _ = std::fs::remove_file(&path);
    let back = back.unwrap_or_else(|e| panic!("reading back what was written: {e}"));
    assert_eq!(back.grid, f.grid, "grid after a round trip");
    assert_eq!(back.key_values, kept, "key/values after a round trip");
    assert!(
        same_points(&back.gradients.values(), &f.gradients.values()),
        "gradients after a round trip"
    );
}
