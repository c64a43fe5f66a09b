//! NRRD writers: NRRD0004 headers, little-endian samples, raw or gzip.

use std::fmt::Write as _;
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use flate2::write::GzEncoder;
use flate2::Compression;
use shrec::{Gradients, Grid, Volume};

use super::{Encoding, NrrdError, ScalarData, ScalarType, WriteOptions};

/// Writes a scalar volume as a `float` NRRD file with attached data.
pub fn write_scalar_volume(
    path: &Path,
    volume: &Volume,
    opts: &WriteOptions,
) -> Result<(), NrrdError> {
    let header = header_text(ScalarType::Float, volume.grid(), false, opts, None)?;
    write_file(
        path,
        &header,
        opts.encoding,
        Samples::Float(volume.values()),
    )
}

/// Writes samples of any type with attached data, for round trips and for
/// producing test files in the types that scanners write.
pub fn write_scalar_data(
    path: &Path,
    grid: &Grid,
    data: &ScalarData,
    opts: &WriteOptions,
) -> Result<(), NrrdError> {
    check_len(data.len(), grid.num_vertices(), "scalar data")?;
    let header = header_text(data.scalar_type(), grid, false, opts, None)?;
    write_file(path, &header, opts.encoding, Samples::of(data))
}

/// Writes a gradient volume: `float`, `sizes: 3 X Y Z`, the component fastest.
pub fn write_gradient_volume(
    path: &Path,
    grid: &Grid,
    gradients: &Gradients,
    opts: &WriteOptions,
) -> Result<(), NrrdError> {
    check_len(
        gradients.values().len(),
        grid.num_vertices(),
        "gradient data",
    )?;
    let header = header_text(ScalarType::Float, grid, true, opts, None)?;
    let values = gradients.values();
    let flat = values.as_flattened();
    write_file(path, &header, opts.encoding, Samples::Float(flat))
}

/// Writes a detached header at `header_path` (usually `.nhdr`) and its data
/// next to it, named after the header: `name.raw`, or `name.raw.gz` with
/// gzip encoding. The header names the data file relative to itself, so the
/// pair can be moved together.
pub fn write_detached(
    header_path: &Path,
    grid: &Grid,
    data: &ScalarData,
    opts: &WriteOptions,
) -> Result<(), NrrdError> {
    check_len(data.len(), grid.num_vertices(), "scalar data")?;
    let invalid = || {
        NrrdError::InvalidInput(format!(
            "header path {} has no file name to derive the data file name from",
            header_path.display()
        ))
    };
    let file_name = header_path.file_name().ok_or_else(invalid)?;
    let stem = header_path
        .file_stem()
        .and_then(|s| s.to_str())
        .ok_or_else(invalid)?;
    let data_name = match opts.encoding {
        Encoding::Raw => format!("{stem}.raw"),
        Encoding::Gzip => format!("{stem}.raw.gz"),
    };
    if file_name == data_name.as_str() {
        return Err(NrrdError::InvalidInput(format!(
            "header path {} would be overwritten by its own data file; use a .nhdr name",
            header_path.display()
        )));
    }
    let header = header_text(data.scalar_type(), grid, false, opts, Some(&data_name))?;
    let data_path = header_path.with_file_name(&data_name);
    write_file(&data_path, "", opts.encoding, Samples::of(data))?;
    write_file(header_path, &header, Encoding::Raw, Samples::Float(&[]))
}

fn check_len(got: usize, expected: usize, what: &str) -> Result<(), NrrdError> {
    if got != expected {
        return Err(NrrdError::InvalidInput(format!(
            "{what} has {got} samples, expected {expected} (one per grid vertex)"
        )));
    }
    Ok(())
}

/// A float that parses back to the same bits. `{}` never uses an exponent,
/// which would spell 1e300 with 300 digits, so extreme magnitudes use `{:e}`.
fn fmt_f64(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-5..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Applies the `\\` and `\n` escapes of NRRD key/value pairs.
fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('\n', "\\n")
}

