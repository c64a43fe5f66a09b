//! From the header's data source to `f32` samples.

use std::io::{self, Read};
use std::path::{Path, PathBuf};

use flate2::read::MultiGzDecoder;

use super::header::{parse_f64, ByteSkip, DataEncoding, DataSource, Endian, Header};
use super::{NrrdError, ScalarType};

/// All `h.num_samples` samples as `f32`, in file order.
pub(super) fn load_samples(
    h: &Header,
    input: &[u8],
    base_dir: Option<&Path>,
) -> Result<Vec<f32>, NrrdError> {
    let owned;
    let data: &[u8] = match &h.source {
        DataSource::Attached(offset) => &input[(*offset).min(input.len())..],
        DataSource::Detached(name) => {
            owned = read_data_file(name, base_dir)?;
            &owned
        }
    };
    let data = skip_lines(data, h.line_skip)?;
    let need = h.num_bytes;
    match h.encoding {
        DataEncoding::Raw => {
            let start = raw_start(h, data.len() as u64)? as usize;
            Ok(convert(&data[start..start + need], h.scalar_type, h.endian))
        }
        DataEncoding::Gzip => {
            let skip = byte_skip(h);
            let decoded = gunzip(data, skip, need)?;
            Ok(convert(
                &decoded[skip..skip + need],
                h.scalar_type,
                h.endian,
            ))
        }
        DataEncoding::Hex => {
            let skip = byte_skip(h);
            let decoded = unhex(data, skip, need)?;
            Ok(convert(
                &decoded[skip..skip + need],
                h.scalar_type,
                h.endian,
            ))
        }
        DataEncoding::Ascii => {
            let skip = byte_skip(h);
            let text = data.get(skip..).unwrap_or_default();
            parse_ascii(text, h.num_samples)
        }
    }
}

/// Where the samples of raw data start in `data_len` bytes of data (after the
/// line skip), or the truncation error when the data cannot hold them. The
/// slab reader asks this of a file's length, so both readers reject the same
/// short files with the same message.
pub(super) fn raw_start(h: &Header, data_len: u64) -> Result<u64, NrrdError> {
    let need = h.num_bytes as u64;
    // Lengths beyond usize only arise for files the slab reader never maps
    // into memory; the messages saturate rather than wrap.
    let shown = |n: u64| usize::try_from(n).unwrap_or(usize::MAX);
    match h.byte_skip {
        ByteSkip::End => {
            if data_len < need {
                return Err(truncated("bytes of raw data", h.num_bytes, shown(data_len)));
            }
            Ok(data_len - need)
        }
        ByteSkip::Bytes(skip) => {
            let available = data_len.saturating_sub(skip as u64);
            if available < need {
                return Err(truncated(raw_unit(skip), h.num_bytes, shown(available)));
            }
            Ok(skip as u64)
        }
    }
}

/// Only raw encoding allows `byte skip: -1`, and the header checks that.
pub(super) fn byte_skip(h: &Header) -> usize {
    match h.byte_skip {
        ByteSkip::Bytes(n) => n,
        ByteSkip::End => 0,
    }
}

fn raw_unit(skip: usize) -> &'static str {
    if skip == 0 {
        "bytes of raw data"
    } else {
        "bytes of raw data after the byte skip"
    }
}

pub(super) fn truncated(unit: &'static str, expected: usize, found: usize) -> NrrdError {
    NrrdError::Truncated {
        unit,
        expected,
        found,
    }
}

fn read_data_file(name: &str, base_dir: Option<&Path>) -> Result<Vec<u8>, NrrdError> {
    let path = data_file_path(name, base_dir)?;
    std::fs::read(&path).map_err(|source| data_file_error(name, &path, source))
}

/// The detached data file `name`, resolved against `base_dir`, once it is
/// known to be a regular file. Shared with the slab reader so that both
/// readers find the same file and refuse the same non-files.
pub(super) fn data_file_path(name: &str, base_dir: Option<&Path>) -> Result<PathBuf, NrrdError> {
    let path = match base_dir {
        Some(dir) if Path::new(name).is_relative() => dir.join(name),
        _ => PathBuf::from(name),
    };
    // Devices and pipes could hand out data without end; a data file is a file.
    let meta = std::fs::metadata(&path).map_err(|e| data_file_error(name, &path, e))?;
    if !meta.is_file() {
        return Err(data_file_error(
            name,
            &path,
            io::Error::new(io::ErrorKind::InvalidInput, "not a regular file"),
        ));
    }
    Ok(path)
}

