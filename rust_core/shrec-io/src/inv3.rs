//! InVesalius project files (`.inv3`): the scanned volume of a project, read
//! into the same [`ScalarFile`] the NRRD reader returns, so a caller treats
//! both alike.
//!
//! # The format
//!
//! As found in Debian's `invesalius-examples` (`Cranium.inv3`, written by
//! InVesalius 3 beta 3 in 2012, `format_version` 1), an `.inv3` file is a
//! gzip-compressed POSIX tar archive whose entries all sit in one folder
//! named after a temporary directory (`tmpocjcea/main.plist`, ...):
//!
//! ```text
//! main.plist          the project: geometry of the volume, names of the other files
//! matrix.dat          the scalar volume: raw samples, no header (a numpy memmap)
//! mask_N.plist/.dat   segmentation masks (uint8, one voxel larger per axis)
//! surface_N.plist/.vtp surfaces InVesalius extracted (VTK XML polydata)
//! measurements.plist  measurements (an empty dictionary here)
//! ```
//!
//! `main.plist` is an Apple XML property list whose root dictionary holds,
//! among others (what `Cranium.inv3` has in brackets):
//!
//! - `matrix`: a dictionary with `filename` (`matrix.dat`, relative to the
//!   folder of `main.plist`), `dtype` (numpy's name of the sample type,
//!   `int16`) and `shape` (numpy's shape in C order, slowest axis first:
//!   `[108, 256, 256]`, that is `[z, y, x]`).
//! - `spacing`: `[x, y, z]` in millimetres (`[0.9570312, 0.9570312, 1.5]`).
//!   Note the order: the reverse of `shape`.
//! - `scalar_range`: `[-1024, 3033]`, the range of the original images; the
//!   samples of `matrix.dat` span -1024 to 2986, so it is not checked.
//! - `modality` (`CT`), `name` (`ProMED CT 0051`), `orientation` (the
//!   acquisition plane: 1 axial, 2 coronal, 3 sagittal; `1`),
//!   `window_level` / `window_width` (display settings), `format_version`
//!   (`1`), `invesalius_version`, `date`, and the `masks`, `surfaces`,
//!   `measurements` and `annotations` that name the other plists.
//!
//! There is no byte-order key and no origin. `matrix.dat` is numpy's raw
//! dump of the array in the writer's native byte order, which on every
//! machine InVesalius runs on is little-endian (reading `Cranium.inv3`'s
//! samples little-endian gives -1024 for air, as CT should). It holds
//! `x * y * z * size` bytes, x fastest, then y, then z (one axial slice after
//! the other), which is exactly the vertex order of a [`Volume`], so the
//! samples are copied in file order without any transposition.
//!
//! # What the reader does
//!
//! - Finds the one entry named `main.plist` (in any folder of the archive;
//!   XML or binary plist), reads `matrix`, `spacing` and the descriptive
//!   keys, and then the entry
//!   `matrix.filename` in the same folder. Other entries are skipped.
//! - `dtype`: `int8`, `uint8`, `int16`, `uint16`, `int32`, `uint32`,
//!   `float32`, `float64`, or numpy's short codes with an explicit byte
//!   order (`<i2`, `>f4`, `|u1`, ...); a name without a byte order is read
//!   little-endian. Samples become `f32`; [`ScalarFile::scalar_type`] keeps
//!   the type of the file.
//! - Geometry: vertex dimensions `[x, y, z]` = `shape` reversed, spacing as
//!   given (a zero, negative or non-finite spacing is an error: InVesalius
//!   never writes one, and there is no direction to mirror into), origin at
//!   zero because the file records none. Vertex (i, j, k) is column i,
//!   row j of slice k.
//! - [`ScalarFile::key_values`] gets the descriptive keys, prefixed with
//!   `inv3_` (`inv3_name`, `inv3_modality`, `inv3_scalar_range`, ...).
//! - Errors name the problem: a file that is not gzip, a corrupt or
//!   truncated gzip stream or tar archive, no or two `main.plist`, a missing
//!   data file, a missing or ill-typed key, an unsupported `dtype`, a
//!   non-positive spacing, and a data file whose size disagrees with `shape`
//!   and `dtype`. No input makes the reader panic, and nothing is allocated
//!   from a claimed size before the data are there.
//! - Masks, surfaces and measurements are not read.

use std::io::{self, Read};
use std::path::{Component, Path, PathBuf};

