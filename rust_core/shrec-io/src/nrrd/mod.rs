//! NRRD volumes: scalar volumes (3 axes, `sizes X Y Z`) and gradient volumes
//! (4 axes, `sizes 3 X Y Z`, the vector component fastest), read and written.
//!
//! # What the reader accepts
//!
//! - Magic `NRRD0001` to `NRRD0005`; `#` comments; `field: value` lines (field
//!   names case-insensitive, old spellings such as `datafile` or `axismins`
//!   included); `key:=value` pairs, kept in file order with the `\n` and `\\`
//!   escapes undone. Unknown fields are ignored, but every line must have one
//!   of the two forms and no field may appear twice.
//! - Types: every NRRD spelling of int8 to uint32, float and double. 64-bit
//!   integers and `block` are rejected as unsupported. Samples are converted to
//!   `f32` (doubles and 32-bit integers may lose precision).
//! - Encodings: `raw`, `gzip`/`gz`, and also `ascii`/`text`/`txt` and `hex`.
//!   `bzip2` is rejected as unsupported. `endian` is required for multi-byte
//!   types in raw, gzip and hex encodings.
//! - Attached data (after the blank line ending the header) or a detached data
//!   file (`data file:`), resolved against the header's folder. The `LIST` and
//!   format-string (`%d`) forms of `data file` are rejected as unsupported.
//! - `line skip` (lines skipped in the data file before decoding), `byte skip`
//!   (bytes skipped after decoding; `-1` with raw means "the data are the last
//!   bytes of the file"). Data beyond the samples the header asks for are
//!   ignored, as NRRD allows.
//! - Geometry: `space directions` must be axis-aligned (a non-zero
//!   off-diagonal component is an error: rotated frames are not supported);
//!   otherwise `spacings` (a `nan` spacing of a spatial axis means 1), else 1.
//!   The origin is `space origin`, else (without `space directions`) `axis
//!   mins` (plus half a spacing for cell-centred axes), else zero. `space`,
//!   `space dimension` (must be 3), `kinds`, `centers`, `labels`, `units`,
//!   `measurement frame` and the value fields (`min`, `old max`, ...) are
//!   checked for form where it matters and otherwise ignored.
//! - Negative steps (a direction like `(-1,0,0)` or a negative spacing): a
//!   scalar volume is mirrored into the positive frame, so every sample keeps
//!   its world position exactly (the data are reversed along that axis and the
//!   origin moved to the other end). A gradient volume with a negative step is
//!   rejected, because a file does not say whether its vectors are in index
//!   or world coordinates, so there is no sign change that is right for both.
//!
//! Nothing is allocated from a header's claimed size before the data are known
//! to hold that many bytes, and no input makes the reader panic.
//!
//! [`NrrdSlabReader`] reads the same files a few z layers at a time, for
//! volumes that do not fit in memory.

mod decode;
mod header;
mod slab;
mod write;

use std::fmt;
use std::io;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use shrec::{Gradients, Grid, Volume};

pub use slab::NrrdSlabReader;
pub use write::{write_detached, write_gradient_volume, write_scalar_data, write_scalar_volume};

/// Sample types of NRRD files that shrec reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ScalarType {
    Int8,
    UInt8,
    Int16,
    UInt16,
    Int32,
    UInt32,
    Float,
    Double,
}

impl ScalarType {
    pub const ALL: [ScalarType; 8] = [
        ScalarType::Int8,
        ScalarType::UInt8,
        ScalarType::Int16,
        ScalarType::UInt16,
        ScalarType::Int32,
        ScalarType::UInt32,
        ScalarType::Float,
        ScalarType::Double,
    ];

