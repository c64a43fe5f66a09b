//! Geomview OFF (ASCII), including the COFF/NOFF/STOFF variants.
//!
//! One vertex or face per line: extra values after the coordinates (normals,
//! colours, texture coordinates) or after a face's indices (a face colour)
//! are ignored. Reading by line is what makes that possible, since a colour
//! may have 3 or 4 components and the header does not say which.

use std::io::{self, Write};

use shrec::Mesh;

use super::text;
use super::{bounded_capacity, push_fan, MeshIoError};

const FORMAT: &str = "OFF";

fn syntax(line: usize, message: impl Into<String>) -> MeshIoError {
    MeshIoError::Syntax {
        format: FORMAT,
        line,
        message: message.into(),
    }
}

pub(super) fn read(data: &[u8]) -> Result<Mesh, MeshIoError> {
    // Lines that carry data, with comments and blank lines gone.
    let mut lines = text::lines(data)
        .map(|(n, l)| (n, text::strip_comment(l)))
        .filter(|(_, l)| text::tokens(l).next().is_some());

    let Some((first_no, first)) = lines.next() else {
        return Err(MeshIoError::Invalid {
            format: FORMAT,
            message: "the file has no header".to_string(),
        });
    };
    let mut tokens = text::tokens(first).peekable();
    let keyword = tokens.peek().copied().unwrap_or_default();
    // The keyword is optional in Geomview's definition; a line that starts
    // with a number is the counts line.
    if let Some(prefix) = keyword.strip_suffix(b"OFF") {
        tokens.next();
        check_prefix(prefix, first_no)?;
        if let Some(&next) = tokens.peek() {
            if next.eq_ignore_ascii_case(b"BINARY") {
                return Err(syntax(first_no, "binary OFF is not supported"));
            }
        }
    } else if !keyword.first().is_some_and(u8::is_ascii_digit) {
        return Err(syntax(
            first_no,
            format!("expected the OFF header, found '{}'", text::show(keyword)),
        ));
    }
    // Counts may follow the keyword on the same line.
    let (counts_no, counts): (usize, Vec<&[u8]>) = if tokens.peek().is_some() {
        (first_no, tokens.collect())
    } else {
        match lines.next() {
            Some((n, l)) => (n, text::tokens(l).collect()),
            None => {
                return Err(MeshIoError::Invalid {
                    format: FORMAT,
                    message: "the file ends before the vertex and face counts".to_string(),
                })
            }
        }
    };
    if counts.len() < 2 {
        return Err(syntax(counts_no, "expected vertex, face and edge counts"));
    }
    let num_vertices: u64 = text::number(FORMAT, counts_no, counts[0])?;
    let num_faces: u64 = text::number(FORMAT, counts_no, counts[1])?;
    if num_vertices > u64::from(u32::MAX) + 1 {
        return Err(syntax(
            counts_no,
            format!("vertex count {num_vertices} exceeds 32-bit indices"),
        ));
    }

    let mut positions = Vec::with_capacity(bounded_capacity(num_vertices, data.len(), 6));
    for i in 0..num_vertices {
        let Some((line_no, line)) = lines.next() else {
            return Err(MeshIoError::Truncated {
                format: FORMAT,
                element: "vertex".to_string(),
                expected: num_vertices,
                read: i,
            });
        };
        let mut tokens = text::tokens(line);
        let mut p = [0f32; 3];
        for c in &mut p {
            let token = tokens
                .next()
                .ok_or_else(|| syntax(line_no, format!("vertex {i} needs 3 coordinates")))?;
            *c = text::number(FORMAT, line_no, token)?;
        }
        positions.push(p);
    }

    let mut triangles = Vec::with_capacity(bounded_capacity(num_faces, data.len(), 8));
    let mut polygon: Vec<u32> = Vec::new();
    for face in 0..num_faces {
        let Some((line_no, line)) = lines.next() else {
            return Err(MeshIoError::Truncated {
                format: FORMAT,
                element: "face".to_string(),
                expected: num_faces,
                read: face,
            });
        };
        let mut tokens = text::tokens(line);
        let n: u64 = match tokens.next() {
            Some(t) => text::number(FORMAT, line_no, t)?,
            None => 0,
        };
        if n < 3 {
            return Err(MeshIoError::FaceTooSmall {
                format: FORMAT,
                face,
                line: Some(line_no),
                count: n,
            });
        }
        polygon.clear();
        for k in 0..n {
            let token = tokens.next().ok_or_else(|| {
                syntax(
                    line_no,
                    format!("face {face} lists {n} vertices but the line has only {k} indices"),
                )
            })?;
            let index: i64 = text::number(FORMAT, line_no, token)?;
            if index < 0 || index as u64 >= num_vertices {
                return Err(MeshIoError::IndexOutOfRange {
                    format: FORMAT,
                    face,
                    line: Some(line_no),
                    index,
                    num_vertices,
                });
            }
            polygon.push(index as u32);
        }
        push_fan(&mut triangles, &polygon);
    }
    Ok(Mesh {
        positions,
        triangles,
        feature_kind: None,
    })
}