pub(super) fn data_file_error(name: &str, path: &Path, source: io::Error) -> NrrdError {
    NrrdError::DataFile {
        name: name.to_string(),
        path: path.to_path_buf(),
        source,
    }
}

fn skip_lines(data: &[u8], lines: usize) -> Result<&[u8], NrrdError> {
    let mut rest = data;
    for done in 0..lines {
        match rest.iter().position(|&b| b == b'\n') {
            Some(n) => rest = &rest[n + 1..],
            None => return Err(line_skip_error(lines, done)),
        }
    }
    Ok(rest)
}

pub(super) fn line_skip_error(lines: usize, found: usize) -> NrrdError {
    NrrdError::Data(format!(
        "line skip {lines} goes past the end of the data, which has {found} lines"
    ))
}

/// Decompresses at least `skip + need` bytes. One byte more is asked for so
/// that the decoder reaches the end of a stream of the exact size and checks
/// its CRC; data beyond that are left unread.
fn gunzip(data: &[u8], skip: usize, need: usize) -> Result<Vec<u8>, NrrdError> {
    let total = skip.saturating_add(need);
    let limit = (total as u64).saturating_add(1);
    // The output grows with what the stream really yields, never with what
    // the header claims.
    let mut out = Vec::new();
    let result = MultiGzDecoder::new(data).take(limit).read_to_end(&mut out);
    let short = out.len() < total;
    match result {
        Err(e) if short && e.kind() == io::ErrorKind::UnexpectedEof => Err(truncated(
            "bytes of gzip-decompressed data",
            total,
            out.len(),
        )),
        Err(e) => Err(NrrdError::Gzip(e)),
        Ok(_) if short => Err(truncated(
            "bytes of gzip-decompressed data",
            total,
            out.len(),
        )),
        Ok(_) => Ok(out),
    }
}

fn unhex(data: &[u8], skip: usize, need: usize) -> Result<Vec<u8>, NrrdError> {
    let total = skip.saturating_add(need);
    check_hex_length(data.len() as u64, total)?;
    let mut out = Vec::with_capacity(total);
    let mut high: Option<u8> = None;
    for (pos, &c) in data.iter().enumerate() {
        if out.len() == total {
            break;
        }
        if c.is_ascii_whitespace() {
            continue;
        }
        let digit = hex_digit(c, pos)?;
        match high.take() {
            Some(h) => out.push(h << 4 | digit),
            None => high = Some(digit),
        }
    }
    if out.len() < total {
        return Err(truncated("bytes of hex data", total, out.len()));
    }
    Ok(out)
}

/// Two digits per byte: fails before anything is allocated or decoded when
/// `text_len` bytes of hex text cannot hold `total` bytes.
pub(super) fn check_hex_length(text_len: u64, total: usize) -> Result<(), NrrdError> {
    let most = text_len / 2;
    if most < total as u64 {
        return Err(truncated("bytes of hex data", total, most as usize));
    }
    Ok(())
}

/// The value of hex digit `c` found at byte `pos` of the data.
pub(super) fn hex_digit(c: u8, pos: usize) -> Result<u8, NrrdError> {
    match (c as char).to_digit(16) {
        Some(d) => Ok(d as u8),
        None => Err(NrrdError::Data(format!(
            "hex data has {:?}, not a hex digit, at byte {pos}",
            c as char
        ))),
    }
}

/// What separates ascii values.
pub(super) fn is_ascii_separator(b: u8) -> bool {
    b.is_ascii_whitespace() || b == b','
}

/// Ascii value number `index` (from 0) of the data, as `f32`.
pub(super) fn ascii_value(token: &[u8], index: usize) -> Result<f32, NrrdError> {
    let s = std::str::from_utf8(token).ok();
    let v = s.and_then(parse_f64).ok_or_else(|| {
        NrrdError::Data(format!(
            "ascii value {index} {:?} is not a number",
            String::from_utf8_lossy(token)
        ))
    })?;
    Ok(v as f32)
}

fn parse_ascii(text: &[u8], count: usize) -> Result<Vec<f32>, NrrdError> {
    // Each value takes a character and a separator (but the last).
    let most = text.len() / 2 + 1;
    let mut values = Vec::with_capacity(count.min(most));
    let tokens = text
        .split(|&b| is_ascii_separator(b))
        .filter(|t| !t.is_empty());
    for token in tokens.take(count) {
        values.push(ascii_value(token, values.len())?);
    }
    if values.len() < count {
        return Err(truncated("ascii values", count, values.len()));
    }
    Ok(values)
}