    /// The canonical NRRD name, as written in `type:` lines.
    pub fn name(self) -> &'static str {
        match self {
            ScalarType::Int8 => "int8",
            ScalarType::UInt8 => "uint8",
            ScalarType::Int16 => "int16",
            ScalarType::UInt16 => "uint16",
            ScalarType::Int32 => "int32",
            ScalarType::UInt32 => "uint32",
            ScalarType::Float => "float",
            ScalarType::Double => "double",
        }
    }

    /// Bytes per sample.
    pub fn size_bytes(self) -> usize {
        match self {
            ScalarType::Int8 | ScalarType::UInt8 => 1,
            ScalarType::Int16 | ScalarType::UInt16 => 2,
            ScalarType::Int32 | ScalarType::UInt32 | ScalarType::Float => 4,
            ScalarType::Double => 8,
        }
    }

    /// The type named by any NRRD spelling (`uchar`, `unsigned short int`,
    /// `int16_t`, ...), case-insensitively; `None` for names shrec does not
    /// read, including the valid NRRD types int64, uint64 and block.
    pub fn from_nrrd_name(name: &str) -> Option<Self> {
        let norm = normalize_type_name(name);
        Some(match norm.as_str() {
            "signed char" | "int8" | "int8_t" => ScalarType::Int8,
            "uchar" | "unsigned char" | "uint8" | "uint8_t" => ScalarType::UInt8,
            "short" | "short int" | "signed short" | "signed short int" | "int16" | "int16_t" => {
                ScalarType::Int16
            }
            "ushort" | "unsigned short" | "unsigned short int" | "uint16" | "uint16_t" => {
                ScalarType::UInt16
            }
            "int" | "signed int" | "int32" | "int32_t" => ScalarType::Int32,
            "uint" | "unsigned int" | "uint32" | "uint32_t" => ScalarType::UInt32,
            "float" => ScalarType::Float,
            "double" => ScalarType::Double,
            _ => return None,
        })
    }
}

/// Lower case with runs of blanks collapsed, so `unsigned  Char` matches.
fn normalize_type_name(name: &str) -> String {
    name.split_whitespace()
        .collect::<Vec<_>>()
        .join(" ")
        .to_ascii_lowercase()
}

/// NRRD types that are valid but that shrec does not read.
fn is_unsupported_nrrd_type(name: &str) -> bool {
    matches!(
        normalize_type_name(name).as_str(),
        "longlong"
            | "long long"
            | "long long int"
            | "signed long long"
            | "signed long long int"
            | "int64"
            | "int64_t"
            | "ulonglong"
            | "unsigned long long"
            | "unsigned long long int"
            | "uint64"
            | "uint64_t"
            | "block"
    )
}

impl fmt::Display for ScalarType {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ScalarType {
    type Err = NrrdError;
    fn from_str(s: &str) -> Result<Self, NrrdError> {
        header::parse_type(s)
    }
}

/// Encodings the writer produces. The reader also accepts ascii and hex.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Encoding {
    #[default]
    Raw,
    Gzip,
}

impl Encoding {
    pub fn name(self) -> &'static str {
        match self {
            Encoding::Raw => "raw",
            Encoding::Gzip => "gzip",
        }
    }
}

impl fmt::Display for Encoding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The `key:=value` key under which `shrec gen` records the isovalue of a
/// volume, and which `shrec extract` and the C ABI use when none is given.
pub const RECORDED_ISOVALUE_KEY: &str = "shrec_isovalue";

/// Samples of any supported type, x fastest, for writing files of that type.
#[derive(Debug, Clone, PartialEq)]
pub enum ScalarData {
    Int8(Vec<i8>),
    UInt8(Vec<u8>),
    Int16(Vec<i16>),
    UInt16(Vec<u16>),
    Int32(Vec<i32>),
    UInt32(Vec<u32>),
    Float(Vec<f32>),
    Double(Vec<f64>),
}

impl ScalarData {
    pub fn scalar_type(&self) -> ScalarType {
        match self {
            ScalarData::Int8(_) => ScalarType::Int8,
            ScalarData::UInt8(_) => ScalarType::UInt8,
            ScalarData::Int16(_) => ScalarType::Int16,
            ScalarData::UInt16(_) => ScalarType::UInt16,
            ScalarData::Int32(_) => ScalarType::Int32,
            ScalarData::UInt32(_) => ScalarType::UInt32,
            ScalarData::Float(_) => ScalarType::Float,
            ScalarData::Double(_) => ScalarType::Double,
        }
    }