fn check_key_value(key: &str, value: &str) -> Result<(), NrrdError> {
    let bad = |why: &str| {
        Err(NrrdError::InvalidInput(format!(
            "key/value pair {key:?}:={value:?} {why}"
        )))
    };
    if key.is_empty() {
        return bad("has an empty key");
    }
    if key.contains(":=") {
        return bad("has \":=\" in its key, which cannot be read back");
    }
    if key.contains(": ") {
        return bad("has \": \" in its key, which NRRD readers take for a field");
    }
    if key.starts_with('#') {
        return bad("has a key starting with '#', which would be read as a comment");
    }
    if key.contains('\r') || value.contains('\r') {
        return bad("contains a carriage return, which NRRD cannot escape");
    }
    Ok(())
}

fn header_text(
    ty: ScalarType,
    grid: &Grid,
    vector_axis: bool,
    opts: &WriteOptions,
    data_file: Option<&str>,
) -> Result<String, NrrdError> {
    for (k, v) in &opts.key_values {
        check_key_value(k, v)?;
    }
    let [nx, ny, nz] = grid.dims();
    let [sx, sy, sz] = grid.spacing().map(fmt_f64);
    let origin = grid.origin();
    let mut h = String::new();
    // Writing to a String cannot fail.
    let _ = writeln!(h, "NRRD0004");
    let _ = writeln!(h, "# written by shrec");
    let _ = writeln!(h, "type: {ty}");
    let (dimension, sizes_prefix, none_prefix, kind_prefix) = if vector_axis {
        (4, "3 ", "none ", "3-vector ")
    } else {
        (3, "", "", "")
    };
    let _ = writeln!(h, "dimension: {dimension}");
    let _ = writeln!(h, "sizes: {sizes_prefix}{nx} {ny} {nz}");
    let _ = writeln!(h, "endian: little");
    let _ = writeln!(h, "encoding: {}", opts.encoding);
    if origin == [0.0; 3] {
        let nan = if vector_axis { "nan " } else { "" };
        let _ = writeln!(h, "spacings: {nan}{sx} {sy} {sz}");
    } else {
        let [ox, oy, oz] = origin.map(fmt_f64);
        let _ = writeln!(h, "space dimension: 3");
        let _ = writeln!(
            h,
            "space directions: {none_prefix}({sx},0,0) (0,{sy},0) (0,0,{sz})"
        );
        let _ = writeln!(h, "space origin: ({ox},{oy},{oz})");
    }
    let _ = writeln!(h, "kinds: {kind_prefix}domain domain domain");
    if let Some(name) = data_file {
        let _ = writeln!(h, "data file: {name}");
    }
    for (k, v) in &opts.key_values {
        let _ = writeln!(h, "{}:={}", escape(k), escape(v));
    }
    if data_file.is_none() {
        // The blank line separates the header from attached data.
        h.push('\n');
    }
    Ok(h)
}