/// Copies a chunk that `chunks_exact` made exactly `N` long.
#[inline]
fn array<const N: usize>(chunk: &[u8]) -> [u8; N] {
    let mut a = [0; N];
    a.copy_from_slice(chunk);
    a
}

/// Samples as `f32`. `bytes` holds a whole number of samples.
pub(super) fn convert(bytes: &[u8], ty: ScalarType, endian: Endian) -> Vec<f32> {
    let mut out = Vec::with_capacity(bytes.len() / ty.size_bytes());
    convert_into(bytes, ty, endian, &mut out);
    out
}

/// [`convert`] appending to `out`, for the slab reader, which converts its
/// layers a bounded chunk at a time with the very same conversions.
pub(super) fn convert_into(bytes: &[u8], ty: ScalarType, endian: Endian, out: &mut Vec<f32>) {
    macro_rules! conv {
        ($t:ty, $to_f32:expr) => {{
            const N: usize = std::mem::size_of::<$t>();
            let to_f32 = $to_f32;
            let chunks = bytes.chunks_exact(N);
            match endian {
                Endian::Little => {
                    out.extend(chunks.map(|c| to_f32(<$t>::from_le_bytes(array::<N>(c)))))
                }
                Endian::Big => {
                    out.extend(chunks.map(|c| to_f32(<$t>::from_be_bytes(array::<N>(c)))))
                }
            }
        }};
    }
    match ty {
        ScalarType::Int8 => out.extend(bytes.iter().map(|&b| b as i8 as f32)),
        ScalarType::UInt8 => out.extend(bytes.iter().map(|&b| b as f32)),
        ScalarType::Int16 => conv!(i16, |x: i16| x as f32),
        ScalarType::UInt16 => conv!(u16, |x: u16| x as f32),
        ScalarType::Int32 => conv!(i32, |x: i32| x as f32),
        ScalarType::UInt32 => conv!(u32, |x: u32| x as f32),
        ScalarType::Float => conv!(f32, |x: f32| x),
        ScalarType::Double => conv!(f64, |x: f64| x as f32),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converts_both_endians() {
        let le = [0x01, 0x02, 0xff, 0xff];
        assert_eq!(
            convert(&le, ScalarType::Int16, Endian::Little),
            vec![513.0, -1.0]
        );
        assert_eq!(
            convert(&le, ScalarType::UInt16, Endian::Big),
            vec![258.0, 65535.0]
        );
        let f = 1.5f32.to_be_bytes();
        assert_eq!(convert(&f, ScalarType::Float, Endian::Big), vec![1.5]);
        let d = (-2.25f64).to_le_bytes();
        assert_eq!(convert(&d, ScalarType::Double, Endian::Little), vec![-2.25]);
        assert_eq!(
            convert(&[0x80], ScalarType::Int8, Endian::Big),
            vec![-128.0]
        );
    }

    #[test]
    fn line_skip_counts_lines() {
        assert_eq!(skip_lines(b"a\nb\ncd", 2).unwrap(), b"cd");
        let e = skip_lines(b"a\nb", 3).unwrap_err();
        assert_eq!(
            e.to_string(),
            "NRRD data: line skip 3 goes past the end of the data, which has 1 lines"
        );
    }

    #[test]
    fn hex_and_ascii() {
        assert_eq!(unhex(b"0a FF\n10", 1, 2).unwrap(), vec![0x0a, 0xff, 0x10]);
        let e = unhex(b"0g00", 0, 2).unwrap_err();
        assert_eq!(
            e.to_string(),
            "NRRD data: hex data has 'g', not a hex digit, at byte 1"
        );
        assert_eq!(
            parse_ascii(b"1, 2.5\n-3 nan", 3).unwrap(),
            vec![1.0, 2.5, -3.0]
        );
        let e = parse_ascii(b"1 2", 3).unwrap_err();
        assert_eq!(
            e.to_string(),
            "NRRD data: expected 3 ascii values, found 2: the data are truncated"
        );
        let e = parse_ascii(b"1 x 3", 3).unwrap_err();
        assert_eq!(
            e.to_string(),
            "NRRD data: ascii value 1 \"x\" is not a number"
        );
    }
}