    pub fn len(&self) -> usize {
        match self {
            ScalarData::Int8(v) => v.len(),
            ScalarData::UInt8(v) => v.len(),
            ScalarData::Int16(v) => v.len(),
            ScalarData::UInt16(v) => v.len(),
            ScalarData::Int32(v) => v.len(),
            ScalarData::UInt32(v) => v.len(),
            ScalarData::Float(v) => v.len(),
            ScalarData::Double(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The samples as `f32`, converted as the reader converts them.
    pub fn to_f32(&self) -> Vec<f32> {
        match self {
            ScalarData::Int8(v) => v.iter().map(|&x| x as f32).collect(),
            ScalarData::UInt8(v) => v.iter().map(|&x| x as f32).collect(),
            ScalarData::Int16(v) => v.iter().map(|&x| x as f32).collect(),
            ScalarData::UInt16(v) => v.iter().map(|&x| x as f32).collect(),
            ScalarData::Int32(v) => v.iter().map(|&x| x as f32).collect(),
            ScalarData::UInt32(v) => v.iter().map(|&x| x as f32).collect(),
            ScalarData::Float(v) => v.clone(),
            ScalarData::Double(v) => v.iter().map(|&x| x as f32).collect(),
        }
    }

    /// `f32` samples back in type `t`, the inverse of [`Self::to_f32`] for
    /// samples that came from `t` (integers up to 16 bits and `f32` convert
    /// exactly; others are rounded towards zero and saturated).
    pub fn from_f32(t: ScalarType, v: &[f32]) -> Self {
        match t {
            ScalarType::Int8 => ScalarData::Int8(v.iter().map(|&x| x as i8).collect()),
            ScalarType::UInt8 => ScalarData::UInt8(v.iter().map(|&x| x as u8).collect()),
            ScalarType::Int16 => ScalarData::Int16(v.iter().map(|&x| x as i16).collect()),
            ScalarType::UInt16 => ScalarData::UInt16(v.iter().map(|&x| x as u16).collect()),
            ScalarType::Int32 => ScalarData::Int32(v.iter().map(|&x| x as i32).collect()),
            ScalarType::UInt32 => ScalarData::UInt32(v.iter().map(|&x| x as u32).collect()),
            ScalarType::Float => ScalarData::Float(v.to_vec()),
            ScalarType::Double => ScalarData::Double(v.iter().map(|&x| f64::from(x)).collect()),
        }
    }
}

/// A scalar volume read from a NRRD file.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalarFile {
    pub volume: Volume,
    /// The sample type in the file (the volume holds the samples as `f32`).
    pub scalar_type: ScalarType,
    /// The `key:=value` pairs in file order.
    pub key_values: Vec<(String, String)>,
}

/// A gradient volume read from a NRRD file.
#[derive(Debug, Clone, PartialEq)]
pub struct GradientFile {
    pub grid: Grid,
    pub gradients: Gradients,
    pub scalar_type: ScalarType,
    pub key_values: Vec<(String, String)>,
}

/// How the writers encode data and which `key:=value` pairs they add.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct WriteOptions {
    pub encoding: Encoding,
    pub key_values: Vec<(String, String)>,
}

/// Everything that can go wrong reading or writing a NRRD file. Messages name
/// the field and the value at fault.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum NrrdError {
    #[error("cannot read {}: {source}", path.display())]
    Read { path: PathBuf, source: io::Error },
    #[error("cannot write {}: {source}", path.display())]
    Write { path: PathBuf, source: io::Error },
    #[error("not a NRRD file: the first line is {found:?}; expected NRRD0001 to NRRD0005")]
    BadMagic { found: String },
    #[error("NRRD version {found:?} is not supported; expected NRRD0001 to NRRD0005")]
    UnsupportedVersion { found: String },
    #[error("NRRD header: required field \"{field}\" is missing")]
    MissingField { field: &'static str },
    #[error("NRRD header: encoding {found:?} is not supported (supported: raw, gzip, ascii, hex)")]
    UnsupportedEncoding { found: String },
    /// Any other malformed or unsupported header content; the text names the
    /// field and its value.
    #[error("NRRD header: {0}")]
    Header(String),
    /// The geometry the header describes is not a valid shrec grid.
    #[error("NRRD header: {0}")]
    Grid(#[from] shrec::Error),
    #[error("NRRD header: data file {name:?} cannot be read ({}): {source}", path.display())]
    DataFile {
        name: String,
        path: PathBuf,
        source: io::Error,
    },
    #[error("NRRD data: expected {expected} {unit}, found {found}: the data are truncated")]
    Truncated {
        unit: &'static str,
        expected: usize,
        found: usize,
    },
    /// Data of a [`NrrdSlabReader`] that end inside the layers asked for.
    /// Counts start at the first sample (after line and byte skips) and are
    /// in bytes, or in values for ascii data.
    #[error(
        "NRRD data: the {data} end after {found} {unit}, but layers {z0}..{z1} need {expected}: \
         the data are truncated"
    )]
    LayersTruncated {
        data: &'static str,
        unit: &'static str,
        z0: usize,
        z1: usize,
        expected: u64,
        found: u64,
    },
    /// Layers asked of a [`NrrdSlabReader`] that are empty or beyond the volume.
    #[error("layers {z0}..{z1} requested from a volume of {layers} layers")]
    LayerRange { z0: usize, z1: usize, layers: usize },
    /// Scalar layers asked of a gradient file, or gradient layers of a scalar
    /// file.
    #[error("{requested} layers requested from a {found} volume; use read_{found}_layers")]
    WrongVolumeKind {
        requested: &'static str,
        found: &'static str,
    },
    #[error("NRRD data: the gzip stream is corrupt: {0}")]
    Gzip(io::Error),
    /// Malformed ascii or hex data.
    #[error("NRRD data: {0}")]
    Data(String),
    /// Arguments a writer cannot put into a valid file.
    #[error("cannot write NRRD: {0}")]
    InvalidInput(String),
}

