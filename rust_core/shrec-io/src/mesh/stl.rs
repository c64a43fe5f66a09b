//! STL: binary writer; binary and ASCII reader.
//!
//! STL stores every triangle with its own three corners, so the reader merges
//! corners with identical coordinates to recover a connected mesh. Only exact
//! equality merges (with 0.0 and -0.0 taken as equal): anything looser would
//! be a geometric decision that belongs to the caller.

use std::collections::HashMap;
use std::io::Write;

use shrec::Mesh;

use super::text::{self, TokenCursor};
use super::{bounded_capacity, push_fan, MeshIoError};

const FORMAT: &str = "STL";
const HEADER_BYTES: usize = 80;
const TRIANGLE_BYTES: usize = 50;

/// Starts with "binary" rather than "solid" so that no reader mistakes the
/// file for ASCII STL.
const HEADER_TEXT: &[u8] = b"binary STL written by shrec";

pub(super) fn write<W: Write>(w: &mut W, mesh: &Mesh) -> Result<(), MeshIoError> {
    let count = u32::try_from(mesh.triangles.len()).map_err(|_| MeshIoError::InvalidMesh {
        format: FORMAT,
        message: format!(
            "{} triangles do not fit the 32-bit triangle count",
            mesh.triangles.len()
        ),
    })?;
    let io_err = |source| MeshIoError::Stream {
        format: FORMAT,
        source,
    };
    let mut header = [0u8; HEADER_BYTES];
    header[..HEADER_TEXT.len()].copy_from_slice(HEADER_TEXT);
    w.write_all(&header).map_err(io_err)?;
    w.write_all(&count.to_le_bytes()).map_err(io_err)?;

    const CHUNK_TRIANGLES: usize = 1 << 14;
    let mut buf = Vec::with_capacity(CHUNK_TRIANGLES * TRIANGLE_BYTES);
    for chunk in mesh.triangles.chunks(CHUNK_TRIANGLES) {
        buf.clear();
        for t in chunk {
            // Indices were checked against the vertex count by the caller.
            let corners = t.map(|v| mesh.positions[v as usize]);
            for c in facet_normal(corners) {
                buf.extend_from_slice(&c.to_le_bytes());
            }
            for p in corners {
                for c in p {
                    buf.extend_from_slice(&c.to_le_bytes());
                }
            }
            buf.extend_from_slice(&0u16.to_le_bytes());
        }
        w.write_all(&buf).map_err(io_err)?;
    }
    Ok(())
}

/// The unit normal of a counter-clockwise triangle; zero when it has no area
/// (or non-finite corners), which is what STL readers expect for "unknown".
pub(super) fn facet_normal([a, b, c]: [[f32; 3]; 3]) -> [f32; 3] {
    let d = |p: [f32; 3], q: [f32; 3]| {
        [
            f64::from(p[0]) - f64::from(q[0]),
            f64::from(p[1]) - f64::from(q[1]),
            f64::from(p[2]) - f64::from(q[2]),
        ]
    };
    let (u, v) = (d(b, a), d(c, a));
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if len > 0.0 && len.is_finite() {
        n.map(|x| (x / len) as f32)
    } else {
        [0.0; 3]
    }
}

pub(super) fn read(data: &[u8]) -> Result<Mesh, MeshIoError> {
    let claimed = data
        .get(HEADER_BYTES..HEADER_BYTES + 4)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
    let binary_size =
        claimed.map(|n| (HEADER_BYTES + 4) as u64 + TRIANGLE_BYTES as u64 * u64::from(n));
    let len = data.len() as u64;
    // Binary files may also start with "solid", so a matching size wins.
    if binary_size == Some(len) {
        return read_binary(data);
    }
    if data.trim_ascii_start().starts_with(b"solid") {
        return read_ascii(data);
    }
    match (claimed, binary_size) {
        (Some(_), Some(size)) if len > size => read_binary(data),
        (Some(n), Some(_)) => Err(MeshIoError::Truncated {
            format: FORMAT,
            element: "triangle".to_string(),
            expected: u64::from(n),
            read: (len - (HEADER_BYTES + 4) as u64) / TRIANGLE_BYTES as u64,
        }),
        _ => Err(MeshIoError::Invalid {
            format: FORMAT,
            message: format!(
                "the file has {len} bytes: too short for binary STL (84 at least) \
                 and it does not start with 'solid'"
            ),
        }),
    }
}

/// Collects corners into a mesh, merging identical positions.
#[derive(Default)]
struct Welder {
    mesh: Mesh,
    index: HashMap<[u32; 3], u32>,
}