/// Accepts the `[ST][C][N]` prefixes, whose extra values are skipped, and
/// rejects `4` and `n`, which change the number of coordinates.
fn check_prefix(prefix: &[u8], line: usize) -> Result<(), MeshIoError> {
    let rest = prefix.strip_prefix(b"ST").unwrap_or(prefix);
    let rest = rest.strip_prefix(b"C").unwrap_or(rest);
    let rest = rest.strip_prefix(b"N").unwrap_or(rest);
    if rest.is_empty() {
        Ok(())
    } else {
        Err(syntax(
            line,
            format!(
                "unsupported OFF variant '{}OFF' (only 3D [ST][C][N]OFF is read)",
                text::show(prefix)
            ),
        ))
    }
}

pub(super) fn write<W: Write>(w: &mut W, mesh: &Mesh) -> io::Result<()> {
    // No comment line: several OFF readers do not accept one.
    writeln!(w, "OFF")?;
    writeln!(w, "{} {} 0", mesh.positions.len(), mesh.triangles.len())?;
    for p in &mesh.positions {
        writeln!(w, "{} {} {}", p[0], p[1], p[2])?;
    }
    for t in &mesh.triangles {
        writeln!(w, "3 {} {} {}", t[0], t[1], t[2])?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variants_with_extra_data() {
        let m = read(
            b"# comment\nCOFF\n# more\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0\n0 1 0 0 0 255 255\n\
              3 0 1 2 0.5 0.5 0.5\n",
        )
        .unwrap();
        assert_eq!(
            m.positions,
            vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
        );
        assert_eq!(m.triangles, vec![[0, 1, 2]]);
        assert!(read(b"NOFF 1 0 0\n0 0 0 0 0 1\n").is_ok());
        assert!(read(b"STCNOFF\n0 0 0\n").is_ok());
    }

    #[test]
    fn counts_without_keyword() {
        let m = read(b"3 1 3\n0 0 0\n1 0 0\n0 1 0\n3 2 1 0\n").unwrap();
        assert_eq!(m.triangles, vec![[2, 1, 0]]);
    }

    #[test]
    fn unsupported_variants() {
        let e = read(b"4OFF\n1 0 0\n0 0 0 0\n").unwrap_err().to_string();
        assert_eq!(
            e,
            "OFF line 1: unsupported OFF variant '4OFF' (only 3D [ST][C][N]OFF is read)"
        );
        assert!(read(b"OFF BINARY\n")
            .unwrap_err()
            .to_string()
            .contains("binary OFF"));
        assert!(read(b"PLY\n")
            .unwrap_err()
            .to_string()
            .contains("expected the OFF header"));
    }

    #[test]
    fn short_face_line() {
        let e = read(b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n4 0 1 2\n")
            .unwrap_err()
            .to_string();
        assert_eq!(
            e,
            "OFF line 6: face 0 lists 4 vertices but the line has only 3 indices"
        );
    }
}