use flate2::read::GzDecoder;
use plist::Value;
use shrec::{Grid, Volume};

use crate::nrrd::{ScalarFile, ScalarType};

/// The name of the project plist inside the archive.
pub const MAIN_PLIST: &str = "main.plist";

/// The data file InVesalius writes; read on the way in case `main.plist`
/// comes after it in the archive and names it.
const DEFAULT_MATRIX_FILE: &str = "matrix.dat";

/// `main.plist` is a few kilobytes; anything past this is not a project.
const MAX_PLIST_BYTES: u64 = 16 << 20;

/// Top-level keys of `main.plist` copied into [`ScalarFile::key_values`]
/// (as `inv3_<key>`) when they are present and scalar or a list of numbers.
const DESCRIPTIVE_KEYS: [&str; 8] = [
    "name",
    "modality",
    "orientation",
    "scalar_range",
    "window_level",
    "window_width",
    "format_version",
    "invesalius_version",
];

const AXES: [char; 3] = ['x', 'y', 'z'];

const SUPPORTED_DTYPES: &str = "int8, uint8, int16, uint16, int32, uint32, float32, float64";

/// Everything that can go wrong reading an `.inv3` file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Inv3Error {
    #[error("cannot read {}: {source}", path.display())]
    Read { path: PathBuf, source: io::Error },
    #[error("not an InVesalius project: the file does not start with the gzip signature 1f 8b")]
    NotGzip,
    /// The gzip stream or the tar archive inside it is damaged or cut short.
    #[error("the gzip-compressed tar archive is corrupt or truncated: {0}")]
    Archive(io::Error),
    #[error("the archive holds no {name}")]
    MissingEntry { name: String },
    #[error("the archive holds two {name} ({first} and {second})")]
    DuplicateEntry {
        name: &'static str,
        first: String,
        second: String,
    },
    #[error("main.plist is larger than {MAX_PLIST_BYTES} bytes: not a project plist")]
    PlistTooLarge,
    /// `main.plist` is not a property list, or a key is missing or of the
    /// wrong type; the text names the key.
    #[error("main.plist: {0}")]
    Plist(String),
    #[error("main.plist: matrix dtype {dtype:?} is not supported (supported: {SUPPORTED_DTYPES}, or numpy codes such as <i2)")]
    UnsupportedType { dtype: String },
    #[error("main.plist: spacing along {axis} is {value}; it must be positive and finite")]
    BadSpacing { axis: char, value: f64 },
    #[error(
        "{file} holds {found} bytes, main.plist says {} x {} x {} {dtype} = {expected} bytes",
        dims[0], dims[1], dims[2]
    )]
    SizeMismatch {
        file: String,
        found: usize,
        /// Vertex dimensions x, y, z.
        dims: [usize; 3],
        dtype: String,
        expected: usize,
    },
    /// The geometry is not a valid shrec grid (fewer than 2 samples along an
    /// axis, too many samples).
    #[error("main.plist: {0}")]
    Grid(#[from] shrec::Error),
}

/// Byte order of multi-byte samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Endian {
    Little,
    Big,
}

/// What `main.plist` says about the volume.
#[derive(Debug, Clone, PartialEq)]
struct MatrixInfo {
    filename: String,
    dtype: String,
    scalar_type: ScalarType,
    endian: Endian,
    /// Vertex dimensions x, y, z (`shape` reversed).
    dims: [usize; 3],
    spacing: [f64; 3],
    key_values: Vec<(String, String)>,
}

/// Reads the scalar volume of an InVesalius project file.
pub fn read_inv3(path: &Path) -> Result<ScalarFile, Inv3Error> {
    let bytes = std::fs::read(path).map_err(|source| Inv3Error::Read {
        path: path.to_path_buf(),
        source,
    })?;
    parse_inv3(&bytes)
}