/// Reads a scalar volume (3 axes) from a NRRD file (`.nrrd`, or a detached
/// `.nhdr` header whose data file is found relative to the header).
pub fn read_scalar_volume(path: &Path) -> Result<ScalarFile, NrrdError> {
    let bytes = read_file(path)?;
    parse_scalar_volume(&bytes, Some(base_dir_of(path)))
}

/// Reads a gradient volume (4 axes, `sizes 3 X Y Z`) from a NRRD file.
pub fn read_gradient_volume(path: &Path) -> Result<GradientFile, NrrdError> {
    let bytes = read_file(path)?;
    parse_gradient_volume(&bytes, Some(base_dir_of(path)))
}

/// Parses a scalar volume from the bytes of a NRRD file. A relative detached
/// data file is looked up in `base_dir`, or in the current folder when it is
/// `None`.
pub fn parse_scalar_volume(bytes: &[u8], base_dir: Option<&Path>) -> Result<ScalarFile, NrrdError> {
    let header = header::parse(bytes)?;
    let (geometry, grid) = scalar_layout(&header)?;
    let samples = decode::load_samples(&header, bytes, base_dir)?;
    let values = geometry.unflip(samples);
    let volume = Volume::new(grid, values)?;
    Ok(ScalarFile {
        volume,
        scalar_type: header.scalar_type,
        key_values: header.key_values,
    })
}

/// Parses a gradient volume from the bytes of a NRRD file; see
/// [`parse_scalar_volume`] for `base_dir`.
pub fn parse_gradient_volume(
    bytes: &[u8],
    base_dir: Option<&Path>,
) -> Result<GradientFile, NrrdError> {
    let header = header::parse(bytes)?;
    let (_, grid) = gradient_layout(&header)?;
    let samples = decode::load_samples(&header, bytes, base_dir)?;
    let vectors: Vec<[f32; 3]> = samples
        .chunks_exact(3)
        .map(|c| [c[0], c[1], c[2]])
        .collect();
    let gradients = Gradients::new(&grid, vectors)?;
    Ok(GradientFile {
        grid,
        gradients,
        scalar_type: header.scalar_type,
        key_values: header.key_values,
    })
}

