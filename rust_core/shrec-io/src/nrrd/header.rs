//! The NRRD header: lines into fields, fields into a checked [`Header`], and
//! the header's spatial axes into a shrec grid.

use shrec::Grid;

use super::{is_unsupported_nrrd_type, NrrdError, ScalarType};

const AXIS_NAMES: [char; 3] = ['x', 'y', 'z'];

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Endian {
    Little,
    Big,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum DataEncoding {
    Raw,
    Gzip,
    Ascii,
    Hex,
}

impl DataEncoding {
    fn name(self) -> &'static str {
        match self {
            DataEncoding::Raw => "raw",
            DataEncoding::Gzip => "gzip",
            DataEncoding::Ascii => "ascii",
            DataEncoding::Hex => "hex",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum ByteSkip {
    Bytes(usize),
    /// `byte skip: -1`: the data are the last bytes of the (raw) data file.
    End,
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum DataSource {
    /// Data follow the header in the same input, from this byte offset.
    Attached(usize),
    /// Data are in this file, named as the header names it.
    Detached(String),
}

/// A `space directions` vector as written (for messages) and its value;
/// `None` in its place stands for `none`.
type Direction = (String, [f64; 3]);

/// A header whose fields are individually valid and consistent with
/// `dimension`. Whether it is a scalar or a gradient volume is the caller's
/// business.
#[derive(Debug, Clone)]
pub(super) struct Header {
    pub dimension: usize,
    pub scalar_type: ScalarType,
    pub sizes: Vec<usize>,
    /// Product of `sizes`, known not to overflow.
    pub num_samples: usize,
    /// `num_samples` times the sample size, known not to overflow.
    pub num_bytes: usize,
    pub encoding: DataEncoding,
    /// Little when the file does not say and it does not matter.
    pub endian: Endian,
    pub source: DataSource,
    pub line_skip: usize,
    pub byte_skip: ByteSkip,
    pub key_values: Vec<(String, String)>,
    spacings: Option<Vec<f64>>,
    directions: Option<Vec<Option<Direction>>>,
    origin: Option<[f64; 3]>,
    axis_mins: Option<Vec<f64>>,
    centers: Option<Vec<String>>,
    kinds: Option<Vec<String>>,
}

/// Field names in their canonical spelling. Old spellings map onto these.
const FIELDS: &[(&str, &str)] = &[
    ("dimension", "dimension"),
    ("type", "type"),
    ("sizes", "sizes"),
    ("encoding", "encoding"),
    ("endian", "endian"),
    ("content", "content"),
    ("number", "number"),
    ("block size", "block size"),
    ("blocksize", "block size"),
    ("min", "min"),
    ("max", "max"),
    ("old min", "old min"),
    ("oldmin", "old min"),
    ("old max", "old max"),
    ("oldmax", "old max"),
    ("spacings", "spacings"),
    ("thicknesses", "thicknesses"),
    ("axis mins", "axis mins"),
    ("axismins", "axis mins"),
    ("axis maxs", "axis maxs"),
    ("axismaxs", "axis maxs"),
    ("units", "units"),
    ("labels", "labels"),
    ("kinds", "kinds"),
    ("centers", "centers"),
    ("centerings", "centers"),
    ("space", "space"),
    ("space dimension", "space dimension"),
    ("space units", "space units"),
    ("space origin", "space origin"),
    ("space directions", "space directions"),
    ("measurement frame", "measurement frame"),
    ("data file", "data file"),
    ("datafile", "data file"),
    ("line skip", "line skip"),
    ("lineskip", "line skip"),
    ("byte skip", "byte skip"),
    ("byteskip", "byte skip"),
    ("sample units", "sample units"),
    ("sampleunits", "sample units"),
];

/// Named spaces and their dimension (the NRRD spec's list).
const SPACES: &[(&str, usize)] = &[
    ("right-anterior-superior", 3),
    ("ras", 3),
    ("left-anterior-superior", 3),
    ("las", 3),
    ("left-posterior-superior", 3),
    ("lps", 3),
    ("right-anterior-superior-time", 4),
    ("rast", 4),
    ("left-anterior-superior-time", 4),
    ("last", 4),
    ("left-posterior-superior-time", 4),
    ("lpst", 4),
    ("scanner-xyz", 3),
    ("scanner-xyz-time", 4),
    ("3d-right-handed", 3),
    ("3d-left-handed", 3),
    ("3d-right-handed-time", 4),
    ("3d-left-handed-time", 4),
];

const KINDS: &[&str] = &[
    "domain",
    "space",
    "time",
    "list",
    "point",
    "vector",
    "covariant-vector",
    "normal",
    "stub",
    "scalar",
    "complex",
    "2-vector",
    "3-color",
    "rgb-color",
    "hsv-color",
    "xyz-color",
    "4-color",
    "rgba-color",
    "3-vector",
    "3-gradient",
    "3-normal",
    "4-vector",
    "quaternion",
    "2d-symmetric-matrix",
    "2d-masked-symmetric-matrix",
    "2d-matrix",
    "2d-masked-matrix",
    "3d-symmetric-matrix",
    "3d-masked-symmetric-matrix",
    "3d-matrix",
    "3d-masked-matrix",
    "none",
    "???",
];

const SPATIAL_KINDS: &[&str] = &["domain", "space", "time", "none", "???"];
const VECTOR_KINDS: &[&str] = &[
    "vector",
    "covariant-vector",
    "normal",
    "3-vector",
    "3-gradient",
    "3-normal",
    "list",
    "point",
    "none",
    "???",
];

fn header_err(msg: impl Into<String>) -> NrrdError {
    NrrdError::Header(msg.into())
}

/// Field values by canonical name, each at most once.
#[derive(Default)]
struct Fields {
    values: Vec<(&'static str, String)>,
}

impl Fields {
    fn get(&self, name: &str) -> Option<&str> {
        self.values
            .iter()
            .find(|(n, _)| *n == name)
            .map(|(_, v)| v.as_str())
    }

    fn require(&self, name: &'static str) -> Result<&str, NrrdError> {
        self.get(name)
            .ok_or(NrrdError::MissingField { field: name })
    }
}

/// Parses the header at the start of `bytes`. For attached data the returned
/// source gives the offset of the first data byte.
pub(super) fn parse(bytes: &[u8]) -> Result<Header, NrrdError> {
    let mut lines = Lines { bytes, pos: 0 };
    let first = lines.next_line().unwrap_or(b"");
    check_magic(first)?;

    let mut fields = Fields::default();
    let mut key_values = Vec::new();
    let mut line_no = 1;
    // Header ends at the first blank line or, for a detached header, at the end.
    let data_offset = loop {
        let Some(line) = lines.next_line() else {
            break None;
        };
        line_no += 1;
        if line.is_empty() {
            break Some(lines.pos);
        }
        if line.first() == Some(&b'#') {
            continue;
        }
        let text = String::from_utf8_lossy(line);
        parse_line(&text, line_no, &mut fields, &mut key_values)?;
        // The file names of `data file: LIST` fill the rest of the header.
        if fields.get("data file").is_some_and(is_list_form) {
            break None;
        }
    };
    build(&fields, key_values, data_offset)
}

/// The length of the header at the start of `bytes` up to and including its
/// blank line, or `None` while `bytes` (the beginning of a file) holds no
/// complete blank line. [`parse`] reads nothing beyond that line, so a reader
/// that streams the data can stop reading there and still parse exactly what
/// the whole-file readers parse.
pub(super) fn attached_header_len(bytes: &[u8]) -> Option<usize> {
    let mut lines = Lines { bytes, pos: 0 };
    lines.next_line()?;
    loop {
        let line = lines.next_line()?;
        // A final `\r` whose `\n` has not been read yet is not a blank line.
        if line.is_empty() && bytes[lines.pos - 1] == b'\n' {
            return Some(lines.pos);
        }
    }
}

struct Lines<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl<'a> Lines<'a> {
    /// The next line without its `\n` or `\r\n`, or `None` at the end.
    fn next_line(&mut self) -> Option<&'a [u8]> {
        if self.pos >= self.bytes.len() {
            return None;
        }
        let rest = &self.bytes[self.pos..];
        let (line, advance) = match rest.iter().position(|&b| b == b'\n') {
            Some(n) => (&rest[..n], n + 1),
            None => (rest, rest.len()),
        };
        self.pos += advance;
        Some(line.strip_suffix(b"\r").unwrap_or(line))
    }
}

/// Checks the first line (without its line end). Public to the slab reader so
/// that it can refuse a file that is not NRRD before reading on to look for
/// the end of a header that is not there.
pub(super) fn check_magic(first: &[u8]) -> Result<(), NrrdError> {
    let shown = || {
        let mut s: String = String::from_utf8_lossy(first).chars().take(40).collect();
        if first.len() > 40 {
            s.push_str("...");
        }
        s
    };
    let Some(version) = first.strip_prefix(b"NRRD") else {
        return Err(NrrdError::BadMagic { found: shown() });
    };
    if version.len() != 4 || !version.iter().all(u8::is_ascii_digit) {
        return Err(NrrdError::BadMagic { found: shown() });
    }
    if &version[..3] != b"000" || !(b'1'..=b'5').contains(&version[3]) {
        return Err(NrrdError::UnsupportedVersion { found: shown() });
    }
    Ok(())
}

fn parse_line(
    line: &str,
    line_no: usize,
    fields: &mut Fields,
    key_values: &mut Vec<(String, String)>,
) -> Result<(), NrrdError> {
    // As in teem: a ":=" before the first ": " makes a key/value pair.
    let colon = line.find(": ");
    let keysep = line.find(":=");
    // Beyond teem: a pair whose key holds ": " is still a pair when the text
    // before the ": " names no field.
    let pair_first = |k: usize| match colon {
        None => true,
        Some(c) => k < c || !is_field_name(&line[..c]),
    };
    match (colon, keysep) {
        (_, Some(k)) if pair_first(k) => {
            let key = unescape(&line[..k]);
            let value = unescape(&line[k + 2..]);
            key_values.push((key, value));
            Ok(())
        }
        (Some(c), _) => add_field(&line[..c], &line[c + 2..], fields),
        // Tolerate a missing blank after the colon, or an empty value.
        (None, None) if line.contains(':') => {
            let c = line.find(':').unwrap_or(0);
            add_field(&line[..c], &line[c + 1..], fields)
        }
        _ => Err(header_err(format!(
            "line {line_no} {line:?} is neither \"field: value\" nor \"key:=value\""
        ))),
    }
}

fn is_field_name(name: &str) -> bool {
    let lower = name.trim().to_ascii_lowercase();
    FIELDS.iter().any(|(n, _)| *n == lower)
}

fn add_field(name: &str, value: &str, fields: &mut Fields) -> Result<(), NrrdError> {
    let lower = name.trim().to_ascii_lowercase();
    let Some(&(_, canonical)) = FIELDS.iter().find(|(n, _)| *n == lower) else {
        // Unknown fields carry nothing shrec needs; skipping them keeps files
        // from newer writers readable.
        return Ok(());
    };
    if fields.get(canonical).is_some() {
        return Err(header_err(format!("field \"{canonical}\" appears twice")));
    }
    fields.values.push((canonical, value.trim().to_string()));
    Ok(())
}

/// Undoes the `\n` and `\\` escapes NRRD uses in key/value pairs.
fn unescape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    let mut chars = s.chars();
    while let Some(c) = chars.next() {
        if c != '\\' {
            out.push(c);
            continue;
        }
        match chars.next() {
            Some('n') => out.push('\n'),
            Some('\\') => out.push('\\'),
            Some(other) => {
                out.push('\\');
                out.push(other);
            }
            None => out.push('\\'),
        }
    }
    out
}

pub(super) fn parse_type(value: &str) -> Result<ScalarType, NrrdError> {
    if let Some(t) = ScalarType::from_nrrd_name(value) {
        return Ok(t);
    }
    if is_unsupported_nrrd_type(value) {
        return Err(header_err(format!(
            "type {value:?} is not supported \
             (supported: int8, uint8, int16, uint16, int32, uint32, float, double)"
        )));
    }
    Err(header_err(format!("unknown type {value:?}")))
}

fn parse_encoding(value: &str) -> Result<DataEncoding, NrrdError> {
    match value.to_ascii_lowercase().as_str() {
        "raw" => Ok(DataEncoding::Raw),
        "gzip" | "gz" => Ok(DataEncoding::Gzip),
        "ascii" | "text" | "txt" => Ok(DataEncoding::Ascii),
        "hex" => Ok(DataEncoding::Hex),
        "bzip2" | "bz2" | "zrl" => Err(NrrdError::UnsupportedEncoding {
            found: value.to_string(),
        }),
        _ => Err(header_err(format!(
            "unknown encoding {value:?} (supported: raw, gzip, ascii, hex)"
        ))),
    }
}

/// A float as NRRD writes them: C `strtod` syntax, including `nan` and `inf`
/// in any case and with a sign.
pub(super) fn parse_f64(token: &str) -> Option<f64> {
    let lower = token.to_ascii_lowercase();
    let unsigned = lower.trim_start_matches(['+', '-']);
    if unsigned == "nan" && lower.len() - unsigned.len() <= 1 {
        return Some(f64::NAN);
    }
    lower.parse::<f64>().ok()
}

/// The whitespace-separated values of a per-axis field, exactly `dimension`.
fn per_axis<'a>(field: &str, value: &'a str, dimension: usize) -> Result<Vec<&'a str>, NrrdError> {
    let items: Vec<&str> = value.split_whitespace().collect();
    if items.len() != dimension {
        return Err(header_err(format!(
            "{field} has {} values, expected {dimension}",
            items.len()
        )));
    }
    Ok(items)
}

fn per_axis_f64(field: &str, value: &str, dimension: usize) -> Result<Vec<f64>, NrrdError> {
    per_axis(field, value, dimension)?
        .into_iter()
        .map(|t| {
            parse_f64(t).ok_or_else(|| header_err(format!("{field} value {t:?} is not a number")))
        })
        .collect()
}

/// A vector `(a,b,c)`; blanks inside are allowed.
fn parse_vector(field: &str, text: &str) -> Result<Vec<f64>, NrrdError> {
    let inner = text
        .strip_prefix('(')
        .and_then(|t| t.strip_suffix(')'))
        .ok_or_else(|| {
            header_err(format!(
                "{field} value {text:?} is not a vector like (1,0,0)"
            ))
        })?;
    inner
        .split(',')
        .map(|t| {
            parse_f64(t.trim()).ok_or_else(|| {
                header_err(format!(
                    "{field} vector {text:?} has a component {:?} that is not a number",
                    t.trim()
                ))
            })
        })
        .collect()
}

/// Splits `(1, 0, 0) none (0,1,0)` into its items, keeping each vector whole.
fn vector_items(field: &str, value: &str) -> Result<Vec<String>, NrrdError> {
    let mut items = Vec::new();
    let mut rest = value.trim_start();
    while !rest.is_empty() {
        if rest.starts_with('(') {
            let end = rest.find(')').ok_or_else(|| {
                header_err(format!("{field} has an unclosed vector in {value:?}"))
            })?;
            let item: String = rest[..=end]
                .chars()
                .filter(|c| !c.is_whitespace())
                .collect();
            items.push(item);
            rest = rest[end + 1..].trim_start();
        } else {
            let end = rest.find(char::is_whitespace).unwrap_or(rest.len());
            items.push(rest[..end].to_string());
            rest = rest[end..].trim_start();
        }
    }
    Ok(items)
}

/// Checks a vector's length and finiteness against the 3D space shrec needs.
fn vector3(field: &str, text: &str) -> Result<[f64; 3], NrrdError> {
    let v = parse_vector(field, text)?;
    if v.len() != 3 {
        return Err(header_err(format!(
            "{field} vector {text:?} has {} components, expected 3",
            v.len()
        )));
    }
    if v.iter().any(|x| !x.is_finite()) {
        return Err(header_err(format!(
            "{field} vector {text:?} has a component that is not finite"
        )));
    }
    Ok([v[0], v[1], v[2]])
}

fn parse_usize(field: &str, value: &str) -> Result<usize, NrrdError> {
    value
        .parse::<usize>()
        .map_err(|_| header_err(format!("{field} {value:?} is not a non-negative integer")))
}

fn build(
    fields: &Fields,
    key_values: Vec<(String, String)>,
    data_offset: Option<usize>,
) -> Result<Header, NrrdError> {
    let dim_text = fields.require("dimension")?;
    let dimension = parse_usize("dimension", dim_text)?;
    if dimension == 0 {
        return Err(header_err("dimension is 0, it must be at least 1"));
    }
    let scalar_type = parse_type(fields.require("type")?)?;

    let sizes_text = fields.require("sizes")?;
    let mut sizes = Vec::with_capacity(dimension.min(16));
    for (axis, t) in per_axis("sizes", sizes_text, dimension)?
        .into_iter()
        .enumerate()
    {
        let n = t
            .parse::<usize>()
            .map_err(|_| header_err(format!("sizes value {t:?} is not a positive integer")))?;
        if n == 0 {
            return Err(header_err(format!(
                "sizes value 0 of axis {axis} must be at least 1"
            )));
        }
        sizes.push(n);
    }
    let overflow = || {
        header_err(format!(
            "sizes {sizes_text} overflow the addressable number of bytes"
        ))
    };
    let num_samples = sizes
        .iter()
        .try_fold(1usize, |acc, &n| acc.checked_mul(n))
        .ok_or_else(overflow)?;
    let num_bytes = num_samples
        .checked_mul(scalar_type.size_bytes())
        .filter(|&b| b <= isize::MAX as usize)
        .ok_or_else(overflow)?;

    let encoding = parse_encoding(fields.require("encoding")?)?;
    let endian = match fields.get("endian") {
        Some(v) => match v.to_ascii_lowercase().as_str() {
            "little" => Endian::Little,
            "big" => Endian::Big,
            _ => {
                return Err(header_err(format!(
                    "unknown endian {v:?} (expected little or big)"
                )))
            }
        },
        None if scalar_type.size_bytes() > 1 && encoding != DataEncoding::Ascii => {
            return Err(header_err(format!(
                "endian is missing; it is required for type {scalar_type} with {} encoding",
                encoding.name()
            )));
        }
        None => Endian::Little,
    };

    let source = match fields.get("data file") {
        Some(name) => DataSource::Detached(parse_data_file(name)?),
        None => match data_offset {
            Some(offset) => DataSource::Attached(offset),
            None => {
                return Err(header_err(
                    "the header has neither a blank line before attached data nor a data file",
                ))
            }
        },
    };
    let line_skip = match fields.get("line skip") {
        Some(v) => parse_usize("line skip", v)?,
        None => 0,
    };
    let byte_skip = match fields.get("byte skip") {
        None => ByteSkip::Bytes(0),
        Some("-1") if encoding == DataEncoding::Raw => ByteSkip::End,
        Some("-1") => {
            return Err(header_err(format!(
                "byte skip -1 is only allowed with raw encoding, not {}",
                encoding.name()
            )))
        }
        Some(v) => ByteSkip::Bytes(v.parse::<usize>().map_err(|_| {
            header_err(format!(
                "byte skip {v:?} is not -1 or a non-negative integer"
            ))
        })?),
    };

    let spacings = fields
        .get("spacings")
        .map(|v| per_axis_f64("spacings", v, dimension))
        .transpose()?;
    let axis_mins = fields
        .get("axis mins")
        .map(|v| per_axis_f64("axis mins", v, dimension))
        .transpose()?;
    for field in ["thicknesses", "axis maxs"] {
        if let Some(v) = fields.get(field) {
            per_axis_f64(field, v, dimension)?;
        }
    }
    let centers = fields
        .get("centers")
        .map(|v| {
            per_axis("centers", v, dimension)?
                .into_iter()
                .map(|c| {
                    let lower = c.to_ascii_lowercase();
                    if ["cell", "node", "none", "???"].contains(&lower.as_str()) {
                        Ok(lower)
                    } else {
                        Err(header_err(format!(
                            "centers value {c:?} is not cell, node, none or ???"
                        )))
                    }
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .transpose()?;
    let kinds = fields
        .get("kinds")
        .map(|v| {
            per_axis("kinds", v, dimension)?
                .into_iter()
                .map(|k| {
                    let lower = k.to_ascii_lowercase();
                    if KINDS.contains(&lower.as_str()) {
                        Ok(lower)
                    } else {
                        Err(header_err(format!("kinds value {k:?} is not a NRRD kind")))
                    }
                })
                .collect::<Result<Vec<_>, _>>()
        })
        .transpose()?;

    check_space(fields)?;
    let directions = fields
        .get("space directions")
        .map(|v| {
            let items = vector_items("space directions", v)?;
            if items.len() != dimension {
                return Err(header_err(format!(
                    "space directions has {} values, expected {dimension}",
                    items.len()
                )));
            }
            items
                .into_iter()
                .map(|item| {
                    if item.eq_ignore_ascii_case("none") {
                        Ok(None)
                    } else {
                        let v = vector3("space directions", &item)?;
                        Ok(Some((item, v)))
                    }
                })
                .collect::<Result<Vec<_>, NrrdError>>()
        })
        .transpose()?;
    let origin = fields
        .get("space origin")
        .map(|v| vector3("space origin", v))
        .transpose()?;

    Ok(Header {
        dimension,
        scalar_type,
        sizes,
        num_samples,
        num_bytes,
        encoding,
        endian,
        source,
        line_skip,
        byte_skip,
        key_values,
        spacings,
        directions,
        origin,
        axis_mins,
        centers,
        kinds,
    })
}

fn is_list_form(value: &str) -> bool {
    value == "LIST" || value.starts_with("LIST ")
}

fn parse_data_file(value: &str) -> Result<String, NrrdError> {
    if is_list_form(value) {
        return Err(header_err(
            "data file: LIST (several data files) is not supported",
        ));
    }
    let words: Vec<&str> = value.split_whitespace().collect();
    if words.len() >= 4 && words[0].contains('%') {
        return Err(header_err(format!(
            "data file {value:?} names numbered data files, which are not supported"
        )));
    }
    if value.is_empty() {
        return Err(header_err("data file is empty"));
    }
    Ok(value.to_string())
}

/// `space` and `space dimension` only matter as a check that the space is 3D.
fn check_space(fields: &Fields) -> Result<(), NrrdError> {
    let named = match fields.get("space") {
        Some(name) => {
            let lower = name.to_ascii_lowercase();
            let Some(&(_, dim)) = SPACES.iter().find(|(n, _)| *n == lower) else {
                return Err(header_err(format!("unknown space {name:?}")));
            };
            Some(dim)
        }
        None => None,
    };
    let given = fields
        .get("space dimension")
        .map(|v| parse_usize("space dimension", v))
        .transpose()?;
    if let (Some(a), Some(b)) = (named, given) {
        if a != b {
            return Err(header_err(format!(
                "space {:?} is {a}-dimensional but space dimension is {b}",
                fields.get("space").unwrap_or_default()
            )));
        }
    }
    match given.or(named) {
        Some(3) | None => Ok(()),
        Some(d) => Err(header_err(format!(
            "space dimension {d} is not supported; shrec volumes need a 3D space"
        ))),
    }
}

/// The spatial part of a header, ready to become a grid.
#[derive(Debug, Clone)]
pub(super) struct Geometry {
    dims: [usize; 3],
    /// Signed steps between samples along each axis.
    steps: [f64; 3],
    origin: [f64; 3],
    /// Which axis of `steps` each spatial axis is, for messages.
    file_axes: [usize; 3],
}

impl Header {
    /// Checks `kinds` against the roles of the axes: spatial everywhere, or a
    /// vector axis first for gradient volumes.
    pub(super) fn check_kinds(&self, vector_axis: bool) -> Result<(), NrrdError> {
        let Some(kinds) = &self.kinds else {
            return Ok(());
        };
        for (axis, kind) in kinds.iter().enumerate() {
            let (allowed, role) = if vector_axis && axis == 0 {
                (VECTOR_KINDS, "the gradient component axis")
            } else {
                (SPATIAL_KINDS, "a spatial axis")
            };
            if !allowed.contains(&kind.as_str()) {
                return Err(header_err(format!(
                    "kinds value {kind:?} of axis {axis} does not fit {role} (expected one of {})",
                    allowed.join(", ")
                )));
            }
        }
        Ok(())
    }

    /// Geometry of the three spatial axes starting at file axis `first`.
    pub(super) fn spatial_geometry(&self, first: usize) -> Result<Geometry, NrrdError> {
        let mut dims = [0; 3];
        let mut steps = [1.0; 3];
        let mut origin = [0.0; 3];
        let file_axes = [first, first + 1, first + 2];
        for (s, &a) in file_axes.iter().enumerate() {
            dims[s] = self.sizes[a];
            if let Some(dirs) = &self.directions {
                let Some((text, v)) = &dirs[a] else {
                    return Err(header_err(format!(
                        "space directions of spatial axis {a} is none; it needs a vector"
                    )));
                };
                let off_diagonal = (0..3).any(|t| t != s && v[t] != 0.0);
                if off_diagonal {
                    return Err(header_err(format!(
                        "space directions vector {text:?} of axis {a} is not along {}: \
                         rotated frames are not supported",
                        AXIS_NAMES[s]
                    )));
                }
                if v[s] == 0.0 {
                    return Err(header_err(format!(
                        "space directions vector {text:?} of axis {a} is zero"
                    )));
                }
                steps[s] = v[s];
            } else if let Some(sp) = &self.spacings {
                let x = sp[a];
                if x.is_nan() {
                    // NRRD's "unknown spacing": unit spacing is the neutral choice.
                    steps[s] = 1.0;
                } else if x == 0.0 || !x.is_finite() {
                    return Err(header_err(format!(
                        "spacings value {x} of axis {a} must be a non-zero finite number"
                    )));
                } else {
                    steps[s] = x;
                }
            }
        }
        if let Some(dirs) = &self.directions {
            // Only the gradient component axis may have no direction.
            if first == 1 {
                if let Some((text, _)) = &dirs[0] {
                    return Err(header_err(format!(
                        "space directions of the gradient component axis 0 is {text:?}, expected none"
                    )));
                }
            }
        }
        if let Some(o) = self.origin {
            origin = o;
        } else if let (None, Some(mins)) = (&self.directions, &self.axis_mins) {
            for (s, &a) in file_axes.iter().enumerate() {
                let min = if mins[a].is_finite() { mins[a] } else { 0.0 };
                let cell = self.centers.as_ref().is_some_and(|c| c[a] == "cell");
                // Axis mins bound cells; a cell-centred sample sits half a step in.
                origin[s] = if cell { min + 0.5 * steps[s] } else { min };
            }
        }
        Ok(Geometry {
            dims,
            steps,
            origin,
            file_axes,
        })
    }
}

impl Geometry {
    /// The grid with positive spacing. With `allow_flip`, an axis with a
    /// negative step keeps its samples' world positions by starting the grid
    /// at the far end; see [`Geometry::unflip`].
    pub(super) fn grid(&self, allow_flip: bool) -> Result<Grid, NrrdError> {
        let mut spacing = [0.0; 3];
        let mut origin = self.origin;
        for s in 0..3 {
            let step = self.steps[s];
            if step < 0.0 {
                if !allow_flip {
                    return Err(header_err(format!(
                        "axis {} has a negative step {step}: flipped axes are not supported \
                         in gradient volumes",
                        self.file_axes[s]
                    )));
                }
                origin[s] += (self.dims[s] as f64 - 1.0) * step;
            }
            spacing[s] = step.abs();
        }
        Ok(Grid::new(self.dims, spacing, origin)?)
    }

    /// Reverses `values` (x fastest) along every axis with a negative step, to
    /// match [`Geometry::grid`]. `values` may be any whole number of layers,
    /// so that the slab reader can mirror the file layers that
    /// [`Geometry::file_layers`] names as the whole-file reader mirrors the
    /// volume.
    pub(super) fn unflip(&self, values: Vec<f32>) -> Vec<f32> {
        let flip = self.steps.map(|s| s < 0.0);
        if !flip.iter().any(|&f| f) {
            return values;
        }
        let [nx, ny, _] = self.dims;
        // Sizes are at least 1, so the layer is never empty.
        let nz = values.len() / (nx * ny).max(1);
        let mut out = Vec::with_capacity(values.len());
        for k in 0..nz {
            let sk = if flip[2] { nz - 1 - k } else { k };
            for j in 0..ny {
                let sj = if flip[1] { ny - 1 - j } else { j };
                let row = (sk * ny + sj) * nx;
                let src = &values[row..row + nx];
                if flip[0] {
                    out.extend(src.iter().rev());
                } else {
                    out.extend_from_slice(src);
                }
            }
        }
        out
    }

    /// The file layers that hold grid layers `z0..z1`: the same ones, unless z
    /// has a negative step and the grid runs through the file backwards.
    pub(super) fn file_layers(&self, z0: usize, z1: usize) -> (usize, usize) {
        let nz = self.dims[2];
        if self.steps[2] < 0.0 {
            (nz - z1, nz - z0)
        } else {
            (z0, z1)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn header(text: &str) -> Result<Header, NrrdError> {
        parse(text.as_bytes())
    }

    const MINIMAL: &str =
        "NRRD0004\ntype: float\ndimension: 3\nsizes: 2 3 4\nencoding: raw\nendian: little\n";

    #[test]
    fn parses_fields_comments_and_key_values() {
        let h = header(&format!(
            "{MINIMAL}# a comment\nkinds: domain Domain space\nspace: RAS\nb:=x\\ny\na:=1: 2\nunknown field: 7\nc: d:=e\n\nDATA"
        ))
        .unwrap();
        assert_eq!(h.sizes, vec![2, 3, 4]);
        assert_eq!(h.num_bytes, 96);
        assert_eq!(
            h.key_values,
            vec![
                ("b".to_string(), "x\ny".to_string()),
                ("a".to_string(), "1: 2".to_string()),
                ("c: d".to_string(), "e".to_string())
            ]
        );
        let offset = match h.source {
            DataSource::Attached(o) => o,
            DataSource::Detached(_) => panic!("attached expected"),
        };
        assert!(offset > MINIMAL.len());
    }

    #[test]
    fn crlf_and_old_spellings() {
        let text = "NRRD0001\r\ntype: uchar\r\ndimension: 3\r\nsizes: 2 2 2\r\nencoding: gz\r\nlineskip: 2\r\nbyteskip: 3\r\ndatafile: x.raw\r\n";
        let h = header(text).unwrap();
        assert_eq!(h.encoding, DataEncoding::Gzip);
        assert_eq!(h.line_skip, 2);
        assert_eq!(h.byte_skip, ByteSkip::Bytes(3));
        assert_eq!(h.source, DataSource::Detached("x.raw".to_string()));
    }

    #[test]
    fn floats_in_c_syntax() {
        assert!(parse_f64("nan").unwrap().is_nan());
        assert!(parse_f64("-NaN").unwrap().is_nan());
        assert_eq!(parse_f64("1e-3"), Some(0.001));
        assert_eq!(parse_f64("-inf"), Some(f64::NEG_INFINITY));
        assert_eq!(parse_f64("abc"), None);
        assert_eq!(parse_f64("--nan"), None);
    }

    #[test]
    fn vector_items_keep_vectors_whole() {
        let items = vector_items("space directions", "none ( 1, 0,0)  (0,2 ,0)").unwrap();
        assert_eq!(items, vec!["none", "(1,0,0)", "(0,2,0)"]);
        assert!(vector_items("space directions", "(1,0,0").is_err());
    }

    #[test]
    fn duplicate_fields_are_rejected() {
        let e = header(&format!("{MINIMAL}sizes: 2 2 2\n\n")).unwrap_err();
        assert_eq!(e.to_string(), "NRRD header: field \"sizes\" appears twice");
    }

    #[test]
    fn flipped_axis_keeps_world_positions() {
        let h = header(&format!(
            "{}space directions: (-2,0,0) (0,1,0) (0,0,1)\nspace origin: (10,0,0)\n\n",
            MINIMAL
        ))
        .unwrap();
        let g = h.spatial_geometry(0).unwrap();
        let grid = g.grid(true).unwrap();
        assert_eq!(grid.origin(), [8.0, 0.0, 0.0]);
        assert_eq!(grid.spacing(), [2.0, 1.0, 1.0]);
        let values: Vec<f32> = (0..24).map(|v| v as f32).collect();
        let out = g.unflip(values);
        // File sample 0 sat at x = 10, which is now the last sample of its row.
        assert_eq!(&out[..2], &[1.0, 0.0]);
        assert!(g
            .grid(false)
            .unwrap_err()
            .to_string()
            .contains("flipped axes"));
    }

    #[test]
    fn axis_mins_with_cell_centers() {
        let h = header(&format!(
            "{MINIMAL}spacings: 2 1 1\naxis mins: 4 nan -1\ncenters: cell node ???\n\n"
        ))
        .unwrap();
        let grid = h.spatial_geometry(0).unwrap().grid(true).unwrap();
        assert_eq!(grid.origin(), [5.0, 0.0, -1.0]);
    }

    #[test]
    fn space_dimension_must_be_3() {
        let e = header(&format!("{MINIMAL}space: RAST\n\n")).unwrap_err();
        assert_eq!(
            e.to_string(),
            "NRRD header: space dimension 4 is not supported; shrec volumes need a 3D space"
        );
        let e = header(&format!("{MINIMAL}space: moon\n\n")).unwrap_err();
        assert_eq!(e.to_string(), "NRRD header: unknown space \"moon\"");
    }
}