/// Parses the scalar volume from the bytes of an `.inv3` file.
pub fn parse_inv3(bytes: &[u8]) -> Result<ScalarFile, Inv3Error> {
    if !bytes.starts_with(&[0x1f, 0x8b]) {
        return Err(Inv3Error::NotGzip);
    }
    // One pass finds main.plist and, if it is named matrix.dat as usual,
    // the data; a second pass is needed only when the plist comes after a
    // data file of another name.
    let mut main: Option<(PathBuf, MatrixInfo)> = None;
    let mut data: Option<(PathBuf, Vec<u8>)> = None;
    for_each_entry(bytes, |path, entry| {
        if path.file_name().is_some_and(|n| n == MAIN_PLIST) {
            if let Some((first, _)) = &main {
                return Err(Inv3Error::DuplicateEntry {
                    name: MAIN_PLIST,
                    first: first.display().to_string(),
                    second: path.display().to_string(),
                });
            }
            let text = read_limited(entry)?;
            main = Some((path.to_path_buf(), parse_main_plist(&text)?));
            return Ok(());
        }
        if data.is_some() {
            return Ok(());
        }
        let wanted = match &main {
            Some((plist_path, info)) => *path == data_path(plist_path, &info.filename),
            None => path.file_name().is_some_and(|n| n == DEFAULT_MATRIX_FILE),
        };
        if wanted {
            let mut buf = Vec::new();
            entry.read_to_end(&mut buf).map_err(Inv3Error::Archive)?;
            data = Some((path.to_path_buf(), buf));
        }
        Ok(())
    })?;
    let (plist_path, info) = main.ok_or_else(|| Inv3Error::MissingEntry {
        name: MAIN_PLIST.to_string(),
    })?;
    let target = data_path(&plist_path, &info.filename);
    let samples = match data {
        Some((p, buf)) if p == target => buf,
        _ => {
            let mut found = None;
            for_each_entry(bytes, |path, entry| {
                if found.is_none() && *path == target {
                    let mut buf = Vec::new();
                    entry.read_to_end(&mut buf).map_err(Inv3Error::Archive)?;
                    found = Some(buf);
                }
                Ok(())
            })?;
            found.ok_or_else(|| Inv3Error::MissingEntry {
                name: format!("{} (the matrix file main.plist names)", target.display()),
            })?
        }
    };
    build(info, &samples)
}

/// Calls `f` with the normalized path of every regular file of the archive,
/// then reads the gzip stream to its end so that a truncated or corrupt
/// stream is reported even past the tar end marker.
fn for_each_entry(
    bytes: &[u8],
    mut f: impl FnMut(&Path, &mut dyn Read) -> Result<(), Inv3Error>,
) -> Result<(), Inv3Error> {
    let mut archive = tar::Archive::new(GzDecoder::new(bytes));
    for entry in archive.entries().map_err(Inv3Error::Archive)? {
        let mut entry = entry.map_err(Inv3Error::Archive)?;
        if !entry.header().entry_type().is_file() {
            continue;
        }
        let path = normalize(&entry.path().map_err(Inv3Error::Archive)?);
        f(&path, &mut entry)?;
    }
    io::copy(&mut archive.into_inner(), &mut io::sink()).map_err(Inv3Error::Archive)?;
    Ok(())
}

/// The path without `.` components (`./tmp/main.plist` is `tmp/main.plist`).
fn normalize(p: &Path) -> PathBuf {
    p.components()
        .filter(|c| !matches!(c, Component::CurDir))
        .collect()
}

/// Where the data file named in `main.plist` sits: beside the plist.
fn data_path(plist_path: &Path, filename: &str) -> PathBuf {
    let dir = plist_path.parent().unwrap_or_else(|| Path::new(""));
    normalize(&dir.join(filename))
}

fn read_limited(entry: &mut dyn Read) -> Result<Vec<u8>, Inv3Error> {
    let mut buf = Vec::new();
    entry
        .take(MAX_PLIST_BYTES + 1)
        .read_to_end(&mut buf)
        .map_err(Inv3Error::Archive)?;
    if buf.len() as u64 > MAX_PLIST_BYTES {
        return Err(Inv3Error::PlistTooLarge);
    }
    Ok(buf)
}

fn plist_err(msg: impl Into<String>) -> Inv3Error {
    Inv3Error::Plist(msg.into())
}

/// A number of a plist array: `<integer>` or `<real>`.
fn number(v: &Value) -> Option<f64> {
    v.as_real()
        .or_else(|| v.as_signed_integer().map(|i| i as f64))
}

/// A scalar or a list of numbers as text, for the key/value pairs.
fn value_text(v: &Value) -> Option<String> {
    if let Some(s) = v.as_string() {
        return Some(s.to_string());
    }
    if let Some(i) = v.as_signed_integer() {
        return Some(i.to_string());
    }
    if let Some(x) = v.as_real() {
        return Some(x.to_string());
    }
    if let Some(b) = v.as_boolean() {
        return Some(b.to_string());
    }
    let items: Option<Vec<String>> = v
        .as_array()?
        .iter()
        .map(|x| number(x).map(|n| n.to_string()))
        .collect();
    items.map(|i| i.join(" "))
}