/// The checks that make a header a scalar volume, and its geometry. Shared
/// with the slab reader so that both readers accept the same files.
fn scalar_layout(header: &header::Header) -> Result<(header::Geometry, Grid), NrrdError> {
    if header.dimension != 3 {
        let hint = if header.dimension == 4 {
            " (a 4-axis file with sizes 3 X Y Z is a gradient volume)"
        } else {
            ""
        };
        return Err(NrrdError::Header(format!(
            "dimension is {}, expected 3 for a scalar volume{hint}",
            header.dimension
        )));
    }
    header.check_kinds(false)?;
    let geometry = header.spatial_geometry(0)?;
    let grid = geometry.grid(true)?;
    Ok((geometry, grid))
}

/// [`scalar_layout`] for gradient volumes.
fn gradient_layout(header: &header::Header) -> Result<(header::Geometry, Grid), NrrdError> {
    if header.dimension != 4 {
        return Err(NrrdError::Header(format!(
            "dimension is {}, expected 4 for a gradient volume (sizes 3 X Y Z)",
            header.dimension
        )));
    }
    if header.sizes[0] != 3 {
        return Err(NrrdError::Header(format!(
            "sizes starts with {}, expected 3 (one per gradient component) for a gradient volume",
            header.sizes[0]
        )));
    }
    header.check_kinds(true)?;
    let geometry = header.spatial_geometry(1)?;
    let grid = geometry.grid(false)?;
    Ok((geometry, grid))
}

fn read_file(path: &Path) -> Result<Vec<u8>, NrrdError> {
    std::fs::read(path).map_err(|source| NrrdError::Read {
        path: path.to_path_buf(),
        source,
    })
}

fn base_dir_of(path: &Path) -> &Path {
    path.parent().unwrap_or_else(|| Path::new(""))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn type_names_and_synonyms() {
        for t in ScalarType::ALL {
            assert_eq!(ScalarType::from_nrrd_name(t.name()), Some(t));
            assert_eq!(t.to_string(), t.name());
            assert_eq!(t.name().parse::<ScalarType>().unwrap(), t);
        }
        let cases = [
            ("signed char", ScalarType::Int8),
            ("int8_t", ScalarType::Int8),
            ("uchar", ScalarType::UInt8),
            ("Unsigned  Char", ScalarType::UInt8),
            ("uint8_t", ScalarType::UInt8),
            ("short", ScalarType::Int16),
            ("signed short int", ScalarType::Int16),
            ("int16_t", ScalarType::Int16),
            ("ushort", ScalarType::UInt16),
            ("unsigned short int", ScalarType::UInt16),
            ("int", ScalarType::Int32),
            ("signed int", ScalarType::Int32),
            ("uint", ScalarType::UInt32),
            ("unsigned int", ScalarType::UInt32),
            ("uint32_t", ScalarType::UInt32),
        ];
        for (name, t) in cases {
            assert_eq!(ScalarType::from_nrrd_name(name), Some(t), "{name}");
        }
        assert_eq!(ScalarType::from_nrrd_name("int64"), None);
        assert_eq!(
            "int128".parse::<ScalarType>().unwrap_err().to_string(),
            "NRRD header: unknown type \"int128\""
        );
        assert_eq!(
            "long long".parse::<ScalarType>().unwrap_err().to_string(),
            "NRRD header: type \"long long\" is not supported \
             (supported: int8, uint8, int16, uint16, int32, uint32, float, double)"
        );
    }

    #[test]
    fn scalar_data_reports_type_and_converts() {
        let d = ScalarData::Int16(vec![-3, 7]);
        assert_eq!(d.scalar_type(), ScalarType::Int16);
        assert_eq!(d.len(), 2);
        assert!(!d.is_empty());
        assert_eq!(d.to_f32(), vec![-3.0, 7.0]);
        assert_eq!(ScalarData::from_f32(ScalarType::Int16, &d.to_f32()), d);
        let u = ScalarData::UInt16(vec![0, 65535]);
        assert_eq!(ScalarData::from_f32(ScalarType::UInt16, &u.to_f32()), u);
        assert_eq!(Encoding::default(), Encoding::Raw);
        assert_eq!(Encoding::Gzip.to_string(), "gzip");
    }
}
