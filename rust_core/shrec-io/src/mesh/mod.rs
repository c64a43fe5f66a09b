//! Mesh files: PLY, OBJ, OFF and STL.
//!
//! Writers take a [`Mesh`] and produce one file format each; PLY is the only
//! one that keeps the per-vertex feature kind (as a `uchar feature_kind`
//! vertex property). Readers accept what other programs commonly write and
//! turn every malformed input into a [`MeshIoError`] instead of a panic, so
//! [`read_mesh_from_bytes`] can be fed arbitrary bytes.
//!
//! Polygons with more than three vertices are triangulated as a fan around
//! their first vertex. Faces, vertices and elements are numbered from 0 in
//! error messages; lines from 1.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use shrec::Mesh;

mod obj;
mod off;
mod ply;
mod stl;
mod text;

/// A mesh file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum MeshFormat {
    /// Stanford PLY. The writer uses `ascii` to choose between ASCII and
    /// binary little-endian; the reader ignores it because the header says.
    Ply { ascii: bool },
    /// Wavefront OBJ (positions and faces only).
    Obj,
    /// Geomview OFF.
    Off,
    /// Binary STL for writing; binary or ASCII STL for reading.
    Stl,
}

impl MeshFormat {
    /// The format named by the file extension (case-insensitive): `.ply`
    /// (binary PLY), `.obj`, `.off` or `.stl`.
    pub fn from_path(path: &Path) -> Result<MeshFormat, MeshIoError> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase);
        match ext.as_deref() {
            Some("ply") => Ok(MeshFormat::Ply { ascii: false }),
            Some("obj") => Ok(MeshFormat::Obj),
            Some("off") => Ok(MeshFormat::Off),
            Some("stl") => Ok(MeshFormat::Stl),
            _ => Err(MeshIoError::UnknownExtension {
                path: path.to_path_buf(),
                extension: path
                    .extension()
                    .map(|e| e.to_string_lossy().into_owned())
                    .unwrap_or_default(),
            }),
        }
    }

    /// The short name used in error messages: "PLY", "OBJ", "OFF" or "STL".
    pub fn name(self) -> &'static str {
        match self {
            MeshFormat::Ply { .. } => "PLY",
            MeshFormat::Obj => "OBJ",
            MeshFormat::Off => "OFF",
            MeshFormat::Stl => "STL",
        }
    }
}

impl std::fmt::Display for MeshFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            MeshFormat::Ply { ascii: true } => f.write_str("PLY (ascii)"),
            MeshFormat::Ply { ascii: false } => f.write_str("PLY (binary)"),
            other => f.write_str(other.name()),
        }
    }
}

/// Everything that can go wrong reading or writing a mesh file.
#[derive(thiserror::Error, Debug)]
pub enum MeshIoError {
    #[error("cannot read {}: {source}", .path.display())]
    Read { path: PathBuf, source: io::Error },

    #[error("cannot write {}: {source}", .path.display())]
    Write { path: PathBuf, source: io::Error },

    /// A write error from [`write_mesh_to`], where no path is known.
    #[error("writing {format} data failed: {source}")]
    Stream {
        format: &'static str,
        source: io::Error,
    },

    #[error(
        "cannot tell the mesh format of {}: {}, expected .ply, .obj, .off or .stl",
        .path.display(),
        describe_extension(.extension)
    )]
    UnknownExtension { path: PathBuf, extension: String },

    /// A malformed line: bad header keyword, unknown format, missing values...
    #[error("{format} line {line}: {message}")]
    Syntax {
        format: &'static str,
        line: usize,
        message: String,
    },

    #[error("{format} line {line}: expected a number, found '{token}'")]
    BadNumber {
        format: &'static str,
        line: usize,
        token: String,
    },

    /// A problem that is not tied to one line (binary data, header as a whole).
    #[error("{format}: {message}")]
    Invalid {
        format: &'static str,
        message: String,
    },

    #[error("PLY header has no 'element vertex'")]
    MissingVertexElement,

    #[error("{format}: data ends early: expected {expected} {element} elements, read {read}")]
    Truncated {
        format: &'static str,
        element: String,
        expected: u64,
        read: u64,
    },

    #[error(
        "{format}: face {face}{}: vertex index {index} is out of range (the mesh has {num_vertices} vertices)",
        at_line(.line)
    )]
    IndexOutOfRange {
        format: &'static str,
        face: u64,
        line: Option<usize>,
        index: i64,
        num_vertices: u64,
    },

    #[error(
        "{format}: face {face}{}: has {count} vertices, a face needs at least 3",
        at_line(.line)
    )]
    FaceTooSmall {
        format: &'static str,
        face: u64,
        line: Option<usize>,
        count: u64,
    },

    #[error(
        "PLY: vertex {vertex}: feature_kind {value} is not 0 (smooth), 1 (edge) or 2 (corner)"
    )]
    BadFeatureKind { vertex: u64, value: f64 },

    /// The mesh handed to a writer is inconsistent or too large for the format.
    #[error("cannot write {format}: {message}")]
    InvalidMesh {
        format: &'static str,
        message: String,
    },
}

fn at_line(line: &Option<usize>) -> String {
    match line {
        Some(l) => format!(" (line {l})"),
        None => String::new(),
    }
}

fn describe_extension(ext: &str) -> String {
    if ext.is_empty() {
        "the name has no extension".to_string()
    } else {
        format!("unknown extension '.{ext}'")
    }
}

/// Writes `mesh` to the file at `path` in `format`, replacing the file.
pub fn write_mesh(path: &Path, mesh: &Mesh, format: MeshFormat) -> Result<(), MeshIoError> {
    let file = File::create(path).map_err(|source| MeshIoError::Write {
        path: path.to_path_buf(),
        source,
    })?;
    write_mesh_to(file, mesh, format).map_err(|e| match e {
        MeshIoError::Stream { source, .. } => MeshIoError::Write {
            path: path.to_path_buf(),
            source,
        },
        other => other,
    })
}