/// The three values of the array `value` at `key`, each read by `item`;
/// `what` and `order` name them in the errors.
fn three<T: Copy>(
    value: Option<&Value>,
    key: &str,
    what: &str,
    order: &str,
    item: impl Fn(&Value) -> Option<T>,
) -> Result<[T; 3], Inv3Error> {
    let items: Vec<T> = value
        .ok_or_else(|| plist_err(format!("key \"{key}\" is missing")))?
        .as_array()
        .ok_or_else(|| plist_err(format!("\"{key}\" is not an array")))?
        .iter()
        .map(item)
        .collect::<Option<_>>()
        .ok_or_else(|| plist_err(format!("\"{key}\" must hold {what}")))?;
    <[T; 3]>::try_from(items.as_slice()).map_err(|_| {
        plist_err(format!(
            "\"{key}\" has {} values, expected 3 ({order})",
            items.len()
        ))
    })
}

fn parse_main_plist(bytes: &[u8]) -> Result<MatrixInfo, Inv3Error> {
    let root = Value::from_reader(io::Cursor::new(bytes))
        .map_err(|e| plist_err(format!("not a property list: {e}")))?;
    let root = root
        .as_dictionary()
        .ok_or_else(|| plist_err("the root is not a dictionary"))?;
    let matrix = root
        .get("matrix")
        .ok_or_else(|| plist_err("key \"matrix\" is missing"))?
        .as_dictionary()
        .ok_or_else(|| plist_err("\"matrix\" is not a dictionary"))?;
    let string_of = |key: &str| -> Result<String, Inv3Error> {
        matrix
            .get(key)
            .ok_or_else(|| plist_err(format!("key \"matrix.{key}\" is missing")))?
            .as_string()
            .map(str::to_string)
            .ok_or_else(|| plist_err(format!("\"matrix.{key}\" is not a string")))
    };
    let filename = string_of("filename")?;
    let dtype = string_of("dtype")?;
    let (scalar_type, endian) = parse_dtype(&dtype).ok_or_else(|| Inv3Error::UnsupportedType {
        dtype: dtype.clone(),
    })?;

    let shape = three(
        matrix.get("shape"),
        "matrix.shape",
        "non-negative integers",
        "z, y, x",
        |v| {
            v.as_unsigned_integer()
                .and_then(|n| usize::try_from(n).ok())
        },
    )?;
    let dims = [shape[2], shape[1], shape[0]];
    let spacing = three(root.get("spacing"), "spacing", "numbers", "x, y, z", number)?;
    for (a, &s) in spacing.iter().enumerate() {
        if !(s.is_finite() && s > 0.0) {
            return Err(Inv3Error::BadSpacing {
                axis: AXES[a],
                value: s,
            });
        }
    }

    let key_values = DESCRIPTIVE_KEYS
        .iter()
        .filter_map(|&k| Some((format!("inv3_{k}"), value_text(root.get(k)?)?)))
        .collect();
    Ok(MatrixInfo {
        filename,
        dtype,
        scalar_type,
        endian,
        dims,
        spacing,
        key_values,
    })
}

/// A numpy dtype name (`int16`) or code with byte order (`<i2`).
fn parse_dtype(dtype: &str) -> Option<(ScalarType, Endian)> {
    let d = dtype.trim();
    let (endian, code) = match d.as_bytes().first()? {
        b'<' | b'|' | b'=' => (Endian::Little, &d[1..]),
        b'>' => (Endian::Big, &d[1..]),
        _ => (Endian::Little, d),
    };
    let t = match code {
        "int8" | "i1" => ScalarType::Int8,
        "uint8" | "u1" => ScalarType::UInt8,
        "int16" | "i2" => ScalarType::Int16,
        "uint16" | "u2" => ScalarType::UInt16,
        "int32" | "i4" => ScalarType::Int32,
        "uint32" | "u4" => ScalarType::UInt32,
        "float32" | "f4" => ScalarType::Float,
        "float64" | "f8" => ScalarType::Double,
        _ => return None,
    };
    Some((t, endian))
}

