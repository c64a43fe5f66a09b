//! Stanford PLY: ASCII, binary little-endian and binary big-endian.
//!
//! The reader walks every element the header declares, in order, because the
//! data of an element can only be found by reading all elements before it;
//! elements other than `vertex` and `face` are parsed and dropped.

use std::io::{self, Write};

use shrec::{FeatureKind, Mesh};

use super::text::{self, TokenCursor};
use super::{bounded_capacity, push_fan, MeshIoError};

const FORMAT: &str = "PLY";

/// Bytes buffered before each `write_all`: big enough to amortise the call,
/// small enough not to double the memory of a large mesh.
const CHUNK: usize = 1 << 20;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn name(self) -> &'static str {
        match self {
            Scalar::I8 => "char",
            Scalar::U8 => "uchar",
            Scalar::I16 => "short",
            Scalar::U16 => "ushort",
            Scalar::I32 => "int",
            Scalar::U32 => "uint",
            Scalar::F32 => "float",
            Scalar::F64 => "double",
        }
    }

    /// The value range of an integer type (None for floats).
    fn int_range(self) -> Option<(i64, i64)> {
        match self {
            Scalar::I8 => Some((i8::MIN.into(), i8::MAX.into())),
            Scalar::U8 => Some((0, u8::MAX.into())),
            Scalar::I16 => Some((i16::MIN.into(), i16::MAX.into())),
            Scalar::U16 => Some((0, u16::MAX.into())),
            Scalar::I32 => Some((i32::MIN.into(), i32::MAX.into())),
            Scalar::U32 => Some((0, u32::MAX.into())),
            Scalar::F32 | Scalar::F64 => None,
        }
    }
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: u64,
    properties: Vec<Property>,
}

impl Element {
    fn property(&self, name: &str) -> Option<&Property> {
        self.properties.iter().find(|p| p.name == name)
    }