/// Borrowed samples of any type, so the writers need no copy of a volume.
enum Samples<'a> {
    Int8(&'a [i8]),
    UInt8(&'a [u8]),
    Int16(&'a [i16]),
    UInt16(&'a [u16]),
    Int32(&'a [i32]),
    UInt32(&'a [u32]),
    Float(&'a [f32]),
    Double(&'a [f64]),
}

impl<'a> Samples<'a> {
    fn of(data: &'a ScalarData) -> Self {
        match data {
            ScalarData::Int8(v) => Samples::Int8(v),
            ScalarData::UInt8(v) => Samples::UInt8(v),
            ScalarData::Int16(v) => Samples::Int16(v),
            ScalarData::UInt16(v) => Samples::UInt16(v),
            ScalarData::Int32(v) => Samples::Int32(v),
            ScalarData::UInt32(v) => Samples::UInt32(v),
            ScalarData::Float(v) => Samples::Float(v),
            ScalarData::Double(v) => Samples::Double(v),
        }
    }

    fn write_le(&self, w: &mut impl Write) -> io::Result<()> {
        // Converted in blocks: one buffer of bounded size, few write calls.
        const BLOCK: usize = 16 * 1024;
        macro_rules! put {
            ($v:expr) => {{
                let mut buf = Vec::with_capacity(BLOCK * 8);
                for block in $v.chunks(BLOCK) {
                    buf.clear();
                    for x in block {
                        buf.extend_from_slice(&x.to_le_bytes());
                    }
                    w.write_all(&buf)?;
                }
                Ok(())
            }};
        }
        match self {
            Samples::Int8(v) => put!(v),
            Samples::UInt8(v) => w.write_all(v),
            Samples::Int16(v) => put!(v),
            Samples::UInt16(v) => put!(v),
            Samples::Int32(v) => put!(v),
            Samples::UInt32(v) => put!(v),
            Samples::Float(v) => put!(v),
            Samples::Double(v) => put!(v),
        }
    }
}

fn write_file(
    path: &Path,
    header: &str,
    encoding: Encoding,
    samples: Samples<'_>,
) -> Result<(), NrrdError> {
    let write = || -> io::Result<()> {
        let mut w = BufWriter::new(File::create(path)?);
        w.write_all(header.as_bytes())?;
        match encoding {
            Encoding::Raw => samples.write_le(&mut w)?,
            Encoding::Gzip => {
                let mut gz = GzEncoder::new(&mut w, Compression::default());
                samples.write_le(&mut gz)?;
                gz.finish()?;
            }
        }
        w.flush()
    };
    write().map_err(|source| NrrdError::Write {
        path: path.to_path_buf(),
        source,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_trip_through_text() {
        for x in [
            0.0,
            -0.0,
            1.0,
            0.1,
            1.0 / 3.0,
            2.5e-7,
            1e300,
            -7.25e20,
            f64::MIN_POSITIVE,
            123456.789,
        ] {
            let s = fmt_f64(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
            assert!(s.len() < 30, "{s}");
        }
        assert_eq!(fmt_f64(1.0), "1");
    }

    #[test]
    fn header_layout() {
        let grid = Grid::new([4, 5, 6], [1.0, 1.0, 1.0], [0.0; 3]).unwrap();
        let opts = WriteOptions {
            encoding: Encoding::Gzip,
            key_values: vec![("shrec_isovalue".into(), "20.1".into())],
        };
        let h = header_text(ScalarType::Float, &grid, true, &opts, None).unwrap();
        assert_eq!(
            h,
            "NRRD0004\n# written by shrec\ntype: float\ndimension: 4\nsizes: 3 4 5 6\n\
             endian: little\nencoding: gzip\nspacings: nan 1 1 1\n\
             kinds: 3-vector domain domain domain\nshrec_isovalue:=20.1\n\n"
        );
        let grid = Grid::new([2, 2, 2], [0.5, 2.0, 3.0], [1.0, -2.0, 0.0]).unwrap();
        let h = header_text(
            ScalarType::Int16,
            &grid,
            false,
            &WriteOptions::default(),
            None,
        )
        .unwrap();
        assert!(h.contains(
            "space dimension: 3\nspace directions: (0.5,0,0) (0,2,0) (0,0,3)\n\
             space origin: (1,-2,0)\nkinds: domain domain domain\n\n"
        ));
    }

    #[test]
    fn rejects_unreadable_key_values() {
        let grid = Grid::new([2, 2, 2], [1.0; 3], [0.0; 3]).unwrap();
        let opts = WriteOptions {
            encoding: Encoding::Raw,
            key_values: vec![("a:=b".into(), "c".into())],
        };
        let e = header_text(ScalarType::Float, &grid, false, &opts, None).unwrap_err();
        assert_eq!(
            e.to_string(),
            "cannot write NRRD: key/value pair \"a:=b\":=\"c\" has \":=\" in its key, \
             which cannot be read back"
        );
        for key in ["", "#x", "a: b", "a\rb"] {
            let opts = WriteOptions {
                encoding: Encoding::Raw,
                key_values: vec![(key.into(), "v".into())],
            };
            assert!(header_text(ScalarType::Float, &grid, false, &opts, None).is_err());
        }
    }
}