/// Writes `mesh` in `format` to `w` (buffered here; pass the raw writer).
pub fn write_mesh_to<W: Write>(w: W, mesh: &Mesh, format: MeshFormat) -> Result<(), MeshIoError> {
    let name = format.name();
    validate_for_write(mesh, name)?;
    let mut w = BufWriter::with_capacity(1 << 16, w);
    let io_err = |source| MeshIoError::Stream {
        format: name,
        source,
    };
    match format {
        MeshFormat::Ply { ascii } => ply::write(&mut w, mesh, ascii).map_err(io_err)?,
        MeshFormat::Obj => obj::write(&mut w, mesh).map_err(io_err)?,
        MeshFormat::Off => off::write(&mut w, mesh).map_err(io_err)?,
        MeshFormat::Stl => stl::write(&mut w, mesh)?,
    }
    // Dropping a BufWriter swallows the final flush's error; flush explicitly.
    w.flush().map_err(io_err)
}

/// Reads the mesh file at `path`; the extension picks the format.
pub fn read_mesh(path: &Path) -> Result<Mesh, MeshIoError> {
    let format = MeshFormat::from_path(path)?;
    let bytes = std::fs::read(path).map_err(|source| MeshIoError::Read {
        path: path.to_path_buf(),
        source,
    })?;
    read_mesh_from_bytes(&bytes, format)
}

/// Parses a whole mesh file held in memory. For PLY the `ascii` flag is
/// ignored: the header names the encoding.
pub fn read_mesh_from_bytes(bytes: &[u8], format: MeshFormat) -> Result<Mesh, MeshIoError> {
    match format {
        MeshFormat::Ply { .. } => ply::read(bytes),
        MeshFormat::Obj => obj::read(bytes),
        MeshFormat::Off => off::read(bytes),
        MeshFormat::Stl => stl::read(bytes),
    }
}

/// Writers index `positions` with triangle indices; checking first turns a
/// bad mesh into an error instead of a panic or an unreadable file.
fn validate_for_write(mesh: &Mesh, format: &'static str) -> Result<(), MeshIoError> {
    let n = mesh.positions.len();
    if n > u32::MAX as usize + 1 {
        return Err(MeshIoError::InvalidMesh {
            format,
            message: format!("{n} vertices do not fit 32-bit indices"),
        });
    }
    for (t, tri) in mesh.triangles.iter().enumerate() {
        if let Some(&v) = tri.iter().find(|&&v| v as usize >= n) {
            return Err(MeshIoError::InvalidMesh {
                format,
                message: format!("triangle {t} uses vertex {v} but the mesh has {n} vertices"),
            });
        }
    }
    if let Some(kinds) = &mesh.feature_kind {
        if kinds.len() != n {
            return Err(MeshIoError::InvalidMesh {
                format,
                message: format!(
                    "feature_kind has {} entries but the mesh has {n} vertices",
                    kinds.len()
                ),
            });
        }
    }
    Ok(())
}

/// Appends the fan triangulation of `polygon` (at least 3 vertices).
fn push_fan(triangles: &mut Vec<[u32; 3]>, polygon: &[u32]) {
    if let Some((&first, rest)) = polygon.split_first() {
        for pair in rest.windows(2) {
            triangles.push([first, pair[0], pair[1]]);
        }
    }
}

/// A capacity for `claimed` items of at least `min_bytes` each that the
/// `available` bytes could actually hold, so a lying count cannot make us
/// allocate more than the input justifies.
fn bounded_capacity(claimed: u64, available: usize, min_bytes: usize) -> usize {
    let fit = available / min_bytes.max(1);
    usize::try_from(claimed).unwrap_or(usize::MAX).min(fit)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_from_extension() {
        let f = |p: &str| MeshFormat::from_path(Path::new(p));
        assert_eq!(f("a/b.ply").unwrap(), MeshFormat::Ply { ascii: false });
        assert_eq!(f("B.PLY").unwrap(), MeshFormat::Ply { ascii: false });
        assert_eq!(f("x.Obj").unwrap(), MeshFormat::Obj);
        assert_eq!(f("x.off").unwrap(), MeshFormat::Off);
        assert_eq!(f("x.STL").unwrap(), MeshFormat::Stl);
        let e = f("mesh.xyz").unwrap_err().to_string();
        assert!(e.contains("unknown extension '.xyz'"), "{e}");
        let e = f("mesh").unwrap_err().to_string();
        assert!(e.contains("no extension"), "{e}");
    }

    #[test]
    fn fan_of_pentagon() {
        let mut t = Vec::new();
        push_fan(&mut t, &[4, 5, 6, 7, 8]);
        assert_eq!(t, vec![[4, 5, 6], [4, 6, 7], [4, 7, 8]]);
    }

    #[test]
    fn capacity_is_bounded_by_input() {
        assert_eq!(bounded_capacity(u64::MAX, 120, 12), 10);
        assert_eq!(bounded_capacity(3, 120, 12), 3);
        assert_eq!(bounded_capacity(5, 10, 0), 5);
    }

    #[test]
    fn writer_rejects_bad_index() {
        let mesh = Mesh {
            positions: vec![[0.0; 3]; 3],
            triangles: vec![[0, 1, 3]],
            feature_kind: None,
        };
        let e = write_mesh_to(Vec::new(), &mesh, MeshFormat::Stl).unwrap_err();
        assert!(
            e.to_string()
                .contains("triangle 0 uses vertex 3 but the mesh has 3 vertices"),
            "{e}"
        );
    }
}