    /// The fewest bytes one instance can take, to bound allocations.
    fn min_bytes(&self, encoding: Encoding) -> usize {
        match encoding {
            // A token and its separator.
            Encoding::Ascii => 2 * self.properties.len(),
            Encoding::Binary { .. } => self
                .properties
                .iter()
                .map(|p| match p.kind {
                    Kind::Scalar(s) => s.size(),
                    Kind::List { count, .. } => count.size(),
                })
                .sum(),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Binary { big_endian: bool },
}

#[derive(Debug)]
struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset of the data after `end_header`.
    body_start: usize,
    /// Line number of the first data line (for ASCII error messages).
    body_line: usize,
}

fn syntax(line: usize, message: impl Into<String>) -> MeshIoError {
    MeshIoError::Syntax {
        format: FORMAT,
        line,
        message: message.into(),
    }
}

fn invalid(message: impl Into<String>) -> MeshIoError {
    MeshIoError::Invalid {
        format: FORMAT,
        message: message.into(),
    }
}

fn parse_header(data: &[u8]) -> Result<Header, MeshIoError> {
    let mut pos = 0;
    let mut line_no = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if pos >= data.len() {
            return Err(if line_no == 0 {
                invalid("the file is empty")
            } else {
                invalid("the header has no end_header line")
            });
        }
        let (raw, next) = match data[pos..].iter().position(|&b| b == b'\n') {
            Some(e) => (&data[pos..pos + e], pos + e + 1),
            None => (&data[pos..], data.len()),
        };
        line_no += 1;
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        if line_no == 1 {
            if raw.trim_ascii() != b"ply" {
                return Err(invalid("not a PLY file: the first line is not 'ply'"));
            }
            pos = next;
            continue;
        }
        let line = std::str::from_utf8(raw)
            .map_err(|_| syntax(line_no, "header line is not valid UTF-8 text"))?;
        let mut words = line.split_ascii_whitespace();
        match words.next() {
            // Blank header lines are not in the spec but harmless.
            None | Some("comment") | Some("obj_info") => {}
            Some("format") => {
                if encoding.is_some() {
                    return Err(syntax(line_no, "a second format line"));
                }
                encoding = Some(match words.next() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Binary { big_endian: false },
                    Some("binary_big_endian") => Encoding::Binary { big_endian: true },
                    Some(other) => {
                        return Err(syntax(
                            line_no,
                            format!(
                                "unknown format '{}', expected ascii, binary_little_endian \
                                 or binary_big_endian",
                                text::show(other.as_bytes())
                            ),
                        ))
                    }
                    None => return Err(syntax(line_no, "the format line names no format")),
                });
            }
            Some("element") => {
                let (Some(name), Some(count)) = (words.next(), words.next()) else {
                    return Err(syntax(line_no, "expected 'element <name> <count>'"));
                };
                let count: u64 = count.parse().map_err(|_| {
                    syntax(
                        line_no,
                        format!(
                            "element {name}: count '{}' is not a non-negative integer",
                            text::show(count.as_bytes())
                        ),
                    )
                })?;
                if elements.iter().any(|e| e.name == name) {
                    return Err(syntax(line_no, format!("element '{name}' appears twice")));
                }
                elements.push(Element {
                    name: name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            Some("property") => {
                let Some(element) = elements.last_mut() else {
                    return Err(syntax(line_no, "property before any element line"));
                };
                let scalar = |name: Option<&str>| -> Result<Scalar, MeshIoError> {
                    let name =
                        name.ok_or_else(|| syntax(line_no, "expected 'property <type> <name>'"))?;
                    Scalar::from_name(name).ok_or_else(|| {
                        syntax(
                            line_no,
                            format!("unknown property type '{}'", text::show(name.as_bytes())),
                        )
                    })
                };
                let first = words.next();
                let kind = if first == Some("list") {
                    let count = scalar(words.next())?;
                    let item = scalar(words.next())?;
                    Kind::List { count, item }
                } else {
                    Kind::Scalar(scalar(first)?)
                };
                let Some(name) = words.next() else {
                    return Err(syntax(line_no, "the property has no name"));
                };
                if element.property(name).is_some() {
                    return Err(syntax(
                        line_no,
                        format!("element {} has property '{name}' twice", element.name),
                    ));
                }
                element.properties.push(Property {
                    name: name.to_string(),
                    kind,
                });
            }
            Some("end_header") => {
                let encoding = encoding.ok_or_else(|| invalid("the header has no format line"))?;
                return Ok(Header {
                    encoding,
                    elements,
                    body_start: next,
                    body_line: line_no + 1,
                });
            }
            Some(other) => {
                return Err(syntax(
                    line_no,
                    format!("unknown header keyword '{}'", text::show(other.as_bytes())),
                ))
            }
        }
        pos = next;
    }
}

/// Where the values of the element data come from.
enum Source<'a> {
    Ascii(TokenCursor<'a>),
    Binary {
        data: &'a [u8],
        pos: usize,
        big_endian: bool,
    },
}

impl Source<'_> {
    /// The next value as f64 (exact for every PLY type but double, which
    /// needs no more), or None at the end of the data.
    fn value(&mut self, ty: Scalar) -> Result<Option<f64>, MeshIoError> {
        match self {
            Source::Ascii(cursor) => {
                let Some((token, line)) = cursor.next_token() else {
                    return Ok(None);
                };
                let v = match ty {
                    // Parsing as f32 directly avoids double rounding.
                    Scalar::F32 => f64::from(text::number::<f32>(FORMAT, line, token)?),
                    Scalar::F64 => text::number::<f64>(FORMAT, line, token)?,
                    _ => {
                        let v: i64 = text::number(FORMAT, line, token)?;
                        let (lo, hi) = ty.int_range().unwrap_or((i64::MIN, i64::MAX));
                        if v < lo || v > hi {
                            return Err(syntax(
                                line,
                                format!("value {v} is out of range for {}", ty.name()),
                            ));
                        }
                        v as f64
                    }
                };
                Ok(Some(v))
            }
            Source::Binary {
                data,
                pos,
                big_endian,
            } => {
                let size = ty.size();
                let Some(bytes) = pos.checked_add(size).and_then(|end| data.get(*pos..end)) else {
                    return Ok(None);
                };
                *pos += size;
                let mut b = [0u8; 8];
                b[..size].copy_from_slice(bytes);
                if *big_endian {
                    b[..size].reverse();
                }
                let v = match ty {
                    Scalar::I8 => f64::from(b[0] as i8),
                    Scalar::U8 => f64::from(b[0]),
                    Scalar::I16 => f64::from(i16::from_le_bytes([b[0], b[1]])),
                    Scalar::U16 => f64::from(u16::from_le_bytes([b[0], b[1]])),
                    Scalar::I32 => f64::from(i32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                    Scalar::U32 => f64::from(u32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                    Scalar::F32 => f64::from(f32::from_le_bytes([b[0], b[1], b[2], b[3]])),
                    Scalar::F64 => f64::from_le_bytes(b),
                };
                Ok(Some(v))
            }
        }
    }

    fn remaining(&self) -> usize {
        match self {
            Source::Ascii(cursor) => cursor.remaining(),
            Source::Binary { data, pos, .. } => data.len().saturating_sub(*pos),
        }
    }
}

/// What the reader does with a property's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    Coordinate(usize),
    FeatureKind,
    Indices,
    Skip,
}

/// Checks the header for what a mesh needs and assigns each property a role.
fn roles(element: &Element) -> Result<Vec<Role>, MeshIoError> {
    let mut roles = vec![Role::Skip; element.properties.len()];
    let index_of = |name: &str| element.properties.iter().position(|p| p.name == name);
    match element.name.as_str() {
        "vertex" => {
            for (axis, name) in ["x", "y", "z"].into_iter().enumerate() {
                let i = index_of(name)
                    .ok_or_else(|| invalid(format!("element vertex has no property '{name}'")))?;
                roles[i] = Role::Coordinate(axis);
            }
            if let Some(i) = index_of("feature_kind") {
                roles[i] = Role::FeatureKind;
            }
            for (p, role) in element.properties.iter().zip(&roles) {
                if *role != Role::Skip && matches!(p.kind, Kind::List { .. }) {
                    return Err(invalid(format!(
                        "vertex property '{}' is a list, expected a single number",
                        p.name
                    )));
                }
            }
        }
        "face" => {
            let i = index_of("vertex_indices")
                .or_else(|| index_of("vertex_index"))
                .ok_or_else(|| {
                    invalid("element face has no property 'vertex_indices' (or 'vertex_index')")
                })?;
            if !matches!(element.properties[i].kind, Kind::List { .. }) {
                return Err(invalid(format!(
                    "face property '{}' is not a list",
                    element.properties[i].name
                )));
            }
            roles[i] = Role::Indices;
        }
        _ => {}
    }
    Ok(roles)
}

pub(super) fn read(data: &[u8]) -> Result<Mesh, MeshIoError> {
    let header = parse_header(data)?;
    let vertex = header
        .elements
        .iter()
        .find(|e| e.name == "vertex")
        .ok_or(MeshIoError::MissingVertexElement)?;
    let num_vertices = vertex.count;
    // Triangles hold u32 indices.
    if num_vertices > u64::from(u32::MAX) + 1 {
        return Err(invalid(format!(
            "element vertex count {num_vertices} exceeds 32-bit indices"
        )));
    }
    let has_kinds = vertex.property("feature_kind").is_some();
    let body = &data[header.body_start.min(data.len())..];
    let mut src = match header.encoding {
        Encoding::Ascii => Source::Ascii(TokenCursor::new(body, header.body_line)),
        Encoding::Binary { big_endian } => Source::Binary {
            data: body,
            pos: 0,
            big_endian,
        },
    };

    let mut positions = Vec::new();
    let mut kinds = Vec::new();
    let mut triangles = Vec::new();
    let mut polygon: Vec<u32> = Vec::new();
    for element in &header.elements {
        let roles = roles(element)?;
        // An element without properties has no data, whatever its count.
        if element.properties.is_empty() {
            continue;
        }
        let is_vertex = element.name == "vertex";
        let is_face = element.name == "face";
        let capacity = bounded_capacity(
            element.count,
            src.remaining(),
            element.min_bytes(header.encoding),
        );
        if is_vertex {
            positions.reserve(capacity);
            if has_kinds {
                kinds.reserve(capacity);
            }
        } else if is_face {
            triangles.reserve(capacity);
        }
        for i in 0..element.count {
            let truncated = || MeshIoError::Truncated {
                format: FORMAT,
                element: element.name.clone(),
                expected: element.count,
                read: i,
            };
            let mut position = [0f32; 3];
            let mut kind = FeatureKind::Smooth;
            polygon.clear();
            for (property, &role) in element.properties.iter().zip(&roles) {
                match property.kind {
                    Kind::Scalar(ty) => {
                        let v = src.value(ty)?.ok_or_else(truncated)?;
                        match role {
                            Role::Coordinate(axis) => position[axis] = v as f32,
                            Role::FeatureKind => kind = feature_kind(v, i)?,
                            Role::Indices | Role::Skip => {}
                        }
                    }
                    Kind::List { count, item } => {
                        let n = src.value(count)?.ok_or_else(truncated)?;
                        if !(n >= 0.0 && n.fract() == 0.0) {
                            return Err(invalid(format!(
                                "{} {i}: list '{}' has length {n}",
                                element.name, property.name
                            )));
                        }
                        // The loop ends at the end of the data at the latest,
                        // so a huge length costs no more than the file size.
                        for _ in 0..n as u64 {
                            let v = src.value(item)?.ok_or_else(truncated)?;
                            if role == Role::Indices {
                                polygon.push(vertex_index(v, i, num_vertices)?);
                            }
                        }
                    }
                }
            }
            if is_vertex {
                positions.push(position);
                if has_kinds {
                    kinds.push(kind);
                }
            } else if is_face {
                if polygon.len() < 3 {
                    return Err(MeshIoError::FaceTooSmall {
                        format: FORMAT,
                        face: i,
                        line: None,
                        count: polygon.len() as u64,
                    });
                }
                push_fan(&mut triangles, &polygon);
            }
        }
    }
    Ok(Mesh {
        positions,
        triangles,
        feature_kind: has_kinds.then_some(kinds),
    })
}

fn feature_kind(v: f64, vertex: u64) -> Result<FeatureKind, MeshIoError> {
    let kind = if v.fract() == 0.0 && (0.0..=2.0).contains(&v) {
        FeatureKind::from_u8(v as u8)
    } else {
        None
    };
    kind.ok_or(MeshIoError::BadFeatureKind { vertex, value: v })
}

fn vertex_index(v: f64, face: u64, num_vertices: u64) -> Result<u32, MeshIoError> {
    if v.fract() != 0.0 {
        return Err(invalid(format!(
            "face {face}: vertex index {v} is not an integer"
        )));
    }
    if v < 0.0 || v >= num_vertices as f64 {
        return Err(MeshIoError::IndexOutOfRange {
            format: FORMAT,
            face,
            line: None,
            index: v as i64,
            num_vertices,
        });
    }
    // In range of a vertex count that fits u32 indices (checked above).
    Ok(v as u32)
}

pub(super) fn write<W: Write>(w: &mut W, mesh: &Mesh, ascii: bool) -> io::Result<()> {
    let kinds = mesh.feature_kind.as_deref();
    // `int` is what most readers expect; `uint` only when indices need it.
    let index_type = if mesh.positions.len() > i32::MAX as usize + 1 {
        "uint"
    } else {
        "int"
    };
    let mut header = format!(
        "ply\nformat {} 1.0\ncomment written by shrec\nelement vertex {}\n\
         property float x\nproperty float y\nproperty float z\n",
        if ascii {
            "ascii"
        } else {
            "binary_little_endian"
        },
        mesh.positions.len()
    );
    if kinds.is_some() {
        header.push_str("property uchar feature_kind\n");
    }
    header.push_str(&format!(
        "element face {}\nproperty list uchar {index_type} vertex_indices\nend_header\n",
        mesh.triangles.len()
    ));
    w.write_all(header.as_bytes())?;

    if ascii {
        for (i, p) in mesh.positions.iter().enumerate() {
            // `{}` on f32 prints the shortest text that parses back to the
            // same value, so ASCII files round-trip exactly.
            match kinds {
                Some(k) => writeln!(w, "{} {} {} {}", p[0], p[1], p[2], k[i] as u8)?,
                None => writeln!(w, "{} {} {}", p[0], p[1], p[2])?,
            }
        }
        for t in &mesh.triangles {
            writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
        }
        return Ok(());
    }

    let mut buf = Vec::with_capacity(CHUNK + 64);
    for (i, p) in mesh.positions.iter().enumerate() {
        for c in p {
            buf.extend_from_slice(&c.to_le_bytes());
        }
        if let Some(k) = kinds {
            buf.push(k[i] as u8);
        }
        if buf.len() >= CHUNK {
            w.write_all(&buf)?;
            buf.clear();
        }
    }
    for t in &mesh.triangles {
        buf.push(3);
        for v in t {
            // Same bytes for `int` and `uint` while the index fits either.
            buf.extend_from_slice(&v.to_le_bytes());
        }
        if buf.len() >= CHUNK {
            w.write_all(&buf)?;
            buf.clear();
        }
    }
    w.write_all(&buf)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(data: &[u8]) -> String {
        read(data).unwrap_err().to_string()
    }

    #[test]
    fn header_elements_and_types() {
        let data: &[u8] = b"ply\r\nformat binary_big_endian 1.0\r\ncomment x\r\n\
            element vertex 2\r\nproperty float64 x\r\nproperty list uint8 int32 idx\r\n\
            end_header\r\nDATA";
        let h = parse_header(data).unwrap();
        assert_eq!(h.encoding, Encoding::Binary { big_endian: true });
        assert_eq!(h.elements.len(), 1);
        assert_eq!(h.elements[0].count, 2);
        assert!(matches!(
            h.elements[0].properties[1].kind,
            Kind::List {
                count: Scalar::U8,
                item: Scalar::I32
            }
        ));
        assert_eq!(h.body_line, 8);
        assert_eq!(&data[h.body_start..], b"DATA");
    }

    #[test]
    fn header_errors() {
        assert!(err(b"").contains("empty"));
        assert!(err(b"plx\n").contains("first line is not 'ply'"));
        assert!(err(b"ply\nformat ascii 1.0\n").contains("no end_header"));
        assert!(err(b"ply\nend_header\n").contains("no format line"));
        assert!(
            err(b"ply\nformat ascii 1.0\nproperty float x\nend_header\n")
                .contains("line 3: property before any element")
        );
        assert!(
            err(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n")
                .contains("line 4: unknown property type 'half'")
        );
        assert!(
            err(b"ply\nformat ascii 1.0\nelement vertex -1\nend_header\n")
                .contains("count '-1' is not a non-negative integer")
        );
        assert!(err(
            b"ply\nformat ascii 1.0\nelement vertex 99999999999999999999999\nend_header\n"
        )
        .contains("is not a non-negative integer"));
        assert!(err(b"ply\nformat ascii 1.0\nbogus\nend_header\n")
            .contains("line 3: unknown header keyword 'bogus'"));
        assert!(err(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\nend_header\n")
            .contains("property 'x' twice"));
        assert!(err(b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n")
            .contains("element vertex has no property 'z'"));
    }

    #[test]
    fn ascii_integer_range_is_checked() {
        let e = err(
            b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n\
                      property float y\nproperty float z\nproperty uchar feature_kind\n\
                      end_header\n0 0 0 256\n",
        );
        assert_eq!(e, "PLY line 9: value 256 is out of range for uchar");
    }

    #[test]
    fn zero_property_element_with_huge_count_is_skipped() {
        let m = read(
            b"ply\nformat ascii 1.0\nelement junk 18446744073709551615\n\
                      element vertex 1\nproperty float x\nproperty float y\nproperty float z\n\
                      end_header\n1 2 3\n",
        )
        .unwrap();
        assert_eq!(m.positions, vec![[1.0, 2.0, 3.0]]);
    }

    #[test]
    fn non_integer_index_is_an_error() {
        let e = err(
            b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n\
                      property float y\nproperty float z\nelement face 1\n\
                      property list uchar float vertex_indices\nend_header\n\
                      0 0 0\n1 0 0\n0 1 0\n3 0 1 1.5\n",
        );
        assert_eq!(e, "PLY: face 0: vertex index 1.5 is not an integer");
    }
}
