//! Wavefront OBJ: vertex positions and faces; everything else is skipped.

use std::io::{self, Write};

use shrec::Mesh;

use super::text;
use super::{push_fan, MeshIoError};

const FORMAT: &str = "OBJ";

/// Statements that carry nothing a triangle mesh keeps. Anything not listed
/// (and not `v` or `f`) is an error, so that a file of another kind is not
/// silently read as an empty mesh.
const IGNORED: &[&[u8]] = &[
    b"vt",
    b"vn",
    b"vp",
    b"g",
    b"o",
    b"s",
    b"usemtl",
    b"mtllib",
    b"l",
    b"p",
    b"cstype",
    b"deg",
    b"bmat",
    b"step",
    b"curv",
    b"curv2",
    b"surf",
    b"parm",
    b"trim",
    b"hole",
    b"scrv",
    b"sp",
    b"end",
    b"con",
    b"mg",
    b"bevel",
    b"c_interp",
    b"d_interp",
    b"lod",
    b"maplib",
    b"usemap",
    b"shadow_obj",
    b"trace_obj",
    b"ctech",
    b"stech",
];

fn syntax(line: usize, message: impl Into<String>) -> MeshIoError {
    MeshIoError::Syntax {
        format: FORMAT,
        line,
        message: message.into(),
    }
}

pub(super) fn read(data: &[u8]) -> Result<Mesh, MeshIoError> {
    let mut positions: Vec<[f32; 3]> = Vec::new();
    let mut triangles = Vec::new();
    let mut polygon: Vec<u32> = Vec::new();
    // Indices to vertices not defined yet: checked once all are known.
    let mut forward: Vec<(usize, u64, i64)> = Vec::new();
    let mut face = 0u64;
    for (line_no, line) in text::lines(data) {
        let mut tokens = text::tokens(text::strip_comment(line));
        let Some(keyword) = tokens.next() else {
            continue;
        };
        match keyword {
            b"v" => {
                let mut p = [0f32; 3];
                for c in &mut p {
                    let token = tokens
                        .next()
                        .ok_or_else(|| syntax(line_no, "a vertex needs 3 coordinates"))?;
                    *c = text::number(FORMAT, line_no, token)?;
                }
                // A fourth value (w) or vertex colours may follow; not kept.
                positions.push(p);
            }
            b"f" => {
                polygon.clear();
                for token in tokens {
                    let index = face_index(token, line_no)?;
                    let resolved = if index > 0 {
                        index - 1
                    } else {
                        positions.len() as i64 + index
                    };
                    if resolved < 0 || resolved > i64::from(u32::MAX) {
                        return Err(MeshIoError::IndexOutOfRange {
                            format: FORMAT,
                            face,
                            line: Some(line_no),
                            index,
                            num_vertices: positions.len() as u64,
                        });
                    }
                    if resolved as usize >= positions.len() {
                        forward.push((line_no, face, index));
                    }
                    polygon.push(resolved as u32);
                }
                if polygon.len() < 3 {
                    return Err(MeshIoError::FaceTooSmall {
                        format: FORMAT,
                        face,
                        line: Some(line_no),
                        count: polygon.len() as u64,
                    });
                }
                push_fan(&mut triangles, &polygon);
                face += 1;
            }
            other if IGNORED.contains(&other) => {}
            other => {
                return Err(syntax(
                    line_no,
                    format!("unknown statement '{}'", text::show(other)),
                ))
            }
        }
    }
    for (line, face, index) in forward {
        // Only positive indices can point forward.
        if index as u64 > positions.len() as u64 {
            return Err(MeshIoError::IndexOutOfRange {
                format: FORMAT,
                face,
                line: Some(line),
                index,
                num_vertices: positions.len() as u64,
            });
        }
    }
    Ok(Mesh {
        positions,
        triangles,
        feature_kind: None,
    })
}

/// The vertex index of a face corner `v`, `v/vt`, `v//vn` or `v/vt/vn`.
fn face_index(token: &[u8], line: usize) -> Result<i64, MeshIoError> {
    let part = token.split(|&b| b == b'/').next().unwrap_or(token);
    let index: i64 = std::str::from_utf8(part)
        .ok()
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| MeshIoError::BadNumber {
            format: FORMAT,
            line,
            token: text::show(token),
        })?;
    if index == 0 {
        return Err(syntax(
            line,
            "vertex index 0 is invalid (OBJ counts from 1)",
        ));
    }
    Ok(index)
}

pub(super) fn write<W: Write>(w: &mut W, mesh: &Mesh) -> io::Result<()> {
    writeln!(w, "# written by shrec")?;
    for p in &mesh.positions {
        writeln!(w, "v {} {} {}", p[0], p[1], p[2])?;
    }
    for t in &mesh.triangles {
        writeln!(w, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn corner_forms() {
        assert_eq!(face_index(b"7", 1).unwrap(), 7);
        assert_eq!(face_index(b"7/2", 1).unwrap(), 7);
        assert_eq!(face_index(b"7//3", 1).unwrap(), 7);
        assert_eq!(face_index(b"-2/1/1", 1).unwrap(), -2);
        let e = face_index(b"/1/1", 4).unwrap_err().to_string();
        assert_eq!(e, "OBJ line 4: expected a number, found '/1/1'");
        assert!(face_index(b"0", 1).is_err());
    }

    #[test]
    fn forward_reference_is_allowed_when_defined_later() {
        let m = read(b"f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n").unwrap();
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        let e = read(b"f 1 2 4\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "OBJ: face 0 (line 1): vertex index 4 is out of range (the mesh has 3 vertices)"
        );
    }

    #[test]
    fn unknown_statement_is_an_error() {
        let e = read(b"v 0 0 0\nfoo 1\n").unwrap_err().to_string();
        assert_eq!(e, "OBJ line 2: unknown statement 'foo'");
    }

    #[test]
    fn comments_and_ignored_statements() {
        let m = read(b"# c\nmtllib a.mtl\no thing\nv 0 0 0 1 # w\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvt 0 0\ns off\nusemtl m\nf 1 2 3 # tri\n").unwrap();
        assert_eq!(m.positions.len(), 3);
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
    }
}