fn build(info: MatrixInfo, bytes: &[u8]) -> Result<ScalarFile, Inv3Error> {
    let [nx, ny, nz] = info.dims;
    let size = info.scalar_type.size_bytes();
    let expected = nx
        .checked_mul(ny)
        .and_then(|n| n.checked_mul(nz))
        .and_then(|n| n.checked_mul(size))
        .ok_or(shrec::Error::DimsOverflow { dims: info.dims })?;
    if bytes.len() != expected {
        return Err(Inv3Error::SizeMismatch {
            file: info.filename,
            found: bytes.len(),
            dims: info.dims,
            dtype: info.dtype,
            expected,
        });
    }
    let grid = Grid::new(info.dims, info.spacing, [0.0; 3])?;
    let values = decode(bytes, info.scalar_type, info.endian);
    let volume = Volume::new(grid, values)?;
    Ok(ScalarFile {
        volume,
        scalar_type: info.scalar_type,
        key_values: info.key_values,
    })
}

/// Samples of `t` in byte order `e`, converted to `f32`.
fn decode(bytes: &[u8], t: ScalarType, e: Endian) -> Vec<f32> {
    fn each<const N: usize>(bytes: &[u8], e: Endian, f: impl Fn([u8; N]) -> f32) -> Vec<f32> {
        bytes
            .chunks_exact(N)
            .map(|c| {
                let mut b: [u8; N] = c.try_into().expect("chunks_exact gives N bytes");
                if e == Endian::Big {
                    b.reverse();
                }
                f(b)
            })
            .collect()
    }
    match t {
        ScalarType::Int8 => bytes.iter().map(|&b| b as i8 as f32).collect(),
        ScalarType::UInt8 => bytes.iter().map(|&b| b as f32).collect(),
        ScalarType::Int16 => each(bytes, e, |b| i16::from_le_bytes(b) as f32),
        ScalarType::UInt16 => each(bytes, e, |b| u16::from_le_bytes(b) as f32),
        ScalarType::Int32 => each(bytes, e, |b| i32::from_le_bytes(b) as f32),
        ScalarType::UInt32 => each(bytes, e, |b| u32::from_le_bytes(b) as f32),
        ScalarType::Float => each(bytes, e, f32::from_le_bytes),
        ScalarType::Double => each(bytes, e, |b| f64::from_le_bytes(b) as f32),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use flate2::write::GzEncoder;
    use flate2::Compression;
    use std::io::Write;

    /// A `main.plist` as InVesalius writes it, with these values.
    fn main_plist(dtype: &str, shape_zyx: [i64; 3], spacing: &str) -> Vec<u8> {
        let dtype = dtype.replace('&', "&amp;").replace('<', "&lt;");
        format!(
            r#"<?xml version="1.0" encoding="UTF-8"?>
<!DOCTYPE plist PUBLIC "-//Apple Computer//DTD PLIST 1.0//EN" "http://www.apple.com/DTDs/PropertyList-1.0.dtd">
<plist version="1.0">
<dict>
	<key>format_version</key>
	<integer>1</integer>
	<key>matrix</key>
	<dict>
		<key>dtype</key>
		<string>{dtype}</string>
		<key>filename</key>
		<string>matrix.dat</string>
		<key>shape</key>
		<array>
			<integer>{}</integer>
			<integer>{}</integer>
			<integer>{}</integer>
		</array>
	</dict>
	<key>modality</key>
	<string>CT</string>
	<key>name</key>
	<string>tiny test</string>
	<key>scalar_range</key>
	<array>
		<integer>-1024</integer>
		<integer>3033</integer>
	</array>
	<key>spacing</key>
	<array>
		{spacing}
	</array>
	<key>window_level</key>
	<real>-18.0</real>
</dict>
</plist>
"#,
            shape_zyx[0], shape_zyx[1], shape_zyx[2]
        )
        .into_bytes()
    }

    const SPACING: &str = "<real>0.5</real><real>0.75</real><integer>2</integer>";

    /// A gzip-compressed tar of these (path, contents) entries.
    fn inv3(entries: &[(&str, &[u8])]) -> Vec<u8> {
        let mut builder = tar::Builder::new(GzEncoder::new(Vec::new(), Compression::fast()));
        for (path, data) in entries {
            let mut h = tar::Header::new_ustar();
            h.set_size(data.len() as u64);
            h.set_mode(0o644);
            h.set_entry_type(tar::EntryType::Regular);
            builder.append_data(&mut h, path, *data).unwrap();
        }
        builder.into_inner().unwrap().finish().unwrap()
    }

    /// Sample (i, j, k) of the test volume: distinct and signed.
    fn sample(i: usize, j: usize, k: usize) -> i16 {
        (i as i16) + 10 * (j as i16) + 100 * (k as i16) - 200
    }

    /// Little-endian int16 samples of a 4 x 3 x 2 volume (x fastest).
    fn matrix_le() -> Vec<u8> {
        let mut out = Vec::new();
        for k in 0..2 {
            for j in 0..3 {
                for i in 0..4 {
                    out.extend_from_slice(&sample(i, j, k).to_le_bytes());
                }
            }
        }
        out
    }

    fn tiny() -> Vec<u8> {
        let plist = main_plist("int16", [2, 3, 4], SPACING);
        inv3(&[
            ("tmpabc/main.plist", &plist),
            ("tmpabc/mask_0.dat", &[1, 2, 3]),
            ("tmpabc/matrix.dat", &matrix_le()),
        ])
    }

    fn err_of(bytes: &[u8]) -> String {
        parse_inv3(bytes).unwrap_err().to_string()
    }

    #[test]
    fn reads_a_tiny_project_x_fastest() {
        let f = parse_inv3(&tiny()).unwrap();
        let g = f.volume.grid();
        assert_eq!(g.dims(), [4, 3, 2]);
        assert_eq!(g.spacing(), [0.5, 0.75, 2.0]);
        assert_eq!(g.origin(), [0.0; 3]);
        assert_eq!(f.scalar_type, ScalarType::Int16);
        for k in 0..2 {
            for j in 0..3 {
                for i in 0..4 {
                    assert_eq!(f.volume.value(i, j, k), f32::from(sample(i, j, k)));
                }
            }
        }
        let kv = |k: &str| {
            f.key_values
                .iter()
                .find(|(key, _)| key == k)
                .map(|(_, v)| v.clone())
        };
        assert_eq!(kv("inv3_modality").as_deref(), Some("CT"));
        assert_eq!(kv("inv3_name").as_deref(), Some("tiny test"));
        assert_eq!(kv("inv3_scalar_range").as_deref(), Some("-1024 3033"));
        assert_eq!(kv("inv3_window_level").as_deref(), Some("-18"));
        assert_eq!(kv("inv3_format_version").as_deref(), Some("1"));
    }

    #[test]
    fn reads_from_a_file_and_with_the_plist_last() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.inv3");
        std::fs::write(&path, tiny()).unwrap();
        let a = read_inv3(&path).unwrap();
        // main.plist after the data, at the archive root with ./ paths.
        let plist = main_plist("int16", [2, 3, 4], SPACING);
        let b = parse_inv3(&inv3(&[
            ("./matrix.dat", &matrix_le()),
            ("./main.plist", &plist),
        ]))
        .unwrap();
        assert_eq!(a.volume, b.volume);
        let e = read_inv3(&dir.path().join("none.inv3"))
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("cannot read ") && e.contains("none.inv3"),
            "{e}"
        );
    }

    #[test]
    fn reads_a_renamed_data_file_before_the_plist() {
        let plist = String::from_utf8(main_plist("int16", [2, 3, 4], SPACING))
            .unwrap()
            .replace("matrix.dat", "scan.raw");
        let f = parse_inv3(&inv3(&[
            ("p/matrix.dat", &[0u8; 4]),
            ("p/scan.raw", &matrix_le()),
            ("p/main.plist", plist.as_bytes()),
        ]))
        .unwrap();
        assert_eq!(f.volume.value(3, 2, 1), f32::from(sample(3, 2, 1)));
    }

    #[test]
    fn big_endian_and_float_types() {
        let be: Vec<u8> = matrix_le()
            .chunks_exact(2)
            .flat_map(|c| [c[1], c[0]])
            .collect();
        let plist = main_plist(">i2", [2, 3, 4], SPACING);
        let f = parse_inv3(&inv3(&[("main.plist", &plist), ("matrix.dat", &be)])).unwrap();
        assert_eq!(f.volume.value(1, 2, 1), f32::from(sample(1, 2, 1)));
        let plist = main_plist("<i2", [2, 3, 4], SPACING);
        let f = parse_inv3(&inv3(&[
            ("main.plist", &plist),
            ("matrix.dat", &matrix_le()),
        ]))
        .unwrap();
        assert_eq!(f.volume.value(1, 2, 1), f32::from(sample(1, 2, 1)));

        let floats: Vec<u8> = (0..24)
            .flat_map(|n| (n as f64 * 0.5).to_le_bytes())
            .collect();
        let plist = main_plist("float64", [2, 3, 4], SPACING);
        let f = parse_inv3(&inv3(&[("main.plist", &plist), ("matrix.dat", &floats)])).unwrap();
        assert_eq!(f.scalar_type, ScalarType::Double);
        assert_eq!(f.volume.value(3, 2, 1), 11.5);

        let plist = main_plist("|u1", [2, 3, 4], SPACING);
        let f = parse_inv3(&inv3(&[("main.plist", &plist), ("matrix.dat", &[200; 24])])).unwrap();
        assert_eq!(f.volume.value(0, 0, 0), 200.0);
    }

    #[test]
    fn missing_entries() {
        let plist = main_plist("int16", [2, 3, 4], SPACING);
        assert_eq!(
            err_of(&inv3(&[("d/main.plist", &plist)])),
            "the archive holds no d/matrix.dat (the matrix file main.plist names)"
        );
        assert_eq!(
            err_of(&inv3(&[("d/matrix.dat", &matrix_le())])),
            "the archive holds no main.plist"
        );
        // The data beside another folder's plist is not this plist's data.
        assert!(err_of(&inv3(&[
            ("a/matrix.dat", &matrix_le()),
            ("b/main.plist", &plist)
        ]))
        .contains("no b/matrix.dat"));
        assert_eq!(
            err_of(&inv3(&[("a/main.plist", &plist), ("b/main.plist", &plist)])),
            "the archive holds two main.plist (a/main.plist and b/main.plist)"
        );
    }

    #[test]
    fn size_mismatch_names_both_sizes() {
        let plist = main_plist("int16", [2, 3, 4], SPACING);
        let mut short = matrix_le();
        short.pop();
        assert_eq!(
            err_of(&inv3(&[("main.plist", &plist), ("matrix.dat", &short)])),
            "matrix.dat holds 47 bytes, main.plist says 4 x 3 x 2 int16 = 48 bytes"
        );
        let big = main_plist("int16", [108, 256, 256], SPACING);
        assert_eq!(
            err_of(&inv3(&[("main.plist", &big), ("matrix.dat", &matrix_le())])),
            "matrix.dat holds 48 bytes, main.plist says 256 x 256 x 108 int16 = 14155776 bytes"
        );
        let huge = main_plist("int16", [1 << 40, 1 << 40, 4], SPACING);
        assert!(err_of(&inv3(&[
            ("main.plist", &huge),
            ("matrix.dat", &matrix_le())
        ]))
        .contains("overflow"),);
    }

    #[test]
    fn unsupported_types() {
        for dtype in ["int64", "float16", "bool", "", "<c8", ">i8"] {
            let plist = main_plist(dtype, [2, 3, 4], SPACING);
            let e = err_of(&inv3(&[
                ("main.plist", &plist),
                ("matrix.dat", &matrix_le()),
            ]));
            assert!(
                e.starts_with(&format!(
                    "main.plist: matrix dtype {dtype:?} is not supported"
                )),
                "{e}"
            );
        }
    }

    #[test]
    fn non_positive_spacing() {
        for (spacing, axis, value) in [
            ("<real>0.5</real><real>0.75</real><real>0</real>", 'z', "0"),
            (
                "<real>-0.5</real><real>0.75</real><real>1</real>",
                'x',
                "-0.5",
            ),
            ("<real>1</real><real>nan</real><real>1</real>", 'y', "NaN"),
        ] {
            let plist = main_plist("int16", [2, 3, 4], spacing);
            assert_eq!(
                err_of(&inv3(&[
                    ("main.plist", &plist),
                    ("matrix.dat", &matrix_le())
                ])),
                format!(
                    "main.plist: spacing along {axis} is {value}; it must be positive and finite"
                )
            );
        }
    }

    #[test]
    fn malformed_plists() {
        let cases: [(&[u8], &str); 6] = [
            (b"not xml at all", "main.plist: not a property list"),
            (
                b"<?xml version=\"1.0\"?><plist version=\"1.0\"><array/></plist>",
                "main.plist: the root is not a dictionary",
            ),
            (
                b"<?xml version=\"1.0\"?><plist version=\"1.0\"><dict/></plist>",
                "main.plist: key \"matrix\" is missing",
            ),
            (
                b"<?xml version=\"1.0\"?><plist version=\"1.0\"><dict><key>matrix</key><dict>\
                  <key>filename</key><string>matrix.dat</string></dict></dict></plist>",
                "main.plist: key \"matrix.dtype\" is missing",
            ),
            (
                b"<?xml version=\"1.0\"?><plist version=\"1.0\"><dict><key>matrix</key><dict>\
                  <key>filename</key><string>m</string><key>dtype</key><string>int16</string>\
                  <key>shape</key><array><integer>2</integer><integer>-3</integer></array>\
                  </dict></dict></plist>",
                "main.plist: \"matrix.shape\" must hold non-negative integers",
            ),
            (
                b"<?xml version=\"1.0\"?><plist version=\"1.0\"><dict><key>matrix</key><dict>\
                  <key>filename</key><string>m</string><key>dtype</key><string>int16</string>\
                  <key>shape</key><array><integer>2</integer><integer>3</integer></array>\
                  </dict></dict></plist>",
                "main.plist: \"matrix.shape\" has 2 values, expected 3 (z, y, x)",
            ),
        ];
        for (plist, want) in cases {
            let e = err_of(&inv3(&[
                ("main.plist", plist),
                ("matrix.dat", &matrix_le()),
            ]));
            assert!(e.starts_with(want), "{e} / {want}");
        }
        let no_spacing = String::from_utf8(main_plist("int16", [2, 3, 4], SPACING))
            .unwrap()
            .replace("<key>spacing</key>", "<key>spacings</key>");
        assert_eq!(
            err_of(&inv3(&[
                ("main.plist", no_spacing.as_bytes()),
                ("matrix.dat", &matrix_le())
            ])),
            "main.plist: key \"spacing\" is missing"
        );
        // One sample along z: not a grid shrec can extract from.
        let thin = main_plist("int16", [1, 3, 4], SPACING);
        assert_eq!(
            err_of(&inv3(&[
                ("main.plist", &thin),
                ("matrix.dat", &matrix_le()[..24])
            ])),
            "main.plist: grid has 1 vertices along z; at least 2 are needed"
        );
    }

    #[test]
    fn truncated_or_corrupt_archives() {
        assert_eq!(
            err_of(b"<?xml version=\"1.0\"?>"),
            "not an InVesalius project: the file does not start with the gzip signature 1f 8b"
        );
        assert_eq!(err_of(&[]), err_of(b"x"));
        let full = tiny();
        // Cut anywhere: a clear archive error, never a panic or a volume.
        for cut in [
            3,
            10,
            full.len() / 3,
            full.len() / 2,
            full.len() - 9,
            full.len() - 1,
        ] {
            let e = err_of(&full[..cut]);
            assert!(
                e.starts_with("the gzip-compressed tar archive is corrupt or truncated"),
                "cut at {cut}: {e}"
            );
        }
        // A flipped byte in the deflate data or the CRC.
        for at in [full.len() / 2, full.len() - 6] {
            let mut bad = full.clone();
            bad[at] ^= 0x55;
            assert!(parse_inv3(&bad).is_err(), "flipped byte at {at}");
        }
        // A gzip stream of something that is not a tar archive.
        let mut enc = GzEncoder::new(Vec::new(), Compression::fast());
        enc.write_all(&[7u8; 1000]).unwrap();
        let e = err_of(&enc.finish().unwrap());
        assert!(
            e.starts_with("the gzip-compressed tar archive is corrupt"),
            "{e}"
        );
    }

    #[test]
    fn dtype_names() {
        assert_eq!(
            parse_dtype("int16"),
            Some((ScalarType::Int16, Endian::Little))
        );
        assert_eq!(
            parse_dtype("<i2"),
            Some((ScalarType::Int16, Endian::Little))
        );
        assert_eq!(parse_dtype(">u2"), Some((ScalarType::UInt16, Endian::Big)));
        assert_eq!(
            parse_dtype("=f4"),
            Some((ScalarType::Float, Endian::Little))
        );
        assert_eq!(
            parse_dtype("uint32"),
            Some((ScalarType::UInt32, Endian::Little))
        );
        assert_eq!(
            parse_dtype("int8"),
            Some((ScalarType::Int8, Endian::Little))
        );
        assert_eq!(parse_dtype("<i8"), None);
        assert_eq!(parse_dtype(""), None);
    }
}