impl Welder {
    fn vertex(&mut self, p: [f32; 3]) -> u32 {
        let key = p.map(|c| if c == 0.0 { 0 } else { c.to_bits() });
        let next = self.mesh.positions.len() as u32;
        *self.index.entry(key).or_insert_with(|| {
            self.mesh.positions.push(p);
            next
        })
    }
}

fn read_binary(data: &[u8]) -> Result<Mesh, MeshIoError> {
    let body = &data[HEADER_BYTES + 4..];
    let count = bounded_capacity(u64::MAX, body.len(), TRIANGLE_BYTES);
    let mut welder = Welder::default();
    welder.mesh.triangles.reserve(count);
    for record in body.chunks_exact(TRIANGLE_BYTES) {
        let f = |i: usize| {
            let o = 12 + 4 * i;
            f32::from_le_bytes([record[o], record[o + 1], record[o + 2], record[o + 3]])
        };
        let mut t = [0u32; 3];
        for (k, v) in t.iter_mut().enumerate() {
            *v = welder.vertex([f(3 * k), f(3 * k + 1), f(3 * k + 2)]);
        }
        welder.mesh.triangles.push(t);
    }
    Ok(welder.mesh)
}

fn read_ascii(data: &[u8]) -> Result<Mesh, MeshIoError> {
    let syntax = |line: usize, message: String| MeshIoError::Syntax {
        format: FORMAT,
        line,
        message,
    };
    let mut cursor = TokenCursor::new(data, 1);
    let mut welder = Welder::default();
    let mut facet: Option<Vec<u32>> = None;
    let mut face = 0u64;
    while let Some((token, line)) = cursor.next_token() {
        match token {
            // The rest of the line is the solid's name.
            b"solid" | b"endsolid" if facet.is_none() => cursor.skip_line(),
            b"facet" if facet.is_none() => facet = Some(Vec::new()),
            b"normal" | b"vertex" if facet.is_some() => {
                let mut p = [0f32; 3];
                for c in &mut p {
                    let (t, l) = cursor.next_token().ok_or_else(|| {
                        syntax(cursor.line(), "the file ends inside a facet".to_string())
                    })?;
                    *c = text::number(FORMAT, l, t)?;
                }
                if token == b"vertex" {
                    let v = welder.vertex(p);
                    facet.get_or_insert_with(Vec::new).push(v);
                }
            }
            b"outer" | b"loop" | b"endloop" if facet.is_some() => {}
            b"endfacet" => {
                let polygon = facet.take().unwrap_or_default();
                if polygon.len() < 3 {
                    return Err(MeshIoError::FaceTooSmall {
                        format: FORMAT,
                        face,
                        line: Some(line),
                        count: polygon.len() as u64,
                    });
                }
                push_fan(&mut welder.mesh.triangles, &polygon);
                face += 1;
            }
            other => return Err(syntax(line, format!("unexpected '{}'", text::show(other)))),
        }
    }
    if facet.is_some() {
        return Err(syntax(
            cursor.line(),
            "the file ends inside a facet".to_string(),
        ));
    }
    Ok(welder.mesh)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_of_ccw_triangle_and_degenerate() {
        let n = facet_normal([[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 3.0, 0.0]]);
        assert_eq!(n, [0.0, 0.0, 1.0]);
        let n = facet_normal([[1.0, 1.0, 1.0], [2.0, 2.0, 2.0], [3.0, 3.0, 3.0]]);
        assert_eq!(n, [0.0; 3]);
        let n = facet_normal([[f32::NAN, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]);
        assert_eq!(n, [0.0; 3]);
    }

    #[test]
    fn ascii_stl_is_welded() {
        let m = read(
            b"solid cube part\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n\
              vertex 1 1 0\n  endloop\n endfacet\n facet normal 0 0 1\n outer loop\n\
              vertex 0 0 0\n vertex 1 1 0\n vertex 0 1 -0\n endloop\n endfacet\nendsolid cube part\n",
        )
        .unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn negative_zero_merges_with_zero() {
        let mut w = Welder::default();
        assert_eq!(w.vertex([0.0, 1.0, 2.0]), 0);
        assert_eq!(w.vertex([-0.0, 1.0, 2.0]), 0);
        assert_eq!(w.vertex([0.0, 1.0, 2.5]), 1);
    }

    #[test]
    fn ascii_errors() {
        let e = read(b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "STL: face 0 (line 7): has 2 vertices, a face needs at least 3"
        );
        let e = read(b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 zero 0\n")
            .unwrap_err()
            .to_string();
        assert_eq!(e, "STL line 4: expected a number, found 'zero'");
        let e = read(b"solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\n")
            .unwrap_err()
            .to_string();
        assert!(e.contains("ends inside a facet"), "{e}");
        let e = read(b"tiny").unwrap_err().to_string();
        assert!(e.contains("too short for binary STL"), "{e}");
    }
}
